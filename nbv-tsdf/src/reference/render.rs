//! The old renderer's traversal (module `render`'s `first_occupied` before
//! it was split and its ray type shared).

use crate::volume::{voxel_linear, TsdfVolume, BLOCK_MASK, NO_BLOCK};

/// Voxels along a sub-block's edge, and its log2.
const SUB_SIDE: i32 = 4;
const SUB_SHIFT: i32 = 2;

/// The renderer's old ray type (see [`TsdfVolume::first_occupied_reference`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct OldGridRay {
    o: [f32; 3],
    d: [f32; 3],
    /// `1 / d`, 0 along axes the ray does not move along.
    inv: [f32; 3],
    /// `o / d`, negative infinity along axes the ray does not move along.
    oinv: [f32; 3],
    step: [i32; 3],
}

impl OldGridRay {
    pub(crate) fn new(o: [f32; 3], d: [f32; 3]) -> Self {
        let mut r = OldGridRay {
            o,
            d,
            inv: [0.0; 3],
            oinv: [f32::NEG_INFINITY; 3],
            step: [0; 3],
        };
        for a in 0..3 {
            if d[a] != 0.0 {
                r.inv[a] = 1.0 / d[a];
                r.oinv[a] = o[a] * r.inv[a];
                r.step[a] = if d[a] > 0.0 { 1 } else { -1 };
            }
        }
        r
    }

    /// When the ray crosses the plane `x_a = plane` (infinity when it does
    /// not move along `a`): `plane / d - o / d`, one formula for every
    /// plane, so that the traversal's levels agree on each plane's time.
    #[inline(always)]
    fn plane_time_f(&self, a: usize, plane: f32) -> f32 {
        plane * self.inv[a] - self.oinv[a]
    }

    /// [`OldGridRay::plane_time_f`] of an integer plane.
    #[inline(always)]
    fn plane_time(&self, a: usize, plane: i32) -> f32 {
        self.plane_time_f(a, plane as f32)
    }

    /// When the ray leaves voxel `i` along axis `a`.
    #[inline(always)]
    fn exit_time(&self, a: usize, i: i32) -> f32 {
        self.plane_time(a, i + (self.step[a] > 0) as i32)
    }

    /// When the ray enters voxel `i` along axis `a`.
    #[inline(always)]
    fn entry_time(&self, a: usize, i: i32) -> f32 {
        self.plane_time(a, i + (self.step[a] < 0) as i32)
    }

    /// When the ray leaves the box of voxels `lo..hi`.
    #[inline(always)]
    fn box_exit(&self, lo: [i32; 3], hi: [i32; 3]) -> f32 {
        let face = |a: usize| if self.step[a] > 0 { hi[a] } else { lo[a] };
        self.plane_time(0, face(0))
            .min(self.plane_time(1, face(1)))
            .min(self.plane_time(2, face(2)))
    }
}

/// `[f(0), f(1), f(2)]`.
#[inline(always)]
fn per_axis<T>(f: impl Fn(usize) -> T) -> [T; 3] {
    [f(0), f(1), f(2)]
}

impl TsdfVolume {
    /// The cell of level `shift` (cubes of `2^shift` voxels: 0 voxels, 2
    /// sub-blocks) holding the ray at parameter `t`: the one whose entry
    /// and exit planes bracket `t` (a function of `t` alone), `None`
    /// outside the grid. `t` must not be before the ray's entry into the
    /// grid.
    #[inline(always)]
    fn seek_reference(&self, ray: &OldGridRay, t: f32, shift: i32) -> Option<[i32; 3]> {
        let mut idx = [0i32; 3];
        for (a, i) in idx.iter_mut().enumerate() {
            let n = self.dims[a] as i32;
            let cells = (n + (1 << shift) - 1) >> shift;
            // Truncation is the floor after the clamp to >= 0 (and `as`
            // saturates).
            let mut k = ((ray.o[a] + ray.d[a] * t) as i32).clamp(0, n - 1) >> shift;
            if ray.step[a] != 0 {
                let (up, down) = ((ray.step[a] > 0) as i32, (ray.step[a] < 0) as i32);
                if ray.plane_time(a, (k + up) << shift) <= t {
                    k += ray.step[a];
                } else if ray.plane_time(a, (k + down) << shift) > t {
                    k -= ray.step[a];
                }
                if k < 0 || k >= cells {
                    return None;
                }
            }
            *i = k;
        }
        Some(idx)
    }

    /// The voxel of sub-block `s` holding the ray at parameter `t`, which
    /// the ray is in (entered across axis `entry` at `t`, or holding `t`
    /// when `entry` is 3): along each axis the voxel whose planes bracket
    /// `t`, kept inside the sub-block (a tie with the sub-block's exit
    /// plane leaves the ray in its last voxel for no length, as the voxel
    /// steps do).
    #[inline(always)]
    fn descend_reference(&self, ray: &OldGridRay, t: f32, s: [i32; 3], entry: usize) -> [i32; 3] {
        let mut idx = [0i32; 3];
        for (a, i) in idx.iter_mut().enumerate() {
            let lo = s[a] << SUB_SHIFT;
            let hi = (lo + SUB_SIDE - 1).min(self.dims[a] as i32 - 1);
            let step = ray.step[a];
            *i = if a == entry {
                if step > 0 {
                    lo
                } else {
                    hi
                }
            } else {
                let mut k = ((ray.o[a] + ray.d[a] * t) as i32).clamp(lo, hi);
                if step != 0 {
                    if ray.exit_time(a, k) <= t {
                        k = (k + step).clamp(lo, hi);
                    } else if ray.entry_time(a, k) > t {
                        k = (k - step).clamp(lo, hi);
                    }
                }
                k
            };
        }
        idx
    }

    /// The ray parameter (voxels) where the ray enters its first occupied
    /// voxel at or after `t0` (the parameter itself when that voxel holds
    /// it), `None` when it leaves the grid or passes `tmax` first.
    ///
    /// Two levels of Amanatides-Woo steps: through 4^3 sub-blocks while they
    /// hold no occupied voxel (jumping across the distance field's cube of
    /// blocks without occupied voxels where it has one), and through the
    /// voxels of those that do. Sub-block planes are voxel planes with the
    /// same times, so the two levels visit cells in one order.
    #[inline]
    pub(crate) fn first_occupied_reference(
        &self,
        ray: &OldGridRay,
        t0: f32,
        tmax: f32,
    ) -> Option<f32> {
        let dims = [
            self.dims[0] as i32,
            self.dims[1] as i32,
            self.dims[2] as i32,
        ];
        // The slab test against the grid's box [0, dims].
        let mut t_in = t0.max(0.0);
        let mut t_out = tmax;
        for (a, &n) in dims.iter().enumerate() {
            if ray.step[a] == 0 {
                if !(ray.o[a] >= 0.0 && ray.o[a] < n as f32) {
                    return None;
                }
            } else {
                let (p, q) = (ray.plane_time(a, 0), ray.plane_time(a, n));
                t_in = t_in.max(p.min(q));
                t_out = t_out.min(p.max(q));
            }
        }
        if t_in.partial_cmp(&t_out) != Some(std::cmp::Ordering::Less) {
            return None;
        }
        let sub_dims = per_axis(|a| {
            let n = dims[a];
            (n + SUB_SIDE - 1) >> SUB_SHIFT
        });
        let field = self.occupied_distance();
        let up = per_axis(|a| {
            let s = ray.step[a];
            (s > 0) as i32
        });
        // Plane increments of the two levels.
        let vstep = per_axis(|a| {
            let s = ray.step[a];
            s as f32
        });
        let sstep = per_axis(|a| {
            let s = ray.step[a];
            (s * SUB_SIDE) as f32
        });
        let mut t = t_in;
        // The voxel holding `t`, and its sub-block; `entry` is the axis
        // across which the ray entered the sub-block at `t`, or 3 while
        // `idx` is the voxel holding `t`.
        let mut idx = self.seek_reference(ray, t, 0)?;
        let mut s = per_axis(|a| {
            let i = idx[a];
            i >> SUB_SHIFT
        });
        let mut entry = 3usize;
        let mut bl = usize::MAX;
        let mut occ = 0u16;
        // The steps below index the per-axis arrays with constants only (one
        // arm per axis), which keeps them in registers.
        loop {
            // Sub-block steps until one holds occupied voxels.
            let mut sp = per_axis(|a| ((s[a] + up[a]) << SUB_SHIFT) as f32);
            let mut ts = per_axis(|a| ray.plane_time_f(a, sp[a]));
            loop {
                let b = per_axis(|a| {
                    let c = s[a];
                    c >> 1
                });
                let here = self.block_linear(b[0] as usize, b[1] as usize, b[2] as usize);
                if here != bl {
                    bl = here;
                    let k = field.get(bl).copied().unwrap_or(0);
                    if k >= 2 {
                        // The cube of blocks around this one holds no
                        // occupied voxel: across it.
                        let (lo, hi) = crate::distance::empty_cube(b, k, dims);
                        let texit = ray.box_exit(lo, hi);
                        if !(texit <= tmax && texit < t_out) {
                            return None;
                        }
                        t = texit;
                        idx = self.seek_reference(ray, t, 0)?;
                        s = per_axis(|a| {
                            let i = idx[a];
                            i >> SUB_SHIFT
                        });
                        sp = per_axis(|a| ((s[a] + up[a]) << SUB_SHIFT) as f32);
                        ts = per_axis(|a| ray.plane_time_f(a, sp[a]));
                        entry = 3;
                        bl = usize::MAX;
                        continue;
                    }
                    occ = self.sub_summary[bl] >> 8;
                }
                let bit = (s[2] & 1) << 2 | (s[1] & 1) << 1 | (s[0] & 1);
                if occ & (1 << bit) != 0 {
                    break;
                }
                macro_rules! sub_step {
                    ($a:literal) => {{
                        t = ts[$a];
                        // Past the grid's end (the last sub-blocks may
                        // reach beyond it), or past the range.
                        if t > tmax || t >= t_out {
                            return None;
                        }
                        s[$a] += ray.step[$a];
                        if s[$a] as u32 >= sub_dims[$a] as u32 {
                            return None;
                        }
                        sp[$a] += sstep[$a];
                        ts[$a] = ray.plane_time_f($a, sp[$a]);
                        entry = $a;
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
            // Voxel steps through occupied sub-blocks.
            if entry != 3 {
                idx = self.descend_reference(ray, t, s, entry);
            }
            let mut vp = per_axis(|a| (idx[a] + up[a]) as f32);
            let mut tnext = per_axis(|a| ray.plane_time_f(a, vp[a]));
            let slot = self.index[bl];
            debug_assert!(
                slot != NO_BLOCK,
                "a block with occupied voxels is allocated"
            );
            let mut block = &self.blocks[slot as usize];
            'voxels: loop {
                let l = voxel_linear(
                    idx[0] as usize & BLOCK_MASK,
                    idx[1] as usize & BLOCK_MASK,
                    idx[2] as usize & BLOCK_MASK,
                );
                if block.weight[l] != 0 && block.tsdf[l] < 0 {
                    return Some(t);
                }
                macro_rules! voxel_step {
                    ($a:literal) => {{
                        t = tnext[$a];
                        if t > tmax {
                            return None;
                        }
                        idx[$a] += ray.step[$a];
                        if idx[$a] as u32 >= dims[$a] as u32 {
                            return None;
                        }
                        vp[$a] += vstep[$a];
                        tnext[$a] = ray.plane_time_f($a, vp[$a]);
                        if idx[$a] >> SUB_SHIFT != s[$a] {
                            s[$a] = idx[$a] >> SUB_SHIFT;
                            entry = $a;
                            if s[$a] >> 1 != (s[$a] - ray.step[$a]) >> 1 {
                                // Into another block.
                                bl = self.block_linear(
                                    (s[0] >> 1) as usize,
                                    (s[1] >> 1) as usize,
                                    (s[2] >> 1) as usize,
                                );
                                occ = self.sub_summary[bl] >> 8;
                                if occ != 0 {
                                    block = &self.blocks[self.index[bl] as usize];
                                }
                            }
                            let bit = (s[2] & 1) << 2 | (s[1] & 1) << 1 | (s[0] & 1);
                            if occ & (1 << bit) == 0 {
                                break 'voxels; // back to sub-block steps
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
    }
}
