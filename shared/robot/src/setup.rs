//! A planner for a cell: its robot, the robot's placement and home configuration, the collision
//! cylinders of its objects, and its table.

use assist_world::World;

use crate::arm::Robot;
use crate::config::PlannerConfig;
use crate::error::Result;
use crate::geometry::TableTop;
use crate::plan::Planner;
use crate::shapes::ObjectShape;

/// Thickness of the table top, m (`calibration/objects/table.urdf`).
pub const TABLE_THICKNESS_M: f64 = 0.04;

impl Planner {
    /// The planner of the cell `world`.
    pub fn from_world(world: &World, config: PlannerConfig) -> Result<Self> {
        let robot = Robot::new(
            world.robot.clone(),
            world.t_table_robot,
            world.robot_home.clone(),
            &config,
        )?;
        let shapes = world
            .objects
            .iter()
            .map(|o| {
                let symmetric = config.symmetric_objects.contains(&o.name);
                ObjectShape::from_urdf(&o.name, &o.urdf, symmetric)
            })
            .collect::<Result<Vec<_>>>()?;
        let t = &world.table;
        let table = TableTop {
            half_x_m: t.half_x_m,
            half_y_m: t.half_y_m,
            thickness_m: TABLE_THICKNESS_M,
        };
        Ok(Planner::new(robot, config, shapes, table))
    }
}
