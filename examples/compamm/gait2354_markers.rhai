// A whole-body point model from the marker set of OpenSim's Gait2354 walking trial
// (subject01_walk1.trc), after the COMPAMM paper: derived joint points, segment vectors and rigid
// elements whose lengths are made constant.
//   motus compamm examples/compamm/gait2354_markers.rhai --points tests/data/opensim/subject01_walk1.trc
//
// Pelvis frame from the ASIS and sacral markers; hip centres by Bell et al. (1990): 30 % of the
// inter-ASIS distance distal, 14 % medial, 22 % posterior from each ASIS. Knees and ankles have
// no markers in this set: the knee is taken 2/3 of the way from the hip centre toward the
// upper shank marker, the ankle midway between the heel and the superior midfoot marker.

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
point("RKneeP", rhip + (R_Shank_Upper - rhip) * (2.0 / 3.0));
point("LKneeP", lhip + (L_Shank_Upper - lhip) * (2.0 / 3.0));
point("RAnkleP", (R_Heel + R_Midfoot_Sup) / 2.0);
point("LAnkleP", (L_Heel + L_Midfoot_Sup) / 2.0);
point("NeckP", (R_Acromium + L_Acromium) / 2.0);
point("RWristP", (R_Wrist_Med + R_Wrist_Lat) / 2.0);
point("LWristP", (L_Wrist_Med + L_Wrist_Lat) / 2.0);
point("HeadP", (R_Temple + L_Temple) / 2.0);

vector("PelvisUpV", up);
vector("RKneeV", unit((rhip - (rhip + (R_Shank_Upper - rhip) * (2.0 / 3.0))) ^ ((R_Heel + R_Midfoot_Sup) / 2.0 - (rhip + (R_Shank_Upper - rhip) * (2.0 / 3.0)))));

// Degrees of freedom from three points (dot product), signed by the cross product along the
// pelvis' lateral axis: knee flexion (0 = straight), hip flexion (thigh against the trunk line).
let rknee = rhip + (R_Shank_Upper - rhip) * (2.0 / 3.0);
let lknee = lhip + (L_Shank_Upper - lhip) * (2.0 / 3.0);
let rankle = (R_Heel + R_Midfoot_Sup) / 2.0;
let lankle = (L_Heel + L_Midfoot_Sup) / 2.0;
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
body("RThigh", 0.1416 * BODY_MASS, rhip + (rknee - rhip) * 0.4095, rhip, rknee, 0.149, 0.329);
body("LThigh", 0.1416 * BODY_MASS, lhip + (lknee - lhip) * 0.4095, lhip, lknee, 0.149, 0.329);
body("RShank", 0.0433 * BODY_MASS, rknee + (rankle - rknee) * 0.4459, rknee, rankle, 0.103, 0.255);
body("LShank", 0.0433 * BODY_MASS, lknee + (lankle - lknee) * 0.4459, lknee, lankle, 0.103, 0.255);
body("RFoot", 0.0137 * BODY_MASS, R_Heel + (R_Toe_Tip - R_Heel) * 0.4415, R_Heel, R_Toe_Tip, 0.124, 0.257);
body("LFoot", 0.0137 * BODY_MASS, L_Heel + (L_Toe_Tip - L_Heel) * 0.4415, L_Heel, L_Toe_Tip, 0.124, 0.257);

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
