//! The personalised predictions' section of `study.md` (the paper's Fig. 7): the linear pour
//! solved for each subject at the nominal base pose, and again with the person nearer the table,
//! where the glass's optimum lies inside the table's edge margin and so differs in x too.

use std::fmt::Write as _;
use std::path::Path;

use assist_scenario::MethodConfig;

use crate::bounds::{bound_rows, BoundRow};
use crate::report::{load, picture_files, PERSONALISED_SUBJECTS};
use crate::study::{personalised, Personalised};
use crate::StudyError;

/// How much nearer the table the person stands in the second table, m (along the table frame's
/// +x, the person facing it). At the nominal pose the glass ends at the edge margin's bound
/// (x = −0.520) for every subject; from 0.15 m nearer its x is interior for most.
pub const NEARER_M: f64 = 0.2;

/// Solves the personalised predictions at the nominal pose and [`NEARER_M`] nearer, appends both
/// tables (metrics and the glass position in the table frame, m) to `md`, writes the nominal
/// pose's pictures into `out`, and returns every solution's active bounds.
pub(crate) fn personalised_section(
    calibration: &Path,
    out: &Path,
    config: &MethodConfig,
    md: &mut String,
    files: &mut Vec<String>,
) -> Result<Vec<BoundRow>, StudyError> {
    let linear = load(calibration, "linear_pour")?;
    let glass = linear.intervened_objects()[0];
    let mut bounds = Vec::new();
    *md += "\n## Personalised predictions (linear pour, coupled, nominal base pose)\n\nThe glass is rotationally symmetric, so only its position is reported. A weak joint's static effort is its torque relative to its capacity, and at weak leg joints (weak_left_leg_cane: left knee and hip at 0.3) it includes the feet's share of the body weight (`shared/ergonomics/src/stance.rs`); for the other subjects it is the hand load's alone, as in the paper.\n\n";
    let mut cases = personalised(&linear, &PERSONALISED_SUBJECTS, calibration, config, 0.0)?;
    *md += &table(&cases, glass);
    for c in &mut cases {
        let stem = format!("personalised_{}", c.subject);
        let title = format!("linear pour, {}", c.subject);
        picture_files(out, &stem, &title, &c.scenario, &c.outcome.solver, files)?;
        bounds.extend(bound_rows(
            "linear_pour, nominal pose",
            &c.subject,
            &mut c.outcome.solver,
        )?);
    }
    let mut nearer = personalised(&linear, &PERSONALISED_SUBJECTS, calibration, config, NEARER_M)?;
    let _ = write!(
        md,
        "\nThe same with the person {NEARER_M} m nearer the table (the pelvis moved along +x): the \
         glass's table-edge bound (x ≥ −0.520) no longer binds for every subject, so the \
         interventions differ in x as well as y.\n\n"
    );
    *md += &table(&nearer, glass);
    *md += &differences(&cases, &nearer, glass);
    for c in &mut nearer {
        let case = format!("linear_pour, {NEARER_M} m nearer");
        bounds.extend(bound_rows(&case, &c.subject, &mut c.outcome.solver)?);
    }
    Ok(bounds)
}

/// The Markdown table of the subjects' metrics and glass positions (table frame, m).
fn table(cases: &[Personalised], glass: usize) -> String {
    let mut s = String::from(
        "| subject | REBA − 1 | static effort | spine loading | limit violation | glass x | glass y | feasible |\n|---|---|---|---|---|---|---|---|\n",
    );
    for c in cases {
        let g = glass_at(c, glass);
        let [a, b, sl, v] = c.metrics.values();
        let _ = writeln!(
            s,
            "| {} | {a:.2} | {b:.3} | {sl:.3} | {v:.3} | {:.3} | {:.3} | {} |",
            c.subject, g.x, g.y, c.outcome.feasible
        );
    }
    s
}

/// The glass's position (table frame, m) at its first linked keyframe.
fn glass_at(c: &Personalised, glass: usize) -> nalgebra::Vector3<f64> {
    let k = c.scenario.linked_keyframes(glass)[0];
    c.outcome.solver.states()[k].objects[glass].translation.vector
}

/// How far apart the subjects' glass positions lie at each pose (the largest pairwise difference
/// in x and in y, m, with the subjects that span it).
fn differences(nominal: &[Personalised], nearer: &[Personalised], glass: usize) -> String {
    let span = |cases: &[Personalised], axis: usize| {
        let v: Vec<(f64, &str)> = cases
            .iter()
            .map(|c| (glass_at(c, glass)[axis], c.subject.as_str()))
            .collect();
        let lo = v.iter().min_by(|a, b| a.0.total_cmp(&b.0)).expect("subjects");
        let hi = v.iter().max_by(|a, b| a.0.total_cmp(&b.0)).expect("subjects");
        format!(
            "{:.3} m ({} {:.3} to {} {:.3})",
            hi.0 - lo.0,
            lo.1,
            lo.0,
            hi.1,
            hi.0
        )
    };
    format!(
        "\nSpread of the glass position over the subjects: nominal pose x {}, y {}; {NEARER_M} m \
         nearer x {}, y {}. Which bounds hold the glass where it is: \"Active bounds\" below.\n",
        span(nominal, 0),
        span(nominal, 1),
        span(nearer, 0),
        span(nearer, 1)
    )
}
