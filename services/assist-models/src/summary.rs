//! The main job until the daemons land: load every model and print what it is.

use std::path::Path;

use anyhow::{Context, Result};
use assist_model::human::profile::load_subject;
use assist_model::{
    center_of_mass, forward_kinematics, load_urdf_file, update_frame_placements, Data, Model, RootJoint,
};

fn describe(label: &str, model: &Model, data: &mut Data) -> Result<()> {
    let q = model.neutral_configuration();
    forward_kinematics(model, data, &q)?;
    update_frame_placements(model, data);
    let com = center_of_mass(model, data);
    println!(
        "{label:<28} {:>3} DoF  {:>7.2} kg  {:>3} frames  CoM at q0 ({:+.3}, {:+.3}, {:+.3}) m",
        model.nq(),
        model.total_mass_kg(),
        model.frames.len(),
        com.x,
        com.y,
        com.z
    );
    Ok(())
}

fn frame_z(model: &Model, data: &Data, name: &str) -> Result<f64> {
    Ok(data.t_world_frame[model.frame_id(name)?].translation.z)
}

pub fn run(calibration: &Path) -> Result<()> {
    let human_path = calibration.join("human_1.75m_75kg_male.urdf");
    let human = load_urdf_file(&human_path, RootJoint::FloatingBase)?;
    let mut hd = Data::new(&human);
    println!("Models in {}:", calibration.display());
    describe("human (default subject)", &human, &mut hd)?;
    let sole = frame_z(&human, &hd, "r_sole")?;
    println!(
        "  standing at q0: pelvis→sole {:.3} m, sole→head top {:.3} m, sole→eyes {:.3} m, right power grasp {:.3} m above the sole",
        -sole,
        frame_z(&human, &hd, "head_top")? - sole,
        frame_z(&human, &hd, "eyes")? - sole,
        frame_z(&human, &hd, "r_power_grasp")? - sole
    );
    let robot = load_urdf_file(calibration.join("robot/bimanual_iiwa14.urdf"), RootJoint::Fixed)?;
    let mut rd = Data::new(&robot);
    describe("robot (bimanual iiwa14)", &robot, &mut rd)?;
    println!(
        "  TCP heights at q0: left {:.3} m, right {:.3} m (torso frame)",
        frame_z(&robot, &rd, "left_tcp")?,
        frame_z(&robot, &rd, "right_tcp")?
    );
    for object in ["table", "bottle", "glass", "mug"] {
        let m = load_urdf_file(
            calibration.join(format!("objects/{object}.urdf")),
            RootJoint::Fixed,
        )?;
        let mut d = Data::new(&m);
        describe(&format!("object {object}"), &m, &mut d)?;
    }
    println!("Subject profiles:");
    let mut entries: Vec<_> = std::fs::read_dir(calibration.join("subjects"))
        .with_context(|| format!("listing {}/subjects", calibration.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    entries.sort();
    for path in entries {
        let s = load_subject(&path)?;
        let locked: Vec<&str> = s.profile.locked_joint.iter().map(|l| l.joint.as_str()).collect();
        println!(
            "  {:<22} {:.2} m {:>5.1} kg  cane: {:<24} wheelchair: {:<3} locked: {}  — {}",
            s.profile.name,
            s.profile.height_m,
            s.profile.mass_kg,
            s.profile.cane.as_ref().map_or("no".into(), |c| format!(
                "{:?} hand, {:.0} N",
                c.hand, c.support_force_n
            )),
            if s.profile.wheelchair.is_some() {
                "yes"
            } else {
                "no"
            },
            if locked.is_empty() {
                "-".into()
            } else {
                locked.join(",")
            },
            s.profile.description
        );
    }
    Ok(())
}
