//! REBA scoring: the hand-computed cases of the reference, every band boundary, and bad inputs.

use assist_ergonomics::reba::{
    legs_score, load_score, lower_arm_score, neck_score, score, trunk_score, upper_arm_score, wrist_score,
    Activity, ArmInputs, Coupling, RebaConfig, RebaError, RebaInputs, RiskLevel, Side,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn neutral_arm() -> ArmInputs {
    ArmInputs {
        elbow_flexion_deg: 80.0,
        ..ArmInputs::default()
    }
}

fn cfg() -> RebaConfig {
    RebaConfig::default()
}

#[test]
fn case_reba_1_all_neutral() {
    let inputs = RebaInputs {
        left: neutral_arm(),
        right: neutral_arm(),
        ..RebaInputs::default()
    };
    let r = score(&inputs, &cfg()).unwrap();
    assert_eq!(
        (r.trunk, r.neck, r.legs, r.table_a, r.load, r.score_a),
        (1, 1, 1, 1, 0, 1)
    );
    for arm in [r.left, r.right] {
        assert_eq!(
            (
                arm.upper_arm,
                arm.lower_arm,
                arm.wrist,
                arm.table_b,
                arm.score_b,
                arm.table_c
            ),
            (1, 1, 1, 1, 1, 1)
        );
    }
    assert_eq!((r.coupling, r.table_c, r.activity, r.reba), (0, 1, 0, 1));
    assert_eq!((r.action_level, r.risk), (0, RiskLevel::Negligible));
}

#[test]
fn case_reba_9() {
    // Trunk 30° (3), neck 30° (2), legs bilateral with knee 40° (2) → Table A 5; 6 kg (+1) → A 6.
    // Upper arm 60° (3), elbow 40° (2), wrist 20° (2) → Table B 5; fair (+1) → B 6; C 8; static → 9.
    let arm = ArmInputs {
        upper_arm_flexion_deg: 60.0,
        elbow_flexion_deg: 40.0,
        wrist_flexion_deg: 20.0,
        ..ArmInputs::default()
    };
    let inputs = RebaInputs {
        trunk_flexion_deg: 30.0,
        neck_flexion_deg: 30.0,
        knee_flexion_deg: 40.0,
        left: arm,
        right: arm,
        load_kg: 6.0,
        coupling: Coupling::Fair,
        activity: Activity {
            static_posture: true,
            ..Activity::default()
        },
        ..RebaInputs::default()
    };
    let r = score(&inputs, &cfg()).unwrap();
    assert_eq!(
        (r.trunk, r.neck, r.legs, r.table_a, r.load, r.score_a),
        (3, 2, 2, 5, 1, 6)
    );
    let b = r.worse_arm();
    assert_eq!(
        (b.upper_arm, b.lower_arm, b.wrist, b.table_b, b.score_b),
        (3, 2, 2, 5, 6)
    );
    assert_eq!((r.table_c, r.activity, r.reba), (8, 1, 9));
    assert_eq!((r.action_level, r.risk), (3, RiskLevel::High));
}

#[test]
fn case_reba_15_maximum() {
    let arm = ArmInputs {
        upper_arm_flexion_deg: 120.0,
        abducted_or_rotated: true,
        shoulder_raised: true,
        arm_supported: false,
        elbow_flexion_deg: 130.0,
        wrist_flexion_deg: -40.0,
        wrist_deviated_or_twisted: true,
    };
    let inputs = RebaInputs {
        trunk_flexion_deg: 80.0,
        trunk_twisted: true,
        trunk_side_bent: true,
        neck_flexion_deg: -30.0,
        neck_twisted: true,
        neck_side_bent: true,
        sitting: false,
        bilateral_support: false,
        knee_flexion_deg: 90.0,
        left: arm,
        right: arm,
        load_kg: 25.0,
        shock: true,
        coupling: Coupling::Unacceptable,
        activity: Activity {
            static_posture: true,
            repeated: true,
            rapid_changes: true,
        },
    };
    let r = score(&inputs, &cfg()).unwrap();
    assert_eq!(
        (r.trunk, r.neck, r.legs, r.table_a, r.load, r.score_a),
        (5, 3, 4, 9, 3, 12)
    );
    let b = r.worse_arm();
    assert_eq!(
        (b.upper_arm, b.lower_arm, b.wrist, b.table_b, b.score_b),
        (6, 2, 3, 9, 12)
    );
    assert_eq!((r.table_c, r.activity, r.reba), (12, 3, 15));
    assert_eq!((r.action_level, r.risk), (4, RiskLevel::VeryHigh));
    assert_eq!(r.risk.text(), "very high risk: action necessary now");
}

#[test]
fn trunk_boundaries() {
    let tol = cfg().trunk_upright_tolerance_deg;
    assert_eq!(tol, 5.0);
    for (deg, expected) in [
        (0.0, 1),
        (5.0, 1),
        (-5.0, 1),
        (5.01, 2),
        (-5.01, 2),
        (20.0, 2),
        (-20.0, 2),
        (20.01, 3),
        (-20.01, 3),
        (-90.0, 3),
        (60.0, 3),
        (60.01, 4),
        (120.0, 4),
    ] {
        assert_eq!(trunk_score(deg, false, tol), expected, "trunk {deg}°");
    }
    assert_eq!(
        trunk_score(0.5, false, 0.0),
        2,
        "zero tolerance: only exactly 0° is upright"
    );
    assert_eq!(trunk_score(0.0, true, tol), 2);
    assert_eq!(trunk_score(61.0, true, tol), 5);
}

#[test]
fn neck_boundaries() {
    let tol = cfg().neck_extension_tolerance_deg;
    for (deg, expected) in [(0.0, 1), (20.0, 1), (20.01, 2), (-5.0, 1), (-5.01, 2), (-30.0, 2)] {
        assert_eq!(neck_score(deg, false, tol), expected, "neck {deg}°");
    }
    assert_eq!(
        neck_score(-0.01, false, 0.0),
        2,
        "any extension scores 2 without tolerance"
    );
    assert_eq!(neck_score(21.0, true, tol), 3);
}

#[test]
fn upper_arm_boundaries() {
    for (deg, expected) in [
        (0.0, 1),
        (20.0, 1),
        (-20.0, 1),
        (20.01, 2),
        (-20.01, 2),
        (-60.0, 2),
        (45.0, 2),
        (45.01, 3),
        (90.0, 3),
        (90.01, 4),
        (170.0, 4),
    ] {
        assert_eq!(
            upper_arm_score(deg, false, false, false),
            expected,
            "upper arm {deg}°"
        );
    }
    assert_eq!(upper_arm_score(100.0, true, true, false), 6);
    assert_eq!(upper_arm_score(100.0, true, false, true), 4);
    assert_eq!(
        upper_arm_score(0.0, false, false, true),
        1,
        "floor at 1 after the −1"
    );
}

#[test]
fn lower_arm_wrist_knee_and_load_boundaries() {
    for (deg, expected) in [
        (0.0, 2),
        (59.99, 2),
        (60.0, 1),
        (80.0, 1),
        (100.0, 1),
        (100.01, 2),
        (-5.0, 2),
    ] {
        assert_eq!(lower_arm_score(deg), expected, "elbow {deg}°");
    }
    for (deg, expected) in [(0.0, 1), (15.0, 1), (-15.0, 1), (15.01, 2), (-15.01, 2)] {
        assert_eq!(wrist_score(deg, false), expected, "wrist {deg}°");
    }
    assert_eq!(wrist_score(30.0, true), 3);
    // Standing on both feet: +1 for [30°, 60°], +2 beyond 60°.
    for (deg, expected) in [(0.0, 1), (29.99, 1), (30.0, 2), (60.0, 2), (60.01, 3)] {
        assert_eq!(legs_score(false, true, deg), expected, "knee {deg}°");
    }
    assert_eq!(legs_score(false, false, 90.0), 4, "one-leg stance, knee > 60°");
    // Sitting: no knee addition, whatever the knee.
    for deg in [0.0, 30.0, 60.0, 90.0] {
        assert_eq!(legs_score(true, false, deg), 1, "sitting, knee {deg}°");
    }
    for (kg, expected) in [(0.0, 0), (4.99, 0), (5.0, 1), (10.0, 1), (10.01, 2)] {
        assert_eq!(load_score(kg, false), expected, "load {kg} kg");
    }
    assert_eq!(load_score(11.0, true), 3);
}

#[test]
fn worse_side_and_risk_levels() {
    let inputs = RebaInputs {
        left: ArmInputs {
            upper_arm_flexion_deg: 100.0,
            ..neutral_arm()
        },
        right: neutral_arm(),
        ..RebaInputs::default()
    };
    let r = score(&inputs, &cfg()).unwrap();
    assert_eq!(r.worse_side, Side::Left);
    assert_eq!((r.left.upper_arm, r.right.upper_arm), (4, 1));
    assert_eq!(r.table_c, r.left.table_c);
    for (reba, level) in [
        (1, 0),
        (2, 1),
        (3, 1),
        (4, 2),
        (7, 2),
        (8, 3),
        (10, 3),
        (11, 4),
        (15, 4),
    ] {
        assert_eq!(RiskLevel::from_reba(reba).action_level(), level, "REBA {reba}");
    }
}

/// Sets one numeric input.
type Setter = fn(&mut RebaInputs, f64);

#[test]
fn nan_and_infinite_inputs_are_errors_naming_the_input() {
    let base = RebaInputs::default();
    let cases: [(&str, Setter); 10] = [
        ("trunk_flexion_deg", |i, v| i.trunk_flexion_deg = v),
        ("neck_flexion_deg", |i, v| i.neck_flexion_deg = v),
        ("knee_flexion_deg", |i, v| i.knee_flexion_deg = v),
        ("left.upper_arm_flexion_deg", |i, v| {
            i.left.upper_arm_flexion_deg = v
        }),
        ("left.elbow_flexion_deg", |i, v| i.left.elbow_flexion_deg = v),
        ("left.wrist_flexion_deg", |i, v| i.left.wrist_flexion_deg = v),
        ("right.upper_arm_flexion_deg", |i, v| {
            i.right.upper_arm_flexion_deg = v
        }),
        ("right.elbow_flexion_deg", |i, v| i.right.elbow_flexion_deg = v),
        ("right.wrist_flexion_deg", |i, v| i.right.wrist_flexion_deg = v),
        ("load_kg", |i, v| i.load_kg = v),
    ];
    for (name, set) in cases {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut i = base;
            set(&mut i, bad);
            match score(&i, &cfg()) {
                Err(RebaError::NonFinite { input, .. }) => assert_eq!(input, name),
                other => panic!("{name} = {bad}: {other:?}"),
            }
        }
    }
    let e = score(
        &RebaInputs {
            trunk_flexion_deg: f64::NAN,
            ..base
        },
        &cfg(),
    )
    .unwrap_err();
    assert_eq!(e.to_string(), "REBA input `trunk_flexion_deg` is not finite: NaN");
    assert_eq!(
        score(
            &RebaInputs {
                load_kg: -1.0,
                ..base
            },
            &cfg()
        ),
        Err(RebaError::NegativeLoad { value: -1.0 })
    );
    let bad = RebaConfig {
        trunk_twist_deg: f64::NAN,
        ..cfg()
    };
    assert!(matches!(
        score(&base, &bad),
        Err(RebaError::InvalidConfig {
            name: "trunk_twist_deg",
            ..
        })
    ));
    let bad = RebaConfig {
        trunk_upright_tolerance_deg: -1.0,
        ..cfg()
    };
    assert!(matches!(score(&base, &bad), Err(RebaError::InvalidConfig { .. })));
}

/// Any input at all: an error or a result whose every score is in its published range.
#[test]
fn random_inputs_never_panic_and_stay_in_range() {
    let mut rng = ChaCha8Rng::seed_from_u64(2000);
    let angle = |rng: &mut ChaCha8Rng| match rng.random_range(0..20) {
        0 => f64::NAN,
        1 => f64::INFINITY,
        2 => -1e300,
        _ => rng.random_range(-400.0..400.0),
    };
    let (mut ok, mut err) = (0, 0);
    for _ in 0..20_000 {
        let arm = |rng: &mut ChaCha8Rng| ArmInputs {
            upper_arm_flexion_deg: angle(rng),
            abducted_or_rotated: rng.random(),
            shoulder_raised: rng.random(),
            arm_supported: rng.random(),
            elbow_flexion_deg: angle(rng),
            wrist_flexion_deg: angle(rng),
            wrist_deviated_or_twisted: rng.random(),
        };
        let coupling = [
            Coupling::Good,
            Coupling::Fair,
            Coupling::Poor,
            Coupling::Unacceptable,
        ][rng.random_range(0..4)];
        let inputs = RebaInputs {
            trunk_flexion_deg: angle(&mut rng),
            trunk_twisted: rng.random(),
            trunk_side_bent: rng.random(),
            neck_flexion_deg: angle(&mut rng),
            neck_twisted: rng.random(),
            neck_side_bent: rng.random(),
            sitting: rng.random(),
            bilateral_support: rng.random(),
            knee_flexion_deg: angle(&mut rng),
            left: arm(&mut rng),
            right: arm(&mut rng),
            load_kg: angle(&mut rng) / 10.0,
            shock: rng.random(),
            coupling,
            activity: Activity {
                static_posture: rng.random(),
                repeated: rng.random(),
                rapid_changes: rng.random(),
            },
        };
        match score(&inputs, &cfg()) {
            Ok(r) => {
                ok += 1;
                assert!((1..=5).contains(&r.trunk) && (1..=3).contains(&r.neck) && (1..=4).contains(&r.legs));
                assert!((1..=9).contains(&r.table_a) && (1..=12).contains(&r.score_a));
                for a in [r.left, r.right] {
                    assert!((1..=6).contains(&a.upper_arm) && (1..=2).contains(&a.lower_arm));
                    assert!((1..=3).contains(&a.wrist) && (1..=9).contains(&a.table_b));
                    assert!((1..=12).contains(&a.score_b) && (1..=12).contains(&a.table_c));
                }
                assert!((1..=15).contains(&r.reba) && r.action_level <= 4);
                assert_eq!(r.score_a, r.table_a + r.load);
                assert_eq!(r.reba, r.table_c + r.activity);
            }
            Err(_) => err += 1,
        }
    }
    assert!(ok > 1000 && err > 1000, "ok {ok}, err {err}");
}
