//! The serde run report: one record per iteration of Algorithm 1.
//!
//! JSON schema (field names as serialised):
//! - `initial_scan_s`, `initial_frames`, `initial_rejected_frames`,
//!   `initial_unknown_poi_voxels`
//! - `iterations`: list of [`IterationRecord`]
//! - `termination`: [`Termination`], tagged by `reason`
//! - `contacts`: executor failures that were contacts with the environment
//! - `failures`: every executor failure, as text
//! - `wall_s`: wall time of the whole run

use crate::candidate::{Behavior, Candidate};
use crate::geom::FeetPose;
use crate::traits::ExecutionReport;
use serde::{Deserialize, Serialize};

/// Durations per Algorithm 1 function, seconds (the rows of Table II).
/// Planning functions are wall time; `walk_to`, `execute_mov_primitive` and
/// `observation` are the robot time the executor reports.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StepDurations {
    /// Generate2DMap (M2D, MU, M2D^e and M'3D).
    pub generate_2d_map: f64,
    /// GenPOIViewPoses (TARGET iterations; 0 otherwise).
    pub gen_poi_view_poses: f64,
    /// GenExplorationViewPoses (EXPLORATION iterations; 0 otherwise).
    pub gen_exploration_view_poses: f64,
    /// FilterPoses.
    pub filter_poses: f64,
    /// EvaluatePoses.
    pub evaluate_poses: f64,
    /// CheckMovPrimitiveCollisions, summed over the checked candidates.
    pub check_mov_primitive_collisions: f64,
    /// PlanWalkTo, summed over the checked candidates.
    pub plan_walk_to: f64,
    /// WalkTo, robot time.
    pub walk_to: f64,
    /// ExecuteMovPrimitive, robot time.
    pub execute_mov_primitive: f64,
    /// Observation, robot time.
    pub observation: f64,
    /// The check for TARGET views left at the start of an EXPLORATION
    /// iteration ([`crate::PlannerConfig::explore_only_for_target_views`];
    /// 0 when not run).
    #[serde(default)]
    pub target_views_left: f64,
}

/// What the check for TARGET views left found at the start of an
/// EXPLORATION iteration ([`crate::PlannerConfig::explore_only_for_target_views`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TargetViewsLeft {
    /// TARGET views generated (GenPOIViewPoses, no FilterPoses).
    pub generated: usize,
    /// Of them, the views whose feet lie in a cell the robot could still
    /// reach: connected (4-neighbours) to the robot's cell through cells of
    /// M2D not known to be blocked (free or unknown).
    pub open: usize,
    /// Open views whose gain upper bound ([`crate::GainEvaluator::bounds`])
    /// is at least `g_th`.
    pub bounded_above: usize,
    /// Views scored exactly, in decreasing order of their bound, before the
    /// answer was known.
    pub evaluated: usize,
    /// The best exact gain among them (0 when none was scored).
    pub best_gain: f64,
    /// Whether an open view has a gain of at least `g_th`.
    pub found: bool,
}

/// What the reachability check of one candidate found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "result")]
pub enum CheckOutcome {
    /// Feasible: collision-free and a walk plan exists.
    Feasible,
    /// The primitive collides with M'3D at `p_i`.
    PrimitiveCollision,
    /// No walk plan.
    WalkInfeasible {
        /// The footstep planner's reason.
        reason: String,
    },
}

/// One candidate checked for reachability, in the order checked.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CandidateCheck {
    /// Index in the filtered batch.
    pub index: usize,
    /// Its gain.
    pub gain: f64,
    /// The outcome.
    pub outcome: CheckOutcome,
}

/// How one iteration ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum IterationOutcome {
    /// A view was reached and observed.
    Observed,
    /// The best remaining gain was below `g_th` in TARGET: switched to EXPLORATION.
    LowGainSwitch,
    /// Every candidate with enough gain was unreachable in TARGET and the
    /// policy switched to EXPLORATION.
    UnreachableSwitch,
    /// The run ended in this iteration (see [`RunReport::termination`]).
    Terminated,
    /// WalkTo, ExecuteMovPrimitive or Observation failed.
    ExecutionFailed {
        /// The executor's error.
        error: String,
    },
}

/// The view chosen in an iteration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ChosenView {
    /// Index in the filtered batch.
    pub index: usize,
    /// Its gain.
    pub gain: f64,
    /// The candidate.
    pub candidate: Candidate,
}

/// One iteration of the main loop of Algorithm 1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IterationRecord {
    /// 0-based iteration number.
    pub index: usize,
    /// The behaviour the iteration ran in.
    pub behavior: Behavior,
    /// Feet pose at the start of the iteration.
    pub feet_before: FeetPose,
    /// Candidates generated.
    pub generated: usize,
    /// Candidates kept by FilterPoses.
    pub filtered: usize,
    /// Candidates evaluated, as the paper counts them: every candidate kept
    /// by FilterPoses (equal to `filtered`), each scored exactly or by an
    /// upper bound that proved it could not be chosen.
    pub evaluated: usize,
    /// Of those, the candidates whose gain was computed exactly (lazy
    /// EvaluatePoses, [`crate::planner::lazy`]); 0 in reports written
    /// before it was recorded.
    #[serde(default)]
    pub evaluated_exactly: usize,
    /// Of those, the candidates scored by their upper bound only
    /// (`evaluated - evaluated_exactly`); 0 in reports written before it
    /// was recorded.
    #[serde(default)]
    pub bounded_only: usize,
    /// Candidates that went through CheckMovPrimitiveCollisions.
    pub collision_checked: usize,
    /// Candidates that went on to PlanWalkTo.
    pub walk_planned: usize,
    /// Highest gain of the batch (the evaluator's unit: for eq. 11, metres
    /// squared summed over full-resolution pixels); `None` when no candidate
    /// was evaluated.
    pub best_gain: Option<f64>,
    /// The reachability checks in the order made.
    pub checks: Vec<CandidateCheck>,
    /// The chosen view, when one was feasible.
    pub chosen: Option<ChosenView>,
    /// Robot-time cost of executing it.
    pub execution: Option<ExecutionReport>,
    /// The gain the evaluator gives the chosen view right after its
    /// observation, with the same rule, ground maps and feet pose as the
    /// prediction `chosen.gain` (`None` when nothing was observed). The
    /// difference is what the observation revealed of what the gain
    /// counted; a value close to `chosen.gain` means that the prediction
    /// did not come true (see the planner's `memory` module).
    #[serde(default)]
    pub gain_after_observation: Option<f64>,
    /// Candidates of this iteration skipped at line 12 because they are
    /// remembered as fruitless and their gain has not changed.
    #[serde(default)]
    pub repeats_skipped: usize,
    /// In EXPLORATION iterations, what the check for TARGET views left
    /// found ([`crate::PlannerConfig::explore_only_for_target_views`];
    /// `None` when it did not run).
    #[serde(default)]
    pub target_views_left: Option<TargetViewsLeft>,
    /// Depth frames fused in this iteration.
    pub frames: usize,
    /// Depth frames the map rejected (non-finite pose, malformed image).
    pub rejected_frames: usize,
    /// Unknown voxels in the POI sphere at the end of the iteration (Fig. 11).
    pub unknown_poi_voxels: usize,
    /// How the iteration ended.
    pub outcome: IterationOutcome,
    /// Durations per function, seconds.
    pub durations_s: StepDurations,
}

impl IterationRecord {
    /// The record of iteration `index` as it starts: the behaviour and the
    /// feet pose it runs from, every count 0, nothing chosen or executed,
    /// zero durations and the outcome `Terminated` until the iteration
    /// says otherwise.
    pub fn new(index: usize, behavior: Behavior, feet_before: FeetPose) -> Self {
        Self {
            index,
            behavior,
            feet_before,
            generated: 0,
            filtered: 0,
            evaluated: 0,
            evaluated_exactly: 0,
            bounded_only: 0,
            collision_checked: 0,
            walk_planned: 0,
            best_gain: None,
            checks: Vec::new(),
            chosen: None,
            execution: None,
            gain_after_observation: None,
            repeats_skipped: 0,
            target_views_left: None,
            frames: 0,
            rejected_frames: 0,
            unknown_poi_voxels: 0,
            outcome: IterationOutcome::Terminated,
            durations_s: StepDurations::default(),
        }
    }
}

/// Why a run ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "reason")]
pub enum Termination {
    /// In EXPLORATION, no candidate had gain >= `g_th` (Algorithm 1 line 15).
    LowGainInExploration,
    /// In EXPLORATION there was no candidate at all.
    NoCandidates,
    /// Every candidate checked was unreachable and none was below `g_th`
    /// (the batch ran out, or `max_checks_per_iteration` was reached):
    /// the case Algorithm 1 omits.
    AllUnreachable {
        /// The behaviour at the time.
        behavior: Behavior,
    },
    /// In EXPLORATION, no TARGET view whose feet the robot could still
    /// reach has gain >= `g_th`: exploring could open no view of the POI
    /// (the extension of [`crate::PlannerConfig::explore_only_for_target_views`]).
    NoTargetViewLeft,
    /// `max_iterations` reached.
    MaxIterations,
    /// `max_consecutive_failures` exceeded.
    TooManyFailures {
        /// The last error.
        last_error: String,
    },
    /// The executor stopped the robot after a fault ([`crate::ExecError::Stopped`]:
    /// a fall, a lost connection, a motion that timed out); the run ended
    /// on it, whatever `max_consecutive_failures` allows.
    RobotFault {
        /// The error, as text (for a fall it starts "the robot was stopped:
        /// the robot fell: ").
        error: String,
        /// Whether the fault was a fall ([`crate::ExecError::Fall`]).
        fall: bool,
    },
}

impl Termination {
    /// Whether the run ended by Algorithm 1's own rules (lines 14-15, the
    /// omitted "all unreachable" case, or this crate's
    /// [`Termination::NoTargetViewLeft`]), not by the iteration cap, the
    /// executor's failures or a fault.
    pub fn is_algorithm_end(&self) -> bool {
        matches!(
            self,
            Termination::LowGainInExploration
                | Termination::NoCandidates
                | Termination::AllUnreachable { .. }
                | Termination::NoTargetViewLeft
        )
    }

    /// Whether the run ended on a fault of the robot (a real robot's
    /// program should exit non-zero).
    pub fn is_fault(&self) -> bool {
        matches!(self, Termination::RobotFault { .. })
    }
}

/// The report of a whole run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunReport {
    /// InitialScan robot time, seconds.
    pub initial_scan_s: f64,
    /// Frames fused by the initial scan.
    pub initial_frames: usize,
    /// Frames of the initial scan the map rejected.
    pub initial_rejected_frames: usize,
    /// Unknown voxels in the POI sphere after the initial scan.
    pub initial_unknown_poi_voxels: usize,
    /// One record per iteration.
    pub iterations: Vec<IterationRecord>,
    /// Why the run ended.
    pub termination: Termination,
    /// Executor failures that were contacts with the environment.
    pub contacts: usize,
    /// Every executor failure, as text, in order.
    pub failures: Vec<String>,
    /// Wall time of the run, seconds.
    pub wall_s: f64,
}

impl RunReport {
    /// This report with every wall-clock time set to 0 (the run's
    /// `wall_s` and the planner's own step durations; the robot times
    /// `walk_to`, `execute_mov_primitive` and `observation` stay): two runs
    /// with the same seed and inputs give equal reports once both are
    /// stripped, whatever the machine and its load.
    pub fn without_wall_times(&self) -> RunReport {
        let mut r = self.clone();
        r.wall_s = 0.0;
        for it in &mut r.iterations {
            let d = &mut it.durations_s;
            d.generate_2d_map = 0.0;
            d.gen_poi_view_poses = 0.0;
            d.gen_exploration_view_poses = 0.0;
            d.filter_poses = 0.0;
            d.evaluate_poses = 0.0;
            d.check_mov_primitive_collisions = 0.0;
            d.plan_walk_to = 0.0;
            d.target_views_left = 0.0;
        }
        r
    }
}

impl RunReport {
    /// Unknown POI voxels after the initial scan and after each iteration (Fig. 11's curve).
    pub fn unknown_curve(&self) -> Vec<usize> {
        std::iter::once(self.initial_unknown_poi_voxels)
            .chain(self.iterations.iter().map(|r| r.unknown_poi_voxels))
            .collect()
    }

    /// The iterations that reached and observed a view (the NBVs).
    pub fn nbvs(&self) -> impl Iterator<Item = &IterationRecord> {
        self.iterations
            .iter()
            .filter(|r| r.outcome == IterationOutcome::Observed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(index: usize, unknown: usize, outcome: IterationOutcome) -> IterationRecord {
        IterationRecord {
            unknown_poi_voxels: unknown,
            outcome,
            ..IterationRecord::new(index, Behavior::Target, FeetPose::default())
        }
    }

    #[test]
    fn unknown_curve_and_nbvs() {
        let r = RunReport {
            initial_scan_s: 1.0,
            initial_frames: 3,
            initial_rejected_frames: 0,
            initial_unknown_poi_voxels: 100,
            iterations: vec![
                record(0, 90, IterationOutcome::Observed),
                record(1, 90, IterationOutcome::LowGainSwitch),
                record(2, 70, IterationOutcome::Observed),
                record(3, 70, IterationOutcome::Terminated),
            ],
            termination: Termination::LowGainInExploration,
            contacts: 0,
            failures: Vec::new(),
            wall_s: 0.5,
        };
        assert_eq!(r.unknown_curve(), vec![100, 90, 90, 70, 70]);
        assert_eq!(r.nbvs().map(|i| i.index).collect::<Vec<_>>(), vec![0, 2]);
        let json = serde_json::to_string(&r).unwrap();
        assert!(json.contains("\"reason\":\"low_gain_in_exploration\""));
        let back: RunReport = serde_json::from_str(&json).unwrap();
        assert_eq!(back, r);
    }
}
