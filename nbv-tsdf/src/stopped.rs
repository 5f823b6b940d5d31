//! Where every EXPLORATION ray has stopped (Section III-D, eq. (10)-(11)):
//! per block, whether it holds an empty voxel. A ray under
//! `StopRule::OccupiedOrUnknown` stops at the first voxel that is not
//! empty, so a ball that meets no block with an empty voxel (inside the
//! grid; outside it a ray that started inside has left the map) cannot be
//! reached by a ray that has not stopped: [`nbv_core::VolumeMap::stops_every_ray_within`], which
//! the EXPLORATION gain's admissible upper bound tests along a tile of rays
//! (`nbv_views::RayCastGain`).
//!
//! The per-block flags are computed on first use after the map changed
//! (one pass over the allocated blocks) and kept until the next change, on
//! one thread, like the distance fields (module `distance`).

use crate::volume::{TsdfVolume, BLOCK_SHIFT, BLOCK_VOXELS};
use nbv_core::nalgebra::{Point3, Vector3};

/// Margin added to the ball's radius, voxels: covers the `f32` rounding of
/// the traversal (about 1e-4 voxel in a grid of a few thousand voxels)
/// with room to spare.
const ROUNDING_MARGIN: f64 = 0.05;

impl TsdfVolume {
    /// Per block coordinate, whether the block holds an empty voxel
    /// (observed, `tsdf >= 0`); unallocated blocks are all unknown.
    pub(crate) fn free_blocks(&self) -> &[bool] {
        self.free_blocks.get_or_init(|| {
            let mut free = vec![false; self.summary.len()];
            for (block, &coord) in self.blocks.iter().zip(&self.block_coord) {
                free[coord as usize] =
                    (0..BLOCK_VOXELS).any(|i| block.weight[i] > 0 && block.tsdf[i] >= 0);
            }
            free
        })
    }

    /// [`nbv_core::VolumeMap::stops_every_ray_within`]: the blocks that the
    /// ball's bounding box (radius plus [`ROUNDING_MARGIN`] voxel) meets
    /// inside the grid hold no empty voxel, and the box is inside the grid
    /// unless `origin` is: a ray that starts inside the grid and leaves it
    /// has stopped there (`LeftMap`, the grid is convex), one that starts
    /// outside may yet enter.
    pub(crate) fn stops_every_ray_within_impl(
        &self,
        origin: Point3<f64>,
        center: Point3<f64>,
        radius: f64,
    ) -> bool {
        let inv = 1.0 / self.cfg.voxel_size;
        let r = radius.max(0.0) * inv + ROUNDING_MARGIN;
        let g = (center.coords - self.origin) * inv;
        let go = (origin.coords - self.origin) * inv;
        if !(r.is_finite() && g.iter().all(|v| v.is_finite())) {
            return false;
        }
        // Strictly inside, by more than the traversal's rounding.
        let inside = (0..3)
            .all(|a| go[a] > ROUNDING_MARGIN && go[a] < self.dims[a] as f64 - ROUNDING_MARGIN);
        let mut lo = [0usize; 3];
        let mut hi = [0usize; 3];
        for a in 0..3 {
            let (l, h) = (g[a] - r, g[a] + r);
            if !inside && (l < 0.0 || h >= self.dims[a] as f64) {
                return false;
            }
            if h < 0.0 || l >= self.dims[a] as f64 {
                return true;
            }
            let last = self.dims[a] - 1;
            lo[a] = (l.max(0.0) as usize).min(last) >> BLOCK_SHIFT;
            hi[a] = (h.max(0.0) as usize).min(last) >> BLOCK_SHIFT;
        }
        let free = self.free_blocks();
        for k in lo[2]..=hi[2] {
            for j in lo[1]..=hi[1] {
                for i in lo[0]..=hi[0] {
                    if free[self.block_linear(i, j, k)] {
                        return false;
                    }
                }
            }
        }
        true
    }

    /// [`nbv_core::VolumeMap::first_stopping_ball`]: the provided loop,
    /// skipping the parameters whose ball centre lies in a wholly empty
    /// cube of blocks of the stop field (module `distance`): the centre's
    /// block then holds empty voxels and lies inside the grid, so
    /// [`Self::stops_every_ray_within_impl`] is `false` there. The centre
    /// is computed as that method computes it; the result is the loop's.
    pub(crate) fn first_stopping_ball_impl(
        &self,
        origin: Point3<f64>,
        dir: Vector3<f64>,
        chord: f64,
        step: f64,
        max: f64,
    ) -> Option<f64> {
        let inv = 1.0 / self.cfg.voxel_size;
        let field = self.stop_distance();
        let dims = [
            self.dims[0] as i32,
            self.dims[1] as i32,
            self.dims[2] as i32,
        ];
        // The last wholly empty cube seen, voxels `lo..hi`.
        let mut cube = ([0.0f64; 3], [0.0f64; 3]);
        let mut t = step;
        while t < max {
            let center = origin + dir * t;
            let g = (center.coords - self.origin) * inv;
            let within =
                |lo: &[f64; 3], hi: &[f64; 3]| (0..3).all(|a| g[a] >= lo[a] && g[a] < hi[a]);
            if within(&cube.0, &cube.1) {
                t += step;
                continue;
            }
            let in_grid = (0..3).all(|a| g[a] >= 0.0 && g[a] < self.dims[a] as f64);
            if in_grid {
                let b = [0, 1, 2].map(|a| (g[a] as usize >> BLOCK_SHIFT) as i32);
                let k = field[self.block_linear(b[0] as usize, b[1] as usize, b[2] as usize)];
                if k >= 1 {
                    let (lo, hi) = crate::distance::empty_cube(b, k, dims);
                    cube = (lo.map(f64::from), hi.map(f64::from));
                    t += step;
                    continue;
                }
            }
            if self.stops_every_ray_within_impl(origin, center, t * chord) {
                return Some(t);
            }
            t += step;
        }
        None
    }
}
