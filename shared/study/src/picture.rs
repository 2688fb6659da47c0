//! Pictures of predicted keyframes: one column per keyframe, a side view (x–z, the person looking
//! along +x) above a front view (y–z). Stick figures of the person (blue) and the robot (dark red),
//! the cane, the table, and the objects; an intervened object in green, with its measured pose in
//! light grey, so that the intervention is visible.

use std::path::Path;

use assist_model::{frame_placement, stick_figure, Data, Model};
use assist_scenario::Scenario;
use assist_tcc::solver::TccSolver;
use nalgebra::Vector3;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::StudyError;

const HUMAN: RGBColor = RGBColor(40, 90, 200);
const ROBOT: RGBColor = RGBColor(150, 30, 30);
const OBJECT: RGBColor = RGBColor(230, 140, 0);
const MOVED: RGBColor = RGBColor(0, 150, 90);
const GHOST: RGBColor = RGBColor(200, 200, 200);
const TABLE: RGBColor = RGBColor(120, 90, 60);

/// Which plane a panel shows.
#[derive(Clone, Copy)]
enum View {
    Side,
    Front,
}

impl View {
    fn project(self, p: &Vector3<f64>) -> (f64, f64) {
        match self {
            View::Side => (p.x, p.z),
            View::Front => (p.y, p.z),
        }
    }
}

/// Height of an object's highest frame above its root (its drawn length), m.
fn object_height(model: &Model) -> f64 {
    let data = {
        let mut d = Data::new(model);
        assist_model::forward_kinematics(model, &mut d, &[]).expect("0-DoF objects");
        d
    };
    (0..model.frames.len())
        .map(|f| frame_placement(model, &data, f).translation.z)
        .fold(0.05, f64::max)
}

/// A panel's chart: horizontal and vertical axes in metres (world frame, projected by its view).
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws keyframe `k` of `solver` into `area` as seen in `view`: the table, the robot, the person,
/// the cane and the objects, with the world frame's metres on both axes.
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scn: &Scenario,
    solver: &TccSolver,
    k: usize,
    view: View,
    caption: &str,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let t = scn.world.table;
    let (h0, h1) = match view {
        View::Side => (-1.3, 1.0),
        View::Front => (-0.9, 0.9),
    };
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 14))
        .margin(4)
        .build_cartesian_2d(h0..h1, (t.floor_z_m - 0.05)..1.25)
        .map_err(e)?;
    draw_table(&mut chart, scn, view, (h0, h1))?;
    let kin = &solver.kinematics().keyframes[k];
    let scene = &scn.world;
    chart
        .draw_series(
            stick_figure(&scene.robot, &kin.robot)
                .iter()
                .map(|[a, b]| segment(view, a, b, ROBOT.stroke_width(2))),
        )
        .map_err(e)?;
    chart
        .draw_series(
            stick_figure(&scene.subject.model, &kin.human)
                .iter()
                .map(|[a, b]| segment(view, a, b, HUMAN.stroke_width(2))),
        )
        .map_err(e)?;
    draw_cane(&mut chart, scn, &kin.human, view)?;
    draw_objects(&mut chart, scn, solver, k, view)?;
    draw_scale_bar(&mut chart, (h0, t.floor_z_m))
}

/// A 0.5 m scale bar above the floor at the panel's left.
fn draw_scale_bar<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    (h0, floor): (f64, f64),
) -> Result<(), String> {
    let (x, y) = (h0 + 0.05, floor + 0.08);
    let bar = [
        vec![(x, y), (x + 0.5, y)],
        vec![(x, y - 0.02), (x, y + 0.02)],
        vec![(x + 0.5, y - 0.02), (x + 0.5, y + 0.02)],
    ];
    chart
        .draw_series(
            bar.into_iter()
                .map(|p| PathElement::new(p, BLACK.stroke_width(2))),
        )
        .map_err(|e| e.to_string())?;
    chart
        .draw_series(std::iter::once(Text::new(
            "0.5 m",
            (x + 0.12, y + 0.17),
            ("sans-serif", 12),
        )))
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// The colours' legend in one row.
fn draw_legend<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>) -> Result<(), String> {
    let items = [
        (HUMAN, "person"),
        (ROBOT, "robot"),
        (BLACK, "cane"),
        (OBJECT, "object"),
        (MOVED, "object the robot moves (at its target)"),
        (GHOST, "its measured pose"),
        (TABLE, "table, floor"),
    ];
    let mut x = 20;
    for (colour, label) in items {
        area.draw(&Rectangle::new([(x, 8), (x + 22, 20)], colour.filled()))
            .map_err(|e| e.to_string())?;
        area.draw(&Text::new(label, (x + 28, 6), ("sans-serif", 13)))
            .map_err(|e| e.to_string())?;
        x += 40 + 7 * label.len() as i32;
    }
    Ok(())
}

/// The line from `a` to `b` (world frame, m) projected by `view`.
fn segment(view: View, a: &Vector3<f64>, b: &Vector3<f64>, style: ShapeStyle) -> PathElement<(f64, f64)> {
    PathElement::new(vec![view.project(a), view.project(b)], style)
}

/// Draws the table top (at height 0), two of its legs and the floor across `(h0, h1)`, m.
fn draw_table<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    scn: &Scenario,
    view: View,
    (h0, h1): (f64, f64),
) -> Result<(), String> {
    let t = scn.world.table;
    let half = match view {
        View::Side => t.half_x_m,
        View::Front => t.half_y_m,
    };
    let table = [
        ((-half, 0.0), (half, 0.0)),
        ((-half + 0.05, 0.0), (-half + 0.05, t.floor_z_m)),
        ((half - 0.05, 0.0), (half - 0.05, t.floor_z_m)),
        ((h0, t.floor_z_m), (h1, t.floor_z_m)),
    ];
    chart
        .draw_series(
            table
                .iter()
                .map(|(a, b)| PathElement::new(vec![*a, *b], TABLE.stroke_width(3))),
        )
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// The subject's cane, if it has one: from the grasping hand (kinematics `human`) along the
/// shaft for its length (table frame, m).
pub(crate) fn cane_segment(scn: &Scenario, human: &Data) -> Option<[Vector3<f64>; 2]> {
    let c = scn.world.subject.profile.cane.as_ref()?;
    let model = &scn.world.subject.model;
    let f = model.frame_id(&format!("{}_power_grasp", c.hand.prefix())).ok()?;
    let g = frame_placement(model, human, f);
    let tip = g * nalgebra::Point3::from(c.tip_in_grasp_m());
    Some([g.translation.vector, tip.coords])
}

/// Draws the subject's cane, if it has one.
fn draw_cane<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    scn: &Scenario,
    human: &Data,
    view: View,
) -> Result<(), String> {
    if let Some([a, b]) = cane_segment(scn, human) {
        chart
            .draw_series(std::iter::once(segment(view, &a, &b, BLACK.stroke_width(2))))
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Draws each object at keyframe `k` along its height; an intervened one in green, over its
/// measured pose (keyframe 0) in grey.
fn draw_objects<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    scn: &Scenario,
    solver: &TccSolver,
    k: usize,
    view: View,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let intervened = scn.intervened_objects();
    for (o, obj) in scn.world.objects.iter().enumerate() {
        let h = object_height(&obj.model);
        let draw_at = |pose: &assist_model::Pose, colour: RGBColor| {
            let a = pose.translation.vector;
            let b = pose * nalgebra::Point3::new(0.0, 0.0, h);
            segment(view, &a, &b.coords, colour.stroke_width(7))
        };
        if intervened.contains(&o) {
            chart
                .draw_series(std::iter::once(draw_at(&solver.states()[0].objects[o], GHOST)))
                .map_err(e)?;
        }
        let colour = if intervened.contains(&o) { MOVED } else { OBJECT };
        chart
            .draw_series(std::iter::once(draw_at(&solver.states()[k].objects[o], colour)))
            .map_err(e)?;
    }
    Ok(())
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    scn: &Scenario,
    solver: &TccSolver,
    keyframes: &[usize],
    title: &str,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (top, body) = root.split_vertically(36);
    top.titled(title, ("sans-serif", 18)).map_err(|e| e.to_string())?;
    let (body, legend) = body.split_vertically(body.dim_in_pixel().1 - 30);
    draw_legend(&legend)?;
    let cells = body.split_evenly((2, keyframes.len()));
    for (c, &k) in keyframes.iter().enumerate() {
        let name = &solver.problem().graph.keyframes()[k].name;
        draw_panel(&cells[c], scn, solver, k, View::Side, &format!("{name} (side)"))?;
        draw_panel(
            &cells[keyframes.len() + c],
            scn,
            solver,
            k,
            View::Front,
            &format!("{name} (front)"),
        )?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Writes `<stem>.svg` and `<stem>.png`: keyframe 0 and the evaluated keyframes of the solution.
pub fn keyframes_picture(
    dir: &Path,
    stem: &str,
    title: &str,
    scn: &Scenario,
    solver: &TccSolver,
) -> Result<(), StudyError> {
    let mut keyframes = vec![0];
    keyframes.extend(&scn.evaluated);
    let size = ((300 * keyframes.len() as u32).max(1000), 670);
    let err = |p: &Path| {
        let path = p.display().to_string();
        move |message| StudyError::Draw { path, message }
    };
    let svg = dir.join(format!("{stem}.svg"));
    draw(
        &SVGBackend::new(&svg, size).into_drawing_area(),
        scn,
        solver,
        &keyframes,
        title,
    )
    .map_err(err(&svg))?;
    let png = dir.join(format!("{stem}.png"));
    draw(
        &BitMapBackend::new(&png, size).into_drawing_area(),
        scn,
        solver,
        &keyframes,
        title,
    )
    .map_err(err(&png))?;
    Ok(())
}
