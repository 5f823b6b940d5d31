//! The steps of Algorithm 1, one private method of [`Planner`] per line (or
//! group of lines) of the listing in the [module docs](super); `Planner::run`
//! calls them in the listing's order.
//!
//! | method | Algorithm 1 |
//! |---|---|
//! | `initial_scan` | lines 1-2: InitialScan, behavior <- TARGET |
//! | `iteration` | one pass of line 3's loop, over the methods below |
//! | `localize` | the feet pose `p` the iteration plans from |
//! | `generate_2d_map` | line 4: Generate2DMap (M2D, MU, M2D^e, M'3D) |
//! | `target_views_left` | beyond the listing: in EXPLORATION, whether a TARGET view is left (module `target_left`) |
//! | `gen_view_poses` | lines 5-9: GenPOIViewPoses / GenExplorationViewPoses |
//! | `filter_poses` | line 10: FilterPoses |
//! | `evaluate_and_check_poses` | lines 11-12 and 20: EvaluatePoses (lazily), the loop by decreasing gain, CheckMovPrimitiveCollisions and PlanWalkTo |
//! | `no_view_reached` | lines 13-17 (and the case the listing omits: every candidate unreachable) |
//! | `walk_execute_observe` | lines 21-23: WalkTo, ExecuteMovPrimitive, Observation |
//! | `after_execution` | line 24 (behavior <- TARGET), or a failed execution |
//! | `end_iteration` | the iteration's record and the behaviour switch of lines 17 / 24 |
//! | `terminate` | lines 15 / 28: the run's end and its report |

use super::memory::{self, FruitlessMemory};
use super::state::PlannerState;
use super::{
    lazy, CandidateCheck, CheckOutcome, ChosenView, Event, IterationOutcome, IterationRecord,
    Planner, PlannerConfig, PlannerObserver, RunReport, StepDurations, Termination,
    UnreachablePolicy,
};
use crate::camera::DepthFrame;
use crate::candidate::{Behavior, Candidate};
use crate::error::{ExecError, LocalizationError, PlannerError};
use crate::geom::{FeetPose, Poi};
use crate::grid::{GroundMapParams, GroundMaps, VoxelGrid};
use crate::regions::RobotRegions;
use crate::traits::{
    Fusion, GainEvaluator, MotionExecutor, PlanOutcome, PlanningContext, ViewGenerator,
};
use std::time::Instant;

/// Fuses frames into a map, counting the accepted and rejected ones.
struct FrameSink<'a, M> {
    map: &'a mut M,
    fused: usize,
    rejected: usize,
}

impl<M: Fusion> FrameSink<'_, M> {
    fn push(&mut self, frame: DepthFrame) {
        match self.map.integrate(&frame) {
            Ok(_) => self.fused += 1,
            Err(_) => self.rejected += 1,
        }
    }
}

impl From<lazy::SelectError> for PlannerError {
    fn from(e: lazy::SelectError) -> Self {
        PlannerError::Evaluator {
            what: String::new(),
            source: Some(e.into()),
        }
    }
}

pub(super) fn secs(t: Instant) -> f64 {
    t.elapsed().as_secs_f64()
}

/// A duration an executor reported must be finite and >= 0 (a NaN would
/// also make the report unreadable: JSON has no NaN).
fn check_time(step: &'static str, what: &str, value: f64) -> Result<(), PlannerError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(PlannerError::Executor {
            step,
            source: ExecError::invalid_request(format!(
                "the executor reported {what} = {value} s; durations must be finite and >= 0"
            )),
        })
    }
}

/// A candidate batch must hold finite candidates only.
pub(super) fn check_candidates(candidates: &[Candidate]) -> Result<(), PlannerError> {
    match candidates.iter().position(|c| !c.is_finite()) {
        Some(index) => Err(PlannerError::InvalidCandidate { index }),
        None => Ok(()),
    }
}

/// What line 4 made for one iteration: the maps every later line reads.
pub(super) struct IterationMaps {
    /// The feet pose the iteration plans from.
    feet: FeetPose,
    /// The ground-map parameters the maps were built with.
    params: GroundMapParams,
    /// The configured regions with the executor's regions added.
    regions: RobotRegions,
    /// M2D, MU, M2D^e and the frontier.
    ground: GroundMaps,
    /// M'3D.
    collision: VoxelGrid,
}

impl IterationMaps {
    /// The planning context of these maps over `map`.
    pub(super) fn context<'a, M>(&'a self, map: &'a M, poi: &'a Poi) -> PlanningContext<'a, M> {
        PlanningContext {
            map,
            poi,
            feet: self.feet,
            ground: &self.ground,
            collision: &self.collision,
            ground_params: &self.params,
            regions: &self.regions,
        }
    }
}

/// One iteration in progress: its maps, its record, and what it decided.
pub(super) struct Iteration {
    pub(super) maps: IterationMaps,
    pub(super) rec: IterationRecord,
    /// The behaviour of the next iteration (lines 17 and 24).
    next_behavior: Behavior,
    /// Set when the run ends in this iteration.
    end: Option<Termination>,
}

/// Line 12's extension: whether candidate `candidate`, scored `gain` now,
/// is remembered as fruitless with an unchanged gain (see [`memory`]).
fn is_remembered(
    memory: &mut FruitlessMemory,
    config: &PlannerConfig,
    behavior: Behavior,
    candidate: &Candidate,
    gain: f64,
) -> bool {
    config.avoid_repeats && memory.blocks(behavior, candidate, gain, config.repeat_tolerance)
}

/// Remembers the chosen candidate of `rec` when its execution failed (with
/// the gain it was chosen with) or its observation was fruitless (with the
/// gain after it).
fn remember_if_fruitless(
    memory: &mut FruitlessMemory,
    config: &PlannerConfig,
    rec: &IterationRecord,
    failed: bool,
) {
    let Some(chosen) = rec.chosen else {
        return;
    };
    if failed {
        memory.remember(rec.behavior, chosen.candidate, chosen.gain);
    } else if let Some(after) = rec.gain_after_observation {
        if memory::is_fruitless(chosen.gain, after, config.repeat_tolerance) {
            memory.remember(rec.behavior, chosen.candidate, after);
        }
    }
}

impl<M, G, E, X> Planner<M, G, E, X>
where
    M: Fusion,
    G: ViewGenerator<M>,
    E: GainEvaluator<M>,
    X: MotionExecutor<M>,
{
    /// Lines 1-2: InitialScan fuses the first look-around into M3D; the
    /// run starts in TARGET with an empty memory.
    pub(super) fn initial_scan(
        &mut self,
        observer: &mut dyn PlannerObserver,
    ) -> Result<PlannerState, PlannerError> {
        let t = Instant::now();
        let mut sink = FrameSink {
            map: &mut self.map,
            fused: 0,
            rejected: 0,
        };
        let scan_s = self
            .executor
            .initial_scan(&mut |f| sink.push(f))
            .map_err(|source| PlannerError::Executor {
                step: "initial_scan",
                source,
            })?;
        check_time("initial_scan", "robot time", scan_s)?;
        let (initial_frames, initial_rejected) = (sink.fused, sink.rejected);
        observer.on_event(&Event::InitialScan {
            frames: initial_frames,
            robot_s: scan_s,
            wall_s: secs(t),
        });
        let initial_unknown = self.map.unknown_in_sphere(self.poi.center, self.poi.radius);
        Ok(PlannerState {
            behavior: Behavior::Target,
            consecutive_failures: 0,
            memory: FruitlessMemory::default(),
            finished: false,
            report: RunReport {
                initial_scan_s: scan_s,
                initial_frames,
                initial_rejected_frames: initial_rejected,
                initial_unknown_poi_voxels: initial_unknown,
                iterations: Vec::new(),
                termination: Termination::MaxIterations,
                contacts: 0,
                failures: Vec::new(),
                wall_s: 0.0,
            },
        })
    }

    /// One pass of line 3's loop (lines 4-27); the run ends with
    /// [`Termination::MaxIterations`] once the cap is reached (at once when
    /// it already is).
    pub(super) fn iteration(
        &mut self,
        state: &mut PlannerState,
        observer: &mut dyn PlannerObserver,
    ) -> Result<(), PlannerError> {
        let index = state.report.iterations.len();
        if index >= self.config.max_iterations {
            state.report.termination = Termination::MaxIterations;
            state.finished = true;
            return Ok(());
        }
        let behavior = state.behavior;
        observer.on_event(&Event::IterationStart { index, behavior });
        let feet = self.localize()?;
        let mut it = self.generate_2d_map(index, behavior, feet, observer)?;
        // Beyond the listing: EXPLORATION only while a TARGET view is left
        // (module `target_left`).
        if behavior == Behavior::Exploration
            && self.config.explore_only_for_target_views
            && !self.target_views_left(&mut it)?.found
        {
            it.end = Some(Termination::NoTargetViewLeft);
            self.end_iteration(it, state, observer);
            return Ok(());
        }
        self.gen_view_poses(&mut it, observer)?;
        self.filter_poses(&mut it, observer)?;
        let (plan, low_gain) =
            self.evaluate_and_check_poses(&mut it, &mut state.memory, observer)?;
        match plan {
            Some(plan) => {
                let result = self.walk_execute_observe(&plan, &mut it.rec, observer)?;
                self.after_execution(result, &mut it, state, observer)?;
            }
            None => self.no_view_reached(&mut it, low_gain),
        }
        self.end_iteration(it, state, observer);
        if !state.finished && state.report.iterations.len() >= self.config.max_iterations {
            state.report.termination = Termination::MaxIterations;
            state.finished = true;
        }
        Ok(())
    }

    /// The feet pose the iteration plans from (the executor's localisation);
    /// a non-finite pose is an error.
    fn localize(&self) -> Result<FeetPose, PlannerError> {
        let feet = self
            .executor
            .feet_pose()
            .map_err(|source| PlannerError::Executor {
                step: "feet_pose",
                source,
            })?;
        if !feet.is_finite() {
            return Err(PlannerError::Executor {
                step: "feet_pose",
                source: ExecError::Localization(LocalizationError::lost(format!(
                    "feet pose ({}, {}, {}) is not finite",
                    feet.x, feet.y, feet.theta
                ))),
            });
        }
        Ok(feet)
    }

    /// Line 4: Generate2DMap (M2D, MU, M2D^e and the frontier) plus M'3D for
    /// the collision check, with the executor's body regions free and its
    /// blind regions free where unknown; starts the iteration's record.
    fn generate_2d_map(
        &self,
        index: usize,
        behavior: Behavior,
        feet: FeetPose,
        observer: &mut dyn PlannerObserver,
    ) -> Result<Iteration, PlannerError> {
        let t = Instant::now();
        let params = self.config.ground.clone();
        let mut regions = self.config.known_free.clone();
        regions.free.extend(self.executor.body_regions());
        regions.blind.extend(self.executor.blind_regions());
        if let Some(r) = regions
            .free
            .iter()
            .chain(&regions.blind)
            .find(|r| !r.is_valid())
        {
            return Err(PlannerError::Executor {
                step: "body_regions",
                source: ExecError::invalid_request(format!(
                    "free region {r:?} has a non-finite value or a negative size"
                )),
            });
        }
        let ground = self.map.ground_maps(&params, &regions)?;
        let collision = self.map.collision_grid(&params, &regions)?;
        let durations_s = StepDurations {
            generate_2d_map: secs(t),
            ..StepDurations::default()
        };
        observer.on_event(&Event::Generate2DMap {
            frontier: ground.frontier.len(),
            wall_s: durations_s.generate_2d_map,
            maps: &ground,
        });
        Ok(Iteration {
            maps: IterationMaps {
                feet,
                params,
                regions,
                ground,
                collision,
            },
            rec: IterationRecord {
                durations_s,
                ..IterationRecord::new(index, behavior, feet)
            },
            next_behavior: behavior,
            end: None,
        })
    }

    /// Lines 5-9: GenPOIViewPoses in TARGET, GenExplorationViewPoses in
    /// EXPLORATION (the generator decides by the behaviour).
    fn gen_view_poses(
        &mut self,
        it: &mut Iteration,
        observer: &mut dyn PlannerObserver,
    ) -> Result<(), PlannerError> {
        let behavior = it.rec.behavior;
        let ctx = it.maps.context(&self.map, &self.poi);
        let t = Instant::now();
        self.candidates.clear();
        self.generator
            .generate(&ctx, behavior, &mut self.candidates);
        let gen_s = secs(t);
        match behavior {
            Behavior::Target => it.rec.durations_s.gen_poi_view_poses = gen_s,
            Behavior::Exploration => it.rec.durations_s.gen_exploration_view_poses = gen_s,
        }
        it.rec.generated = self.candidates.len();
        observer.on_event(&Event::GenerateViews {
            behavior,
            count: it.rec.generated,
            wall_s: gen_s,
        });
        check_candidates(&self.candidates)
    }

    /// Line 10: FilterPoses; tells the observer when it removed every
    /// candidate because the robot's own cell of M2D^e is not free.
    fn filter_poses(
        &mut self,
        it: &mut Iteration,
        observer: &mut dyn PlannerObserver,
    ) -> Result<(), PlannerError> {
        let ctx = it.maps.context(&self.map, &self.poi);
        let t = Instant::now();
        self.generator.filter(&ctx, &mut self.candidates);
        let rec = &mut it.rec;
        rec.durations_s.filter_poses = secs(t);
        rec.filtered = self.candidates.len();
        observer.on_event(&Event::FilterPoses {
            kept: rec.filtered,
            wall_s: rec.durations_s.filter_poses,
        });
        if rec.filtered == 0 && rec.generated > 0 {
            let feet = it.maps.feet;
            let cell = it.maps.ground.m2d_e.at_world(feet.x, feet.y);
            if cell != Some(&false) {
                observer.on_event(&Event::RobotCellBlocked {
                    feet,
                    removed: rec.generated,
                    outside: cell.is_none(),
                });
            }
        }
        check_candidates(&self.candidates)
    }

    /// Lines 11-12 and 20: EvaluatePoses (bounds first, then exact gains
    /// only as far as line 12's choice needs them, module [`lazy`]), the
    /// candidates by decreasing gain, passing over the remembered fruitless
    /// ones ([`memory`]), each checked by CheckMovPrimitiveCollisions and
    /// PlanWalkTo until one is feasible or one is below `g_th`. The checks,
    /// the choice and the best gain are those of evaluating every view.
    /// Returns the chosen plan and whether line 13's low-gain branch was
    /// reached.
    fn evaluate_and_check_poses(
        &mut self,
        it: &mut Iteration,
        memory: &mut FruitlessMemory,
        observer: &mut dyn PlannerObserver,
    ) -> Result<(Option<X::Plan>, bool), PlannerError> {
        let behavior = it.rec.behavior;
        let ctx = it.maps.context(&self.map, &self.poi);
        let t = Instant::now();
        self.evaluator
            .bounds(&ctx, behavior, &self.candidates, &mut self.gains);
        if self.gains.len() != self.candidates.len() {
            return Err(PlannerError::evaluator(format!(
                "{} bounds for {} candidates",
                self.gains.len(),
                self.candidates.len()
            )));
        }
        let mut eval_s = secs(t);
        let (candidates, evaluator, executor, config) = (
            &self.candidates,
            &self.evaluator,
            &mut self.executor,
            &self.config,
        );
        let mut batch = Vec::new();
        let mut attempts = Vec::new();
        let mut repeats_skipped = 0usize;
        let selection = lazy::select(
            &self.gains,
            config.gain_threshold,
            config.max_checks_per_iteration,
            |indices, out| {
                let t = Instant::now();
                batch.clear();
                batch.extend(indices.iter().map(|&i| candidates[i]));
                evaluator.evaluate(&ctx, behavior, &batch, out);
                eval_s += secs(t);
                Ok::<_, PlannerError>(())
            },
            // Line 12's extension: fruitless candidates whose gain has not
            // changed are passed over (module `memory`).
            |i, g| {
                let skip = is_remembered(memory, config, behavior, &candidates[i], g);
                repeats_skipped += usize::from(skip);
                skip
            },
            |i, g| {
                // Line 20.
                let attempt = executor.plan(&ctx, &candidates[i]).map_err(|source| {
                    PlannerError::Executor {
                        step: "plan",
                        source,
                    }
                })?;
                check_time("plan", "collision_s", attempt.collision_s)?;
                check_time("plan", "walk_plan_s", attempt.walk_plan_s)?;
                let outcome = match &attempt.outcome {
                    PlanOutcome::Feasible(_) => CheckOutcome::Feasible,
                    PlanOutcome::PrimitiveCollision => CheckOutcome::PrimitiveCollision,
                    PlanOutcome::WalkInfeasible { reason } => CheckOutcome::WalkInfeasible {
                        reason: reason.clone(),
                    },
                };
                let check = CandidateCheck {
                    index: i,
                    gain: g,
                    outcome,
                };
                attempts.push((check, attempt.collision_s, attempt.walk_plan_s));
                Ok(match attempt.outcome {
                    PlanOutcome::Feasible(plan) => Some(plan),
                    _ => None,
                })
            },
        )?;
        let rec = &mut it.rec;
        rec.durations_s.evaluate_poses = eval_s;
        rec.repeats_skipped = repeats_skipped;
        rec.evaluated = self.candidates.len();
        rec.evaluated_exactly = selection.evaluated;
        rec.bounded_only = rec.evaluated - selection.evaluated;
        rec.best_gain = selection.best_gain;
        observer.on_event(&Event::EvaluatePoses {
            count: rec.evaluated,
            best_gain: rec.best_gain,
            wall_s: rec.durations_s.evaluate_poses,
            candidates: &self.candidates,
            gains: &selection.gains,
            exact: &selection.exact,
        });
        for (check, collision_s, walk_plan_s) in attempts {
            rec.collision_checked += 1;
            rec.durations_s.check_mov_primitive_collisions += collision_s;
            rec.durations_s.plan_walk_to += walk_plan_s;
            if !matches!(check.outcome, CheckOutcome::PrimitiveCollision) {
                rec.walk_planned += 1;
            }
            observer.on_event(&Event::CheckCandidate {
                check: &check,
                collision_s,
                walk_plan_s,
            });
            rec.checks.push(check);
        }
        let plan = selection.chosen.map(|(index, gain, plan)| {
            rec.chosen = Some(ChosenView {
                index,
                gain,
                candidate: self.candidates[index],
            });
            plan
        });
        Ok((plan, selection.low_gain))
    }

    /// Lines 13-17, when no view was reached: below `g_th` in EXPLORATION
    /// the run ends (lines 14-15), in TARGET the behaviour switches to
    /// EXPLORATION (line 17). Every candidate unreachable (the case the
    /// listing omits) ends the run or switches per
    /// [`PlannerConfig::on_all_unreachable`].
    fn no_view_reached(&self, it: &mut Iteration, low_gain: bool) {
        let behavior = it.rec.behavior;
        if low_gain {
            match behavior {
                // Lines 14-15.
                Behavior::Exploration => {
                    it.end = Some(if self.candidates.is_empty() {
                        Termination::NoCandidates
                    } else {
                        Termination::LowGainInExploration
                    });
                }
                // Line 17.
                Behavior::Target => {
                    it.next_behavior = Behavior::Exploration;
                    it.rec.outcome = IterationOutcome::LowGainSwitch;
                }
            }
        } else {
            // Every candidate with enough gain was unreachable.
            match (self.config.on_all_unreachable, behavior) {
                (UnreachablePolicy::SwitchToExploration, Behavior::Target) => {
                    it.next_behavior = Behavior::Exploration;
                    it.rec.outcome = IterationOutcome::UnreachableSwitch;
                }
                _ => it.end = Some(Termination::AllUnreachable { behavior }),
            }
        }
    }

    /// Lines 21-23: WalkTo and ExecuteMovPrimitive carry out `plan`, then
    /// Observation fuses the head sweep into M3D. Frames fused before a
    /// failure stay in the map and are counted. The inner error is the
    /// executor's (recorded, the run goes on); the outer one a report the
    /// planner cannot use.
    fn walk_execute_observe(
        &mut self,
        plan: &X::Plan,
        rec: &mut IterationRecord,
        observer: &mut dyn PlannerObserver,
    ) -> Result<Result<(), ExecError>, PlannerError> {
        // Lines 21-22.
        let t = Instant::now();
        let report = match self.executor.execute(plan) {
            Ok(report) => report,
            Err(e) => return Ok(Err(e)),
        };
        check_time("execute", "walk_s", report.walk_s)?;
        check_time("execute", "primitive_s", report.primitive_s)?;
        rec.durations_s.walk_to = report.walk_s;
        rec.durations_s.execute_mov_primitive = report.primitive_s;
        rec.execution = Some(report);
        observer.on_event(&Event::Executed {
            report: &report,
            wall_s: secs(t),
        });
        // Line 23.
        let t = Instant::now();
        let mut sink = FrameSink {
            map: &mut self.map,
            fused: 0,
            rejected: 0,
        };
        let observed = self.executor.observe(&mut |f| sink.push(f));
        let (fused, rejected) = (sink.fused, sink.rejected);
        rec.frames = fused;
        rec.rejected_frames = rejected;
        let robot_s = match observed {
            Ok(robot_s) => robot_s,
            Err(e) => return Ok(Err(e)),
        };
        check_time("observe", "robot time", robot_s)?;
        rec.durations_s.observation = robot_s;
        observer.on_event(&Event::Observation {
            frames: fused,
            robot_s,
            wall_s: secs(t),
        });
        Ok(Ok(()))
    }

    /// After lines 21-23: the chosen view is scored again on the new map
    /// and remembered when fruitless ([`memory`]); then line 24 (behavior
    /// <- TARGET) on success, or the failure recorded (the run ends on a
    /// stopped robot or too many failures in a row).
    fn after_execution(
        &self,
        result: Result<(), ExecError>,
        it: &mut Iteration,
        state: &mut PlannerState,
        observer: &mut dyn PlannerObserver,
    ) -> Result<(), PlannerError> {
        if result.is_ok() {
            let ctx = it.maps.context(&self.map, &self.poi);
            it.rec.gain_after_observation =
                Some(self.gain_after_observation(&ctx, it.rec.behavior, it.rec.chosen.as_ref())?);
        }
        remember_if_fruitless(&mut state.memory, &self.config, &it.rec, result.is_err());
        match result {
            Ok(()) => {
                // Line 24.
                it.next_behavior = Behavior::Target;
                state.consecutive_failures = 0;
                it.rec.outcome = IterationOutcome::Observed;
            }
            Err(e) => {
                let text = e.to_string();
                let report = &mut state.report;
                if matches!(e, ExecError::Contact { .. }) {
                    report.contacts += 1;
                }
                observer.on_event(&Event::ExecutionFailed { error: &text });
                report.failures.push(text.clone());
                state.consecutive_failures += 1;
                it.rec.outcome = IterationOutcome::ExecutionFailed {
                    error: text.clone(),
                };
                if let ExecError::Stopped(_) = &e {
                    it.end = Some(Termination::RobotFault {
                        error: text,
                        fall: matches!(e.cause(), ExecError::Fall { .. }),
                    });
                } else if state.consecutive_failures > self.config.max_consecutive_failures {
                    it.end = Some(Termination::TooManyFailures { last_error: text });
                }
            }
        }
        Ok(())
    }

    /// The gain of the chosen view on the map right after its observation,
    /// with the same rule, ground maps and feet pose as its prediction.
    /// Errors like EvaluatePoses on a wrong count or a NaN / negative gain.
    fn gain_after_observation(
        &self,
        ctx: &PlanningContext<'_, M>,
        behavior: Behavior,
        chosen: Option<&ChosenView>,
    ) -> Result<f64, PlannerError> {
        let Some(chosen) = chosen else {
            return Ok(0.0);
        };
        let mut gains = Vec::with_capacity(1);
        self.evaluator.evaluate(
            ctx,
            behavior,
            std::slice::from_ref(&chosen.candidate),
            &mut gains,
        );
        match gains.as_slice() {
            [g] if g.is_finite() && *g >= 0.0 => Ok(*g + 0.0),
            other => Err(PlannerError::evaluator(format!(
                "re-scoring the chosen view after its observation gave {other:?} (one finite gain >= 0 expected)"
            ))),
        }
    }

    /// The iteration's end: unknown POI voxels (Fig. 11), the record into
    /// the report, the run's end if decided, else the behaviour switch of
    /// lines 17 / 24.
    fn end_iteration(
        &self,
        it: Iteration,
        state: &mut PlannerState,
        observer: &mut dyn PlannerObserver,
    ) {
        let Iteration {
            mut rec,
            next_behavior,
            end,
            ..
        } = it;
        rec.unknown_poi_voxels = self.map.unknown_in_sphere(self.poi.center, self.poi.radius);
        if end.is_some() && !matches!(rec.outcome, IterationOutcome::ExecutionFailed { .. }) {
            rec.outcome = IterationOutcome::Terminated;
        }
        observer.on_event(&Event::IterationEnd { record: &rec });
        let behavior = rec.behavior;
        state.report.iterations.push(rec);
        if let Some(t) = end {
            state.report.termination = t;
            state.finished = true;
            return;
        }
        if next_behavior != behavior {
            observer.on_event(&Event::BehaviorChanged {
                from: behavior,
                to: next_behavior,
            });
            state.behavior = next_behavior;
        }
    }

    /// The run's end (line 15, or the loop left otherwise): tells the
    /// observer why and hands over the report.
    pub(super) fn terminate(
        &self,
        state: PlannerState,
        observer: &mut dyn PlannerObserver,
    ) -> RunReport {
        observer.on_event(&Event::Terminated {
            termination: &state.report.termination,
        });
        state.report
    }
}
