//! # nbv-bench
//!
//! A reproducible NBV benchmark: suites of scenes x methods x
//! seeds, run with the facade's scenario code (`nbv::scenario`) on the
//! simulated NAO, measured against the scene's ground truth
//! ([`nbv_sim::PoiTruth`]: POI surface coverage, observable unknown voxels,
//! mesh accuracy), with random and oracle baselines ([`methods`]).
//!
//! Outputs ([`write_outputs`]): `results.json` (schema in the crate README),
//! `results.csv` (one row per run and iteration), SVG plots ([`plots`]) and
//! `summary.md`. Runs are independent and run in parallel (rayon); each
//! run's numbers depend only on its scene, method and seed.

#![cfg_attr(not(test), deny(clippy::unwrap_used))]

pub mod methods;
mod output;
pub mod plots;

pub use output::{mean_sd, results_csv, summary_markdown, write_outputs};

use methods::{MeasureLog, Measured, OracleGain, RandomGain, TruthPoint};
use nbv::nao::{NaoModel, PrimitiveLibrary};
use nbv::scenario::{
    load_robot, paper_gain, run_scenario_with, Method as ScenarioMethod, ScenarioError,
    ScenarioOptions, ScenarioRun,
};
use nbv_core::{Event, PlannerObserver, Termination, VolumeMap};
use nbv_sim::{generate, mesh_accuracy, GenerateError, GeneratorParams, PoiTruth, Scene, World};
use nbv_tsdf::Crop;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// A benchmark method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Whole-body primitives, the paper's gain (Section III).
    Proposed,
    /// Head pan and tilt only, the paper's gain (Section IV-B baseline).
    Standard,
    /// The proposed candidates, a seeded uniformly random feasible one.
    Random,
    /// The proposed candidates ranked by true coverage gain (upper bound).
    Oracle,
}

impl Method {
    /// Every method, in report order.
    pub const ALL: [Method; 4] = [
        Method::Proposed,
        Method::Standard,
        Method::Random,
        Method::Oracle,
    ];

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Method::Proposed => "proposed",
            Method::Standard => "standard",
            Method::Random => "random",
            Method::Oracle => "oracle",
        }
    }

    /// Parses a comma-separated list (`proposed,standard,random,oracle`).
    pub fn parse_list(s: &str) -> Result<Vec<Method>, BenchError> {
        let mut out = Vec::new();
        for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let m = Method::ALL
                .into_iter()
                .find(|m| m.name() == part)
                .ok_or_else(|| BenchError::UnknownMethod(part.to_string()))?;
            if !out.contains(&m) {
                out.push(m);
            }
        }
        if out.is_empty() {
            return Err(BenchError::NoMethods);
        }
        Ok(out)
    }
}

/// Errors of the benchmark. A scene that fails while the suite runs is not
/// an error: it is recorded as a failed run ([`RunRecord::error`]).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BenchError {
    /// A method name that is not one of proposed, standard, random, oracle.
    #[error("unknown method '{0}' (use proposed, standard, random or oracle, comma-separated)")]
    UnknownMethod(String),
    /// An empty method list.
    #[error("no methods given (use --methods proposed,standard,random,oracle)")]
    NoMethods,
    /// The suite has no scenes.
    #[error("the suite '{0}' has no scenes")]
    EmptySuite(String),
    /// `--seeds 0`.
    #[error("the number of seeds must be at least 1, got 0")]
    ZeroSeeds,
    /// A scene file that cannot be read or parsed.
    #[error("unreadable scene: {0}")]
    Scene(#[from] nbv_sim::SimError),
    /// The generator.
    #[error(transparent)]
    Generate(#[from] GenerateError),
    /// Robot model or primitives.
    #[error(transparent)]
    Setup(Box<ScenarioError>),
    /// An option out of range.
    #[error("invalid option: {0}")]
    Option(String),
    /// Writing the outputs.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What failed.
        message: String,
    },
}

impl From<ScenarioError> for BenchError {
    fn from(e: ScenarioError) -> Self {
        BenchError::Setup(Box::new(e))
    }
}

/// Which scenes to run.
#[derive(Debug, Clone, PartialEq)]
pub enum Suite {
    /// The paper's two scenarios (`scenes/scenario1.toml`, `scenario2.toml`
    /// under the given repository root).
    Paper(PathBuf),
    /// `count` scenes from [`nbv_sim::generate()`] with seeds `first..first + count`.
    Generated {
        /// Number of scenes.
        count: usize,
        /// First generator seed.
        first: u64,
    },
    /// Every `*.toml` file of a folder (sorted by name).
    Dir(PathBuf),
}

impl Suite {
    /// The suite's name for the records.
    pub fn name(&self) -> &'static str {
        match self {
            Suite::Paper(_) => "paper",
            Suite::Generated { .. } => "generated",
            Suite::Dir(_) => "dir",
        }
    }

    /// The scene files; generated scenes are written under `scene_dir`
    /// first (so that every run can be reproduced from its file).
    pub fn scene_files(&self, scene_dir: &Path) -> Result<Vec<PathBuf>, BenchError> {
        let files = match self {
            Suite::Paper(root) => vec![
                root.join("scenes/scenario1.toml"),
                root.join("scenes/scenario2.toml"),
            ],
            Suite::Generated { count, first } => {
                let params = GeneratorParams::default();
                let mut out = Vec::new();
                for seed in *first..*first + *count as u64 {
                    let mut g = generate(&params, seed)?;
                    out.push(g.write(scene_dir)?);
                }
                out
            }
            Suite::Dir(dir) => {
                let rd = std::fs::read_dir(dir).map_err(|e| BenchError::Io {
                    path: dir.display().to_string(),
                    message: e.to_string(),
                })?;
                let mut v: Vec<PathBuf> = rd
                    .filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                    .collect();
                v.sort();
                v
            }
        };
        if files.is_empty() {
            return Err(BenchError::EmptySuite(self.name().into()));
        }
        Ok(files)
    }
}

/// Options of a benchmark. Defaults: the coarse set-up of the generated
/// suite (2 cm voxels, half-size frames, 80 x 60 gain image), the core's
/// iteration cap (30), one seed.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchOptions {
    /// Methods to run.
    pub methods: Vec<Method>,
    /// Seeds per scene and method (default 1: seed 1).
    pub seeds: usize,
    /// TSDF voxel edge, metres (default 0.02).
    pub voxel_size: f64,
    /// Captured frame scale relative to 640 x 480 (default 0.5).
    pub capture_scale: f64,
    /// Gain image, pixels (default 80 x 60).
    pub gain_size: (usize, usize),
    /// Most NBV iterations (default: the core's, 30).
    pub max_iterations: usize,
    /// Surface samples the oracle tests per view (default 256).
    pub oracle_samples: usize,
    /// Run scenes in parallel (default true); false runs them one by one.
    pub parallel: bool,
}

impl Default for BenchOptions {
    fn default() -> Self {
        Self {
            methods: Method::ALL.to_vec(),
            seeds: 1,
            voxel_size: 0.02,
            capture_scale: 0.5,
            gain_size: (80, 60),
            max_iterations: nbv_core::PlannerConfig::default().max_iterations,
            oracle_samples: 256,
            parallel: true,
        }
    }
}

/// One iteration's row (also one row of `results.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IterationRow {
    /// 0-based NBV iteration.
    pub iteration: usize,
    /// `TARGET` or `EXPLORATION`.
    pub behavior: String,
    /// Whether a view was executed and observed.
    pub executed: bool,
    /// Coverage of the true POI surface after this iteration.
    pub coverage: f64,
    /// Observable unknown POI voxels after this iteration.
    pub observable_unknown: usize,
    /// Unknown POI voxels (the paper's figure) after this iteration.
    pub unknown_poi_voxels: usize,
    /// Gain of the chosen view (the method's own ranking value).
    pub chosen_gain: Option<f64>,
    /// Primitive id of the chosen view.
    pub primitive: Option<String>,
    /// Chosen feet pose `[x, y, theta]`.
    pub feet: Option<[f64; 3]>,
    /// Footsteps walked.
    pub steps: usize,
    /// Robot time of this iteration (walk, primitive, observation), seconds.
    pub robot_s: f64,
    /// Seconds per Algorithm 1 function (as in [`RunRecord::cpu_s`]).
    pub cpu_s: nbv_core::StepDurations,
}

/// One run: a scene, a method, a seed (one record of `results.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Scene name.
    pub scene: String,
    /// Scene file.
    pub scene_file: String,
    /// Method.
    pub method: Method,
    /// Seed of the run.
    pub seed: u64,
    /// Set when the run failed; the other fields are then empty.
    pub error: Option<String>,
    /// Coverage of the true POI surface: after the initial scan, then one
    /// value per iteration.
    pub coverage: Vec<f64>,
    /// Mean of `coverage` over its points (the area under the coverage-vs-NBV
    /// curve, normalised to [0, 1]).
    pub coverage_auc: f64,
    /// Last value of `coverage`.
    pub final_coverage: f64,
    /// Coverage of the objects only (floor left out), same points.
    pub objects_coverage: Vec<f64>,
    /// Observable unknown POI voxels, same points as `coverage`.
    pub observable_unknown: Vec<usize>,
    /// Unknown POI voxels (the paper's Fig. 11 figure), same points.
    pub unknown_poi_voxels: Vec<usize>,
    /// Robot time at each point, seconds (the initial scan's first).
    pub robot_time_s: Vec<f64>,
    /// How the run ended (the planner's `Termination`, its name).
    pub termination: String,
    /// Whether it ended by Algorithm 1's own rule (not the cap, not failures).
    pub algorithm_termination: bool,
    /// Contacts with the world.
    pub contacts: usize,
    /// Iterations whose chosen view (primitive and feet) equals the previous
    /// iteration's and whose observation left the observable unknown
    /// unchanged or failed: repeated fruitless candidates.
    pub repeated_fruitless: usize,
    /// Path walked, metres (sum of footstep displacements).
    pub path_length_m: f64,
    /// Footsteps walked.
    pub steps: usize,
    /// Total robot time, seconds.
    pub robot_s: f64,
    /// Seconds per Algorithm 1 function, summed over the run, as the core
    /// records them: planner wall time for the planning functions, robot
    /// time for `walk_to`, `execute_mov_primitive` and `observation`.
    pub cpu_s: nbv_core::StepDurations,
    /// Mean distance of the final POI mesh's vertices to the true surface, metres.
    pub mesh_mean_m: f64,
    /// RMS of that distance, metres.
    pub mesh_rms_m: f64,
    /// Surface samples of the POI.
    pub surface_samples: usize,
    /// Wall time of the run, seconds.
    pub wall_s: f64,
    /// Per-iteration rows.
    pub iterations: Vec<IterationRow>,
    /// Final covered mask of the surface samples, for the pictures (not
    /// written to JSON).
    #[serde(skip)]
    pub final_mask: Vec<bool>,
    /// The samples, `[x, y, z]`, for the pictures (not written to JSON).
    #[serde(skip)]
    pub sample_points: Vec<[f64; 3]>,
}

impl RunRecord {
    fn failed(scene: &str, file: &Path, method: Method, seed: u64, error: String) -> Self {
        Self {
            scene: scene.into(),
            scene_file: file.display().to_string(),
            method,
            seed,
            error: Some(error),
            coverage: vec![],
            coverage_auc: 0.0,
            final_coverage: 0.0,
            objects_coverage: vec![],
            observable_unknown: vec![],
            unknown_poi_voxels: vec![],
            robot_time_s: vec![],
            termination: "failed".into(),
            algorithm_termination: false,
            contacts: 0,
            repeated_fruitless: 0,
            path_length_m: 0.0,
            steps: 0,
            robot_s: 0.0,
            cpu_s: Default::default(),
            mesh_mean_m: 0.0,
            mesh_rms_m: 0.0,
            surface_samples: 0,
            wall_s: 0.0,
            iterations: vec![],
            final_mask: vec![],
            sample_points: vec![],
        }
    }
}

/// Observer of a run: sets the iteration for [`Measured`] and collects robot time.
struct Watch {
    log: Arc<Mutex<MeasureLog>>,
    initial_robot_s: f64,
    robot_s: Vec<f64>,
}

impl PlannerObserver for Watch {
    fn on_event(&mut self, event: &Event<'_>) {
        match event {
            Event::InitialScan { robot_s, .. } => self.initial_robot_s = *robot_s,
            Event::IterationStart { index, .. } => {
                if let Ok(mut l) = self.log.lock() {
                    l.iteration = Some(*index);
                }
                if self.robot_s.len() <= *index {
                    self.robot_s.resize(*index + 1, 0.0);
                }
            }
            Event::Executed { report, .. } => {
                if let Some(last) = self.robot_s.last_mut() {
                    *last += report.walk_s + report.primitive_s;
                }
            }
            Event::Observation { robot_s, .. } => {
                if let Some(last) = self.robot_s.last_mut() {
                    *last += robot_s;
                }
            }
            _ => {}
        }
    }
}

/// Everything one scene's runs share.
pub struct SceneSetup {
    /// The scene.
    pub scene: Scene,
    /// Its file.
    pub file: PathBuf,
    /// Its true world.
    pub world: Arc<World>,
    /// Its ground truth at the benchmark's voxel size.
    pub truth: Arc<PoiTruth>,
}

impl SceneSetup {
    /// Loads a scene file and samples its truth for `voxel_size`.
    pub fn load(file: &Path, voxel_size: f64) -> Result<Self, BenchError> {
        let scene = Scene::from_file(file)?;
        let world = Arc::new(World::new(&scene)?);
        let truth = Arc::new(PoiTruth::new(
            &world,
            scene.poi,
            voxel_size,
            scene.volume.min,
        ));
        Ok(Self {
            scene,
            file: file.to_path_buf(),
            world,
            truth,
        })
    }
}

/// Runs one method with one seed on one scene.
pub fn run_one(
    setup: &SceneSetup,
    model: Arc<NaoModel>,
    library: Arc<PrimitiveLibrary>,
    method: Method,
    seed: u64,
    options: &BenchOptions,
) -> RunRecord {
    let t0 = std::time::Instant::now();
    let scene = &setup.scene;
    let mut opts = ScenarioOptions {
        method: if method == Method::Standard {
            ScenarioMethod::Standard
        } else {
            ScenarioMethod::Proposed
        },
        seed,
        voxel_size: options.voxel_size,
        capture_scale: options.capture_scale,
        gain_size: options.gain_size,
        ..ScenarioOptions::default()
    };
    opts.planner.max_iterations = options.max_iterations;
    let log = Arc::new(Mutex::new(MeasureLog::default()));
    let mut watch = Watch {
        log: log.clone(),
        initial_robot_s: 0.0,
        robot_s: Vec::new(),
    };
    let threshold = opts.planner.gain_threshold;
    let result = paper_gain(scene, &opts).and_then(|gain| {
        let truth = setup.truth.clone();
        let world = setup.world.clone();
        let mut run = |g: Box<dyn DynGain>| {
            run_scenario_with(
                scene,
                world.clone(),
                model.clone(),
                library.clone(),
                &opts,
                g,
                &mut watch,
            )
        };
        match method {
            Method::Proposed | Method::Standard => {
                run(Box::new(Measured::new(gain, truth, log.clone())) as Box<dyn DynGain>)
            }
            Method::Random => run(Box::new(Measured::new(
                RandomGain::new(gain, threshold, seed),
                truth,
                log.clone(),
            ))),
            Method::Oracle => {
                let cam = scene
                    .sensor
                    .intrinsics
                    .scaled(options.gain_size.0, options.gain_size.1);
                run(Box::new(Measured::new(
                    OracleGain::new(
                        gain,
                        threshold,
                        world.clone(),
                        truth.clone(),
                        cam,
                        options.oracle_samples,
                    )
                    .with_sweep(&opts.robot.sweep.observe_pitch_offsets),
                    truth,
                    log.clone(),
                )))
            }
        }
    });
    match result {
        Ok(run) => record(
            setup,
            method,
            seed,
            &run,
            &log,
            &watch,
            t0.elapsed().as_secs_f64(),
        ),
        Err(e) => RunRecord::failed(&scene.name, &setup.file, method, seed, e.to_string()),
    }
}

/// A boxed gain over the TSDF map (so that one `run_scenario_with` call
/// serves every method).
pub trait DynGain: nbv_core::GainEvaluator<nbv_tsdf::TsdfVolume> {}
impl<T: nbv_core::GainEvaluator<nbv_tsdf::TsdfVolume>> DynGain for T {}

impl nbv_core::GainEvaluator<nbv_tsdf::TsdfVolume> for Box<dyn DynGain> {
    fn evaluate(
        &self,
        ctx: &nbv_core::PlanningContext<'_, nbv_tsdf::TsdfVolume>,
        behavior: nbv_core::Behavior,
        views: &[nbv_core::Candidate],
        gains: &mut Vec<f64>,
    ) {
        (**self).evaluate(ctx, behavior, views, gains)
    }
    fn prospective_target(
        &self,
        ctx: &nbv_core::PlanningContext<'_, nbv_tsdf::TsdfVolume>,
        views: &[nbv_core::Candidate],
        gains: &mut Vec<f64>,
    ) {
        (**self).prospective_target(ctx, views, gains)
    }
}

fn record(
    setup: &SceneSetup,
    method: Method,
    seed: u64,
    run: &ScenarioRun,
    log: &Mutex<MeasureLog>,
    watch: &Watch,
    wall_s: f64,
) -> RunRecord {
    let truth = &setup.truth;
    let final_point = TruthPoint::measure(truth, &run.map);
    let points = log.lock().map(|l| l.points.clone()).unwrap_or_default();
    let report = &run.report;
    let n = report.iterations.len();
    // The truth after the initial scan, then after each iteration: the
    // measurement at the next iteration's first evaluation, or the final map.
    let after = |k: Option<usize>| -> TruthPoint {
        let from = k.map_or(0, |k| k + 1);
        points
            .iter()
            .find(|(i, _)| *i >= from)
            .map(|p| p.1)
            .unwrap_or(final_point)
    };
    let mut series = vec![after(None)];
    series.extend((0..n).map(|k| after(Some(k))));
    // Coverage cannot drop: a covered sample stays covered unless the map
    // forgets a surface; keep the measured values (the sanity test checks).
    let coverage: Vec<f64> = series.iter().map(|p| p.coverage).collect();
    let mut unknown = vec![report.initial_unknown_poi_voxels];
    unknown.extend(report.iterations.iter().map(|r| r.unknown_poi_voxels));
    let mut robot_time = vec![watch.initial_robot_s];
    let mut rows = Vec::with_capacity(n);
    let mut walks = run.walks.iter();
    let mut total_steps = 0usize;
    let mut path = 0.0;
    let mut cpu = nbv_core::StepDurations::default();
    let mut repeated = 0usize;
    let mut prev: Option<(String, [f64; 3])> = None;
    for (k, r) in report.iterations.iter().enumerate() {
        let rs = watch.robot_s.get(k).copied().unwrap_or(0.0);
        robot_time.push(robot_time[k] + rs);
        let walk = if r.chosen.is_some() {
            walks.next()
        } else {
            None
        };
        let steps = walk.map_or(0, |w| w.steps.len());
        if let Some(w) = walk {
            let mut at = w.from;
            for (_, s) in &w.steps {
                path += (s.x - at.x).hypot(s.y - at.y);
                at = *s;
            }
        }
        total_steps += steps;
        add_durations(&mut cpu, &r.durations_s);
        let chosen = r.chosen.as_ref().map(|c| {
            let f = c.candidate.feet;
            (format!("{:?}", c.candidate.primitive), [f.x, f.y, f.theta])
        });
        let fruitless = series[k + 1].observable_unknown >= series[k].observable_unknown
            || r.execution.is_none();
        if let (Some(c), Some(p)) = (&chosen, &prev) {
            let same = c.0 == p.0 && (0..3).all(|i| (c.1[i] - p.1[i]).abs() < 1e-6);
            if same && fruitless {
                repeated += 1;
            }
        }
        if chosen.is_some() {
            prev = chosen.clone();
        }
        rows.push(IterationRow {
            iteration: k,
            behavior: r.behavior.to_string(),
            executed: r.execution.is_some(),
            coverage: series[k + 1].coverage,
            observable_unknown: series[k + 1].observable_unknown,
            unknown_poi_voxels: r.unknown_poi_voxels,
            chosen_gain: r.chosen.as_ref().map(|c| c.gain),
            primitive: chosen.as_ref().map(|c| c.0.clone()),
            feet: chosen.map(|c| c.1),
            steps,
            robot_s: rs,
            cpu_s: r.durations_s,
        });
    }
    let mesh = run.map.mesh(Some(Crop::Sphere(setup.scene.poi)));
    let verts: Vec<nalgebra::Point3<f64>> = mesh
        .vertices
        .iter()
        .map(|v| nalgebra::Point3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2])))
        .collect();
    let acc = mesh_accuracy(&setup.world, &verts);
    let auc = coverage.iter().sum::<f64>() / coverage.len() as f64;
    let algorithm_termination = report.termination.is_algorithm_end();
    RunRecord {
        scene: setup.scene.name.clone(),
        scene_file: setup.file.display().to_string(),
        method,
        seed,
        error: None,
        final_coverage: coverage.last().copied().unwrap_or(0.0),
        coverage_auc: auc,
        coverage,
        objects_coverage: series.iter().map(|p| p.objects_coverage).collect(),
        observable_unknown: series.iter().map(|p| p.observable_unknown).collect(),
        unknown_poi_voxels: unknown,
        robot_s: robot_time.last().copied().unwrap_or(0.0),
        robot_time_s: robot_time,
        termination: termination_name(&report.termination),
        algorithm_termination,
        contacts: report.contacts,
        repeated_fruitless: repeated,
        path_length_m: path,
        steps: total_steps,
        cpu_s: cpu,
        mesh_mean_m: acc.mean,
        mesh_rms_m: acc.rms,
        surface_samples: truth.samples.len(),
        wall_s,
        iterations: rows,
        final_mask: truth.covered_mask(run.map.as_ref_map()),
        sample_points: truth
            .samples
            .iter()
            .map(|s| [s.point.x, s.point.y, s.point.z])
            .collect(),
    }
}

/// The map as a `VolumeMap` reference (keeps the call sites short).
trait AsRefMap {
    fn as_ref_map(&self) -> &dyn VolumeMap;
}

impl AsRefMap for nbv_tsdf::TsdfVolume {
    fn as_ref_map(&self) -> &dyn VolumeMap {
        self
    }
}

fn add_durations(a: &mut nbv_core::StepDurations, b: &nbv_core::StepDurations) {
    a.generate_2d_map += b.generate_2d_map;
    a.gen_poi_view_poses += b.gen_poi_view_poses;
    a.gen_exploration_view_poses += b.gen_exploration_view_poses;
    a.filter_poses += b.filter_poses;
    a.evaluate_poses += b.evaluate_poses;
    a.check_mov_primitive_collisions += b.check_mov_primitive_collisions;
    a.plan_walk_to += b.plan_walk_to;
    a.walk_to += b.walk_to;
    a.execute_mov_primitive += b.execute_mov_primitive;
    a.observation += b.observation;
}

/// The termination's name (`LowGainInExploration`, `MaxIterations`, ...).
pub fn termination_name(t: &Termination) -> String {
    let s = format!("{t:?}");
    s.split([' ', '{', '(']).next().unwrap_or("").to_string()
}

/// The result of a suite.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SuiteResults {
    /// `paper`, `generated` or `dir`.
    pub suite: String,
    /// Voxel size, metres.
    pub voxel_size: f64,
    /// Capture scale.
    pub capture_scale: f64,
    /// Gain image, pixels.
    pub gain_size: (usize, usize),
    /// Iteration cap.
    pub max_iterations: usize,
    /// Every run, ordered by scene file, method, seed.
    pub runs: Vec<RunRecord>,
}

/// Runs every scene x method x seed of `suite`; `progress` is called once
/// per finished run (from any thread). Scenes that cannot be loaded are
/// recorded as failed runs; bad options are errors.
pub fn run_suite(
    suite: &Suite,
    scene_dir: &Path,
    options: &BenchOptions,
    progress: &(dyn Fn(&RunRecord) + Sync),
) -> Result<SuiteResults, BenchError> {
    if options.seeds == 0 {
        return Err(BenchError::ZeroSeeds);
    }
    if options.methods.is_empty() {
        return Err(BenchError::NoMethods);
    }
    if !(options.voxel_size.is_finite() && options.voxel_size > 0.0) {
        return Err(BenchError::Option(format!(
            "voxel_size must be positive, got {}",
            options.voxel_size
        )));
    }
    let files = suite.scene_files(scene_dir)?;
    let (model, library) = load_robot()?;
    let jobs: Vec<(usize, Method, u64)> = (0..files.len())
        .flat_map(|s| {
            options
                .methods
                .iter()
                .flat_map(move |&m| (1..=options.seeds as u64).map(move |seed| (s, m, seed)))
        })
        .collect();
    let setups: Vec<Result<SceneSetup, String>> = files
        .par_iter()
        .map(|f| SceneSetup::load(f, options.voxel_size).map_err(|e| e.to_string()))
        .collect();
    let job = |&(s, m, seed): &(usize, Method, u64)| -> RunRecord {
        let rec = match &setups[s] {
            Ok(setup) => run_one(setup, model.clone(), library.clone(), m, seed, options),
            Err(e) => {
                let name = files[s]
                    .file_stem()
                    .map(|x| x.to_string_lossy().into_owned())
                    .unwrap_or_default();
                RunRecord::failed(&name, &files[s], m, seed, e.clone())
            }
        };
        progress(&rec);
        rec
    };
    let runs: Vec<RunRecord> = if options.parallel {
        jobs.par_iter().map(job).collect()
    } else {
        jobs.iter().map(job).collect()
    };
    Ok(SuiteResults {
        suite: suite.name().into(),
        voxel_size: options.voxel_size,
        capture_scale: options.capture_scale,
        gain_size: options.gain_size,
        max_iterations: options.max_iterations,
        runs,
    })
}
