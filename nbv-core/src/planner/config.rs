//! Planner configuration (Table I defaults).

use crate::error::PlannerError;
use crate::grid::GroundMapParams;
use crate::regions::RobotRegions;
use serde::{Deserialize, Serialize};

/// The paper's gain threshold `g_th` (Table I), in full-resolution (640 x 480) pixel units times m^2.
pub const DEFAULT_GAIN_THRESHOLD: f64 = 5500.0;

/// What to do when every candidate with enough gain is unreachable (the case
/// Algorithm 1 omits).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UnreachablePolicy {
    /// End the run (the paper's "the task also terminates"). Default.
    Terminate,
    /// In TARGET, switch to EXPLORATION and go on; in EXPLORATION, end the run.
    SwitchToExploration,
}

/// Configuration of [`crate::Planner`].
///
/// Choices where Algorithm 1 is silent, fixed here rather than configured:
/// - an empty candidate set (none generated, or none kept by FilterPoses)
///   counts as "no gain above `g_th`": TARGET switches to EXPLORATION,
///   EXPLORATION ends the run with [`crate::Termination::NoCandidates`];
/// - ties in gain are checked in order of the lower candidate index;
/// - a candidate with exactly `g_th` is checked (line 13 tests `g_i < g_th`);
/// - after a failed WalkTo / ExecuteMovPrimitive / Observation the behaviour
///   is kept and the next iteration plans from the robot's new feet pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlannerConfig {
    /// Gain threshold `g_th` (Table I default 5500). Finite and >= 0.
    pub gain_threshold: f64,
    /// Most iterations of the main loop before the run ends with
    /// [`crate::Termination::MaxIterations`] (default 30).
    pub max_iterations: usize,
    /// What to do when every candidate is unreachable (default `Terminate`).
    pub on_all_unreachable: UnreachablePolicy,
    /// Consecutive executor failures (walk, primitive, observation) tolerated
    /// before the run ends with [`crate::Termination::TooManyFailures`]
    /// (default 3): the run ends at failure number
    /// `max_consecutive_failures + 1`, so 0 ends it on the first failure.
    /// The count resets only when a view is reached and observed; an
    /// iteration that executes nothing (a behaviour switch) leaves it as is.
    pub max_consecutive_failures: usize,
    /// Most candidates checked for reachability in one iteration before it is
    /// treated as "all unreachable" (default `usize::MAX`: all of them). At
    /// least 1. A candidate below `g_th` ends the checks first, so reaching
    /// the cap is never mistaken for low gain.
    pub max_checks_per_iteration: usize,
    /// Parameters of M2D, MU, M2D^e and M'3D (Table I defaults).
    pub ground: GroundMapParams,
    /// Regions known free in every iteration (default none). Each
    /// iteration the planner builds the derived maps with these plus the
    /// executor's body regions (`MotionExecutor::body_regions`, added to
    /// `free`) and swept regions (`MotionExecutor::blind_regions`, added to
    /// `blind`).
    #[serde(default)]
    pub known_free: RobotRegions,
    /// Whether line 12 skips remembered fruitless candidates (default
    /// `true`; see the planner's `memory` module docs: a candidate whose
    /// execution failed, or whose observation revealed less than
    /// `repeat_tolerance` of its gain, is not executed again while its gain
    /// has not changed). `false` is the paper's memoryless Algorithm 1.
    #[serde(default = "default_avoid_repeats")]
    pub avoid_repeats: bool,
    /// Relative tolerance of "fruitless" and "unchanged", a fraction of the
    /// gain in `[0, 1)` (default 0.05): an observation is fruitless when the
    /// view's gain right after it is at least `1 - repeat_tolerance` of the
    /// gain it was chosen with, and a remembered candidate's gain is
    /// unchanged while it lies within this fraction of the remembered gain.
    #[serde(default = "default_repeat_tolerance")]
    pub repeat_tolerance: f64,
    /// Whether EXPLORATION ends the run once no TARGET view is left
    /// (default `true`; the planner's `target_left` module docs): at the
    /// start of each EXPLORATION iteration the TARGET views of the
    /// generator (GenPOIViewPoses, before FilterPoses) whose feet the
    /// robot could still reach are scored, and when none has a gain of at
    /// least `g_th` the run ends with
    /// [`crate::Termination::NoTargetViewLeft`]. Exploring then could
    /// open no view of the POI, the purpose the paper gives EXPLORATION
    /// (Section III-A). `false` is the paper's listing, which explores
    /// until every EXPLORATION gain is below `g_th`.
    #[serde(default = "default_explore_only_for_target_views")]
    pub explore_only_for_target_views: bool,
}

fn default_explore_only_for_target_views() -> bool {
    true
}

fn default_avoid_repeats() -> bool {
    true
}

fn default_repeat_tolerance() -> f64 {
    0.05
}

impl Default for PlannerConfig {
    fn default() -> Self {
        Self {
            gain_threshold: DEFAULT_GAIN_THRESHOLD,
            max_iterations: 30,
            on_all_unreachable: UnreachablePolicy::Terminate,
            max_consecutive_failures: 3,
            max_checks_per_iteration: usize::MAX,
            ground: GroundMapParams::default(),
            known_free: RobotRegions::default(),
            avoid_repeats: default_avoid_repeats(),
            repeat_tolerance: default_repeat_tolerance(),
            explore_only_for_target_views: default_explore_only_for_target_views(),
        }
    }
}

impl PlannerConfig {
    /// Checks every value; the error says which and why.
    pub fn validate(&self) -> Result<(), PlannerError> {
        if !self.gain_threshold.is_finite() || self.gain_threshold < 0.0 {
            return Err(PlannerError::invalid_config(
                "gain_threshold",
                format!("must be finite and >= 0, got {}", self.gain_threshold),
            ));
        }
        if self.max_iterations == 0 {
            return Err(PlannerError::invalid_config(
                "max_iterations",
                "must be at least 1",
            ));
        }
        if self.max_checks_per_iteration == 0 {
            return Err(PlannerError::invalid_config(
                "max_checks_per_iteration",
                "must be at least 1",
            ));
        }
        if !(self.repeat_tolerance.is_finite() && (0.0..1.0).contains(&self.repeat_tolerance)) {
            return Err(PlannerError::invalid_config(
                "repeat_tolerance",
                format!("must be in [0, 1), got {}", self.repeat_tolerance),
            ));
        }
        self.ground
            .validate()
            .map_err(|e| PlannerError::invalid_config_from("ground", e))?;
        self.known_free
            .validate()
            .map_err(|e| PlannerError::invalid_config_from("known_free", e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_table_one_and_valid() {
        let c = PlannerConfig::default();
        assert_eq!(c.gain_threshold, 5500.0);
        assert_eq!(c.max_iterations, 30);
        assert_eq!(c.on_all_unreachable, UnreachablePolicy::Terminate);
        assert_eq!(c.max_consecutive_failures, 3);
        assert_eq!(c.max_checks_per_iteration, usize::MAX);
        assert_eq!(c.ground, GroundMapParams::default());
        assert_eq!(c.known_free, RobotRegions::none());
        assert!(c.avoid_repeats);
        assert_eq!(c.repeat_tolerance, 0.05);
        assert!(c.explore_only_for_target_views);
        assert!(c.validate().is_ok());
    }

    #[test]
    fn config_round_trips_through_json() {
        let c = PlannerConfig {
            on_all_unreachable: UnreachablePolicy::SwitchToExploration,
            ..PlannerConfig::default()
        };
        let json = serde_json::to_string(&c).unwrap();
        assert!(json.contains("\"switch_to_exploration\""));
        let back: PlannerConfig = serde_json::from_str(&json).unwrap();
        assert_eq!(back, c);
    }

    #[test]
    fn invalid_values_name_the_field() {
        let c = PlannerConfig {
            gain_threshold: -1.0,
            ..PlannerConfig::default()
        };
        assert!(c
            .validate()
            .unwrap_err()
            .to_string()
            .contains("gain_threshold"));
        let c = PlannerConfig {
            max_iterations: 0,
            ..PlannerConfig::default()
        };
        assert!(c
            .validate()
            .unwrap_err()
            .to_string()
            .contains("max_iterations"));
        for bad in [-0.1, 1.0, f64::NAN] {
            let c = PlannerConfig {
                repeat_tolerance: bad,
                ..PlannerConfig::default()
            };
            assert!(c
                .validate()
                .unwrap_err()
                .to_string()
                .contains("repeat_tolerance"));
        }
        let mut c = PlannerConfig::default();
        c.ground.cell = -1.0;
        assert!(c.validate().unwrap_err().to_string().contains("ground map"));
    }
}
