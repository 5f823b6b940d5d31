//! The main job: Algorithm 1 on the simulated NAO in one of the paper's
//! scenarios, with the proposed method, the standard one, or both.
//!
//! ```text
//! cargo run --release --example scenario -- --scene scenes/scenario1.toml --method both --out out/scenario1 [--seed N]
//! ```
//!
//! Writes, per method, `DIR/<method>/report.json` (the `RunReport`),
//! `map.tsdf` (the fused map, `TsdfVolume::load` reads it back), `map.bt`
//! (its occupied and free voxels as an OctoMap binary tree),
//! `mesh.ply` (the fused surface), `poi_mesh.ply` (cropped to the POI
//! sphere) and `nbv_XX.png` (top-down maps per iteration); and
//! `DIR/unknown.svg` (Fig. 11: unknown POI voxels after each NBV, every
//! method run), `DIR/fig12.png` (Fig. 12: the final POI mesh of each method,
//! left to right in the order run, seen from the arena's side of the POI)
//! and `DIR/summary.json` (per method: the run's facts, its table cells
//! under `ours` and the paper's Table II cells under `paper`). Prints the
//! Table II-like table with the paper's column beside each method's.
//! `--record FILE.mcap` (with `--features record`) also records the run in
//! MCAP with Foxglove's schemas (see `nbv::record`).
//!
//! Without `--record`, each method's run is saved after the initial scan
//! and after each iteration in `DIR/<method>/checkpoint/` (see
//! `nbv::checkpoint`), and each iteration's picture is written as it ends;
//! `--resume DIR` goes on from there with the options saved in
//! `DIR/run.json` and ends with the report the uninterrupted run would
//! have given. `--stop-after N` stops every method after N iterations,
//! saved, to be resumed later.

#[path = "common/progress.rs"]
mod progress;

use clap::{Parser, ValueEnum};
use nbv::core::Behavior;
use nbv::mesh_render::fig12_png;
use nbv::nao::{NaoModel, PrimitiveLibrary};
use nbv::report_table::{column, paper_row, render_table_beside_paper, table_rows, TableColumn};
use nbv::scenario::{
    load_robot, load_scene, run_scenario_checkpointed, write_pictures, CheckpointedRun,
    Checkpointing, Method, ScenarioOptions, ScenarioRun,
};
use nbv::sim::{Scene, World};
use nbv::tsdf::Crop;
use nbv::viz::{unknown_svg, UnknownSeries};
use progress::Progress;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

#[derive(Clone, Copy, Debug, PartialEq, ValueEnum, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
enum MethodArg {
    Proposed,
    Standard,
    Both,
}

/// Runs the paper's NBV experiment on the simulated NAO.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Args {
    /// Scene file (TOML, see nbv-sim's README). Required unless --resume.
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Which method to run [default: both].
    #[arg(long, value_enum)]
    method: Option<MethodArg>,
    /// Output directory. Required unless --resume.
    #[arg(long, conflicts_with = "resume")]
    out: Option<PathBuf>,
    /// Seed of every random draw; the same seed gives the same run [default: 1].
    #[arg(long, allow_negative_numbers = true)]
    seed: Option<u64>,
    /// TSDF voxel size, metres [default: 0.011, Table I].
    #[arg(long, allow_negative_numbers = true)]
    voxel_size: Option<f64>,
    /// Scale of the captured depth frames relative to 640 x 480 [default: 1.0].
    #[arg(long, allow_negative_numbers = true)]
    capture_scale: Option<f64>,
    /// Gain image width x height, pixels [default: 160x120].
    #[arg(long)]
    gain_size: Option<String>,
    /// Most NBV iterations [default: 30, `PlannerConfig::max_iterations`].
    #[arg(long)]
    max_iterations: Option<usize>,
    /// EXPLORATION as the paper's listing: go on exploring until no
    /// EXPLORATION view reaches g_th, also once no TARGET view is left
    /// (`PlannerConfig::explore_only_for_target_views = false`).
    #[arg(long)]
    explore_all: bool,
    /// Go on with the run saved in this output directory (the `--out` of
    /// the run cut short), with the options it was started with (saved in
    /// `DIR/run.json`; options given here must be the same).
    #[arg(long, value_name = "DIR")]
    resume: Option<PathBuf>,
    /// Stop every method after this many iterations in all, saved, to be
    /// resumed with --resume.
    #[arg(long)]
    stop_after: Option<usize>,
    /// No progress bars.
    #[arg(long)]
    quiet: bool,
    /// Record the run in MCAP (Foxglove schemas) to this file; with
    /// `--method both`, one file per method (`FILE` with `_proposed` /
    /// `_standard` before the extension). Needs `--features record`.
    /// A recorded run is not saved for --resume.
    #[arg(long)]
    record: Option<PathBuf>,
}

/// The options of a run, as saved in `OUT/run.json` for --resume.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
struct RunArgs {
    scene: PathBuf,
    method: MethodArg,
    seed: u64,
    voxel_size: f64,
    capture_scale: f64,
    gain_size: String,
    max_iterations: usize,
    /// `--explore-all` (false in runs saved before it existed).
    #[serde(default)]
    explore_all: bool,
}

impl RunArgs {
    /// The options given, else those of `saved`, else the defaults.
    fn resolve(args: &Args, saved: Option<RunArgs>) -> Result<Self, String> {
        let scene = match (&args.scene, &saved) {
            (Some(s), _) => s.clone(),
            (None, Some(r)) => r.scene.clone(),
            (None, None) => return Err("--scene is required (unless --resume)".into()),
        };
        Ok(Self {
            scene,
            method: args
                .method
                .or(saved.as_ref().map(|r| r.method))
                .unwrap_or(MethodArg::Both),
            seed: args.seed.or(saved.as_ref().map(|r| r.seed)).unwrap_or(1),
            voxel_size: args
                .voxel_size
                .or(saved.as_ref().map(|r| r.voxel_size))
                .unwrap_or(0.011),
            capture_scale: args
                .capture_scale
                .or(saved.as_ref().map(|r| r.capture_scale))
                .unwrap_or(1.0),
            gain_size: args
                .gain_size
                .clone()
                .or(saved.as_ref().map(|r| r.gain_size.clone()))
                .unwrap_or_else(|| "160x120".into()),
            max_iterations: args
                .max_iterations
                .or(saved.as_ref().map(|r| r.max_iterations))
                .unwrap_or(30),
            explore_all: args.explore_all || saved.as_ref().is_some_and(|r| r.explore_all),
        })
    }
}

/// The recording file of method `m`.
fn record_path(base: &std::path::Path, m: Method, both: bool) -> PathBuf {
    if !both {
        return base.to_path_buf();
    }
    let stem = base
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    base.with_file_name(format!("{stem}_{}.mcap", m.name()))
}

/// The output folder and, with `--resume`, the options the run was started with.
fn output_dir(args: &Args) -> Result<(PathBuf, Option<RunArgs>), Box<dyn std::error::Error>> {
    match (&args.resume, &args.out) {
        (Some(dir), _) => {
            if args.record.is_some() {
                return Err(
                    "--record cannot be combined with --resume: a recording covers one whole run"
                        .into(),
                );
            }
            let path = dir.join("run.json");
            let text = std::fs::read_to_string(&path).map_err(|e| {
                format!(
                    "{}: {e} (--resume needs the --out folder of a scenario run)",
                    path.display()
                )
            })?;
            let saved: RunArgs = serde_json::from_str(&text)
                .map_err(|e| format!("{}: not a scenario run's options: {e}", path.display()))?;
            Ok((dir.clone(), Some(saved)))
        }
        (None, Some(out)) => Ok((out.clone(), None)),
        (None, None) => Err("--out is required (unless --resume)".into()),
    }
}

/// `--gain-size WxH` as `(W, H)` pixels.
fn parse_gain_size(s: &str) -> Result<(usize, usize), String> {
    s.split_once('x')
        .and_then(|(a, b)| Some((a.parse::<usize>().ok()?, b.parse::<usize>().ok()?)))
        .ok_or_else(|| format!("--gain-size must look like 160x120, got '{s}'"))
}

/// What every method's run shares: the scene, its world and the robot.
struct Setup {
    scene: Scene,
    world: Arc<World>,
    model: Arc<NaoModel>,
    library: Arc<PrimitiveLibrary>,
}

fn run(args: Args) -> Result<(), Box<dyn std::error::Error>> {
    let (out, saved) = output_dir(&args)?;
    let resuming = saved.is_some();
    let run_args = RunArgs::resolve(&args, saved)?;
    let (w, h) = parse_gain_size(&run_args.gain_size)?;
    let (scene, world) = load_scene(&run_args.scene)?;
    eprintln!(
        "scene '{}': {} objects, POI r = {} m",
        scene.name,
        scene.objects.len(),
        scene.poi.radius
    );
    let t = std::time::Instant::now();
    let (model, library) = load_robot()?;
    eprintln!(
        "primitives: {} full, {} standard, {} exploration ({:.2} s)",
        library.full.len(),
        library.standard.len(),
        library.exploration.len(),
        t.elapsed().as_secs_f64()
    );
    let setup = Setup {
        scene,
        world,
        model,
        library,
    };
    let methods: Vec<Method> = match run_args.method {
        MethodArg::Proposed => vec![Method::Proposed],
        MethodArg::Standard => vec![Method::Standard],
        MethodArg::Both => vec![Method::Proposed, Method::Standard],
    };
    std::fs::create_dir_all(&out)?;
    if !resuming {
        // The scene by its absolute path, so that --resume works from any folder.
        let mut run_args = run_args.clone();
        run_args.scene = std::fs::canonicalize(&run_args.scene).unwrap_or(run_args.scene);
        std::fs::write(
            out.join("run.json"),
            serde_json::to_string_pretty(&run_args)?,
        )?;
    }
    let mut runs = Vec::new();
    let mut stopped = Vec::new();
    let mut poi_meshes = Vec::new();
    for m in methods {
        let mut opts = ScenarioOptions {
            method: m,
            seed: run_args.seed,
            voxel_size: run_args.voxel_size,
            capture_scale: run_args.capture_scale,
            gain_size: (w, h),
            ..ScenarioOptions::default()
        };
        opts.planner.max_iterations = run_args.max_iterations;
        opts.planner.explore_only_for_target_views = !run_args.explore_all;
        let dir = out.join(m.name());
        std::fs::create_dir_all(&dir)?;
        let Some(run) = run_method(&args, &run_args, &setup, &opts, &dir, resuming)? else {
            stopped.push(m);
            continue;
        };
        poi_meshes.push(write_run(&args, &run, &setup.scene, &dir, m)?);
        runs.push((m, run));
    }
    if !stopped.is_empty() {
        eprintln!(
            "stopped before the end; go on with: scenario --resume {}",
            out.display()
        );
        return Ok(());
    }
    let series = write_figures(&out, &setup.scene, &runs, &poi_meshes)?;
    write_summary(&out, &runs, &series)?;
    let columns: Vec<(Method, TableColumn<'_>)> =
        runs.iter().map(|(m, r)| (*m, column(*m, r))).collect();
    print!("{}", render_table_beside_paper(&columns));
    println!("paper: Table II (Scenario 1, real NAO; robot times in seconds), NBV counts and termination from Section IV-B's text");
    Ok(())
}

/// Runs one method: saved in `dir/checkpoint` (resumed from there when
/// resuming and it was started), or recorded with `--record`. `None`: it
/// stopped after `--stop-after` iterations, saved.
fn run_method(
    args: &Args,
    run_args: &RunArgs,
    setup: &Setup,
    opts: &ScenarioOptions,
    dir: &Path,
    resuming: bool,
) -> Result<Option<ScenarioRun>, Box<dyn std::error::Error>> {
    let m = opts.method;
    let mut progress = Progress {
        bar: None,
        quiet: args.quiet,
        label: m.name().into(),
    };
    let run = match &args.record {
        None => {
            // A method not started before the interruption starts anew.
            let resume = resuming
                && nbv::checkpoint::ScenarioCheckpoint::state_path(&dir.join("checkpoint"))
                    .exists();
            let checkpoint = Checkpointing {
                dir: dir.to_path_buf(),
                resume,
                stop_after: args.stop_after,
            };
            if resume {
                eprintln!("[{}] resuming from {}", m.name(), dir.display());
            }
            match run_scenario_checkpointed(
                &setup.scene,
                setup.world.clone(),
                setup.model.clone(),
                setup.library.clone(),
                opts,
                &checkpoint,
                &mut progress,
            )? {
                CheckpointedRun::Finished(run) => run,
                CheckpointedRun::Stopped { iterations } => {
                    eprintln!(
                        "[{}] stopped after {iterations} iterations, saved in {}",
                        m.name(),
                        dir.join("checkpoint").display()
                    );
                    return Ok(None);
                }
            }
        }
        #[cfg(feature = "record")]
        Some(base) => {
            let path = record_path(base, m, run_args.method == MethodArg::Both);
            let rec = std::cell::RefCell::new(nbv::record::McapRecorder::create(
                &path,
                setup.model.clone(),
            )?);
            let run = nbv::scenario::run_scenario_recorded(
                &setup.scene,
                setup.world.clone(),
                setup.model.clone(),
                setup.library.clone(),
                opts,
                &rec,
                &mut progress,
            )?;
            let counts = rec.into_inner().finish()?;
            let total: usize = counts.values().sum();
            eprintln!(
                "[{}] recorded {total} messages in {}",
                m.name(),
                path.display()
            );
            run
        }
        #[cfg(not(feature = "record"))]
        Some(base) => {
            let _ = (record_path(base, m, false), run_args);
            return Err("--record needs the `record` feature: cargo run --release --features record --example scenario -- ...".into());
        }
    };
    Ok(Some(run))
}

/// Writes a finished run's report, map, meshes and (for a recorded run)
/// pictures into `dir`; returns its POI mesh.
fn write_run(
    args: &Args,
    run: &ScenarioRun,
    scene: &Scene,
    dir: &Path,
    m: Method,
) -> Result<nbv::tsdf::Mesh, Box<dyn std::error::Error>> {
    std::fs::write(
        dir.join("report.json"),
        serde_json::to_string_pretty(&run.report)?,
    )?;
    run.map.save(dir.join("map.tsdf"))?;
    run.map.mesh(None).write_ply(dir.join("mesh.ply"))?;
    run.map.write_octomap(dir.join("map.bt"))?;
    let poi_mesh = run.map.mesh(Some(Crop::Sphere(scene.poi)));
    poi_mesh.write_ply(dir.join("poi_mesh.ply"))?;
    // A saved run wrote its pictures as it went; a recorded one now.
    let pics = if args.record.is_some() {
        write_pictures(run, scene, dir)?.len()
    } else {
        run.report.iterations.len()
    };
    eprintln!("[{}] wrote {} in {}", m.name(), pics + 5, dir.display());
    Ok(poi_mesh)
}

/// Writes `unknown.svg` (Fig. 11) and `fig12.png` (Fig. 12); returns the
/// unknown-voxel curves.
fn write_figures(
    out: &Path,
    scene: &Scene,
    runs: &[(Method, ScenarioRun)],
    poi_meshes: &[nbv::tsdf::Mesh],
) -> Result<Vec<UnknownSeries>, Box<dyn std::error::Error>> {
    let series: Vec<UnknownSeries> = runs
        .iter()
        .map(|(m, r)| UnknownSeries {
            label: m.name().into(),
            values: std::iter::once(r.report.initial_unknown_poi_voxels)
                .chain(r.report.nbvs().map(|x| x.unknown_poi_voxels))
                .collect(),
            target: r
                .report
                .nbvs()
                .map(|x| x.behavior == Behavior::Target)
                .collect(),
        })
        .collect();
    unknown_svg(
        &out.join("unknown.svg"),
        &format!("{}: unknown voxels in the POI sphere", scene.name),
        &series,
    )?;
    // Fig. 12: seen from the start's side of the POI, 30 degrees down.
    let c = scene.poi.center;
    let (dx, dy) = (c.x - scene.start.x, c.y - scene.start.y);
    let h = (dx * dx + dy * dy).sqrt().max(1e-9);
    let down = 30f64.to_radians();
    let forward = [dx / h * down.cos(), dy / h * down.cos(), -down.sin()];
    let meshes: Vec<&nbv::tsdf::Mesh> = poi_meshes.iter().collect();
    fig12_png(
        &out.join("fig12.png"),
        &meshes,
        [c.x, c.y, c.z],
        forward,
        scene.poi.radius,
        320,
    )?;
    Ok(series)
}

/// Writes `summary.json`: per method, the run's facts, its table cells and
/// the paper's.
fn write_summary(
    out: &Path,
    runs: &[(Method, ScenarioRun)],
    series: &[UnknownSeries],
) -> Result<(), Box<dyn std::error::Error>> {
    let summary: Vec<serde_json::Value> = runs
        .iter()
        .map(|(m, r)| {
            let col = [column(*m, r)];
            let rows = table_rows(&col);
            let ours: serde_json::Map<String, serde_json::Value> = rows
                .iter()
                .map(|(name, cells)| (name.clone(), serde_json::Value::from(cells[0].clone())))
                .collect();
            let paper: serde_json::Map<String, serde_json::Value> = rows
                .iter()
                .filter_map(|(name, _)| {
                    let p = paper_row(name)?;
                    Some((
                        name.clone(),
                        serde_json::json!({ "value": p.cell(*m), "source": p.source }),
                    ))
                })
                .collect();
            serde_json::json!({
                "ours": ours,
                "paper": paper,
                "method": m.name(),
                "unknown_curve": series.iter().find(|s| s.label == m.name()).map(|s| s.values.clone()),
                "termination": r.report.termination,
                "contacts": r.report.contacts,
                "nbvs": r.report.nbvs().count(),
                "wall_s": r.report.wall_s,
            })
        })
        .collect();
    std::fs::write(
        out.join("summary.json"),
        serde_json::to_string_pretty(&summary)?,
    )?;
    Ok(())
}

fn main() -> ExitCode {
    match run(Args::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
