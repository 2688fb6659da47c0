//! Hand-written row blocks of the fixture problem ([`super::fixture`]), in the table frame (origin on
//! the table top, z up; lengths in m, cosines dimensionless, rotations in rad): the person standing,
//! balanced and behind the table's edge, grasps, objects on the table, and constancies between
//! keyframes.

use assist_tcc::rows::{RowBlock, RowKind};
use assist_tcc::site::Site;
use assist_world::{Body, World};
use nalgebra::Vector3;

/// Tolerance of length rows, m.
pub const LENGTH_TOLERANCE_M: f64 = 1e-3;
/// Tolerance of cosine rows (about 0.25° at 90°).
pub const COSINE_TOLERANCE: f64 = 0.0044;
/// Tolerance of rotation-vector rows, rad (0.5°).
pub const ROTATION_TOLERANCE_RAD: f64 = 0.5 * std::f64::consts::PI / 180.0;
/// Margin of the trunk behind the table's near edge, and of an object's centre inside the table's
/// edges, m.
pub const TABLE_MARGIN_M: f64 = 0.08;
/// Half size (x, y) of the box the feet's centre of pressure stays in, m.
pub const SUPPORT_HALF_M: [f64; 2] = [0.06, 0.08];

const INF: f64 = f64::INFINITY;
const W: Site = Site::World;
const XYZ: [bool; 3] = [true, true, true];
const XY: [bool; 3] = [true, true, false];
const X: [bool; 3] = [true, false, false];
const Z: [bool; 3] = [false, false, true];

/// A task block at keyframe `kf`: rows `lo ≤ y ≤ hi` (units of the kind), weight 1.
pub fn interval(
    name: String,
    kind: RowKind,
    kf: usize,
    lo: Vec<f64>,
    hi: Vec<f64>,
    tolerance: f64,
) -> RowBlock {
    RowBlock {
        name,
        kind,
        keyframe: kf,
        other: None,
        lo,
        hi,
        weight: 1.0,
        tolerance,
    }
}

/// A task block at keyframe `kf` whose every row equals `value` (units of the kind).
pub fn equal(name: String, kind: RowKind, kf: usize, value: f64, tolerance: f64) -> RowBlock {
    let d = kind.dims();
    interval(name, kind, kf, vec![value; d], vec![value; d], tolerance)
}

/// The constancy `g(x_kf) − g(x_parent) = 0` of `kind`.
pub fn constancy(name: String, kind: RowKind, kf: usize, parent: usize, tolerance: f64) -> RowBlock {
    let d = kind.dims();
    RowBlock {
        other: Some(parent),
        ..interval(name, kind, kf, vec![0.0; d], vec![0.0; d], tolerance)
    }
}

/// `R_frameᵀ (p_a − p_b)` on the selected axes (m).
fn position(a: Site, b: Site, frame: Site, axes: [bool; 3]) -> RowKind {
    RowKind::Position { a, b, frame, axes }
}

/// The cosine between `axis_a` in a's frame and `axis_b` in b's (the table frame's for `World`).
fn cosine(a: Site, axis_a: Vector3<f64>, b: Site, axis_b: Vector3<f64>) -> RowKind {
    RowKind::AxisCosine { a, axis_a, b, axis_b }
}

/// A frame of `body` by name (no offset).
pub fn frame(world: &World, body: Body, name: &str) -> Site {
    super::site(world, body, name)
}

/// Both soles flat on the floor at keyframe `kf`, their position (x, y, m) and heading (cosine)
/// those of keyframe `kf − 1` (the feet stay where they are).
pub fn stand(world: &World, kf: usize) -> Vec<RowBlock> {
    let floor = world.table.floor_z_m;
    let (ex, ey, ez) = (Vector3::x(), Vector3::y(), Vector3::z());
    let mut out = Vec::new();
    for side in ["l", "r"] {
        let sole = frame(world, Body::Human, &format!("{side}_sole"));
        let name = |what: &str| format!("{kf}:{side}_sole_{what}");
        out.extend([
            equal(
                name("floor"),
                position(sole, W, W, Z),
                kf,
                floor,
                LENGTH_TOLERANCE_M,
            ),
            equal(name("flat_x"), cosine(sole, ez, W, ex), kf, 0.0, COSINE_TOLERANCE),
            equal(name("flat_y"), cosine(sole, ez, W, ey), kf, 0.0, COSINE_TOLERANCE),
            constancy(
                name("xy"),
                position(sole, W, W, XY),
                kf,
                kf - 1,
                LENGTH_TOLERANCE_M,
            ),
            constancy(
                name("heading"),
                cosine(sole, ex, W, ey),
                kf,
                kf - 1,
                COSINE_TOLERANCE,
            ),
        ]);
    }
    out
}

/// At keyframe `kf`: the centre of pressure of the feet (no cane force) inside the support box, and
/// the pelvis, thorax and head at least [`TABLE_MARGIN_M`] behind the table's near edge (x, m).
pub fn balanced_behind_the_table(world: &World, kf: usize) -> Vec<RowBlock> {
    let feet = [
        frame(world, Body::Human, "l_sole"),
        frame(world, Body::Human, "r_sole"),
    ];
    let [hx, hy] = SUPPORT_HALF_M;
    let balance = RowKind::Balance {
        cane_tip: W,
        feet,
        cane_force_n: 0.0,
    };
    let mut out = vec![interval(
        format!("{kf}:balance"),
        balance,
        kf,
        vec![-hx, -hy],
        vec![hx, hy],
        LENGTH_TOLERANCE_M,
    )];
    let edge = -world.table.half_x_m - TABLE_MARGIN_M;
    for f in ["pelvis", "thorax", "head"] {
        out.push(interval(
            format!("{kf}:{f}_behind_table_edge"),
            position(frame(world, Body::Human, f), W, W, X),
            kf,
            vec![-INF],
            vec![edge],
            LENGTH_TOLERANCE_M,
        ));
    }
    out
}

/// The right hand's power grasp on object `o` (its frame `<name>_grasp`, z along the object's axis)
/// at keyframe `kf`: on the axis, within ±2 cm along it (m), the palm across the axis and the hand
/// upright (cosines).
pub fn grasp(world: &World, kf: usize, o: usize) -> Vec<RowBlock> {
    let (ex, ey, ez) = (Vector3::x(), Vector3::y(), Vector3::z());
    let name = &world.objects[o].name;
    let hand = frame(world, Body::Human, "r_power_grasp");
    let obj = frame(world, Body::Object(o), &format!("{name}_grasp"));
    let label = |what: &str| format!("{kf}:grasp_{name}_{what}");
    vec![
        interval(
            label("position"),
            position(hand, obj, obj, XYZ),
            kf,
            vec![0.0, 0.0, -0.02],
            vec![0.0, 0.0, 0.02],
            LENGTH_TOLERANCE_M,
        ),
        equal(
            label("axis_x"),
            cosine(hand, ez, obj, ex),
            kf,
            0.0,
            COSINE_TOLERANCE,
        ),
        equal(
            label("axis_y"),
            cosine(hand, ez, obj, ey),
            kf,
            0.0,
            COSINE_TOLERANCE,
        ),
        interval(
            label("axis_up"),
            cosine(hand, ez, obj, ez),
            kf,
            vec![0.5],
            vec![1.0],
            COSINE_TOLERANCE,
        ),
    ]
}

/// The right hand still holds object `o` at keyframe `kf` as at `parent`: the grasp point's
/// position in the object's grasp frame (m) and the object's orientation relative to the hand
/// (rad) constant.
pub fn held(world: &World, kf: usize, parent: usize, o: usize) -> Vec<RowBlock> {
    let name = &world.objects[o].name;
    let hand = frame(world, Body::Human, "r_power_grasp");
    let obj = frame(world, Body::Object(o), &format!("{name}_grasp"));
    let root = frame(world, Body::Object(o), name);
    vec![
        constancy(
            format!("{kf}:{name}_grasp_unchanged"),
            position(hand, obj, obj, XYZ),
            kf,
            parent,
            LENGTH_TOLERANCE_M,
        ),
        constancy(
            format!("{kf}:{name}_in_r_hand"),
            RowKind::RelativeRotation { a: root, b: hand },
            kf,
            parent,
            ROTATION_TOLERANCE_RAD,
        ),
    ]
}

/// Object `o` upright on the table top at keyframe `kf` (its root frame at z = 0, m; its axis
/// vertical, cosines), its centre at least [`TABLE_MARGIN_M`] inside the table's edges (x, y, m).
pub fn on_table(world: &World, kf: usize, o: usize) -> Vec<RowBlock> {
    let (ex, ey, ez) = (Vector3::x(), Vector3::y(), Vector3::z());
    let name = &world.objects[o].name;
    let root = frame(world, Body::Object(o), name);
    let t = world.table;
    let (mx, my) = (t.half_x_m - TABLE_MARGIN_M, t.half_y_m - TABLE_MARGIN_M);
    let label = |what: &str| format!("{kf}:{name}_{what}");
    vec![
        equal(
            label("on_table"),
            position(root, W, W, Z),
            kf,
            0.0,
            LENGTH_TOLERANCE_M,
        ),
        equal(
            label("upright_x"),
            cosine(root, ez, W, ex),
            kf,
            0.0,
            COSINE_TOLERANCE,
        ),
        equal(
            label("upright_y"),
            cosine(root, ez, W, ey),
            kf,
            0.0,
            COSINE_TOLERANCE,
        ),
        interval(
            label("inside_table"),
            position(root, W, W, XY),
            kf,
            vec![-mx, -my],
            vec![mx, my],
            LENGTH_TOLERANCE_M,
        ),
    ]
}

/// Objects `a` and `b` at least `min_m` apart (their root frames, m) at keyframe `kf`.
pub fn apart(world: &World, kf: usize, a: usize, b: usize, min_m: f64) -> RowBlock {
    let (na, nb) = (&world.objects[a].name, &world.objects[b].name);
    let kind = RowKind::Distance {
        a: frame(world, Body::Object(a), na),
        b: frame(world, Body::Object(b), nb),
    };
    interval(
        format!("{kf}:{na}_apart_from_{nb}"),
        kind,
        kf,
        vec![min_m],
        vec![INF],
        LENGTH_TOLERANCE_M,
    )
}

/// Nobody moves object `o` between `parent` and `kf`: its position (m) and orientation (rad) in
/// the table frame constant.
pub fn unmoved(world: &World, kf: usize, parent: usize, o: usize) -> Vec<RowBlock> {
    let name = &world.objects[o].name;
    let root = frame(world, Body::Object(o), name);
    vec![
        constancy(
            format!("{kf}:{name}_position_unchanged"),
            position(root, W, W, XYZ),
            kf,
            parent,
            LENGTH_TOLERANCE_M,
        ),
        constancy(
            format!("{kf}:{name}_orientation_unchanged"),
            RowKind::RelativeRotation { a: root, b: W },
            kf,
            parent,
            ROTATION_TOLERANCE_RAD,
        ),
    ]
}
