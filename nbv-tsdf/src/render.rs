//! Depth rendering of the fused surface (KinFu's ray caster): each pixel's
//! ray is cast with [`StopRule::Occupied`] (skipping blocks without occupied
//! voxels), then the zero crossing of the trilinearly interpolated TSDF just
//! before the first occupied voxel gives the surface's depth.

use crate::volume::TsdfVolume;
use nbv_core::nalgebra::{Isometry3, Point3};
use nbv_core::{CameraIntrinsics, DepthImage, Ray, RayStop, StopRule};
use rayon::prelude::*;

impl TsdfVolume {
    /// Trilinearly interpolated TSDF value (fraction of the truncation, in
    /// `[-1, 1]`) at a world point; `None` when one of the 8 surrounding
    /// voxel centres is unknown or outside the grid.
    pub fn interpolate(&self, p: &Point3<f64>) -> Option<f32> {
        let vs = self.cfg.voxel_size;
        let g = (p.coords - self.origin) / vs;
        let base = [
            (g.x - 0.5).floor(),
            (g.y - 0.5).floor(),
            (g.z - 0.5).floor(),
        ];
        if !base.iter().all(|b| b.is_finite()) {
            return None;
        }
        let fr = [
            (g.x - 0.5 - base[0]) as f32,
            (g.y - 0.5 - base[1]) as f32,
            (g.z - 0.5 - base[2]) as f32,
        ];
        let (i, j, k) = (base[0] as i64, base[1] as i64, base[2] as i64);
        let mut acc = 0.0f32;
        for c in 0..8 {
            let (dx, dy, dz) = (c & 1, (c >> 1) & 1, (c >> 2) & 1);
            let v = self.voxel(i + dx, j + dy, k + dz)?;
            if v.weight == 0 {
                return None;
            }
            let w = (if dx == 1 { fr[0] } else { 1.0 - fr[0] })
                * (if dy == 1 { fr[1] } else { 1.0 - fr[1] })
                * (if dz == 1 { fr[2] } else { 1.0 - fr[2] });
            acc += w * v.value();
        }
        Some(acc)
    }

    /// Renders a z-depth image (metres; 0 = no surface) of the fused surface
    /// seen from camera pose `pose` (`W_T_C`, optical frame) with intrinsics
    /// `intr`, up to `intr.max_range`. Parallel over rows; thread-safe.
    pub fn render_depth(&self, pose: &Isometry3<f64>, intr: &CameraIntrinsics) -> DepthImage {
        let (w, h) = (intr.width, intr.height);
        let mut img = DepthImage {
            width: w,
            height: h,
            data: vec![0.0; w * h],
        };
        if w == 0 || h == 0 || !nbv_core::geom::isometry_is_finite(pose) {
            return img;
        }
        let origin = Point3::from(pose.translation.vector);
        img.data.par_chunks_mut(w).enumerate().for_each(|(v, row)| {
            for (u, out) in row.iter_mut().enumerate() {
                let dc = intr.pixel_ray(u, v);
                let norm = dc.norm();
                let dir = pose.rotation * (dc / norm);
                let ray = Ray { origin, dir };
                let max = intr.max_range * norm;
                if let Some(t) = self.surface_along(&ray, max) {
                    *out = (t / norm) as f32;
                }
            }
        });
        img
    }

    /// Distance along a unit ray to the first zero crossing of the fused
    /// surface, metres; `None` when it hits nothing within `max_range`.
    pub fn surface_along(&self, ray: &Ray, max_range: f64) -> Option<f64> {
        let hit = self.cast_ray(ray, max_range, &StopRule::Occupied);
        if hit.stop != RayStop::Occupied {
            return None;
        }
        let vs = self.cfg.voxel_size;
        let step = 0.5 * vs;
        let mut t = (hit.distance - 2.0 * vs).max(0.0);
        let end = hit.distance + 1.5 * vs;
        let mut prev: Option<(f64, f32)> = None;
        while t <= end {
            if let Some(f) = self.interpolate(&ray.at(t)) {
                if let Some((tp, fp)) = prev {
                    if fp >= 0.0 && f < 0.0 {
                        let s = fp / (fp - f);
                        return Some(tp + (t - tp) * s as f64);
                    }
                }
                prev = Some((t, f));
            } else {
                prev = None;
            }
            t += step;
        }
        Some(hit.distance)
    }
}
