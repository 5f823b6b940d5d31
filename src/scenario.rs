//! Running the paper's experiments (Section IV) on the simulated NAO: one
//! scene, one method (the proposed whole-body primitives or the standard
//! head pan-and-tilt set), one seed.
//!
//! The `scenario` example is a command line over [`run_scenario`]; the
//! integration tests call it directly at a reduced resolution.
//!
//! Methods (Section IV-B): **proposed** plans TARGET views with the full
//! primitive set and EXPLORATION views with the narrower exploration set;
//! **standard** uses the head-only standard set for both behaviours.

use crate::checkpoint::{CheckpointError, ScenarioCheckpoint, SceneFingerprint};
pub use crate::tap::FrameTap;
use crate::tap::Tapped;
#[cfg(feature = "viz")]
use crate::viz::{top_down_png, TopDownScene, VizError};
use nbv_core::{
    Behavior, Candidate, Event, GainEvaluator, GroundMaps, Planner, PlannerConfig, PlannerError,
    PlannerObserver, PlannerState, RunReport,
};
use nbv_nao::sim_executor::{SimNaoConfig, SimulatedNao, WalkRecord};
use nbv_nao::{NaoModel, NaoReachability, PrimitiveLibrary, PrimitiveSet};
use nbv_sim::{Scene, World};
use nbv_tsdf::{TsdfConfig, TsdfVolume};
use nbv_views::{GainConfig, NbvViewGenerator, RayCastGain, ViewParams};
use serde::{Deserialize, Serialize};
use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Which primitive sets the robot may use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Whole-body primitives (the paper's proposed method).
    Proposed,
    /// Head pan and tilt only (the paper's baseline).
    Standard,
}

impl Method {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Method::Proposed => "proposed",
            Method::Standard => "standard",
        }
    }
}

/// Options of one run. Defaults are the paper's resolution: 1.1 cm voxels,
/// 640 x 480 frames, gains on a 160 x 120 virtual image.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScenarioOptions {
    /// The method.
    pub method: Method,
    /// Seed of every random draw (default 1).
    pub seed: u64,
    /// TSDF voxel edge `e_3D`, metres (default 0.011).
    pub voxel_size: f64,
    /// TSDF truncation in voxels (default 3).
    pub truncation_voxels: f64,
    /// Free space carved along pixels with no return, z-depth metres
    /// (default 3.0: the simulated room has no ceiling, so rays that pass
    /// over its walls return nothing; see `SimulatedNao`).
    pub carve_no_return: Option<f64>,
    /// Scale of the captured frames relative to 640 x 480 (default 1.0; CI uses 0.5).
    pub capture_scale: f64,
    /// Virtual image of the gain, pixels (default 160 x 120).
    pub gain_size: (usize, usize),
    /// Planner configuration (Table I defaults, `max_iterations` the core's 30).
    pub planner: PlannerConfig,
    /// The whole-body check of footstep plans (`nbv_nao::walk`; default on,
    /// see [`NaoReachability::walk_clearance`]).
    #[serde(default)]
    pub walk_clearance: Option<nbv_nao::WalkClearance>,
    /// Simulated robot (defaults of [`SimNaoConfig`]; capture and noise are
    /// taken from the scene's sensor and `capture_scale`).
    pub robot: SimNaoConfig,
}

impl Default for ScenarioOptions {
    fn default() -> Self {
        Self {
            method: Method::Proposed,
            seed: 1,
            voxel_size: 0.011,
            truncation_voxels: 3.0,
            carve_no_return: Some(3.0),
            capture_scale: 1.0,
            gain_size: (160, 120),
            planner: PlannerConfig::default(),
            walk_clearance: Some(nbv_nao::WalkClearance::default()),
            robot: SimNaoConfig::default(),
        }
    }
}

/// Errors of a scenario run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The scene file.
    #[error(transparent)]
    Scene(#[from] nbv_sim::SimError),
    /// The NAO model or primitive library.
    #[error(transparent)]
    Nao(#[from] nbv_nao::NaoError),
    /// The map.
    #[error(transparent)]
    Tsdf(#[from] nbv_tsdf::TsdfError),
    /// View generation or gains.
    #[error(transparent)]
    Views(#[from] nbv_views::ViewsError),
    /// The planner.
    #[error(transparent)]
    Planner(#[from] PlannerError),
    /// The simulated robot could not be set up.
    #[error("simulated robot: {0}")]
    Robot(#[from] nbv_core::ExecError),
    /// Pictures (feature `viz`).
    #[cfg(feature = "viz")]
    #[error(transparent)]
    Viz(#[from] VizError),
    /// Saving the run after an iteration, or resuming it.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// An option out of range.
    #[error("invalid option: {0}")]
    Option(String),
}

/// What the planner looked at in one iteration (kept for the pictures).
#[derive(Debug, Clone)]
pub struct IterationSnapshot {
    /// The 0-based iteration it is of.
    pub iteration: usize,
    /// M2D, MU, M2D^e and the frontier.
    pub maps: GroundMaps,
    /// The candidates after FilterPoses.
    pub candidates: Vec<Candidate>,
    /// The behaviour.
    pub behavior: Behavior,
}

/// Records snapshots, then forwards every event to another observer.
struct Recorder<'a> {
    inner: &'a mut dyn PlannerObserver,
    snapshots: Vec<IterationSnapshot>,
    maps: Option<GroundMaps>,
    behavior: Behavior,
    iteration: usize,
}

impl PlannerObserver for Recorder<'_> {
    fn on_event(&mut self, event: &Event<'_>) {
        match event {
            Event::IterationStart { behavior, index } => {
                self.behavior = *behavior;
                self.iteration = *index;
            }
            Event::Generate2DMap { maps, .. } => self.maps = Some((*maps).clone()),
            Event::EvaluatePoses { candidates, .. } => {
                if let Some(maps) = self.maps.take() {
                    self.snapshots.push(IterationSnapshot {
                        iteration: self.iteration,
                        maps,
                        candidates: candidates.to_vec(),
                        behavior: self.behavior,
                    });
                }
            }
            _ => {}
        }
        self.inner.on_event(event);
    }
}

/// The result of one run.
pub struct ScenarioRun {
    /// The planner's report.
    pub report: RunReport,
    /// The final map.
    pub map: TsdfVolume,
    /// The walks the robot made, in order.
    pub walks: Vec<WalkRecord>,
    /// One snapshot per iteration that evaluated candidates (of a resumed
    /// run: per iteration made after the resume).
    pub snapshots: Vec<IterationSnapshot>,
    /// Number of primitives the TARGET behaviour could use.
    pub target_primitives: usize,
    /// Number of primitives the EXPLORATION behaviour could use.
    pub exploration_primitives: usize,
    /// Options that had no effect on the gain used (a custom gain: see
    /// [`options_unused_by_custom_gain`]); empty with the paper's gain.
    pub warnings: Vec<String>,
}

/// Loads a scene and builds its world.
pub fn load_scene(path: &Path) -> Result<(Scene, Arc<World>), ScenarioError> {
    let scene = Scene::from_file(path)?;
    let world = Arc::new(World::new(&scene)?);
    Ok((scene, world))
}

/// The NAO with its default camera mount and a freshly generated primitive
/// library (Table I parameters).
pub fn load_robot() -> Result<(Arc<NaoModel>, Arc<PrimitiveLibrary>), ScenarioError> {
    let model = NaoModel::load()?;
    let (library, _stats) =
        PrimitiveLibrary::generate(&model, &nbv_nao::PrimitiveParams::default())?;
    Ok((Arc::new(model), Arc::new(library)))
}

/// The paper's gain (eq. 10-11) on the virtual image of `options`.
pub fn paper_gain(scene: &Scene, options: &ScenarioOptions) -> Result<RayCastGain, ScenarioError> {
    Ok(RayCastGain::new(GainConfig {
        width: options.gain_size.0,
        height: options.gain_size.1,
        sensor: scene.sensor.intrinsics,
        ..GainConfig::default()
    })?)
}

/// Runs Algorithm 1 on the simulated NAO in `scene` with the paper's gain.
pub fn run_scenario(
    scene: &Scene,
    world: Arc<World>,
    model: Arc<NaoModel>,
    library: Arc<PrimitiveLibrary>,
    options: &ScenarioOptions,
    observer: &mut dyn PlannerObserver,
) -> Result<ScenarioRun, ScenarioError> {
    let gain = paper_gain(scene, options)?;
    let mut run = run_scenario_with(scene, world, model, library, options, gain, observer)?;
    // the paper's gain reads every option
    run.warnings.clear();
    Ok(run)
}

/// Options of `options` that only the paper's gain reads ([`paper_gain`]):
/// with another evaluator they have no effect, and [`run_scenario_with`]
/// lists them in [`ScenarioRun::warnings`]. Today: `gain_size` when it is
/// not the default (the custom gain has its own `GainConfig`).
pub fn options_unused_by_custom_gain(options: &ScenarioOptions) -> Vec<String> {
    let mut out = Vec::new();
    let default = ScenarioOptions::default();
    if options.gain_size != default.gain_size {
        out.push(format!(
            "gain_size {}x{} has no effect on a custom gain (it only sizes the paper's gain, paper_gain); set the size in the custom gain's GainConfig",
            options.gain_size.0, options.gain_size.1
        ));
    }
    out
}

/// Runs Algorithm 1 on the simulated NAO in `scene` with any gain
/// evaluator (see the `custom_gain` example). Options that have no effect
/// on a custom gain are listed in [`ScenarioRun::warnings`]
/// ([`options_unused_by_custom_gain`]).
pub fn run_scenario_with<E: GainEvaluator<TsdfVolume>>(
    scene: &Scene,
    world: Arc<World>,
    model: Arc<NaoModel>,
    library: Arc<PrimitiveLibrary>,
    options: &ScenarioOptions,
    gain: E,
    observer: &mut dyn PlannerObserver,
) -> Result<ScenarioRun, ScenarioError> {
    finished(run_tapped(
        scene, world, model, library, options, gain, observer, None, None,
    )?)
}

/// [`run_scenario`] with a [`FrameTap`] that is also an observer of the
/// planner's events (a run recording: `nbv::record::McapRecorder`); the
/// run itself is the same. The tap gets the final surface at the end.
pub fn run_scenario_recorded<T: FrameTap + PlannerObserver>(
    scene: &Scene,
    world: Arc<World>,
    model: Arc<NaoModel>,
    library: Arc<PrimitiveLibrary>,
    options: &ScenarioOptions,
    tap: &RefCell<T>,
    observer: &mut dyn PlannerObserver,
) -> Result<ScenarioRun, ScenarioError> {
    let gain = paper_gain(scene, options)?;
    let mut both = |e: &Event<'_>| {
        tap.borrow_mut().on_event(e);
        observer.on_event(e);
    };
    let run = run_tapped(
        scene,
        world,
        model,
        library,
        options,
        gain,
        &mut both,
        Some(tap as &RefCell<dyn FrameTap>),
        None,
    )
    .and_then(finished)?;
    tap.borrow_mut().mesh(&run.map.mesh(None));
    Ok(run)
}

/// Saving a run after each iteration, and resuming it (files and errors
/// in [`crate::checkpoint`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Checkpointing {
    /// The method's output folder: the run is saved in its `checkpoint/`
    /// folder after the initial scan and after each iteration, and each
    /// iteration's picture is written there as `nbv_XX.png`
    /// (`write_picture`, feature `viz`) as soon as the iteration ends.
    pub dir: PathBuf,
    /// Go on from the run saved in `dir` (it must exist, and be of the same
    /// scene and options: [`CheckpointError`] otherwise) instead of
    /// starting anew.
    pub resume: bool,
    /// Stop, saved, once this many iterations are done in all (to be
    /// resumed later); `None` runs to the end.
    pub stop_after: Option<usize>,
}

/// How a run with [`Checkpointing`] ended.
// A `ScenarioRun` is large next to `Stopped`, but a run returns one value
// once: boxing it would only add a step for every caller.
#[allow(clippy::large_enum_variant)]
pub enum CheckpointedRun {
    /// The run ended as Algorithm 1 ends it.
    Finished(ScenarioRun),
    /// The run stopped at [`Checkpointing::stop_after`], saved.
    Stopped {
        /// Iterations done.
        iterations: usize,
    },
}

/// [`run_scenario`], saved after the initial scan and after each
/// iteration into `checkpoint.dir`, or resumed from what is saved there:
/// a run resumed from any iteration ends with the report of the run made
/// in one go with the same scene, options and seed (wall times aside),
/// the same final map and the same walks. The pictures of each
/// iteration are written as it ends. A resumed run's
/// [`ScenarioRun::snapshots`] hold the iterations made after the resume.
pub fn run_scenario_checkpointed(
    scene: &Scene,
    world: Arc<World>,
    model: Arc<NaoModel>,
    library: Arc<PrimitiveLibrary>,
    options: &ScenarioOptions,
    checkpoint: &Checkpointing,
    observer: &mut dyn PlannerObserver,
) -> Result<CheckpointedRun, ScenarioError> {
    let gain = paper_gain(scene, options)?;
    let mut run = run_tapped(
        scene,
        world,
        model,
        library,
        options,
        gain,
        observer,
        None,
        Some(checkpoint),
    )?;
    if let CheckpointedRun::Finished(run) = &mut run {
        run.warnings.clear();
    }
    Ok(run)
}

/// A run that ran to its end: without checkpoints it cannot stop early.
fn finished(run: CheckpointedRun) -> Result<ScenarioRun, ScenarioError> {
    match run {
        CheckpointedRun::Finished(run) => Ok(run),
        CheckpointedRun::Stopped { iterations } => Err(ScenarioError::Option(format!(
            "the run stopped after {iterations} iterations without a stop asked for"
        ))),
    }
}

type ScenarioPlanner<'t, E> = Planner<TsdfVolume, NbvViewGenerator, E, Tapped<'t, SimulatedNao>>;

/// Saves the run now into `dir/checkpoint`.
fn save_checkpoint<E: GainEvaluator<TsdfVolume>>(
    dir: &Path,
    scene: &Scene,
    options: &ScenarioOptions,
    planner: &ScenarioPlanner<'_, E>,
    state: &PlannerState,
) -> Result<(), ScenarioError> {
    let mut c = ScenarioCheckpoint {
        scene: SceneFingerprint::of(scene),
        options: options.clone(),
        map_file: String::new(),
        map_crc32: 0,
        planner: state.clone(),
        robot: planner.executor().inner().state(),
    };
    c.save(&dir.join("checkpoint"), planner.map())?;
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn run_tapped<'t, E: GainEvaluator<TsdfVolume>>(
    scene: &Scene,
    world: Arc<World>,
    model: Arc<NaoModel>,
    library: Arc<PrimitiveLibrary>,
    options: &ScenarioOptions,
    gain: E,
    observer: &mut dyn PlannerObserver,
    tap: Option<&'t RefCell<dyn FrameTap + 't>>,
    checkpoint: Option<&Checkpointing>,
) -> Result<CheckpointedRun, ScenarioError> {
    if !(options.capture_scale.is_finite()
        && options.capture_scale > 0.0
        && options.capture_scale <= 1.0)
    {
        return Err(ScenarioError::Option(format!(
            "capture_scale must be in (0, 1], got {}",
            options.capture_scale
        )));
    }
    let map_cfg = TsdfConfig {
        carve_no_return: options.carve_no_return,
        ..TsdfConfig::with_bounds(scene.volume, options.voxel_size, options.truncation_voxels)
    };
    let saved = match checkpoint {
        Some(c) if c.resume => {
            let dir = c.dir.join("checkpoint");
            let saved = ScenarioCheckpoint::load(&dir, scene, options)?;
            let map = saved.load_map(&dir, &map_cfg)?;
            Some((saved, map))
        }
        _ => None,
    };
    let (target_set, exploration_set) = match options.method {
        Method::Proposed => (PrimitiveSet::Full, PrimitiveSet::Exploration),
        Method::Standard => (PrimitiveSet::Standard, PrimitiveSet::Standard),
    };
    let target_views = library.views(target_set);
    let exploration_views = library.views(exploration_set);
    let (target_primitives, exploration_primitives) = (target_views.len(), exploration_views.len());
    let generator = NbvViewGenerator::new(target_views, exploration_views, ViewParams::default())?;
    let sensor = scene.sensor.intrinsics;
    let w = ((sensor.width as f64 * options.capture_scale).round() as usize).max(1);
    let h = ((sensor.height as f64 * options.capture_scale).round() as usize).max(1);
    let robot_cfg = SimNaoConfig {
        capture: sensor.scaled(w, h),
        noise_coeff: scene.sensor.noise_coeff,
        seed: options.seed ^ scene.sensor.seed.rotate_left(17),
        ..options.robot.clone()
    };
    let mut reach = NaoReachability::new(model.clone(), library.clone())?;
    reach.walk_clearance = options.walk_clearance;
    let mut robot = Tapped::new(
        SimulatedNao::new(model, library, reach, world, scene.start, robot_cfg)?,
        tap,
    );
    let (saved, map) = match saved {
        Some((saved, map)) => {
            robot.inner_mut().restore(saved.robot)?;
            (Some(saved.planner), map)
        }
        None => (None, TsdfVolume::new(map_cfg)?),
    };
    let mut planner = Planner::new(
        map,
        generator,
        gain,
        robot,
        scene.poi,
        options.planner.clone(),
    )?;
    let mut rec = Recorder {
        inner: observer,
        snapshots: Vec::new(),
        maps: None,
        behavior: Behavior::Target,
        iteration: 0,
    };
    let mut state = match saved {
        Some(state) => state,
        None => {
            let state = planner.start(&mut rec)?;
            if let Some(c) = checkpoint {
                save_checkpoint(&c.dir, scene, options, &planner, &state)?;
            }
            state
        }
    };
    while !state.is_finished() {
        if let Some(n) = checkpoint.and_then(|c| c.stop_after) {
            if state.next_iteration() >= n {
                return Ok(CheckpointedRun::Stopped {
                    iterations: state.next_iteration(),
                });
            }
        }
        #[cfg(feature = "viz")]
        let walks = planner.executor().inner().walks().len();
        planner.step(&mut state, &mut rec)?;
        let Some(c) = checkpoint else {
            continue;
        };
        #[cfg(feature = "viz")]
        if let Some(it) = state.report().iterations.last() {
            if let Some(snap) = rec.snapshots.iter().find(|s| s.iteration == it.index) {
                let walk = planner.executor().inner().walks().get(walks);
                let walk = if it.chosen.is_some() { walk } else { None };
                write_picture(snap, it, walk, scene, &c.dir)?;
            }
        }
        save_checkpoint(&c.dir, scene, options, &planner, &state)?;
    }
    let report = planner.finish(state, &mut rec);
    let snapshots = rec.snapshots;
    let (map, _generator, _gain, robot) = planner.into_parts();
    Ok(CheckpointedRun::Finished(ScenarioRun {
        warnings: options_unused_by_custom_gain(options),
        report,
        map,
        walks: robot.inner().walks().to_vec(),
        snapshots,
        target_primitives,
        exploration_primitives,
    }))
}

/// Writes the top-down PNG of one iteration into `dir` as `nbv_XX.png`
/// (`XX` the iteration's index): the planning maps, the candidates, the
/// robot, the chosen feet pose and the footsteps of `walk` (the walk the
/// iteration made, if any). Returns the file written.
#[cfg(feature = "viz")]
pub fn write_picture(
    snap: &IterationSnapshot,
    rec: &nbv_core::IterationRecord,
    walk: Option<&WalkRecord>,
    scene: &Scene,
    dir: &Path,
) -> Result<PathBuf, ScenarioError> {
    let steps = walk.map(|w| w.steps.clone()).unwrap_or_default();
    let path = dir.join(format!("nbv_{:02}.png", snap.iteration));
    top_down_png(
        &path,
        &snap.maps,
        &TopDownScene {
            candidates: &snap.candidates,
            chosen: rec.chosen.map(|c| c.candidate.feet),
            robot: Some(rec.feet_before),
            footsteps: &steps,
            poi: Some(scene.poi),
        },
        4,
    )?;
    Ok(path)
}

/// Writes a top-down PNG per iteration that has a snapshot into `dir`
/// ([`write_picture`]: `nbv_00.png`, ...). Returns the files written.
#[cfg(feature = "viz")]
pub fn write_pictures(
    run: &ScenarioRun,
    scene: &Scene,
    dir: &Path,
) -> Result<Vec<PathBuf>, ScenarioError> {
    let mut walks = run.walks.iter();
    let mut out = Vec::new();
    for rec in &run.report.iterations {
        // Every executed plan walked (even one that failed later), in order.
        let walk = if rec.chosen.is_some() {
            walks.next()
        } else {
            None
        };
        if let Some(snap) = run.snapshots.iter().find(|s| s.iteration == rec.index) {
            out.push(write_picture(snap, rec, walk, scene, dir)?);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod warning_tests {
    use super::*;

    #[test]
    fn a_gain_size_is_reported_unused_by_a_custom_gain() {
        assert!(options_unused_by_custom_gain(&ScenarioOptions::default()).is_empty());
        let o = ScenarioOptions {
            gain_size: (320, 240),
            ..ScenarioOptions::default()
        };
        let w = options_unused_by_custom_gain(&o);
        assert_eq!(w.len(), 1);
        assert!(w[0].contains("gain_size 320x240"), "{w:?}");
    }
}
