//! The person's task macros: standing, sitting, the cane, balance, keeping out of the table,
//! held joints, joint ranges. Each pushes its rows onto the keyframe's [`Out`] in a fixed order.

use assist_tcc::rows::RowKind;
use assist_tcc::site::Site;
use assist_world::Body;
use nalgebra::Vector3;

use super::{
    cosine, joint_id, position, Out, Sites, COSINE_TOLERANCE, INF, LENGTH_TOLERANCE_M,
    ROTATION_TOLERANCE_RAD, SUPPORT_HALF_M, X, XY, Z,
};
use crate::error::ScenarioError;

/// Both soles flat on the floor where they are (their position and heading chained; the position
/// may shift by up to `shift_m` per edge, m).
pub(super) fn stand(out: &mut Out, sites: &Sites, ctx: &str, shift_m: f64) -> Result<(), ScenarioError> {
    let floor = sites.world.table.floor_z_m;
    let (ex, ey, ez) = (Vector3::x(), Vector3::y(), Vector3::z());
    for side in ["l", "r"] {
        let sole = sites.human(&format!("{side}_sole"), ctx)?;
        let w = Site::World;
        out.equal(
            &format!("{side}_sole_floor"),
            position(sole, w, w, Z),
            floor,
            LENGTH_TOLERANCE_M,
            vec![],
        )?;
        out.anchor(
            &format!("{side}_sole_xy"),
            position(sole, w, w, XY),
            LENGTH_TOLERANCE_M,
        )?;
        out.bound_last(shift_m);
        out.equal(
            &format!("{side}_sole_flat_x"),
            cosine(sole, ez, w, ex),
            0.0,
            COSINE_TOLERANCE,
            vec![],
        )?;
        out.equal(
            &format!("{side}_sole_flat_y"),
            cosine(sole, ez, w, ey),
            0.0,
            COSINE_TOLERANCE,
            vec![],
        )?;
        out.anchor(
            &format!("{side}_sole_heading"),
            cosine(sole, ex, w, ey),
            COSINE_TOLERANCE,
        )?;
    }
    Ok(())
}

/// Seated: the seat contact at the seat height, the pelvis level, position, heading and pitch chained.
pub(super) fn seat(out: &mut Out, sites: &Sites, ctx: &str) -> Result<(), ScenarioError> {
    let floor = sites.world.table.floor_z_m;
    let (ex, ey, ez) = (Vector3::x(), Vector3::y(), Vector3::z());
    let h = sites.seat_height_m.ok_or_else(|| ScenarioError::Invalid {
        context: ctx.to_owned(),
        problem: "the task needs a wheelchair, but the subject profile has none".into(),
    })?;
    let seat = sites.human("seat_contact", ctx)?;
    let pelvis = sites.human("pelvis", ctx)?;
    let w = Site::World;
    let z = floor + h;
    out.equal(
        "seat_height",
        position(seat, w, w, Z),
        z,
        LENGTH_TOLERANCE_M,
        vec![],
    )?;
    out.anchor("seat_xy", position(seat, w, w, XY), LENGTH_TOLERANCE_M)?;
    out.anchor("seat_heading", cosine(pelvis, ex, w, ey), COSINE_TOLERANCE)?;
    out.equal(
        "seat_level_x",
        cosine(pelvis, ey, w, ez),
        0.0,
        COSINE_TOLERANCE,
        vec![],
    )?;
    // The pelvis sits on the seat: its pitch stays what it was (chained).
    out.anchor("seat_pitch", cosine(pelvis, ez, w, ex), COSINE_TOLERANCE)?;
    Ok(())
}

/// The cane tip on the floor where it is (chained), the shaft within 15° of vertical.
pub(super) fn cane(out: &mut Out, sites: &Sites, ctx: &str) -> Result<(), ScenarioError> {
    let floor = sites.world.table.floor_z_m;
    let ez = Vector3::z();
    let (tip, _) = sites.cane_tip(ctx)?;
    let Site::Frame { body, frame, .. } = tip else {
        unreachable!()
    };
    let grip = Site::frame(body, frame);
    let w = Site::World;
    out.equal(
        "cane_tip_floor",
        position(tip, w, w, Z),
        floor,
        LENGTH_TOLERANCE_M,
        vec![],
    )?;
    out.anchor("cane_tip_xy", position(tip, w, w, XY), LENGTH_TOLERANCE_M)?;
    let cos15 = 15f64.to_radians().cos();
    let hand = sites.cane.map(|c| c.0).expect("cane_tip checked the cane");
    let up = -hand.cane_shaft();
    out.push(
        "cane_upright",
        cosine(grip, up, w, ez),
        vec![cos15],
        vec![1.0],
        COSINE_TOLERANCE,
        vec![],
    )?;
    Ok(())
}

/// The centre of pressure on the feet (with the cane's force) inside the support box.
pub(super) fn balance(out: &mut Out, sites: &Sites, ctx: &str) -> Result<(), ScenarioError> {
    let (cane_tip, force) = match sites.cane {
        Some(_) => sites.cane_tip(ctx)?,
        None => (Site::World, 0.0),
    };
    let feet = [sites.human("l_sole", ctx)?, sites.human("r_sole", ctx)?];
    let [hx, hy] = SUPPORT_HALF_M;
    let kind = RowKind::Balance {
        cane_tip,
        feet,
        cane_force_n: force,
    };
    out.push(
        "balance",
        kind,
        vec![-hx, -hy],
        vec![hx, hy],
        LENGTH_TOLERANCE_M,
        vec![],
    )?;
    Ok(())
}

/// Human frames behind the table's near edge by `margin_m`.
pub(super) fn keep_out(
    out: &mut Out,
    sites: &Sites,
    ctx: &str,
    frames: &[String],
    margin_m: f64,
) -> Result<(), ScenarioError> {
    let edge = -sites.world.table.half_x_m - margin_m;
    for f in frames {
        let s = sites.human(f, ctx)?;
        out.push(
            &format!("{f}_behind_table_edge"),
            position(s, Site::World, Site::World, X),
            vec![-INF],
            vec![edge],
            LENGTH_TOLERANCE_M,
            vec![],
        )?;
    }
    Ok(())
}

/// The joints keep their values along the chain (chained, unbounded).
pub(super) fn hold_joints(
    out: &mut Out,
    sites: &Sites,
    ctx: &str,
    joints: &[String],
) -> Result<(), ScenarioError> {
    for joint in joints {
        let j = joint_id(sites, joint, ctx)?;
        let kind = RowKind::Joint {
            body: Body::Human,
            joint: j,
        };
        out.anchor(&format!("{joint}_held"), kind, ROTATION_TOLERANCE_RAD)?;
    }
    Ok(())
}

/// A human joint within `[lo_deg, hi_deg]`.
pub(super) fn joint(
    out: &mut Out,
    sites: &Sites,
    ctx: &str,
    joint: &str,
    lo_deg: f64,
    hi_deg: f64,
) -> Result<(), ScenarioError> {
    let j = joint_id(sites, joint, ctx)?;
    let kind = RowKind::Joint {
        body: Body::Human,
        joint: j,
    };
    out.push(
        &format!("{joint}_range"),
        kind,
        vec![lo_deg.to_radians()],
        vec![hi_deg.to_radians()],
        ROTATION_TOLERANCE_RAD,
        vec![],
    )?;
    Ok(())
}
