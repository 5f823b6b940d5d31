//! `nbv-bench`: runs a suite of scenes x methods x seeds and writes
//! results.json, results.csv, summary.md and SVG plots.
//!
//! ```text
//! cargo run --release -p nbv-bench -- --suite generated --scenes 40 \
//!     --methods proposed,standard,random,oracle --out out/bench
//! ```

use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};
use nbv_bench::{run_suite, write_outputs, BenchError, BenchOptions, Method, Suite};
use std::path::PathBuf;
use std::process::ExitCode;

/// Reproducible NBV benchmark against ground truth.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Args {
    /// `paper` (scenes/scenario1.toml and scenario2.toml under the current directory, the repository root), `generated`, or a folder of scene files.
    #[arg(long, default_value = "generated")]
    suite: String,
    /// Number of generated scenes (suite `generated`).
    #[arg(long, default_value_t = 40)]
    scenes: usize,
    /// First generator seed (suite `generated`).
    #[arg(long, default_value_t = 0)]
    first_scene: u64,
    /// Comma-separated methods: proposed, standard, random, oracle.
    #[arg(long, default_value = "proposed,standard,random,oracle")]
    methods: String,
    /// Seeds per scene and method (seeds 1..=N).
    #[arg(long, default_value_t = 1)]
    seeds: usize,
    /// Output folder.
    #[arg(long, default_value = "out/bench")]
    out: PathBuf,
    /// TSDF voxel size, metres.
    #[arg(long, default_value_t = 0.02)]
    voxel_size: f64,
    /// Scale of the captured frames relative to 640 x 480.
    #[arg(long, default_value_t = 0.5)]
    capture_scale: f64,
    /// Gain image, WIDTHxHEIGHT pixels.
    #[arg(long, default_value = "80x60")]
    gain_size: String,
    /// Most NBV iterations (default: the core's).
    #[arg(long)]
    max_iterations: Option<usize>,
    /// Run the scenes one after the other.
    #[arg(long)]
    serial: bool,
    /// No progress bar: one line per finished run on stderr instead.
    #[arg(long)]
    quiet: bool,
}

fn run(a: Args) -> Result<(), BenchError> {
    let methods = Method::parse_list(&a.methods)?;
    let gain_size = a
        .gain_size
        .split_once('x')
        .and_then(|(w, h)| Some((w.parse::<usize>().ok()?, h.parse::<usize>().ok()?)))
        .ok_or_else(|| {
            BenchError::Option(format!(
                "--gain-size must look like 80x60, got '{}'",
                a.gain_size
            ))
        })?;
    let suite = match a.suite.as_str() {
        // The repository's scenes, from the directory the command runs in
        // (the repository root), not from where the binary was built.
        "paper" => Suite::Paper(PathBuf::from(".")),
        "generated" => Suite::Generated {
            count: a.scenes,
            first: a.first_scene,
        },
        dir => Suite::Dir(PathBuf::from(dir)),
    };
    let defaults = BenchOptions::default();
    let options = BenchOptions {
        methods,
        seeds: a.seeds,
        voxel_size: a.voxel_size,
        capture_scale: a.capture_scale,
        gain_size,
        max_iterations: a.max_iterations.unwrap_or(defaults.max_iterations),
        parallel: !a.serial,
        ..defaults
    };
    let total = match &suite {
        Suite::Generated { count, .. } => *count,
        Suite::Paper(_) => 2,
        Suite::Dir(_) => 0,
    } * options.methods.len()
        * options.seeds;
    let bar = if a.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(total as u64)
    };
    bar.set_style(
        ProgressStyle::with_template(
            "[{elapsed_precise}] {bar:30} {pos}/{len} runs (eta {eta}) {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let t = std::time::Instant::now();
    let quiet = a.quiet;
    let res = run_suite(&suite, &a.out.join("scenes"), &options, &|r| {
        bar.inc(1);
        if quiet {
            eprintln!(
                "{} {}: {} ({} iterations, {} NBVs, coverage {:.3}, {:.1} s wall){}",
                r.scene,
                r.method.name(),
                r.termination,
                r.iterations.len(),
                r.iterations.iter().filter(|i| i.executed).count(),
                r.final_coverage,
                r.wall_s,
                r.error
                    .as_deref()
                    .map(|e| format!(" error: {e}"))
                    .unwrap_or_default()
            );
        }
        bar.set_message(format!(
            "{} {}: {}",
            r.scene,
            r.method.name(),
            r.error.as_deref().map_or_else(
                || format!("coverage {:.2}", r.final_coverage),
                |e| format!("failed: {e}")
            )
        ));
    })?;
    bar.finish_and_clear();
    let files = write_outputs(&res, &a.out)?;
    print!("{}", nbv_bench::summary_markdown(&res));
    eprintln!(
        "{} runs in {:.1} s; wrote {} files in {}",
        res.runs.len(),
        t.elapsed().as_secs_f64(),
        files.len(),
        a.out.display()
    );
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
