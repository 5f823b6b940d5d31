//! The integrator's per-frame scratch buffers (module `integrate`),
//! reused between frames so that a frame allocates nothing once the map has
//! seen one of its size. Its own module so that the volume, which owns
//! one, and the integrator, which fills it, do not import each other.

use std::sync::atomic::AtomicU8;

/// Per-frame scratch of the integrator (reused between frames).
#[derive(Debug, Default)]
pub(crate) struct IntegrateScratch {
    /// Effective depth: `> 0` surface z-depth, `< 0` carve-only up to `-value`, `0` nothing.
    pub(crate) depth: Vec<f32>,
    /// Per pixel: 1 when the surface pixel lies on a depth discontinuity
    /// (a 4-neighbour without a surface or deeper/shallower by more than the
    /// truncation); such pixels carve but write no negative values.
    pub(crate) edge: Vec<u8>,
    /// Per tile: (min surface depth, max surface depth, max effective depth).
    pub(crate) tiles: Vec<[f32; 3]>,
    /// Per tile: every pixel has a surface depth (`> 0`).
    pub(crate) tile_full: Vec<bool>,
    /// Slot -> 1 when the block lies wholly in carved free space this
    /// frame (every voxel gets `f_obs = 1`; see `update_free_block`).
    pub(crate) slot_free: Vec<u8>,
    /// Linear indices of the blocks to update this frame, ascending.
    pub(crate) touched: Vec<usize>,
    /// Tests only: update every block with the projecting kernel.
    pub(crate) no_free_path: bool,
    /// Per entry of `touched`: wholly in carved free space.
    pub(crate) touched_free: Vec<bool>,
    /// Slot -> block linear index if touched this frame, else `NO_BLOCK`.
    pub(crate) slot_mark: Vec<u32>,
    /// Band mode: per block of the grid, whether a pixel's band touches it.
    pub(crate) marks: Vec<AtomicU8>,
}

impl Clone for IntegrateScratch {
    fn clone(&self) -> Self {
        // Scratch holds no state between frames.
        Self::default()
    }
}
