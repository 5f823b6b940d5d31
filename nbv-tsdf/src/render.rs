//! Depth rendering of the fused surface (KinFu's ray caster): each pixel's
//! ray is cast with [`StopRule::Occupied`] (skipping blocks without occupied
//! voxels), then the zero crossing of the trilinearly interpolated TSDF just
//! before the first occupied voxel gives the surface's depth.

use crate::volume::{
    voxel_linear, TsdfVolume, BLOCK_MASK, BLOCK_SHIFT, BLOCK_SIDE, HAS_OCCUPIED, NO_BLOCK,
};

/// Side of the range map's pixel tiles.
const RANGE_TILE: usize = 8;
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
        let mut vals = [0f32; 8];
        let m = BLOCK_MASK as i64;
        let in_grid = i >= 0
            && j >= 0
            && k >= 0
            && ((i + 1) as usize) < self.dims[0]
            && ((j + 1) as usize) < self.dims[1]
            && ((k + 1) as usize) < self.dims[2];
        if in_grid && (i & m) < m && (j & m) < m && (k & m) < m {
            // All 8 corners in one block: one lookup.
            let (iu, ju, ku) = (i as usize, j as usize, k as usize);
            let b = self.block_linear(iu >> BLOCK_SHIFT, ju >> BLOCK_SHIFT, ku >> BLOCK_SHIFT);
            let slot = self.index[b];
            if slot == NO_BLOCK {
                return None;
            }
            let block = &self.blocks[slot as usize];
            let l0 = voxel_linear(iu & BLOCK_MASK, ju & BLOCK_MASK, ku & BLOCK_MASK);
            for (c, val) in vals.iter_mut().enumerate() {
                let off = (c & 1)
                    + ((c >> 1) & 1) * BLOCK_SIDE
                    + ((c >> 2) & 1) * BLOCK_SIDE * BLOCK_SIDE;
                let v = block.get(l0 + off);
                if v.weight == 0 {
                    return None;
                }
                *val = v.value();
            }
        } else {
            for (c, val) in vals.iter_mut().enumerate() {
                let (dx, dy, dz) = ((c & 1) as i64, ((c >> 1) & 1) as i64, ((c >> 2) & 1) as i64);
                let v = self.voxel(i + dx, j + dy, k + dz)?;
                if v.weight == 0 {
                    return None;
                }
                *val = v.value();
            }
        }
        let lerp = |a: f32, b: f32, t: f32| a + (b - a) * t;
        let x00 = lerp(vals[0], vals[1], fr[0]);
        let x10 = lerp(vals[2], vals[3], fr[0]);
        let x01 = lerp(vals[4], vals[5], fr[0]);
        let x11 = lerp(vals[6], vals[7], fr[0]);
        let acc = lerp(lerp(x00, x10, fr[1]), lerp(x01, x11, fr[1]), fr[2]);
        Some(acc)
    }

    /// Renders a z-depth image (metres; 0 = no surface) of the fused surface
    /// seen from camera pose `pose` (`W_T_C`, optical frame) with intrinsics
    /// `intr`, up to `intr.max_range`. Parallel over rows; thread-safe.
    ///
    /// Like Open3D's range map, the blocks holding occupied voxels are first
    /// projected onto 8 x 8 pixel tiles; each ray starts at the nearest
    /// z-depth of its tile's blocks, less a voxel, since no occupied voxel
    /// lies before it. The image is the one a march from the camera gives
    /// (tested against [`TsdfVolume::surface_along`]).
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
        let near = self.range_map(pose, intr);
        let tw = w.div_ceil(RANGE_TILE);
        let origin = Point3::from(pose.translation.vector);
        let vs = self.cfg.voxel_size;
        img.data.par_chunks_mut(w).enumerate().for_each(|(v, row)| {
            for (u, out) in row.iter_mut().enumerate() {
                let z0 = near[(v / RANGE_TILE) * tw + u / RANGE_TILE];
                if z0 == f32::INFINITY || z0 as f64 > intr.max_range {
                    continue; // no occupied block projects here
                }
                let dc = intr.pixel_ray(u, v);
                let norm = dc.norm();
                let dir = pose.rotation * (dc / norm);
                let ray = Ray { origin, dir };
                let max = intr.max_range * norm;
                let begin = (z0 as f64 * norm - vs).max(0.0);
                if let Some(t) = self.surface_from(&ray, begin, max) {
                    *out = (t / norm) as f32;
                }
            }
        });
        img
    }

    /// Per 8 x 8 pixel tile, the nearest camera z-depth (metres) of the
    /// bounding spheres of the blocks that hold occupied voxels and project
    /// onto it; 0 where such a block reaches behind the camera's plane,
    /// infinity where none projects.
    fn range_map(&self, pose: &Isometry3<f64>, intr: &CameraIntrinsics) -> Vec<f32> {
        let (w, h) = (intr.width, intr.height);
        let (tw, th) = (w.div_ceil(RANGE_TILE), h.div_ceil(RANGE_TILE));
        let mut near = vec![f32::INFINITY; tw * th];
        let cam = pose.inverse();
        let bsize = self.cfg.voxel_size * BLOCK_SIDE as f64;
        let radius = 3f64.sqrt() * 0.5 * bsize;
        for &b in &self.block_coord {
            let b = b as usize;
            if self.summary[b] & HAS_OCCUPIED == 0 {
                continue;
            }
            let bc = self.block_coords(b);
            let cw = Point3::from(
                self.origin
                    + nbv_core::nalgebra::Vector3::new(
                        (bc[0] as f64 + 0.5) * bsize,
                        (bc[1] as f64 + 0.5) * bsize,
                        (bc[2] as f64 + 0.5) * bsize,
                    ),
            );
            let Some(fp) = crate::footprint::sphere_footprint(&(cam * cw).coords, radius, intr)
            else {
                continue;
            };
            let z = if fp.near { 0.0 } else { fp.zmin as f32 };
            // One pixel of margin.
            let Some([ui0, ui1, vi0, vi1]) = fp.pixels(w, h, 1.0) else {
                continue;
            };
            for ty in vi0 / RANGE_TILE..=vi1 / RANGE_TILE {
                for t in &mut near[ty * tw + ui0 / RANGE_TILE..=ty * tw + ui1 / RANGE_TILE] {
                    *t = t.min(z);
                }
            }
        }
        near
    }

    /// Distance along a unit ray to the first zero crossing of the fused
    /// surface, metres; `None` when it hits nothing within `max_range`.
    pub fn surface_along(&self, ray: &Ray, max_range: f64) -> Option<f64> {
        self.surface_from(ray, 0.0, max_range)
    }

    /// [`TsdfVolume::surface_along`] for a ray known to meet no occupied
    /// voxel before `begin` (metres along it).
    fn surface_from(&self, ray: &Ray, begin: f64, max_range: f64) -> Option<f64> {
        let start = Ray {
            origin: ray.at(begin),
            dir: ray.dir,
        };
        let mut hit = self.cast_ray(&start, max_range - begin, &StopRule::Occupied);
        if hit.stop != RayStop::Occupied {
            return None;
        }
        hit.distance += begin;
        let vs = self.cfg.voxel_size;
        // The crossing lies within about a voxel of the entry into the first
        // occupied voxel: bracket it with samples half a voxel apart,
        // starting just before the entry and walking back while positive
        // samples are missing.
        let mut t_neg = hit.distance + 0.5 * vs;
        let mut f_neg = self.interpolate(&ray.at(t_neg));
        if f_neg.is_some_and(|f| f >= 0.0) {
            // Interpolated value still positive at the voxel's middle: go deeper.
            let t2 = hit.distance + vs;
            match self.interpolate(&ray.at(t2)) {
                Some(f) if f < 0.0 => {
                    t_neg = t2;
                    f_neg = Some(f);
                }
                _ => return Some(hit.distance),
            }
        }
        let Some(mut fb) = f_neg else {
            return Some(hit.distance);
        };
        let mut tb = t_neg;
        for _ in 0..4 {
            let ta = (tb - 0.5 * vs).max(0.0);
            let Some(fa) = self.interpolate(&ray.at(ta)) else {
                break;
            };
            if fa >= 0.0 {
                let s = fa / (fa - fb);
                return Some(ta + (tb - ta) * s as f64);
            }
            if ta == 0.0 {
                break;
            }
            tb = ta;
            fb = fa;
        }
        Some(hit.distance)
    }
}
