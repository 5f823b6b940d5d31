//! Planner parameters: the biped's step set and limits, foot size, goal
//! tolerance, lattice resolution, costs and search budget. The defaults are
//! the NAO's (shared/reference/nao.md: the ROS footstep planner's 12-step set)
//! and the paper's tolerance (Section IV: 2 cm, 0.1 rad).

use super::types::FootstepError;
use serde::{Deserialize, Serialize};

/// A foot displacement relative to the support foot: the swing foot centre's
/// pose in the support foot's frame, written for the **left** foot stepping
/// from the right (support) foot, so `y > 0`. The right foot uses the mirror
/// image `(x, -y, -theta)`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StepOffset {
    /// Forward offset, metres.
    pub x: f64,
    /// Lateral offset (towards the swing side), metres.
    pub y: f64,
    /// Heading change (positive turns the swing foot outwards), radians.
    pub theta: f64,
}

impl StepOffset {
    /// A step offset.
    pub const fn new(x: f64, y: f64, theta: f64) -> Self {
        Self { x, y, theta }
    }
}

/// The reachable box of the swing foot relative to the support foot, in the
/// same left-foot convention as [`StepOffset`]. Every step the planner emits,
/// including the final adjustment steps, lies inside it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepLimits {
    /// Lower corner (the "max inverse step"), metres / radians.
    pub min: StepOffset,
    /// Upper corner (the "max step"), metres / radians.
    pub max: StepOffset,
}

impl Default for StepLimits {
    /// x in [-0.04, 0.08] m, y in [0.09, 0.16] m (nao.md's max step and max
    /// inverse step), theta in [-0.5, 0.5] rad: the 12-step set itself turns
    /// by 0.5 rad, beyond the walk engine's default MaxStepTheta 0.349 but
    /// within its maximum 0.523.
    fn default() -> Self {
        Self {
            min: StepOffset::new(-0.04, 0.09, -0.5),
            max: StepOffset::new(0.08, 0.16, 0.5),
        }
    }
}

impl StepLimits {
    /// Whether `s` lies in the box, with a tolerance `eps` on every axis.
    #[inline]
    pub fn contains(&self, s: &StepOffset, eps: f64) -> bool {
        s.x >= self.min.x - eps
            && s.x <= self.max.x + eps
            && s.y >= self.min.y - eps
            && s.y <= self.max.y + eps
            && s.theta >= self.min.theta - eps
            && s.theta <= self.max.theta + eps
    }

    /// `s` clipped into the box, axis by axis.
    #[inline]
    pub fn clip(&self, s: &StepOffset) -> StepOffset {
        StepOffset {
            x: s.x.clamp(self.min.x, self.max.x),
            y: s.y.clamp(self.min.y, self.max.y),
            theta: s.theta.clamp(self.min.theta, self.max.theta),
        }
    }
}

/// The NAO's 12-step set (the ROS footstep planner's, nao.md), left foot
/// relative to the right support foot.
pub fn nao_step_set() -> Vec<StepOffset> {
    const X: [f64; 12] = [
        0.0, 0.08, -0.04, 0.0, 0.05, 0.01, 0.015, 0.04, -0.03, 0.06, 0.04, -0.02,
    ];
    const Y: [f64; 12] = [
        0.16, 0.09, 0.09, 0.12, 0.14, 0.13, 0.10, 0.12, 0.12, 0.12, 0.10, 0.12,
    ];
    const T: [f64; 12] = [0.0, 0.0, 0.0, 0.0, 0.0, -0.5, 0.5, 0.3, 0.5, 0.0, 0.0, 0.0];
    (0..12).map(|k| StepOffset::new(X[k], Y[k], T[k])).collect()
}

/// Parameters of [`FootstepPlanner`](super::FootstepPlanner). `Default` is the NAO.
///
/// Cost model: a step costs `hypot(dx, dy - separation) + step_cost +
/// turn_cost * |dtheta|` (metre-equivalents), where `(dx, dy, dtheta)` is the
/// step in the left-foot convention; the first term is how far the feet
/// midpoint moves in a steady gait.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FootstepParams {
    /// The discrete step set (left foot from the right support foot; mirrored
    /// for the right foot). Default: the NAO's 12 steps of nao.md.
    pub steps: Vec<StepOffset>,
    /// Reachable box of a step; every step of `steps` must lie inside.
    /// Default: see [`StepLimits::default`].
    pub limits: StepLimits,
    /// Sole length along the foot's x axis, metres (default 0.16).
    pub foot_length: f64,
    /// Sole width along the foot's y axis, metres (default 0.088).
    pub foot_width: f64,
    /// Distance between the foot centres when standing, metres (default
    /// 0.095): the feet of a feet-midpoint pose `(x, y, theta)` stand at
    /// `+-separation / 2` along its y axis.
    pub separation: f64,
    /// Goal tolerance on each foot's position, metres (default 0.02, the paper's).
    pub goal_position_tolerance: f64,
    /// Goal tolerance on each foot's heading, radians (default 0.1, the paper's).
    pub goal_angle_tolerance: f64,
    /// Position resolution of the state lattice used to detect duplicate
    /// states, metres (default 0.02).
    pub lattice_resolution: f64,
    /// Heading bins of the state lattice per turn (default 32).
    pub lattice_angle_bins: u32,
    /// Constant cost per step, metre-equivalents (default 0.05).
    pub step_cost: f64,
    /// Cost per radian of relative foot rotation, metre-equivalents per
    /// radian (default 0.05).
    pub turn_cost: f64,
    /// Heuristic inflation of the first ARA* iteration (default 2.0; >= 1).
    pub initial_weight: f64,
    /// Decrease of the inflation between ARA* iterations (default 0.5; > 0).
    pub weight_decrement: f64,
    /// Expansion budget for finding the first plan (default 200 000). The
    /// primary budget: it makes the result a function of the input only.
    pub max_expansions: usize,
    /// Further expansions allowed for the anytime refinement once a plan
    /// exists (default 2 000); the best plan found so far is returned.
    pub refine_expansions: usize,
    /// Wall-time cap for one query, seconds (default infinite: none).
    /// `max_expansions` bounds every query deterministically; a finite cap
    /// is a guard a caller may add against pathological inputs, but when it
    /// fires the result depends on the machine's speed and load, so the same
    /// seed no longer gives the same run (with 5 s, loaded CI machines
    /// refused plans an idle one found).
    pub time_cap: f64,
}

impl Default for FootstepParams {
    fn default() -> Self {
        Self {
            steps: nao_step_set(),
            limits: StepLimits::default(),
            foot_length: 0.16,
            foot_width: 0.088,
            separation: 0.095,
            goal_position_tolerance: 0.02,
            goal_angle_tolerance: 0.1,
            lattice_resolution: 0.02,
            lattice_angle_bins: 32,
            step_cost: 0.05,
            turn_cost: 0.05,
            initial_weight: 2.0,
            weight_decrement: 0.5,
            max_expansions: 200_000,
            refine_expansions: 2_000,
            time_cap: f64::INFINITY,
        }
    }
}

fn positive(what: &'static str, v: f64) -> Result<(), FootstepError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(FootstepError::InvalidParams {
            what,
            value: v,
            expected: "finite and > 0",
        })
    }
}

fn non_negative(what: &'static str, v: f64) -> Result<(), FootstepError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(FootstepError::InvalidParams {
            what,
            value: v,
            expected: "finite and >= 0",
        })
    }
}

impl FootstepParams {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), FootstepError> {
        positive("foot_length", self.foot_length)?;
        positive("foot_width", self.foot_width)?;
        positive("separation", self.separation)?;
        non_negative("goal_position_tolerance", self.goal_position_tolerance)?;
        non_negative("goal_angle_tolerance", self.goal_angle_tolerance)?;
        positive("lattice_resolution", self.lattice_resolution)?;
        non_negative("step_cost", self.step_cost)?;
        non_negative("turn_cost", self.turn_cost)?;
        positive("weight_decrement", self.weight_decrement)?;
        if self.time_cap.is_nan() || self.time_cap <= 0.0 {
            return Err(FootstepError::InvalidParams {
                what: "time_cap",
                value: self.time_cap,
                expected: "> 0 seconds (infinite: no cap)",
            });
        }
        if !(self.initial_weight.is_finite() && self.initial_weight >= 1.0) {
            return Err(FootstepError::InvalidParams {
                what: "initial_weight",
                value: self.initial_weight,
                expected: "finite and >= 1",
            });
        }
        if !(1..=256).contains(&self.lattice_angle_bins) {
            return Err(FootstepError::InvalidParams {
                what: "lattice_angle_bins",
                value: self.lattice_angle_bins as f64,
                expected: "1 to 256",
            });
        }
        if self.max_expansions == 0 {
            return Err(FootstepError::InvalidParams {
                what: "max_expansions",
                value: 0.0,
                expected: ">= 1",
            });
        }
        let l = &self.limits;
        for (what, lo, hi) in [
            ("limits.x", l.min.x, l.max.x),
            ("limits.y", l.min.y, l.max.y),
            ("limits.theta", l.min.theta, l.max.theta),
        ] {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(FootstepError::InvalidParams {
                    what,
                    value: hi - lo,
                    expected: "finite with min <= max",
                });
            }
        }
        if l.min.theta < -std::f64::consts::PI || l.max.theta > std::f64::consts::PI {
            return Err(FootstepError::InvalidParams {
                what: "limits.theta",
                value: l.max.theta.max(-l.min.theta),
                expected: "within [-pi, pi]",
            });
        }
        if l.min.y <= 0.0 {
            return Err(FootstepError::InvalidParams {
                what: "limits.min.y",
                value: l.min.y,
                expected: "> 0 (the swing foot lands on its own side)",
            });
        }
        if self.steps.is_empty() {
            return Err(FootstepError::InvalidParams {
                what: "steps",
                value: 0.0,
                expected: "at least one step",
            });
        }
        for s in &self.steps {
            if !(s.x.is_finite() && s.y.is_finite() && s.theta.is_finite()) {
                return Err(FootstepError::InvalidParams {
                    what: "steps (component)",
                    value: f64::NAN,
                    expected: "finite",
                });
            }
            if !l.contains(s, 1e-12) {
                return Err(FootstepError::InvalidParams {
                    what: "steps (outside limits)",
                    value: s.x,
                    expected: "every step inside `limits`",
                });
            }
        }
        Ok(())
    }

    /// The largest translation cost of a step inside the limits, metres:
    /// `hypot(max |dx|, max |dy - separation|)`.
    pub fn max_advance(&self) -> f64 {
        let l = &self.limits;
        let ax = l.min.x.abs().max(l.max.x.abs());
        let ay = (l.min.y - self.separation)
            .abs()
            .max((l.max.y - self.separation).abs());
        ax.hypot(ay)
    }

    /// Cost of a step given in the left-foot convention (metre-equivalents).
    #[inline]
    pub fn step_cost_of(&self, s: &StepOffset) -> f64 {
        s.x.hypot(s.y - self.separation) + self.step_cost + self.turn_cost * s.theta.abs()
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_has_the_nao_set() {
        let p = FootstepParams::default();
        p.validate().unwrap();
        assert_eq!(p.steps.len(), 12);
        assert_eq!(p.steps[1], StepOffset::new(0.08, 0.09, 0.0));
        assert!((p.max_advance() - 0.08f64.hypot(0.065)).abs() < 1e-12);
    }

    #[test]
    fn a_step_outside_the_limits_is_rejected() {
        let p = FootstepParams {
            steps: vec![StepOffset::new(0.2, 0.1, 0.0)],
            ..Default::default()
        };
        assert!(matches!(
            p.validate(),
            Err(FootstepError::InvalidParams { .. })
        ));
    }
}
