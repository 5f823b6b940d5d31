//! The derived maps of M3D, written once from its voxel states: M2D and MU
//! (Section III-C; with [`GroundMaps::from_m2d_mu`] the frontier of eq. (7)
//! and M2D^e of Section III-E), the collision grid M'3D (Section III-E),
//! the number of unknown voxels in a sphere (Fig. 11) and the unknown
//! cover of the TARGET gain (Section III-D, eq. 10-11).
//!
//! These are the provided methods of [`VolumeMap`]: a map that answers
//! [`VolumeMap::voxel_state`] (or only [`VolumeMap::state`]) gets every
//! derived map from them. They read the map voxel by voxel, serially; a map
//! with a faster way (`nbv_tsdf::TsdfVolume` skips whole blocks) overrides
//! the trait methods, and its overrides must give what these functions give.
//!
//! # The voxel grid
//!
//! Voxel `(i, j, k)` of a map is the cube `bounds.min + [i, i+1) x [j, j+1)
//! x [k, k+1)` voxels of edge [`VolumeMap::voxel_size`], for `i <
//! dims[0]` and so on, with `dims` = [`VolumeMap::voxel_dims`] (the
//! bounds' extent rounded up to whole voxels). Its centre is
//! [`voxel_center`].
//!
//! # The rules
//!
//! A voxel belongs to a cell of a 2D map (or of M'3D) when its centre lies
//! in the cell ([`Grid2D::cell_of`], [`VoxelGrid::cell_of`]), and counts when
//! its centre's z lies in the closed `[z_min, z_max]`, or, occupied, in the
//! low-obstacle layer `[z_low, z_min)` ([`GroundMapParams::counts`]; the
//! layer is this crate's addition to the paper, see
//! [`GroundMapParams::z_low`]). The 2D maps cover the bounds' xy extent
//! from `bounds.min`, M'3D also `[z_bottom, z_max]` from
//! [`GroundMapParams::collision_floor`], with cells of
//! [`GroundMapParams::cell`]. Voxels that the
//! robot's regions free ([`RobotRegions::counts_as_empty`]) count as empty.
//! Then a 2D cell is set in M2D when a counted voxel above it is unknown or
//! occupied, and in MU when one is unknown and none is occupied; a cell of
//! M'3D is set when a counted voxel in it is unknown or occupied.

use crate::error::MapError;
use crate::geom::{Aabb, Sphere};
use crate::grid::{Grid2D, GroundMapParams, GroundMaps, VoxelGrid};
use crate::regions::RobotRegions;
use crate::traits::VolumeMap;
use crate::voxel::VoxelState;
use nalgebra::{Point2, Point3, Vector3};
use std::ops::Range;

/// The most cells a derived map may have (a 2D map, or M'3D): guards
/// against a tiny cell size. Larger maps are a [`MapError::Memory`].
pub const MAX_MAP_CELLS: usize = 200_000_000;

/// The most voxels [`ground_maps`] and [`collision_grid`] read one by one
/// (2^32); a larger map is a [`MapError::Memory`] and should override the
/// trait methods with a faster scan.
pub const MAX_SCANNED_VOXELS: u128 = 1 << 32;

/// The most voxels [`unknown_cover`] reads for one sphere (2^24); past it
/// the cover is the sphere's bounding cube grown by a voxel (correct, and
/// no help to the caller).
pub const MAX_COVER_VOXELS: u128 = 1 << 24;

/// Widening of each box of [`unknown_cover`], voxels (0.05): covers the
/// `f32` rounding of a traversal, which places a ray to about 1e-4 voxel.
pub const COVER_PAD: f64 = 0.05;

/// Edge of the voxel blocks of [`unknown_cover`], voxels (8): one box per
/// block, blocks aligned with voxel `(0, 0, 0)`.
pub const COVER_BLOCK: usize = 8;

/// Voxels along x, y and z of a grid over `bounds` with voxels of edge
/// `voxel`: the extent rounded up to whole voxels, at least 1 per axis
/// (the provided [`VolumeMap::voxel_dims`]).
pub fn grid_dims(bounds: &Aabb, voxel: f64) -> [usize; 3] {
    let e = bounds.extent();
    [0, 1, 2].map(|a| (e[a] / voxel - 1e-9).ceil().max(1.0) as usize)
}

/// Centre of voxel `v` of the grid that starts at `origin`, world, metres:
/// `origin + (v + 0.5) * voxel` per axis.
#[inline]
pub fn voxel_center(origin: &Point3<f64>, voxel: f64, v: [usize; 3]) -> Point3<f64> {
    Point3::new(
        origin.x + (v[0] as f64 + 0.5) * voxel,
        origin.y + (v[1] as f64 + 0.5) * voxel,
        origin.z + (v[2] as f64 + 0.5) * voxel,
    )
}

/// The voxels `0..n` along one axis whose centre `start + (i + 0.5) *
/// voxel` lies in the closed `[lo, hi]` (a contiguous range, empty when
/// none does).
pub fn center_range(start: f64, voxel: f64, n: usize, lo: f64, hi: f64) -> Range<usize> {
    let mut first = usize::MAX;
    let mut end = 0;
    for i in 0..n {
        let c = start + (i as f64 + 0.5) * voxel;
        if c >= lo && c <= hi {
            first = first.min(i);
            end = i + 1;
        }
    }
    if first == usize::MAX {
        0..0
    } else {
        first..end
    }
}

/// The checks every derived map makes first: the parameters
/// ([`GroundMapParams::validate`]), then the regions
/// ([`RobotRegions::validate`]), as [`MapError::InvalidParameter`].
pub fn check_inputs(p: &GroundMapParams, regions: &RobotRegions) -> Result<(), MapError> {
    p.validate()
        .map_err(|e| MapError::invalid_parameter_from("ground map parameters", e))?;
    regions
        .validate()
        .map_err(|e| MapError::invalid_parameter_from("robot regions", e))
}

/// Cells along x and y of the 2D maps over the xy extent of `bounds` at
/// cell `cell` (rounded up, at least 1); more than [`MAX_MAP_CELLS`] is a
/// [`MapError::Memory`].
pub fn plane_dims(bounds: &Aabb, cell: f64) -> Result<(usize, usize), MapError> {
    let e = bounds.extent();
    let w = (e.x / cell - 1e-9).ceil().max(1.0);
    let h = (e.y / cell - 1e-9).ceil().max(1.0);
    if w * h > MAX_MAP_CELLS as f64 {
        return Err(MapError::Memory(format!(
            "a ground map of {w} x {h} cells at cell size {cell} m is too large"
        )));
    }
    Ok((w as usize, h as usize))
}

/// Cells along x, y and z of M'3D over `bounds` and from
/// [`GroundMapParams::collision_floor`] to `z_max`; more than
/// [`MAX_MAP_CELLS`] is a [`MapError::Memory`].
pub fn collision_dims(bounds: &Aabb, p: &GroundMapParams) -> Result<[usize; 3], MapError> {
    let (w, h) = plane_dims(bounds, p.cell)?;
    let nz = ((p.z_max - p.collision_floor()) / p.cell - 1e-9)
        .ceil()
        .max(1.0) as usize;
    if w.saturating_mul(h).saturating_mul(nz) > MAX_MAP_CELLS {
        return Err(MapError::Memory(format!(
            "a collision grid of {w} x {h} x {nz} cells is too large"
        )));
    }
    Ok([w, h, nz])
}

/// Calls `f(centre, state)` for every voxel of `map` that counts
/// ([`GroundMapParams::counts`]) and that `regions` do not free, in the
/// order z, y, x (outermost first).
fn for_each_counted<M: VolumeMap + ?Sized>(
    map: &M,
    p: &GroundMapParams,
    regions: &RobotRegions,
    mut f: impl FnMut(Point3<f64>, VoxelState),
) -> Result<(), MapError> {
    let (origin, vs, dims) = (map.bounds().min, map.voxel_size(), map.voxel_dims());
    let zr = center_range(origin.z, vs, dims[2], p.z_bottom(), p.z_max);
    let n = dims[0] as u128 * dims[1] as u128 * zr.len() as u128;
    if n > MAX_SCANNED_VOXELS {
        return Err(MapError::Memory(format!(
            "{n} voxels to read one by one for a derived map; a map this large \
             must override the derived maps of VolumeMap"
        )));
    }
    for k in zr {
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                let s = map.voxel_state([i, j, k]);
                if s == VoxelState::Empty {
                    continue;
                }
                let c = voxel_center(&origin, vs, [i, j, k]);
                if !p.counts(c.z, s) {
                    continue;
                }
                if regions.counts_as_empty(&c, s == VoxelState::Unknown) {
                    continue;
                }
                f(c, s);
            }
        }
    }
    Ok(())
}

/// M2D, MU, their frontier and M2D^e from the voxel states (the provided
/// [`VolumeMap::ground_maps`]; rules in the [module docs](self)).
pub fn ground_maps<M: VolumeMap + ?Sized>(
    map: &M,
    p: &GroundMapParams,
    regions: &RobotRegions,
) -> Result<GroundMaps, MapError> {
    check_inputs(p, regions)?;
    let b = map.bounds();
    let (w, h) = plane_dims(&b, p.cell)?;
    let origin = Point2::new(b.min.x, b.min.y);
    let mut unknown = Grid2D::filled(origin, p.cell, w, h, false)
        .map_err(|e| MapError::invalid_parameter_from("ground map parameters", e))?;
    let mut occupied = Grid2D::like(&unknown, false);
    for_each_counted(map, p, regions, |c, s| {
        if let Some((a, b)) = unknown.cell_of(c.x, c.y) {
            let idx = b * w + a;
            match s {
                VoxelState::Unknown => unknown.data[idx] = true,
                _ => occupied.data[idx] = true,
            }
        }
    })?;
    let mut m2d = Grid2D::like(&unknown, false);
    let mut mu = Grid2D::like(&unknown, false);
    for idx in 0..w * h {
        m2d.data[idx] = unknown.data[idx] || occupied.data[idx];
        mu.data[idx] = unknown.data[idx] && !occupied.data[idx];
    }
    Ok(GroundMaps::from_m2d_mu(m2d, mu, p.dilation))
}

/// M'3D from the voxel states (the provided
/// [`VolumeMap::collision_grid`]; rules in the [module docs](self)).
pub fn collision_grid<M: VolumeMap + ?Sized>(
    map: &M,
    p: &GroundMapParams,
    regions: &RobotRegions,
) -> Result<VoxelGrid, MapError> {
    check_inputs(p, regions)?;
    let b = map.bounds();
    let dims = collision_dims(&b, p)?;
    let mut g = VoxelGrid::new(
        Point3::new(b.min.x, b.min.y, p.collision_floor()),
        p.cell,
        dims,
    )
    .map_err(|e| MapError::invalid_parameter_from("ground map parameters", e))?;
    for_each_counted(map, p, regions, |c, _| {
        if let Some([i, j, k]) = g.cell_of(&c) {
            g.set(i, j, k, true);
        }
    })?;
    Ok(g)
}

/// The voxel ranges along x, y and z whose centres lie within `m` of
/// `center` per axis (the sphere's bounding box).
fn sphere_ranges<M: VolumeMap + ?Sized>(
    map: &M,
    center: &Point3<f64>,
    m: f64,
) -> [Range<usize>; 3] {
    let (origin, vs, dims) = (map.bounds().min, map.voxel_size(), map.voxel_dims());
    [0, 1, 2].map(|a| center_range(origin[a], vs, dims[a], center[a] - m, center[a] + m))
}

/// Number of unknown voxels of the grid whose centre lies strictly inside
/// the sphere (`|c - center| < radius`; Fig. 11): the provided
/// [`VolumeMap::unknown_in_sphere`]. 0 for a non-finite centre or a radius
/// that is not finite and > 0.
pub fn unknown_in_sphere<M: VolumeMap + ?Sized>(
    map: &M,
    center: Point3<f64>,
    radius: f64,
) -> usize {
    if !(center.iter().all(|v| v.is_finite()) && radius.is_finite() && radius > 0.0) {
        return 0;
    }
    let (origin, vs) = (map.bounds().min, map.voxel_size());
    let [xr, yr, zr] = sphere_ranges(map, &center, radius + vs);
    let r2 = radius * radius;
    let mut n = 0;
    for k in zr {
        for j in yr.clone() {
            for i in xr.clone() {
                let c = voxel_center(&origin, vs, [i, j, k]);
                if (c - center).norm_squared() < r2
                    && map.voxel_state([i, j, k]) == VoxelState::Unknown
                {
                    n += 1;
                }
            }
        }
    }
    n
}

/// How a map's [`VolumeMap::cast`] enters a voxel, which decides which
/// unknown voxels [`unknown_cover`] may leave out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RayEntry {
    /// Nothing is known: every unknown voxel inside the sphere is covered
    /// (the provided [`VolumeMap::unknown_cover`]).
    Anywhere,
    /// The traversal steps from a voxel to a face-adjacent one (an exact
    /// voxel traversal, Amanatides and Woo 1987): an unknown voxel inside
    /// the sphere whose six face neighbours all stop rays (occupied, or
    /// unknown inside the sphere) cannot be entered and is left out.
    FaceNeighbours,
}

/// An inclusive box of voxel indices, `lo..=hi` per axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VoxelBox {
    /// First voxel along x, y, z.
    pub lo: [usize; 3],
    /// Last voxel along x, y, z (inclusive).
    pub hi: [usize; 3],
}

/// Merges each box into an earlier one when the two abut along `axis` and
/// have the same extents along the other axes (found by those extents):
/// the union is unchanged, the order deterministic.
pub fn merge_voxel_boxes(boxes: Vec<VoxelBox>, axis: usize) -> Vec<VoxelBox> {
    let mut out: Vec<VoxelBox> = Vec::with_capacity(boxes.len());
    // Candidates need not be adjacent in the list: look them up by their
    // extents across and the face they would meet.
    let mut open: std::collections::HashMap<([usize; 2], [usize; 2], usize), usize> =
        std::collections::HashMap::new();
    let others: Vec<usize> = (0..3).filter(|&a| a != axis).collect();
    let key = |bx: &VoxelBox, end: usize| {
        (
            [bx.lo[others[0]], bx.hi[others[0]]],
            [bx.lo[others[1]], bx.hi[others[1]]],
            end,
        )
    };
    for b in boxes {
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

/// The world boxes of voxel boxes of the grid at `origin`: each box's
/// voxel cubes widened by [`COVER_PAD`] voxel, appended to `out`.
pub fn voxel_boxes_to_world(
    origin: &Point3<f64>,
    voxel: f64,
    boxes: &[VoxelBox],
    out: &mut Vec<Aabb>,
) {
    let corner = |idx: [usize; 3], off: f64| {
        Point3::from(
            origin.coords
                + Vector3::new(
                    (idx[0] as f64 + off) * voxel,
                    (idx[1] as f64 + off) * voxel,
                    (idx[2] as f64 + off) * voxel,
                ),
        )
    };
    out.extend(boxes.iter().map(|b| Aabb {
        min: corner(b.lo, -COVER_PAD),
        max: corner(b.hi, 1.0 + COVER_PAD),
    }));
}

/// Whether a ray can enter the unknown voxel `v` (centre inside `sphere`)
/// from a face neighbour that does not stop it under
/// `OccupiedOrUnknownInside`: empty, unknown with its centre outside the
/// sphere, or outside the grid.
fn enterable<M: VolumeMap + ?Sized>(map: &M, v: [usize; 3], sphere: &Sphere) -> bool {
    let (origin, vs, dims) = (map.bounds().min, map.voxel_size(), map.voxel_dims());
    for a in 0..3 {
        for up in [false, true] {
            let mut n = v;
            if up {
                n[a] += 1;
                if n[a] >= dims[a] {
                    return true;
                }
            } else if n[a] == 0 {
                return true;
            } else {
                n[a] -= 1;
            }
            match map.voxel_state(n) {
                VoxelState::Empty => return true,
                VoxelState::Unknown if !sphere.contains(&voxel_center(&origin, vs, n)) => {
                    return true
                }
                _ => {}
            }
        }
    }
    false
}

/// The unknown cover of [`VolumeMap::unknown_cover`] from the voxel
/// states: per block of [`COVER_BLOCK`]^3 voxels, the voxel box around the
/// block's unknown voxels whose centre is inside the sphere (and, with
/// [`RayEntry::FaceNeighbours`], that a ray can enter), boxes that abut
/// merged along x, then y, then z ([`merge_voxel_boxes`]), each widened by
/// [`COVER_PAD`] voxel. `out` is cleared first; a degenerate sphere
/// (non-finite, radius not > 0) has no box. Past [`MAX_COVER_VOXELS`]
/// voxels in the sphere's bounding box the cover is that box grown by a
/// voxel.
pub fn unknown_cover<M: VolumeMap + ?Sized>(
    map: &M,
    sphere: &Sphere,
    entry: RayEntry,
    out: &mut Vec<Aabb>,
) {
    out.clear();
    let (c, r) = (sphere.center, sphere.radius);
    if !(c.iter().all(|v| v.is_finite()) && r.is_finite() && r > 0.0) {
        return;
    }
    let (origin, vs) = (map.bounds().min, map.voxel_size());
    let ranges = sphere_ranges(map, &c, r);
    if ranges.iter().any(|r| r.is_empty()) {
        return;
    }
    if ranges.iter().map(|r| r.len() as u128).product::<u128>() > MAX_COVER_VOXELS {
        let h = Vector3::repeat(r + vs);
        out.push(Aabb {
            min: c - h,
            max: c + h,
        });
        return;
    }
    let lo = ranges.clone().map(|r| r.start);
    let hi = ranges.map(|r| r.end - 1);
    let mut boxes = Vec::new();
    let (blo, bhi) = (lo.map(|v| v / COVER_BLOCK), hi.map(|v| v / COVER_BLOCK));
    for bk in blo[2]..=bhi[2] {
        for bj in blo[1]..=bhi[1] {
            for bi in blo[0]..=bhi[0] {
                let (mut mn, mut mx) = ([usize::MAX; 3], [0usize; 3]);
                let span = |b: usize, a: usize| {
                    (b * COVER_BLOCK).max(lo[a])..=((b + 1) * COVER_BLOCK - 1).min(hi[a])
                };
                for k in span(bk, 2) {
                    for j in span(bj, 1) {
                        for i in span(bi, 0) {
                            let v = [i, j, k];
                            if !sphere.contains(&voxel_center(&origin, vs, v))
                                || map.voxel_state(v) != VoxelState::Unknown
                                || (entry == RayEntry::FaceNeighbours && !enterable(map, v, sphere))
                            {
                                continue;
                            }
                            for a in 0..3 {
                                mn[a] = mn[a].min(v[a]);
                                mx[a] = mx[a].max(v[a]);
                            }
                        }
                    }
                }
                if mn[0] != usize::MAX {
                    boxes.push(VoxelBox { lo: mn, hi: mx });
                }
            }
        }
    }
    let boxes = merge_voxel_boxes(merge_voxel_boxes(merge_voxel_boxes(boxes, 0), 1), 2);
    voxel_boxes_to_world(&origin, vs, &boxes, out);
}

#[cfg(test)]
mod tests;
