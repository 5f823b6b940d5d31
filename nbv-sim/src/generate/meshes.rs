//! Meshes of the generated objects (the POI vase, the screens), built from
//! closed boxes and surfaces of revolution, outward-facing triangles.

use nalgebra::Point3;
use std::f64::consts::PI;

/// A closed box as a triangle mesh (8 vertices, 12 outward triangles),
/// appended to `v` / `t`.
pub(super) fn mesh_box(
    v: &mut Vec<Point3<f64>>,
    t: &mut Vec<[u32; 3]>,
    min: [f64; 3],
    max: [f64; 3],
) {
    let b = v.len() as u32;
    for k in 0..8 {
        v.push(Point3::new(
            if k & 1 == 0 { min[0] } else { max[0] },
            if k & 2 == 0 { min[1] } else { max[1] },
            if k & 4 == 0 { min[2] } else { max[2] },
        ));
    }
    // Faces as quads (counter-clockwise seen from outside).
    for q in [
        [0, 2, 3, 1], // z min
        [4, 5, 7, 6], // z max
        [0, 1, 5, 4], // y min
        [2, 6, 7, 3], // y max
        [0, 4, 6, 2], // x min
        [1, 3, 7, 5], // x max
    ] {
        t.push([b + q[0], b + q[1], b + q[2]]);
        t.push([b + q[0], b + q[2], b + q[3]]);
    }
}

/// A screen: a 2 cm board from `z0` to `z1`, `width` wide along x, on two
/// 3 cm legs inset 5 cm from its ends (three closed boxes, one mesh).
pub(super) fn screen_mesh(width: f64, z0: f64, z1: f64) -> (Vec<Point3<f64>>, Vec<[u32; 3]>) {
    let (mut v, mut t) = (Vec::new(), Vec::new());
    let hw = width / 2.0;
    mesh_box(&mut v, &mut t, [-hw, -0.01, z0], [hw, 0.01, z1]);
    for x in [-hw + 0.05, hw - 0.08] {
        mesh_box(
            &mut v,
            &mut t,
            [x, -0.015, 0.0],
            [x + 0.03, 0.015, z0 + 0.005],
        );
    }
    (v, t)
}

/// A closed vase: a surface of revolution about z (12 sectors) through the
/// profile `(radius, z)` from the base (z = 0) up, capped at both ends.
pub(super) fn vase_mesh(radius: f64, height: f64) -> (Vec<Point3<f64>>, Vec<[u32; 3]>) {
    const SECTORS: u32 = 12;
    let profile = [
        (0.7 * radius, 0.0),
        (radius, 0.35 * height),
        (0.8 * radius, 0.7 * height),
        (0.5 * radius, height),
    ];
    let mut v = Vec::new();
    let mut t = Vec::new();
    for &(r, z) in &profile {
        for s in 0..SECTORS {
            let a = 2.0 * PI * f64::from(s) / f64::from(SECTORS);
            v.push(Point3::new(r * a.cos(), r * a.sin(), z));
        }
    }
    let rings = profile.len() as u32;
    for ring in 0..rings - 1 {
        for s in 0..SECTORS {
            let a = ring * SECTORS + s;
            let b = ring * SECTORS + (s + 1) % SECTORS;
            let c = a + SECTORS;
            let d = b + SECTORS;
            t.push([a, b, d]);
            t.push([a, d, c]);
        }
    }
    let bottom = v.len() as u32;
    v.push(Point3::new(0.0, 0.0, 0.0));
    let top = v.len() as u32;
    v.push(Point3::new(0.0, 0.0, height));
    for s in 0..SECTORS {
        let n = (s + 1) % SECTORS;
        t.push([bottom, n, s]);
        let o = (rings - 1) * SECTORS;
        t.push([top, o + s, o + n]);
    }
    (v, t)
}
