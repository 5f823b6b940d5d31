//! # nbv-tsdf
//!
//! M3D of the paper (Section III): a truncated signed distance function
//! (TSDF) volume that depth frames are fused into, with KinFu semantics
//! (Section III-D): a voxel holds a TSDF value `f` and a weight `w`; it is
//! *unknown* when `w = 0`, *occupied* when `w > 0` and `f < 0`, and *empty*
//! otherwise. [`TsdfVolume`] implements [`nbv_core::VolumeMap`] and
//! [`nbv_core::Fusion`].
//!
//! What the crate provides:
//!
//! * integration ([`nbv_core::Fusion::integrate`], module `integrate`): projective,
//!   voxel-centric fusion as in KinFu and Open3D, with *full carving*: every
//!   voxel between the camera and a measured surface becomes empty, not only
//!   the truncation band, which is what makes unknown space visible to the
//!   planner. Optional carving for pixels with no return
//!   ([`TsdfConfig::carve_no_return`]). Parallel over blocks with rayon; the
//!   result does not depend on the number of threads (each voxel is updated
//!   by exactly one task per frame, in a fixed order).
//! * ray casting ([`nbv_core::VolumeMap::cast`], module `cast`) with the three
//!   stop rules of eq. (10) and block-level empty-space skipping, and depth
//!   rendering of the fused surface with zero-crossing interpolation
//!   ([`TsdfVolume::render_depth`]).
//! * the derived maps of Section III-C and III-E (module `ground`): M2D, MU,
//!   their frontier (eq. 7), M2D^e, the collision grid M'3D, and the number of
//!   unknown voxels in a sphere (the Fig. 11 metric), and the unknown cover
//!   of the TARGET gain (module `cover`): fast overrides of the provided
//!   methods of [`nbv_core::VolumeMap`] that read the block summaries first,
//!   and give what the provided versions ([`nbv_core::derived`]) give.
//! * meshing by surface nets with an optional crop and a binary PLY writer
//!   (module `mesh`).
//! * saving and loading the map ([`TsdfVolume::save`], [`TsdfVolume::load`],
//!   module [`file`](mod@file)): a versioned binary file with a CRC-32; every bad file
//!   is a typed error naming it.
//! * export as an OctoMap binary tree `.bt` ([`TsdfVolume::write_octomap`],
//!   module [`octomap`]): occupied and free voxels at the map's resolution.
//!
//! ## Memory layout
//!
//! The volume is a sparse set of dense blocks of 8 x 8 x 8 voxels
//! ([`BLOCK_SIDE`]). A dense `u32` index over the block grid of the bounds
//! maps each block coordinate to a slot in a vector of boxed blocks or to
//! "not allocated"; a dense `u8` summary per block coordinate says whether the
//! block holds unknown voxels and whether it holds occupied voxels (an
//! unallocated block is all unknown), and a dense `u16` says the same of
//! each of its eight 4^3-voxel sub-blocks. Unknown space therefore costs 7
//! bytes per 512 voxels; observed space costs 3 bytes per voxel, and each
//! allocated block 20 bytes of bookkeeping (its box pointer, its block
//! coordinate and a `u64` mask of its 2^3-voxel cells that hold occupied
//! voxels, the depth renderer's range-map grain). A block is
//! a struct of arrays (512 `i16` TSDF values, then 512 `u8` weights: 1536
//! bytes, no padding): the TSDF value is stored as an `i16` fraction of the
//! truncation distance (a resolution of `truncation / 32767`, about 1
//! micrometre at the default 3 cm) and the weight as a `u8` observation
//! count, so weights saturate at 255 at most ([`TsdfConfig::max_weight`] is
//! validated to `1..=255`; KinFu's default cap, 128, is the default). All
//! arithmetic (fusion, marching, interpolation) is done in `f32`; [`Voxel`]
//! is the by-value view of one voxel. The quantised value and the one-byte
//! weight are why the reference map (6 x 5 x 1.5 m at 1.1 cm, 34 M voxels)
//! fits in 112 MB even when every block of it has been observed (a 4-byte
//! `i16` + `u16` layout needed 147 MB, 8-byte `f32` pairs would need
//! 290 MB), and the apartment (10 x 10 x 2.5 m, 188 M voxels) in 205 MB
//! when 34.5 % of its blocks have been observed (measured with
//! [`TsdfVolume::memory_bytes`]; both are tests).
//!
//! The summary arrays are what `cast` reads first: a ray skips a whole
//! super-block (35 cm at the default voxel size), block (8.8 cm) or
//! sub-block (4.4 cm) when it cannot stop it (no
//! occupied voxel under [`nbv_core::StopRule::Occupied`]; all empty under
//! `OccupiedOrUnknown`; no occupied voxel and either all empty or away from
//! every sphere under `OccupiedOrUnknownInside`). A `u8` distance field over
//! blocks (Chebyshev distance to the nearest block with an occupied voxel,
//! one byte per block coordinate, computed on the first cast after a change:
//! 5.6 ms for the reference map) lets rays under the two rules that see
//! through unknown space cross up to 29 blocks at a time.
//!
//! ## Thread safety
//!
//! Every query (`state`, `cast`, `render_depth`, `ground_maps`,
//! `collision_grid`, `unknown_in_sphere`, `mesh`) takes `&self` and may be
//! called from many threads at once. `integrate` takes `&mut self`.
//!
//! ## Example
//!
#![doc = include_str!("../README.md")]
#![cfg_attr(not(test), deny(clippy::unwrap_used))]

mod cast;
mod config;
mod cover;
mod distance;
mod error;
pub mod file;
mod footprint;
mod ground;
mod integrate;
mod mesh;
pub mod octomap;
#[cfg(test)]
mod reference;
mod render;
mod scratch;
mod stopped;
mod traverse;
mod volume;

pub use config::TsdfConfig;
pub use error::TsdfError;
pub use mesh::{Crop, Mesh};
pub use volume::{TsdfVolume, Voxel, BLOCK_SIDE};

/// A xorshift64 generator for the unit tests' random cases (deterministic
/// for a seed).
#[cfg(test)]
pub(crate) fn test_rng(mut seed: u64) -> impl FnMut() -> u64 {
    move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    }
}
