//! Plugging your own gain into the planner: a per-ray score instead of the
//! paper's delta^2 (eq. 11).
//!
//! ```text
//! cargo run --release --example custom_gain -- [--scene scenes/scenario1.toml] [--out out/custom_gain]
//! ```
//!
//! The score here rewards a ray that stops at an unknown voxel with 1 (a
//! plain count of unknown pixels, no distance weighting), and gives half a
//! point to a ray that ends on an occupied voxel inside the POI sphere (a
//! view that re-observes the target's surface is worth something too).
//! Everything else (TSDF, view generation, FilterPoses, collision check,
//! footsteps, the simulated NAO) is the same as in the `scenario` example.

use nbv::core::{Behavior, RayStop};
use nbv::scenario::{load_robot, load_scene, run_scenario_with, ScenarioOptions};
use nbv::views::{GainConfig, PerRayGain, RaySample};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let mut scene_path = PathBuf::from("scenes/scenario1.toml");
    let mut out = PathBuf::from("out/custom_gain");
    let mut options = ScenarioOptions::default();
    while let Some(a) = args.next() {
        match a.as_str() {
            "--scene" => scene_path = args.next().ok_or("--scene needs a file")?.into(),
            "--out" => out = args.next().ok_or("--out needs a directory")?.into(),
            "--fast" => {
                // A coarse run (as in CI): 2 cm voxels, 320 x 240 frames.
                options.voxel_size = 0.02;
                options.capture_scale = 0.5;
            }
            other => {
                return Err(format!(
                    "unknown argument '{other}' (use --scene FILE --out DIR [--fast])"
                )
                .into())
            }
        }
    }
    let (scene, world) = load_scene(&scene_path)?;
    let (model, library) = load_robot()?;

    // The custom gain: a closure from one cast ray to a score.
    let poi = scene.poi;
    let score = move |s: &RaySample<'_>| -> f64 {
        match s.hit.stop {
            RayStop::Unknown => 1.0,
            RayStop::Occupied
                if s.ctx.behavior == Behavior::Target
                    && poi.contains(&s.ray.at(s.hit.distance)) =>
            {
                0.5
            }
            _ => 0.0,
        }
    };
    let gain = PerRayGain::new(
        GainConfig {
            sensor: scene.sensor.intrinsics,
            ..GainConfig::default()
        },
        score,
    )?;
    // The gain is in full-resolution pixels: ask for at least 2000 of the
    // 307200 pixels of a 640 x 480 frame to end on something worth seeing.
    options.planner.gain_threshold = 2000.0;

    let run = run_scenario_with(&scene, world, model, library, &options, gain, &mut ())?;
    std::fs::create_dir_all(&out)?;
    std::fs::write(
        out.join("report.json"),
        serde_json::to_string_pretty(&run.report)?,
    )?;
    println!(
        "custom gain on '{}': {} iterations, termination {:?}",
        scene.name,
        run.report.iterations.len(),
        run.report.termination
    );
    println!(
        "unknown POI voxels after each iteration: {:?}",
        run.report.unknown_curve()
    );
    Ok(())
}
