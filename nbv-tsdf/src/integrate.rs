//! Depth fusion (Section III, KinFu): projective, voxel-centric TSDF update
//! with full free-space carving.
//!
//! For a frame with camera pose `W_T_C`, every voxel whose centre projects to
//! a pixel with z-depth `d` and lies at camera depth `z` gets the
//! observation `sdf = d - z` (the projective distance, as in KinFu and
//! Open3D). Voxels with `sdf < -truncation` (behind the surface) are left
//! alone, so the inside of objects stays unknown; every other voxel gets
//! `f_obs = min(sdf / truncation, 1)` and the running average
//! `f <- (f w + f_obs) / (w + 1)`, `w <- min(w + 1, max_weight)`.
//!
//! Which blocks are visited. Full carving: the frame is cut into 16 x 16
//! pixel tiles with their minimum and maximum depth; each block of the map
//! inside the view frustum is projected (through its bounding sphere) onto
//! the tiles, and it is updated when it can hold a voxel that some pixel
//! carves (the block starts before the deepest depth of its tiles plus the
//! truncation). A block that lies wholly in front of every surface of its
//! tiles by more than the truncation takes `f_obs = 1` for all its voxels
//! without projecting them (the same result, bit for bit). Band mode
//! (`carve_free_space = false`, Open3D's near-surface integration): the
//! blocks that some pixel's truncation band `[d - trunc, d + trunc]` along
//! its ray overlaps, each updated whole. Blocks are allocated in ascending index order and updated in
//! parallel, one rayon task per block, so the result is the same for any
//! number of threads. A block that was allocated for the frame but received
//! no observation is freed again.
//!
//! Speed. The per-block kernel updates eight voxels of a block row per
//! AVX2 vector where the CPU has AVX2 (detected at run time; the same
//! arithmetic as the per-voxel code, bit for bit, tested), and otherwise
//! runs the per-voxel code.
//! The depth preprocessing (effective depth, edges, tiles) is parallel
//! over rows. Band mode computes the block ranges of
//! eight pixels per AVX2 vector (same arithmetic as the per-pixel code,
//! tested to mark the same blocks) and skips a pixel whose range equals
//! its left neighbour's.

use crate::volume::{
    summarize, voxel_linear, Block, TsdfVolume, BLOCK_SIDE, NO_BLOCK, SUPER_SIDE, TSDF_SCALE,
};
use nbv_core::geom::isometry_is_finite;
use nbv_core::nalgebra::{Matrix3, Point3, Vector3};
use nbv_core::{DepthFrame, IntegrationStats, MapError};
use rayon::prelude::*;
use std::sync::atomic::{AtomicU8, Ordering};

/// Side of a depth tile used to cull blocks, pixels.
const TILE: usize = 16;

/// Per-frame scratch of the integrator (reused between frames).
#[derive(Debug, Default)]
pub(crate) struct IntegrateScratch {
    /// Effective depth: `> 0` surface z-depth, `< 0` carve-only up to `-value`, `0` nothing.
    depth: Vec<f32>,
    /// Per pixel: 1 when the surface pixel lies on a depth discontinuity
    /// (a 4-neighbour without a surface or deeper/shallower by more than the
    /// truncation); such pixels carve but write no negative values.
    edge: Vec<u8>,
    /// Per tile: (min surface depth, max surface depth, max effective depth).
    tiles: Vec<[f32; 3]>,
    /// Per tile: every pixel has a surface depth (`> 0`).
    tile_full: Vec<bool>,
    /// Slot -> 1 when the block lies wholly in carved free space this
    /// frame (every voxel gets `f_obs = 1`; see `update_free_block`).
    slot_free: Vec<u8>,
    /// Linear indices of the blocks to update this frame, ascending.
    touched: Vec<usize>,
    /// Tests only: update every block with the projecting kernel.
    pub(crate) no_free_path: bool,
    /// Per entry of `touched`: wholly in carved free space.
    pub(crate) touched_free: Vec<bool>,
    /// Slot -> block linear index if touched this frame, else `NO_BLOCK`.
    slot_mark: Vec<u32>,
    /// Band mode: per block of the grid, whether a pixel's band touches it.
    marks: Vec<AtomicU8>,
}

impl Clone for IntegrateScratch {
    fn clone(&self) -> Self {
        // Scratch holds no state between frames.
        Self::default()
    }
}

/// What the per-block kernel needs (all `f32`, camera frame).
#[derive(Clone, Copy)]
struct Kernel<'a> {
    depth: &'a [f32],
    edge: &'a [u8],
    width: usize,
    height: usize,
    fx: f32,
    fy: f32,
    cx: f32,
    cy: f32,
    trunc: f32,
    /// [`crate::TsdfConfig::max_weight`], rounded (validated to `1..=255`).
    max_weight: u8,
    /// Camera-frame offset of one voxel step along grid x, y, z.
    step: [Vector3<f32>; 3],
}

impl TsdfVolume {
    pub(crate) fn integrate_frame(
        &mut self,
        frame: &DepthFrame,
    ) -> Result<IntegrationStats, MapError> {
        if !isometry_is_finite(&frame.pose) {
            return Err(MapError::NonFinitePose);
        }
        frame.validate()?;
        let intr = &frame.intrinsics;
        let (w, h) = (intr.width, intr.height);
        let mut scratch = std::mem::take(&mut self.scratch);
        // Every path from here changes the map (or leaves it as it was).
        self.distance = std::sync::OnceLock::new();
        self.stop_distance = std::sync::OnceLock::new();
        self.free_blocks = std::sync::OnceLock::new();

        // Effective depth image.
        let carve = if self.cfg.carve_free_space {
            self.cfg.carve_no_return.map(|r| -(r as f32))
        } else {
            None
        };
        let (min_r, max_r) = (intr.min_range as f32, intr.max_range as f32);
        // Every pixel is written below: resized, not cleared.
        scratch.depth.resize(w * h, 0.0);
        // Per row: valid pixels and the deepest effective depth.
        let (valid, far) = scratch
            .depth
            .par_chunks_mut(w)
            .zip(frame.image.data.par_chunks(w))
            .map(|(out, row)| {
                let no_return = carve.unwrap_or(0.0);
                // Selects, not branches, on eight lanes of accumulators so
                // that the loop vectorises (the effective depth is never
                // NaN, so the lanes' maxima are the row's).
                let mut n = [0u32; 8];
                let mut far = [0f32; 8];
                let mut lanes = out.chunks_exact_mut(8);
                let mut raw = row.chunks_exact(8);
                for (o8, d8) in (&mut lanes).zip(&mut raw) {
                    for l in 0..8 {
                        let (o, ok) = effective_depth(d8[l], min_r, max_r, no_return);
                        o8[l] = o;
                        n[l] += ok as u32;
                        far[l] = far[l].max(o.abs());
                    }
                }
                for (o, &d) in lanes.into_remainder().iter_mut().zip(raw.remainder()) {
                    let (e, ok) = effective_depth(d, min_r, max_r, no_return);
                    *o = e;
                    n[0] += ok as u32;
                    far[0] = far[0].max(e.abs());
                }
                let n: usize = n.iter().map(|&c| c as usize).sum();
                (n, far.iter().copied().fold(0.0f32, f32::max))
            })
            .reduce(|| (0, 0.0), |a, b| (a.0 + b.0, a.1.max(b.1)));
        if valid == 0 && carve.is_none() {
            self.scratch = scratch;
            return Ok(IntegrationStats::default());
        }
        let trunc = self.cfg.truncation as f32;
        mark_edges(&scratch.depth, w, h, trunc, &mut scratch.edge);
        let band = !self.cfg.carve_free_space;

        // Depth tiles (full carving only), parallel over rows of tiles.
        let (tw, th) = (w.div_ceil(TILE), h.div_ceil(TILE));
        scratch.tiles.clear();
        scratch.tile_full.clear();
        if !band {
            scratch.tiles.resize(
                tw * th,
                [f32::INFINITY, f32::NEG_INFINITY, f32::NEG_INFINITY],
            );
            scratch.tile_full.resize(tw * th, true);
            let depth = &scratch.depth;
            scratch
                .tiles
                .par_chunks_mut(tw)
                .zip(scratch.tile_full.par_chunks_mut(tw))
                .enumerate()
                .for_each(|(ty, (tiles, full))| {
                    for v in ty * TILE..((ty + 1) * TILE).min(h) {
                        for (u, &d) in depth[v * w..(v + 1) * w].iter().enumerate() {
                            let ti = u / TILE;
                            if d <= 0.0 {
                                full[ti] = false;
                            }
                            if d == 0.0 {
                                continue;
                            }
                            let t = &mut tiles[ti];
                            if d > 0.0 {
                                t[0] = t[0].min(d);
                                t[1] = t[1].max(d);
                            }
                            t[2] = t[2].max(d.abs());
                        }
                    }
                });
        }

        // Camera: world -> camera.
        let cam = frame.pose.inverse();
        let r_cw: Matrix3<f64> = cam.rotation.to_rotation_matrix().into_inner();
        let t_cw = cam.translation.vector;
        let vs = self.cfg.voxel_size;

        // Candidate block range: the frustum's box, grown by one block.
        let zf = far as f64 + self.cfg.truncation;
        let mut lo = frame.pose.translation.vector;
        let mut hi = lo;
        for (u, v) in [
            (-0.5, -0.5),
            (w as f64 - 0.5, -0.5),
            (-0.5, h as f64 - 0.5),
            (w as f64 - 0.5, h as f64 - 0.5),
        ] {
            let pc = Point3::new(
                (u - intr.cx) / intr.fx * zf,
                (v - intr.cy) / intr.fy * zf,
                zf,
            );
            let pw = frame.pose * pc;
            lo = lo.inf(&pw.coords);
            hi = hi.sup(&pw.coords);
        }
        let bsize = vs * BLOCK_SIDE as f64;
        let mut brange = [(0usize, 0usize); 3];
        for a in 0..3 {
            let b0 = ((lo[a] - self.origin[a]) / bsize - 1.0).floor();
            let b1 = ((hi[a] - self.origin[a]) / bsize + 1.0).floor();
            let n = self.bdims[a] as f64;
            if b1 < 0.0 || b0 >= n {
                self.scratch = scratch;
                return Ok(IntegrationStats {
                    valid_pixels: valid,
                    updated_voxels: 0,
                });
            }
            brange[a] = (b0.max(0.0) as usize, (b1.min(n - 1.0)) as usize);
        }

        // Block culling against the tiles (parallel over z slabs, ordered).
        let radius = (3.0f64).sqrt() * 0.5 * bsize;
        let half = 0.5 * bsize;
        let tiles = &scratch.tiles;
        let tile_full = &scratch.tile_full;
        let free_path = !scratch.no_free_path;
        let (fx, fy, cx, cy) = (intr.fx, intr.fy, intr.cx, intr.cy);
        let origin = self.origin;
        let bdims = self.bdims;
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
                    let tr = trunc as f64;
                    let hit = if band {
                        agg[1] as f64 >= zmin - tr && (agg[0] as f64) <= zmax + tr
                    } else {
                        agg[2] > 0.0 && zmin <= agg[2] as f64 + tr
                    };
                    if hit {
                        // Wholly free: in front of the camera, projected
                        // inside the image, and deeper than the block by
                        // more than the truncation everywhere (1 mm margin
                        // for the f32 voxel positions of the kernel).
                        let free = !band
                            && free_path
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
        scratch.touched.clear();
        if band {
            // Open3D-style: the blocks around each pixel's truncation band.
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
            let rot = frame.pose.rotation.to_rotation_matrix().into_inner();
            let marker = BandMarker {
                marks,
                cam_b: ((frame.pose.translation.vector - origin) * inv_b).cast::<f32>(),
                du: (rot.column(0) * (inv_b / fx)).cast::<f32>(),
                pad: (0.5 * vs * inv_b) as f32,
                trunc,
                n: [bdims[0] as f32, bdims[1] as f32, bdims[2] as f32],
                sy: bdims[0],
                sz: bdims[0] * bdims[1],
            };
            (0..h).into_par_iter().for_each(|v| {
                let row0 =
                    (rot * Vector3::new(-cx / fx, (v as f64 - cy) / fy, 1.0) * inv_b).cast::<f32>();
                marker.mark_row(&depth[v * w..(v + 1) * w], row0);
            });
            scratch.touched.extend(
                marks
                    .iter()
                    .enumerate()
                    .filter(|(_, m)| m.load(Ordering::Relaxed) != 0)
                    .map(|(b, _)| b),
            );
        } else {
            let slabs: Vec<Vec<(usize, bool)>> = (brange[2].0..=brange[2].1)
                .into_par_iter()
                .map(cull)
                .collect();
            scratch.touched_free.clear();
            for s in slabs {
                scratch.touched.extend(s.iter().map(|&(b, _)| b));
                scratch.touched_free.extend(s.iter().map(|&(_, f)| f));
            }
        }
        if band {
            scratch.touched_free.clear();
            scratch.touched_free.resize(scratch.touched.len(), false);
        }

        // Allocate in ascending order.
        let first_new = self.blocks.len();
        for &b in &scratch.touched {
            if self.index[b] == NO_BLOCK {
                self.index[b] = self.blocks.len() as u32;
                self.blocks.push(Block::boxed());
                self.block_coord.push(b as u32);
                self.occupied_cells.push(0);
            }
        }
        scratch.slot_mark.clear();
        scratch.slot_mark.resize(self.blocks.len(), NO_BLOCK);
        scratch.slot_free.clear();
        scratch.slot_free.resize(self.blocks.len(), 0);
        for (&b, &free) in scratch.touched.iter().zip(&scratch.touched_free) {
            let slot = self.index[b] as usize;
            scratch.slot_mark[slot] = b as u32;
            scratch.slot_free[slot] = free as u8;
        }

        // Parallel update, one task per block.
        let rf = r_cw.cast::<f32>();
        let kernel = Kernel {
            depth: &scratch.depth,
            edge: &scratch.edge,
            width: w,
            height: h,
            fx: fx as f32,
            fy: fy as f32,
            cx: cx as f32,
            cy: cy as f32,
            trunc,
            max_weight: self.cfg.max_weight.round() as u8,
            step: [
                rf.column(0) * vs as f32,
                rf.column(1) * vs as f32,
                rf.column(2) * vs as f32,
            ],
        };
        let dims = self.dims;
        let marks = &scratch.slot_mark;
        let frees = &scratch.slot_free;
        let results: Vec<(u32, crate::volume::BlockSummary, u32)> = self
            .blocks
            .par_iter_mut()
            .enumerate()
            .filter_map(|(slot, block)| {
                let b = marks[slot];
                if b == NO_BLOCK {
                    return None;
                }
                let bu = b as usize;
                let bc = [
                    bu % bdims[0],
                    (bu / bdims[0]) % bdims[1],
                    bu / (bdims[0] * bdims[1]),
                ];
                let ext = [
                    (dims[0] - bc[0] * BLOCK_SIDE).min(BLOCK_SIDE),
                    (dims[1] - bc[1] * BLOCK_SIDE).min(BLOCK_SIDE),
                    (dims[2] - bc[2] * BLOCK_SIDE).min(BLOCK_SIDE),
                ];
                // Camera-frame centre of the block's voxel (0, 0, 0).
                let p0w = origin
                    + Vector3::new(
                        (bc[0] * BLOCK_SIDE) as f64 + 0.5,
                        (bc[1] * BLOCK_SIDE) as f64 + 0.5,
                        (bc[2] * BLOCK_SIDE) as f64 + 0.5,
                    ) * vs;
                let n = if frees[slot] != 0 {
                    update_free_block(block, kernel.max_weight, ext)
                } else {
                    let base = (r_cw * p0w + t_cw).cast::<f32>();
                    update_block(block, &kernel, base, ext)
                };
                Some((b, summarize(block, ext), n))
            })
            .collect();
        let mut updated = 0usize;
        for &(b, sum, n) in &results {
            self.set_summary(b as usize, sum);
            updated += n as usize;
        }
        let mut last_super = usize::MAX;

        // Free the blocks allocated for this frame that stayed unknown.
        if self.blocks.len() > first_new {
            let mut keep = first_new;
            for slot in first_new..self.blocks.len() {
                let b = self.block_coord[slot] as usize;
                if self.blocks[slot].weight.iter().any(|&w| w > 0) {
                    self.blocks.swap(keep, slot);
                    self.block_coord.swap(keep, slot);
                    self.occupied_cells.swap(keep, slot);
                    self.index[b] = keep as u32;
                    keep += 1;
                } else {
                    self.index[b] = NO_BLOCK;
                    self.set_summary(b, crate::volume::BlockSummary::UNKNOWN);
                }
            }
            self.blocks.truncate(keep);
            self.block_coord.truncate(keep);
            self.occupied_cells.truncate(keep);
        }
        // Super-block summaries of every touched block (ascending, so runs repeat).
        for &b in &scratch.touched {
            let bc = self.block_coords(b);
            let sl = (bc[2] / SUPER_SIDE * self.sdims[1] + bc[1] / SUPER_SIDE) * self.sdims[0]
                + bc[0] / SUPER_SIDE;
            if sl != last_super {
                self.update_super(bc);
                last_super = sl;
            }
        }

        self.scratch = scratch;
        Ok(IntegrationStats {
            valid_pixels: valid,
            updated_voxels: updated,
        })
    }
}

/// Band mode's block marking: for each surface pixel, the blocks that its
/// truncation band `[d - trunc, d + trunc]` along its ray overlaps (the box
/// of the segment grown by half a voxel, so that every voxel centre that
/// projects to the pixel within the band is covered), in block units.
struct BandMarker<'a> {
    /// Per block of the grid: 1 once marked.
    marks: &'a [AtomicU8],
    /// Camera centre, block units.
    cam_b: Vector3<f32>,
    /// Step of a pixel's ray `R (x, y, 1)` per pixel along u, block units.
    du: Vector3<f32>,
    /// Half a voxel, block units.
    pad: f32,
    /// Truncation distance, metres.
    trunc: f32,
    /// Blocks along x, y, z.
    n: [f32; 3],
    /// Linear block index strides along y and z.
    sy: usize,
    sz: usize,
}

impl BandMarker<'_> {
    /// Marks block `b` (read first: a store would bounce the cache line
    /// between the threads).
    #[inline(always)]
    fn mark(&self, b: usize) {
        let m = &self.marks[b];
        if m.load(Ordering::Relaxed) == 0 {
            m.store(1, Ordering::Relaxed);
        }
    }

    /// Marks the blocks `lo ..= hi` (per axis).
    #[inline(always)]
    fn mark_range(&self, lo: [usize; 3], hi: [usize; 3]) {
        if hi[0] - lo[0] <= 1 && hi[1] - lo[1] <= 1 && hi[2] - lo[2] <= 1 {
            // At most two blocks per axis: the eight corners (some
            // repeated), without loops.
            for z in [lo[2], hi[2]] {
                for y in [lo[1], hi[1]] {
                    let row = z * self.sz + y * self.sy;
                    self.mark(row + lo[0]);
                    self.mark(row + hi[0]);
                }
            }
        } else {
            for bk in lo[2]..=hi[2] {
                for bj in lo[1]..=hi[1] {
                    for bi in lo[0]..=hi[0] {
                        self.mark(bk * self.sz + bj * self.sy + bi);
                    }
                }
            }
        }
    }

    /// Marks the blocks of one image row (`depth`, effective depths) whose
    /// ray at pixel 0 is `row0` (block units).
    fn mark_row(&self, depth: &[f32], row0: Vector3<f32>) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            let done = unsafe { self.mark_row_avx2(depth, row0) };
            self.mark_pixels(depth, row0, done);
            return;
        }
        self.mark_pixels(depth, row0, 0);
    }

    /// Block range of pixel `u` with effective depth `d > 0`: `[lo x, lo y,
    /// lo z, hi x, hi y, hi z]`, or `None` when the band misses the grid.
    #[inline(always)]
    fn pixel_range(&self, row0: Vector3<f32>, u: usize, d: f32) -> Option<[usize; 6]> {
        // (u < 2^31: the i32 conversion is one instruction.)
        let ray = row0 + self.du * (u as i32 as f32);
        let a = self.cam_b + ray * (d - self.trunc);
        let b = self.cam_b + ray * (d + self.trunc);
        let mut r = [0usize; 6];
        let mut inside = true;
        for ax in 0..3 {
            // Block range floor(l) ..= floor(h), clamped (the truncating
            // conversion is the floor for values >= 0).
            let n = self.n[ax];
            let l = a[ax].min(b[ax]) - self.pad;
            let h = a[ax].max(b[ax]) + self.pad;
            inside &= h >= 0.0 && l < n;
            // SAFETY: both values are finite (a finite pose and depth) and
            // clamped into [0, n - 1] < 2^31 (values outside are not used).
            unsafe {
                r[ax] = l.clamp(0.0, n - 1.0).to_int_unchecked::<i32>() as usize;
                r[3 + ax] = h.clamp(0.0, n - 1.0).to_int_unchecked::<i32>() as usize;
            }
        }
        inside.then_some(r)
    }

    /// Marks the blocks of pixels `from..` of a row, one pixel at a time.
    fn mark_pixels(&self, depth: &[f32], row0: Vector3<f32>, from: usize) {
        let mut last = [usize::MAX; 6];
        for (u, &d) in depth.iter().enumerate().skip(from) {
            if d <= 0.0 {
                continue;
            }
            let Some(r) = self.pixel_range(row0, u, d) else {
                continue;
            };
            // Neighbouring pixels mostly mark the blocks just marked.
            if r.iter().zip(&last).fold(0, |acc, (a, b)| acc | (a ^ b)) == 0 {
                continue;
            }
            last = r;
            self.mark_range([r[0], r[1], r[2]], [r[3], r[4], r[5]]);
        }
    }

    /// Marks the blocks of the pixels of a row in groups of eight, the
    /// ranges computed lane for lane with the arithmetic of
    /// `pixel_range`; a pixel whose range equals its left neighbour's is
    /// skipped. Returns the number of pixels done (a multiple of 8; the
    /// rest is left to `mark_pixels`).
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn mark_row_avx2(&self, depth: &[f32], row0: Vector3<f32>) -> usize {
        use std::arch::x86_64::*;
        let groups = depth.len() / 8;
        let zero = _mm256_setzero_ps();
        let trunc = _mm256_set1_ps(self.trunc);
        let pad = _mm256_set1_ps(self.pad);
        let prev_lane = _mm256_setr_epi32(7, 0, 1, 2, 3, 4, 5, 6);
        let axes = [
            (row0.x, self.du.x, self.cam_b.x, self.n[0]),
            (row0.y, self.du.y, self.cam_b.y, self.n[1]),
            (row0.z, self.du.z, self.cam_b.z, self.n[2]),
        ];
        // The previous group's ranges and validity (lane 7 is the left
        // neighbour of the next group's lane 0).
        let mut prev = [_mm256_set1_epi32(-1); 6];
        let mut prev_ok = _mm256_setzero_si256();
        for g in 0..groups {
            let u0 = g * 8;
            // SAFETY: pixels u0 .. u0 + 8 lie in the row.
            let d = unsafe { _mm256_loadu_ps(depth.as_ptr().add(u0)) };
            let uf = _mm256_add_ps(
                _mm256_set1_ps(u0 as i32 as f32),
                _mm256_setr_ps(0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0),
            );
            let dm = _mm256_sub_ps(d, trunc);
            let dp = _mm256_add_ps(d, trunc);
            let mut ok = _mm256_castps_si256(_mm256_cmp_ps::<_CMP_GT_OQ>(d, zero));
            let mut r = [_mm256_setzero_si256(); 6];
            for (ax, &(r0, du, c, n)) in axes.iter().enumerate() {
                let ray = _mm256_add_ps(_mm256_set1_ps(r0), _mm256_mul_ps(_mm256_set1_ps(du), uf));
                let c = _mm256_set1_ps(c);
                let a = _mm256_add_ps(c, _mm256_mul_ps(ray, dm));
                let b = _mm256_add_ps(c, _mm256_mul_ps(ray, dp));
                let l = _mm256_sub_ps(_mm256_min_ps(a, b), pad);
                let h = _mm256_add_ps(_mm256_max_ps(a, b), pad);
                let nv = _mm256_set1_ps(n);
                let inside = _mm256_and_ps(
                    _mm256_cmp_ps::<_CMP_GE_OQ>(h, zero),
                    _mm256_cmp_ps::<_CMP_LT_OQ>(l, nv),
                );
                ok = _mm256_and_si256(ok, _mm256_castps_si256(inside));
                let top = _mm256_set1_ps(n - 1.0);
                let clamp = |x| _mm256_min_ps(_mm256_max_ps(x, zero), top);
                r[ax] = _mm256_cvttps_epi32(clamp(l));
                r[3 + ax] = _mm256_cvttps_epi32(clamp(h));
            }
            // Same range as the left neighbour (which is valid)?
            let shift = |cur: __m256i, before: __m256i| {
                _mm256_blend_epi32::<1>(
                    _mm256_permutevar8x32_epi32(cur, prev_lane),
                    _mm256_permutevar8x32_epi32(before, prev_lane),
                )
            };
            let mut same = shift(ok, prev_ok);
            for ax in 0..6 {
                same = _mm256_and_si256(same, _mm256_cmpeq_epi32(r[ax], shift(r[ax], prev[ax])));
            }
            prev = r;
            prev_ok = ok;
            let todo = _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_andnot_si256(same, ok)));
            if todo == 0 {
                continue;
            }
            let mut lanes = [[0i32; 8]; 6];
            for ax in 0..6 {
                // SAFETY: `lanes[ax]` holds 8 i32 (32 bytes).
                unsafe { _mm256_storeu_si256(lanes[ax].as_mut_ptr() as *mut __m256i, r[ax]) };
            }
            let mut bits = todo as u32;
            while bits != 0 {
                let i = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let at = |ax: usize| lanes[ax][i] as usize;
                self.mark_range([at(0), at(1), at(2)], [at(3), at(4), at(5)]);
            }
        }
        groups * 8
    }
}

/// The effective depth of a raw depth value (see `IntegrateScratch::depth`)
/// and whether it is a valid return: the depth of a return within
/// `[min_r, max_r]`; 0 for a return nearer than `min_r`; `no_return` (0, or
/// minus the no-return carving range) for no return (0, NaN, infinite,
/// negative or beyond `max_r`). Selects, not branches.
#[inline(always)]
fn effective_depth(d: f32, min_r: f32, max_r: f32, no_return: f32) -> (f32, bool) {
    let ret = (d.abs() < f32::INFINITY) & (d > 0.0) & (d <= max_r);
    let ok = ret & (d >= min_r);
    let o = if ok { d } else { 0.0 };
    (if ret { o } else { no_return }, ok)
}

/// Marks the surface pixels on depth discontinuities (see `IntegrateScratch::edge`).
fn mark_edges(depth: &[f32], w: usize, h: usize, trunc: f32, edge: &mut Vec<u8>) {
    // Every pixel is written below: resized, not cleared (the padding is).
    edge.resize(w * h + EDGE_PAD, 0);
    edge[w * h..].fill(0);
    edge[..w * h]
        .par_chunks_mut(w)
        .enumerate()
        .for_each(|(v, row)| {
            // A missing neighbour (image border) is replaced by the pixel
            // itself, which is never a jump; the tests are selects, not
            // branches, and the interior of the row is one loop without
            // border cases (so that it vectorises).
            let cur = &depth[v * w..(v + 1) * w];
            let up = if v > 0 {
                &depth[(v - 1) * w..v * w]
            } else {
                cur
            };
            let down = if v + 1 < h {
                &depth[(v + 1) * w..(v + 2) * w]
            } else {
                cur
            };
            let test = |d: f32, l: f32, r: f32, u: f32, dn: f32| {
                let jump = |n: f32| (n <= 0.0) | ((n - d).abs() > trunc);
                ((d > 0.0) & (jump(l) | jump(r) | jump(u) | jump(dn))) as u8
            };
            if w < 3 {
                for (u, e) in row.iter_mut().enumerate() {
                    let d = cur[u];
                    let left = if u > 0 { cur[u - 1] } else { d };
                    let right = if u + 1 < w { cur[u + 1] } else { d };
                    *e = test(d, left, right, up[u], down[u]);
                }
                return;
            }
            row[0] = test(cur[0], cur[0], cur[1], up[0], down[0]);
            let last = w - 1;
            row[last] = test(cur[last], cur[last - 1], cur[last], up[last], down[last]);
            let inner = row[1..last]
                .iter_mut()
                .zip(cur.windows(3))
                .zip(up[1..last].iter().zip(&down[1..last]));
            for ((e, c), (&u, &dn)) in inner {
                *e = test(c[1], c[0], c[2], u, dn);
            }
        });
}

/// Bytes after the last pixel of the edge image, so that the AVX2 kernel
/// can read each pixel's edge flag as a 4-byte lane.
const EDGE_PAD: usize = 3;

/// Updates one block (voxels with `sdf < -trunc` are skipped); returns the
/// number of voxels that changed.
///
/// Where the CPU has AVX2 (detected at run time), eight voxels of a block
/// row are updated per vector by `avx2::update_block`: the results are bit
/// for bit those of the per-voxel code (the same IEEE operations in the
/// same order, no fused multiply-add; tested against it).
fn update_block(block: &mut Block, k: &Kernel<'_>, base: Vector3<f32>, ext: [usize; 3]) -> u32 {
    let pixels = k.width * k.height;
    #[cfg(target_arch = "x86_64")]
    if pixels <= i32::MAX as usize
        && k.depth.len() >= pixels
        && k.edge.len() >= pixels + EDGE_PAD
        && std::arch::is_x86_feature_detected!("avx2")
    {
        // SAFETY: the CPU supports AVX2 (checked just above), and the
        // image sizes are those the kernel requires.
        return unsafe { avx2::update_block(block, k, base, ext) };
    }
    update_block_reference(block, k, base, ext)
}

/// The AVX2 kernel of [`update_block`].
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{Block, Kernel, TSDF_SCALE};
    use crate::volume::voxel_linear;
    use nbv_core::nalgebra::Vector3;
    use std::arch::x86_64::*;

    /// One block, eight voxels (a row along x) per vector. Lane for lane
    /// the operations of `update_block_reference`: the projection, the
    /// pixel lookup (gathers), the observation and `fuse_voxel`'s running
    /// average (without its shortcut for free voxels observed free, which
    /// gives the same values: tested), with the voxels that take no
    /// observation blended back unchanged.
    ///
    /// # Safety
    /// The CPU must support AVX2; `k.depth` must hold `width * height`
    /// pixels and `k.edge` `EDGE_PAD` bytes more, with `width * height`
    /// at most `i32::MAX`.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn update_block(
        block: &mut Block,
        k: &Kernel<'_>,
        base: Vector3<f32>,
        ext: [usize; 3],
    ) -> u32 {
        let mut changed = 0u32;
        let xs = _mm256_setr_ps(0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0);
        let lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        let in_ext = _mm256_cmpgt_epi32(_mm256_set1_epi32(ext[0] as i32), lanes);
        let (sx, sy, sz) = (
            _mm256_set1_ps(k.step[0].x),
            _mm256_set1_ps(k.step[0].y),
            _mm256_set1_ps(k.step[0].z),
        );
        let (fx, fy, cx, cy) = (
            _mm256_set1_ps(k.fx),
            _mm256_set1_ps(k.fy),
            _mm256_set1_ps(k.cx),
            _mm256_set1_ps(k.cy),
        );
        let half = _mm256_set1_ps(0.5);
        let one = _mm256_set1_ps(1.0);
        let zero = _mm256_setzero_ps();
        let near = _mm256_set1_ps(1e-4);
        let (wf, hf) = (
            _mm256_set1_ps(k.width as f32),
            _mm256_set1_ps(k.height as f32),
        );
        let width = _mm256_set1_epi32(k.width as i32);
        let neg_trunc = _mm256_set1_ps(-k.trunc);
        let inv_trunc = _mm256_set1_ps(1.0 / k.trunc);
        let sign = _mm256_set1_ps(-0.0);
        let unit = _mm256_set1_ps(1.0 / TSDF_SCALE);
        let scale = _mm256_set1_ps(TSDF_SCALE);
        let qmax = _mm256_set1_epi32(TSDF_SCALE as i32);
        let qmin = _mm256_set1_epi32(-(TSDF_SCALE as i32));
        let wmax = _mm256_set1_epi32(k.max_weight as i32);
        let ione = _mm256_set1_epi32(1);
        let byte = _mm256_set1_epi32(0xff);
        let depth = k.depth.as_ptr();
        let edge = k.edge.as_ptr() as *const i32;
        for z in 0..ext[2] {
            for y in 0..ext[1] {
                let row = base + k.step[1] * y as f32 + k.step[2] * z as f32;
                let px = _mm256_add_ps(_mm256_set1_ps(row.x), _mm256_mul_ps(sx, xs));
                let py = _mm256_add_ps(_mm256_set1_ps(row.y), _mm256_mul_ps(sy, xs));
                let pz = _mm256_add_ps(_mm256_set1_ps(row.z), _mm256_mul_ps(sz, xs));
                let inv = _mm256_div_ps(one, pz);
                let u = _mm256_add_ps(
                    _mm256_add_ps(_mm256_mul_ps(_mm256_mul_ps(fx, px), inv), cx),
                    half,
                );
                let v = _mm256_add_ps(
                    _mm256_add_ps(_mm256_mul_ps(_mm256_mul_ps(fy, py), inv), cy),
                    half,
                );
                let ok = _mm256_and_ps(
                    _mm256_and_ps(
                        _mm256_cmp_ps::<_CMP_GT_OQ>(pz, near),
                        _mm256_and_ps(
                            _mm256_cmp_ps::<_CMP_GE_OQ>(u, zero),
                            _mm256_cmp_ps::<_CMP_GE_OQ>(v, zero),
                        ),
                    ),
                    _mm256_and_ps(
                        _mm256_cmp_ps::<_CMP_LT_OQ>(u, wf),
                        _mm256_cmp_ps::<_CMP_LT_OQ>(v, hf),
                    ),
                );
                let ok = _mm256_and_si256(_mm256_castps_si256(ok), in_ext);
                if _mm256_testz_si256(ok, ok) != 0 {
                    continue; // no voxel of the row projects into the image
                }
                // Pixel index, 0 in the lanes that do not project.
                let pix = _mm256_add_epi32(
                    _mm256_mullo_epi32(_mm256_cvttps_epi32(v), width),
                    _mm256_cvttps_epi32(u),
                );
                let pix = _mm256_and_si256(pix, ok);
                // SAFETY: every lane's index is a pixel of the image (0
                // in the masked lanes), and the edge image has `EDGE_PAD`
                // bytes after its last pixel for the 4-byte reads.
                let (d, e) = unsafe {
                    (
                        _mm256_i32gather_ps::<4>(depth, pix),
                        _mm256_and_si256(_mm256_i32gather_epi32::<1>(edge, pix), byte),
                    )
                };
                let sdf = _mm256_sub_ps(d, pz);
                let pos = _mm256_cmp_ps::<_CMP_GT_OQ>(d, zero);
                let behind = _mm256_cmp_ps::<_CMP_LT_OQ>(sdf, neg_trunc);
                let edge_neg = _mm256_and_ps(
                    _mm256_cmp_ps::<_CMP_LT_OQ>(sdf, zero),
                    _mm256_castsi256_ps(_mm256_xor_si256(
                        _mm256_cmpeq_epi32(e, _mm256_setzero_si256()),
                        _mm256_set1_epi32(-1),
                    )),
                );
                let surf = _mm256_andnot_ps(_mm256_or_ps(behind, edge_neg), pos);
                let carve = _mm256_and_ps(
                    _mm256_cmp_ps::<_CMP_LT_OQ>(d, zero),
                    _mm256_cmp_ps::<_CMP_LT_OQ>(pz, _mm256_xor_ps(d, sign)),
                );
                let valid = _mm256_and_si256(ok, _mm256_castps_si256(_mm256_or_ps(surf, carve)));
                if _mm256_testz_si256(valid, valid) != 0 {
                    continue;
                }
                let obs =
                    _mm256_blendv_ps(one, _mm256_min_ps(_mm256_mul_ps(sdf, inv_trunc), one), pos);
                // The running average (`fuse_voxel`).
                let start = voxel_linear(0, y, z);
                // The row's eight voxels: 16 bytes of TSDF values and
                // 8 bytes of weights, widened to i32 lanes.
                let tsdf = &mut block.tsdf[start..start + 8];
                let weight = &mut block.weight[start..start + 8];
                let tptr = tsdf.as_mut_ptr() as *mut __m128i;
                let wptr = weight.as_mut_ptr() as *mut __m128i;
                // SAFETY: `tptr` points to 8 i16 (16 bytes) and `wptr` to
                // 8 u8 (8 bytes, read and written as the low half of a
                // 128-bit lane) of the block.
                let (old_t, old_w) = unsafe { (_mm_loadu_si128(tptr), _mm_loadl_epi64(wptr)) };
                let t = _mm256_cvtepi16_epi32(old_t);
                let w = _mm256_cvtepu8_epi32(old_w);
                let w0 = _mm256_cvtepi32_ps(w);
                let f = _mm256_div_ps(
                    _mm256_add_ps(
                        _mm256_mul_ps(_mm256_mul_ps(_mm256_cvtepi32_ps(t), unit), w0),
                        obs,
                    ),
                    _mm256_add_ps(w0, one),
                );
                // round_to_i16: truncate, then step away from zero on a
                // remainder of at least a half.
                let x = _mm256_mul_ps(f, scale);
                let ti = _mm256_cvttps_epi32(x);
                let r = _mm256_sub_ps(x, _mm256_cvtepi32_ps(ti));
                let up = _mm256_castps_si256(_mm256_cmp_ps::<_CMP_GE_OQ>(r, half));
                let down =
                    _mm256_castps_si256(_mm256_cmp_ps::<_CMP_LE_OQ>(r, _mm256_xor_ps(half, sign)));
                // A true mask is -1: subtracting it adds one.
                let q = _mm256_add_epi32(_mm256_sub_epi32(ti, up), down);
                let q = _mm256_max_epi32(_mm256_min_epi32(q, qmax), qmin);
                let nw = _mm256_min_epi32(_mm256_add_epi32(w, ione), wmax);
                let same = _mm256_and_si256(_mm256_cmpeq_epi32(q, t), _mm256_cmpeq_epi32(nw, w));
                let moved = _mm256_andnot_si256(same, valid);
                changed += (_mm256_movemask_ps(_mm256_castsi256_ps(moved)) as u32).count_ones();
                // Narrow back (the values fit: |q| <= 32767, nw <= 255)
                // and blend the voxels that took an observation.
                let pack16 = |v: __m256i| {
                    _mm_packs_epi32(_mm256_castsi256_si128(v), _mm256_extracti128_si256::<1>(v))
                };
                let m16 = pack16(valid);
                let new_t = _mm_blendv_epi8(old_t, pack16(q), m16);
                let new_w = _mm_blendv_epi8(
                    old_w,
                    _mm_packus_epi16(pack16(nw), _mm_setzero_si128()),
                    _mm_packs_epi16(m16, _mm_setzero_si128()),
                );
                // SAFETY: as for the loads.
                unsafe {
                    _mm_storeu_si128(tptr, new_t);
                    _mm_storel_epi64(wptr, new_w);
                }
            }
        }
        changed
    }
}

/// The per-voxel kernel: [`update_block`] where the CPU has no AVX2 (or
/// the image is past the AVX2 kernel's 2^31 pixels), and the tests'
/// reference for the AVX2 kernel.
fn update_block_reference(
    block: &mut Block,
    k: &Kernel<'_>,
    base: Vector3<f32>,
    ext: [usize; 3],
) -> u32 {
    let mut changed = 0u32;
    let inv_trunc = 1.0 / k.trunc;
    let (wf, hf) = (k.width as f32, k.height as f32);
    for z in 0..ext[2] {
        for y in 0..ext[1] {
            let row = base + k.step[1] * y as f32 + k.step[2] * z as f32;
            let start = voxel_linear(0, y, z);
            let (tsdf, weight) = (&mut block.tsdf, &mut block.weight);
            let voxels = tsdf[start..start + ext[0]]
                .iter_mut()
                .zip(&mut weight[start..start + ext[0]]);
            for (x, (f, w)) in voxels.enumerate() {
                let p = row + k.step[0] * x as f32;
                if p.z <= 1e-4 {
                    continue;
                }
                let inv = 1.0 / p.z;
                let u = k.fx * p.x * inv + k.cx + 0.5;
                let v = k.fy * p.y * inv + k.cy + 0.5;
                if !(u >= 0.0 && v >= 0.0 && u < wf && v < hf) {
                    continue;
                }
                let pix = v as usize * k.width + u as usize;
                let d = k.depth[pix];
                let obs = if d > 0.0 {
                    let sdf = d - p.z;
                    if sdf < -k.trunc || (sdf < 0.0 && k.edge[pix] != 0) {
                        continue;
                    }
                    (sdf * inv_trunc).min(1.0)
                } else if d < 0.0 {
                    if p.z >= -d {
                        continue;
                    }
                    1.0
                } else {
                    continue;
                };
                changed += fuse_voxel(f, w, obs, k.max_weight) as u32;
            }
        }
    }
    changed
}

/// The running average of one voxel (quantised TSDF value `tsdf`, weight
/// `weight`) with an observation `obs` (fraction of the truncation,
/// `[-1, 1]`); returns whether the voxel changed. The new weight is
/// `min(w + 1, max_weight)` (`max_weight <= 255`, so the `u8` never wraps).
#[inline(always)]
fn fuse_voxel(tsdf: &mut i16, weight: &mut u8, obs: f32, max_weight: u8) -> bool {
    let w = *weight;
    let nw = w.saturating_add(1).min(max_weight);
    if obs == 1.0 && *tsdf == TSDF_SCALE as i16 && w > 0 {
        // (1 w + 1) / (w + 1) = 1, which the average below rounds back to
        // 32767 (tested): only the weight moves, without the division.
        *weight = nw;
        return nw != w;
    }
    let w0 = w as f32;
    let f = (*tsdf as f32 * (1.0 / TSDF_SCALE) * w0 + obs) / (w0 + 1.0);
    let q = round_to_i16(f * TSDF_SCALE);
    let changed = q != *tsdf || nw != w;
    *tsdf = q;
    *weight = nw;
    changed
}

/// `x.round().clamp(-32767, 32767) as i16` (halves away from zero) for
/// `|x| < 2^24`, without the libm call `f32::round` costs on baseline x86-64.
#[inline(always)]
fn round_to_i16(x: f32) -> i16 {
    let t = x as i32;
    let r = x - t as f32;
    let q = if r >= 0.5 {
        t + 1
    } else if r <= -0.5 {
        t - 1
    } else {
        t
    };
    q.clamp(-(TSDF_SCALE as i32), TSDF_SCALE as i32) as i16
}

/// Updates a block that lies wholly in carved free space: every voxel in
/// the grid gets the observation `f_obs = 1` (what [`update_block`] would
/// compute for each of them, without projecting them); returns the number
/// of voxels that changed.
fn update_free_block(block: &mut Block, max_weight: u8, ext: [usize; 3]) -> u32 {
    let mut changed = 0u32;
    let (tsdf, weight) = (&mut block.tsdf, &mut block.weight);
    for z in 0..ext[2] {
        for y in 0..ext[1] {
            let row = voxel_linear(0, y, z)..voxel_linear(0, y, z) + ext[0];
            for (f, w) in tsdf[row.clone()].iter_mut().zip(&mut weight[row]) {
                changed += fuse_voxel(f, w, 1.0, max_weight) as u32;
            }
        }
    }
    changed
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use crate::{TsdfConfig, TsdfVolume};
    use nbv_core::nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
    use nbv_core::{Aabb, CameraIntrinsics, DepthFrame, DepthImage, VolumeMap};

    /// z-depth of a room corner (floor z = 0, walls x = 2.5 and y = 1.5)
    /// and a box, from `pose`, with a hole of no-return pixels.
    fn frame(pose: Isometry3<f64>) -> DepthFrame {
        let k = CameraIntrinsics::xtion().scaled(160, 120);
        let mut img = DepthImage::zeros(k.width, k.height);
        let o = pose.translation.vector;
        let bx = Aabb::new(Point3::new(1.2, -0.3, 0.0), Point3::new(1.5, 0.2, 0.4)).unwrap();
        for v in 0..k.height {
            for u in 0..k.width {
                if (40..50).contains(&u) && (10..20).contains(&v) {
                    continue; // no return
                }
                let r = k.pixel_ray(u, v);
                let d = pose.rotation * r;
                let mut t = f64::INFINITY;
                for (a, c) in [(2usize, 0.0), (0, 2.5), (1, 1.5), (1, -1.5)] {
                    let ta = (c - o[a]) / d[a];
                    if ta > 1e-9 {
                        t = t.min(ta);
                    }
                }
                let ray = nbv_core::Ray {
                    origin: Point3::from(o),
                    dir: d,
                };
                if let Some((t0, t1)) = bx.ray_interval(&ray) {
                    if t1 > 0.0 {
                        t = t.min(t0.max(0.0));
                    }
                }
                // d = R * (x, y, 1): t is the z-depth already.
                if t.is_finite() && t >= k.min_range && t <= k.max_range {
                    img.data[v * k.width + u] = t as f32;
                }
            }
        }
        DepthFrame {
            image: img,
            intrinsics: k,
            pose,
            stamp: 0.0,
        }
    }

    fn look(eye: Point3<f64>, yaw: f64) -> Isometry3<f64> {
        let level =
            UnitQuaternion::from_basis_unchecked(&[-Vector3::y(), -Vector3::z(), Vector3::x()]);
        let rot = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw)
            * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 0.3)
            * level;
        Isometry3::from_parts(eye.coords.into(), rot)
    }

    /// The shortcut of `fuse_voxel` for a free voxel observed free again
    /// gives what the running average gives, for every weight.
    #[test]
    fn saturated_free_shortcut_equals_the_average() {
        for w in 1..=u8::MAX {
            let w0 = w as f32;
            let f = (32767.0 * (1.0 / super::TSDF_SCALE) * w0 + 1.0) / (w0 + 1.0);
            assert_eq!(
                super::round_to_i16(f * super::TSDF_SCALE),
                32767,
                "weight {w}"
            );
            let (mut tsdf, mut weight) = (32767i16, w);
            super::fuse_voxel(&mut tsdf, &mut weight, 1.0, u8::MAX);
            assert_eq!((tsdf, weight), (32767, w.saturating_add(1)));
        }
    }

    /// The `u8` weight update is the `u16` one of the 4-byte layout for
    /// every weight and cap up to 255: `min(w + 1, max_weight)`, and the
    /// average computed from the same `f32` weight.
    #[test]
    fn weight_update_matches_the_u16_rule() {
        for max_weight in [1u8, 2, 4, 128, 254, 255] {
            for w in 0..=u8::MAX {
                for (tsdf0, obs) in [(32767i16, 1.0f32), (-1200, 0.25), (5000, -1.0), (0, 1.0)] {
                    let want_w = (w as u16).saturating_add(1).min(max_weight as u16);
                    let w0 = w as f32;
                    let f = (tsdf0 as f32 * (1.0 / super::TSDF_SCALE) * w0 + obs) / (w0 + 1.0);
                    let want_f = super::round_to_i16(f * super::TSDF_SCALE);
                    let (mut tsdf, mut weight) = (tsdf0, w);
                    let changed = super::fuse_voxel(&mut tsdf, &mut weight, obs, max_weight);
                    assert_eq!(weight as u16, want_w, "w {w} cap {max_weight}");
                    assert_eq!(tsdf, want_f, "w {w} cap {max_weight} f {tsdf0} obs {obs}");
                    assert_eq!(changed, (tsdf, weight) != (tsdf0, w));
                }
            }
        }
    }

    /// The AVX2 kernel (where the CPU has it; called directly and through
    /// the dispatch) gives bit for bit the voxels and the change count of
    /// the per-voxel kernel, for blocks cut by the image border, the camera
    /// plane, surfaces, edges, no-return carving, saturated weights and the
    /// grid's edge.
    #[test]
    fn avx2_kernel_equals_the_per_voxel_kernel() {
        use super::{Block, Kernel};
        use crate::volume::Voxel;
        use nbv_core::nalgebra::Vector3;
        let (w, h) = (64usize, 48usize);
        let mut bits = crate::test_rng(0x2545_f491_4f6c_dd1d);
        let mut rnd = move || (bits() >> 11) as f64 / (1u64 << 53) as f64;
        let mut depth = vec![0f32; w * h];
        let mut edge = vec![0u8; w * h + super::EDGE_PAD];
        for (d, e) in depth.iter_mut().zip(edge.iter_mut()) {
            let r = rnd();
            *d = if r < 0.1 {
                0.0
            } else if r < 0.2 {
                -(0.5 + rnd() as f32)
            } else {
                0.3 + rnd() as f32
            };
            *e = (rnd() < 0.2) as u8;
        }
        let mut changed = 0;
        let mut vectored = 0;
        for case in 0..400 {
            let a = rnd() * std::f64::consts::TAU;
            let (c, s) = (a.cos() as f32, a.sin() as f32);
            let vs = 0.01 + 0.03 * rnd() as f32;
            let k = Kernel {
                depth: &depth,
                edge: &edge,
                width: w,
                height: h,
                fx: 50.0,
                fy: 50.0,
                cx: 31.5,
                cy: 23.5,
                trunc: 0.03,
                max_weight: 1 + (case % 5) as u8,
                step: [
                    Vector3::new(c, 0.0, s) * vs,
                    Vector3::new(0.0, 1.0, 0.0) * vs,
                    Vector3::new(-s, 0.0, c) * vs,
                ],
            };
            let base = Vector3::new(
                (rnd() - 0.5) as f32 * 0.8,
                (rnd() - 0.5) as f32 * 0.6,
                (rnd() * 1.2 - 0.1) as f32,
            );
            let ext = if case % 7 == 0 {
                [1 + case % 8, 8, 1 + (case / 8) % 8]
            } else {
                [8, 8, 8]
            };
            let mut block = Block::EMPTY;
            for i in 0..crate::volume::BLOCK_VOXELS {
                if rnd() < 0.7 {
                    block.set(
                        i,
                        Voxel {
                            tsdf: ((rnd() * 2.0 - 1.0) * 32767.0) as i16,
                            weight: (rnd() * 6.0) as u8,
                        },
                    );
                }
            }
            let mut fast = block.clone();
            #[cfg(target_arch = "x86_64")]
            let mut vector = block.clone();
            let n_ref = super::update_block_reference(&mut block, &k, base, ext);
            let n_fast = super::update_block(&mut fast, &k, base, ext);
            assert_eq!(n_fast, n_ref, "case {case}");
            assert!(fast == block, "case {case}");
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: AVX2 is present; the images have the kernel's sizes.
                let n = unsafe { super::avx2::update_block(&mut vector, &k, base, ext) };
                assert_eq!(n, n_ref, "case {case}");
                assert!(vector == block, "case {case}");
                vectored += 1;
            }
            changed += n_ref;
        }
        assert!(changed > 10_000, "only {changed} voxels changed");
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            assert_eq!(vectored, 400);
        }
    }

    /// Band marking: the AVX2 row marker marks exactly the blocks the
    /// per-pixel marker marks, for rows with holes, carve-only pixels,
    /// rays leaving the grid and lengths that are not multiples of 8.
    #[test]
    fn vector_band_marking_equals_the_per_pixel_marking() {
        use super::BandMarker;
        use nbv_core::nalgebra::Vector3;
        use std::sync::atomic::{AtomicU8, Ordering};
        let mut bits = crate::test_rng(0x9e37_79b9_7f4a_7c15);
        let mut rnd = move || (bits() >> 11) as f32 / (1u64 << 53) as f32;
        let bd = [12usize, 10, 7];
        let nb = bd[0] * bd[1] * bd[2];
        let mut total = 0;
        for case in 0..200 {
            let len = 1 + (case * 37) % 203;
            let mut depth = vec![0f32; len];
            let mut smooth = 0.5 + 3.0 * rnd();
            for d in depth.iter_mut() {
                smooth = (smooth + (rnd() - 0.5) * 0.05).clamp(0.3, 4.0);
                let r = rnd();
                *d = if r < 0.1 {
                    0.0
                } else if r < 0.15 {
                    -smooth
                } else if r < 0.2 {
                    0.3 + 3.0 * rnd()
                } else {
                    smooth
                };
            }
            let fresh = || (0..nb).map(|_| AtomicU8::new(0)).collect::<Vec<_>>();
            let (a, b) = (fresh(), fresh());
            let make = |marks| BandMarker {
                marks,
                cam_b: Vector3::new(6.0, -1.0 + 2.0 * case as f32 / 200.0, 3.5),
                du: Vector3::new(0.05, 0.004, -0.002),
                pad: 0.0625,
                trunc: 0.033 / 0.088,
                n: [bd[0] as f32, bd[1] as f32, bd[2] as f32],
                sy: bd[0],
                sz: bd[0] * bd[1],
            };
            let row0 = Vector3::new(-3.0 + 0.5 * rnd(), -1.0 + 2.0 * rnd(), 1.0);
            make(&a).mark_pixels(&depth, row0, 0);
            make(&b).mark_row(&depth, row0);
            let got = |m: &[AtomicU8]| -> Vec<u8> {
                m.iter().map(|x| x.load(Ordering::Relaxed)).collect()
            };
            assert_eq!(got(&a), got(&b), "case {case}");
            total += got(&a).iter().filter(|&&x| x != 0).count();
        }
        assert!(total > 1000, "only {total} blocks marked");
    }

    /// Edge marking (an interior loop without border cases) equals the
    /// per-pixel definition: a surface pixel with a missing, non-positive or
    /// more than `trunc` deeper or shallower 4-neighbour (a neighbour
    /// outside the image counts as the pixel itself), at widths and heights
    /// from 1 up.
    #[test]
    fn edge_marking_equals_the_per_pixel_definition() {
        let mut next = crate::test_rng(0x5eed_0ed9e);
        for (w, h) in [(1, 1), (1, 5), (2, 3), (3, 2), (7, 4), (64, 9), (640, 3)] {
            let depth: Vec<f32> = (0..w * h)
                .map(|_| match next() % 7 {
                    0 => 0.0,
                    1 => -1.0,
                    k => 1.0 + 0.02 * k as f32 + (next() % 100) as f32 * 1e-4,
                })
                .collect();
            let trunc = 0.03;
            let mut edge = vec![7u8; 3];
            super::mark_edges(&depth, w, h, trunc, &mut edge);
            assert_eq!(edge.len(), w * h + super::EDGE_PAD);
            assert!(edge[w * h..].iter().all(|&e| e == 0));
            for v in 0..h {
                for u in 0..w {
                    let d = depth[v * w + u];
                    let at = |uu: isize, vv: isize| {
                        if uu < 0 || vv < 0 || uu >= w as isize || vv >= h as isize {
                            d
                        } else {
                            depth[vv as usize * w + uu as usize]
                        }
                    };
                    let (ui, vi) = (u as isize, v as isize);
                    let jump = [
                        at(ui - 1, vi),
                        at(ui + 1, vi),
                        at(ui, vi - 1),
                        at(ui, vi + 1),
                    ]
                    .iter()
                    .any(|&n| n <= 0.0 || (n - d).abs() > trunc);
                    let want = (d > 0.0 && jump) as u8;
                    assert_eq!(edge[v * w + u], want, "{w} x {h}, pixel ({u}, {v})");
                }
            }
        }
    }

    /// The effective depth of every kind of raw value.
    #[test]
    fn effective_depth_of_every_kind_of_value() {
        let eff = |d: f32| super::effective_depth(d, 0.5, 3.5, -2.0);
        assert_eq!(eff(1.25), (1.25, true));
        assert_eq!(eff(0.5), (0.5, true));
        assert_eq!(eff(3.5), (3.5, true));
        assert_eq!(eff(0.25), (0.0, false)); // a return nearer than min_r
        for d in [0.0, -1.0, 3.75, f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
            assert_eq!(eff(d), (-2.0, false), "{d}"); // no return
        }
    }

    /// The free-space path (blocks wholly in front of every surface get
    /// `f_obs = 1` without projecting their voxels) gives bit for bit the
    /// map of the projecting kernel, also with no-return carving and after
    /// the weights saturate.
    #[test]
    fn free_space_path_equals_the_projecting_kernel() {
        let b = Aabb::new(Point3::new(-0.5, -1.6, -0.1), Point3::new(2.6, 1.6, 1.2)).unwrap();
        let mut cfg = TsdfConfig::with_bounds(b, 0.02, 3.0);
        cfg.max_weight = 4.0;
        cfg.carve_no_return = Some(1.5);
        let mut fast = TsdfVolume::new(cfg.clone()).unwrap();
        let mut slow = TsdfVolume::new(cfg).unwrap();
        slow.scratch.no_free_path = true;
        let mut used = 0;
        for i in 0..8 {
            let f = frame(look(
                Point3::new(-0.2, -0.1 * i as f64, 0.6),
                -0.2 + 0.06 * i as f64,
            ));
            let a = fast.integrate(&f).unwrap();
            let free = |m: &TsdfVolume| m.scratch.touched_free.iter().filter(|&&f| f).count();
            used += free(&fast);
            let s = slow.integrate(&f).unwrap();
            slow.scratch.no_free_path = true;
            assert_eq!(a.updated_voxels, s.updated_voxels, "frame {i}");
            assert_eq!(free(&slow), 0);
        }
        assert!(
            used > 100,
            "the free-space path was taken for only {used} blocks"
        );
        assert!(fast == slow, "the two maps differ");
        fast.check_summaries().unwrap();
    }
}
