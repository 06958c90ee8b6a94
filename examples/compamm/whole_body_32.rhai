// A whole-body model like the COMPAMM paper's (figures 3-5): 22 primary points, 32 rigid elements,
// 28 revolute joints, 3 Cardan joints (throat and ankles) and the floating pelvis; 40 driven
// degrees of freedom. Rotations of a member about itself use two coincident elements (the
// seed's RArmInt/RArmExt): shoulders and hips are three revolute joints in sequence
// (flexion, abduction, axial rotation), the lumbar spine likewise; massless intermediate
// elements carry the axes.
//   motus compamm examples/compamm/whole_body_32.rhai --points tests/data/opensim/subject01_walk1.trc \
//       --mass 72.6 --grf tests/data/opensim/subject01_walk1_grf.mot
//
// Primary points (22 markers of OpenSim's Gait2354 trial): R/L.ASIS, V.Sacral, R/L.Acromium,
// Sternum, R/L.Elbow, R/L.Wrist.Med, R/L.Wrist.Lat, R/L.Temple, R/L.Heel, R/L.Toe.Tip,
// R/L.Shank.Upper, R/L.Midfoot.Sup. Joint centres are derived: hips by Bell et al. (1990), the
// knee 2/3 of the way from the hip to the upper shank marker, the ankle between the heel and
// the midfoot, the toe joint at 75 % of heel to toe tip, the hand 8 cm beyond the wrist.
// Masses, centres of mass and radii of gyration: de Leva (1996), male.

let width = norm(R_ASIS - L_ASIS);
let mid_asis = (R_ASIS + L_ASIS) / 2.0;
let lateral = unit(R_ASIS - L_ASIS);
let up = unit(lateral ^ (mid_asis - V_Sacral));
let forward = unit(up ^ lateral);
fn hip(asis, side, lateral, up, forward, width) {
    asis - up * (0.30 * width) - lateral * (side * 0.14 * width) - forward * (0.22 * width)
}
let pelvis = (R_ASIS + L_ASIS + V_Sacral) / 3.0;
let neck = (R_Acromium + L_Acromium) / 2.0;
let head = (R_Temple + L_Temple) / 2.0;
let trunk_long = unit(neck - pelvis);
let trunk_lateral = unit(R_Acromium - L_Acromium);
let head_lateral = unit(R_Temple - L_Temple);
point("PelvisP", pelvis);
point("NeckP", neck);
point("HeadP", head);
point("HeadTopP", head + unit(head - neck) * 0.12);
vector("PelvisLatV", lateral);
vector("LumbarFrontV", unit(lateral ^ trunk_long));
vector("TrunkLongV", trunk_long);
vector("TrunkLatV", trunk_lateral);
vector("NeckFrontV", unit(trunk_lateral ^ unit(head - neck)));
vector("HeadLatV", head_lateral);

element("Pelvis", ["PelvisP", "RHipP", "LHipP"], ["PelvisLatV"]);
element("LumbarA", ["PelvisP"], ["PelvisLatV", "LumbarFrontV"]);
element("LumbarB", ["PelvisP"], ["LumbarFrontV", "TrunkLongV"]);
element("Thorax", ["PelvisP", "NeckP", "R_Acromium", "L_Acromium", "Sternum"], ["TrunkLongV", "TrunkLatV"]);
element("Neck", ["NeckP", "HeadP"], ["NeckFrontV", "HeadLatV"]);
element("Head", ["HeadP", "HeadTopP"], ["HeadLatV"]);
floating("Pelvis");
revolute("LumbarFlexion", "Pelvis", "LumbarA", "PelvisP", "PelvisLatV");
revolute("LumbarBending", "LumbarA", "LumbarB", "PelvisP", "LumbarFrontV");
revolute("LumbarRotation", "LumbarB", "Thorax", "PelvisP", "TrunkLongV");
cardan("Throat", "Thorax", "Neck", "NeckP", "TrunkLatV", "NeckFrontV");
revolute("HeadNod", "Neck", "Head", "HeadP", "HeadLatV");
body("Pelvis", 0.1117 * BODY_MASS, (pelvis + hip(R_ASIS, 1.0, lateral, up, forward, width) + hip(L_ASIS, -1.0, lateral, up, forward, width)) / 3.0, hip(L_ASIS, -1.0, lateral, up, forward, width), hip(R_ASIS, 1.0, lateral, up, forward, width), 0.40, 0.40);
body("Thorax", 0.3229 * BODY_MASS, pelvis + (neck - pelvis) * 0.50, pelvis, neck, 0.17, 0.32);
body("Neck", 0.0200 * BODY_MASS, (neck + head) / 2.0, neck, head, 0.20, 0.30);
body("Head", 0.0494 * BODY_MASS, head, neck, head + unit(head - neck) * 0.12, 0.26, 0.31);

for side in ["R", "L"] {
    let s = if side == "R" { 1.0 } else { -1.0 };
    let asis = if side == "R" { R_ASIS } else { L_ASIS };
    let acromion = if side == "R" { R_Acromium } else { L_Acromium };
    let elbow = if side == "R" { R_Elbow } else { L_Elbow };
    let wrist_med = if side == "R" { R_Wrist_Med } else { L_Wrist_Med };
    let wrist_lat = if side == "R" { R_Wrist_Lat } else { L_Wrist_Lat };
    let heel = if side == "R" { R_Heel } else { L_Heel };
    let toe = if side == "R" { R_Toe_Tip } else { L_Toe_Tip };
    let shank_upper = if side == "R" { R_Shank_Upper } else { L_Shank_Upper };
    let midfoot = if side == "R" { R_Midfoot_Sup } else { L_Midfoot_Sup };
    let toe_lat = if side == "R" { R_Toe_Lat } else { L_Toe_Lat };
    let toe_med = if side == "R" { R_Toe_Med } else { L_Toe_Med };
    let ac = if side == "R" { "R_Acromium" } else { "L_Acromium" };
    let el = if side == "R" { "R_Elbow" } else { "L_Elbow" };
    let he = if side == "R" { "R_Heel" } else { "L_Heel" };
    let to = if side == "R" { "R_Toe_Tip" } else { "L_Toe_Tip" };

    // Arm: shoulder flexion, abduction, rotation; elbow flexion; pronation; wrist flexion.
    let wrist = (wrist_med + wrist_lat) / 2.0;
    let arm_long = unit(elbow - acromion);
    let forearm_long = unit(wrist - elbow);
    let hand = wrist + forearm_long * 0.08;
    point(side + "WristP", wrist);
    point(side + "HandP", hand);
    vector(side + "ShoulderFrontV", unit(trunk_lateral ^ arm_long));
    vector(side + "ArmLongV", arm_long);
    vector(side + "ElbowV", unit(arm_long ^ forearm_long) * s);
    vector(side + "ForearmLongV", forearm_long);
    vector(side + "WristV", unit(wrist_lat - wrist_med));
    element(side + "Shoulder", [ac], ["TrunkLatV", side + "ShoulderFrontV"]);
    element(side + "ArmInt", [ac], [side + "ShoulderFrontV", side + "ArmLongV"]);
    element(side + "ArmExt", [ac, el], [side + "ArmLongV", side + "ElbowV"]);
    element(side + "ForearmInt", [el, side + "WristP"], [side + "ElbowV", side + "ForearmLongV"]);
    element(side + "ForearmExt", [el, side + "WristP"], [side + "ForearmLongV", side + "WristV"]);
    element(side + "Hand", [side + "WristP", side + "HandP"], [side + "WristV"]);
    revolute(side + "ShoulderFlexion", "Thorax", side + "Shoulder", ac, "TrunkLatV");
    revolute(side + "ShoulderAbduction", side + "Shoulder", side + "ArmInt", ac, side + "ShoulderFrontV");
    revolute(side + "ShoulderRotation", side + "ArmInt", side + "ArmExt", ac, side + "ArmLongV");
    revolute(side + "ElbowFlexion", side + "ArmExt", side + "ForearmInt", el, side + "ElbowV");
    revolute(side + "Pronation", side + "ForearmInt", side + "ForearmExt", el, side + "ForearmLongV");
    revolute(side + "WristFlexion", side + "ForearmExt", side + "Hand", side + "WristP", side + "WristV");
    body(side + "ArmExt", 0.0271 * BODY_MASS, acromion + (elbow - acromion) * 0.5772, acromion, elbow, 0.158, 0.285);
    body(side + "ForearmExt", 0.0162 * BODY_MASS, elbow + (wrist - elbow) * 0.4574, elbow, wrist, 0.121, 0.276);
    body(side + "Hand", 0.0061 * BODY_MASS, wrist + (hand - wrist) * 0.79, wrist, hand, 0.40, 0.60);

    // Leg: hip flexion, abduction, rotation; knee flexion; tibial rotation; Cardan ankle;
    // toe flexion.
    let hip_c = hip(asis, s, lateral, up, forward, width);
    let knee = hip_c + (shank_upper - hip_c) * (2.0 / 3.0);
    let ankle = (heel + midfoot) / 2.0;
    let mtp = heel + (toe - heel) * 0.75;
    let thigh_long = unit(knee - hip_c);
    let shank_long = unit(ankle - knee);
    point(side + "HipP", hip_c);
    point(side + "KneeP", knee);
    point(side + "AnkleP", ankle);
    point(side + "MtpP", mtp);
    vector(side + "HipFrontV", unit(lateral ^ thigh_long));
    vector(side + "ThighLongV", thigh_long);
    vector(side + "KneeV", lateral);
    vector(side + "ShankLongV", shank_long);
    vector(side + "AnkleV", unit(shank_long ^ (toe - heel)) * s);
    vector(side + "FootLongV", unit(toe - heel));
    vector(side + "MtpV", unit(toe_lat - toe_med) * s);
    element(side + "Hip", [side + "HipP"], ["PelvisLatV", side + "HipFrontV"]);
    element(side + "ThighInt", [side + "HipP"], [side + "HipFrontV", side + "ThighLongV"]);
    element(side + "ThighExt", [side + "HipP", side + "KneeP"], [side + "ThighLongV", side + "KneeV"]);
    element(side + "ShankInt", [side + "KneeP", side + "AnkleP"], [side + "KneeV", side + "ShankLongV"]);
    element(side + "ShankExt", [side + "KneeP", side + "AnkleP"], [side + "ShankLongV", side + "AnkleV"]);
    element(side + "Foot", [side + "AnkleP", he, side + "MtpP"], [side + "FootLongV", side + "MtpV"]);
    element(side + "Toes", [side + "MtpP", to], [side + "MtpV"]);
    revolute(side + "HipFlexion", "Pelvis", side + "Hip", side + "HipP", "PelvisLatV");
    revolute(side + "HipAbduction", side + "Hip", side + "ThighInt", side + "HipP", side + "HipFrontV");
    revolute(side + "HipRotation", side + "ThighInt", side + "ThighExt", side + "HipP", side + "ThighLongV");
    revolute(side + "KneeFlexion", side + "ThighExt", side + "ShankInt", side + "KneeP", side + "KneeV");
    revolute(side + "TibialRotation", side + "ShankInt", side + "ShankExt", side + "KneeP", side + "ShankLongV");
    cardan(side + "Ankle", side + "ShankExt", side + "Foot", side + "AnkleP", side + "AnkleV", side + "FootLongV");
    revolute(side + "ToeFlexion", side + "Foot", side + "Toes", side + "MtpP", side + "MtpV");
    body(side + "ThighExt", 0.1416 * BODY_MASS, hip_c + (knee - hip_c) * 0.4095, hip_c, knee, 0.149, 0.329);
    body(side + "ShankExt", 0.0433 * BODY_MASS, knee + (ankle - knee) * 0.4459, knee, ankle, 0.103, 0.255);
    body(side + "Foot", 0.0110 * BODY_MASS, heel + (mtp - heel) * 0.50, heel, mtp, 0.124, 0.257);
    body(side + "Toes", 0.0027 * BODY_MASS, (mtp + toe) / 2.0, mtp, toe, 0.20, 0.40);
}
