//! Depth rendering of the fused surface (KinFu's ray caster).
//!
//! [`TsdfVolume::render_depth`] first projects the 2^3-voxel cells that
//! hold occupied voxels (the per-block masks that integration keeps, see
//! `TsdfVolume::occupied_cells`) onto 2 x 2 pixel tiles: a range map, as
//! in Open3D, at a finer grain than Open3D's 8 x 8 blocks. Each tile keeps
//! the nearest camera z-depth of the camera-frame boxes of the cells whose
//! image footprints cover it. No occupied voxel that a ray of the tile
//! meets lies before that depth, so each ray starts there: on the Open3D
//! peer's scene a ray starts about 4 voxels before its surface (19 with
//! 4^3 sub-blocks on 8 x 8 tiles, and a 640 x 480 image took 25 to 28 ms
//! instead of 19 to 21 ms).
//!
//! The ray is then marched with a traversal of its own that stops at the
//! first occupied voxel only: Amanatides-Woo steps in grid units (`f32`)
//! through the 4^3 sub-blocks while they hold no occupied voxel (across
//! the block distance field's cube of blocks without occupied voxels where
//! there is one), and through the voxels of those that do. Every plane's
//! crossing time comes from one formula, whichever level steps across it,
//! and the cell a march starts in is the one whose planes bracket its
//! start, so a ray started anywhere before its first occupied voxel meets
//! the voxels that one started at the camera meets:
//! [`TsdfVolume::surface_along`] is that march from the camera, and the
//! image equals it (tested).
//!
//! The zero crossing of the trilinearly interpolated TSDF near the entry
//! into the first occupied voxel comes from one sample half a voxel past
//! the entry: its value and its slope along the ray give one Newton step
//! (exact where the field is linear along the ray, as before a plane). On
//! the Open3D peer's scene 97 % of the rays keep that step; the others
//! (a field that does not fall along the ray there, or a step of more than
//! a voxel) bracket the crossing with samples half a voxel apart and
//! interpolate linearly between them, as Open3D does. The one-sample rule
//! renders 15 % faster; against analytic depth its RMS error is the
//! bracket's on a plane and within 0.03 voxel of it on a sphere and on box
//! faces, at 1 to 5 cm voxels (tested: under half a voxel RMS, except on
//! the faces of a box only 8 to 12 voxels across, at 5 cm: one voxel).
//! The samples are taken in grid units without `floor` (coordinates are
//! checked to be `>= 0` first, so truncation is the floor) and read the
//! eight voxels from one block when they share it.

use crate::traverse::{per_axis, sub_bit, Scaled, SUB_SHIFT, SUB_SIDE};
use crate::volume::{voxel_linear, TsdfVolume, BLOCK_MASK, BLOCK_SHIFT, BLOCK_SIDE, NO_BLOCK};
use nbv_core::nalgebra::{Isometry3, Point3, Vector3};
use nbv_core::{CameraIntrinsics, DepthImage, Ray};
use rayon::prelude::*;

/// Side of the range map's pixel tiles.
const RANGE_TILE: usize = 2;

/// Blocks per task of the range map (each task fills a map of its own).
const RANGE_MAP_CHUNK: usize = 4096;

/// Voxels along the edge of a range-map cell (see
/// `TsdfVolume::occupied_cells`).
const CELL_SIDE: usize = 2;

/// How far before its tile's range-map depth a ray starts, voxels: covers
/// the rounding of the depth and of the grid-unit ray parameter.
const START_MARGIN: f32 = 0.25;

/// The renderer's rays: plane times `p / d - o / d` (see module `traverse`).
type GridRay = crate::traverse::GridRay<Scaled>;

/// Trilinear blend of the 8 corner values of a cell (corner `c` at offset
/// `(c & 1, c >> 1 & 1, c >> 2 & 1)`) at the fractions `fr` along x, y, z.
#[inline(always)]
fn trilinear(vals: &[f32; 8], fr: [f32; 3]) -> f32 {
    // The slope is not used and compiles away.
    trilinear_slope(vals, fr, [0.0; 3]).0
}

/// [`trilinear`] and the blend's derivative along the unit grid direction
/// `d` (value units per voxel).
#[inline(always)]
fn trilinear_slope(vals: &[f32; 8], fr: [f32; 3], d: [f32; 3]) -> (f32, f32) {
    let lerp = |a: f32, b: f32, t: f32| a + (b - a) * t;
    let x00 = lerp(vals[0], vals[1], fr[0]);
    let x10 = lerp(vals[2], vals[3], fr[0]);
    let x01 = lerp(vals[4], vals[5], fr[0]);
    let x11 = lerp(vals[6], vals[7], fr[0]);
    let (y0, y1) = (lerp(x00, x10, fr[1]), lerp(x01, x11, fr[1]));
    let f = lerp(y0, y1, fr[2]);
    let gx = lerp(
        lerp(vals[1] - vals[0], vals[3] - vals[2], fr[1]),
        lerp(vals[5] - vals[4], vals[7] - vals[6], fr[1]),
        fr[2],
    );
    let gy = lerp(x10 - x00, x11 - x01, fr[2]);
    let gz = y1 - y0;
    (f, gx * d[0] + gy * d[1] + gz * d[2])
}

/// Where [`TsdfVolume::first_occupied`] is: the ray parameter `t`
/// (voxels), the voxel `idx` holding it and its sub-block `s`; `entry` is
/// the axis across which the ray entered the sub-block at `t`, or 3 while
/// `idx` is the voxel holding `t`; `bl` is the block of `s` (`usize::MAX`
/// before the first) and `occ` the block's occupied sub-blocks.
struct Walk {
    t: f32,
    idx: [i32; 3],
    s: [i32; 3],
    entry: usize,
    bl: usize,
    occ: u16,
}

/// What bounds a [`Walk`]: the grid's voxels and sub-blocks along each
/// axis, whether the ray moves up each axis (1) or not (0), the range
/// (voxels) and the ray's exit from the grid.
struct Limits {
    dims: [i32; 3],
    sub_dims: [i32; 3],
    up: [i32; 3],
    tmax: f32,
    t_out: f32,
}

impl TsdfVolume {
    /// Trilinearly interpolated TSDF value (fraction of the truncation, in
    /// `[-1, 1]`) at a world point; `None` when one of the 8 surrounding
    /// voxel centres is unknown or outside the grid.
    pub fn interpolate(&self, p: &Point3<f64>) -> Option<f32> {
        let vs = self.cfg.voxel_size;
        let g = (p.coords - self.origin) / vs;
        let base = [
            (g.x - 0.5).floor(),
            (g.y - 0.5).floor(),
            (g.z - 0.5).floor(),
        ];
        if !base.iter().all(|b| b.is_finite()) {
            return None;
        }
        let fr = [
            (g.x - 0.5 - base[0]) as f32,
            (g.y - 0.5 - base[1]) as f32,
            (g.z - 0.5 - base[2]) as f32,
        ];
        let (i, j, k) = (base[0] as i64, base[1] as i64, base[2] as i64);
        let mut vals = [0f32; 8];
        let m = BLOCK_MASK as i64;
        let in_grid = i >= 0
            && j >= 0
            && k >= 0
            && ((i + 1) as usize) < self.dims[0]
            && ((j + 1) as usize) < self.dims[1]
            && ((k + 1) as usize) < self.dims[2];
        if in_grid && (i & m) < m && (j & m) < m && (k & m) < m {
            // All 8 corners in one block: one lookup.
            let (iu, ju, ku) = (i as usize, j as usize, k as usize);
            let b = self.block_linear(iu >> BLOCK_SHIFT, ju >> BLOCK_SHIFT, ku >> BLOCK_SHIFT);
            let slot = self.index[b];
            if slot == NO_BLOCK {
                return None;
            }
            let block = &self.blocks[slot as usize];
            let l0 = voxel_linear(iu & BLOCK_MASK, ju & BLOCK_MASK, ku & BLOCK_MASK);
            for (c, val) in vals.iter_mut().enumerate() {
                let off = (c & 1)
                    + ((c >> 1) & 1) * BLOCK_SIDE
                    + ((c >> 2) & 1) * BLOCK_SIDE * BLOCK_SIDE;
                let v = block.get(l0 + off);
                if v.weight == 0 {
                    return None;
                }
                *val = v.value();
            }
        } else {
            for (c, val) in vals.iter_mut().enumerate() {
                let (dx, dy, dz) = ((c & 1) as i64, ((c >> 1) & 1) as i64, ((c >> 2) & 1) as i64);
                let v = self.voxel(i + dx, j + dy, k + dz)?;
                if v.weight == 0 {
                    return None;
                }
                *val = v.value();
            }
        }
        Some(trilinear(&vals, fr))
    }

    /// Renders a z-depth image (metres; 0 = no surface) of the fused surface
    /// seen from camera pose `pose` (`W_T_C`, optical frame) with intrinsics
    /// `intr`, up to `intr.max_range`. Parallel over rows; thread-safe.
    ///
    /// Like Open3D's range map, the 2^3-voxel cells holding occupied voxels
    /// are first projected onto 2 x 2 pixel tiles; each ray starts at the
    /// nearest z-depth of its tile's cells, since no occupied voxel lies
    /// before it, and marches to its first occupied voxel (see the module
    /// docs). The image is the one a march from the camera gives
    /// (tested against [`TsdfVolume::surface_along`]).
    pub fn render_depth(&self, pose: &Isometry3<f64>, intr: &CameraIntrinsics) -> DepthImage {
        let (w, h) = (intr.width, intr.height);
        let mut img = DepthImage {
            width: w,
            height: h,
            data: vec![0.0; w * h],
        };
        if w == 0 || h == 0 || !nbv_core::geom::isometry_is_finite(pose) {
            return img;
        }
        let near = self.range_map(pose, intr);
        let tw = w.div_ceil(RANGE_TILE);
        let origin = self.grid_point(&Point3::from(pose.translation.vector));
        let inv_vs = 1.0 / self.cfg.voxel_size;
        // `pixel_ray`'s x per column (its y depends on the row only).
        let xs: Vec<f64> = (0..w).map(|u| intr.pixel_ray(u, 0).x).collect();
        // The world direction of pixel (u, v) is `R (x_u, y_v, 1) / norm`,
        // computed as `R_0 x_u + (R_1 y_v + R_2)` with the row's part once
        // per row (3 % of the rendering time against rotating each
        // direction by the quaternion).
        let rot = pose.rotation.to_rotation_matrix();
        let rm = rot.matrix();
        img.data.par_chunks_mut(w).enumerate().for_each(|(v, row)| {
            let tiles = &near[(v / RANGE_TILE) * tw..(v / RANGE_TILE + 1) * tw];
            let y = intr.pixel_ray(0, v).y;
            let row_part = rm.column(1) * y + rm.column(2);
            for (u, out) in row.iter_mut().enumerate() {
                let z0 = tiles[u / RANGE_TILE];
                if z0 == f32::INFINITY || z0 as f64 > intr.max_range {
                    continue; // no occupied cell projects here
                }
                let dc = Vector3::new(xs[u], y, 1.0); // = intr.pixel_ray(u, v)
                let norm = dc.norm();
                let dir = (rm.column(0) * xs[u] + row_part) * (1.0 / norm);
                let ray = GridRay::new(origin, [dir.x as f32, dir.y as f32, dir.z as f32]);
                let t0 = ((z0 as f64 * norm * inv_vs) as f32 - START_MARGIN).max(0.0);
                if let Some(t) = self.surface_grid(&ray, t0, intr.max_range * norm) {
                    *out = (t / norm) as f32;
                }
            }
        });
        img
    }

    /// Per [`RANGE_TILE`]-pixel square tile, the nearest camera z-depth
    /// (metres) of the 2^3-voxel cells that hold occupied voxels and whose
    /// boxes project onto it (0 where such a box reaches behind the
    /// camera's plane), infinity where none projects. Parallel over chunks
    /// of blocks; the chunks' maps are merged by `min`, so the map does not
    /// depend on the number of threads.
    fn range_map(&self, pose: &Isometry3<f64>, intr: &CameraIntrinsics) -> Vec<f32> {
        let (w, h) = (intr.width, intr.height);
        let (tw, th) = (w.div_ceil(RANGE_TILE), h.div_ceil(RANGE_TILE));
        let cam = pose.inverse();
        let rot = cam.rotation.to_rotation_matrix();
        let m = rot.matrix();
        let vs = self.cfg.voxel_size;
        let bsize = vs * BLOCK_SIDE as f64;
        let csize = vs * CELL_SIDE as f64;
        // Half-extents of the camera-frame boxes around a cell and a block.
        let l1 = Vector3::from_fn(|r, _| m[(r, 0)].abs() + m[(r, 1)].abs() + m[(r, 2)].abs());
        let (chalf, bhalf) = (l1 * (0.5 * csize), l1 * (0.5 * bsize));
        // Camera-frame offsets of the cell centres (bit `cell_bit`) and of
        // the block centre from the block's lower corner.
        let offsets: [Vector3<f64>; 64] = std::array::from_fn(|bit| {
            let s = |k: usize| (((bit >> (2 * k)) & 3) as f64 + 0.5) * csize;
            rot * Vector3::new(s(0), s(1), s(2))
        });
        let bcentre = rot * Vector3::repeat(0.5 * bsize);
        let splat = |near: &mut Vec<f32>, b: usize, cells: u64| {
            if cells == 0 {
                return;
            }
            let bc = self.block_coords(b);
            let corner = Point3::from(
                self.origin
                    + Vector3::new(
                        bc[0] as f64 * bsize,
                        bc[1] as f64 * bsize,
                        bc[2] as f64 * bsize,
                    ),
            );
            let corner = (cam * corner).coords;
            let block_fp = crate::footprint::box_footprint(&(corner + bcentre), &bhalf, intr);
            if block_fp.and_then(|fp| fp.pixels(w, h, 1.0)).is_none() {
                return; // the whole block is out of view
            }
            let mut cells = cells;
            while cells != 0 {
                let bit = cells.trailing_zeros() as usize;
                cells &= cells - 1;
                let c = corner + offsets[bit];
                let Some(fp) = crate::footprint::box_footprint(&c, &chalf, intr) else {
                    continue;
                };
                // The box's nearest depth (positive unless it reaches the
                // camera's plane).
                let z = if fp.near { fp.zmin.max(0.0) } else { fp.zmin } as f32;
                // `pixels` already rounds outwards by half a pixel; the
                // tenth of a pixel more covers the rounding of the `f32`
                // rays (about a micrometre; a tenth of a pixel is 0.35 mm at
                // 2 m).
                let Some([ui0, ui1, vi0, vi1]) = fp.pixels(w, h, 0.1) else {
                    continue;
                };
                let (tx0, tx1) = (ui0 / RANGE_TILE, ui1 / RANGE_TILE);
                for ty in vi0 / RANGE_TILE..=vi1 / RANGE_TILE {
                    for t in &mut near[ty * tw + tx0..=ty * tw + tx1] {
                        *t = t.min(z);
                    }
                }
            }
        };
        let min_merge = |mut a: Vec<f32>, b: Vec<f32>| {
            for (x, y) in a.iter_mut().zip(&b) {
                *x = x.min(*y);
            }
            a
        };
        self.block_coord
            .par_chunks(RANGE_MAP_CHUNK)
            .zip(self.occupied_cells.par_chunks(RANGE_MAP_CHUNK))
            .map(|(blocks, cells)| {
                let mut near = vec![f32::INFINITY; tw * th];
                for (&b, &c) in blocks.iter().zip(cells) {
                    splat(&mut near, b as usize, c);
                }
                near
            })
            .reduce_with(min_merge)
            .unwrap_or_else(|| vec![f32::INFINITY; tw * th])
    }

    /// Distance along a unit ray to the first zero crossing of the fused
    /// surface, metres; `None` when it hits nothing within `max_range`.
    /// Marches from the ray's origin (see the module docs).
    pub fn surface_along(&self, ray: &Ray, max_range: f64) -> Option<f64> {
        let d = [ray.dir.x as f32, ray.dir.y as f32, ray.dir.z as f32];
        if !(d.iter().all(|v| v.is_finite()) && ray.origin.iter().all(|v| v.is_finite())) {
            return None;
        }
        self.surface_grid(
            &GridRay::new(self.grid_point(&ray.origin), d),
            0.0,
            max_range,
        )
    }

    /// Grid units (voxels from the grid's corner) of a world point, `f32`.
    #[inline]
    pub(crate) fn grid_point(&self, p: &Point3<f64>) -> [f32; 3] {
        let g = (p.coords - self.origin) * (1.0 / self.cfg.voxel_size);
        [g.x as f32, g.y as f32, g.z as f32]
    }

    /// The zero crossing along `ray` (metres from its origin) at or after
    /// the first occupied voxel met from `t0` (voxels; no occupied voxel
    /// lies before it), within `max_range` metres.
    #[inline]
    fn surface_grid(&self, ray: &GridRay, t0: f32, max_range: f64) -> Option<f64> {
        if max_range.is_nan() || max_range <= 0.0 {
            return None;
        }
        let tmax = (max_range * (1.0 / self.cfg.voxel_size)) as f32;
        let hit = self.first_occupied(ray, t0, tmax)?;
        Some(self.crossing(ray, hit) as f64 * self.cfg.voxel_size)
    }

    /// The ray parameter (voxels) where the ray enters its first occupied
    /// voxel at or after `t0` (the parameter itself when that voxel holds
    /// it), `None` when it leaves the grid or passes `tmax` first.
    ///
    /// Two levels of Amanatides-Woo steps: through 4^3 sub-blocks while they
    /// hold no occupied voxel (jumping across the distance field's cube of
    /// blocks without occupied voxels where it has one,
    /// [`TsdfVolume::sub_block_steps`]), and through the voxels of those
    /// that do ([`TsdfVolume::voxel_steps`]). Sub-block planes are voxel
    /// planes with the same times, so the two levels visit cells in one
    /// order.
    #[inline]
    pub(crate) fn first_occupied(&self, ray: &GridRay, t0: f32, tmax: f32) -> Option<f32> {
        let dims = per_axis(|a| self.dims[a] as i32);
        let (t_in, t_out) = ray.grid_span(dims, t0, tmax)?;
        let idx = ray.seek(dims, t_in, 0)?;
        let mut walk = Walk {
            t: t_in,
            idx,
            s: per_axis(|a| idx[a] >> SUB_SHIFT),
            entry: 3,
            bl: usize::MAX,
            occ: 0,
        };
        let lim = Limits {
            dims,
            sub_dims: per_axis(|a| (dims[a] + SUB_SIDE - 1) >> SUB_SHIFT),
            up: per_axis(|a| (ray.step[a] > 0) as i32),
            tmax,
            t_out,
        };
        let field = self.occupied_distance();
        loop {
            self.sub_block_steps(ray, &lim, field, &mut walk)?;
            if let Some(t) = self.voxel_steps(ray, &lim, &mut walk)? {
                return Some(t);
            }
        }
    }

    /// Sub-block steps (and jumps across the distance field's cubes) from
    /// `walk` until a sub-block holds occupied voxels; `None` when the ray
    /// leaves the grid or passes the range first. On return `walk.s` is
    /// that sub-block, `walk.bl` its block and `walk.occ` the block's
    /// occupied sub-blocks.
    #[inline(always)]
    fn sub_block_steps(
        &self,
        ray: &GridRay,
        lim: &Limits,
        field: &[u8],
        w: &mut Walk,
    ) -> Option<()> {
        let (up, dims) = (lim.up, lim.dims);
        let sstep = per_axis(|a| (ray.step[a] * SUB_SIDE) as f32);
        let mut sp = per_axis(|a| ((w.s[a] + up[a]) << SUB_SHIFT) as f32);
        let mut ts = per_axis(|a| ray.plane_time_f(a, sp[a]));
        // The steps below index the per-axis arrays with constants only
        // (one arm per axis), which keeps them in registers.
        loop {
            let b = per_axis(|a| w.s[a] >> 1);
            let here = self.block_linear(b[0] as usize, b[1] as usize, b[2] as usize);
            if here != w.bl {
                w.bl = here;
                let k = field.get(w.bl).copied().unwrap_or(0);
                if k >= 2 {
                    // The cube of blocks around this one holds no occupied
                    // voxel: across it.
                    let (lo, hi) = crate::distance::empty_cube(b, k, dims);
                    let (texit, _) = ray.box_exit(lo, hi);
                    if !(texit <= lim.tmax && texit < lim.t_out) {
                        return None;
                    }
                    w.t = texit;
                    w.idx = ray.seek(dims, w.t, 0)?;
                    w.s = per_axis(|a| w.idx[a] >> SUB_SHIFT);
                    sp = per_axis(|a| ((w.s[a] + up[a]) << SUB_SHIFT) as f32);
                    ts = per_axis(|a| ray.plane_time_f(a, sp[a]));
                    w.entry = 3;
                    w.bl = usize::MAX;
                    continue;
                }
                w.occ = self.sub_summary[w.bl] >> 8;
            }
            if w.occ & (1 << sub_bit(w.s)) != 0 {
                return Some(());
            }
            macro_rules! sub_step {
                ($a:literal) => {{
                    w.t = ts[$a];
                    // Past the grid's end (the last sub-blocks may reach
                    // beyond it), or past the range.
                    if w.t > lim.tmax || w.t >= lim.t_out {
                        return None;
                    }
                    w.s[$a] += ray.step[$a];
                    if w.s[$a] as u32 >= lim.sub_dims[$a] as u32 {
                        return None;
                    }
                    sp[$a] += sstep[$a];
                    ts[$a] = ray.plane_time_f($a, sp[$a]);
                    w.entry = $a;
                }};
            }
            if ts[0] <= ts[1] && ts[0] <= ts[2] {
                sub_step!(0)
            } else if ts[1] <= ts[2] {
                sub_step!(1)
            } else {
                sub_step!(2)
            }
        }
    }

    /// Voxel steps from `walk` (in a sub-block with occupied voxels)
    /// through occupied sub-blocks: `Some(Some(t))` at the first occupied
    /// voxel (entered at `t`), `Some(None)` on entering a sub-block without
    /// occupied voxels (back to [`TsdfVolume::sub_block_steps`]), `None`
    /// when the ray leaves the grid or passes the range.
    #[inline(always)]
    fn voxel_steps(&self, ray: &GridRay, lim: &Limits, w: &mut Walk) -> Option<Option<f32>> {
        if w.entry != 3 {
            w.idx = ray.descend(lim.dims, w.t, w.s, w.entry);
        }
        let vstep = per_axis(|a| ray.step[a] as f32);
        let mut vp = per_axis(|a| (w.idx[a] + lim.up[a]) as f32);
        let mut tnext = per_axis(|a| ray.plane_time_f(a, vp[a]));
        let slot = self.index[w.bl];
        debug_assert!(
            slot != NO_BLOCK,
            "a block with occupied voxels is allocated"
        );
        let mut block = &self.blocks[slot as usize];
        loop {
            let l = voxel_linear(
                w.idx[0] as usize & BLOCK_MASK,
                w.idx[1] as usize & BLOCK_MASK,
                w.idx[2] as usize & BLOCK_MASK,
            );
            if block.weight[l] != 0 && block.tsdf[l] < 0 {
                return Some(Some(w.t));
            }
            macro_rules! voxel_step {
                ($a:literal) => {{
                    w.t = tnext[$a];
                    if w.t > lim.tmax {
                        return None;
                    }
                    w.idx[$a] += ray.step[$a];
                    if w.idx[$a] as u32 >= lim.dims[$a] as u32 {
                        return None;
                    }
                    vp[$a] += vstep[$a];
                    tnext[$a] = ray.plane_time_f($a, vp[$a]);
                    if w.idx[$a] >> SUB_SHIFT != w.s[$a] {
                        w.s[$a] = w.idx[$a] >> SUB_SHIFT;
                        w.entry = $a;
                        if w.s[$a] >> 1 != (w.s[$a] - ray.step[$a]) >> 1 {
                            // Into another block.
                            w.bl = self.block_linear(
                                (w.s[0] >> 1) as usize,
                                (w.s[1] >> 1) as usize,
                                (w.s[2] >> 1) as usize,
                            );
                            w.occ = self.sub_summary[w.bl] >> 8;
                            if w.occ != 0 {
                                block = &self.blocks[self.index[w.bl] as usize];
                            }
                        }
                        if w.occ & (1 << sub_bit(w.s)) == 0 {
                            return Some(None); // back to sub-block steps
                        }
                    }
                }};
            }
            if tnext[0] <= tnext[1] && tnext[0] <= tnext[2] {
                voxel_step!(0)
            } else if tnext[1] <= tnext[2] {
                voxel_step!(1)
            } else {
                voxel_step!(2)
            }
        }
    }

    /// Trilinear interpolation of the quantised TSDF values (`i16` units)
    /// at ray parameter `t`; `None` when a corner voxel is unknown or
    /// outside the grid.
    #[inline(always)]
    fn sample(&self, ray: &GridRay, t: f32) -> Option<f32> {
        let (vals, fr) = self.cell(ray, t)?;
        Some(trilinear(&vals, fr))
    }

    /// The quantised TSDF values (`i16` units) at the 8 voxel centres
    /// around ray parameter `t` (in [`trilinear`]'s order) and the
    /// fractions of the point between them; `None` when one is unknown or
    /// outside the grid.
    #[inline(always)]
    fn cell(&self, ray: &GridRay, t: f32) -> Option<([f32; 8], [f32; 3])> {
        let g = per_axis(|a| ray.o[a] + ray.d[a] * t - 0.5);
        if !(g[0] >= 0.0 && g[1] >= 0.0 && g[2] >= 0.0) {
            return None;
        }
        // Truncation is the floor for these values (`as` saturates; `i32`
        // converts in one instruction, `usize` does not).
        let c = per_axis(|a| {
            let x = g[a];
            x as i32
        });
        if c[0] + 1 >= self.dims[0] as i32
            || c[1] + 1 >= self.dims[1] as i32
            || c[2] + 1 >= self.dims[2] as i32
        {
            return None;
        }
        let fr = per_axis(|a| g[a] - c[a] as f32);
        let (i, j, k) = (c[0] as usize, c[1] as usize, c[2] as usize);
        let mut vals = [0f32; 8];
        let m = BLOCK_MASK;
        if (i & m) < m && (j & m) < m && (k & m) < m {
            // All 8 corners in one block: one lookup.
            let b = self.block_linear(i >> BLOCK_SHIFT, j >> BLOCK_SHIFT, k >> BLOCK_SHIFT);
            let slot = self.index[b];
            if slot == NO_BLOCK {
                return None;
            }
            let block = &self.blocks[slot as usize];
            let l0 = voxel_linear(i & m, j & m, k & m);
            const S: usize = BLOCK_SIDE;
            const OFF: [usize; 8] = [0, 1, S, S + 1, S * S, S * S + 1, S * S + S, S * S + S + 1];
            let mut unknown = false;
            for (val, off) in vals.iter_mut().zip(OFF) {
                unknown |= block.weight[l0 + off] == 0;
                *val = block.tsdf[l0 + off] as f32;
            }
            if unknown {
                return None;
            }
        } else {
            for (c, val) in vals.iter_mut().enumerate() {
                let v = self.voxel_in_grid(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
                if v.weight == 0 {
                    return None;
                }
                *val = v.tsdf as f32;
            }
        }
        Some((vals, fr))
    }

    /// The ray parameter (voxels) of the zero crossing near `hit`, where
    /// the ray enters its first occupied voxel. One trilinear sample half
    /// a voxel past the entry gives the value and its slope along the ray,
    /// and one Newton step from there the crossing (exact where the field
    /// is linear along the ray, as it is before a plane); the step is kept
    /// when the field falls along the ray and the crossing lies within a
    /// voxel of the entry, else [`TsdfVolume::bracketed_crossing`] finds it.
    #[inline]
    fn crossing(&self, ray: &GridRay, hit: f32) -> f32 {
        let tb = hit + 0.5;
        if let Some((vals, fr)) = self.cell(ray, tb) {
            let (f, slope) = trilinear_slope(&vals, fr, ray.d);
            if slope < 0.0 {
                let t = tb - f / slope;
                if t >= hit - 1.0 && t <= hit + 1.0 {
                    return t.max(0.0);
                }
            }
        }
        self.bracketed_crossing(ray, hit)
    }

    /// The zero crossing near `hit` bracketed by samples half a voxel
    /// apart, starting just past the entry and walking back while positive
    /// samples are missing, and found by linear interpolation between the
    /// bracket's samples; `hit` itself when no bracket is found.
    #[inline]
    fn bracketed_crossing(&self, ray: &GridRay, hit: f32) -> f32 {
        let mut tb = hit + 0.5;
        let Some(mut fb) = self.sample(ray, tb) else {
            return hit;
        };
        if fb >= 0.0 {
            // Still positive at the voxel's middle: go deeper.
            tb = hit + 1.0;
            match self.sample(ray, tb) {
                Some(f) if f < 0.0 => fb = f,
                _ => return hit,
            }
        }
        for _ in 0..4 {
            let ta = (tb - 0.5).max(0.0);
            let Some(fa) = self.sample(ray, ta) else {
                break;
            };
            if fa >= 0.0 {
                let s = fa / (fa - fb);
                return ta + (tb - ta) * s;
            }
            if ta == 0.0 {
                break;
            }
            tb = ta;
            fb = fa;
        }
        hit
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::{TsdfConfig, Voxel};
    use nbv_core::{Aabb, RayStop, StopRule};

    /// The renderer's traversal stops where `cast` with `StopRule::Occupied`
    /// stops, from the camera and from any start before that stop, on a
    /// pseudo-random map of scattered occupied voxels and slabs (grid not a
    /// multiple of the block side).
    #[test]
    fn traversal_stops_where_cast_stops() {
        let b = Aabb::new(Point3::new(0.0, 0.0, 0.0), Point3::new(1.3, 1.1, 0.9)).unwrap();
        let mut map = TsdfVolume::new(TsdfConfig::with_bounds(b, 0.02, 3.0)).unwrap();
        let mut next = crate::test_rng(0x9e37_79b9_7f4a_7c15);
        let dims = map.dims();
        let occupied = Voxel {
            tsdf: -1000,
            weight: 1,
        };
        for _ in 0..300 {
            let r = next();
            let (i, j, k) = (
                (r % dims[0] as u64) as usize,
                ((r >> 20) % dims[1] as u64) as usize,
                ((r >> 40) % dims[2] as u64) as usize,
            );
            map.set_voxel(i, j, k, occupied);
        }
        for j in 0..dims[1] {
            for k in 0..dims[2] {
                if (j / 7 + k / 5) % 3 == 0 {
                    map.set_voxel(50, j, k, occupied);
                }
            }
        }
        map.check_summaries().unwrap();
        let unit = |r: u64| (r % 2001) as f64 / 1000.0 - 1.0;
        let mut hits = 0;
        for n in 0..4000 {
            let o = Point3::new(
                0.05 + 1.2 * (next() % 1000) as f64 / 1000.0,
                0.05 + 1.0 * (next() % 1000) as f64 / 1000.0,
                0.05 + 0.8 * (next() % 1000) as f64 / 1000.0,
            );
            let mut d = Vector3::new(unit(next()), unit(next()), unit(next()));
            if n % 10 == 0 {
                d[(n / 10) % 3] = 0.0; // rays in a grid plane
            }
            if d.norm() < 1e-3 {
                continue;
            }
            let d = d.normalize();
            let max = 2.0;
            let want = map.cast_ray(&Ray { origin: o, dir: d }, max, &StopRule::Occupied);
            let ray = GridRay::new(map.grid_point(&o), [d.x as f32, d.y as f32, d.z as f32]);
            let tmax = (max / map.cfg.voxel_size) as f32;
            let got = map.first_occupied(&ray, 0.0, tmax);
            let vs = map.cfg.voxel_size;
            match (want.stop, got) {
                (RayStop::Occupied, Some(t)) => {
                    hits += 1;
                    let t = t as f64 * vs;
                    assert!((t - want.distance).abs() < 1e-5, "ray {n}: {t} vs {want:?}");
                    // Started anywhere before the stop: the same stop.
                    let start = (t / vs) as f32 * (next() % 100) as f32 / 100.0;
                    let again = map.first_occupied(&ray, start, tmax);
                    assert_eq!(again, got, "ray {n} from {start}");
                }
                (RayStop::Occupied, None) | (_, Some(_)) => {
                    panic!("ray {n}: cast {want:?}, traversal {got:?}")
                }
                _ => {}
            }
        }
        assert!(hits > 400, "{hits} hits");
    }
}
