//! Ergonomic assessment of human postures for the assistive-robot project.
//!
//! - [`reba`]: REBA, the Rapid Entire Body Assessment (Hignett & McAtamney, Applied Ergonomics 31
//!   (2000) 201–205): the published Tables A, B and C and the scoring rules, from segment angles in
//!   degrees and posture flags.
//! - [`reba_angles`]: the REBA inputs measured geometrically on the human model
//!   (`assist_model::human`) after forward kinematics.
//! - [`objectives`]: the secondary objectives of the TCC solver (posture, static effort, spine
//!   loading) with analytic gradients; [`stance`]: the body weight on the legs of a standing
//!   person, for the static effort of weak leg joints.

pub mod objectives;
pub mod reba;
pub mod reba_angles;
pub mod stance;
