//! Analytic scenes and a pinhole renderer for the tests.
#![allow(dead_code)]

use nbv_core::nalgebra::{Isometry3, Matrix3, Point3, Rotation3, UnitQuaternion, Vector3};
use nbv_core::{CameraIntrinsics, DepthFrame, DepthImage};

/// An analytic shape.
#[derive(Debug, Clone, Copy)]
pub enum Shape {
    /// Plane through `p` with unit normal `n` (the free side is where n points).
    Plane { p: Point3<f64>, n: Vector3<f64> },
    /// Sphere.
    Sphere { c: Point3<f64>, r: f64 },
    /// Axis-aligned box.
    Box { min: Point3<f64>, max: Point3<f64> },
}

impl Shape {
    /// First positive ray parameter of the hit, unit direction.
    pub fn intersect(&self, o: &Point3<f64>, d: &Vector3<f64>) -> Option<f64> {
        match *self {
            Shape::Plane { p, n } => {
                let den = d.dot(&n);
                if den.abs() < 1e-12 {
                    return None;
                }
                let t = (p - o).dot(&n) / den;
                (t > 0.0).then_some(t)
            }
            Shape::Sphere { c, r } => {
                let oc = o - c;
                let b = oc.dot(d);
                let cc = oc.norm_squared() - r * r;
                let disc = b * b - cc;
                if disc < 0.0 {
                    return None;
                }
                let s = disc.sqrt();
                let t0 = -b - s;
                let t1 = -b + s;
                if t0 > 0.0 {
                    Some(t0)
                } else if t1 > 0.0 {
                    Some(t1)
                } else {
                    None
                }
            }
            Shape::Box { min, max } => {
                let mut t0 = f64::NEG_INFINITY;
                let mut t1 = f64::INFINITY;
                for a in 0..3 {
                    if d[a].abs() < 1e-15 {
                        if o[a] < min[a] || o[a] > max[a] {
                            return None;
                        }
                        continue;
                    }
                    let mut ta = (min[a] - o[a]) / d[a];
                    let mut tb = (max[a] - o[a]) / d[a];
                    if ta > tb {
                        std::mem::swap(&mut ta, &mut tb);
                    }
                    t0 = t0.max(ta);
                    t1 = t1.min(tb);
                }
                if t0 > t1 || t1 <= 0.0 {
                    None
                } else if t0 > 0.0 {
                    Some(t0)
                } else {
                    Some(t1)
                }
            }
        }
    }

    /// Unsigned distance from a point to the surface.
    pub fn distance(&self, q: &Point3<f64>) -> f64 {
        match *self {
            Shape::Plane { p, n } => (q - p).dot(&n).abs(),
            Shape::Sphere { c, r } => ((q - c).norm() - r).abs(),
            Shape::Box { min, max } => {
                let mut out = Vector3::zeros();
                let mut inside = f64::INFINITY;
                for a in 0..3 {
                    out[a] = (min[a] - q[a]).max(0.0).max(q[a] - max[a]);
                    inside = inside.min((q[a] - min[a]).min(max[a] - q[a]));
                }
                if out.norm() > 0.0 {
                    out.norm()
                } else {
                    inside
                }
            }
        }
    }
}

/// Camera pose (optical frame: z forward, x right, y down) at `eye` looking at `target`, world z up.
pub fn look_at(eye: Point3<f64>, target: Point3<f64>) -> Isometry3<f64> {
    let z = (target - eye).normalize();
    let up = if z.cross(&Vector3::z()).norm() < 1e-6 {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let x = z.cross(&up).normalize();
    let y = z.cross(&x);
    let m = Matrix3::from_columns(&[x, y, z]);
    let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m));
    Isometry3::from_parts(eye.coords.into(), rot)
}

/// Renders the z-depth of the nearest shape for every pixel (0 = miss).
pub fn render(shapes: &[Shape], pose: &Isometry3<f64>, k: &CameraIntrinsics) -> DepthImage {
    let mut img = DepthImage::zeros(k.width, k.height);
    let o = Point3::from(pose.translation.vector);
    for v in 0..k.height {
        for u in 0..k.width {
            let dc = k.pixel_ray(u, v);
            let n = dc.norm();
            let d = pose.rotation * (dc / n);
            let t = shapes
                .iter()
                .filter_map(|s| s.intersect(&o, &d))
                .fold(f64::INFINITY, f64::min);
            if t.is_finite() {
                let z = t / n;
                if z <= k.max_range && z >= k.min_range {
                    img.data[v * k.width + u] = z as f32;
                }
            }
        }
    }
    img
}

/// A frame of the scene.
pub fn frame(shapes: &[Shape], pose: Isometry3<f64>, k: &CameraIntrinsics) -> DepthFrame {
    DepthFrame {
        image: render(shapes, &pose, k),
        intrinsics: *k,
        pose,
        stamp: 0.0,
    }
}

/// Small intrinsics (the Xtion's field of view).
pub fn intr(w: usize, h: usize) -> CameraIntrinsics {
    let mut k = CameraIntrinsics::xtion().scaled(w, h);
    k.min_range = 0.2;
    k.max_range = 5.0;
    k
}
