//! The interval rows active at the solutions, with their multipliers
//! ([`assist_tcc::solver::TccSolver::active_bounds`]): per method (sample 0 of each compared
//! scenario) and per subject (the personalised predictions), as `active_bounds.csv` and a
//! Markdown summary of the binding ones.

use std::fmt::Write as _;

use assist_tcc::solver::TccSolver;

use crate::StudyError;

/// Multipliers at or below this (cost per row unit) do not count as binding in the summary.
pub const BINDING_MULTIPLIER: f64 = 1e-6;

/// One active interval row of one solution.
#[derive(Debug, Clone)]
pub struct BoundRow {
    /// What was solved (scenario and pose).
    pub case: String,
    /// The method or the subject.
    pub who: String,
    /// The row block's name.
    pub block: String,
    /// The row within the block.
    pub row: usize,
    /// "lower" or "upper".
    pub side: &'static str,
    /// The row's value and its bound (row units: m, or a cosine).
    pub value: f64,
    pub bound: f64,
    /// > 0: the bound holds the cost back, by this rate per row unit.
    pub multiplier: f64,
}

/// The active interval rows of `solver`'s solution, labelled `case` and `who`.
pub fn bound_rows(case: &str, who: &str, solver: &mut TccSolver) -> Result<Vec<BoundRow>, StudyError> {
    let bounds = solver
        .active_bounds()
        .map_err(|e| StudyError::Solve(format!("{case}, {who}: the multipliers: {e}")))?;
    Ok(bounds
        .into_iter()
        .map(|b| BoundRow {
            case: case.to_owned(),
            who: who.to_owned(),
            block: b.block,
            row: b.row,
            side: if b.upper { "upper" } else { "lower" },
            value: b.value,
            bound: b.bound,
            multiplier: b.multiplier,
        })
        .collect())
}

/// `active_bounds.csv`: every active interval row.
pub fn csv(rows: &[BoundRow]) -> String {
    let mut s = String::from("case,who,block,row,side,value,bound,multiplier\n");
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},\"{}\",{},{},{:.6},{:.6},{:.6e}",
            r.case, r.who, r.block, r.row, r.side, r.value, r.bound, r.multiplier
        );
    }
    s
}

/// One line per solution: its binding bounds (multiplier above [`BINDING_MULTIPLIER`]), the
/// largest first, and how many active rows do not bind.
pub fn markdown(rows: &[BoundRow]) -> String {
    let mut s = String::from(
        "| case | method or subject | binding bounds (row: value at bound, multiplier), largest first | active, not binding |\n|---|---|---|---|\n",
    );
    let mut keys: Vec<(&str, &str)> = Vec::new();
    for r in rows {
        if !keys.contains(&(r.case.as_str(), r.who.as_str())) {
            keys.push((r.case.as_str(), r.who.as_str()));
        }
    }
    for (case, who) in keys {
        let mut binding: Vec<&BoundRow> = rows
            .iter()
            .filter(|r| r.case == case && r.who == who && r.multiplier > BINDING_MULTIPLIER)
            .collect();
        binding.sort_by(|a, b| b.multiplier.total_cmp(&a.multiplier));
        let loose = rows
            .iter()
            .filter(|r| r.case == case && r.who == who && r.multiplier <= BINDING_MULTIPLIER)
            .count();
        let listed: Vec<String> = binding
            .iter()
            .map(|r| {
                format!(
                    "{}[{}] {} {:.3}, {:.3}",
                    r.block, r.row, r.side, r.bound, r.multiplier
                )
            })
            .collect();
        let _ = writeln!(
            s,
            "| {case} | {who} | {} | {loose} |",
            if listed.is_empty() {
                "none".to_owned()
            } else {
                listed.join("; ")
            }
        );
    }
    s
}
