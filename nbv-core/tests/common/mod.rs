//! Scripted fake components for driving `Planner` through every branch of
//! Algorithm 1. Each fake records what the planner asked of it so that tests
//! can assert the order of calls.
//!
//! Candidates carry their id in `primitive` (and in `feet.x`), so gains and
//! reachability are scripted per id and survive FilterPoses reordering.

#![allow(dead_code)]

use nbv_core::nalgebra::{Isometry3, Point2, Point3, Translation3, UnitQuaternion};
use nbv_core::{
    Aabb, Behavior, CameraIntrinsics, Candidate, DepthFrame, DepthImage, Event, ExecError,
    ExecutionReport, FeetPose, FreeRegion, Fusion, GainEvaluator, Grid2D, GroundMapParams,
    GroundMaps, IntegrationStats, MapError, MotionExecutor, PlanAttempt, PlanOutcome, Planner,
    PlannerConfig, PlannerObserver, PlanningContext, Poi, PrimitiveId, Ray, RayHit, RayStop,
    RobotRegions, StopRule, ViewGenerator, VolumeMap, VoxelGrid, VoxelState,
};
use std::cell::{Cell, RefCell};
use std::collections::{HashMap, VecDeque};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Robot times the fake executor reports, seconds.
pub const SCAN_S: f64 = 4.0;
pub const WALK_S: f64 = 10.0;
pub const PRIMITIVE_S: f64 = 3.0;
pub const OBSERVE_S: f64 = 2.0;
pub const COLLISION_S: f64 = 0.25;
pub const WALK_PLAN_S: f64 = 0.5;

/// A candidate whose id is `id`.
pub fn cand(id: u32) -> Candidate {
    let x = id as f64 * 0.01;
    Candidate {
        view: Isometry3::from_parts(
            Translation3::new(x, 0.0, 1.0),
            UnitQuaternion::from_euler_angles(0.0, 0.3, 0.0),
        ),
        feet: FeetPose::new(x, 0.0, 0.1),
        primitive: PrimitiveId(id),
        aim: Point3::new(0.0, 0.0, 0.5),
    }
}

/// Candidates with ids `ids`, in that order.
pub fn batch(ids: impl IntoIterator<Item = u32>) -> Vec<Candidate> {
    ids.into_iter().map(cand).collect()
}

pub fn id_of(c: &Candidate) -> u32 {
    c.primitive.0
}

/// A 2 x 2 depth frame; `finite = false` gives it a NaN pose.
pub fn frame(stamp: f64, finite: bool) -> DepthFrame {
    let pose = if finite {
        Isometry3::translation(0.0, 0.0, 1.0)
    } else {
        Isometry3::translation(f64::NAN, 0.0, 1.0)
    };
    DepthFrame {
        image: DepthImage::from_vec(2, 2, vec![1.0; 4]).expect("2 x 2"),
        intrinsics: CameraIntrinsics::xtion().scaled(2, 2),
        pose,
        stamp,
    }
}

pub fn bounds() -> Aabb {
    Aabb::new(Point3::new(-5.0, -5.0, 0.0), Point3::new(5.0, 5.0, 3.0)).expect("box")
}

pub fn poi() -> Poi {
    Poi {
        center: Point3::new(1.0, 1.0, 0.5),
        radius: 0.5,
    }
}

// ---------------------------------------------------------------------------
// Map

/// A map that counts fused frames; its unknown count is scripted by the
/// number of frames fused so far, its ground maps per call.
pub struct FakeMap {
    pub bounds: Aabb,
    /// `unknown_in_sphere` = `unknown_by_frames[min(fused, len - 1)]` (0 if empty).
    pub unknown_by_frames: Vec<usize>,
    /// Frontier size of the n-th `ground_maps` call; the last repeats.
    pub frontier_script: Vec<usize>,
    /// The `ground_maps` call (0-based) that fails, if any.
    pub ground_fail_at: Option<usize>,
    pub fused: usize,
    pub rejected: usize,
    /// Stamps of the fused frames, in order.
    pub fused_stamps: Vec<f64>,
    ground_calls: AtomicUsize,
    /// The robot regions of every `ground_maps` call, in order.
    pub regions_seen: Mutex<Vec<RobotRegions>>,
    /// M2D and MU that `ground_maps` returns instead of its 4 x 4 free grid
    /// (M2D^e is M2D).
    pub ground_override: Option<(Grid2D<bool>, Grid2D<bool>)>,
}

impl Default for FakeMap {
    fn default() -> Self {
        Self {
            bounds: bounds(),
            unknown_by_frames: (0..100).rev().collect(),
            frontier_script: vec![3],
            ground_fail_at: None,
            fused: 0,
            rejected: 0,
            fused_stamps: Vec::new(),
            ground_calls: AtomicUsize::new(0),
            regions_seen: Mutex::new(Vec::new()),
            ground_override: None,
        }
    }
}

impl FakeMap {
    pub fn ground_calls(&self) -> usize {
        self.ground_calls.load(Ordering::Relaxed)
    }
    pub fn unknown_now(&self) -> usize {
        if self.unknown_by_frames.is_empty() {
            return 0;
        }
        self.unknown_by_frames[self.fused.min(self.unknown_by_frames.len() - 1)]
    }
}

impl VolumeMap for FakeMap {
    fn voxel_size(&self) -> f64 {
        0.011
    }
    fn bounds(&self) -> Aabb {
        self.bounds
    }
    fn state(&self, _p: Point3<f64>) -> VoxelState {
        VoxelState::Unknown
    }
    fn cast(&self, _ray: &Ray, max_range: f64, _stop: &StopRule<'_>) -> RayHit {
        RayHit {
            distance: max_range,
            stop: RayStop::MaxRange,
        }
    }
    fn ground_maps(
        &self,
        p: &GroundMapParams,
        regions: &RobotRegions,
    ) -> Result<GroundMaps, MapError> {
        self.regions_seen
            .lock()
            .expect("not poisoned")
            .push(regions.clone());
        let n = self.ground_calls.fetch_add(1, Ordering::Relaxed);
        if self.ground_fail_at == Some(n) {
            return Err(MapError::invalid_parameter(
                "ground map parameters",
                format!("scripted ground map failure at call {n}"),
            ));
        }
        let g = Grid2D::filled(Point2::new(-5.0, -5.0), p.cell, 4, 4, false)
            .map_err(MapError::InvalidFrame)?;
        let frontier = self
            .frontier_script
            .get(n)
            .or(self.frontier_script.last())
            .copied()
            .unwrap_or(0);
        if let Some((m2d, mu)) = &self.ground_override {
            return Ok(GroundMaps {
                m2d: m2d.clone(),
                mu: mu.clone(),
                m2d_e: m2d.clone(),
                frontier: vec![(0, 0); frontier],
            });
        }
        Ok(GroundMaps {
            m2d: g.clone(),
            mu: g.clone(),
            m2d_e: g,
            frontier: vec![(0, 0); frontier],
        })
    }
    fn collision_grid(
        &self,
        p: &GroundMapParams,
        _regions: &RobotRegions,
    ) -> Result<VoxelGrid, MapError> {
        VoxelGrid::new(Point3::new(-5.0, -5.0, p.z_min), p.cell, [2, 2, 2])
            .map_err(MapError::InvalidFrame)
    }
    fn unknown_in_sphere(&self, _center: Point3<f64>, _radius: f64) -> usize {
        self.unknown_now()
    }
}

impl Fusion for FakeMap {
    fn integrate(&mut self, frame: &DepthFrame) -> Result<IntegrationStats, MapError> {
        if !nbv_core::geom::isometry_is_finite(&frame.pose) {
            self.rejected += 1;
            return Err(MapError::NonFinitePose);
        }
        if let Err(e) = frame.validate() {
            self.rejected += 1;
            return Err(MapError::InvalidFrame(e));
        }
        self.fused += 1;
        self.fused_stamps.push(frame.stamp);
        Ok(IntegrationStats {
            valid_pixels: 4,
            updated_voxels: 4,
        })
    }
}

// ---------------------------------------------------------------------------
// Generator

/// Returns `batches[n]` on the n-th call (empty past the end); FilterPoses
/// removes the ids in `drop[n]`.
#[derive(Default)]
pub struct FakeGen {
    pub batches: Vec<Vec<Candidate>>,
    pub drop: Vec<Vec<u32>>,
    /// The filter call (0-based) that makes its first kept candidate NaN.
    pub poison_filter_at: Option<usize>,
    /// Behaviour and feet pose of every `generate` call.
    pub calls: RefCell<Vec<(Behavior, FeetPose)>>,
    /// Free regions seen in the context's robot regions, per call.
    pub free_regions_seen: RefCell<Vec<usize>>,
    filter_calls: Cell<usize>,
}

impl FakeGen {
    pub fn new(batches: Vec<Vec<Candidate>>) -> Self {
        Self {
            batches,
            ..Self::default()
        }
    }
    /// The same batch on every call, `n` times.
    pub fn repeat(b: Vec<Candidate>, n: usize) -> Self {
        Self::new(vec![b; n])
    }
    pub fn behaviors(&self) -> Vec<Behavior> {
        self.calls.borrow().iter().map(|c| c.0).collect()
    }
}

impl<M: VolumeMap> ViewGenerator<M> for FakeGen {
    fn generate(&self, ctx: &PlanningContext<'_, M>, behavior: Behavior, out: &mut Vec<Candidate>) {
        let n = self.calls.borrow().len();
        self.calls.borrow_mut().push((behavior, ctx.feet));
        self.free_regions_seen
            .borrow_mut()
            .push(ctx.regions.free.len());
        if let Some(b) = self.batches.get(n) {
            out.extend_from_slice(b);
        }
    }
    fn filter(&self, _ctx: &PlanningContext<'_, M>, candidates: &mut Vec<Candidate>) {
        let n = self.filter_calls.get();
        self.filter_calls.set(n + 1);
        if let Some(drop) = self.drop.get(n) {
            candidates.retain(|c| !drop.contains(&id_of(c)));
        }
        if self.poison_filter_at == Some(n) {
            if let Some(c) = candidates.first_mut() {
                c.feet.theta = f64::NAN;
            }
        }
    }
}

// ---------------------------------------------------------------------------
// Evaluator

/// Gain by candidate id (0 when not scripted); a queued raw output replaces
/// the by-id gains for one call (for wrong counts and NaN).
#[derive(Default)]
pub struct FakeEval {
    pub by_id: HashMap<u32, f64>,
    pub raw: RefCell<VecDeque<Vec<f64>>>,
    /// Behaviour and candidate ids of every call.
    pub calls: RefCell<Vec<(Behavior, Vec<u32>)>>,
}

impl FakeEval {
    pub fn new(gains: &[(u32, f64)]) -> Self {
        Self {
            by_id: gains.iter().copied().collect(),
            ..Self::default()
        }
    }
    pub fn with_raw(self, raw: Vec<f64>) -> Self {
        self.raw.borrow_mut().push_back(raw);
        self
    }
}

impl<M: VolumeMap> GainEvaluator<M> for FakeEval {
    fn evaluate(
        &self,
        _ctx: &PlanningContext<'_, M>,
        behavior: Behavior,
        views: &[Candidate],
        gains: &mut Vec<f64>,
    ) {
        self.calls
            .borrow_mut()
            .push((behavior, views.iter().map(id_of).collect()));
        gains.clear();
        if let Some(raw) = self.raw.borrow_mut().pop_front() {
            gains.extend(raw);
            return;
        }
        gains.extend(
            views
                .iter()
                .map(|c| self.by_id.get(&id_of(c)).copied().unwrap_or(0.0)),
        );
    }
}

// ---------------------------------------------------------------------------
// Executor

/// Scripted reachability of one candidate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reach {
    Feasible,
    Collision,
    NoWalk,
}

/// One scripted `observe` call.
#[derive(Debug, Clone)]
pub struct ObserveStep {
    /// Valid frames handed over.
    pub frames: usize,
    /// Frames with a NaN pose handed over after the valid ones.
    pub nan_frames: usize,
    /// The result after the frames.
    pub result: Result<f64, ExecError>,
}

impl ObserveStep {
    pub fn ok(frames: usize) -> Self {
        Self {
            frames,
            nan_frames: 0,
            result: Ok(OBSERVE_S),
        }
    }
}

/// A robot whose reachability is scripted per candidate id and whose
/// failures are scripted per call.
pub struct FakeExec {
    pub feet: FeetPose,
    /// Missing ids are `Collision`.
    pub reach: HashMap<u32, Reach>,
    /// Frames of the initial scan.
    pub scan_frames: Vec<DepthFrame>,
    pub scan_result: Result<f64, ExecError>,
    /// `plan` call (0-based) that errors.
    pub plan_fail_at: Option<usize>,
    /// Per `execute` call: `Err((error, feet pose after the failure))`; Ok past the end.
    pub execute_script: VecDeque<Result<(), (ExecError, FeetPose)>>,
    /// Per `observe` call; `ObserveStep::ok(2)` past the end.
    pub observe_script: VecDeque<ObserveStep>,
    /// `feet_pose` call (0-based) that errors.
    pub feet_fail_at: Option<usize>,
    /// Override of what `feet_pose` returns (e.g. NaN).
    pub feet_override: Option<FeetPose>,
    pub body: Vec<FreeRegion>,
    /// What `blind_regions` returns.
    pub blind: Vec<FreeRegion>,
    /// Override of the robot times.
    pub walk_s: f64,
    pub collision_s: f64,
    pub observe_s: Option<f64>,
    /// Ids passed to `plan`, in order.
    pub checked: Vec<u32>,
    /// Ids passed to `execute`, in order.
    pub executed: Vec<u32>,
    pub observes: usize,
    feet_calls: Cell<usize>,
}

impl Default for FakeExec {
    fn default() -> Self {
        Self {
            feet: FeetPose::new(-1.0, -1.0, 0.0),
            reach: HashMap::new(),
            scan_frames: vec![frame(0.0, true), frame(0.1, true)],
            scan_result: Ok(SCAN_S),
            plan_fail_at: None,
            execute_script: VecDeque::new(),
            observe_script: VecDeque::new(),
            feet_fail_at: None,
            feet_override: None,
            body: Vec::new(),
            blind: Vec::new(),
            walk_s: WALK_S,
            collision_s: COLLISION_S,
            observe_s: None,
            checked: Vec::new(),
            executed: Vec::new(),
            observes: 0,
            feet_calls: Cell::new(0),
        }
    }
}

impl FakeExec {
    pub fn new(reach: &[(u32, Reach)]) -> Self {
        Self {
            reach: reach.iter().copied().collect(),
            ..Self::default()
        }
    }
    /// Every id in `ids` feasible.
    pub fn feasible(ids: impl IntoIterator<Item = u32>) -> Self {
        Self {
            reach: ids.into_iter().map(|i| (i, Reach::Feasible)).collect(),
            ..Self::default()
        }
    }
    pub fn feet_calls(&self) -> usize {
        self.feet_calls.get()
    }
}

impl<M: VolumeMap> MotionExecutor<M> for FakeExec {
    type Plan = Candidate;

    fn initial_scan(&mut self, sink: &mut dyn FnMut(DepthFrame)) -> Result<f64, ExecError> {
        for f in self.scan_frames.drain(..) {
            sink(f);
        }
        self.scan_result.clone()
    }

    fn plan(
        &mut self,
        _ctx: &PlanningContext<'_, M>,
        candidate: &Candidate,
    ) -> Result<PlanAttempt<Candidate>, ExecError> {
        let n = self.checked.len();
        if self.plan_fail_at == Some(n) {
            return Err(ExecError::communication("scripted plan failure"));
        }
        let id = id_of(candidate);
        self.checked.push(id);
        let reach = self.reach.get(&id).copied().unwrap_or(Reach::Collision);
        Ok(match reach {
            Reach::Feasible => PlanAttempt {
                outcome: PlanOutcome::Feasible(*candidate),
                collision_s: self.collision_s,
                walk_plan_s: WALK_PLAN_S,
            },
            Reach::Collision => PlanAttempt {
                outcome: PlanOutcome::PrimitiveCollision,
                collision_s: self.collision_s,
                walk_plan_s: 0.0,
            },
            Reach::NoWalk => PlanAttempt {
                outcome: PlanOutcome::WalkInfeasible {
                    reason: format!("no path to {id}"),
                },
                collision_s: self.collision_s,
                walk_plan_s: WALK_PLAN_S,
            },
        })
    }

    fn execute(&mut self, plan: &Candidate) -> Result<ExecutionReport, ExecError> {
        self.executed.push(id_of(plan));
        match self.execute_script.pop_front() {
            Some(Err((e, feet))) => {
                self.feet = feet;
                Err(e)
            }
            _ => {
                self.feet = plan.feet;
                Ok(ExecutionReport {
                    walk_s: self.walk_s,
                    primitive_s: PRIMITIVE_S,
                    steps: 7,
                })
            }
        }
    }

    fn observe(&mut self, sink: &mut dyn FnMut(DepthFrame)) -> Result<f64, ExecError> {
        self.observes += 1;
        let step = self
            .observe_script
            .pop_front()
            .unwrap_or_else(|| ObserveStep::ok(2));
        for k in 0..step.frames {
            sink(frame(100.0 + k as f64, true));
        }
        for k in 0..step.nan_frames {
            sink(frame(200.0 + k as f64, false));
        }
        match (step.result, self.observe_s) {
            (Ok(_), Some(t)) => Ok(t),
            (r, _) => r,
        }
    }

    fn feet_pose(&self) -> Result<FeetPose, ExecError> {
        let n = self.feet_calls.get();
        self.feet_calls.set(n + 1);
        if self.feet_fail_at == Some(n) {
            return Err(ExecError::Localization(nbv_core::LocalizationError::lost(
                "scripted localization loss",
            )));
        }
        Ok(self.feet_override.unwrap_or(self.feet))
    }

    fn body_regions(&self) -> Vec<FreeRegion> {
        self.body.clone()
    }
    fn blind_regions(&self) -> Vec<FreeRegion> {
        self.blind.clone()
    }
}

// ---------------------------------------------------------------------------
// Observer and construction

/// Records every event by name, plus the details tests assert on.
#[derive(Default, Debug)]
pub struct Recorder {
    pub names: Vec<&'static str>,
    /// Candidate indices of `CheckCandidate`, in order.
    pub checks: Vec<usize>,
    pub behavior_changes: Vec<(Behavior, Behavior)>,
    pub errors: Vec<String>,
    pub frontiers: Vec<usize>,
    pub generated: Vec<usize>,
    pub kept: Vec<usize>,
}

impl PlannerObserver for Recorder {
    fn on_event(&mut self, e: &Event<'_>) {
        self.names.push(e.name());
        match e {
            Event::CheckCandidate { check, .. } => self.checks.push(check.index),
            Event::BehaviorChanged { from, to } => self.behavior_changes.push((*from, *to)),
            Event::ExecutionFailed { error } => self.errors.push(error.to_string()),
            Event::Generate2DMap { frontier, .. } => self.frontiers.push(*frontier),
            Event::GenerateViews { count, .. } => self.generated.push(*count),
            Event::FilterPoses { kept, .. } => self.kept.push(*kept),
            _ => {}
        }
    }
}

pub type FakePlanner = Planner<FakeMap, FakeGen, FakeEval, FakeExec>;

/// The paper's memoryless Algorithm 1 (no skipping of remembered
/// candidates), which the branch tests follow; `tests/memory.rs` tests the
/// extension.
pub fn config(max_iterations: usize) -> PlannerConfig {
    PlannerConfig {
        max_iterations,
        avoid_repeats: false,
        // The scripted batches follow the paper's listing, with no extra
        // GenPOIViewPoses call in EXPLORATION (tests/target_left.rs tests it).
        explore_only_for_target_views: false,
        ..PlannerConfig::default()
    }
}

pub fn planner(gen: FakeGen, eval: FakeEval, exec: FakeExec, cfg: PlannerConfig) -> FakePlanner {
    Planner::new(FakeMap::default(), gen, eval, exec, poi(), cfg).expect("valid planner")
}

/// Event names of the part of an iteration before the reachability checks.
pub fn head(behavior: Behavior) -> Vec<&'static str> {
    vec![
        "iteration_start",
        "generate_2d_map",
        match behavior {
            Behavior::Target => "gen_poi_view_poses",
            Behavior::Exploration => "gen_exploration_view_poses",
        },
        "filter_poses",
        "evaluate_poses",
    ]
}
