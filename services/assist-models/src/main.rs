//! `assist-models`: generate the human URDF, summarise the models, dump kinematics for the
//! Pinocchio cross-check, and benchmark kinematics.

mod bench;
mod dump;
mod summary;

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use assist_model::human::anthropometry::Sex;
use assist_model::human::generator::{human_urdf, HumanParameters};
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(version, about = "Model tools of the assistive-robot TCC service")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Write a human URDF from stature, mass and sex (de Leva 1996).
    HumanUrdf {
        /// Stature in metres.
        #[arg(long, default_value_t = 1.75)]
        height_m: f64,
        /// Body mass in kg.
        #[arg(long, default_value_t = 75.0)]
        mass_kg: f64,
        /// male or female.
        #[arg(long, default_value = "male")]
        sex: String,
        /// Output file (default: stdout).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Print a summary of the human, robot and object models (DoF, masses, frames, kinematic figures).
    Summary {
        /// The calibration folder.
        #[arg(long, default_value = "calibration")]
        calibration: PathBuf,
    },
    /// Write frame poses, frame Jacobians and gravity torques at random configurations as JSON.
    Dump {
        /// URDF file.
        #[arg(long)]
        urdf: PathBuf,
        /// Give the root link a floating base (base_px .. base_rx).
        #[arg(long)]
        floating_base: bool,
        /// Number of configurations.
        #[arg(long, default_value_t = 50)]
        samples: usize,
        /// Seed of the configuration sampler.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Output JSON file.
        #[arg(long)]
        out: PathBuf,
    },
    /// Time FK + both hand Jacobians on the human model and write docs/bench/model.{json,md}.
    Bench {
        /// Human URDF.
        #[arg(long, default_value = "calibration/human_1.75m_75kg_male.urdf")]
        urdf: PathBuf,
        /// Pinocchio timings measured in the same run (JSON from scripts/pinocchio/bench_pin.py).
        #[arg(long)]
        pinocchio_json: Option<PathBuf>,
        /// Pinocchio's C++ bench (built from scripts/pinocchio/bench_pin.cpp), run alternating with ours.
        #[arg(long)]
        pinocchio_cpp_bin: Option<PathBuf>,
        /// Output folder.
        #[arg(long, default_value = "out/bench")]
        out_dir: PathBuf,
    },
}

fn main() -> Result<()> {
    match Cli::parse().command {
        Command::HumanUrdf {
            height_m,
            mass_kg,
            sex,
            out,
        } => {
            let sex = match sex.as_str() {
                "male" => Sex::Male,
                "female" => Sex::Female,
                other => bail!("--sex must be male or female, not \"{other}\""),
            };
            if !(1.0..=2.3).contains(&height_m) || !(25.0..=250.0).contains(&mass_kg) {
                bail!("--height-m must be in 1.0–2.3 and --mass-kg in 25–250");
            }
            let text = human_urdf(&HumanParameters {
                height_m,
                mass_kg,
                sex,
                segment_scale: Default::default(),
            });
            match out {
                Some(path) => {
                    std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))?
                }
                None => print!("{text}"),
            }
            Ok(())
        }
        Command::Summary { calibration } => summary::run(&calibration),
        Command::Dump {
            urdf,
            floating_base,
            samples,
            seed,
            out,
        } => dump::run(&urdf, floating_base, samples, seed, &out),
        Command::Bench {
            urdf,
            pinocchio_json,
            pinocchio_cpp_bin,
            out_dir,
        } => bench::run(
            &urdf,
            pinocchio_json.as_deref(),
            pinocchio_cpp_bin.as_deref(),
            &out_dir,
        ),
    }
}
