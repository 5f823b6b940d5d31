//! Times the depth rendering of a scene frame (default: scenario1 from the
//! start pose, camera 0.5 m up, looking at the POI).
//!
//! `cargo run --release -p nbv-sim --example render_timing [-- SCENE [WIDTH HEIGHT]]`

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use nbv_sim::{DepthNoise, Scene, World};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .cloned()
        .unwrap_or_else(|| concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/scenario1.toml").into());
    let scene = Scene::from_file(&path)?;
    let mut intr = scene.sensor.intrinsics;
    if let (Some(w), Some(h)) = (args.get(2), args.get(3)) {
        intr = intr.scaled(w.parse()?, h.parse()?);
    }
    let world = World::new(&scene)?;
    let eye = Point3::new(scene.start.x, scene.start.y, 0.5);
    let z = (scene.poi.center - eye).normalize();
    let x = z.cross(&Vector3::z()).normalize();
    let y = z.cross(&x);
    let rot = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    let pose = Isometry3::from_parts(
        Translation3::from(eye.coords),
        UnitQuaternion::from_rotation_matrix(&rot),
    );
    let noise = Some(DepthNoise {
        coeff: scene.sensor.noise_coeff,
        seed: scene.sensor.seed,
    });
    let (mut img, mut mask) = world.render_depth(&pose, &intr, &[], noise)?;
    let n = 20;
    let t = Instant::now();
    for _ in 0..n {
        world.render_depth_into(&pose, &intr, &[], noise, &mut img, &mut mask)?;
    }
    let par = t.elapsed().as_secs_f64() / n as f64;
    let t = Instant::now();
    for _ in 0..5 {
        let _ = world.render_depth_serial(&pose, &intr, &[], noise)?;
    }
    let ser = t.elapsed().as_secs_f64() / 5.0;
    let valid = img.data.iter().filter(|&&d| d > 0.0).count();
    println!(
        "{}: {}x{} frame, {} valid pixels: {:.1} ms parallel ({} threads), {:.1} ms serial",
        scene.name,
        intr.width,
        intr.height,
        valid,
        par * 1e3,
        rayon::current_num_threads(),
        ser * 1e3
    );
    Ok(())
}
