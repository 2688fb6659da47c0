//! Kinematics at random configurations, as JSON, for `scripts/pinocchio/check_models.py`.

use std::path::Path;

use anyhow::{Context, Result};
use assist_model::{
    center_of_mass, frame_jacobian, gravity_torques, load_urdf_file, update_frame_placements, Data, RootJoint,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};

pub fn run(urdf: &Path, floating_base: bool, samples: usize, seed: u64, out: &Path) -> Result<()> {
    let root = if floating_base {
        RootJoint::FloatingBase
    } else {
        RootJoint::Fixed
    };
    let model = load_urdf_file(urdf, root)?;
    let mut data = Data::new(&model);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut tau = vec![0.0; model.nq()];
    let mut out_samples = Vec::with_capacity(samples);
    for _ in 0..samples {
        let q = model.random_configuration(|| rng.random::<f64>());
        assist_model::forward_kinematics(&model, &mut data, &q)?;
        update_frame_placements(&model, &mut data);
        center_of_mass(&model, &mut data);
        gravity_torques(&model, &data, &mut tau);
        let mut frames = Vec::with_capacity(model.frames.len());
        let mut jac = data.jacobian_scratch.clone();
        for (fid, f) in model.frames.iter().enumerate() {
            let t = &data.t_world_frame[fid];
            frame_jacobian(&model, &data, fid, &mut jac);
            let rows: Vec<Vec<f64>> = (0..6).map(|r| jac.row(r).iter().copied().collect()).collect();
            frames.push(json!({
                "name": f.name,
                "kind": format!("{:?}", f.kind),
                "R": t.rotation.matrix().transpose().as_slice(),
                "t": t.translation.vector.as_slice(),
                "J": rows,
            }));
        }
        out_samples
            .push(json!({ "q": q, "frames": frames, "gravity": tau, "com": data.com_world_m.as_slice() }));
    }
    let doc: Value = json!({
        "model": model.name,
        "urdf": urdf.display().to_string(),
        "floating_base": floating_base,
        "joints": model.joints.iter().map(|j| j.name.clone()).collect::<Vec<_>>(),
        "samples": out_samples,
    });
    std::fs::write(out, serde_json::to_string(&doc)?)
        .with_context(|| format!("writing {}", out.display()))?;
    Ok(())
}
