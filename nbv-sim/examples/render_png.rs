//! Renders one depth image of a scene to a grey-scale PNG (near = bright,
//! no return = black), from a camera at a given position looking at the POI.
//!
//! `cargo run --release -p nbv-sim --example render_png -- SCENE OUT.png [X Y Z]`
//! (default camera: 0.5 m above the start pose).

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use nbv_sim::{Scene, World};
use std::io::BufWriter;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let (Some(path), Some(out)) = (args.get(1), args.get(2)) else {
        return Err("usage: render_png SCENE OUT.png [X Y Z]".into());
    };
    let scene = Scene::from_file(path)?;
    let world = World::new(&scene)?;
    let eye = if args.len() >= 6 {
        Point3::new(args[3].parse()?, args[4].parse()?, args[5].parse()?)
    } else {
        Point3::new(scene.start.x, scene.start.y, 0.5)
    };
    let z = (scene.poi.center - eye).normalize();
    let x = z.cross(&Vector3::z()).normalize();
    let y = z.cross(&x);
    let rot = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    let pose = Isometry3::from_parts(
        Translation3::from(eye.coords),
        UnitQuaternion::from_rotation_matrix(&rot),
    );
    let intr = scene.sensor.intrinsics;
    let (img, _) = world.render_depth(&pose, &intr, &[], None)?;
    let (lo, hi) = (intr.min_range as f32, intr.max_range as f32);
    let bytes: Vec<u8> = img
        .data
        .iter()
        .map(|&d| {
            if d > 0.0 {
                (255.0 - 215.0 * (d - lo) / (hi - lo)).clamp(40.0, 255.0) as u8
            } else {
                0
            }
        })
        .collect();
    let file = std::fs::File::create(out)?;
    let mut enc = png::Encoder::new(BufWriter::new(file), img.width as u32, img.height as u32);
    enc.set_color(png::ColorType::Grayscale);
    enc.set_depth(png::BitDepth::Eight);
    enc.write_header()?.write_image_data(&bytes)?;
    println!("wrote {out} ({}x{}) from {eye:?}", img.width, img.height);
    Ok(())
}
