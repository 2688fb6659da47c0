//! Kinematics timings of the human model, written to `docs/bench/model.{json,md}`, next to
//! Pinocchio's Python API measured in the same run by `scripts/pinocchio/bench_pin.py`.

use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use assist_model::{
    center_of_mass, forward_kinematics, frame_jacobian, gravity_torques, load_urdf_file, Data, Model,
    RootJoint,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};

const CALLS: usize = 100_000;
const REPEATS: usize = 9;

/// Median and min/max of `REPEATS` runs of `CALLS` calls, µs per call.
fn time_us(mut f: impl FnMut(usize)) -> (f64, f64, f64) {
    let mut runs: Vec<f64> = (0..REPEATS)
        .map(|_| {
            let start = Instant::now();
            for i in 0..CALLS {
                f(i);
            }
            start.elapsed().as_secs_f64() * 1e6 / CALLS as f64
        })
        .collect();
    runs.sort_by(f64::total_cmp);
    (runs[REPEATS / 2], runs[0], runs[REPEATS - 1])
}

pub fn run(urdf: &Path, pinocchio_json: Option<&Path>, out_dir: &Path) -> Result<()> {
    let model: Model = load_urdf_file(urdf, RootJoint::FloatingBase)?;
    let mut data = Data::new(&model);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let qs: Vec<Vec<f64>> = (0..64)
        .map(|_| model.random_configuration(|| rng.random::<f64>()))
        .collect();
    let right = model.frame_id("r_power_grasp")?;
    let left = model.frame_id("l_power_grasp")?;
    let mut jr = data.jacobian_scratch.clone();
    let mut jl = data.jacobian_scratch.clone();
    let mut tau = vec![0.0; model.nq()];

    let fk = time_us(|i| {
        forward_kinematics(&model, &mut data, black_box(&qs[i % qs.len()])).expect("valid q");
        black_box(&data.t_world_joint);
    });
    let fk_jac = time_us(|i| {
        forward_kinematics(&model, &mut data, black_box(&qs[i % qs.len()])).expect("valid q");
        frame_jacobian(&model, &data, right, &mut jr);
        frame_jacobian(&model, &data, left, &mut jl);
        black_box((&jr, &jl));
    });
    let fk_grav = time_us(|i| {
        forward_kinematics(&model, &mut data, black_box(&qs[i % qs.len()])).expect("valid q");
        center_of_mass(&model, &mut data);
        gravity_torques(&model, &data, &mut tau);
        black_box(&tau);
    });

    let pin: Option<Value> = match pinocchio_json {
        Some(p) => Some(serde_json::from_str(
            &std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?,
        )?),
        None => None,
    };
    let pin_us = |key: &str| pin.as_ref().and_then(|v| v[key].as_f64());
    let rows = [
        ("fk", "FK (all joints)", fk),
        ("fk_two_hand_jacobians", "FK + both hand Jacobians", fk_jac),
        ("fk_gravity", "FK + gravity torques", fk_grav),
    ];
    let cpp_reference_us = 2.3;
    let mut md = format!(
        "# Human-model kinematics (`assist-models bench`)\n\nModel `{}`: {} DoF (floating base included), {} frames. \
         {CALLS} calls × {REPEATS} repeats, single thread; median [min–max] µs per call. Pinocchio {} timed through \
         its Python API in the same run (it carries ~1 µs of Python overhead per returned Jacobian).\n\n\
         | operation | ours (µs) | Pinocchio Python (µs) | ours / Pinocchio Python |\n|---|---|---|---|\n",
        urdf.display(),
        model.nq(),
        model.frames.len(),
        pin.as_ref().and_then(|v| v["version"].as_str()).unwrap_or("(not run)")
    );
    let mut entries = Vec::new();
    for (key, label, (med, lo, hi)) in rows {
        let p = pin_us(key);
        md += &format!(
            "| {label} | {med:.2} [{lo:.2}–{hi:.2}] | {} | {} |\n",
            p.map_or("–".into(), |v| format!("{v:.2}")),
            p.map_or("–".into(), |v| format!("{:.2}", med / v))
        );
        entries.push(json!({ "operation": key, "ours_us_median": med, "ours_us_min": lo, "ours_us_max": hi, "pinocchio_python_us": p }));
    }
    md += &format!(
        "\nGoal (issue 2): FK + both hand Jacobians within 1.5× of Pinocchio's C++ loop, 2.0–2.3 µs for a 39-DoF \
         humanoid on this machine (../shared/reference/solver-peers.md), i.e. ≤ {:.2} µs. Measured: {:.2} µs ({:.2}× the 2.3 µs figure; \
         our model has {} DoF).\n",
        1.5 * cpp_reference_us,
        fk_jac.0,
        fk_jac.0 / cpp_reference_us,
        model.nq()
    );
    std::fs::create_dir_all(out_dir)?;
    let doc = json!({ "model": urdf.display().to_string(), "dof": model.nq(), "calls": CALLS, "repeats": REPEATS,
        "pinocchio": pin, "cpp_reference_us": cpp_reference_us, "results": entries });
    std::fs::write(out_dir.join("model.json"), serde_json::to_string_pretty(&doc)?)?;
    std::fs::write(out_dir.join("model.md"), &md)?;
    print!("{md}");
    Ok(())
}
