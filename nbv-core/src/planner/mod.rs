//! `Planner<M, G, E, X>`: Algorithm 1 of the paper, line by line.
//!
//! ```text
//!  1: M3D <- InitialScan()                                 initial_scan
//!  2: behavior <- TARGET                                   initial_scan
//!  3: loop                                                 Planner::run
//!  4:   M2D <- Generate2DMap(M3D)  (and MU, M2D^e, M'3D)   generate_2d_map
//!       (extension) EXPLORATION: a TARGET view left?       target_views_left
//!  5-9: candidates <- GenPOIViewPoses | GenExplorationViewPoses
//!                                                          gen_view_poses
//! 10:   candidates <- FilterPoses(candidates)              filter_poses
//! 11:   gains <- EvaluatePoses(candidates, M3D, behavior)  evaluate_and_check_poses
//! 12:   for candidates by decreasing gain:                 evaluate_and_check_poses
//! 13:     if g < g_th:                                     no_view_reached
//! 14-15:    if EXPLORATION: terminate                      no_view_reached
//! 17:       behavior <- EXPLORATION; next iteration        no_view_reached
//! 20:     if CheckMovPrimitiveCollisions and PlanWalkTo:   evaluate_and_check_poses
//! 21-23:    WalkTo; ExecuteMovPrimitive; Observation       walk_execute_observe
//! 24:       behavior <- TARGET; next iteration             after_execution
//!       (omitted in the paper) every candidate unreachable: terminate, or
//!       switch to EXPLORATION per [`UnreachablePolicy`]    no_view_reached
//! ```
//!
//! The right-hand column names the private method of [`Planner`] (in the
//! `steps` module) that implements the line; [`Planner::run`] is line 3's
//! loop over them: `initial_scan`, then `iteration` (lines 4-27: the
//! methods above in the listing's order, then `end_iteration`, which
//! records the iteration and makes the behaviour switch of lines 17 / 24)
//! until the run ends, then `terminate`.
//!
//! The loop can also be driven one iteration at a time: [`Planner::start`]
//! (lines 1-2) gives a [`PlannerState`], [`Planner::step`] runs one
//! iteration on it, [`Planner::finish`] gives the report, and
//! [`Planner::resume`] runs a state to the end. The state is serde data:
//! saved after an iteration with the map and the executor's state, it lets
//! a planner built later go on to the report the uninterrupted run gives.
//!
//! Lines 11-12 are evaluated lazily ([`lazy`]): the evaluator's admissible
//! upper bounds ([`GainEvaluator::bounds`]) order the candidates, and exact
//! gains are computed in decreasing order of bound only until line 12's next
//! candidate is known; the checks, the choice and the reported best gain are
//! those of evaluating every candidate first (tested against that
//! reference). Evaluators without bounds are evaluated whole, as before.
//!
//! "Every candidate unreachable" means the loop of line 12 ran out of
//! candidates (or hit [`PlannerConfig::max_checks_per_iteration`]) without
//! meeting one below `g_th`. Unreachable candidates followed by one below
//! `g_th` take line 13's low-gain branch, as the listing says.
//!
//! Choices where the paper is silent, all documented on [`PlannerConfig`]:
//! an empty candidate set counts as "no gain above g_th" (TARGET switches to
//! EXPLORATION, EXPLORATION ends with [`Termination::NoCandidates`]); ties in
//! gain are broken by the lower candidate index so that runs are
//! deterministic; a failure of WalkTo / ExecuteMovPrimitive / Observation is
//! recorded and the loop goes on from the robot's new state, keeping the
//! behaviour, until `max_consecutive_failures` is exceeded, or at once
//! with [`Termination::RobotFault`] when the executor says it stopped the
//! robot ([`crate::ExecError::Stopped`]). A depth frame the
//! map rejects is counted and skipped, the map unchanged.
//!
//! Beyond the listing, line 12 skips candidates that are remembered as
//! fruitless (their execution failed, or their observation revealed
//! nothing of what their gain counted) while their gain has not changed;
//! see [`memory`] for the rule, and [`PlannerConfig::avoid_repeats`] to
//! turn it off. After each observation the chosen view is scored again
//! with the same rule ([`IterationRecord::gain_after_observation`]), so the
//! report shows how much of each prediction came true.
//!
//! Also beyond the listing, EXPLORATION ends once no TARGET view is left:
//! at the start of each EXPLORATION iteration the TARGET views whose feet
//! the robot could still reach are scored, and when none reaches `g_th`
//! the run ends with [`Termination::NoTargetViewLeft`] (exploring serves
//! the POI, Section III-A; see the `target_left` module and
//! [`PlannerConfig::explore_only_for_target_views`] to turn it off).
//!
//! What the components return is checked before it is used: a non-finite
//! candidate ends the run with [`PlannerError::InvalidCandidate`], a wrong
//! number of gains or a NaN / negative gain with [`PlannerError::Evaluator`],
//! and a non-finite feet pose, duration or body region with
//! [`PlannerError::Executor`] naming the step, so that the report never
//! holds a NaN (JSON has none).

mod config;
mod events;
pub mod lazy;
pub mod memory;
mod report;
mod state;
mod steps;
mod target_left;

pub use config::{PlannerConfig, UnreachablePolicy, DEFAULT_GAIN_THRESHOLD};
pub use events::{Event, PlannerObserver};
pub use report::{
    CandidateCheck, CheckOutcome, ChosenView, IterationOutcome, IterationRecord, RunReport,
    StepDurations, TargetViewsLeft, Termination,
};
pub use state::PlannerState;

use crate::candidate::Candidate;
use crate::error::PlannerError;
use crate::geom::Poi;
use crate::traits::{Fusion, GainEvaluator, MotionExecutor, ViewGenerator};
use std::time::Instant;

/// Drives Algorithm 1 over a map `M`, a view generator `G`, a gain
/// evaluator `E` and a motion executor `X`.
pub struct Planner<M, G, E, X> {
    map: M,
    generator: G,
    evaluator: E,
    executor: X,
    poi: Poi,
    config: PlannerConfig,
    candidates: Vec<Candidate>,
    gains: Vec<f64>,
}

impl<M, G, E, X> Planner<M, G, E, X>
where
    M: Fusion,
    G: ViewGenerator<M>,
    E: GainEvaluator<M>,
    X: MotionExecutor<M>,
{
    /// A planner; errors on a bad configuration or POI (NaN, radius <= 0,
    /// centre outside the map's bounds).
    pub fn new(
        map: M,
        generator: G,
        evaluator: E,
        executor: X,
        poi: Poi,
        config: PlannerConfig,
    ) -> Result<Self, PlannerError> {
        config.validate()?;
        if !poi.center.iter().all(|v| v.is_finite()) || !poi.radius.is_finite() || poi.radius <= 0.0
        {
            return Err(PlannerError::InvalidPoi {
                center: poi.center,
                radius: poi.radius,
                reason: "the centre and radius must be finite and the radius > 0".into(),
            });
        }
        if !map.bounds().contains(&poi.center) {
            let b = map.bounds();
            return Err(PlannerError::InvalidPoi {
                center: poi.center,
                radius: poi.radius,
                reason: format!(
                    "the centre is outside the map bounds ({:.3}, {:.3}, {:.3}) .. ({:.3}, {:.3}, {:.3}) m",
                    b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z
                ),
            });
        }
        Ok(Self {
            map,
            generator,
            evaluator,
            executor,
            poi,
            config,
            candidates: Vec::new(),
            gains: Vec::new(),
        })
    }

    /// The map.
    pub fn map(&self) -> &M {
        &self.map
    }
    /// The executor.
    pub fn executor(&self) -> &X {
        &self.executor
    }
    /// The executor, mutably (e.g. to read its robot-time accounts).
    pub fn executor_mut(&mut self) -> &mut X {
        &mut self.executor
    }
    /// The generator.
    pub fn generator(&self) -> &G {
        &self.generator
    }
    /// The evaluator.
    pub fn evaluator(&self) -> &E {
        &self.evaluator
    }
    /// The configuration.
    pub fn config(&self) -> &PlannerConfig {
        &self.config
    }
    /// The POI.
    pub fn poi(&self) -> &Poi {
        &self.poi
    }
    /// Takes the planner apart: `(map, generator, evaluator, executor)`.
    pub fn into_parts(self) -> (M, G, E, X) {
        (self.map, self.generator, self.evaluator, self.executor)
    }

    /// Runs Algorithm 1 to its end. Errors only for what cannot be recovered
    /// from (bad candidates or gains, map or executor failures outside
    /// WalkTo / ExecuteMovPrimitive / Observation); everything else is in the
    /// report.
    ///
    /// The same as [`Self::start`], then [`Self::resume`]; to save the
    /// state after each iteration, call [`Self::step`] in a loop instead.
    pub fn run(&mut self, observer: &mut dyn PlannerObserver) -> Result<RunReport, PlannerError> {
        // Lines 1-2: InitialScan; behavior <- TARGET.
        let state = self.start(observer)?;
        // Line 3: loop (lines 4-27) until line 15 or another end.
        self.resume(state, observer)
    }

    /// Lines 1-2: the initial scan into the map, and the state of a run
    /// that starts in TARGET with nothing remembered.
    pub fn start(
        &mut self,
        observer: &mut dyn PlannerObserver,
    ) -> Result<PlannerState, PlannerError> {
        let t = Instant::now();
        let mut state = self.initial_scan(observer)?;
        state.report.wall_s = steps::secs(t);
        Ok(state)
    }

    /// One iteration of the loop (lines 4-27) from `state`, which it
    /// advances; returns whether the run has now ended (then
    /// [`Self::finish`] gives the report). Does nothing on a finished
    /// state. Between two calls the state, the map and the executor are
    /// all the run is: saved and restored, a new planner goes on from them
    /// as this one would (see [`PlannerState`]).
    ///
    /// A `state` is meant for the planner that made it, or one built like
    /// it (same generator, evaluator, POI and configuration) on the map and
    /// executor saved with it; with other parts the run goes on, but it is
    /// no longer the run that was saved.
    pub fn step(
        &mut self,
        state: &mut PlannerState,
        observer: &mut dyn PlannerObserver,
    ) -> Result<bool, PlannerError> {
        if !state.finished {
            let t = Instant::now();
            self.iteration(state, observer)?;
            state.report.wall_s += steps::secs(t);
        }
        Ok(state.finished)
    }

    /// Runs the loop from `state` to the end of the run and returns its
    /// report: a run resumed from a saved state (see [`PlannerState`])
    /// ends with the report the uninterrupted run would have given, wall
    /// times aside (`wall_s` adds up the wall time of every part).
    pub fn resume(
        &mut self,
        mut state: PlannerState,
        observer: &mut dyn PlannerObserver,
    ) -> Result<RunReport, PlannerError> {
        while !self.step(&mut state, observer)? {}
        Ok(self.finish(state, observer))
    }

    /// The report of a finished run (after [`Self::step`] returned `true`);
    /// tells the observer why the run ended. On a state that has not
    /// finished, the report so far, with `termination` reading
    /// `MaxIterations`.
    pub fn finish(&self, state: PlannerState, observer: &mut dyn PlannerObserver) -> RunReport {
        self.terminate(state, observer)
    }
}
