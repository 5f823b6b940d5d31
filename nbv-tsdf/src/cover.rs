//! Where the unknown voxels of a sphere are that a ray can stop at: one
//! tight box per 8^3 block ([`nbv_core::VolumeMap::unknown_cover`]), so
//! that a TARGET gain casts only the rays that can score (Section III-D,
//! eq. 10). Unknown voxels that a ray cannot enter (all six face
//! neighbours occupied or themselves unknown inside the sphere, such as
//! the unseen inside of an object) are left out.

use crate::volume::{voxel_linear, TsdfVolume, BLOCK_SHIFT, BLOCK_SIDE, HAS_UNKNOWN, NO_BLOCK};
use nbv_core::nalgebra::{Point3, Vector3};
use nbv_core::{Aabb, Sphere};
use rayon::prelude::*;

/// Widening of each box, voxels: covers the `f32` rounding of the
/// traversal, which places a ray to about 1e-4 voxel.
const COVER_PAD: f64 = 0.05;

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
        let vs = self.cfg.voxel_size;
        let corner = |idx: [usize; 3], off: f64| {
            Point3::from(
                self.origin
                    + Vector3::new(
                        (idx[0] as f64 + off) * vs,
                        (idx[1] as f64 + off) * vs,
                        (idx[2] as f64 + off) * vs,
                    ),
            )
        };
        out.extend(boxes.iter().map(|b| Aabb {
            min: corner(b.lo, -COVER_PAD),
            max: corner(b.hi, 1.0 + COVER_PAD),
        }));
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

/// An inclusive box of voxel indices.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct VoxelBox {
    lo: [usize; 3],
    hi: [usize; 3],
}

/// Merges each box into an earlier one when the two abut along `axis` and
/// have the same extents along the other axes (found by those extents);
/// the union is unchanged and the order deterministic.
fn merge(boxes: Vec<VoxelBox>, axis: usize) -> Vec<VoxelBox> {
    let mut out: Vec<VoxelBox> = Vec::with_capacity(boxes.len());
    // Candidates need not be adjacent in the list: look them up by their
    // extents across and the face they would meet.
    let mut open: std::collections::HashMap<([usize; 2], [usize; 2], usize), usize> =
        std::collections::HashMap::new();
    for b in boxes {
        let others: Vec<usize> = (0..3).filter(|&a| a != axis).collect();
        let key = |bx: &VoxelBox, end: usize| {
            (
                [bx.lo[others[0]], bx.hi[others[0]]],
                [bx.lo[others[1]], bx.hi[others[1]]],
                end,
            )
        };
        if let Some(&i) = open.get(&key(&b, b.lo[axis])) {
            let prev = out[i];
            open.remove(&key(&prev, prev.hi[axis] + 1));
            out[i].hi[axis] = b.hi[axis];
            open.insert(key(&out[i], out[i].hi[axis] + 1), i);
        } else {
            out.push(b);
            open.insert(key(&b, b.hi[axis] + 1), out.len() - 1);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vb(lo: [usize; 3], hi: [usize; 3]) -> VoxelBox {
        VoxelBox { lo, hi }
    }

    #[test]
    fn merging_keeps_the_union_and_joins_only_exact_neighbours() {
        let boxes = vec![
            vb([0, 0, 0], [7, 7, 7]),
            vb([8, 0, 0], [15, 7, 7]),
            vb([16, 0, 0], [20, 7, 7]), // abuts: joins the row
            vb([24, 0, 0], [31, 7, 7]), // a gap: stays
            vb([0, 8, 0], [7, 15, 7]),
            vb([8, 8, 0], [15, 14, 7]), // other y extent: stays
        ];
        let x = merge(boxes.clone(), 0);
        assert_eq!(
            x,
            vec![
                vb([0, 0, 0], [20, 7, 7]),
                vb([24, 0, 0], [31, 7, 7]),
                vb([0, 8, 0], [7, 15, 7]),
                vb([8, 8, 0], [15, 14, 7]),
            ]
        );
        let xy = merge(x, 1);
        assert_eq!(
            xy.len(),
            4,
            "no two boxes share x and z extents and abut in y"
        );
        let col = merge(vec![vb([0, 0, 0], [7, 7, 7]), vb([0, 8, 0], [7, 15, 7])], 1);
        assert_eq!(col, vec![vb([0, 0, 0], [7, 15, 7])]);
        let stack = merge(vec![vb([0, 0, 0], [7, 7, 7]), vb([0, 0, 8], [7, 7, 15])], 2);
        assert_eq!(stack, vec![vb([0, 0, 0], [7, 7, 15])]);
        // The union, voxel by voxel.
        let inside = |bs: &[VoxelBox], p: [usize; 3]| {
            bs.iter()
                .any(|b| (0..3).all(|a| b.lo[a] <= p[a] && p[a] <= b.hi[a]))
        };
        let merged = merge(merge(merge(boxes.clone(), 0), 1), 2);
        for x in 0..34 {
            for y in 0..17 {
                for z in 0..9 {
                    assert_eq!(inside(&boxes, [x, y, z]), inside(&merged, [x, y, z]));
                }
            }
        }
    }
}
