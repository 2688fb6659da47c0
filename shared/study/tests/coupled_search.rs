//! Coupled's search (issue 23 item 4): it is never left with a higher c₂ than a heuristic whose
//! solution is feasible for its problem. On the linear pour's seeded samples 0–3 a solve started
//! from Average's solution ends higher in c₂ on sample 3 (by 0.011 %), so this fails unless the
//! heuristic's point itself is a candidate.

use std::path::PathBuf;

use assist_scenario::{Method, MethodConfig, Scenario};
use assist_study::study::compare_methods;

#[test]
fn coupled_ends_no_higher_in_c2_than_a_feasible_heuristic() {
    let cal = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../calibration");
    let scn = Scenario::load_named(&cal, "linear_pour").unwrap();
    let (results, _) = compare_methods(&scn, 4, 7, &MethodConfig::default(), &mut |_| {}).unwrap();
    for sample in 0..4 {
        let of = |m: Method| {
            results
                .iter()
                .find(|r| r.sample == sample && r.method == m)
                .unwrap()
        };
        let coupled = of(Method::Coupled);
        assert!(coupled.feasible, "sample {sample}");
        for h in [Method::First, Method::Average]
            .map(of)
            .iter()
            .filter(|h| h.feasible)
        {
            assert!(
                coupled.c2 <= h.c2,
                "sample {sample}: coupled {} (from {}) above {} {}",
                coupled.c2,
                coupled.start,
                h.method.name(),
                h.c2
            );
        }
    }
}
