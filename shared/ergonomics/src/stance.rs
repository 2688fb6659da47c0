//! The body weight on the legs of a standing person, for the static effort of weak leg joints.
//!
//! The feet carry the body weight `W = m g` less the cane's support force `f`. Their centre of
//! pressure follows from the moment balance, `c_f = (W c − f p_tip) / (W − f)` (x, y of the world
//! frame: c the centre of mass, `p_tip` the cane's tip), the balance row's own formula. It is split
//! between the soles by where it lies on the line between them: the left sole carries
//! `F_L = s (W − f)` with `s = clamp((c_f − p_R)·d / d·d, 0, 1)`, `d = p_L − p_R`, the right one
//! `F_R = (1 − s)(W − f)` (the two-support split of a statically indeterminate stance that puts
//! the lateral share on the nearer foot; the sagittal offset moves no share). Each reaction is an
//! upward force at its sole's frame, and the leg joints hold it: `τ = −J_soleᵀ F` (N·m), the sign
//! of [`assist_model::add_wrench_torques`]. The legs' own segment weights are left out, as the
//! static effort leaves the body's weight out elsewhere.
//!
//! The derivatives: `∂τ/∂q = ∂(−J_soleᵀ F)/∂q |_F + (−J_soleᵀ ẑ) ∂F/∂q` per sole, with
//! `∂s/∂q` from the Jacobians of the centre of mass, the cane's tip and the soles (0 where s is
//! clamped).

use assist_model::human::profile::Subject;
use assist_model::{
    add_wrench_torque_derivatives, add_wrench_torques, center_of_mass_jacobian, frame_jacobian,
    frame_placement, point_jacobian, FrameId, JointId, Model, Wrench,
};
use nalgebra::{DMatrix, Matrix3xX, Matrix6xX, Point3, Vector2, Vector3};

/// Standard gravity, m/s² (the balance row's).
const G_MPS2: f64 = 9.81;

/// The cane's tip: a point on the holding hand's power-grasp frame, and the force it carries.
#[derive(Debug, Clone)]
struct CaneTip {
    frame: FrameId,
    tip_in_frame_m: Vector3<f64>,
    force_n: f64,
}

/// The stance of a standing subject with a weak leg joint (immutable).
#[derive(Debug, Clone)]
pub struct Stance {
    /// Left and right sole frames.
    soles: [FrameId; 2],
    /// Body weight, N.
    weight_n: f64,
    cane: Option<CaneTip>,
    /// The weak leg joints whose static effort holds the foot reactions.
    pub joints: Vec<JointId>,
}

/// Workspace of [`Stance`] (mutable, sized once).
#[derive(Debug, Clone)]
pub struct StanceData {
    jacobian: Matrix6xX<f64>,
    com_jacobian: Matrix3xX<f64>,
    /// `∂s/∂q` (per rad or m).
    share_rate: Vec<f64>,
    /// `−J_soleᵀ ẑ` per sole: the torques of one newton of upward reaction, N·m/N.
    unit: [Vec<f64>; 2],
}

/// Where the left sole's share comes from.
struct Split {
    /// The left sole's share s of the weight on the feet, in [0, 1].
    share: f64,
    /// s before clamping lies in (0, 1): s moves with q.
    free: bool,
    /// The feet's centre of pressure from the right sole, and the right-to-left sole vector (x, y, m).
    a: Vector2<f64>,
    d: Vector2<f64>,
    /// The cane tip in the world, m.
    tip: Vector3<f64>,
}

impl Stance {
    /// The stance of `subject`, or `None` if seated or no weak joint lies on a leg (then the legs
    /// cost nothing, as in the paper's static effort). Frames: `l_sole`, `r_sole` and the cane
    /// hand's power grasp.
    pub fn new(subject: &Subject, capacity: &[f64]) -> assist_model::Result<Option<Self>> {
        let (model, profile) = (&subject.model, &subject.profile);
        if profile.wheelchair.is_some() {
            return Ok(None);
        }
        let soles = [model.frame_id("l_sole")?, model.frame_id("r_sole")?];
        let on_leg = |j: JointId| {
            soles.iter().any(|&s| {
                model.frames[s]
                    .parent
                    .is_some_and(|p| model.is_ancestor_or_self(j, p))
            })
        };
        let joints: Vec<JointId> = (0..model.nq())
            .filter(|&j| capacity[j] < 1.0 && !model.joints[j].is_floating_base && on_leg(j))
            .collect();
        if joints.is_empty() {
            return Ok(None);
        }
        let cane = match &profile.cane {
            Some(c) => Some(CaneTip {
                frame: model.frame_id(&format!("{}_power_grasp", c.hand.prefix()))?,
                tip_in_frame_m: c.tip_in_grasp_m(),
                force_n: c.support_force_n,
            }),
            None => None,
        };
        Ok(Some(Self {
            soles,
            weight_n: model.total_mass_kg() * G_MPS2,
            cane,
            joints,
        }))
    }

    /// Workspace for `model`.
    pub fn data(&self, model: &Model) -> StanceData {
        StanceData {
            jacobian: Matrix6xX::zeros(model.nq()),
            com_jacobian: Matrix3xX::zeros(model.nq()),
            share_rate: vec![0.0; model.nq()],
            unit: [vec![0.0; model.nq()], vec![0.0; model.nq()]],
        }
    }

    /// Weight on the feet, N: the body weight less the cane's support.
    fn feet_weight_n(&self) -> f64 {
        self.weight_n - self.cane.as_ref().map_or(0.0, |c| c.force_n)
    }

    fn split(&self, model: &Model, data: &assist_model::Data) -> Split {
        let xy = |v: Vector3<f64>| Vector2::new(v.x, v.y);
        let sole = |i: usize| frame_placement(model, data, self.soles[i]).translation.vector;
        let (left, right) = (xy(sole(0)), xy(sole(1)));
        let (tip, f) = match &self.cane {
            Some(c) => (
                (frame_placement(model, data, c.frame) * Point3::from(c.tip_in_frame_m)).coords,
                c.force_n,
            ),
            None => (Vector3::zeros(), 0.0),
        };
        let cop = (xy(data.com_world_m) * self.weight_n - xy(tip) * f) / self.feet_weight_n();
        let (a, d) = (cop - right, left - right);
        let raw = a.dot(&d) / d.dot(&d).max(1e-12);
        Split {
            share: raw.clamp(0.0, 1.0),
            free: raw > 0.0 && raw < 1.0,
            a,
            d,
            tip,
        }
    }

    /// The weight on the left and the right sole, N. `data` must hold forward kinematics and
    /// [`assist_model::center_of_mass`] at q.
    pub fn sole_forces_n(&self, model: &Model, data: &assist_model::Data) -> [f64; 2] {
        let s = self.split(model, data).share;
        [s * self.feet_weight_n(), (1.0 - s) * self.feet_weight_n()]
    }

    /// Adds the foot reactions' torques `−J_soleᵀ F` on [`Self::joints`] into `tau` (len nq), and
    /// with `dtau` their derivatives into it (nq × nq). `data` must hold forward kinematics and
    /// [`assist_model::center_of_mass`] at q. Does not allocate.
    pub fn add_torques(
        &self,
        model: &Model,
        data: &assist_model::Data,
        sd: &mut StanceData,
        tau: &mut [f64],
        dtau: Option<&mut DMatrix<f64>>,
    ) {
        let split = self.split(model, data);
        let wf = self.feet_weight_n();
        let forces = [split.share * wf, (1.0 - split.share) * wf];
        for (i, u) in sd.unit.iter_mut().enumerate() {
            u.fill(0.0);
            add_wrench_torques(model, data, self.soles[i], &Wrench::force(Vector3::z()), u);
        }
        for &j in &self.joints {
            tau[j] += forces[0] * sd.unit[0][j] + forces[1] * sd.unit[1][j];
        }
        let Some(dtau) = dtau else {
            return;
        };
        // Only the weak joints' rows are read; the constant-force parts touch the legs' rows.
        for (i, &f) in forces.iter().enumerate() {
            add_wrench_torque_derivatives(model, data, self.soles[i], &Wrench::force(Vector3::z() * f), dtau);
        }
        if !split.free {
            return;
        }
        self.share_rate(model, data, &split, sd);
        for &j in &self.joints {
            let per_share = wf * (sd.unit[0][j] - sd.unit[1][j]);
            for (k, rate) in sd.share_rate.iter().enumerate() {
                dtau[(j, k)] += per_share * rate;
            }
        }
    }

    /// `∂s/∂q` into `sd.share_rate`: `s = (a·d)/(d·d)` with `a = c_f − p_R`, `d = p_L − p_R`.
    fn share_rate(&self, model: &Model, data: &assist_model::Data, split: &Split, sd: &mut StanceData) {
        let (a, d) = (split.a, split.d);
        let dd = d.dot(&d);
        let n = a.dot(&d);
        let wf = self.feet_weight_n();
        sd.share_rate.fill(0.0);
        // ∂s = (∂a·d + a·∂d)/dd − 2 n (d·∂d)/dd², with ∂a = ∂c_f − ∂p_R and ∂d = ∂p_L − ∂p_R:
        // each Jacobian enters through one coefficient vector on its x, y rows.
        let along = a / dd - d * (2.0 * n / (dd * dd));
        center_of_mass_jacobian(model, data, &mut sd.com_jacobian);
        add_rows(
            &mut sd.share_rate,
            &sd.com_jacobian.fixed_rows::<2>(0),
            &(d * (self.weight_n / wf / dd)),
        );
        frame_jacobian(model, data, self.soles[0], &mut sd.jacobian);
        add_rows(&mut sd.share_rate, &sd.jacobian.fixed_rows::<2>(0), &along);
        frame_jacobian(model, data, self.soles[1], &mut sd.jacobian);
        add_rows(
            &mut sd.share_rate,
            &sd.jacobian.fixed_rows::<2>(0),
            &(-d / dd - along),
        );
        if let Some(c) = &self.cane {
            let joint = model.frames[c.frame].parent;
            point_jacobian(model, data, joint, &Point3::from(split.tip), &mut sd.jacobian);
            add_rows(
                &mut sd.share_rate,
                &sd.jacobian.fixed_rows::<2>(0),
                &(d * (-c.force_n / wf / dd)),
            );
        }
    }
}

/// `out[k] += v · J[:, k]` for a 2-row Jacobian block.
fn add_rows<S>(
    out: &mut [f64],
    jacobian: &nalgebra::Matrix<f64, nalgebra::U2, nalgebra::Dyn, S>,
    v: &Vector2<f64>,
) where
    S: nalgebra::storage::Storage<f64, nalgebra::U2, nalgebra::Dyn>,
{
    for (k, o) in out.iter_mut().enumerate() {
        *o += v.x * jacobian[(0, k)] + v.y * jacobian[(1, k)];
    }
}
