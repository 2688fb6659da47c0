//! Which tasks the paper's Algorithm 1 chains, by rule: every task kind is a candidate (a task
//! that stands in a keyframe and its parent becomes a constancy between them, the parent's copy
//! dropped), except the rows of [`EXCLUDED`], each with its reason. The paper chains every task it
//! names; we exclude the relations that hold at an instant but do not persist, where a constancy
//! would freeze what should only stay inside its interval in every keyframe.

/// One exclusion from Algorithm 1's chaining.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Exclusion {
    /// The task kind (the scenario file's `task = "…"`).
    pub task: &'static str,
    /// The row label within the task that is excluded; `None`: every row of the task.
    pub row: Option<&'static str>,
    /// Why it is not chained.
    pub reason: &'static str,
}

/// The exclusions, one per task kind or row.
pub const EXCLUDED: [Exclusion; 9] = [
    Exclusion {
        task: "balance",
        row: None,
        reason: "the centre of pressure follows the posture: it must lie in the support in every \
                 keyframe, not stay where it was",
    },
    Exclusion {
        task: "cane",
        row: Some("cane_upright"),
        reason: "the shaft's tilt follows the arm (the tip rests where it is and is chained); it \
                 must stay within 15° of vertical in every keyframe, not keep its angle",
    },
    Exclusion {
        task: "keep_out",
        row: None,
        reason: "a clearance from the table edge holds at each instant; chained it would freeze \
                 the distance",
    },
    Exclusion {
        task: "clear",
        row: None,
        reason: "a collision clearance holds at each instant; chained it would freeze the distance",
    },
    Exclusion {
        task: "apart",
        row: None,
        reason: "a minimum distance between objects holds at each instant, not a fixed distance",
    },
    Exclusion {
        task: "pour",
        row: None,
        reason: "pouring is the action of one keyframe; its tilt and spout interval do not persist",
    },
    Exclusion {
        task: "lift",
        row: None,
        reason: "a minimum height above the table, not a height that persists",
    },
    Exclusion {
        task: "joint",
        row: None,
        reason: "a range each keyframe must keep, free to use another value in it (hold_joints is \
                 the chained one)",
    },
    Exclusion {
        task: "robot_reach",
        row: None,
        reason: "the robot's grasp of an intervened object belongs to its intervention keyframe \
                 (made by the build, not the scenario's tasks); the robot lets go afterwards",
    },
];

/// Whether Algorithm 1 may chain the row `label` of a task of kind `task`.
pub fn chained(task: &str, label: &str) -> bool {
    !EXCLUDED
        .iter()
        .any(|e| e.task == task && e.row.is_none_or(|r| r == label))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every kind is a candidate unless excluded; a row exclusion leaves the kind's other rows.
    #[test]
    fn exclusions_are_by_kind_or_by_row() {
        assert!(chained("grasp", "grasp_r_bottle_position"));
        assert!(chained("a_future_kind", "anything"));
        assert!(!chained("balance", "balance_cop"));
        assert!(!chained("cane", "cane_upright"));
        assert!(chained("cane", "cane_tip_xy"));
    }

    /// Each exclusion names a kind that exists (a scenario task, or the build's robot reach) and
    /// says why; each kind a file may name parses back to itself.
    #[test]
    fn exclusions_name_real_kinds_with_reasons() {
        use crate::spec::TaskSpec;
        for e in EXCLUDED {
            assert!(
                TaskSpec::KINDS.contains(&e.task) || e.task == "robot_reach",
                "{e:?}"
            );
            assert!(e.reason.len() > 20, "{e:?}");
        }
        for kind in TaskSpec::KINDS {
            let fields = match kind {
                "grasp" => ", hand = \"right\", object = \"o\"",
                "on_table" => ", object = \"o\"",
                "lift" => ", object = \"o\", min_m = 0.1",
                "pour" => ", object = \"o\", into = \"p\"",
                "apart" => ", a = \"o\", b = \"p\", min_m = 0.1",
                "keep_out" => ", frames = [], margin_m = 0.1",
                "clear" => ", frames = [], objects = [], min_m = 0.1",
                "hold_joints" => ", joints = []",
                "joint" => ", joint = \"j\", lo_deg = 0.0, hi_deg = 1.0",
                _ => "",
            };
            #[derive(serde::Deserialize)]
            struct One {
                t: TaskSpec,
            }
            let one: One = toml::from_str(&format!("t = {{ task = \"{kind}\"{fields} }}")).unwrap();
            assert_eq!(one.t.kind(), kind);
        }
    }
}
