//! Kinematics timings of the human model, written to `docs/bench/model.{json,md}`, next to
//! Pinocchio's C++ API (`scripts/pinocchio/bench_pin.cpp`) and its Python API
//! (`scripts/pinocchio/bench_pin.py`), both measured in the same `scripts/bench.sh` run.

use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use assist_model::{
    center_of_mass, forward_kinematics, frame_jacobian, gravity_torques, load_urdf_file, Data, FrameId,
    Model, RootJoint,
};
use assist_stats::{quantile_of, Spread};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};

const CALLS: usize = 100_000;
const REPEATS: usize = 9;

/// One timing: median, min and max, µs per call.
type Timing = (f64, f64, f64);

/// Pinocchio's C++ loop for FK + both hand Jacobians on a 39-DoF humanoid on this machine
/// (../shared/reference/solver-peers.md), µs: the reference of issue 2's goal.
const CPP_REFERENCE_US: f64 = 2.3;

/// Median and min/max of `REPEATS` runs of `CALLS` calls, µs per call.
fn time_us(mut f: impl FnMut(usize)) -> Timing {
    let runs: Vec<f64> = (0..REPEATS)
        .map(|_| {
            let start = Instant::now();
            for i in 0..CALLS {
                f(i);
            }
            start.elapsed().as_secs_f64() * 1e6 / CALLS as f64
        })
        .collect();
    let s = Spread::of(&runs);
    (s.median, s.min, s.max)
}

/// The operations of `scripts/pinocchio/bench_pin.cpp`'s JSON: ours' three, then two other ways
/// to FK + both hand Jacobians (the per-frame API; a free-flyer base).
const CPP_OPS: [&str; 5] = [
    "fk",
    "fk_two_hand_jacobians",
    "fk_gravity",
    "fk_two_hand_jacobians_per_frame_api",
    "fk_two_hand_jacobians_free_flyer",
];

/// Rounds of ours and Pinocchio's C++ bench, one after the other, when the C++ bench is given.
const ROUNDS: usize = 3;

/// Median, min and max of the operations' per-round figures (`[round][operation]`): median of the
/// rounds' medians, min and max over every repeat.
fn over_rounds<const N: usize>(rounds: &[[Timing; N]]) -> [Timing; N] {
    std::array::from_fn(|k| {
        let medians: Vec<f64> = rounds.iter().map(|r| r[k].0).collect();
        let lo = rounds.iter().map(|r| r[k].1).fold(f64::INFINITY, f64::min);
        let hi = rounds.iter().map(|r| r[k].2).fold(f64::NEG_INFINITY, f64::max);
        (quantile_of(&medians, 0.5), lo, hi)
    })
}

/// Times one round of ours ([`time_us`] each): FK, FK + both hand Jacobians (`hands`: right, left),
/// FK + gravity torques, cycling through the configurations `qs`.
fn time_ours(model: &Model, data: &mut Data, qs: &[Vec<f64>], hands: [FrameId; 2]) -> [Timing; 3] {
    let [right, left] = hands;
    let mut jr = data.jacobian_scratch.clone();
    let mut jl = data.jacobian_scratch.clone();
    let mut tau = vec![0.0; model.nq()];
    let fk = time_us(|i| {
        forward_kinematics(model, data, black_box(&qs[i % qs.len()])).expect("valid q");
        black_box(&data.t_world_joint);
    });
    let fk_jac = time_us(|i| {
        forward_kinematics(model, data, black_box(&qs[i % qs.len()])).expect("valid q");
        frame_jacobian(model, data, right, &mut jr);
        frame_jacobian(model, data, left, &mut jl);
        black_box((&jr, &jl));
    });
    let fk_grav = time_us(|i| {
        forward_kinematics(model, data, black_box(&qs[i % qs.len()])).expect("valid q");
        center_of_mass(model, data);
        gravity_torques(model, data, &mut tau);
        black_box(&tau);
    });
    [fk, fk_jac, fk_grav]
}

/// Runs Pinocchio's C++ bench `bin` once on `urdf`, its JSON written to `cpp_json`, and returns
/// its timings of [`CPP_OPS`].
fn cpp_round(bin: &Path, urdf: &Path, cpp_json: &Path) -> Result<[Timing; 5]> {
    let status = std::process::Command::new(bin)
        .arg(urdf)
        .arg(cpp_json)
        .stdout(std::process::Stdio::null())
        .status()
        .with_context(|| format!("running {}", bin.display()))?;
    anyhow::ensure!(status.success(), "{} failed", bin.display());
    let v: Value = serde_json::from_str(&std::fs::read_to_string(cpp_json)?)?;
    let op = |k: &str| -> Option<Timing> {
        Some((
            v[k]["median"].as_f64()?,
            v[k]["min"].as_f64()?,
            v[k]["max"].as_f64()?,
        ))
    };
    let got: Option<Vec<_>> = CPP_OPS.iter().map(|k| op(k)).collect();
    let got = got.with_context(|| format!("{}: not a bench_pin.cpp result", cpp_json.display()))?;
    Ok(std::array::from_fn(|k| got[k]))
}

/// The JSON file at `path`, if one is given.
fn read_json(path: Option<&Path>) -> Result<Option<Value>> {
    path.map(|p| {
        let text = std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
        serde_json::from_str(&text).with_context(|| format!("{}: not JSON", p.display()))
    })
    .transpose()
}

/// The rounds of ours and of Pinocchio's C++ bench (empty when it was not run).
struct Rounds {
    /// Ours per round: FK, FK + both hand Jacobians, FK + gravity.
    ours: Vec<[Timing; 3]>,
    /// Pinocchio's C++ per round, [`CPP_OPS`].
    cpp: Vec<[Timing; 5]>,
}

impl Rounds {
    /// Ours (operation `k`) over C++ (operation `c` of [`CPP_OPS`]): the median over rounds of the
    /// same round's ratio; `None` without C++ rounds.
    fn ratio(&self, k: usize, c: usize) -> Option<f64> {
        let r: Vec<f64> = self
            .ours
            .iter()
            .zip(&self.cpp)
            .map(|(o, p)| o[k].0 / p[c].0)
            .collect();
        assist_stats::quantile(&assist_stats::sorted(&r), 0.5)
    }
}

/// Runs the bench; `pinocchio_json` is the Python peer's result, `pinocchio_cpp_bin` the C++ peer
/// (`scripts/pinocchio/bench_pin.cpp`), run in [`ROUNDS`] rounds alternating with ours.
pub fn run(
    urdf: &Path,
    pinocchio_json: Option<&Path>,
    pinocchio_cpp_bin: Option<&Path>,
    out_dir: &Path,
) -> Result<()> {
    let model: Model = load_urdf_file(urdf, RootJoint::FloatingBase)?;
    let mut data = Data::new(&model);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let qs: Vec<Vec<f64>> = (0..64)
        .map(|_| model.random_configuration(|| rng.random::<f64>()))
        .collect();
    let hands = [model.frame_id("r_power_grasp")?, model.frame_id("l_power_grasp")?];
    let mut rounds = Rounds {
        ours: Vec::new(),
        cpp: Vec::new(),
    };
    let cpp_json = std::env::temp_dir().join(format!("assist-pin-cpp-{}.json", std::process::id()));
    for _ in 0..if pinocchio_cpp_bin.is_some() { ROUNDS } else { 1 } {
        if let Some(bin) = pinocchio_cpp_bin {
            rounds.cpp.push(cpp_round(bin, urdf, &cpp_json)?);
        }
        rounds.ours.push(time_ours(&model, &mut data, &qs, hands));
    }
    let _ = std::fs::remove_file(&cpp_json);
    let pin = read_json(pinocchio_json)?;
    let cpp = (!rounds.cpp.is_empty()).then(|| over_rounds(&rounds.cpp));
    let (mut md, entries) = table(urdf, &model, &rounds, pin.as_ref(), cpp);
    md += &goals(&model, &rounds, cpp);
    std::fs::create_dir_all(out_dir)?;
    let doc = json!({ "model": urdf.display().to_string(), "dof": model.nq(), "calls": CALLS, "repeats": REPEATS,
        "pinocchio": pin, "rounds": rounds.ours.len(),
        "pinocchio_cpp": cpp.map(|c| {
            let s = |(m, a, b): Timing| json!({ "median": m, "min": a, "max": b });
            json!({ "fk_two_hand_jacobians_per_frame_api": s(c[3]), "ours_over_per_frame_api": rounds.ratio(1, 3),
                "fk_two_hand_jacobians_free_flyer": s(c[4]), "ours_over_free_flyer": rounds.ratio(1, 4) })
        }),
        "cpp_reference_us": CPP_REFERENCE_US, "results": entries });
    std::fs::write(out_dir.join("model.json"), serde_json::to_string_pretty(&doc)?)?;
    std::fs::write(out_dir.join("model.md"), &md)?;
    print!("{md}");
    Ok(())
}

/// `model.md`'s heading and table of the operations (µs per call: ours, Pinocchio's C++ `cpp`
/// and Python `pin`, the ratios), and the table's entries of `model.json`.
fn table(
    urdf: &Path,
    model: &Model,
    rounds: &Rounds,
    pin: Option<&Value>,
    cpp: Option<[Timing; 5]>,
) -> (String, Vec<Value>) {
    let [fk, fk_jac, fk_grav] = over_rounds(&rounds.ours);
    let pin_us = |key: &str| pin.and_then(|v| v[key].as_f64());
    let cpp3 = cpp.map(|c| [c[0], c[1], c[2]]);
    let rows = [
        ("fk", "FK (all joints)", fk),
        ("fk_two_hand_jacobians", "FK + both hand Jacobians", fk_jac),
        ("fk_gravity", "FK + gravity torques", fk_grav),
    ];
    let mut md = format!(
        "# Human-model kinematics (`assist-models bench`)\n\nModel `{}`: {} DoF (floating base included), {} frames. \
         {CALLS} calls × {REPEATS} repeats per round, {} round(s), single thread; median of the rounds' medians \
         [min–max over every repeat] µs per call. Pinocchio {} in the same run: its C++ API (`scripts/pinocchio/bench_pin.cpp`, \
         the wheel's libraries, the same calls, repeats and 64 cycled random configurations, run as a process before ours \
         in each round; ours / C++ is the median of the rounds' ratios) and its Python API (best of 5, one configuration; \
         ~1 µs of Python overhead per returned Jacobian).\n\n\
         | operation | ours (µs) | Pinocchio C++ (µs) | ours / Pinocchio C++ | Pinocchio Python (µs) | ours / Pinocchio Python |\n\
         |---|---|---|---|---|---|\n",
        urdf.display(),
        model.nq(),
        model.frames.len(),
        rounds.ours.len(),
        pin.and_then(|v| v["version"].as_str()).unwrap_or("(not run)")
    );
    let mut entries = Vec::new();
    for (k, (key, label, (med, lo, hi))) in rows.into_iter().enumerate() {
        let (p, c) = (pin_us(key), cpp3.map(|c| c[k]));
        let ratio = rounds.ratio(k, k);
        md += &format!(
            "| {label} | {med:.2} [{lo:.2}–{hi:.2}] | {} | {} | {} | {} |\n",
            c.map_or("–".into(), |(m, a, b)| format!("{m:.2} [{a:.2}–{b:.2}]")),
            ratio.map_or("–".into(), |r| format!("{r:.2}")),
            p.map_or("–".into(), |v| format!("{v:.2}")),
            p.map_or("–".into(), |v| format!("{:.2}", med / v))
        );
        entries.push(
            json!({ "operation": key, "ours_us_median": med, "ours_us_min": lo, "ours_us_max": hi,
            "pinocchio_python_us": p,
            "pinocchio_cpp_us": c.map(|(m, a, b)| json!({ "median": m, "min": a, "max": b })),
            "ours_over_pinocchio_cpp": ratio }),
        );
    }
    (md, entries)
}

/// `model.md`'s closing paragraphs: FK + both hand Jacobians (µs) against issue 2's goal, and
/// against Pinocchio's C++ API (`cpp`) in its three variants when it was run.
fn goals(model: &Model, rounds: &Rounds, cpp: Option<[Timing; 5]>) -> String {
    let fk_jac = over_rounds(&rounds.ours)[1];
    let mut md = format!(
        "\nGoal (issue 2): FK + both hand Jacobians within 1.5× of Pinocchio's C++ loop, 2.0–2.3 µs for a 39-DoF \
         humanoid on this machine (../shared/reference/solver-peers.md), i.e. ≤ {:.2} µs. Measured: {:.2} µs ({:.2}× the 2.3 µs figure; \
         our model has {} DoF).\n",
        1.5 * CPP_REFERENCE_US,
        fk_jac.0,
        fk_jac.0 / CPP_REFERENCE_US,
        model.nq()
    );
    if let (Some(cpp), Some(r), Some(r_frame), Some(r_ff)) =
        (cpp, rounds.ratio(1, 1), rounds.ratio(1, 3), rounds.ratio(1, 4))
    {
        let ((c, a, b), (f, fa, fb)) = (cpp[3], cpp[4]);
        md += &format!(
            "Against Pinocchio's C++ API on the same model in the same run: {r:.2}× its time (goal ≤ 1.5×), with \
             `computeJointJacobians` (every joint's Jacobian, then the two frames') and the composite floating base \
             that matches our coordinates. Its per-frame `computeFrameJacobian` twice after FK takes {c:.2} \
             [{a:.2}–{b:.2}] µs (ours {r_frame:.2}× that); with its usual free-flyer base instead of the composite \
             {f:.2} [{fa:.2}–{fb:.2}] µs (ours {r_ff:.2}× that).\n"
        );
    }
    md
}
