//! Tunables of the TCC iteration ([`crate::solver::TccSolver`]).

/// Tunables of the iteration. The defaults are what the tests and benches use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverConfig {
    /// Initial damping λ (dimensionless: it scales the metric W).
    pub lambda_initial: f64,
    /// Floor of λ.
    pub lambda_min: f64,
    /// λ above which the solve is reported as stalled.
    pub lambda_max: f64,
    /// Largest secondary step `‖α P g‖∞` (rad for joints, m for positions); α ≤ 1 (a full
    /// projected Newton step) in any case.
    pub max_secondary_step: f64,
    /// Largest primary step `‖Δx₁‖∞` (same units); longer steps are scaled down.
    pub max_primary_step: f64,
    /// Scale of the layout's metric added to the cost curvature in W (keeps W positive where the
    /// cost has no curvature: objects, robot joints without motion cost).
    pub metric_floor: f64,
    /// Halvings of α tried per iteration before the primary step alone is tried. While rows are
    /// violated the primary step alone is checked right after the first failed trial, and the
    /// halvings follow only if it passes.
    pub max_backtracks: usize,
    /// Relative cost change below which an iteration counts as stationary.
    pub cost_tolerance: f64,
    /// Consecutive stationary, feasible iterations that mean convergence.
    pub stationary_iterations: usize,
    /// Use the dense baseline of the normal equations instead of the sparse Cholesky (benchmarks).
    pub dense: bool,
    /// From a feasible point, correct the drift of the active rows after a trial step with a
    /// secondary part with one more solve through the same factor (no new factorisation) before
    /// judging the trial.
    pub second_order_correction: bool,
    /// When the interval rows resting at a bound that the cost pulls inwards are released (the
    /// module `release`).
    pub release: Release,
    /// How the two levels of the cost enter the step.
    pub hierarchy: Hierarchy,
}

/// How c₁ and c₂ enter the step ([`SolverConfig::hierarchy`]; both written out in the crate's
/// README).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hierarchy {
    /// `Δx = Δx₁ − α P (∇(w₁ c₁) + S ∇(w₂ c₂))` with `Δx₁ = J# e`: both levels of the cost
    /// projected into the null space of the active rows, c₂ selected before the projection.
    Projected,
    /// The paper's eq. 8, `Δx = J# (e + r) − α A P ∇(w₂ c₂)`: c₁ in the prediction term, its
    /// gradient re-projected into the rows' space (`r = −J H⁻¹ ∇(w₁ c₁)` on the active rows,
    /// clipped into their intervals: Rcs's task-interval reprojection), and the selection A
    /// applied after the projector P.
    Paper,
}

impl Hierarchy {
    /// Both, in the order the benches report them.
    pub const ALL: [Hierarchy; 2] = [Hierarchy::Projected, Hierarchy::Paper];

    /// The name in configuration files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Hierarchy::Projected => "projected",
            Hierarchy::Paper => "paper",
        }
    }

    /// Parses [`Self::name`].
    pub fn parse(name: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|h| h.name() == name)
            .ok_or_else(|| format!("unknown hierarchy {name:?} (expected \"projected\" or \"paper\")"))
    }
}

/// When rows resting at a bound are released ([`SolverConfig::release`]). Each iteration's first
/// step gives the multipliers that decide the set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Release {
    /// Decided afresh in every iteration and applied at once: every row at a bound is held for the
    /// first step, and if any is then released the step is recomputed (a second factorisation).
    Afresh,
    /// Carried from the last iteration (released before the first step while still at its bound),
    /// and a change applied at once: the step is recomputed when the set changes.
    AtOnce,
    /// Carried, and a change applied from the next iteration on: exactly one factorisation per
    /// iteration.
    NextIteration,
}

impl Default for SolverConfig {
    fn default() -> Self {
        Self {
            lambda_initial: 1e-2,
            lambda_min: 1e-6,
            lambda_max: 1e6,
            max_secondary_step: 0.1,
            max_primary_step: 0.5,
            metric_floor: 0.01,
            max_backtracks: 4,
            cost_tolerance: 1e-6,
            stationary_iterations: 3,
            dense: false,
            second_order_correction: true,
            release: Release::NextIteration,
            hierarchy: Hierarchy::Projected,
        }
    }
}
