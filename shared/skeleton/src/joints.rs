//! The 32 Azure Kinect body-tracking joints (K4ABT order) and their documented parents (the SDK docs'
//! table, not the samples' `bone_list`, whose face bones and pair order differ).

/// Joints per body.
pub const JOINT_COUNT: usize = 32;

/// Joint names in index order, as the offline_processor writes them.
pub const JOINT_NAMES: [&str; JOINT_COUNT] = [
    "PELVIS",
    "SPINE_NAVEL",
    "SPINE_CHEST",
    "NECK",
    "CLAVICLE_LEFT",
    "SHOULDER_LEFT",
    "ELBOW_LEFT",
    "WRIST_LEFT",
    "HAND_LEFT",
    "HANDTIP_LEFT",
    "THUMB_LEFT",
    "CLAVICLE_RIGHT",
    "SHOULDER_RIGHT",
    "ELBOW_RIGHT",
    "WRIST_RIGHT",
    "HAND_RIGHT",
    "HANDTIP_RIGHT",
    "THUMB_RIGHT",
    "HIP_LEFT",
    "KNEE_LEFT",
    "ANKLE_LEFT",
    "FOOT_LEFT",
    "HIP_RIGHT",
    "KNEE_RIGHT",
    "ANKLE_RIGHT",
    "FOOT_RIGHT",
    "HEAD",
    "NOSE",
    "EYE_LEFT",
    "EAR_LEFT",
    "EYE_RIGHT",
    "EAR_RIGHT",
];

/// Parent index of each joint (`None` for the pelvis).
pub const PARENTS: [Option<usize>; JOINT_COUNT] = {
    const P: [i8; JOINT_COUNT] = [
        -1, 0, 1, 2, 2, 4, 5, 6, 7, 8, 7, 2, 11, 12, 13, 14, 15, 14, 0, 18, 19, 20, 0, 22, 23, 24, 3, 26, 26,
        26, 26, 26,
    ];
    let mut out = [None; JOINT_COUNT];
    let mut i = 0;
    while i < JOINT_COUNT {
        if P[i] >= 0 {
            out[i] = Some(P[i] as usize);
        }
        i += 1;
    }
    out
};

/// Index of a joint name.
pub fn joint_index(name: &str) -> Option<usize> {
    JOINT_NAMES.iter().position(|n| *n == name)
}
