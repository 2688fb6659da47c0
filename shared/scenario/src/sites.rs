//! Name resolution of the sites a scenario refers to: human, robot and object frames, the cane tip.

use assist_model::human::profile::Hand;
use assist_tcc::site::Site;
use assist_world::{Body, World};

use crate::error::ScenarioError;

/// Name resolution of sites for one scenario.
pub struct Sites<'a> {
    /// The cell.
    pub world: &'a World,
    /// The cane: hand, length from the power grasp to the tip (m), support force (N).
    pub cane: Option<(Hand, f64, f64)>,
    /// Seat height above the floor, m (None without a wheelchair).
    pub seat_height_m: Option<f64>,
}

impl<'a> Sites<'a> {
    /// Sites of `world`, with the cane and the seat of its subject's profile.
    pub fn new(world: &'a World) -> Self {
        let profile = &world.subject.profile;
        Self {
            world,
            cane: profile
                .cane
                .as_ref()
                .map(|c| (c.hand, c.length_m, c.support_force_n)),
            seat_height_m: profile.wheelchair.as_ref().map(|w| w.seat_height_m),
        }
    }

    fn frame(&self, body: Body, name: &str, context: &str) -> Result<Site, ScenarioError> {
        let model = self.world.model(body);
        model
            .frame_id(name)
            .map(|f| Site::frame(body, f))
            .map_err(|_| ScenarioError::UnknownName {
                what: "frame",
                name: name.to_owned(),
                context: context.to_owned(),
            })
    }

    /// Index of an object by its scenario name.
    pub fn object(&self, name: &str, context: &str) -> Result<usize, ScenarioError> {
        self.world
            .object_index(name)
            .ok_or_else(|| ScenarioError::UnknownName {
                what: "object",
                name: name.to_owned(),
                context: context.to_owned(),
            })
    }

    /// An object's frame `<prefix>_<suffix>` (or the root for an empty suffix).
    pub fn object_frame(&self, o: usize, suffix: &str, context: &str) -> Result<Site, ScenarioError> {
        let prefix = &self.world.objects[o].frames;
        let name = if suffix.is_empty() {
            prefix.clone()
        } else {
            format!("{prefix}_{suffix}")
        };
        self.frame(Body::Object(o), &name, context)
    }

    /// A human frame by name.
    pub fn human(&self, name: &str, context: &str) -> Result<Site, ScenarioError> {
        self.frame(Body::Human, name, context)
    }

    /// The robot's tool centre point of `arm`.
    pub fn robot_tcp(&self, arm: Hand, context: &str) -> Result<Site, ScenarioError> {
        let name = match arm {
            Hand::Left => "left_tcp",
            Hand::Right => "right_tcp",
        };
        self.frame(Body::Robot, name, context)
    }

    /// The cane tip: the cane hand's power grasp, `length` along the shaft direction.
    pub fn cane_tip(&self, context: &str) -> Result<(Site, f64), ScenarioError> {
        let (hand, length, force) = self.cane.ok_or_else(|| ScenarioError::Invalid {
            context: context.to_owned(),
            problem: "the task needs a cane, but the subject profile has none".into(),
        })?;
        let Site::Frame { body, frame, .. } =
            self.human(&format!("{}_power_grasp", hand.prefix()), context)?
        else {
            unreachable!("a frame site")
        };
        Ok((
            Site::Frame {
                body,
                frame,
                offset_m: hand.cane_shaft() * length,
            },
            force,
        ))
    }
}
