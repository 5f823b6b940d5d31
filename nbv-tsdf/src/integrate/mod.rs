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
//!
//! | part | what |
//! |---|---|
//! | this module | the driver: one function per step of a frame (preprocess, frustum, select, allocate, update, release, summaries) |
//! | `depth` | effective depth, edges, depth tiles |
//! | `select` | the two block selections: full carving (tiles) and band (`band`) |
//! | `band` | band mode's per-pixel block marking (AVX2) |
//! | `kernel` | the per-block update (AVX2) and the free-space shortcut (hot kernels) |
//! | `crate::scratch` | the per-frame buffers, reused |

mod band;
mod depth;
mod kernel;
mod select;
#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests;

use crate::scratch::IntegrateScratch;
use crate::volume::{summarize, BlockSummary, TsdfVolume, BLOCK_SIDE, NO_BLOCK, SUPER_SIDE};
use kernel::{update_block, update_free_block, Kernel};
use nbv_core::geom::isometry_is_finite;
use nbv_core::nalgebra::{Matrix3, Point3, Vector3};
use nbv_core::{DepthFrame, IntegrationStats, MapError};
use rayon::prelude::*;

/// Side of a depth tile used to cull blocks, pixels.
const TILE: usize = 16;

/// The frame's camera as the steps need it: world -> camera rotation and
/// translation (`f64`), and the frame.
struct View<'a> {
    frame: &'a DepthFrame,
    r_cw: Matrix3<f64>,
    t_cw: Vector3<f64>,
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
        let mut scratch = std::mem::take(&mut self.scratch);
        // Every path from here changes the map (or leaves it as it was).
        self.distance = std::sync::OnceLock::new();
        self.stop_distance = std::sync::OnceLock::new();
        self.free_blocks = std::sync::OnceLock::new();
        let stats = self.integrate_with(frame, &mut scratch);
        self.scratch = scratch;
        Ok(stats)
    }

    /// The steps of one frame, with the scratch taken out of the volume.
    fn integrate_with(
        &mut self,
        frame: &DepthFrame,
        scratch: &mut IntegrateScratch,
    ) -> IntegrationStats {
        let Some((valid, far)) = self.preprocess(frame, scratch) else {
            return IntegrationStats::default();
        };
        let cam = frame.pose.inverse();
        let view = View {
            frame,
            r_cw: cam.rotation.to_rotation_matrix().into_inner(),
            t_cw: cam.translation.vector,
        };
        let Some(brange) = self.frustum_blocks(frame, far) else {
            return IntegrationStats {
                valid_pixels: valid,
                updated_voxels: 0,
            };
        };
        if self.cfg.carve_free_space {
            self.select_carve(&view, brange, scratch);
        } else {
            self.select_band(&view, scratch);
        }
        let first_new = self.allocate_touched(scratch);
        let updated = self.update_touched(&view, scratch);
        self.release_unobserved(first_new);
        self.update_touched_supers(&scratch.touched);
        IntegrationStats {
            valid_pixels: valid,
            updated_voxels: updated,
        }
    }

    /// Effective depth, edges and (full carving) depth tiles of `frame`
    /// into `scratch`. Returns the valid pixels and the deepest effective
    /// depth, or `None` when the frame has nothing to integrate.
    fn preprocess(
        &self,
        frame: &DepthFrame,
        scratch: &mut IntegrateScratch,
    ) -> Option<(usize, f32)> {
        let intr = &frame.intrinsics;
        let (w, h) = (intr.width, intr.height);
        let carve = if self.cfg.carve_free_space {
            self.cfg.carve_no_return.map(|r| -(r as f32))
        } else {
            None
        };
        let (min_r, max_r) = (intr.min_range as f32, intr.max_range as f32);
        let (valid, far) = depth::effective_depths(
            &frame.image.data,
            w,
            (min_r, max_r, carve.unwrap_or(0.0)),
            &mut scratch.depth,
        );
        if valid == 0 && carve.is_none() {
            return None;
        }
        let trunc = self.cfg.truncation as f32;
        depth::mark_edges(&scratch.depth, w, h, trunc, &mut scratch.edge);
        scratch.tiles.clear();
        scratch.tile_full.clear();
        if self.cfg.carve_free_space {
            depth::depth_tiles(
                &scratch.depth,
                w,
                h,
                &mut scratch.tiles,
                &mut scratch.tile_full,
            );
        }
        Some((valid, far))
    }

    /// The blocks inside the frustum's box (depth `far` plus the
    /// truncation), grown by one block, per axis; `None` when the box misses
    /// the grid.
    fn frustum_blocks(&self, frame: &DepthFrame, far: f32) -> Option<[(usize, usize); 3]> {
        let intr = &frame.intrinsics;
        let (w, h) = (intr.width, intr.height);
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
        let bsize = self.cfg.voxel_size * BLOCK_SIDE as f64;
        let mut brange = [(0usize, 0usize); 3];
        for a in 0..3 {
            let b0 = ((lo[a] - self.origin[a]) / bsize - 1.0).floor();
            let b1 = ((hi[a] - self.origin[a]) / bsize + 1.0).floor();
            let n = self.bdims[a] as f64;
            if b1 < 0.0 || b0 >= n {
                return None;
            }
            brange[a] = (b0.max(0.0) as usize, (b1.min(n - 1.0)) as usize);
        }
        Some(brange)
    }

    /// Allocates the touched blocks that have none yet, in ascending order,
    /// and maps slots to touched blocks (`slot_mark`, `slot_free`). Returns
    /// the first new slot.
    fn allocate_touched(&mut self, scratch: &mut IntegrateScratch) -> usize {
        let first_new = self.blocks.len();
        for &b in &scratch.touched {
            if self.index[b] == NO_BLOCK {
                self.index[b] = self.blocks.len() as u32;
                self.blocks.push(crate::volume::Block::boxed());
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
        first_new
    }

    /// Updates every touched block in parallel, one task per block (the
    /// kernel, or the free-space shortcut), and stores their summaries.
    /// Returns the voxels that changed.
    fn update_touched(&mut self, view: &View<'_>, scratch: &IntegrateScratch) -> usize {
        let intr = &view.frame.intrinsics;
        let vs = self.cfg.voxel_size;
        let rf = view.r_cw.cast::<f32>();
        let kernel = Kernel {
            depth: &scratch.depth,
            edge: &scratch.edge,
            width: intr.width,
            height: intr.height,
            fx: intr.fx as f32,
            fy: intr.fy as f32,
            cx: intr.cx as f32,
            cy: intr.cy as f32,
            trunc: self.cfg.truncation as f32,
            max_weight: self.cfg.max_weight.round() as u8,
            step: [
                rf.column(0) * vs as f32,
                rf.column(1) * vs as f32,
                rf.column(2) * vs as f32,
            ],
        };
        let (dims, bdims, origin) = (self.dims, self.bdims, self.origin);
        let (r_cw, t_cw) = (view.r_cw, view.t_cw);
        let marks = &scratch.slot_mark;
        let frees = &scratch.slot_free;
        let results: Vec<(u32, BlockSummary, u32)> = self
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
        updated
    }

    /// Frees the blocks allocated for this frame (slots `first_new..`) that
    /// received no observation, keeping the others in slot order.
    fn release_unobserved(&mut self, first_new: usize) {
        if self.blocks.len() <= first_new {
            return;
        }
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
                self.set_summary(b, BlockSummary::UNKNOWN);
            }
        }
        self.blocks.truncate(keep);
        self.block_coord.truncate(keep);
        self.occupied_cells.truncate(keep);
    }

    /// Super-block summaries of every touched block (ascending, so runs of
    /// the same super-block are updated once).
    fn update_touched_supers(&mut self, touched: &[usize]) {
        let mut last_super = usize::MAX;
        for &b in touched {
            let bc = self.block_coords(b);
            let sl = (bc[2] / SUPER_SIDE * self.sdims[1] + bc[1] / SUPER_SIDE) * self.sdims[0]
                + bc[0] / SUPER_SIDE;
            if sl != last_super {
                self.update_super(bc);
                last_super = sl;
            }
        }
    }
}
