//! The old ray cast (module `cast` before the traversal was restructured).

use crate::volume::{
    voxel_linear, TsdfVolume, BLOCK_MASK, BLOCK_SHIFT, BLOCK_SIDE, HAS_OCCUPIED, HAS_UNKNOWN,
    NO_BLOCK, SUPER_SHIFT,
};
use nbv_core::{Ray, RayHit, RayStop, Sphere, StopRule};

/// Voxels along a sub-block's edge, and its log2.
const SUB_SIDE: i32 = 4;
const SUB_SHIFT: i32 = 2;

/// The summary bits (`HAS_UNKNOWN`, `HAS_OCCUPIED`) of sub-block `bit` of a
/// block whose sub-block summary is `subs`.
#[inline(always)]
fn sub_bits(subs: u16, bit: u16) -> u8 {
    (((subs >> bit) & 1) as u8 * HAS_UNKNOWN) | (((subs >> (8 + bit)) & 1) as u8 * HAS_OCCUPIED)
}

/// Voxels along a super-block's edge.
const SUPER_VOXELS: i32 = 1 << SUPER_SHIFT;

/// Half the diagonal of a voxel, voxels.
const HALF_DIAGONAL: f64 = 0.866_025_403_784_438_6;

/// Safety margin of the sphere intervals, voxels: covers the `f32`
/// rounding of the traversal (whose positions are exact to about 1e-4
/// voxel in a grid of a few thousand voxels).
const SPAN_MARGIN: f64 = 0.01;

/// Spheres held inline per ray before the intervals go to the heap.
const INLINE_SPHERES: usize = 8;

/// One sphere of `OccupiedOrUnknownInside` along one ray, in grid-unit ray
/// parameters: `outer` where the ray is within the grown sphere, `inner`
/// within the shrunk one (empty when `inner.0 >= inner.1`).
#[derive(Clone, Copy, Default)]
struct Span {
    outer: (f32, f32),
    inner: (f32, f32),
}

/// `floor` for `x >= -1` followed by a clamp to `[lo, hi]` with `lo >= 0`:
/// truncation toward zero agrees with `floor` after such a clamp, without
/// the libm call that `f32::floor` costs on baseline x86-64.
#[inline(always)]
fn floor_clamp(x: f32, lo: i32, hi: i32) -> i32 {
    (x as i32).clamp(lo, hi)
}

/// The axis whose boundary the ray crosses next (ties: x before y before z).
/// (The same as selects, "a strictly smaller time wins", measured 8 %
/// slower in the TARGET gain: the branches predict well here.)
#[inline(always)]
fn argmin3(t: &[f32; 3]) -> usize {
    if t[0] <= t[1] && t[0] <= t[2] {
        0
    } else if t[1] <= t[2] {
        1
    } else {
        2
    }
}

/// Where the ray `o + t d` (`inv` = 1 / d, `step` its signs) leaves the
/// box of voxels `lo..hi` (exclusive), and across which axis (the first of
/// the axes with the smallest exit; infinity and axis 0 when the ray is
/// parallel to every axis). Written with selects: the three exits are
/// computed, then compared, without a data-dependent branch.
#[inline(always)]
fn box_exit(
    o: &[f32; 3],
    inv: &[f32; 3],
    step: &[i32; 3],
    lo: [i32; 3],
    hi: [i32; 3],
) -> (f32, usize) {
    let exit = |a: usize| {
        let face = if step[a] > 0 { hi[a] } else { lo[a] };
        let tt = (face as f32 - o[a]) * inv[a];
        if step[a] == 0 {
            f32::INFINITY
        } else {
            tt
        }
    };
    let (t0, t1, t2) = (exit(0), exit(1), exit(2));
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

/// How far a cube with summary `s`, which the ray crosses over
/// `[t, texit]`, can be skipped under `stop`: `texit` (all of it), less (up
/// to the next sphere interval), or `t` (not at all).
#[inline(always)]
fn skip_to(stop: &StopRule<'_>, spans: &[Span], s: u8, t: f32, texit: f32) -> f32 {
    if s & HAS_OCCUPIED != 0 {
        return t;
    }
    if s & HAS_UNKNOWN == 0 {
        return texit;
    }
    match stop {
        StopRule::Occupied => texit,
        StopRule::OccupiedOrUnknown => t,
        StopRule::OccupiedOrUnknownInside(_) => {
            let mut until = texit;
            for sp in spans {
                if sp.outer.1 > t && sp.outer.0 < until {
                    until = sp.outer.0;
                }
            }
            until.max(t)
        }
    }
}

impl TsdfVolume {
    /// The spans of `spheres` along the ray `o + t d` (grid units).
    ///
    /// Grid units are taken by multiplying with `1 / voxel_size`: a rounding
    /// difference of an ulp against a division, far inside `SPAN_MARGIN`.
    #[inline(always)]
    fn sphere_spans_reference(
        &self,
        o: [f64; 3],
        d: [f64; 3],
        spheres: &[Sphere],
        out: &mut [Span],
    ) {
        let inv_vs = 1.0 / self.cfg.voxel_size;
        for (s, span) in spheres.iter().zip(out.iter_mut()) {
            let c = [
                (s.center.x - self.origin.x) * inv_vs,
                (s.center.y - self.origin.y) * inv_vs,
                (s.center.z - self.origin.z) * inv_vs,
            ];
            let r = s.radius * inv_vs;
            let oc = [o[0] - c[0], o[1] - c[1], o[2] - c[2]];
            let b = d[0] * oc[0] + d[1] * oc[1] + d[2] * oc[2];
            let oc2 = oc[0] * oc[0] + oc[1] * oc[1] + oc[2] * oc[2];
            let interval = |radius: f64| -> (f32, f32) {
                let disc = b * b - (oc2 - radius * radius);
                if radius > 0.0 && disc > 0.0 {
                    let q = disc.sqrt();
                    ((-b - q) as f32, (-b + q) as f32)
                } else {
                    (f32::INFINITY, f32::NEG_INFINITY)
                }
            };
            let grown = r + HALF_DIAGONAL + SPAN_MARGIN;
            let (a, z) = interval(grown);
            // Widen by the margin along the ray too (f32 rounding of a, z).
            span.outer = (a - SPAN_MARGIN as f32, z + SPAN_MARGIN as f32);
            let shrunk = r - HALF_DIAGONAL - SPAN_MARGIN;
            let (a, z) = interval(shrunk);
            span.inner = (a + SPAN_MARGIN as f32, z - SPAN_MARGIN as f32);
            if !(s.radius.is_finite() && s.radius > 0.0) || c.iter().any(|v| !v.is_finite()) {
                // A degenerate sphere contains no voxel centre.
                span.outer = (f32::INFINITY, f32::NEG_INFINITY);
                span.inner = (f32::INFINITY, f32::NEG_INFINITY);
            }
        }
    }

    pub(crate) fn cast_ray_reference(
        &self,
        ray: &Ray,
        max_range: f64,
        stop: &StopRule<'_>,
    ) -> RayHit {
        let vs = self.cfg.voxel_size;
        if max_range.is_nan() || max_range <= 0.0 {
            return RayHit {
                distance: 0.0,
                stop: RayStop::MaxRange,
            };
        }
        let n2 = ray.dir.norm_squared();
        let left = |t: f64| RayHit {
            distance: t.max(0.0),
            stop: RayStop::LeftMap,
        };
        if !(n2.is_finite() && n2 > 0.0 && ray.origin.iter().all(|v| v.is_finite())) {
            return left(0.0);
        }
        // Unit directions (the usual case) are used as they are: no sqrt.
        let dir = if (n2 - 1.0).abs() < 2e-12 {
            ray.dir
        } else {
            ray.dir / n2.sqrt()
        };
        // Grid-unit origin and the slab test against [0, dims].
        let inv_vs = 1.0 / vs;
        let o64 = (ray.origin.coords - self.origin) * inv_vs;
        let mut t0 = f64::NEG_INFINITY;
        let mut t1 = f64::INFINITY;
        for a in 0..3 {
            let (oa, da, na) = (o64[a], dir[a], self.dims[a] as f64);
            if da == 0.0 {
                if oa < 0.0 || oa >= na {
                    return left(0.0);
                }
            } else {
                let inv = 1.0 / da;
                let (mut ta, mut tb) = (-oa * inv, (na - oa) * inv);
                if ta > tb {
                    std::mem::swap(&mut ta, &mut tb);
                }
                t0 = t0.max(ta);
                t1 = t1.min(tb);
            }
        }
        let tmax64 = max_range * inv_vs;
        if t1 <= t0.max(0.0) {
            return left(0.0);
        }
        let t_start = t0.max(0.0);
        if t_start > tmax64 {
            return RayHit {
                distance: max_range,
                stop: RayStop::MaxRange,
            };
        }

        // The sphere intervals of the TARGET rule.
        let mut inline = [Span::default(); INLINE_SPHERES];
        let heap: Vec<Span>;
        let spans: &[Span] = match stop {
            StopRule::OccupiedOrUnknownInside(spheres) => {
                let (o, d) = ([o64.x, o64.y, o64.z], [dir.x, dir.y, dir.z]);
                if spheres.len() <= INLINE_SPHERES {
                    self.sphere_spans_reference(o, d, spheres, &mut inline);
                    &inline[..spheres.len()]
                } else {
                    let mut v = vec![Span::default(); spheres.len()];
                    self.sphere_spans_reference(o, d, spheres, &mut v);
                    heap = v;
                    &heap
                }
            }
            _ => &[],
        };
        self.march_reference(o64, dir, t_start, t1, tmax64, max_range, stop, spans)
    }

    /// The traversal proper (see the module docs); `t_start`, `t1` and
    /// `tmax64` in grid units.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn march_reference(
        &self,
        o64: nbv_core::nalgebra::Vector3<f64>,
        dir: nbv_core::nalgebra::Vector3<f64>,
        t_start: f64,
        t1: f64,
        tmax64: f64,
        max_range: f64,
        stop: &StopRule<'_>,
        spans: &[Span],
    ) -> RayHit {
        let vs = self.cfg.voxel_size;
        let at_end = |t_exit: f64| {
            if t_exit > tmax64 {
                RayHit {
                    distance: max_range,
                    stop: RayStop::MaxRange,
                }
            } else {
                RayHit {
                    distance: (t_exit * vs).max(0.0),
                    stop: RayStop::LeftMap,
                }
            }
        };
        let o = [o64.x as f32, o64.y as f32, o64.z as f32];
        let d = [dir.x as f32, dir.y as f32, dir.z as f32];
        let tmax = tmax64 as f32;
        let mut step = [0i32; 3];
        let mut inv = [f32::INFINITY; 3];
        for a in 0..3 {
            if d[a] > 0.0 {
                step[a] = 1;
                inv[a] = 1.0 / d[a];
            } else if d[a] < 0.0 {
                step[a] = -1;
                inv[a] = 1.0 / d[a];
            }
        }
        let dims = [
            self.dims[0] as i32,
            self.dims[1] as i32,
            self.dims[2] as i32,
        ];
        let mut t = t_start as f32;
        let mut idx = [0i32; 3];
        for a in 0..3 {
            idx[a] = floor_clamp(o[a] + d[a] * t, 0, dims[a] - 1);
        }
        let next_boundary = |idx: &[i32; 3], a: usize| -> f32 {
            if step[a] == 0 {
                f32::INFINITY
            } else {
                ((idx[a] + (step[a] > 0) as i32) as f32 - o[a]) * inv[a]
            }
        };
        let mut tnext = [
            next_boundary(&idx, 0),
            next_boundary(&idx, 1),
            next_boundary(&idx, 2),
        ];
        // A cube of `side` voxels at cube coordinates `cube`, as a box.
        let cube_box = |cube: [i32; 3], side: i32| {
            (
                [cube[0] * side, cube[1] * side, cube[2] * side],
                [
                    (cube[0] + 1) * side,
                    (cube[1] + 1) * side,
                    (cube[2] + 1) * side,
                ],
            )
        };
        let box_exit = |lo: [i32; 3], hi: [i32; 3]| box_exit(&o, &inv, &step, lo, hi);
        // The distance field: to occupied blocks under the rules under
        // which only occupied voxels (and spheres) stop a ray, whose cube
        // may hold unknown voxels; to blocks with occupied or unknown voxels
        // under `OccupiedOrUnknown`, whose cube is wholly empty.
        let (field, field_bits): (&[u8], u8) = match stop {
            StopRule::OccupiedOrUnknown => (self.stop_distance(), 0),
            _ => (self.occupied_distance(), HAS_UNKNOWN),
        };
        let skip_to = |s: u8, t: f32, texit: f32| skip_to(stop, spans, s, t, texit);

        // The last super-block seen to hold occupied voxels.
        let mut blocked_super = usize::MAX;
        // The last block seen that no test lets the ray skip.
        let mut blocked_block = usize::MAX;
        loop {
            if t > tmax {
                return at_end(t as f64);
            }
            let mut b = [
                idx[0] >> BLOCK_SHIFT,
                idx[1] >> BLOCK_SHIFT,
                idx[2] >> BLOCK_SHIFT,
            ];
            let mut bl = self.block_linear(b[0] as usize, b[1] as usize, b[2] as usize);
            let mut jump = None;
            // Back in a block that no rule lets the ray skip (voxel steps
            // return here at each sub-block face): only the sub-block test.
            if bl != blocked_block {
                // The distance field's cube of blocks around this one, which
                // holds no occupied voxel (it may hold unknown ones); then
                // the super-block, then the block. A cube with occupied
                // voxels is never skipped: its exit is not even computed
                // (nor, for the super-block, looked up again while the ray
                // stays in it).
                if let Some(&k) = field.get(bl) {
                    if k >= 2 {
                        let (lo, hi) = crate::distance::empty_cube(b, k, dims);
                        let (texit, ax) = box_exit(lo, hi);
                        let until = skip_to(field_bits, t, texit);
                        if until > t {
                            jump = Some((lo, hi, texit, ax, until));
                        }
                    }
                }
                if jump.is_none() {
                    let sb = [
                        idx[0] >> SUPER_SHIFT,
                        idx[1] >> SUPER_SHIFT,
                        idx[2] >> SUPER_SHIFT,
                    ];
                    let sl = (sb[2] as usize * self.sdims[1] + sb[1] as usize) * self.sdims[0]
                        + sb[0] as usize;
                    let ss = if sl == blocked_super {
                        HAS_OCCUPIED
                    } else {
                        self.super_summary[sl]
                    };
                    if ss & HAS_OCCUPIED != 0 {
                        blocked_super = sl;
                    } else {
                        let (lo, hi) = cube_box(sb, SUPER_VOXELS);
                        let (texit, ax) = box_exit(lo, hi);
                        let until = skip_to(ss, t, texit);
                        if until > t {
                            jump = Some((lo, hi, texit, ax, until));
                        }
                    }
                }
                let bs = self.summary[bl];
                if jump.is_none() && bs & HAS_OCCUPIED == 0 {
                    let (lo, hi) = cube_box(b, BLOCK_SIDE as i32);
                    let (texit, ax) = box_exit(lo, hi);
                    let until = skip_to(bs, t, texit);
                    if until > t {
                        jump = Some((lo, hi, texit, ax, until));
                    }
                }
                // Whether that holds for the rest of the ray's stay in this
                // block, whatever `t`: occupied voxels, or unknown ones
                // under a rule that stops at any. (Under the sphere rule an
                // unknown block may become skippable past a sphere.)
                let never = bs & HAS_OCCUPIED != 0
                    || (bs & HAS_UNKNOWN != 0 && matches!(stop, StopRule::OccupiedOrUnknown));
                if jump.is_none() && never {
                    blocked_block = bl;
                }
            }
            // The third level: the 4^3 sub-block inside a block that cannot
            // be skipped whole.
            if jump.is_none() {
                let subs = self.sub_summary[bl];
                let sc = [
                    idx[0] >> SUB_SHIFT,
                    idx[1] >> SUB_SHIFT,
                    idx[2] >> SUB_SHIFT,
                ];
                let bit = ((sc[2] & 1) << 2 | (sc[1] & 1) << 1 | (sc[0] & 1)) as u16;
                let ss = sub_bits(subs, bit);
                if ss & HAS_OCCUPIED == 0 {
                    let (lo, hi) = cube_box(sc, SUB_SIDE);
                    let (texit, ax) = box_exit(lo, hi);
                    let until = skip_to(ss, t, texit);
                    if until > t {
                        jump = Some((lo, hi, texit, ax, until));
                    }
                }
            }
            if let Some((lo, hi, texit, ax, until)) = jump {
                let texit = texit.max(t);
                if until >= texit {
                    // Across the cube's exit face.
                    if texit as f64 >= t1 {
                        return at_end(t1);
                    }
                    if texit > tmax {
                        return at_end(texit as f64);
                    }
                    for a in 0..3 {
                        if a == ax {
                            idx[a] = if step[a] > 0 { hi[a] } else { lo[a] - 1 };
                        } else {
                            idx[a] =
                                floor_clamp(o[a] + d[a] * texit, lo[a], hi[a].min(dims[a]) - 1);
                        }
                    }
                    if idx[ax] < 0 || idx[ax] >= dims[ax] {
                        return at_end(t1);
                    }
                    t = texit;
                } else {
                    // Into the cube, to the voxel where a sphere interval
                    // starts; the distance is that voxel's entry.
                    if until as f64 >= t1 {
                        return at_end(t1);
                    }
                    if until > tmax {
                        return at_end(until as f64);
                    }
                    let mut entry = t;
                    for a in 0..3 {
                        idx[a] = floor_clamp(o[a] + d[a] * until, lo[a], hi[a].min(dims[a]) - 1);
                        if step[a] != 0 {
                            let plane = (idx[a] + (step[a] < 0) as i32) as f32;
                            entry = entry.max((plane - o[a]) * inv[a]);
                        }
                    }
                    t = entry.min(until);
                    for (a, tn) in tnext.iter_mut().enumerate() {
                        *tn = next_boundary(&idx, a);
                    }
                    // Rounding may land a voxel short: step on until the
                    // voxel holds `until` (the voxels passed are before the
                    // sphere intervals in a cube without occupied voxels),
                    // so that the ray always advances past `until`.
                    loop {
                        let a = argmin3(&tnext);
                        if tnext[a] > until {
                            break;
                        }
                        t = tnext[a];
                        idx[a] += step[a];
                        if idx[a] < 0 || idx[a] >= dims[a] {
                            return at_end(t1);
                        }
                        tnext[a] = next_boundary(&idx, a);
                    }
                    // Step from here (jumping again could land on the
                    // same voxel and never advance).
                    b = [
                        idx[0] >> BLOCK_SHIFT,
                        idx[1] >> BLOCK_SHIFT,
                        idx[2] >> BLOCK_SHIFT,
                    ];
                    bl = self.block_linear(b[0] as usize, b[1] as usize, b[2] as usize);
                }
                if until >= texit {
                    for (a, tn) in tnext.iter_mut().enumerate() {
                        *tn = next_boundary(&idx, a);
                    }
                    continue;
                }
            }

            // Voxel by voxel inside this block, back to the jumps at each
            // sub-block boundary when another sub-block might be skipped.
            let slot = self.index[bl];
            let subs = self.sub_summary[bl];
            let (occ, unk) = (subs >> 8, subs & 0xff);
            let skippable = match stop {
                StopRule::OccupiedOrUnknown => !(occ | unk) & 0xff,
                _ => !occ & 0xff,
            };
            let shift = if skippable == 0 {
                BLOCK_SHIFT as i32
            } else {
                SUB_SHIFT
            };
            let cell = [idx[0] >> shift, idx[1] >> shift, idx[2] >> shift];
            loop {
                let a = argmin3(&tnext);
                let t_out = tnext[a];
                let vox = if slot == NO_BLOCK {
                    Default::default()
                } else {
                    self.blocks[slot as usize].get(voxel_linear(
                        idx[0] as usize & BLOCK_MASK,
                        idx[1] as usize & BLOCK_MASK,
                        idx[2] as usize & BLOCK_MASK,
                    ))
                };
                let hit = if vox.weight == 0 {
                    match stop {
                        StopRule::Occupied => false,
                        StopRule::OccupiedOrUnknown => true,
                        StopRule::OccupiedOrUnknownInside(spheres) => {
                            self.counts_unknown_reference(spans, spheres, idx, t, t_out)
                        }
                    }
                } else {
                    vox.tsdf < 0
                };
                if hit {
                    return RayHit {
                        distance: (t.max(0.0) as f64) * vs,
                        stop: if vox.weight == 0 {
                            RayStop::Unknown
                        } else {
                            RayStop::Occupied
                        },
                    };
                }
                t = t_out;
                idx[a] += step[a];
                if idx[a] < 0 || idx[a] >= dims[a] {
                    return at_end(t1);
                }
                if t > tmax {
                    return at_end(t as f64);
                }
                tnext[a] = next_boundary(&idx, a);
                if idx[a] >> shift != cell[a] {
                    break;
                }
            }
        }
    }

    /// Whether the unknown voxel `idx`, which the ray crosses over
    /// `[t_in, t_out]`, stops a ray under `OccupiedOrUnknownInside`: inside
    /// a shrunk interval it does, outside every grown one it does not, and
    /// in between its centre is tested.
    #[inline(always)]
    fn counts_unknown_reference(
        &self,
        spans: &[Span],
        spheres: &[Sphere],
        idx: [i32; 3],
        t_in: f32,
        t_out: f32,
    ) -> bool {
        let mut near = false;
        for sp in spans {
            if sp.inner.0 < t_out && sp.inner.1 > t_in {
                return true;
            }
            near |= sp.outer.0 < t_out && sp.outer.1 > t_in;
        }
        if !near {
            return false;
        }
        let c = self.voxel_center(idx[0] as i64, idx[1] as i64, idx[2] as i64);
        // A plain loop: `Iterator::any` here is not inlined.
        for s in spheres {
            if s.contains(&c) {
                return true;
            }
        }
        false
    }
}
