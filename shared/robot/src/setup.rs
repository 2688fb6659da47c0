//! A planner for a scenario: the scenario's robot, its placement and home configuration, the
//! collision cylinders of its objects, and its table.

use std::path::Path;

use assist_scenario::Scenario;

use crate::arm::Robot;
use crate::config::PlannerConfig;
use crate::error::Result;
use crate::geometry::TableTop;
use crate::plan::Planner;
use crate::shapes::ObjectShape;

/// Thickness of the table top, m (`calibration/objects/table.urdf`).
pub const TABLE_THICKNESS_M: f64 = 0.04;

impl Planner {
    /// The planner of `scenario` (its files relative to `calibration_dir`).
    pub fn from_scenario(scenario: &Scenario, calibration_dir: &Path, config: PlannerConfig) -> Result<Self> {
        let robot = Robot::new(
            scenario.scene.robot.clone(),
            scenario.scene.t_table_robot,
            scenario.robot_home.clone(),
            &config,
        )?;
        let shapes = scenario
            .spec
            .objects
            .iter()
            .map(|o| {
                let symmetric = config.symmetric_objects.contains(&o.name);
                ObjectShape::from_urdf(&o.name, calibration_dir.join(&o.urdf), symmetric)
            })
            .collect::<Result<Vec<_>>>()?;
        let t = &scenario.scene.table;
        let table = TableTop {
            half_x_m: t.half_x_m,
            half_y_m: t.half_y_m,
            thickness_m: TABLE_THICKNESS_M,
        };
        Ok(Planner::new(robot, config, shapes, table))
    }
}
