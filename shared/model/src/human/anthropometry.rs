//! de Leva (1996) segment parameters ("Adjustments to Zatsiorsky–Seluyanov's segment inertia
//! parameters", J Biomech 29(9):1223–1230, Table 4), as gathered in
//! `../shared/reference/human-kinect-reba.md` §3.1.
//!
//! Lengths are of the reference subjects (male 1741 mm / 73.0 kg, female 1735 mm / 61.99 kg) and are
//! scaled by stature; masses are fractions of body mass; the centre of mass is a fraction of the
//! length from the first-named (proximal) endpoint; radii of gyration are fractions of the length
//! about the sagittal (x, anteroposterior), transverse (y, mediolateral) and longitudinal axes.

use serde::Deserialize;

/// Sex of the subject, selecting de Leva's table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sex {
    /// de Leva male reference (1741 mm, 73.0 kg).
    Male,
    /// de Leva female reference (1735 mm, 61.99 kg).
    Female,
}

impl Sex {
    /// Stature of de Leva's reference subject, m.
    pub fn reference_stature_m(self) -> f64 {
        match self {
            Sex::Male => 1.741,
            Sex::Female => 1.735,
        }
    }

    /// Lowercase name.
    pub fn as_str(self) -> &'static str {
        match self {
            Sex::Male => "male",
            Sex::Female => "female",
        }
    }
}

/// One segment row of de Leva's Table 4.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Length of the reference subject, m.
    pub length_m: f64,
    /// Mass as a fraction of body mass (renormalised so that the body sums to 1).
    pub mass_fraction: f64,
    /// Centre of mass from the proximal endpoint, fraction of the length.
    pub com_fraction: f64,
    /// Radius of gyration about the sagittal (anteroposterior) axis, fraction of the length.
    pub r_sagittal: f64,
    /// Radius of gyration about the transverse (mediolateral) axis, fraction of the length.
    pub r_transverse: f64,
    /// Radius of gyration about the longitudinal axis, fraction of the length.
    pub r_longitudinal: f64,
}

/// The segments the human model uses. Head and upper trunk use de Leva's alternate rows measured from
/// C7 (CERV), so that the trunk tiles MIDH → C7 → vertex; masses are those of the main rows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentTable {
    /// VERT–CERV ("Head 2"; head and neck), mass of "Head".
    pub head: Segment,
    /// CERV–XYPH ("Upper trunk 2"), mass of "Upper trunk".
    pub upper_trunk: Segment,
    /// XYPH–OMPH.
    pub middle_trunk: Segment,
    /// OMPH–MIDH (proximal endpoint OMPH).
    pub lower_trunk: Segment,
    /// SUPR–XYPH length, which places the sternoclavicular joints below C7.
    pub upper_trunk_suprasternale_m: f64,
    /// VERT–MIDG length, which places the C1/head joint above C7.
    pub head_vertex_to_gonion_m: f64,
    /// SJC–EJC.
    pub upper_arm: Segment,
    /// EJC–WJC.
    pub forearm: Segment,
    /// WJC–MET3.
    pub hand: Segment,
    /// WJC–DAC3 length (wrist to fingertip).
    pub hand_to_fingertip_m: f64,
    /// HJC–KJC.
    pub thigh: Segment,
    /// KJC–LMAL ("Shank 2").
    pub shank: Segment,
    /// HEEL–TTIP.
    pub foot: Segment,
}

const fn seg(length_mm: f64, mass_pct: f64, com_pct: f64, rs: f64, rt: f64, rl: f64) -> Segment {
    Segment {
        length_m: length_mm / 1000.0,
        mass_fraction: mass_pct / 100.0,
        com_fraction: com_pct / 100.0,
        r_sagittal: rs,
        r_transverse: rt,
        r_longitudinal: rl,
    }
}

const MALE: SegmentTable = SegmentTable {
    head: seg(242.9, 6.94, 50.02, 0.303, 0.315, 0.261),
    upper_trunk: seg(242.1, 15.96, 50.66, 0.505, 0.320, 0.465),
    middle_trunk: seg(215.5, 16.33, 45.02, 0.482, 0.383, 0.468),
    lower_trunk: seg(145.7, 11.17, 61.15, 0.615, 0.551, 0.587),
    upper_trunk_suprasternale_m: 0.1707,
    head_vertex_to_gonion_m: 0.2033,
    upper_arm: seg(281.7, 2.71, 57.72, 0.285, 0.269, 0.158),
    forearm: seg(268.9, 1.62, 45.74, 0.276, 0.265, 0.121),
    hand: seg(86.2, 0.61, 79.00, 0.628, 0.513, 0.401),
    hand_to_fingertip_m: 0.1879,
    thigh: seg(422.2, 14.16, 40.95, 0.329, 0.329, 0.149),
    shank: seg(434.0, 4.33, 44.59, 0.255, 0.249, 0.103),
    foot: seg(258.1, 1.37, 44.15, 0.257, 0.245, 0.124),
};

const FEMALE: SegmentTable = SegmentTable {
    head: seg(243.7, 6.68, 48.41, 0.271, 0.295, 0.261),
    upper_trunk: seg(228.0, 15.45, 50.50, 0.466, 0.314, 0.449),
    middle_trunk: seg(205.3, 14.65, 45.12, 0.433, 0.354, 0.415),
    lower_trunk: seg(181.5, 12.47, 49.20, 0.433, 0.402, 0.444),
    upper_trunk_suprasternale_m: 0.1425,
    head_vertex_to_gonion_m: 0.2002,
    upper_arm: seg(275.1, 2.55, 57.54, 0.278, 0.260, 0.148),
    forearm: seg(264.3, 1.38, 45.59, 0.261, 0.257, 0.094),
    hand: seg(78.0, 0.56, 74.74, 0.531, 0.454, 0.335),
    hand_to_fingertip_m: 0.1701,
    thigh: seg(368.5, 14.78, 36.12, 0.369, 0.364, 0.162),
    shank: seg(432.3, 4.81, 44.16, 0.271, 0.267, 0.093),
    foot: seg(228.3, 1.29, 40.14, 0.299, 0.279, 0.139),
};

impl SegmentTable {
    /// de Leva's table for `sex`, with masses renormalised to sum to exactly 1.
    pub fn de_leva(sex: Sex) -> Self {
        let mut t = match sex {
            Sex::Male => MALE,
            Sex::Female => FEMALE,
        };
        let total = t.head.mass_fraction
            + t.upper_trunk.mass_fraction
            + t.middle_trunk.mass_fraction
            + t.lower_trunk.mass_fraction
            + 2.0
                * (t.upper_arm.mass_fraction
                    + t.forearm.mass_fraction
                    + t.hand.mass_fraction
                    + t.thigh.mass_fraction
                    + t.shank.mass_fraction
                    + t.foot.mass_fraction);
        for s in [
            &mut t.head,
            &mut t.upper_trunk,
            &mut t.middle_trunk,
            &mut t.lower_trunk,
            &mut t.upper_arm,
            &mut t.forearm,
            &mut t.hand,
            &mut t.thigh,
            &mut t.shank,
            &mut t.foot,
        ] {
            s.mass_fraction /= total;
        }
        t
    }
}
