// A whole-body point model from the marker set of OpenSim's Gait2354 walking trial
// (subject01_walk1.trc), after seed 003: derived joint points, segment vectors and rigid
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
