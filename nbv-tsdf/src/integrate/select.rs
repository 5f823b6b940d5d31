//! Which blocks a frame updates: two selections over one kernel.
//!
//! - **Full carving** ([`TsdfVolume::select_carve`]): every block of the
//!   frustum's box whose bounding sphere projects onto depth tiles it can
//!   be carved by (it starts before the deepest depth of its tiles plus the
//!   truncation), each flagged when it lies wholly in carved free space.
//! - **Band** ([`TsdfVolume::select_band`], Open3D's near-surface
//!   integration): the blocks that some pixel's truncation band overlaps.
//!
//! Both leave `touched` (ascending block indices) and `touched_free` (one
//! flag per entry) in the scratch.

use super::band::BandMarker;
use super::{View, TILE};
use crate::scratch::IntegrateScratch;
use crate::volume::{TsdfVolume, BLOCK_SIDE};
use nbv_core::nalgebra::Vector3;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU8, Ordering};

impl TsdfVolume {
    /// Full carving's selection (see the module docs), parallel over z
    /// slabs of `brange`, in ascending order.
    pub(super) fn select_carve(
        &self,
        view: &View<'_>,
        brange: [(usize, usize); 3],
        scratch: &mut IntegrateScratch,
    ) {
        let intr = &view.frame.intrinsics;
        let (w, h) = (intr.width, intr.height);
        let tw = w.div_ceil(TILE);
        let bsize = self.cfg.voxel_size * BLOCK_SIDE as f64;
        let radius = (3.0f64).sqrt() * 0.5 * bsize;
        let half = 0.5 * bsize;
        let tr = self.cfg.truncation as f32 as f64;
        let tiles = &scratch.tiles;
        let tile_full = &scratch.tile_full;
        let free_path = !scratch.no_free_path;
        let (origin, bdims) = (self.origin, self.bdims);
        let (r_cw, t_cw) = (view.r_cw, view.t_cw);
        // Blocks of slab `bk` to update, each with whether it lies wholly in
        // carved free space (every voxel in front of its pixel's surface by
        // more than the truncation, every pixel of its tiles a surface).
        let cull = |bk: usize| -> Vec<(usize, bool)> {
            let mut out = Vec::new();
            for bj in brange[1].0..=brange[1].1 {
                for bi in brange[0].0..=brange[0].1 {
                    let cw = origin
                        + Vector3::new(
                            bi as f64 * bsize + half,
                            bj as f64 * bsize + half,
                            bk as f64 * bsize + half,
                        );
                    let c = r_cw * cw + t_cw;
                    let Some(fp) = crate::footprint::sphere_footprint(&c, radius, intr) else {
                        continue;
                    };
                    let (u0, u1, v0, v1) = (fp.u0, fp.u1, fp.v0, fp.v1);
                    let (zmin, zmax) = (fp.zmin, fp.zmax);
                    let Some([ui0, ui1, vi0, vi1]) = fp.pixels(w, h, 0.0) else {
                        continue;
                    };
                    let (tx0, tx1) = (ui0 / TILE, ui1 / TILE);
                    let (ty0, ty1) = (vi0 / TILE, vi1 / TILE);
                    let mut agg = [f32::INFINITY, f32::NEG_INFINITY, f32::NEG_INFINITY];
                    let mut full = true;
                    for ty in ty0..=ty1 {
                        for (t, &f) in tiles[ty * tw + tx0..=ty * tw + tx1]
                            .iter()
                            .zip(&tile_full[ty * tw + tx0..=ty * tw + tx1])
                        {
                            agg[0] = agg[0].min(t[0]);
                            agg[1] = agg[1].max(t[1]);
                            agg[2] = agg[2].max(t[2]);
                            full &= f;
                        }
                    }
                    if agg[2] > 0.0 && zmin <= agg[2] as f64 + tr {
                        // Wholly free: in front of the camera, projected
                        // inside the image, and deeper than the block by
                        // more than the truncation everywhere (1 mm margin
                        // for the f32 voxel positions of the kernel).
                        let free = free_path
                            && full
                            && zmin > 1e-3
                            && u0 >= 0.5
                            && v0 >= 0.5
                            && u1 + 1.5 < w as f64
                            && v1 + 1.5 < h as f64
                            && zmax + tr + 1e-3 < agg[0] as f64;
                        out.push(((bk * bdims[1] + bj) * bdims[0] + bi, free));
                    }
                }
            }
            out
        };
        let slabs: Vec<Vec<(usize, bool)>> = (brange[2].0..=brange[2].1)
            .into_par_iter()
            .map(cull)
            .collect();
        scratch.touched.clear();
        scratch.touched_free.clear();
        for s in slabs {
            scratch.touched.extend(s.iter().map(|&(b, _)| b));
            scratch.touched_free.extend(s.iter().map(|&(_, f)| f));
        }
    }

    /// Band mode's selection (see the module docs): the blocks around each
    /// pixel's truncation band, marked in parallel over rows; none is wholly
    /// free.
    pub(super) fn select_band(&self, view: &View<'_>, scratch: &mut IntegrateScratch) {
        let intr = &view.frame.intrinsics;
        let (w, h) = (intr.width, intr.height);
        let (fx, fy, cx, cy) = (intr.fx, intr.fy, intr.cx, intr.cy);
        let vs = self.cfg.voxel_size;
        let bsize = vs * BLOCK_SIDE as f64;
        let (origin, bdims) = (self.origin, self.bdims);
        let nb = self.index.len();
        if scratch.marks.len() != nb {
            scratch.marks = (0..nb).map(|_| AtomicU8::new(0)).collect();
        } else {
            scratch
                .marks
                .iter()
                .for_each(|m| m.store(0, Ordering::Relaxed));
        }
        let marks = &scratch.marks;
        let depth = &scratch.depth;
        // In block units (f32): the camera centre, and each pixel's
        // ray R (x, y, 1) as the row's ray at u = 0 plus u steps along x.
        let inv_b = 1.0 / bsize;
        let pose = &view.frame.pose;
        let rot = pose.rotation.to_rotation_matrix().into_inner();
        let marker = BandMarker {
            marks,
            cam_b: ((pose.translation.vector - origin) * inv_b).cast::<f32>(),
            du: (rot.column(0) * (inv_b / fx)).cast::<f32>(),
            pad: (0.5 * vs * inv_b) as f32,
            trunc: self.cfg.truncation as f32,
            n: [bdims[0] as f32, bdims[1] as f32, bdims[2] as f32],
            sy: bdims[0],
            sz: bdims[0] * bdims[1],
        };
        (0..h).into_par_iter().for_each(|v| {
            let row0 =
                (rot * Vector3::new(-cx / fx, (v as f64 - cy) / fy, 1.0) * inv_b).cast::<f32>();
            marker.mark_row(&depth[v * w..(v + 1) * w], row0);
        });
        scratch.touched.clear();
        scratch.touched.extend(
            marks
                .iter()
                .enumerate()
                .filter(|(_, m)| m.load(Ordering::Relaxed) != 0)
                .map(|(b, _)| b),
        );
        scratch.touched_free.clear();
        scratch.touched_free.resize(scratch.touched.len(), false);
    }
}
