//! The sparse block volume: layout, voxel access and the `VolumeMap` impl.
//!
//! See the crate docs for the layout and why it was chosen.

use crate::config::TsdfConfig;
use crate::error::TsdfError;
use nbv_core::nalgebra::{Point3, Vector3};
use nbv_core::{
    Aabb, DepthFrame, Fusion, GroundMapParams, GroundMaps, IntegrationStats, MapError, Ray, RayHit,
    RobotRegions, StopRule, VolumeMap, VoxelGrid, VoxelState,
};

/// Voxels along each edge of a block (8; a block is 8 x 8 x 8 voxels).
pub const BLOCK_SIDE: usize = 8;
pub(crate) const BLOCK_SHIFT: usize = 3;
pub(crate) const BLOCK_MASK: usize = BLOCK_SIDE - 1;
/// Blocks along each edge of a super-block.
pub(crate) const SUPER_SIDE: usize = 4;
/// log2 of the voxels along a super-block edge (32).
pub(crate) const SUPER_SHIFT: usize = 5;
/// Voxels per block.
pub(crate) const BLOCK_VOXELS: usize = BLOCK_SIDE * BLOCK_SIDE * BLOCK_SIDE;
/// Index value of an unallocated block.
pub(crate) const NO_BLOCK: u32 = u32::MAX;
/// Summary bit: the block holds at least one unknown voxel (inside the grid).
pub(crate) const HAS_UNKNOWN: u8 = 1;
/// Summary bit: the block holds at least one occupied voxel.
pub(crate) const HAS_OCCUPIED: u8 = 2;
/// Scale of the quantised TSDF value: `f = q / TSDF_SCALE`, `f` in `[-1, 1]`.
pub(crate) const TSDF_SCALE: f32 = 32767.0;

/// One voxel, by value: the TSDF value as a fraction of the truncation
/// distance, quantised to `i16` (`f = tsdf / 32767`, in `[-1, 1]`), and the
/// weight (number of observations, capped at [`TsdfConfig::max_weight`],
/// at most 255). The volume does not store `Voxel`s: its blocks keep the
/// two fields in separate arrays (3 bytes per voxel, see the crate docs);
/// this is the view that [`TsdfVolume::voxel`] returns and
/// [`TsdfVolume::set_voxel`] takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Voxel {
    /// Quantised TSDF value, `f * 32767`.
    pub tsdf: i16,
    /// Weight; 0 = unknown. One byte: weights saturate at 255 at most.
    pub weight: u8,
}

impl Voxel {
    /// The TSDF value as a fraction of the truncation distance, `[-1, 1]`.
    #[inline]
    pub fn value(&self) -> f32 {
        self.tsdf as f32 * (1.0 / TSDF_SCALE)
    }

    /// KinFu state of the voxel.
    #[inline]
    pub fn state(&self) -> VoxelState {
        if self.weight == 0 {
            VoxelState::Unknown
        } else if self.tsdf < 0 {
            VoxelState::Occupied
        } else {
            VoxelState::Empty
        }
    }
}

/// A dense block of 8 x 8 x 8 voxels as a struct of arrays (1536 bytes, 3
/// per voxel): voxel `(x, y, z)` of the block is entry
/// [`voxel_linear`]`(x, y, z) = (z * 8 + y) * 8 + x` of both arrays.
#[derive(Clone, PartialEq, Eq)]
pub(crate) struct Block {
    /// Quantised TSDF values (see [`Voxel::tsdf`]).
    pub(crate) tsdf: [i16; BLOCK_VOXELS],
    /// Weights; 0 = unknown (see [`Voxel::weight`]).
    pub(crate) weight: [u8; BLOCK_VOXELS],
}

impl Block {
    /// An all-unknown block.
    pub(crate) const EMPTY: Block = Block {
        tsdf: [0; BLOCK_VOXELS],
        weight: [0; BLOCK_VOXELS],
    };

    /// A new boxed all-unknown block.
    #[inline]
    pub(crate) fn boxed() -> Box<Block> {
        Box::new(Self::EMPTY)
    }

    /// Voxel `i` (a [`voxel_linear`] index) by value.
    #[inline]
    pub(crate) fn get(&self, i: usize) -> Voxel {
        Voxel {
            tsdf: self.tsdf[i],
            weight: self.weight[i],
        }
    }

    /// Stores voxel `i` (a [`voxel_linear`] index).
    #[inline]
    pub(crate) fn set(&mut self, i: usize, v: Voxel) {
        self.tsdf[i] = v.tsdf;
        self.weight[i] = v.weight;
    }

    /// Whether voxel `i` has been observed (`w > 0`).
    #[inline]
    pub(crate) fn is_observed(&self, i: usize) -> bool {
        self.weight[i] > 0
    }
}

/// A TSDF volume with KinFu semantics over a box: a sparse set of dense
/// 8 x 8 x 8 voxel blocks (see the crate docs). Implements
/// [`nbv_core::VolumeMap`] (overriding every provided method with a scan
/// that skips whole blocks) and [`nbv_core::Fusion`].
#[derive(Clone)]
pub struct TsdfVolume {
    pub(crate) cfg: TsdfConfig,
    /// World coordinates of the grid's lower corner (= `cfg.bounds.min`).
    pub(crate) origin: Vector3<f64>,
    /// Voxels along x, y, z.
    pub(crate) dims: [usize; 3],
    /// Blocks along x, y, z.
    pub(crate) bdims: [usize; 3],
    /// Block coordinate -> slot in `blocks`, or `NO_BLOCK`.
    pub(crate) index: Vec<u32>,
    /// Block coordinate -> `HAS_UNKNOWN | HAS_OCCUPIED` bits.
    pub(crate) summary: Vec<u8>,
    /// Block coordinate -> the summary of its eight 4^3-voxel sub-blocks:
    /// bit `sz * 4 + sy * 2 + sx` of the low byte when the sub-block holds
    /// unknown voxels, of the high byte when it holds occupied ones (a
    /// third level of empty-space skipping, inside blocks).
    pub(crate) sub_summary: Vec<u16>,
    /// Super-blocks of 4 x 4 x 4 blocks (32^3 voxels): the OR of their
    /// blocks' summaries, for a second level of empty-space skipping.
    pub(crate) super_summary: Vec<u8>,
    /// Super-blocks along x, y, z.
    pub(crate) sdims: [usize; 3],
    /// Allocated blocks. Boxed so that growing the vector moves pointers,
    /// not 1.5 KiB blocks (no transient doubling of the map's memory).
    #[allow(clippy::vec_box)]
    pub(crate) blocks: Vec<Box<Block>>,
    /// Block coordinate (linear) of each slot.
    pub(crate) block_coord: Vec<u32>,
    /// Per slot, bit [`cell_bit`]`(x, y, z)` set when the 2^3-voxel cell of
    /// the block's voxel `(x, y, z)` holds an occupied voxel: the
    /// granularity of the depth renderer's range map. Per slot, not per
    /// block coordinate, so that unknown space costs nothing.
    pub(crate) occupied_cells: Vec<u64>,
    /// The distance field of module `distance`, computed on the first cast
    /// after a change and cleared by every change.
    pub(crate) distance: std::sync::OnceLock<Vec<u8>>,
    /// The same field to the nearest block that is not wholly empty
    /// (occupied or unknown voxels): the jumps of `StopRule::OccupiedOrUnknown`.
    pub(crate) stop_distance: std::sync::OnceLock<Vec<u8>>,
    /// Per block coordinate, whether the block holds an empty voxel (module
    /// `stopped`), computed on first use after a change and cleared by
    /// every change.
    pub(crate) free_blocks: std::sync::OnceLock<Vec<bool>>,
    /// Integration scratch, reused between frames.
    pub(crate) scratch: crate::scratch::IntegrateScratch,
}

impl TsdfVolume {
    /// An empty (all unknown) volume. Errors on an invalid configuration.
    pub fn new(cfg: TsdfConfig) -> Result<Self, TsdfError> {
        cfg.validate()?;
        let e = cfg.bounds.extent();
        let mut dims = [0usize; 3];
        let mut bdims = [0usize; 3];
        let mut voxels: u128 = 1;
        let mut nblocks: u128 = 1;
        for a in 0..3 {
            let n = (e[a] / cfg.voxel_size - 1e-9).ceil().max(1.0);
            if n > 1e9 {
                return Err(TsdfError::TooLarge {
                    voxels: u128::MAX,
                    blocks: u128::MAX,
                    max_blocks: MAX_BLOCKS,
                });
            }
            dims[a] = n as usize;
            bdims[a] = dims[a].div_ceil(BLOCK_SIDE);
            voxels *= dims[a] as u128;
            nblocks *= bdims[a] as u128;
        }
        if nblocks > MAX_BLOCKS {
            return Err(TsdfError::TooLarge {
                voxels,
                blocks: nblocks,
                max_blocks: MAX_BLOCKS,
            });
        }
        let n = nblocks as usize;
        let sdims = [
            bdims[0].div_ceil(SUPER_SIDE),
            bdims[1].div_ceil(SUPER_SIDE),
            bdims[2].div_ceil(SUPER_SIDE),
        ];
        Ok(Self {
            super_summary: vec![HAS_UNKNOWN; sdims[0] * sdims[1] * sdims[2]],
            sub_summary: vec![SUB_ALL_UNKNOWN; n],
            occupied_cells: Vec::new(),
            sdims,
            origin: cfg.bounds.min.coords,
            cfg,
            dims,
            bdims,
            index: vec![NO_BLOCK; n],
            summary: vec![HAS_UNKNOWN; n],
            blocks: Vec::new(),
            distance: std::sync::OnceLock::new(),
            stop_distance: std::sync::OnceLock::new(),
            free_blocks: std::sync::OnceLock::new(),
            block_coord: Vec::new(),
            scratch: Default::default(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &TsdfConfig {
        &self.cfg
    }

    /// Voxels along x, y and z.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// Number of allocated blocks.
    pub fn allocated_blocks(&self) -> usize {
        self.blocks.len()
    }

    /// Bytes used by the volume: the block index and summaries, the
    /// distance field when computed, the allocated blocks (1536 bytes each)
    /// and their bookkeeping (box pointers, block coordinates, cell masks).
    /// Not counted: the integration scratch and the allocator's overhead.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of::<Self>()
            + self.index.capacity() * 4
            + self.summary.capacity()
            + self.super_summary.capacity()
            + self.sub_summary.capacity() * 2
            + self.distance.get().map_or(0, |d| d.capacity())
            + self.stop_distance.get().map_or(0, |d| d.capacity())
            + self.free_blocks.get().map_or(0, |d| d.capacity())
            + self.blocks.capacity() * std::mem::size_of::<Box<Block>>()
            + self.blocks.len() * std::mem::size_of::<Block>()
            + self.block_coord.capacity() * 4
            + self.occupied_cells.capacity() * 8
    }

    /// Number of observed voxels (`w > 0`).
    pub fn observed_voxels(&self) -> usize {
        self.blocks
            .iter()
            .map(|b| b.weight.iter().filter(|&&w| w > 0).count())
            .sum()
    }

    /// Number of occupied voxels (`w > 0`, `f < 0`).
    pub fn occupied_voxels(&self) -> usize {
        self.blocks
            .iter()
            .map(|b| {
                b.weight
                    .iter()
                    .zip(&b.tsdf)
                    .filter(|&(&w, &f)| w > 0 && f < 0)
                    .count()
            })
            .sum()
    }

    /// The voxel at integer grid coordinates, `None` outside the grid.
    /// An unallocated block reads as the default (unknown) voxel.
    #[inline]
    pub fn voxel(&self, i: i64, j: i64, k: i64) -> Option<Voxel> {
        if i < 0
            || j < 0
            || k < 0
            || i as usize >= self.dims[0]
            || j as usize >= self.dims[1]
            || k as usize >= self.dims[2]
        {
            return None;
        }
        Some(self.voxel_in_grid(i as usize, j as usize, k as usize))
    }

    /// The voxel at in-grid coordinates (caller checks the range).
    #[inline]
    pub(crate) fn voxel_in_grid(&self, i: usize, j: usize, k: usize) -> Voxel {
        let b = self.block_linear(i >> BLOCK_SHIFT, j >> BLOCK_SHIFT, k >> BLOCK_SHIFT);
        let slot = self.index[b];
        if slot == NO_BLOCK {
            return Voxel::default();
        }
        self.blocks[slot as usize].get(voxel_linear(i & BLOCK_MASK, j & BLOCK_MASK, k & BLOCK_MASK))
    }

    /// Integer grid coordinates of the voxel containing `p` (may be outside
    /// the grid; `None` for NaN or absurdly far points).
    #[inline]
    pub fn voxel_of(&self, p: &Point3<f64>) -> Option<[i64; 3]> {
        let mut c = [0i64; 3];
        for a in 0..3 {
            let f = ((p[a] - self.origin[a]) / self.cfg.voxel_size).floor();
            if !f.is_finite() || f.abs() > 1e15 {
                return None;
            }
            c[a] = f as i64;
        }
        Some(c)
    }

    /// World coordinates of the centre of voxel `(i, j, k)`, metres.
    #[inline]
    pub fn voxel_center(&self, i: i64, j: i64, k: i64) -> Point3<f64> {
        let vs = self.cfg.voxel_size;
        Point3::new(
            self.origin.x + (i as f64 + 0.5) * vs,
            self.origin.y + (j as f64 + 0.5) * vs,
            self.origin.z + (k as f64 + 0.5) * vs,
        )
    }

    /// The TSDF value (metres, truncated) and weight of the voxel containing
    /// `p`; `None` outside the grid or unknown.
    pub fn tsdf_at(&self, p: &Point3<f64>) -> Option<(f64, f32)> {
        let c = self.voxel_of(p)?;
        let v = self.voxel(c[0], c[1], c[2])?;
        (v.weight > 0).then(|| (v.value() as f64 * self.cfg.truncation, v.weight as f32))
    }

    #[inline]
    pub(crate) fn block_linear(&self, bi: usize, bj: usize, bk: usize) -> usize {
        (bk * self.bdims[1] + bj) * self.bdims[0] + bi
    }

    /// Block coordinates of a linear block index.
    #[inline]
    pub(crate) fn block_coords(&self, b: usize) -> [usize; 3] {
        let bi = b % self.bdims[0];
        let r = b / self.bdims[0];
        [bi, r % self.bdims[1], r / self.bdims[1]]
    }

    /// Voxel extent of block `bc` inside the grid along each axis (1..=8).
    #[inline]
    pub(crate) fn block_extent(&self, bc: [usize; 3]) -> [usize; 3] {
        [
            (self.dims[0] - bc[0] * BLOCK_SIDE).min(BLOCK_SIDE),
            (self.dims[1] - bc[1] * BLOCK_SIDE).min(BLOCK_SIDE),
            (self.dims[2] - bc[2] * BLOCK_SIDE).min(BLOCK_SIDE),
        ]
    }

    /// Sets one voxel (for synthetic maps and tests), allocating its block
    /// and updating the block summary. Returns `false` (and changes nothing)
    /// outside the grid.
    pub fn set_voxel(&mut self, i: usize, j: usize, k: usize, v: Voxel) -> bool {
        if i >= self.dims[0] || j >= self.dims[1] || k >= self.dims[2] {
            return false;
        }
        let bc = [i >> BLOCK_SHIFT, j >> BLOCK_SHIFT, k >> BLOCK_SHIFT];
        let b = self.block_linear(bc[0], bc[1], bc[2]);
        if self.index[b] == NO_BLOCK {
            self.index[b] = self.blocks.len() as u32;
            self.blocks.push(Block::boxed());
            self.block_coord.push(b as u32);
            self.occupied_cells.push(0);
        }
        let ext = self.block_extent(bc);
        let block = &mut self.blocks[self.index[b] as usize];
        block.set(
            voxel_linear(i & BLOCK_MASK, j & BLOCK_MASK, k & BLOCK_MASK),
            v,
        );
        let sum = summarize(block, ext);
        self.set_summary(b, sum);
        self.distance = std::sync::OnceLock::new();
        self.stop_distance = std::sync::OnceLock::new();
        self.free_blocks = std::sync::OnceLock::new();
        self.update_super(bc);
        true
    }

    /// Stores the summaries of block `b` (linear block coordinate; the
    /// cell mask only when the block is allocated).
    #[inline]
    pub(crate) fn set_summary(&mut self, b: usize, s: BlockSummary) {
        self.summary[b] = s.flags;
        self.sub_summary[b] = s.sub;
        if let Some(c) = self.occupied_cells.get_mut(self.index[b] as usize) {
            *c = s.cells;
        }
    }

    /// Checks every summary against the voxels (tests): the per-coordinate
    /// summaries of allocated blocks are what [`summarize`] finds, those of
    /// unallocated ones all unknown, and the slot arrays line up.
    #[cfg(test)]
    pub(crate) fn check_summaries(&self) -> Result<(), String> {
        let slots = self.blocks.len();
        if self.block_coord.len() != slots || self.occupied_cells.len() != slots {
            return Err(format!(
                "{slots} blocks, {} coordinates, {} cell masks",
                self.block_coord.len(),
                self.occupied_cells.len()
            ));
        }
        for b in 0..self.index.len() {
            let slot = self.index[b];
            let got = BlockSummary {
                flags: self.summary[b],
                sub: self.sub_summary[b],
                cells: self.occupied_cells.get(slot as usize).copied().unwrap_or(0),
            };
            let want = if slot == NO_BLOCK {
                BlockSummary::UNKNOWN
            } else {
                if self.block_coord[slot as usize] as usize != b {
                    return Err(format!("slot {slot} of block {b} names another block"));
                }
                summarize(
                    &self.blocks[slot as usize],
                    self.block_extent(self.block_coords(b)),
                )
            };
            if got != want {
                return Err(format!("block {b}: stored {got:?}, voxels give {want:?}"));
            }
        }
        Ok(())
    }

    /// Recomputes the super-block summary that contains block `bc`.
    pub(crate) fn update_super(&mut self, bc: [usize; 3]) {
        let sc = [bc[0] / SUPER_SIDE, bc[1] / SUPER_SIDE, bc[2] / SUPER_SIDE];
        let mut s = 0u8;
        for bk in sc[2] * SUPER_SIDE..((sc[2] + 1) * SUPER_SIDE).min(self.bdims[2]) {
            for bj in sc[1] * SUPER_SIDE..((sc[1] + 1) * SUPER_SIDE).min(self.bdims[1]) {
                for bi in sc[0] * SUPER_SIDE..((sc[0] + 1) * SUPER_SIDE).min(self.bdims[0]) {
                    s |= self.summary[self.block_linear(bi, bj, bk)];
                }
            }
        }
        self.super_summary[(sc[2] * self.sdims[1] + sc[1]) * self.sdims[0] + sc[0]] = s;
    }

    /// The grid's box, world, metres.
    pub fn grid_bounds(&self) -> Aabb {
        let vs = self.cfg.voxel_size;
        let o = Point3::from(self.origin);
        Aabb {
            min: o,
            max: o + Vector3::new(
                self.dims[0] as f64 * vs,
                self.dims[1] as f64 * vs,
                self.dims[2] as f64 * vs,
            ),
        }
    }
}

/// A short description (configuration, dimensions, allocation), not the voxels.
impl std::fmt::Debug for TsdfVolume {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TsdfVolume")
            .field("cfg", &self.cfg)
            .field("dims", &self.dims)
            .field("allocated_blocks", &self.blocks.len())
            .field("memory_bytes", &self.memory_bytes())
            .finish()
    }
}

/// Two volumes are equal when their configuration and every voxel agree
/// (block allocation order included, which integration makes deterministic).
impl PartialEq for TsdfVolume {
    fn eq(&self, other: &Self) -> bool {
        self.cfg == other.cfg
            && self.dims == other.dims
            && self.index == other.index
            && self.summary == other.summary
            && self.super_summary == other.super_summary
            && self.sub_summary == other.sub_summary
            && self.occupied_cells == other.occupied_cells
            && self.block_coord == other.block_coord
            && self.blocks == other.blocks
    }
}

/// The largest number of blocks the `u32` index addresses (leaving `NO_BLOCK`).
const MAX_BLOCKS: u128 = (u32::MAX - 1) as u128;

/// Linear index of a voxel inside its block.
#[inline]
pub(crate) fn voxel_linear(x: usize, y: usize, z: usize) -> usize {
    (z * BLOCK_SIDE + y) * BLOCK_SIDE + x
}

/// The sub-block summary of an unallocated block.
pub(crate) const SUB_ALL_UNKNOWN: u16 = 0x00ff;

/// What [`summarize`] finds in a block: its summary bits, its sub-block
/// summary and its occupied-cell mask (see [`TsdfVolume::summary`],
/// [`TsdfVolume::sub_summary`] and [`TsdfVolume::occupied_cells`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct BlockSummary {
    pub flags: u8,
    pub sub: u16,
    pub cells: u64,
}

impl BlockSummary {
    /// The summary of an unallocated block (all unknown).
    pub const UNKNOWN: BlockSummary = BlockSummary {
        flags: HAS_UNKNOWN,
        sub: SUB_ALL_UNKNOWN,
        cells: 0,
    };
}

/// Bit of the 2^3-voxel cell holding voxel `(x, y, z)` of a block in
/// [`TsdfVolume::occupied_cells`].
#[inline]
pub(crate) fn cell_bit(x: usize, y: usize, z: usize) -> u32 {
    ((z >> 1) * 16 + (y >> 1) * 4 + (x >> 1)) as u32
}

/// The summaries of a block whose in-grid part is `ext` voxels per axis.
pub(crate) fn summarize(block: &Block, ext: [usize; 3]) -> BlockSummary {
    let mut sub = 0u16;
    let mut cells = 0u64;
    for z in 0..ext[2] {
        for y in 0..ext[1] {
            let start = voxel_linear(0, y, z);
            let row = start..start + ext[0];
            let base = (z >> 2) * 4 + (y >> 2) * 2;
            let cbase = cell_bit(0, y, z);
            let voxels = block.weight[row.clone()].iter().zip(&block.tsdf[row]);
            // Occupied voxels of the row, bit x.
            let mut occ = 0u32;
            for (x, (&w, &f)) in voxels.enumerate() {
                let bit = 1u16 << (base + (x >> 2));
                if w == 0 {
                    sub |= bit;
                } else if f < 0 {
                    occ |= 1 << x;
                }
            }
            // Voxel pairs to cells, voxel quadruples to sub-blocks.
            let pairs = (occ | occ >> 1) & 0x55;
            let quads = (pairs | pairs >> 2) & 0x11;
            sub |= (((quads & 1) | ((quads >> 4) & 1) << 1) as u16) << (base + 8);
            let mut c = 0u64;
            for x in 0..4 {
                c |= (((pairs >> (2 * x)) & 1) as u64) << x;
            }
            cells |= c << cbase;
        }
    }
    let mut flags = 0u8;
    if sub & 0x00ff != 0 {
        flags |= HAS_UNKNOWN;
    }
    if sub & 0xff00 != 0 {
        flags |= HAS_OCCUPIED;
    }
    BlockSummary { flags, sub, cells }
}

/// The derived maps are overridden with scans that read the block
/// summaries first; each gives what the provided method of
/// [`nbv_core::derived`] gives on the same voxels (tested in
/// `tests/derived.rs`).
impl VolumeMap for TsdfVolume {
    fn voxel_size(&self) -> f64 {
        self.cfg.voxel_size
    }

    /// The voxel grid's box (starts at the configured `bounds.min` and may
    /// overhang `bounds.max` by less than a voxel).
    fn bounds(&self) -> Aabb {
        self.grid_bounds()
    }

    fn state(&self, p: Point3<f64>) -> VoxelState {
        match self.voxel_of(&p).and_then(|c| self.voxel(c[0], c[1], c[2])) {
            Some(v) => v.state(),
            None => VoxelState::Unknown,
        }
    }

    fn cast(&self, ray: &Ray, max_range: f64, stop: &StopRule<'_>) -> RayHit {
        self.cast_ray(ray, max_range, stop)
    }

    fn voxel_dims(&self) -> [usize; 3] {
        self.dims
    }

    fn voxel_state(&self, v: [usize; 3]) -> VoxelState {
        if (0..3).any(|a| v[a] >= self.dims[a]) {
            return VoxelState::Unknown;
        }
        self.voxel_in_grid(v[0], v[1], v[2]).state()
    }

    fn ground_maps(
        &self,
        p: &GroundMapParams,
        regions: &RobotRegions,
    ) -> Result<GroundMaps, MapError> {
        self.ground_maps_impl(p, regions)
    }

    fn collision_grid(
        &self,
        p: &GroundMapParams,
        regions: &RobotRegions,
    ) -> Result<VoxelGrid, MapError> {
        self.collision_grid_impl(p, regions)
    }

    fn unknown_in_sphere(&self, center: Point3<f64>, radius: f64) -> usize {
        self.unknown_in_sphere_impl(center, radius)
    }

    /// One box per 8^3 block: the bounding box of the block's unknown
    /// voxels whose centres are inside the sphere and that a ray can enter
    /// (the traversal steps face to face:
    /// [`nbv_core::derived::RayEntry::FaceNeighbours`]), widened by 0.05
    /// voxel: the boxes of [`nbv_core::derived::unknown_cover`], also past
    /// its [`nbv_core::derived::MAX_COVER_VOXELS`] (where that function
    /// gives up and returns the sphere's cube).
    fn unknown_cover(&self, sphere: &nbv_core::Sphere, out: &mut Vec<nbv_core::Aabb>) {
        self.unknown_cover_impl(sphere, out)
    }

    fn stops_every_ray_within(
        &self,
        origin: Point3<f64>,
        center: Point3<f64>,
        radius: f64,
    ) -> bool {
        self.stops_every_ray_within_impl(origin, center, radius)
    }

    fn first_stopping_ball(
        &self,
        origin: Point3<f64>,
        dir: Vector3<f64>,
        chord: f64,
        step: f64,
        max: f64,
    ) -> Option<f64> {
        self.first_stopping_ball_impl(origin, dir, chord, step, max)
    }
}

impl Fusion for TsdfVolume {
    fn integrate(&mut self, frame: &DepthFrame) -> Result<IntegrationStats, MapError> {
        self.integrate_frame(frame)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The block and sub-block summaries against a count of each sub-block's
    /// in-grid voxels, on pseudo-random blocks cut by the grid's end.
    #[test]
    fn summaries_match_the_voxels_of_each_sub_block() {
        let mut next = crate::test_rng(0x2545_f491_4f6c_dd1d);
        for case in 0..200 {
            let mut block = Block::EMPTY;
            // Sparse or dense patterns of unknown, empty and occupied voxels.
            let density = case % 4;
            for i in 0..BLOCK_VOXELS {
                let r = next();
                if r % 4 < density as u64 {
                    let v = Voxel {
                        tsdf: if r & 16 == 0 { 100 } else { -100 },
                        weight: 1,
                    };
                    block.set(i, v);
                    assert_eq!(block.get(i), v);
                    assert!(block.is_observed(i));
                    assert_eq!(block.get(i).state(), v.state());
                }
            }
            let ext = [
                1 + (next() % 8) as usize,
                1 + (next() % 8) as usize,
                1 + (next() % 8) as usize,
            ];
            let ext = if case % 2 == 0 { [8, 8, 8] } else { ext };
            let got = summarize(&block, ext);
            let (mut want_s, mut want_sub, mut want_cells) = (0u8, 0u16, 0u64);
            for z in 0..ext[2] {
                for y in 0..ext[1] {
                    for x in 0..ext[0] {
                        let v = block.get(voxel_linear(x, y, z));
                        let bit = (z / 4) * 4 + (y / 4) * 2 + x / 4;
                        if v.weight == 0 {
                            want_s |= HAS_UNKNOWN;
                            want_sub |= 1 << bit;
                        } else if v.tsdf < 0 {
                            want_s |= HAS_OCCUPIED;
                            want_sub |= 1 << (8 + bit);
                            want_cells |= 1 << ((z / 2) * 16 + (y / 2) * 4 + x / 2);
                        }
                    }
                }
            }
            let want = BlockSummary {
                flags: want_s,
                sub: want_sub,
                cells: want_cells,
            };
            assert_eq!(got, want, "case {case}, ext {ext:?}");
        }
        let all_unknown = summarize(&Block::EMPTY, [8, 8, 8]);
        assert_eq!(std::mem::size_of::<Block>(), 3 * BLOCK_VOXELS);
        assert_eq!(all_unknown, BlockSummary::UNKNOWN);
    }
}
