//! The object task macros: grasps, standing on the table, pouring, lifting, keeping objects apart
//! and the person clear of them. Each pushes its rows onto the keyframe's [`Out`] in a fixed order.

use std::f64::consts::FRAC_1_SQRT_2;

use assist_model::human::profile::Hand;
use assist_tcc::rows::RowKind;
use assist_tcc::site::Site;
use nalgebra::Vector3;

use super::{
    cosine, position, Out, Sites, COSINE_TOLERANCE, INF, LENGTH_TOLERANCE_M, TABLE_EDGE_MARGIN_M, XY, XYZ, Z,
};
use crate::error::ScenarioError;
use crate::spec::Grip;

/// A hand on an object's grasp (power) or handle (pinch): on the axis, ±2 cm along it, palm across it, upright.
pub(super) fn grasp(
    out: &mut Out,
    sites: &Sites,
    ctx: &str,
    hand: Hand,
    object: &str,
    grip: Grip,
    slip_m: f64,
) -> Result<(), ScenarioError> {
    let o = sites.object(object, ctx)?;
    let p = hand.prefix();
    let (hand_site, obj_site) = match grip {
        Grip::Power => {
            let obj = sites
                .object_frame(o, "grasp", ctx)
                .or_else(|_| sites.object_frame(o, "power_grasp", ctx))?;
            (sites.human(&format!("{p}_power_grasp"), ctx)?, obj)
        }
        Grip::Pinch => (
            sites.human(&format!("{p}_pinch_grasp"), ctx)?,
            sites.object_frame(o, "handle", ctx)?,
        ),
    };
    let g = GraspSites {
        label: format!("grasp_{p}_{object}"),
        hand: hand_site,
        object: obj_site,
        o,
    };
    grasp_on_axis(out, &g, slip_m)?;
    let has_handle = sites.object_frame(o, "handle", ctx).is_ok();
    grasp_palm(out, &g, grip, has_handle)
}

/// The hand's grasp frame and the object's one it takes, with the rows' label prefix.
struct GraspSites {
    /// Prefix of the rows' labels, `grasp_{hand}_{object}`.
    label: String,
    /// The hand's grasp frame.
    hand: Site,
    /// The object's grasp or handle frame.
    object: Site,
    /// The object's index.
    o: usize,
}

/// The grip on the object's axis (z of its frame): ±2 cm along it, exactly on it across (m), and
/// the hand's z along it: perpendicular to the object's x and y, pointing the same way (cosines).
fn grasp_on_axis(out: &mut Out, g: &GraspSites, slip_m: f64) -> Result<(), ScenarioError> {
    let (ex, ey, ez) = (Vector3::x(), Vector3::y(), Vector3::z());
    let (label, hand_site, obj_site, o) = (&g.label, g.hand, g.object, g.o);
    // Along the object's axis the grip may sit ±2 cm; across it, exactly on the axis.
    out.push(
        &format!("{label}_position"),
        position(hand_site, obj_site, obj_site, XYZ),
        vec![0.0, 0.0, -0.02],
        vec![0.0, 0.0, 0.02],
        LENGTH_TOLERANCE_M,
        vec![o],
    )?;
    out.bound_last(slip_m);
    out.equal(
        &format!("{label}_axis_x"),
        cosine(hand_site, ez, obj_site, ex),
        0.0,
        COSINE_TOLERANCE,
        vec![o],
    )?;
    out.equal(
        &format!("{label}_axis_y"),
        cosine(hand_site, ez, obj_site, ey),
        0.0,
        COSINE_TOLERANCE,
        vec![o],
    )?;
    out.push(
        &format!("{label}_axis_up"),
        cosine(hand_site, ez, obj_site, ez),
        vec![0.5],
        vec![1.0],
        COSINE_TOLERANCE,
        vec![o],
    )
}

/// Where the palm faces (cosine of the hand's x with the object's): a power grip on an object
/// with a handle keeps the handle away from the palm, a pinch comes to the handle from outside;
/// no row for a power grip on an object without a handle.
fn grasp_palm(out: &mut Out, g: &GraspSites, grip: Grip, has_handle: bool) -> Result<(), ScenarioError> {
    let ex = Vector3::x();
    let (label, hand_site, obj_site, o) = (&g.label, g.hand, g.object, g.o);
    match grip {
        // The handle away from the palm, so that the other hand can take it.
        Grip::Power if has_handle => out.push(
            &format!("{label}_handle_free"),
            cosine(hand_site, ex, obj_site, ex),
            vec![0.3],
            vec![1.0],
            COSINE_TOLERANCE,
            vec![o],
        )?,
        // The hand comes to the handle from outside.
        Grip::Pinch => out.push(
            &format!("{label}_from_outside"),
            cosine(hand_site, ex, obj_site, ex),
            vec![-1.0],
            vec![-0.3],
            COSINE_TOLERANCE,
            vec![o],
        )?,
        Grip::Power => {}
    }
    Ok(())
}

/// Upright on the table top, inside its edges less the margin (chained).
pub(super) fn on_table(out: &mut Out, sites: &Sites, ctx: &str, object: &str) -> Result<(), ScenarioError> {
    let (ex, ey, ez) = (Vector3::x(), Vector3::y(), Vector3::z());
    let o = sites.object(object, ctx)?;
    let root = sites.object_frame(o, "", ctx)?;
    let w = Site::World;
    let t = sites.world.table;
    let (mx, my) = (t.half_x_m - TABLE_EDGE_MARGIN_M, t.half_y_m - TABLE_EDGE_MARGIN_M);
    out.equal(
        &format!("{object}_on_table"),
        position(root, w, w, Z),
        0.0,
        LENGTH_TOLERANCE_M,
        vec![o],
    )?;
    out.equal(
        &format!("{object}_upright_x"),
        cosine(root, ez, w, ex),
        0.0,
        COSINE_TOLERANCE,
        vec![o],
    )?;
    out.equal(
        &format!("{object}_upright_y"),
        cosine(root, ez, w, ey),
        0.0,
        COSINE_TOLERANCE,
        vec![o],
    )?;
    out.push(
        &format!("{object}_inside_table"),
        position(root, w, w, XY),
        vec![-mx, -my],
        vec![mx, my],
        LENGTH_TOLERANCE_M,
        vec![o],
    )?;
    Ok(())
}

/// The spout over the rim, 3–10 cm above it, tilted between 90° and 135°.
pub(super) fn pour(
    out: &mut Out,
    sites: &Sites,
    ctx: &str,
    object: &str,
    into: &str,
) -> Result<(), ScenarioError> {
    let ez = Vector3::z();
    let (a, b) = (sites.object(object, ctx)?, sites.object(into, ctx)?);
    let spout = sites.object_frame(a, "spout", ctx)?;
    let rim = sites.object_frame(b, "rim", ctx)?;
    let root = sites.object_frame(a, "", ctx)?;
    let w = Site::World;
    out.push(
        &format!("pour_{object}_over_{into}"),
        position(spout, rim, w, XY),
        vec![-0.015; 2],
        vec![0.015; 2],
        LENGTH_TOLERANCE_M,
        vec![a, b],
    )?;
    out.push(
        &format!("pour_{object}_height"),
        position(spout, rim, w, Z),
        vec![0.03],
        vec![0.10],
        LENGTH_TOLERANCE_M,
        vec![a, b],
    )?;
    out.push(
        &format!("pour_{object}_tilt"),
        cosine(root, ez, w, ez),
        vec![-FRAC_1_SQRT_2],
        vec![0.0],
        COSINE_TOLERANCE,
        vec![a],
    )?;
    Ok(())
}

/// The object at least `min_m` above the table top.
pub(super) fn lift(
    out: &mut Out,
    sites: &Sites,
    ctx: &str,
    object: &str,
    min_m: f64,
) -> Result<(), ScenarioError> {
    let o = sites.object(object, ctx)?;
    let root = sites.object_frame(o, "", ctx)?;
    out.push(
        &format!("{object}_lifted"),
        position(root, Site::World, Site::World, Z),
        vec![min_m],
        vec![INF],
        LENGTH_TOLERANCE_M,
        vec![o],
    )?;
    Ok(())
}

/// Two objects at least `min_m` apart, centre to centre.
pub(super) fn apart(
    out: &mut Out,
    sites: &Sites,
    ctx: &str,
    a: &str,
    b: &str,
    min_m: f64,
) -> Result<(), ScenarioError> {
    let (ia, ib) = (sites.object(a, ctx)?, sites.object(b, ctx)?);
    let kind = RowKind::Distance {
        a: sites.object_frame(ia, "", ctx)?,
        b: sites.object_frame(ib, "", ctx)?,
    };
    out.push(
        &format!("{a}_apart_from_{b}"),
        kind,
        vec![min_m],
        vec![INF],
        LENGTH_TOLERANCE_M,
        vec![ia, ib],
    )?;
    Ok(())
}

/// Each human frame at least `min_m` from each object's centre (its grasp frame).
pub(super) fn clear(
    out: &mut Out,
    sites: &Sites,
    ctx: &str,
    frames: &[String],
    objects: &[String],
    min_m: f64,
) -> Result<(), ScenarioError> {
    for f in frames {
        let s = sites.human(f, ctx)?;
        for name in objects {
            let o = sites.object(name, ctx)?;
            let centre = sites
                .object_frame(o, "grasp", ctx)
                .or_else(|_| sites.object_frame(o, "power_grasp", ctx))?;
            let kind = RowKind::Distance { a: s, b: centre };
            out.push(
                &format!("{f}_clear_of_{name}"),
                kind,
                vec![min_m],
                vec![INF],
                LENGTH_TOLERANCE_M,
                vec![o],
            )?;
        }
    }
    Ok(())
}
