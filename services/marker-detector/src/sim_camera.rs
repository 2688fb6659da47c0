//! A simulated camera for runs with the simulated robot: it renders the scenario's table (its tags
//! and the objects' collision cylinders with their tags) from the calibrated camera pose, with the
//! recordings' blur and noise. A fixed recording cannot show what the simulated robot does, so the
//! objects it moves (its ObjectPoses, told apart by their `source_pid`) are moved in the rendered
//! world too, and the detector finds them where they now are (once they stand still). Rendering a 1280×720 frame takes
//! about half a second here, so it runs on its own thread with the newest world state: frames are
//! served at the camera rate from the latest render, and a moved object shows up one render later.

use std::path::Path;
use std::sync::mpsc::{channel, Receiver, Sender};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use assist_model::{rotation_angle_between, Pose};
use assist_perception::apriltag::{Detector, DetectorOptions};
use assist_perception::camera::{GrayImage, Intrinsics};
use assist_perception::recording::read_pose_toml;
use assist_perception::render::{Degradation, RenderScene, Renderer};
use assist_perception::tags::TagMap;
use assist_world::World;

use crate::frame::Next;

/// An object moved by less than this is not re-rendered, m.
const MOVE_TOLERANCE_M: f64 = 5e-4;
/// An object turned by less than this is not re-rendered, rad.
const TURN_TOLERANCE_RAD: f64 = 2e-3;
/// The first render waits this long for the simulated robot's report of what it has moved (a
/// camera restarted after the robot moved the glass must not show it back at its first place).
const FIRST_RENDER_DELAY: Duration = Duration::from_millis(500);
/// A moved object is rendered once it has been still this long: while the robot carries it the
/// camera keeps the last still scene (a render takes a core for half a second; rendering the
/// carry would starve the detector).
const SETTLE_DELAY: Duration = Duration::from_millis(300);

/// The simulated camera (see the module documentation).
pub struct SimCamera {
    /// Object names and their current poses in the table frame.
    world: Vec<(String, Pose)>,
    to_render: Option<Sender<Vec<(String, Pose)>>>,
    rendered: Receiver<Result<GrayImage, String>>,
    frame: Option<GrayImage>,
    /// When the next render is requested ([`FIRST_RENDER_DELAY`], [`SETTLE_DELAY`]); `None`
    /// while the rendered scene is the current world.
    render_at: Option<Instant>,
    period: Duration,
    next_due: Instant,
    thread: Option<JoinHandle<()>>,
}

impl SimCamera {
    /// The camera of `calibration` (camera.yml, camera_extrinsics.toml, tags.toml) looking at the
    /// table of scenario `scenario`'s cell with its objects at their initial poses, serving `fps`
    /// frames per second.
    pub fn new(calibration: &Path, scenario: &str, fps: f64) -> Result<Self> {
        let cell = World::load_named(calibration, scenario)?;
        let camera = Intrinsics::load(calibration.join("camera.yml"))?;
        let map = TagMap::load(calibration.join("tags.toml"), calibration)?;
        let t_table_camera = read_pose_toml(&calibration.join("camera_extrinsics.toml"))?;
        let world = cell.named_object_poses();
        let table_half_m = [cell.table.half_x_m, cell.table.half_y_m];
        RenderScene::from_map(&map, &world, table_half_m).context("the simulated camera's scene")?;
        let renderer = Renderer::new(camera, Detector::new(&DetectorOptions::default()).family(), 2);
        let (to_render, jobs) = channel::<Vec<(String, Pose)>>();
        let (done, rendered) = channel();
        let thread = std::thread::Builder::new()
            .name("sim-camera".into())
            .spawn(move || {
                let degrade = Degradation {
                    blur_px: 0.8,
                    noise_gray: 2.0,
                    seed: 1,
                };
                while let Ok(mut world) = jobs.recv() {
                    // Only the newest world state is worth drawing.
                    while let Ok(newer) = jobs.try_recv() {
                        world = newer;
                    }
                    let image = RenderScene::from_map(&map, &world, table_half_m)
                        .map(|scene| renderer.render(&scene, &t_table_camera, &degrade))
                        .map_err(|e| e.to_string());
                    if done.send(image).is_err() {
                        break;
                    }
                }
            })
            .context("starting the render thread")?;
        Ok(Self {
            world,
            to_render: Some(to_render),
            rendered,
            frame: None,
            render_at: Some(Instant::now() + FIRST_RENDER_DELAY),
            period: Duration::from_secs_f64(1.0 / fps.max(0.1)),
            next_due: Instant::now(),
            thread: Some(thread),
        })
    }

    /// The objects of the simulated world.
    pub fn names(&self) -> Vec<String> {
        self.world.iter().map(|(n, _)| n.clone()).collect()
    }

    /// Object `index` (of [`SimCamera::names`]) is now at `t_table_object`; a real move is
    /// rendered once the world has been still for [`SETTLE_DELAY`].
    pub fn observe(&mut self, index: usize, t_table_object: &Pose) {
        let Some((_, pose)) = self.world.get_mut(index) else {
            return;
        };
        let moved = (pose.translation.vector - t_table_object.translation.vector).norm() > MOVE_TOLERANCE_M
            || rotation_angle_between(&pose.rotation, &t_table_object.rotation) > TURN_TOLERANCE_RAD;
        if moved {
            *pose = *t_table_object;
            let settled = Instant::now() + SETTLE_DELAY;
            self.render_at = Some(self.render_at.map_or(settled, |t| t.max(settled)));
        }
    }

    /// When [`Self::next_frame`] has something to do: the next render's request, or the next
    /// frame (before the first render arrives: the next look for it, at the camera rate).
    pub fn next_due(&self) -> Instant {
        self.render_at.map_or(self.next_due, |r| r.min(self.next_due))
    }

    /// The latest render, once per camera period; `NotYet` until the first render is done.
    pub fn next_frame(&mut self) -> Next {
        if self.render_at.is_some_and(|t| Instant::now() >= t) {
            self.render_at = None;
            let world: Vec<String> = self
                .world
                .iter()
                .map(|(n, p)| format!("{n} ({:.3}, {:.3})", p.translation.x, p.translation.y))
                .collect();
            tracing::info!("simulated camera: rendering {}", world.join(", "));
            if let Some(tx) = &self.to_render {
                let _ = tx.send(self.world.clone());
            }
        }
        let mut failed = None;
        while let Ok(r) = self.rendered.try_recv() {
            match r {
                Ok(img) => self.frame = Some(img),
                Err(e) => failed = Some(e),
            }
        }
        if let Some(e) = failed {
            return Next::Failed(format!("simulated camera: {e}"));
        }
        let now = Instant::now();
        match &self.frame {
            Some(img) if now >= self.next_due => {
                self.next_due = (self.next_due + self.period).max(now - self.period);
                Next::Frame(img.clone(), assist_ipc::now_ns())
            }
            Some(_) => Next::NotYet,
            None => {
                // No render yet: look again a camera period from now.
                self.next_due = self.next_due.max(now + self.period);
                Next::NotYet
            }
        }
    }
}

impl Drop for SimCamera {
    fn drop(&mut self) {
        self.to_render = None;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
