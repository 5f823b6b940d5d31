//! Where the unknown voxels of a sphere are that a ray can stop at: one
//! tight box per 8^3 block ([`nbv_core::VolumeMap::unknown_cover`]), so
//! that a TARGET gain casts only the rays that can score (Section III-D,
//! eq. 10). Unknown voxels that a ray cannot enter (all six face
//! neighbours occupied or themselves unknown inside the sphere, such as
//! the unseen inside of an object) are left out. The boxes are those of
//! [`nbv_core::derived::unknown_cover`] with
//! [`nbv_core::derived::RayEntry::FaceNeighbours`] (the same blocks, rules
//! and merging); this version skips the blocks whose summary holds no
//! unknown voxel and works on the blocks in parallel.

use crate::volume::{voxel_linear, TsdfVolume, BLOCK_SHIFT, BLOCK_SIDE, HAS_UNKNOWN, NO_BLOCK};
use nbv_core::derived::{merge_voxel_boxes as merge, voxel_boxes_to_world, VoxelBox};
use nbv_core::nalgebra::Point3;
use nbv_core::{Aabb, Sphere};
use rayon::prelude::*;

impl TsdfVolume {
    pub(crate) fn unknown_cover_impl(&self, sphere: &Sphere, out: &mut Vec<Aabb>) {
        out.clear();
        let (c, r) = (sphere.center, sphere.radius);
        if !(c.iter().all(|v| v.is_finite()) && r.is_finite() && r > 0.0) {
            return;
        }
        // Voxels whose centre may be inside: inclusive index range per axis.
        let mut lo = [0usize; 3];
        let mut hi = [0usize; 3];
        for a in 0..3 {
            let range = self.closed_range(a, c[a] - r, c[a] + r);
            if range.is_empty() {
                return;
            }
            (lo[a], hi[a]) = (range.start, range.end - 1);
        }
        let blo = lo.map(|v| v >> BLOCK_SHIFT);
        let bhi = hi.map(|v| v >> BLOCK_SHIFT);
        let mut blocks = Vec::new();
        for bk in blo[2]..=bhi[2] {
            for bj in blo[1]..=bhi[1] {
                for bi in blo[0]..=bhi[0] {
                    blocks.push([bi, bj, bk]);
                }
            }
        }
        let boxes: Vec<VoxelBox> = blocks
            .par_iter()
            .filter_map(|&bc| self.block_cover(bc, lo, hi, sphere))
            .collect();
        // Fewer boxes, the same union: boxes that abut along x (then y,
        // then z) with equal extents across are one box.
        let boxes = merge(merge(merge(boxes, 0), 1), 2);
        voxel_boxes_to_world(&Point3::from(self.origin), self.cfg.voxel_size, &boxes, out);
    }

    /// Whether a ray can reach the voxel `v` (unknown, centre inside
    /// `sphere`) without having stopped before: the traversal steps across
    /// one face at a time, so the voxel before `v` is a face neighbour, and
    /// it must be one that does not stop a ray under
    /// `OccupiedOrUnknownInside`: empty, unknown with its centre outside
    /// the sphere, or outside the grid (where the ray enters it). The other
    /// way to stop in `v`, starting inside it, scores a distance of 0.
    fn enterable(&self, v: [usize; 3], sphere: &Sphere) -> bool {
        for a in 0..3 {
            for up in [false, true] {
                let mut n = v.map(|x| x as i64);
                n[a] += if up { 1 } else { -1 };
                let Some(vox) = self.voxel(n[0], n[1], n[2]) else {
                    return true;
                };
                if vox.weight == 0 {
                    if !sphere.contains(&self.voxel_center(n[0], n[1], n[2])) {
                        return true;
                    }
                } else if vox.tsdf >= 0 {
                    return true;
                }
            }
        }
        false
    }

    /// The voxel box around the unknown voxels of block `bc` (within the
    /// voxel ranges `lo..=hi`) whose centres are inside `sphere` and that a
    /// ray can enter ([`Self::enterable`]).
    fn block_cover(
        &self,
        bc: [usize; 3],
        lo: [usize; 3],
        hi: [usize; 3],
        sphere: &Sphere,
    ) -> Option<VoxelBox> {
        let bl = self.block_linear(bc[0], bc[1], bc[2]);
        if self.summary[bl] & HAS_UNKNOWN == 0 {
            return None;
        }
        let slot = self.index[bl];
        let block = (slot != NO_BLOCK).then(|| &self.blocks[slot as usize]);
        let mut mn = [usize::MAX; 3];
        let mut mx = [0usize; 3];
        let base = bc.map(|v| v * BLOCK_SIDE);
        for k in base[2].max(lo[2])..=(base[2] + BLOCK_SIDE - 1).min(hi[2]) {
            for j in base[1].max(lo[1])..=(base[1] + BLOCK_SIDE - 1).min(hi[1]) {
                for i in base[0].max(lo[0])..=(base[0] + BLOCK_SIDE - 1).min(hi[0]) {
                    // The stop rule's test.
                    if !sphere.contains(&self.voxel_center(i as i64, j as i64, k as i64)) {
                        continue;
                    }
                    let unknown = match block {
                        None => true,
                        Some(b) => {
                            !b.is_observed(voxel_linear(i - base[0], j - base[1], k - base[2]))
                        }
                    };
                    if unknown && self.enterable([i, j, k], sphere) {
                        for (a, v) in [i, j, k].into_iter().enumerate() {
                            mn[a] = mn[a].min(v);
                            mx[a] = mx[a].max(v);
                        }
                    }
                }
            }
        }
        (mn[0] != usize::MAX).then_some(VoxelBox { lo: mn, hi: mx })
    }
}
