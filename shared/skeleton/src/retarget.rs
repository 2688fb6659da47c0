//! Retargeting a Kinect body onto the human model: the Kinect joints are mapped to model frames at
//! the corresponding joint centres, and each frame is fitted by damped least squares of the weighted
//! position errors (floating base included) and, once calibrated, the Kinect joint orientations
//! ([`crate::orientation`]), warm-started from the previous frame, with a small pull towards it,
//! internal joints clamped to their limits.

use assist_model::human::generator::SegmentScale;
use assist_model::human::profile::SubjectProfile;
use assist_model::{forward_kinematics, frame_jacobian, frame_placement, FrameId, Model, Pose};
use assist_stats::quantile_of;
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6xX, Point3, UnitQuaternion, Vector3};

use crate::joints::{joint_index, JOINT_COUNT};
use crate::orientation::OrientationTerms;
use crate::recording::Body;
use crate::SkeletonError;

/// Kinect joint → model frame at the same anatomical point, and its weight. Hand tips, thumbs and
/// face points are noisy and not used; clavicles and the hand centre weigh less.
pub const TARGETS: [(&str, &str, f64); 23] = [
    ("PELVIS", "pelvis", 1.0),
    ("SPINE_NAVEL", "abdomen", 0.7),
    ("SPINE_CHEST", "thorax", 0.7),
    ("NECK", "neck", 1.0),
    ("HEAD", "head_com", 0.5),
    ("CLAVICLE_LEFT", "l_clavicle", 0.3),
    ("SHOULDER_LEFT", "l_upper_arm", 1.0),
    ("ELBOW_LEFT", "l_forearm", 1.0),
    ("WRIST_LEFT", "l_hand", 1.0),
    ("HAND_LEFT", "l_power_grasp", 0.5),
    ("CLAVICLE_RIGHT", "r_clavicle", 0.3),
    ("SHOULDER_RIGHT", "r_upper_arm", 1.0),
    ("ELBOW_RIGHT", "r_forearm", 1.0),
    ("WRIST_RIGHT", "r_hand", 1.0),
    ("HAND_RIGHT", "r_power_grasp", 0.5),
    ("HIP_LEFT", "l_thigh", 1.0),
    ("KNEE_LEFT", "l_shank", 1.0),
    ("ANKLE_LEFT", "l_foot", 1.0),
    ("FOOT_LEFT", "l_toe", 0.5),
    ("HIP_RIGHT", "r_thigh", 1.0),
    ("KNEE_RIGHT", "r_shank", 1.0),
    ("ANKLE_RIGHT", "r_foot", 1.0),
    ("FOOT_RIGHT", "r_toe", 0.5),
];

/// Segments whose median Kinect length scales the subject: (proximal, distal) Kinect joints.
pub const SCALE_SEGMENTS: [(&str, &str); 9] = [
    ("SHOULDER_LEFT", "ELBOW_LEFT"),
    ("ELBOW_LEFT", "WRIST_LEFT"),
    ("SHOULDER_RIGHT", "ELBOW_RIGHT"),
    ("ELBOW_RIGHT", "WRIST_RIGHT"),
    ("HIP_LEFT", "KNEE_LEFT"),
    ("KNEE_LEFT", "ANKLE_LEFT"),
    ("HIP_RIGHT", "KNEE_RIGHT"),
    ("KNEE_RIGHT", "ANKLE_RIGHT"),
    ("PELVIS", "NECK"),
];

/// The depth camera's axes (+x right, +y down, +z forward) expressed in a z-up frame looking along
/// +x: `p_zup = CAMERA_TO_ZUP · p_camera`.
pub fn camera_to_zup() -> Matrix3<f64> {
    Matrix3::new(0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.0, -1.0, 0.0)
}

/// Tunables of the fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RetargetConfig {
    /// Iterations per frame at most.
    pub max_iterations: usize,
    /// Initial Levenberg–Marquardt damping (relative to the normal matrix's diagonal).
    pub damping: f64,
    /// Pull towards the previous frame's configuration (per joint, in the cost).
    pub smoothing: f64,
}

impl Default for RetargetConfig {
    fn default() -> Self {
        Self {
            max_iterations: 100,
            damping: 1e-3,
            smoothing: 1e-4,
        }
    }
}

/// The fit of one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// Distance model frame ↔ Kinect joint per Kinect joint, m (NaN for unused joints).
    pub residual_m: [f64; JOINT_COUNT],
    /// Rotation error per orientation term, rad, in the order of
    /// [`OrientationTerms::kinect_joints`] (empty when the fit used none).
    pub orientation_residual_rad: Vec<f64>,
    /// Iterations used.
    pub iterations: usize,
}

/// Maps Kinect bodies onto a model.
pub struct Retargeter {
    model: Model,
    frames: Vec<FrameId>,
    kinect: Vec<usize>,
    weights: Vec<f64>,
    orientations: Option<OrientationTerms>,
    /// Depth-camera frame → table frame.
    pub t_table_camera: Pose,
    /// Tunables.
    pub config: RetargetConfig,
}

impl Retargeter {
    /// A retargeter for `model` (with a floating base) and the camera pose `t_table_camera`.
    pub fn new(model: Model, t_table_camera: Pose) -> Result<Self, SkeletonError> {
        let mut frames = Vec::new();
        let mut kinect = Vec::new();
        let mut weights = Vec::new();
        for (k, f, w) in TARGETS {
            frames.push(
                model
                    .frame_id(f)
                    .map_err(|e| SkeletonError::Model(e.to_string()))?,
            );
            kinect.push(joint_index(k).expect("a K4ABT joint name"));
            weights.push(w);
        }
        Ok(Self {
            model,
            frames,
            kinect,
            weights,
            orientations: None,
            t_table_camera,
            config: RetargetConfig::default(),
        })
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Uses these orientation terms in [`Self::fit`] (`None`: positions only).
    pub fn set_orientations(&mut self, terms: Option<OrientationTerms>) {
        self.orientations = terms;
    }

    /// The orientation terms in use.
    pub fn orientations(&self) -> Option<&OrientationTerms> {
        self.orientations.as_ref()
    }

    /// Kinect joint positions in the table frame, m.
    pub fn in_table(&self, body: &Body) -> [Vector3<f64>; JOINT_COUNT] {
        body.positions_m
            .map(|p| (self.t_table_camera * Point3::from(p)).coords)
    }

    /// A first guess: the neutral posture with the pelvis at the Kinect pelvis, facing the way the
    /// hips say.
    pub fn initial_guess(&self, body: &Body) -> Vec<f64> {
        let t = self.in_table(body);
        let mut q = self.model.neutral_configuration();
        let left = t[joint_index("HIP_LEFT").expect("joint")] - t[joint_index("HIP_RIGHT").expect("joint")];
        let yaw = (-left.x).atan2(left.y);
        let pelvis = t[0];
        for (name, v) in [
            ("base_px", pelvis.x),
            ("base_py", pelvis.y),
            ("base_pz", pelvis.z),
            ("base_rz", yaw),
        ] {
            if let Ok(j) = self.model.joint_id(name) {
                q[j] = v;
            }
        }
        q
    }

    /// The fitted cost at `q`: Σ w² ‖target − p‖² + Σ w_o² ‖log(R_target R_frameᵀ)‖² +
    /// smoothing ‖q − q_prev‖² (FK into `data`).
    fn cost(
        &self,
        q: &[f64],
        q_prev: &[f64],
        (targets, used): (&[Vector3<f64>; JOINT_COUNT], &[f64; JOINT_COUNT]),
        rotations: Option<(&OrientationTerms, &[UnitQuaternion<f64>])>,
        data: &mut assist_model::Data,
    ) -> Result<f64, SkeletonError> {
        forward_kinematics(&self.model, data, q).map_err(|e| SkeletonError::Model(e.to_string()))?;
        let mut c = 0.0;
        for ((&f, &k), &w) in self.frames.iter().zip(&self.kinect).zip(&self.weights) {
            let r = targets[k] - frame_placement(&self.model, data, f).translation.vector;
            c += used[k] * w * w * r.norm_squared();
        }
        if let Some((terms, rot)) = rotations {
            let w = terms.weight_m_per_rad;
            for (&f, target) in terms.frames.iter().zip(rot) {
                let e = crate::orientation::rotation_error(
                    target,
                    &frame_placement(&self.model, data, f).rotation,
                );
                c += w * w * e.norm_squared();
            }
        }
        let reg: f64 = q.iter().zip(q_prev).map(|(a, b)| (a - b) * (a - b)).sum();
        Ok(c + self.config.smoothing * reg)
    }

    /// Fits `q` (warm start on entry) to `body` by Levenberg–Marquardt; `data` is the model's
    /// workspace. Uses the orientation terms when set and the body has orientations.
    pub fn fit(
        &self,
        body: &Body,
        q: &mut [f64],
        data: &mut assist_model::Data,
    ) -> Result<Fit, SkeletonError> {
        let rot = self
            .orientations
            .as_ref()
            .and_then(|t| Some((t, t.targets(body, &self.t_table_camera.rotation)?)));
        self.fit_with(body, rot.as_ref().map(|(t, r)| (*t, r.as_slice())), q, data)
    }

    /// [`Self::fit`] on the positions alone.
    pub fn fit_positions(
        &self,
        body: &Body,
        q: &mut [f64],
        data: &mut assist_model::Data,
    ) -> Result<Fit, SkeletonError> {
        self.fit_with(body, None, q, data)
    }

    /// Fits `q` (warm start on entry) to `body` by Levenberg–Marquardt on the weighted position
    /// errors (table frame, m) and, when given, the orientation terms (rad, weighted to m);
    /// `data` is the model's workspace.
    fn fit_with(
        &self,
        body: &Body,
        rotations: Option<(&OrientationTerms, &[UnitQuaternion<f64>])>,
        q: &mut [f64],
        data: &mut assist_model::Data,
    ) -> Result<Fit, SkeletonError> {
        let n = self.model.nq();
        let goal = FitGoal {
            targets: self.in_table(body),
            used: used_joints(body),
            rotations,
            // Per position target, the orientation term on the same model frame.
            term_of_target: self
                .frames
                .iter()
                .map(|f| rotations.and_then(|(t, _)| t.frames.iter().position(|tf| tf == f)))
                .collect(),
            q_prev: q.to_vec(),
        };
        let mut ws = FitWorkspace {
            rot_err: vec![Vector3::zeros(); rotations.map_or(0, |(t, _)| t.len())],
            trial: q.to_vec(),
            jac: Matrix6xX::zeros(n),
            h: DMatrix::zeros(n, n),
            g: DVector::zeros(n),
            lambda: self.config.damping,
        };
        let mut iterations = 0;
        let mut c0 = self.cost(q, &goal.q_prev, (&goal.targets, &goal.used), rotations, data)?;
        for it in 0..self.config.max_iterations {
            iterations = it + 1;
            forward_kinematics(&self.model, data, q).map_err(|e| SkeletonError::Model(e.to_string()))?;
            self.normal_equations(&goal, data, &mut ws);
            self.smooth_and_hold_limits(q, &goal.q_prev, &mut ws);
            let Some(c1) = self.damped_step(&goal, q, c0, data, &mut ws)? else {
                break;
            };
            q.copy_from_slice(&ws.trial);
            let improvement = c0 - c1;
            c0 = c1;
            if improvement < 1e-6 * c0 {
                break;
            }
        }
        self.fit_report(&goal, q, iterations, data, &mut ws.rot_err)
    }

    /// Fills `ws.h` and `ws.g` with the Gauss–Newton normal equations `h dq = g` of the position
    /// targets (table frame, m) and the orientation terms at the configuration whose forward
    /// kinematics is in `data`; updates `ws.rot_err` (rad, world axes) on the way.
    fn normal_equations(&self, goal: &FitGoal, data: &assist_model::Data, ws: &mut FitWorkspace) {
        let FitWorkspace {
            rot_err, jac, h, g, ..
        } = ws;
        let rotations = goal.rotations;
        h.fill(0.0);
        g.fill(0.0);
        if let Some((terms, rot)) = rotations {
            terms.errors(&self.model, data, rot, rot_err);
        }
        // Each frame's Jacobian once: its linear rows for the position target, its angular
        // rows for the orientation term on the same frame, if any. e = log(R_target R_frameᵀ)
        // changes by −J_ω dq to first order (world axes), like r = target − p by −J_v dq.
        let w_rot = rotations.map_or(0.0, |(t, _)| t.weight_m_per_rad);
        let add_rotation = |i: usize, jac: &Matrix6xX<f64>, h: &mut DMatrix<f64>, g: &mut DVector<f64>| {
            let jw = jac.fixed_rows::<3>(3);
            h.gemm_tr(w_rot * w_rot, &jw, &jw, 1.0);
            g.gemv_tr(w_rot * w_rot, &jw, &rot_err[i], 1.0);
        };
        for (t, ((&f, &k), &w)) in self
            .frames
            .iter()
            .zip(&self.kinect)
            .zip(&self.weights)
            .enumerate()
        {
            let p = frame_placement(&self.model, data, f).translation.vector;
            let r = goal.targets[k] - p;
            frame_jacobian(&self.model, data, f, jac);
            let jp = jac.fixed_rows::<3>(0);
            let ww = goal.used[k] * w * w;
            h.gemm_tr(ww, &jp, &jp, 1.0);
            g.gemv_tr(ww, &jp, &r, 1.0);
            if let Some(i) = goal.term_of_target[t] {
                add_rotation(i, jac, h, g);
            }
        }
        if let Some((terms, _)) = rotations {
            for (i, &f) in terms.frames.iter().enumerate() {
                if !goal.term_of_target.contains(&Some(i)) {
                    frame_jacobian(&self.model, data, f, jac);
                    add_rotation(i, jac, h, g);
                }
            }
        }
    }

    /// Adds the pull towards `q_prev` to the normal equations in `ws`, then holds the internal
    /// joints at a limit that the step would push further out (active set), so that clamping
    /// does not turn every step into a tiny one.
    fn smooth_and_hold_limits(&self, q: &[f64], q_prev: &[f64], ws: &mut FitWorkspace) {
        let (h, g) = (&mut ws.h, &mut ws.g);
        for j in 0..self.model.nq() {
            h[(j, j)] += self.config.smoothing;
            g[j] -= self.config.smoothing * (q[j] - q_prev[j]);
        }
        for (j, joint) in self.model.joints.iter().enumerate() {
            let l = joint.limits;
            let at_upper = q[j] >= l.upper - 1e-9 && g[j] > 0.0;
            let at_lower = q[j] <= l.lower + 1e-9 && g[j] < 0.0;
            if !joint.is_floating_base && (at_upper || at_lower) {
                h.row_mut(j).fill(0.0);
                h.column_mut(j).fill(0.0);
                h[(j, j)] = 1.0;
                g[j] = 0.0;
            }
        }
    }

    /// Up to 8 Levenberg–Marquardt steps from `q` on the normal equations in `ws`, the damping
    /// `ws.lambda` raised tenfold after each failure: the first whose clamped configuration (in
    /// `ws.trial`) costs less than `c0` gives its cost and lowers the damping; `None` if none did.
    fn damped_step(
        &self,
        goal: &FitGoal,
        q: &[f64],
        c0: f64,
        data: &mut assist_model::Data,
        ws: &mut FitWorkspace,
    ) -> Result<Option<f64>, SkeletonError> {
        let (h, g) = (&ws.h, &ws.g);
        for _ in 0..8 {
            let mut hl = h.clone();
            for j in 0..self.model.nq() {
                hl[(j, j)] += ws.lambda * (h[(j, j)] + 1e-9);
            }
            let Some(chol) = hl.cholesky() else {
                ws.lambda *= 10.0;
                continue;
            };
            let dq = chol.solve(g);
            for (j, joint) in self.model.joints.iter().enumerate() {
                ws.trial[j] = q[j] + dq[j];
                if !joint.is_floating_base {
                    ws.trial[j] = ws.trial[j].clamp(joint.limits.lower, joint.limits.upper);
                }
            }
            let c1 = self.cost(
                &ws.trial,
                &goal.q_prev,
                (&goal.targets, &goal.used),
                goal.rotations,
                data,
            )?;
            if c1 < c0 {
                ws.lambda = (ws.lambda / 3.0).max(1e-9);
                return Ok(Some(c1));
            }
            ws.lambda *= 10.0;
        }
        Ok(None)
    }

    /// The fit at the final `q`: each target's position residual, m, and each orientation term's
    /// rotation error, rad (written into `rot_err` on the way).
    fn fit_report(
        &self,
        goal: &FitGoal,
        q: &[f64],
        iterations: usize,
        data: &mut assist_model::Data,
        rot_err: &mut [Vector3<f64>],
    ) -> Result<Fit, SkeletonError> {
        forward_kinematics(&self.model, data, q).map_err(|e| SkeletonError::Model(e.to_string()))?;
        let mut residual_m = [f64::NAN; JOINT_COUNT];
        for (&f, &k) in self.frames.iter().zip(&self.kinect) {
            residual_m[k] =
                (goal.targets[k] - frame_placement(&self.model, data, f).translation.vector).norm();
        }
        if let Some((terms, rot)) = goal.rotations {
            terms.errors(&self.model, data, rot, rot_err);
        }
        Ok(Fit {
            residual_m,
            orientation_residual_rad: rot_err.iter().map(|e| e.norm()).collect(),
            iterations,
        })
    }
}

/// What one frame's fit aims at.
struct FitGoal<'a> {
    /// The Kinect joints in the table frame, m.
    targets: [Vector3<f64>; JOINT_COUNT],
    /// 1 for the joints the fit uses, 0 for those dropped ([`used_joints`]).
    used: [f64; JOINT_COUNT],
    /// The orientation terms and their target rotations (table frame), if used.
    rotations: Option<(&'a OrientationTerms, &'a [UnitQuaternion<f64>])>,
    /// Per position target, the orientation term on the same model frame.
    term_of_target: Vec<Option<usize>>,
    /// The warm start, which the fit is pulled towards.
    q_prev: Vec<f64>,
}

/// The working state of one frame's fit.
struct FitWorkspace {
    /// Rotation error per orientation term, rad (world axes).
    rot_err: Vec<Vector3<f64>>,
    /// The configuration a step tries.
    trial: Vec<f64>,
    /// One frame's Jacobian (linear rows, then angular).
    jac: Matrix6xX<f64>,
    /// Normal matrix Jᵀ W J (+ smoothing).
    h: DMatrix<f64>,
    /// Right-hand side Jᵀ W r (+ smoothing).
    g: DVector<f64>,
    /// Levenberg–Marquardt damping (relative to `h`'s diagonal).
    lambda: f64,
}

/// Confidence levels below this are dropped from the fit (Azure Kinect body tracking: 0 none, 1
/// low — a predicted, occluded joint —, 2 medium, 3 high).
pub const MIN_CONFIDENCE: u8 = 2;

/// 1 for each joint the fit uses, 0 for one whose confidence is below [`MIN_CONFIDENCE`] (a body
/// without confidences uses every joint).
pub fn used_joints(body: &Body) -> [f64; JOINT_COUNT] {
    std::array::from_fn(|k| match &body.confidences {
        Some(c) if c[k] < MIN_CONFIDENCE => 0.0,
        _ => 1.0,
    })
}

/// Per segment of [`SCALE_SEGMENTS`], the median over frames of the Kinect segment length divided
/// by the model's (at the neutral posture).
pub fn segment_ratios(model: &Model, bodies: &[&Body]) -> Result<Vec<f64>, SkeletonError> {
    let mut data = assist_model::Data::new(model);
    let q = model.neutral_configuration();
    forward_kinematics(model, &mut data, &q).map_err(|e| SkeletonError::Model(e.to_string()))?;
    let frame_of = |kinect: &str| {
        TARGETS
            .iter()
            .find(|t| t.0 == kinect)
            .map(|t| t.1)
            .expect("scale segments use mapped joints")
    };
    let mut ratios = Vec::new();
    for (a, b) in SCALE_SEGMENTS {
        let fa = model
            .frame_id(frame_of(a))
            .map_err(|e| SkeletonError::Model(e.to_string()))?;
        let fb = model
            .frame_id(frame_of(b))
            .map_err(|e| SkeletonError::Model(e.to_string()))?;
        let model_len = (frame_placement(model, &data, fa).translation.vector
            - frame_placement(model, &data, fb).translation.vector)
            .norm();
        let (ia, ib) = (joint_index(a).expect("joint"), joint_index(b).expect("joint"));
        let lens: Vec<f64> = bodies
            .iter()
            .map(|b| (b.positions_m[ia] - b.positions_m[ib]).norm())
            .collect();
        if lens.is_empty() {
            return Err(SkeletonError::Model("no bodies to measure segments on".into()));
        }
        ratios.push(quantile_of(&lens, 0.5) / model_len);
    }
    Ok(ratios)
}

/// The median of [`segment_ratios`]: the factor by which to scale the subject's stature.
pub fn segment_scale(model: &Model, bodies: &[&Body]) -> Result<f64, SkeletonError> {
    Ok(quantile_of(&segment_ratios(model, bodies)?, 0.5))
}

/// Per-segment factors are kept within this band around the stature's (a recording with a bad
/// joint must not give the subject absurd limbs).
pub const SEGMENT_FACTOR_RANGE: (f64, f64) = (0.8, 1.25);

/// The subject fitted to a recording.
#[derive(Debug, Clone)]
pub struct FittedSubject {
    /// The model (floating base, impairments applied).
    pub model: Model,
    /// Stature of the table's proportions, m.
    pub stature_m: f64,
    /// Segment lengths relative to the stature-scaled table.
    pub segment_scale: SegmentScale,
}

/// The subject's model fitted to `bodies`: the stature scaled by [`segment_scale`], then each
/// limb segment (left and right averaged) and the trunk by its own ratio relative to that (within
/// [`SEGMENT_FACTOR_RANGE`]); the profile as it is when there are no bodies.
pub fn fitted_subject_model(
    profile: &SubjectProfile,
    bodies: &[&Body],
    source_name: &str,
) -> Result<FittedSubject, SkeletonError> {
    fit_subject(profile, bodies, source_name, true)
}

/// As [`fitted_subject_model`]; without `per_segment` only the stature is scaled (the table's
/// proportions kept), for comparison.
pub fn fit_subject(
    profile: &SubjectProfile,
    bodies: &[&Body],
    source_name: &str,
    per_segment: bool,
) -> Result<FittedSubject, SkeletonError> {
    let build = |p: SubjectProfile| {
        p.build(source_name)
            .map_err(|e| SkeletonError::Model(e.to_string()))
    };
    let mut fitted = profile.clone();
    if !bodies.is_empty() {
        let r = segment_ratios(&build(profile.clone())?.model, bodies)?;
        let overall = quantile_of(&r, 0.5);
        let (lo, hi) = SEGMENT_FACTOR_RANGE;
        let f = |x: f64| (x / overall).clamp(lo, hi);
        fitted.height_m *= overall;
        if !per_segment {
            return Ok(FittedSubject {
                model: build(fitted.clone())?.model,
                stature_m: fitted.height_m,
                segment_scale: fitted.segment_scale,
            });
        }
        // SCALE_SEGMENTS: upper arm L, forearm L, upper arm R, forearm R, thigh L, shank L,
        // thigh R, shank R, trunk.
        fitted.segment_scale = SegmentScale {
            upper_arm: f((r[0] + r[2]) / 2.0),
            forearm: f((r[1] + r[3]) / 2.0),
            thigh: f((r[4] + r[6]) / 2.0),
            shank: f((r[5] + r[7]) / 2.0),
            trunk: f(r[8]),
        };
    }
    Ok(FittedSubject {
        model: build(fitted.clone())?.model,
        stature_m: fitted.height_m,
        segment_scale: fitted.segment_scale,
    })
}
