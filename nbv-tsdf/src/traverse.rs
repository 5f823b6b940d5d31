//! The pieces of the hierarchical grid traversal (Section III-D's
//! empty-space skipping) that the ray cast (module `cast`, the gains of
//! eq. (10)-(11)) and the depth renderer (module `render`) share.
//!
//! Both march a ray `o + t d` in grid units (voxels from the grid's lower
//! corner, `t` in voxels) with Amanatides-Woo steps, and both skip cells
//! that cannot stop the ray at three levels below the block distance field
//! (module `distance`): 32^3-voxel super-blocks (cast only), 8^3 blocks and
//! 4^3 sub-blocks, whose summary bits the volume keeps. What they share is
//! written here once:
//!
//! * [`GridRay`]: the ray with its inverse direction and step signs, and the
//!   time at which it crosses a grid plane. The formula is a type parameter
//!   ([`Offset`]: `(p - o) / d`, the cast's; [`Scaled`]: `p / d - o / d`,
//!   the renderer's): each traversal computes every plane's time with one
//!   formula, whichever level crosses the plane, so that its levels agree
//!   on the order of the planes, and each keeps the formula its results
//!   were defined with (a change of formula changes results in the last
//!   bit).
//! * the exit from a box of voxels ([`GridRay::box_exit`]), the cube of a
//!   level around a voxel ([`cube_box`]), the sub-block bits of a block's
//!   summary ([`sub_bit`], [`sub_bits`]), the next axis of a voxel step
//!   ([`argmin3`]) and the cell whose planes bracket a ray parameter
//!   ([`GridRay::seek`], [`GridRay::descend`]).
//!
//! The marches themselves differ in what they may skip (the cast's stop
//! rules and spheres, the renderer's occupied voxels only) and in how a
//! jump lands (the cast rounds the landing point into the cube's exit
//! face; the renderer brackets it between planes, so that its image does
//! not depend on where a ray starts), so each is written in its module.

use std::marker::PhantomData;

use crate::volume::SUPER_SHIFT;

/// Voxels along a sub-block's edge, and its log2.
pub(crate) const SUB_SIDE: i32 = 4;
pub(crate) const SUB_SHIFT: i32 = 2;

/// Voxels along a super-block's edge.
pub(crate) const SUPER_VOXELS: i32 = 1 << SUPER_SHIFT;

/// `[f(0), f(1), f(2)]`, written out (`[0, 1, 2].map(f)` compiles to a
/// call of `try_map` that is not inlined in the hot loops).
#[inline(always)]
pub(crate) fn per_axis<T>(f: impl Fn(usize) -> T) -> [T; 3] {
    [f(0), f(1), f(2)]
}

/// The bit of a sub-block (sub-block coordinates `s`) in its block's
/// sub-block summary: `sz * 4 + sy * 2 + sx` of the parities.
#[inline(always)]
pub(crate) fn sub_bit(s: [i32; 3]) -> u16 {
    ((s[2] & 1) << 2 | (s[1] & 1) << 1 | (s[0] & 1)) as u16
}

/// The summary bits (`HAS_UNKNOWN`, `HAS_OCCUPIED`) of sub-block `bit` of a
/// block whose sub-block summary is `subs` (low byte: unknown, high byte:
/// occupied).
#[inline(always)]
pub(crate) fn sub_bits(subs: u16, bit: u16) -> u8 {
    use crate::volume::{HAS_OCCUPIED, HAS_UNKNOWN};
    (((subs >> bit) & 1) as u8 * HAS_UNKNOWN) | (((subs >> (8 + bit)) & 1) as u8 * HAS_OCCUPIED)
}

/// `floor` for `x >= -1` followed by a clamp to `[lo, hi]` with `lo >= 0`:
/// truncation toward zero agrees with `floor` after such a clamp, without
/// the libm call that `f32::floor` costs on baseline x86-64.
#[inline(always)]
pub(crate) fn floor_clamp(x: f32, lo: i32, hi: i32) -> i32 {
    (x as i32).clamp(lo, hi)
}

/// The axis whose boundary the ray crosses next (ties: x before y before z).
/// (The same as selects, "a strictly smaller time wins", measured 8 %
/// slower in the TARGET gain: the branches predict well here.)
#[inline(always)]
pub(crate) fn argmin3(t: &[f32; 3]) -> usize {
    if t[0] <= t[1] && t[0] <= t[2] {
        0
    } else if t[1] <= t[2] {
        1
    } else {
        2
    }
}

/// A cube of `side` voxels at cube coordinates `cube`, as the box of
/// voxels `lo..hi`.
#[inline(always)]
pub(crate) fn cube_box(cube: [i32; 3], side: i32) -> ([i32; 3], [i32; 3]) {
    (
        [cube[0] * side, cube[1] * side, cube[2] * side],
        [
            (cube[0] + 1) * side,
            (cube[1] + 1) * side,
            (cube[2] + 1) * side,
        ],
    )
}

/// How a traversal computes the time at which its ray crosses a plane.
pub(crate) trait PlaneTimes: Copy {
    /// When `ray` crosses the plane `x_a = plane` (infinity when it does
    /// not move along `a`).
    fn time<F: PlaneTimes>(ray: &GridRay<F>, a: usize, plane: f32) -> f32;
}

/// `(plane - o) / d` (as a product with `1 / d`): the cast's formula.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Offset;

/// `plane / d - o / d` (products with `1 / d`, `o / d` kept per ray): the
/// renderer's formula, one multiply-subtract per plane.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Scaled;

impl PlaneTimes for Offset {
    #[inline(always)]
    fn time<F: PlaneTimes>(ray: &GridRay<F>, a: usize, plane: f32) -> f32 {
        if ray.step[a] == 0 {
            f32::INFINITY
        } else {
            (plane - ray.o[a]) * ray.inv[a]
        }
    }
}

impl PlaneTimes for Scaled {
    #[inline(always)]
    fn time<F: PlaneTimes>(ray: &GridRay<F>, a: usize, plane: f32) -> f32 {
        // Along an axis the ray does not move along: 0 - (-inf) = inf.
        plane * ray.inv[a] - ray.oinv[a]
    }
}

/// A ray `o + t d` in grid units (voxels, grid corner at 0), `d` of unit
/// length; `t` is the ray parameter in voxels. `F` is the formula of its
/// plane times.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GridRay<F> {
    /// Origin, grid units.
    pub(crate) o: [f32; 3],
    /// Unit direction.
    pub(crate) d: [f32; 3],
    /// `1 / d`, 0 along axes the ray does not move along.
    pub(crate) inv: [f32; 3],
    /// `o / d`, negative infinity along axes the ray does not move along.
    pub(crate) oinv: [f32; 3],
    /// The signs of `d` (-1, 0, 1).
    pub(crate) step: [i32; 3],
    formula: PhantomData<F>,
}

impl<F: PlaneTimes> GridRay<F> {
    /// The ray from `o` along `d` (grid units).
    #[inline(always)]
    pub(crate) fn new(o: [f32; 3], d: [f32; 3]) -> Self {
        let mut r = GridRay {
            o,
            d,
            inv: [0.0; 3],
            oinv: [f32::NEG_INFINITY; 3],
            step: [0; 3],
            formula: PhantomData,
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

    /// When the ray crosses the plane `x_a = plane` (see [`PlaneTimes`]).
    #[inline(always)]
    pub(crate) fn plane_time_f(&self, a: usize, plane: f32) -> f32 {
        F::time(self, a, plane)
    }

    /// [`GridRay::plane_time_f`] of an integer plane.
    #[inline(always)]
    pub(crate) fn plane_time(&self, a: usize, plane: i32) -> f32 {
        self.plane_time_f(a, plane as f32)
    }

    /// When the ray leaves voxel `i` along axis `a`.
    #[inline(always)]
    pub(crate) fn exit_time(&self, a: usize, i: i32) -> f32 {
        self.plane_time(a, i + (self.step[a] > 0) as i32)
    }

    /// When the ray enters voxel `i` along axis `a`.
    #[inline(always)]
    pub(crate) fn entry_time(&self, a: usize, i: i32) -> f32 {
        self.plane_time(a, i + (self.step[a] < 0) as i32)
    }

    /// Where the ray leaves the box of voxels `lo..hi` (exclusive), and
    /// across which axis (the first of the axes with the smallest exit;
    /// infinity and axis 0 when the ray is parallel to every axis). The
    /// three exits are computed, then compared, without a data-dependent
    /// branch.
    #[inline(always)]
    pub(crate) fn box_exit(&self, lo: [i32; 3], hi: [i32; 3]) -> (f32, usize) {
        let face = |a: usize| if self.step[a] > 0 { hi[a] } else { lo[a] };
        let (t0, t1, t2) = (
            self.plane_time(0, face(0)),
            self.plane_time(1, face(1)),
            self.plane_time(2, face(2)),
        );
        // Sequentially "a smaller exit wins", as a loop over the axes would.
        let (mut texit, mut ax) = (t0, 0usize);
        if t1 < texit {
            texit = t1;
            ax = 1;
        }
        if t2 < texit {
            texit = t2;
            ax = 2;
        }
        (texit, ax)
    }

    /// The slab test against the box `[0, dims]` of a grid: the parameters
    /// `(t_in, t_out)` over which the ray is inside it, `t_in` no earlier
    /// than `t0` (and 0) and `t_out` no later than `tmax`; `None` when that
    /// interval is empty.
    #[inline(always)]
    pub(crate) fn grid_span(&self, dims: [i32; 3], t0: f32, tmax: f32) -> Option<(f32, f32)> {
        let mut t_in = t0.max(0.0);
        let mut t_out = tmax;
        for (a, &n) in dims.iter().enumerate() {
            if self.step[a] == 0 {
                if !(self.o[a] >= 0.0 && self.o[a] < n as f32) {
                    return None;
                }
            } else {
                let (p, q) = (self.plane_time(a, 0), self.plane_time(a, n));
                t_in = t_in.max(p.min(q));
                t_out = t_out.min(p.max(q));
            }
        }
        if t_in.partial_cmp(&t_out) != Some(std::cmp::Ordering::Less) {
            return None;
        }
        Some((t_in, t_out))
    }

    /// The cell of level `shift` (cubes of `2^shift` voxels: 0 voxels, 2
    /// sub-blocks) of a grid of `dims` voxels holding the ray at parameter
    /// `t`: the one whose entry and exit planes bracket `t` (a function of
    /// `t` alone), `None` outside the grid. `t` must not be before the
    /// ray's entry into the grid.
    #[inline(always)]
    pub(crate) fn seek(&self, dims: [i32; 3], t: f32, shift: i32) -> Option<[i32; 3]> {
        let mut idx = [0i32; 3];
        for (a, i) in idx.iter_mut().enumerate() {
            let n = dims[a];
            let cells = (n + (1 << shift) - 1) >> shift;
            // Truncation is the floor after the clamp to >= 0 (and `as`
            // saturates).
            let mut k = ((self.o[a] + self.d[a] * t) as i32).clamp(0, n - 1) >> shift;
            if self.step[a] != 0 {
                let (up, down) = ((self.step[a] > 0) as i32, (self.step[a] < 0) as i32);
                if self.plane_time(a, (k + up) << shift) <= t {
                    k += self.step[a];
                } else if self.plane_time(a, (k + down) << shift) > t {
                    k -= self.step[a];
                }
                if k < 0 || k >= cells {
                    return None;
                }
            }
            *i = k;
        }
        Some(idx)
    }

    /// The voxel of sub-block `s` (of a grid of `dims` voxels) holding the
    /// ray at parameter `t`, which the ray is in (entered across axis
    /// `entry` at `t`, or holding `t` when `entry` is 3): along each axis
    /// the voxel whose planes bracket `t`, kept inside the sub-block (a tie
    /// with the sub-block's exit plane leaves the ray in its last voxel for
    /// no length, as the voxel steps do).
    #[inline(always)]
    pub(crate) fn descend(&self, dims: [i32; 3], t: f32, s: [i32; 3], entry: usize) -> [i32; 3] {
        let mut idx = [0i32; 3];
        for (a, i) in idx.iter_mut().enumerate() {
            let lo = s[a] << SUB_SHIFT;
            let hi = (lo + SUB_SIDE - 1).min(dims[a] - 1);
            let step = self.step[a];
            *i = if a == entry {
                if step > 0 {
                    lo
                } else {
                    hi
                }
            } else {
                let mut k = ((self.o[a] + self.d[a] * t) as i32).clamp(lo, hi);
                if step != 0 {
                    if self.exit_time(a, k) <= t {
                        k = (k + step).clamp(lo, hi);
                    } else if self.entry_time(a, k) > t {
                        k = (k - step).clamp(lo, hi);
                    }
                }
                k
            };
        }
        idx
    }
}
