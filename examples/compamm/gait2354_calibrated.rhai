// The Gait2354 whole-body model of gait2354_markers.rhai with the knee and ankle centres from
// a static calibration instead of guesses: in OpenSim's static trial (subject01_static.trc) the
// subject also wears epicondyle and malleolus markers; each joint centre, the midpoint of its
// pair, is expressed in the triad of the segment's three tracking markers and rebuilt from that
// triad in the walking trial, which has no such markers. Thigh, shank and foot masses from de
// Leva (1996), male, between the calibrated joint centres.
//   motus compamm examples/compamm/gait2354_calibrated.rhai --points tests/data/opensim/subject01_walk1.trc \
//       --mass 72.6 --grf tests/data/opensim/subject01_walk1_grf.mot
static_trial("../../tests/data/opensim/scale/subject01_static.trc");

let width = norm(R_ASIS - L_ASIS);
let mid_asis = (R_ASIS + L_ASIS) / 2.0;
let lateral = unit(R_ASIS - L_ASIS);                       // to the right
let up = unit(lateral ^ (mid_asis - V_Sacral));            // normal of the pelvis plane
let forward = unit(up ^ lateral);

fn hip(asis, lateral_sign, lateral, up, forward, width) {
    asis - up * (0.30 * width) - lateral * (lateral_sign * 0.14 * width) - forward * (0.22 * width)
}

point("RHipP", hip(R_ASIS, 1.0, lateral, up, forward, width));
point("LHipP", hip(L_ASIS, -1.0, lateral, up, forward, width));
point("PelvisP", (R_ASIS + L_ASIS + V_Sacral) / 3.0);

let rhip = hip(R_ASIS, 1.0, lateral, up, forward, width);
let lhip = hip(L_ASIS, -1.0, lateral, up, forward, width);
let rknee = calibrate("RKneeP", (R_Knee_Lat + R_Knee_Med) / 2, R_Thigh_Upper, R_Thigh_Front, R_Thigh_Rear);
let lknee = calibrate("LKneeP", (L_Knee_Lat + L_Knee_Med) / 2, L_Thigh_Upper, L_Thigh_Front, L_Thigh_Rear);
let rankle = calibrate("RAnkleP", (R_Ankle_Lat + R_Ankle_Med) / 2, R_Shank_Upper, R_Shank_Front, R_Shank_Rear);
let lankle = calibrate("LAnkleP", (L_Ankle_Lat + L_Ankle_Med) / 2, L_Shank_Upper, L_Shank_Front, L_Shank_Rear);
point("RKneeP", rknee);
point("LKneeP", lknee);
point("RAnkleP", rankle);
point("LAnkleP", lankle);
point("NeckP", (R_Acromium + L_Acromium) / 2.0);
point("RWristP", (R_Wrist_Med + R_Wrist_Lat) / 2.0);
point("LWristP", (L_Wrist_Med + L_Wrist_Lat) / 2.0);
point("HeadP", (R_Temple + L_Temple) / 2.0);

vector("PelvisUpV", up);
vector("RKneeV", unit((rhip - rknee) ^ (rankle - rknee)));

// Degrees of freedom from three points (dot product), signed by the cross product along the
// pelvis' lateral axis: knee flexion (0 = straight), hip flexion (thigh against the trunk line).
let neck = (R_Acromium + L_Acromium) / 2.0;
dof("RKneeFlexion", PI() - angle(rhip, rknee, rankle));
dof("LKneeFlexion", PI() - angle(lhip, lknee, lankle));
dof("RHipFlexion", signed_angle(rhip + (mid_asis - neck), rhip, rknee, lateral));
dof("LHipFlexion", signed_angle(lhip + (mid_asis - neck), lhip, lknee, lateral));

element("Pelvis", "RHipP", "LHipP");
element("RThigh", "RHipP", "RKneeP");
element("LThigh", "LHipP", "LKneeP");
element("RShank", "RKneeP", "RAnkleP");
element("LShank", "LKneeP", "LAnkleP");
element("RFoot", "R_Heel", "R_Toe_Tip");
element("LFoot", "L_Heel", "L_Toe_Tip");
element("Trunk", "PelvisP", "NeckP");
element("Shoulders", "R_Acromium", "L_Acromium");
element("RUpperArm", "R_Acromium", "R_Elbow");
element("LUpperArm", "L_Acromium", "L_Elbow");
element("RForearm", "R_Elbow", "RWristP");
element("LForearm", "L_Elbow", "LWristP");
element("Head", "NeckP", "HeadP");

// ---------------------------------------------------------------------------------------
// The multibody model (the COMPAMM paper figures 3-5) for the kinematic simulation and the inverse
// dynamics: 12 rigid bodies, 21 degrees of freedom. Cardan hips (flexion about the pelvis'
// lateral axis, then abduction about the thigh's frontal axis), revolute knees about the pelvis'
// lateral axis as measured (the thigh and shank keep their angles to it within 2.5 degrees
// over the trial, better than the thigh or shank marker planes), Cardan ankles (the knee axis in the shank, the foot's long axis),
// a Cardan lumbar joint at the pelvis centroid, head and arms swinging about the shoulders'
// line; the pelvis floats. Masses, centres of mass and radii of gyration: de Leva (1996),
// adjustments of Zatsiorsky-Seluyanov's parameters, male; the arm is one body (upper arm,
// forearm and hand).

let trunk_lateral = unit(R_Acromium - L_Acromium);
let rknee_axis = lateral;
let lknee_axis = lateral;
vector("PelvisLatV", lateral);
vector("TrunkLatV", trunk_lateral);
vector("TrunkFrontV", unit(trunk_lateral ^ (neck - (R_ASIS + L_ASIS + V_Sacral) / 3.0)));
vector("RKneeAxisV", rknee_axis);
vector("LKneeAxisV", lknee_axis);
vector("RThighFrontV", unit(rknee_axis ^ (rhip - rknee)));
vector("LThighFrontV", unit(lknee_axis ^ (lhip - lknee)));
vector("RFootV", unit(R_Toe_Tip - R_Heel));
vector("LFootV", unit(L_Toe_Tip - L_Heel));

element("Pelvis", ["PelvisP", "RHipP", "LHipP"], ["PelvisLatV"]);
element("Trunk", ["PelvisP", "NeckP", "R_Acromium", "L_Acromium"], ["TrunkLatV", "TrunkFrontV"]);
element("Head", ["NeckP", "HeadP", "Top_Head"], ["TrunkLatV"]);
element("RArm", ["R_Acromium", "RWristP"], ["TrunkLatV"]);
element("LArm", ["L_Acromium", "LWristP"], ["TrunkLatV"]);
element("RThigh", ["RHipP", "RKneeP"], ["RThighFrontV", "RKneeAxisV"]);
element("LThigh", ["LHipP", "LKneeP"], ["LThighFrontV", "LKneeAxisV"]);
element("RShank", ["RKneeP", "RAnkleP"], ["RKneeAxisV"]);
element("LShank", ["LKneeP", "LAnkleP"], ["LKneeAxisV"]);
element("RFoot", ["RAnkleP", "R_Heel", "R_Toe_Tip"], ["RFootV"]);
element("LFoot", ["LAnkleP", "L_Heel", "L_Toe_Tip"], ["LFootV"]);

floating("Pelvis");
cardan("Lumbar", "Pelvis", "Trunk", "PelvisP", "PelvisLatV", "TrunkFrontV");
revolute("Neck", "Trunk", "Head", "NeckP", "TrunkLatV");
revolute("RShoulder", "Trunk", "RArm", "R_Acromium", "TrunkLatV");
revolute("LShoulder", "Trunk", "LArm", "L_Acromium", "TrunkLatV");
cardan("RHip", "Pelvis", "RThigh", "RHipP", "PelvisLatV", "RThighFrontV");
cardan("LHip", "Pelvis", "LThigh", "LHipP", "PelvisLatV", "LThighFrontV");
revolute("RKnee", "RThigh", "RShank", "RKneeP", "RKneeAxisV");
revolute("LKnee", "LThigh", "LShank", "LKneeP", "LKneeAxisV");
cardan("RAnkle", "RShank", "RFoot", "RAnkleP", "RKneeAxisV", "RFootV");
cardan("LAnkle", "LShank", "LFoot", "LAnkleP", "LKneeAxisV", "LFootV");

// body(element, mass kg, centre of mass, long axis from, to, k_long, k_transverse)
let pelvis_c = (R_ASIS + L_ASIS + V_Sacral) / 3.0;
body("Pelvis", 0.1117 * BODY_MASS, (rhip + lhip + pelvis_c) / 3.0, lhip, rhip, 0.40, 0.40);
body("Trunk", 0.3229 * BODY_MASS, pelvis_c + (neck - pelvis_c) * 0.50, pelvis_c, neck, 0.17, 0.32);
body("Head", 0.0694 * BODY_MASS, (neck + Top_Head) / 2.0, neck, Top_Head, 0.26, 0.31);
body("RArm", 0.0494 * BODY_MASS, R_Acromium + ((R_Wrist_Med + R_Wrist_Lat) / 2.0 - R_Acromium) * 0.42, R_Acromium, (R_Wrist_Med + R_Wrist_Lat) / 2.0, 0.12, 0.30);
body("LArm", 0.0494 * BODY_MASS, L_Acromium + ((L_Wrist_Med + L_Wrist_Lat) / 2.0 - L_Acromium) * 0.42, L_Acromium, (L_Wrist_Med + L_Wrist_Lat) / 2.0, 0.12, 0.30);
de_leva("RThigh", "thigh", "male", rhip, rknee);
de_leva("LThigh", "thigh", "male", lhip, lknee);
de_leva("RShank", "shank", "male", rknee, rankle);
de_leva("LShank", "shank", "male", lknee, lankle);
de_leva("RFoot", "foot", "male", R_Heel, R_Toe_Tip);
de_leva("LFoot", "foot", "male", L_Heel, L_Toe_Tip);

// The pelvis' local frame conditioned as in the COMPAMM paper figure 6: the triangle's sides averaged
// over the trial (MeanLength), its height from the two other sides, the points placed about
// the centroid and the lateral axis along the hip line.
let a = MeanLength("RHipP", "LHipP");
let b = MeanLength("RHipP", "PelvisP");
let c = MeanLength("LHipP", "PelvisP");
let h = 0.5 * (sqrt(b * b - a * a / 4.0) + sqrt(c * c - a * a / 4.0));
local_point("Pelvis", "RHipP", a / 2.0, -h / 3.0, 0.0);
local_point("Pelvis", "LHipP", -a / 2.0, -h / 3.0, 0.0);
local_point("Pelvis", "PelvisP", 0.0, 2.0 * h / 3.0, 0.0);
local_vector("Pelvis", "PelvisLatV", 1.0, 0.0, 0.0);
