//! Speed and separation monitoring in the spirit of ISO/TS 15066 (5.5.4): while an arm moves, its
//! capsules are checked against the latest sensed person at the control rate, and the arm's speed
//! along its path is scaled so that it could stop before the person, approaching at
//! `human_speed_mps`, could reach it.
//!
//! The protective separation distance for a robot speed `v_r` (m/s), with the person's posture
//! sensed `age_s` ago:
//!
//! `S_p(v_r) = v_h (age + T_r + T_s) + v_r (T_r + T_s / 2) + C`
//!
//! (`v_h` the person's speed, `T_r` the reaction time of the adapter, `T_s` the arm's stopping
//! time at constant deceleration, `C` the intrusion distance and the sensing uncertainty). For a
//! separation `d` the arm may move at `v_r ≤ (d − v_h (age + T_r + T_s) − C) / (T_r + T_s / 2)`;
//! the speed scale is that bound over the arm's speed at full scale (its fastest point's, measured
//! by the caller; `robot_speed_mps` bounds it until measured), clamped to 0..=1.
//!
//! Placing a glass in front of a person brings the arm within 0.25 m of them (the adapter's tests
//! measure it), where separation alone (0.29 m at `v_h` = 1.6 m/s, a fresh posture) stops it for
//! good. So, as ISO/TS 15066 combines speed and separation monitoring with power and force
//! limiting, the arm keeps at least `contact_speed_mps` (a speed at which a transient contact is
//! tolerable; default ISO 10218-1's reduced speed, 0.25 m/s) until the sensed person comes within
//! `stop_m` of it (less than the planner's `clearance_person_m`: the person moved toward its path). There
//! it holds still (a protective stop); it resumes when the separation allows again, and the motion
//! is aborted when it stays stopped for longer than `abort_after_s`.

use serde::Deserialize;

use crate::geometry::Capsule;

/// Parameters of the separation monitor (`[separation]` of the adapter's TOML; m, s, m/s).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeparationConfig {
    /// The person's approach speed, m/s (ISO 13855's 1.6 m/s for the body, where the task allows).
    pub human_speed_mps: f64,
    /// Bound of the speed of any point of the moving arm at full scale until it is measured, m/s.
    pub robot_speed_mps: f64,
    /// The adapter's reaction time: control period plus the driver's latency, s.
    pub reaction_s: f64,
    /// The arm's stopping time from full speed, s.
    pub stop_time_s: f64,
    /// Intrusion distance and the posture's uncertainty, m.
    pub intrusion_m: f64,
    /// The slowest the arm moves while the person is farther than `stop_m` (power and force
    /// limiting), m/s.
    pub contact_speed_mps: f64,
    /// Closer than this to the sensed person the arm holds still, m.
    pub stop_m: f64,
    /// A motion stopped for separation this long is aborted, s.
    pub abort_after_s: f64,
}

impl Default for SeparationConfig {
    fn default() -> Self {
        Self {
            human_speed_mps: 1.6,
            robot_speed_mps: 1.0,
            reaction_s: 0.05,
            stop_time_s: 0.1,
            intrusion_m: 0.05,
            contact_speed_mps: 0.25,
            stop_m: 0.02,
            abort_after_s: 5.0,
        }
    }
}

impl SeparationConfig {
    /// Checks that every parameter is a finite non-negative number (speeds and the abort time
    /// positive); the error names the parameter.
    pub fn check(&self) -> Result<(), String> {
        let all = [
            ("human_speed_mps", self.human_speed_mps, false),
            ("robot_speed_mps", self.robot_speed_mps, true),
            ("reaction_s", self.reaction_s, false),
            ("stop_time_s", self.stop_time_s, false),
            ("intrusion_m", self.intrusion_m, false),
            ("contact_speed_mps", self.contact_speed_mps, false),
            ("stop_m", self.stop_m, false),
            ("abort_after_s", self.abort_after_s, true),
        ];
        for (name, v, positive) in all {
            if !v.is_finite() || v < 0.0 || (positive && v == 0.0) {
                return Err(format!(
                    "separation.{name} = {v} must be a {} number",
                    if positive { "positive" } else { "non-negative" }
                ));
            }
        }
        if self.reaction_s + self.stop_time_s <= 0.0 {
            return Err("separation.reaction_s + stop_time_s must be positive".into());
        }
        Ok(())
    }

    /// The protective separation distance at robot speed `robot_mps` with a posture `age_s` old, m.
    pub fn protective_distance_m(&self, robot_mps: f64, age_s: f64) -> f64 {
        self.human_speed_mps * (age_s.max(0.0) + self.reaction_s + self.stop_time_s)
            + robot_mps * (self.reaction_s + 0.5 * self.stop_time_s)
            + self.intrusion_m
    }

    /// The speed scale allowed at separation `separation_m` with a posture `age_s` old, for an arm
    /// whose fastest point moves at `full_speed_mps` at full scale: 0 (stop) within `stop_m`, else
    /// at least the contact speed's, up to 1 (full speed).
    pub fn speed_scale(&self, separation_m: f64, age_s: f64, full_speed_mps: f64) -> f64 {
        if separation_m.is_nan() || separation_m <= self.stop_m {
            return 0.0;
        }
        let margin = separation_m - self.protective_distance_m(0.0, age_s);
        let v_max = (margin / (self.reaction_s + 0.5 * self.stop_time_s)).max(self.contact_speed_mps);
        if full_speed_mps.is_nan() || full_speed_mps <= 0.0 {
            return 1.0;
        }
        (v_max / full_speed_mps).clamp(0.0, 1.0)
    }
}

/// The smallest surface distance between any of `arm` and any of `person`, m (∞ when either is
/// empty).
pub fn separation_m(arm: &[Capsule], person: &[Capsule]) -> f64 {
    arm.iter()
        .flat_map(|a| person.iter().map(move |p| a.distance(p)))
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;

    #[test]
    fn the_scale_is_zero_inside_the_stop_distance_and_full_far_away() {
        let c = SeparationConfig::default();
        c.check().unwrap();
        let stop = c.protective_distance_m(0.0, 0.1);
        // 1.6 × (0.1 + 0.05 + 0.1) + 0.05 = 0.45 m.
        assert!((stop - 0.45).abs() < 1e-12);
        // Inside it, the contact speed; within stop_m, nothing.
        assert_eq!(c.speed_scale(stop - 0.01, 0.1, 1.0), 0.25);
        assert_eq!(c.speed_scale(c.stop_m + 1e-3, 0.1, 1.0), 0.25);
        assert_eq!(c.speed_scale(c.stop_m, 0.1, 1.0), 0.0);
        assert_eq!(c.speed_scale(f64::INFINITY, 0.1, 1.0), 1.0);
        assert_eq!(c.speed_scale(f64::NAN, 0.1, 1.0), 0.0);
        // At the protective distance of half the full speed, half the full speed is allowed.
        let half = c.protective_distance_m(0.5 * c.robot_speed_mps, 0.1);
        assert!((c.speed_scale(half, 0.1, 1.0) - 0.5).abs() < 1e-12);
        // An arm half as fast may go at full scale; a held-still one too.
        assert!((c.speed_scale(half, 0.1, 0.5) - 1.0).abs() < 1e-12);
        assert_eq!(c.speed_scale(half, 0.1, 0.0), 1.0);
        // Near the person, the contact speed: a slow arm keeps more of its speed.
        assert_eq!(c.speed_scale(0.1, 0.1, 0.5), 0.5);
        // An older posture needs more room.
        assert!(c.speed_scale(half, 0.2, 1.0) < 0.5);
        let bad = SeparationConfig {
            robot_speed_mps: 0.0,
            ..c
        };
        assert!(bad.check().unwrap_err().contains("robot_speed_mps"));
    }

    #[test]
    fn separation_is_the_closest_surface_distance() {
        let cap = |x: f64, r: f64| Capsule {
            a: Point3::new(x, 0.0, 0.0),
            b: Point3::new(x, 0.0, 1.0),
            radius_m: r,
        };
        let d = separation_m(
            &[cap(0.0, 0.05), cap(2.0, 0.05)],
            &[cap(0.5, 0.1), cap(-3.0, 0.1)],
        );
        assert!((d - 0.35).abs() < 1e-12, "{d}");
        assert_eq!(separation_m(&[], &[cap(0.0, 0.1)]), f64::INFINITY);
    }
}
