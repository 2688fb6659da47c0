//! Time parameterisation: rest-to-rest segments between waypoints, each a trapezoidal speed profile
//! along the straight joint-space line, synchronised so that every axis stays within its speed and
//! acceleration limit. Sampling, and the limit check applied to every command.

use crate::arm::{AxisLimits, AXES};

/// Positions of the 8 axes of one arm: 7 joints (rad) and the gripper (m per finger).
pub type Axes = [f64; AXES];

/// One rest-to-rest segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Start time from the trajectory's start, s.
    pub start_s: f64,
    /// Duration, s.
    pub duration_s: f64,
    /// Start positions.
    pub from: Axes,
    /// End positions.
    pub to: Axes,
    /// Peak of ds/dt along the unit path parameter s, 1/s.
    peak_rate: f64,
    /// Acceleration of s, 1/s².
    accel: f64,
    /// Duration of the acceleration (and of the deceleration) phase, s.
    ramp_s: f64,
}

impl Segment {
    /// The fastest segment from `from` to `to` within `limits`, starting at `start_s`.
    pub fn new(from: Axes, to: Axes, limits: &AxisLimits, start_s: f64) -> Self {
        let mut peak_rate = f64::INFINITY;
        let mut accel = f64::INFINITY;
        for k in 0..AXES {
            let d = (to[k] - from[k]).abs();
            if d > 1e-12 {
                peak_rate = peak_rate.min(limits.velocity[k] / d);
                accel = accel.min(limits.acceleration[k] / d);
            }
        }
        if !peak_rate.is_finite() {
            return Self {
                start_s,
                duration_s: 0.0,
                from,
                to,
                peak_rate: 0.0,
                accel: 0.0,
                ramp_s: 0.0,
            };
        }
        // Unit distance: triangle if the peak rate cannot be reached.
        let (ramp_s, duration_s) = if peak_rate * peak_rate / accel >= 1.0 {
            let ramp = (1.0 / accel).sqrt();
            peak_rate = accel * ramp;
            (ramp, 2.0 * ramp)
        } else {
            let ramp = peak_rate / accel;
            (ramp, 1.0 / peak_rate + ramp)
        };
        Self {
            start_s,
            duration_s,
            from,
            to,
            peak_rate,
            accel,
            ramp_s,
        }
    }

    /// Path parameter s ∈ [0, 1] and its rate ds/dt at local time `t` s.
    fn progress(&self, t: f64) -> (f64, f64) {
        if self.duration_s <= 0.0 || t >= self.duration_s {
            return (1.0, 0.0);
        }
        let t = t.max(0.0);
        let (a, v, r, big_t) = (self.accel, self.peak_rate, self.ramp_s, self.duration_s);
        if t < r {
            (0.5 * a * t * t, a * t)
        } else if t <= big_t - r {
            (0.5 * a * r * r + v * (t - r), v)
        } else {
            let left = big_t - t;
            (1.0 - 0.5 * a * left * left, a * left)
        }
    }

    /// Positions and velocities at local time `t` s.
    pub fn sample(&self, t: f64) -> (Axes, Axes) {
        let (s, rate) = self.progress(t);
        let mut p = [0.0; AXES];
        let mut v = [0.0; AXES];
        for k in 0..AXES {
            let d = self.to[k] - self.from[k];
            p[k] = self.from[k] + s * d;
            v[k] = rate * d;
        }
        (p, v)
    }
}

/// A joint trajectory of one arm: rest-to-rest segments through waypoints.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory {
    /// The segments, in time order, each starting where the previous one ends.
    pub segments: Vec<Segment>,
}

impl Trajectory {
    /// The fastest rest-to-rest trajectory through `waypoints` within `limits`.
    pub fn through(waypoints: &[Axes], limits: &AxisLimits) -> Self {
        let mut segments = Vec::with_capacity(waypoints.len().saturating_sub(1));
        let mut t = 0.0;
        for w in waypoints.windows(2) {
            let s = Segment::new(w[0], w[1], limits, t);
            t += s.duration_s;
            segments.push(s);
        }
        Self { segments }
    }

    /// Total duration, s.
    pub fn duration_s(&self) -> f64 {
        self.segments.last().map_or(0.0, |s| s.start_s + s.duration_s)
    }

    /// Start time of segment `index`, s (the duration if past the end).
    pub fn segment_start_s(&self, index: usize) -> f64 {
        self.segments.get(index).map_or(self.duration_s(), |s| s.start_s)
    }

    /// Positions and velocities at time `t` s (held at the ends).
    pub fn sample(&self, t: f64) -> (Axes, Axes) {
        let Some(first) = self.segments.first() else {
            return ([0.0; AXES], [0.0; AXES]);
        };
        if t <= 0.0 {
            return (first.from, [0.0; AXES]);
        }
        let i = self
            .segments
            .partition_point(|s| s.start_s <= t)
            .saturating_sub(1);
        let s = &self.segments[i];
        s.sample(t - s.start_s)
    }

    /// Uniform samples (time, positions, velocities) from 0 to the end inclusive, at most `max`
    /// of them and at least `min_dt_s` apart.
    pub fn samples(&self, max: usize, min_dt_s: f64) -> Vec<(f64, Axes, Axes)> {
        let n = self.sample_count(max, min_dt_s);
        (0..n)
            .map(|i| {
                let t = self.sample_time(i, n);
                let (p, v) = self.sample(t);
                (t, p, v)
            })
            .collect()
    }

    /// How many samples [`Self::samples`] takes with `max` and `min_dt_s`.
    pub fn sample_count(&self, max: usize, min_dt_s: f64) -> usize {
        let total = self.duration_s();
        if total <= 0.0 {
            1
        } else {
            ((total / min_dt_s).ceil() as usize + 1).clamp(2, max.max(2))
        }
    }

    /// The time of sample `i` of `n` uniform samples from 0 to the end inclusive, s.
    pub fn sample_time(&self, i: usize, n: usize) -> f64 {
        if n == 1 {
            0.0
        } else {
            self.duration_s() * i as f64 / (n - 1) as f64
        }
    }
}

/// A limit broken by a sampled trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitViolation {
    /// Sample index.
    pub point: usize,
    /// Axis (0..6 joints, 7 gripper).
    pub axis: usize,
    /// Which limit: `position`, `velocity`, `acceleration`, `time`, `non-finite`.
    pub kind: &'static str,
    /// The value and the limit, in the axis' unit.
    pub value: f64,
    /// The limit.
    pub limit: f64,
}

impl std::fmt::Display for LimitViolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "point {} axis {}: {} {:.6} beyond the limit {:.6}",
            self.point, self.axis, self.kind, self.value, self.limit
        )
    }
}

/// Checks sampled points (time s, positions, velocities) against `limits`: positions within range,
/// velocities and the finite-difference speed within the speed limit, finite-difference
/// accelerations within the acceleration limit (relative slack `slack`, e.g. 1e-6), times increasing.
pub fn check_limits(
    points: &[(f64, Axes, Axes)],
    limits: &AxisLimits,
    slack: f64,
) -> Result<(), LimitViolation> {
    let over = |value: f64, limit: f64| value.abs() > limit * (1.0 + slack) + 1e-12;
    for (i, (t, p, v)) in points.iter().enumerate() {
        for k in 0..AXES {
            let fail = |kind, value, limit| LimitViolation {
                point: i,
                axis: k,
                kind,
                value,
                limit,
            };
            if !(t.is_finite() && p[k].is_finite() && v[k].is_finite()) {
                return Err(fail("non-finite", p[k], 0.0));
            }
            let tol = 1e-9 + slack * (limits.upper[k] - limits.lower[k]).abs().min(1.0);
            if p[k] < limits.lower[k] - tol {
                return Err(fail("position", p[k], limits.lower[k]));
            }
            if p[k] > limits.upper[k] + tol {
                return Err(fail("position", p[k], limits.upper[k]));
            }
            if over(v[k], limits.velocity[k]) {
                return Err(fail("velocity", v[k], limits.velocity[k]));
            }
        }
        if i == 0 {
            continue;
        }
        let (t0, p0, v0) = &points[i - 1];
        let dt = t - t0;
        if dt <= 0.0 {
            return Err(LimitViolation {
                point: i,
                axis: 0,
                kind: "time",
                value: *t,
                limit: *t0,
            });
        }
        for k in 0..AXES {
            let finite_differences = [
                ("velocity", (p[k] - p0[k]) / dt, limits.velocity[k]),
                ("acceleration", (v[k] - v0[k]) / dt, limits.acceleration[k]),
            ];
            for (kind, value, limit) in finite_differences {
                if over(value, limit) {
                    return Err(LimitViolation {
                        point: i,
                        axis: k,
                        kind,
                        value,
                        limit,
                    });
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> AxisLimits {
        AxisLimits {
            lower: [-3.0; AXES],
            upper: [3.0; AXES],
            velocity: [1.0; AXES],
            acceleration: [2.0; AXES],
        }
    }

    #[test]
    fn a_trapezoid_has_the_textbook_duration_and_stays_within_limits() {
        let mut to = [0.0; AXES];
        to[0] = 1.0; // 1 rad at 1 rad/s and 2 rad/s²: 0.5 s up, 0.5 s cruise, 0.5 s down.
        to[1] = 0.25; // synchronised: the same profile, scaled.
        let t = Trajectory::through(&[[0.0; AXES], to], &limits());
        assert!((t.duration_s() - 1.5).abs() < 1e-12);
        let (mid, v) = t.sample(0.75);
        assert!((mid[0] - 0.5).abs() < 1e-12 && (mid[1] - 0.125).abs() < 1e-12);
        assert!((v[0] - 1.0).abs() < 1e-12);
        assert_eq!(t.sample(9.0).0, to);
        check_limits(&t.samples(1000, 0.01), &limits(), 1e-6).unwrap();
        // A short move never reaches the speed limit: a triangle of 2·sqrt(d/a).
        let mut short = [0.0; AXES];
        short[2] = 0.1;
        let t = Trajectory::through(&[[0.0; AXES], short], &limits());
        assert!((t.duration_s() - 2.0 * (0.1f64 / 2.0).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn the_limit_check_catches_speed_acceleration_position_and_time() {
        let mut to = [0.0; AXES];
        to[3] = 1.0;
        let points = Trajectory::through(&[[0.0; AXES], to], &limits()).samples(200, 0.01);
        let twice_as_fast: Vec<_> = points
            .iter()
            .map(|(t, p, v)| (t * 0.5, *p, v.map(|x| x * 2.0)))
            .collect();
        // Twice as fast: 4× the acceleration (found first), and with a loose acceleration limit 2× the speed.
        assert_eq!(
            check_limits(&twice_as_fast, &limits(), 1e-6).unwrap_err().kind,
            "acceleration"
        );
        let loose = AxisLimits {
            acceleration: [100.0; AXES],
            ..limits()
        };
        let e = check_limits(&twice_as_fast, &loose, 1e-6).unwrap_err();
        assert_eq!((e.axis, e.kind), (3, "velocity"));
        let mut jerky = points.clone();
        jerky[50].2[3] -= 0.5; // a velocity drop: finite-difference deceleration 50 rad/s²
        let e = check_limits(&jerky, &limits(), 1e-6).unwrap_err();
        assert_eq!(e.kind, "acceleration");
        let mut outside = points.clone();
        outside[10].1[5] = 3.5;
        assert_eq!(
            check_limits(&outside, &limits(), 1e-6).unwrap_err().kind,
            "position"
        );
        let mut backwards = points;
        backwards[20].0 = backwards[19].0;
        assert_eq!(
            check_limits(&backwards, &limits(), 1e-6).unwrap_err().kind,
            "time"
        );
    }
}
