//! The main job: Algorithm 1 on the simulated NAO in one of the paper's
//! scenarios, with the proposed method, the standard one, or both.
//!
//! ```text
//! cargo run --release --example scenario -- --scene scenes/scenario1.toml --method both --out out/scenario1 [--seed N]
//! ```
//!
//! Writes, per method, `DIR/<method>/report.json` (the `RunReport`),
//! `mesh.ply` (the fused surface), `poi_mesh.ply` (cropped to the POI
//! sphere) and `nbv_XX.png` (top-down maps per iteration); and
//! `DIR/unknown.svg` (Fig. 11: unknown POI voxels after each NBV, every
//! method run) and `DIR/summary.json`. Prints a Table II-like table.

use clap::{Parser, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use nbv::core::{Behavior, Event, IterationRecord, PlannerObserver, RunReport};
use nbv::scenario::{
    load_robot, load_scene, run_scenario, write_pictures, Method, ScenarioOptions, ScenarioRun,
};
use nbv::tsdf::Crop;
use nbv::viz::{unknown_svg, UnknownSeries};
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
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// TSDF voxel size, metres (Table I: 0.011).
    #[arg(long, default_value_t = 0.011)]
    voxel_size: f64,
    /// Scale of the captured depth frames relative to 640 x 480.
    #[arg(long, default_value_t = 1.0)]
    capture_scale: f64,
    /// Gain image width x height, pixels.
    #[arg(long, default_value = "160x120")]
    gain_size: String,
    /// Most NBV iterations.
    #[arg(long, default_value_t = 12)]
    max_iterations: usize,
    /// No progress bars.
    #[arg(long)]
    quiet: bool,
}

/// A progress bar per NBV.
struct Progress {
    bar: Option<ProgressBar>,
    quiet: bool,
    label: String,
}

impl PlannerObserver for Progress {
    fn on_event(&mut self, event: &Event<'_>) {
        if self.quiet {
            return;
        }
        match event {
            Event::InitialScan {
                frames,
                robot_s,
                wall_s,
            } => {
                eprintln!("[{}] initial scan: {frames} frames, {robot_s:.1} s robot time, {wall_s:.2} s wall", self.label)
            }
            Event::IterationStart { index, behavior } => {
                let bar = ProgressBar::new(5);
                bar.set_style(
                    ProgressStyle::with_template("{prefix} [{bar:20}] {pos}/{len} {msg}")
                        .unwrap_or_else(|_| ProgressStyle::default_bar()),
                );
                bar.set_prefix(format!("[{}] NBV {} ({behavior})", self.label, index + 1));
                self.bar = Some(bar);
            }
            e => {
                if let Some(bar) = &self.bar {
                    match e {
                        Event::Generate2DMap { .. } => {
                            bar.set_message("maps");
                            bar.inc(1)
                        }
                        Event::GenerateViews { count, .. } => {
                            bar.set_message(format!("{count} views"));
                            bar.inc(1)
                        }
                        Event::FilterPoses { kept, .. } => {
                            bar.set_message(format!("{kept} kept"));
                            bar.inc(1)
                        }
                        Event::EvaluatePoses { best_gain, .. } => {
                            bar.set_message(format!("best gain {:.0}", best_gain.unwrap_or(0.0)));
                            bar.inc(1)
                        }
                        Event::CheckCandidate { check, .. } => {
                            bar.set_message(format!("checking gain {:.0}", check.gain))
                        }
                        Event::IterationEnd { record } => {
                            bar.inc(1);
                            bar.finish_with_message(format!(
                                "{:?}, {} unknown POI voxels",
                                record.outcome, record.unknown_poi_voxels
                            ));
                        }
                        _ => {}
                    }
                }
            }
        }
    }
}

fn mean_std(v: &[f64]) -> Option<(f64, f64)> {
    if v.is_empty() {
        return None;
    }
    let m = v.iter().sum::<f64>() / v.len() as f64;
    let s = (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / v.len() as f64).sqrt();
    Some((m, s))
}

fn cell(v: &[f64]) -> String {
    match mean_std(v) {
        Some((m, s)) if m < 0.001 && s < 0.001 => "< 0.001".into(),
        Some((m, s)) => format!("{m:.3} ± {s:.3}"),
        None => "-".into(),
    }
}

fn per_iter(r: &RunReport, f: impl Fn(&IterationRecord) -> Option<f64>) -> Vec<f64> {
    r.iterations.iter().filter_map(f).collect()
}

fn print_table(runs: &[(Method, &ScenarioRun)]) {
    let mut rows: Vec<(String, Vec<String>)> = Vec::new();
    let mut push = |name: &str, f: &dyn Fn(&ScenarioRun) -> String| {
        rows.push((name.to_string(), runs.iter().map(|(_, r)| f(r)).collect()));
    };
    push("InitialScan (robot s)", &|r| {
        format!("{:.1}", r.report.initial_scan_s)
    });
    let t = |b: Behavior| move |x: &IterationRecord| (x.behavior == b).then_some(());
    push("GenPOIViewPoses", &|r| {
        cell(&per_iter(&r.report, |x| {
            t(Behavior::Target)(x).map(|_| x.durations_s.gen_poi_view_poses)
        }))
    });
    push("GenExplorationViewPoses", &|r| {
        cell(&per_iter(&r.report, |x| {
            t(Behavior::Exploration)(x).map(|_| x.durations_s.gen_exploration_view_poses)
        }))
    });
    push("Generate2DMap", &|r| {
        cell(&per_iter(&r.report, |x| {
            Some(x.durations_s.generate_2d_map)
        }))
    });
    push("FilterPoses", &|r| {
        cell(&per_iter(&r.report, |x| Some(x.durations_s.filter_poses)))
    });
    push("EvaluatePoses", &|r| {
        cell(&per_iter(&r.report, |x| Some(x.durations_s.evaluate_poses)))
    });
    push("CheckMovPrimitiveCollisions", &|r| {
        cell(&per_iter(&r.report, |x| {
            (x.collision_checked > 0).then_some(x.durations_s.check_mov_primitive_collisions)
        }))
    });
    push("PlanWalkTo", &|r| {
        cell(&per_iter(&r.report, |x| {
            (x.walk_planned > 0).then_some(x.durations_s.plan_walk_to)
        }))
    });
    push("WalkTo (robot s)", &|r| {
        cell(&per_iter(&r.report, |x| x.execution.map(|e| e.walk_s)))
    });
    push("ExecuteMovPrimitive+Observation (robot s)", &|r| {
        cell(&per_iter(&r.report, |x| {
            x.execution
                .map(|e| e.primitive_s + x.durations_s.observation)
        }))
    });
    push("Movement primitives (TARGET / EXPLOR.)", &|r| {
        format!("{} / {}", r.target_primitives, r.exploration_primitives)
    });
    let counts = |b: Behavior, gen: bool| {
        move |r: &ScenarioRun| {
            cell(&per_iter(&r.report, |x| {
                (x.behavior == b).then_some(if gen {
                    x.generated as f64
                } else {
                    x.evaluated as f64
                })
            }))
        }
    };
    push("Generated views (TARGET)", &counts(Behavior::Target, true));
    push("Evaluated views (TARGET)", &counts(Behavior::Target, false));
    push(
        "Generated views (EXPLOR.)",
        &counts(Behavior::Exploration, true),
    );
    push(
        "Evaluated views (EXPLOR.)",
        &counts(Behavior::Exploration, false),
    );
    push("NBVs (TARGET / EXPLOR.)", &|r| {
        let n = |b| r.report.nbvs().filter(|x| x.behavior == b).count();
        format!("{} / {}", n(Behavior::Target), n(Behavior::Exploration))
    });
    push("Unknown POI voxels (initial -> final)", &|r| {
        let c = r.report.unknown_curve();
        format!("{} -> {}", c[0], c[c.len() - 1])
    });
    push("Contacts", &|r| r.report.contacts.to_string());
    push("Termination", &|r| format!("{:?}", r.report.termination));
    push("Wall time (s)", &|r| format!("{:.1}", r.report.wall_s));

    let w0 = rows.iter().map(|r| r.0.len()).max().unwrap_or(10);
    let wc: Vec<usize> = (0..runs.len())
        .map(|k| {
            rows.iter()
                .map(|r| r.1[k].chars().count())
                .max()
                .unwrap_or(8)
                .max(runs[k].0.name().len())
        })
        .collect();
    print!("{:w0$}", "seconds unless noted");
    for (k, (m, _)) in runs.iter().enumerate() {
        print!(" | {:>w$}", m.name(), w = wc[k]);
    }
    println!();
    println!(
        "{}",
        "-".repeat(w0 + wc.iter().map(|w| w + 3).sum::<usize>())
    );
    for (name, cells) in &rows {
        print!("{name:w0$}");
        for (k, c) in cells.iter().enumerate() {
            print!(" | {c:>w$}", w = wc[k]);
        }
        println!();
    }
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
        let run = run_scenario(
            &scene,
            world.clone(),
            model.clone(),
            library.clone(),
            &opts,
            &mut progress,
        )?;
        let dir = args.out.join(m.name());
        std::fs::create_dir_all(&dir)?;
        std::fs::write(
            dir.join("report.json"),
            serde_json::to_string_pretty(&run.report)?,
        )?;
        run.map.mesh(None).write_ply(dir.join("mesh.ply"))?;
        run.map
            .mesh(Some(Crop::Sphere(scene.poi)))
            .write_ply(dir.join("poi_mesh.ply"))?;
        let pics = write_pictures(&run, &scene, &dir)?;
        eprintln!(
            "[{}] wrote {} in {}",
            m.name(),
            pics.len() + 3,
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
    let summary: Vec<serde_json::Value> = runs
        .iter()
        .map(|(m, r)| {
            serde_json::json!({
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
    let refs: Vec<(Method, &ScenarioRun)> = runs.iter().map(|(m, r)| (*m, r)).collect();
    print_table(&refs);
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
