//! Visibility map of a scene's POI objects: for feet positions on a grid
//! (those clear of every object by `clearance`), the fraction of sample
//! points on the named objects' surfaces that a camera 0.5 m up sees, when
//! standing and when leaning `lean` metres sideways (the best side).
//! A design aid for the scenario files.
//!
//! `cargo run --release -p nbv-sim --example scene_check -- SCENE OBJECT[,OBJECT..] [clearance] [lean]`

use nalgebra::{Point3, Vector3};
use nbv_sim::{Geometry, HitTarget, Scene, World};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .ok_or("usage: scene_check SCENE OBJECTS [clearance] [lean]")?;
    let names: Vec<&str> = args
        .get(2)
        .map(|s| s.split(',').collect())
        .unwrap_or_default();
    let clearance: f64 = args.get(3).map(|s| s.parse()).transpose()?.unwrap_or(0.2);
    let lean: f64 = args.get(4).map(|s| s.parse()).transpose()?.unwrap_or(0.12);
    let scene = Scene::from_file(path)?;
    let world = World::new(&scene)?;
    // Sample points on the target objects (surface points from rays shot at
    // them from many directions: a point is a first hit on the object).
    let mut targets = Vec::new();
    let mut idx = Vec::new();
    for (i, o) in scene.objects.iter().enumerate() {
        if names.contains(&o.name.as_str()) {
            idx.push(i);
            let c = Point3::from(o.pose.translation.vector);
            let r = match &o.geometry {
                Geometry::Box { size } => size.norm(),
                Geometry::Cylinder { radius, height } | Geometry::Cone { radius, height } => {
                    radius + height
                }
                Geometry::Sphere { radius } => 2.0 * radius,
                Geometry::Mesh(_) => 1.0,
            };
            for k in 0..400 {
                // Fibonacci sphere directions, upper hemisphere mostly.
                let z = 1.0 - (k as f64 + 0.5) / 400.0 * 1.2;
                let phi = k as f64 * 2.399963;
                let d = Vector3::new(
                    (1.0 - z * z).max(0.0).sqrt() * phi.cos(),
                    (1.0 - z * z).max(0.0).sqrt() * phi.sin(),
                    z,
                );
                let o2 = c + d * (r + 0.5);
                if let Some(h) = world.cast_ray(o2, -d, 2.0 * r + 1.0, &[]) {
                    if h.target == HitTarget::Object(i) {
                        targets.push((i, o2 - d * h.toi));
                    }
                }
            }
        }
    }
    println!("{} target sample points on {:?}", targets.len(), names);
    let visible = |eye: Point3<f64>| -> f64 {
        let mut n = 0;
        for (i, p) in &targets {
            let d = p - eye;
            let dist = d.norm();
            if let Some(h) = world.cast_ray(eye, d / dist, dist + 0.01, &[]) {
                if h.target == HitTarget::Object(*i) && (h.toi - dist).abs() < 1e-3 {
                    n += 1;
                }
            }
        }
        n as f64 / targets.len().max(1) as f64
    };
    let v = &scene.volume;
    let step = 0.1;
    let foot = parry3d_f64::shape::SharedShape::cylinder(0.25, clearance);
    let rot =
        nalgebra::UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
    println!("rows: y from top; cells: standing% / leaning% (x = blocked, . = < 1%)");
    let mut head = String::from("      ");
    let mut x = v.min.x + step / 2.0;
    while x < v.max.x {
        head.push_str(&format!("{x:<5.2}"));
        x += step;
    }
    println!("{head}");
    let mut y = v.max.y - step / 2.0;
    while y > v.min.y {
        let mut line = format!("{y:5.2} ");
        let mut x = v.min.x + step / 2.0;
        while x < v.max.x {
            let pose =
                nalgebra::Isometry3::from_parts(nalgebra::Translation3::new(x, y, 0.26), rot);
            let blocked = world.first_contact(&[(pose, foot.clone())]).is_some();
            let to_poi = Vector3::new(scene.poi.center.x - x, scene.poi.center.y - y, 0.0);
            let dist = to_poi.norm();
            if blocked {
                line.push_str("  x  ");
            } else if !(0.5..=2.0).contains(&dist) {
                line.push_str("     ");
            } else {
                let f = to_poi / dist;
                let side = Vector3::new(-f.y, f.x, 0.0);
                let eye = Point3::new(x, y, 0.5) + f * 0.05;
                let s = visible(eye);
                let l = visible(eye + side * lean).max(visible(eye - side * lean));
                if s < 0.01 && l < 0.01 {
                    line.push_str("  .  ");
                } else {
                    line.push_str(&format!(
                        "{:2.0}/{:<2.0} ",
                        (s * 99.0).min(99.0),
                        (l * 99.0).min(99.0)
                    ));
                }
            }
            x += step;
        }
        println!("{line}");
        y -= step;
    }
    let _ = idx;
    Ok(())
}
