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

#[path = "common/progress.rs"]
mod progress;

use clap::{Parser, ValueEnum};
use nbv::core::Behavior;
use nbv::mesh_render::fig12_png;
use nbv::report_table::{column, paper_row, render_table_beside_paper, table_rows, TableColumn};
use nbv::scenario::{
    load_robot, load_scene, run_scenario, write_pictures, Method, ScenarioOptions,
};
use nbv::tsdf::Crop;
use nbv::viz::{unknown_svg, UnknownSeries};
use progress::Progress;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Clone, Copy, Debug, ValueEnum)]
enum MethodArg {
    Proposed,
    Standard,
    Both,
}

/// Runs the paper's NBV experiment on the simulated NAO.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Args {
    /// Scene file (TOML, see nbv-sim's README).
    #[arg(long)]
    scene: PathBuf,
    /// Which method to run.
    #[arg(long, value_enum, default_value = "both")]
    method: MethodArg,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// Seed of every random draw; the same seed gives the same run.
    #[arg(long, default_value_t = 1, allow_negative_numbers = true)]
    seed: u64,
    /// TSDF voxel size, metres (Table I: 0.011).
    #[arg(long, default_value_t = 0.011, allow_negative_numbers = true)]
    voxel_size: f64,
    /// Scale of the captured depth frames relative to 640 x 480.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    capture_scale: f64,
    /// Gain image width x height, pixels.
    #[arg(long, default_value = "160x120")]
    gain_size: String,
    /// Most NBV iterations (the core default, `PlannerConfig::max_iterations`).
    #[arg(long, default_value_t = 30)]
    max_iterations: usize,
    /// No progress bars.
    #[arg(long)]
    quiet: bool,
    /// Record the run in MCAP (Foxglove schemas) to this file; with
    /// `--method both`, one file per method (`FILE` with `_proposed` /
    /// `_standard` before the extension). Needs `--features record`.
    #[arg(long)]
    record: Option<PathBuf>,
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

fn run(args: Args) -> Result<(), Box<dyn std::error::Error>> {
    let (w, h) = args
        .gain_size
        .split_once('x')
        .and_then(|(a, b)| Some((a.parse::<usize>().ok()?, b.parse::<usize>().ok()?)))
        .ok_or_else(|| {
            format!(
                "--gain-size must look like 160x120, got '{}'",
                args.gain_size
            )
        })?;
    let (scene, world) = load_scene(&args.scene)?;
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
    let methods: Vec<Method> = match args.method {
        MethodArg::Proposed => vec![Method::Proposed],
        MethodArg::Standard => vec![Method::Standard],
        MethodArg::Both => vec![Method::Proposed, Method::Standard],
    };
    std::fs::create_dir_all(&args.out)?;
    let mut runs = Vec::new();
    let mut poi_meshes = Vec::new();
    for m in methods {
        let mut opts = ScenarioOptions {
            method: m,
            seed: args.seed,
            voxel_size: args.voxel_size,
            capture_scale: args.capture_scale,
            gain_size: (w, h),
            ..ScenarioOptions::default()
        };
        opts.planner.max_iterations = args.max_iterations;
        let mut progress = Progress {
            bar: None,
            quiet: args.quiet,
            label: m.name().into(),
        };
        let run = match &args.record {
            None => run_scenario(
                &scene,
                world.clone(),
                model.clone(),
                library.clone(),
                &opts,
                &mut progress,
            )?,
            #[cfg(feature = "record")]
            Some(base) => {
                let path = record_path(base, m, matches!(args.method, MethodArg::Both));
                let rec = std::cell::RefCell::new(nbv::record::McapRecorder::create(
                    &path,
                    model.clone(),
                )?);
                let run = nbv::scenario::run_scenario_recorded(
                    &scene,
                    world.clone(),
                    model.clone(),
                    library.clone(),
                    &opts,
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
                let _ = record_path(base, m, false);
                return Err("--record needs the `record` feature: cargo run --release --features record --example scenario -- ...".into());
            }
        };
        let dir = args.out.join(m.name());
        std::fs::create_dir_all(&dir)?;
        std::fs::write(
            dir.join("report.json"),
            serde_json::to_string_pretty(&run.report)?,
        )?;
        run.map.save(dir.join("map.tsdf"))?;
        run.map.mesh(None).write_ply(dir.join("mesh.ply"))?;
        run.map.write_octomap(dir.join("map.bt"))?;
        let poi_mesh = run.map.mesh(Some(Crop::Sphere(scene.poi)));
        poi_mesh.write_ply(dir.join("poi_mesh.ply"))?;
        poi_meshes.push(poi_mesh);
        let pics = write_pictures(&run, &scene, &dir)?;
        eprintln!(
            "[{}] wrote {} in {}",
            m.name(),
            pics.len() + 5,
            dir.display()
        );
        runs.push((m, run));
    }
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
        &args.out.join("unknown.svg"),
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
        &args.out.join("fig12.png"),
        &meshes,
        [c.x, c.y, c.z],
        forward,
        scene.poi.radius,
        320,
    )?;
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
        args.out.join("summary.json"),
        serde_json::to_string_pretty(&summary)?,
    )?;
    let columns: Vec<(Method, TableColumn<'_>)> =
        runs.iter().map(|(m, r)| (*m, column(*m, r))).collect();
    print!("{}", render_table_beside_paper(&columns));
    println!("paper: Table II (Scenario 1, real NAO; robot times in seconds), NBV counts and termination from Section IV-B's text");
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
