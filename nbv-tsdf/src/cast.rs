//! Ray casting with the stop rules of eq. (10) and empty-space skipping
//! (Section III-D).
//!
//! A ray is marched through the voxel grid with the Amanatides-Woo traversal
//! in grid units (`f32`; the ray, its plane times `(p - o) / d` and the
//! cube geometry are module `traverse`'s, shared with the renderer),
//! visiting voxels in the order a naive voxel-by-voxel
//! march visits them. Before stepping voxel by voxel, the summary bits of
//! the 32^3-voxel super-block, of the 8^3 block and of the 4^3 sub-block
//! the ray is in are read: a cube that cannot stop the ray (see the crate
//! docs) is crossed in one jump to its exit face. Inside a block that has a
//! skippable sub-block the voxel steps return to these tests at each
//! sub-block face. Under the rules that unknown space outside spheres does
//! not stop (`Occupied`, `OccupiedOrUnknownInside`) a block distance field
//! (module `distance`) first lets the ray cross the whole cube of blocks
//! around it that holds no occupied voxel, up to the next sphere; under
//! `OccupiedOrUnknown` (the EXPLORATION gain) a second field does the same
//! for the cube of wholly empty blocks around it (observed free space).
//! Unallocated blocks are all unknown, so under `StopRule::Occupied`, and
//! outside the spheres of `OccupiedOrUnknownInside`, unobserved space is
//! skipped as fast as observed free space.
//!
//! For `OccupiedOrUnknownInside` (the TARGET gain), each sphere is turned
//! once per ray into two intervals of the ray parameter: where the ray is
//! within the sphere grown by half a voxel diagonal (outside it no voxel the
//! ray visits can have its centre inside the sphere) and within the sphere
//! shrunk by half a diagonal (inside it every visited voxel's centre is
//! inside). A cube without occupied voxels is skipped up to the next grown
//! interval, and an unknown voxel is tested against the sphere itself only
//! in the thin shell between the two. This gives exactly the stops of the
//! per-voxel rule, at a fraction of the cost.
//!
//! The returned distance is the ray parameter (metres) where the ray enters
//! the voxel it stopped in (0 when the origin is inside that voxel). Space
//! outside the grid never stops a ray: a ray that leaves the grid before
//! `max_range` returns [`RayStop::LeftMap`] with the distance of the exit
//! (0 when it never enters the grid).

use crate::traverse::{
    argmin3, cube_box, floor_clamp, sub_bit, sub_bits, GridRay, Offset, SUB_SHIFT, SUB_SIDE,
    SUPER_VOXELS,
};
use crate::volume::{
    voxel_linear, TsdfVolume, BLOCK_MASK, BLOCK_SHIFT, BLOCK_SIDE, HAS_OCCUPIED, HAS_UNKNOWN,
    NO_BLOCK, SUPER_SHIFT,
};
use nbv_core::nalgebra::Point3;
use nbv_core::{Ray, RayHit, RayStop, Sphere, StopRule};

/// The cast's rays: plane times `(p - o) / d` (see module `traverse`).
type CastRay = GridRay<Offset>;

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
    fn sphere_spans(&self, o: [f64; 3], d: [f64; 3], spheres: &[Sphere], out: &mut [Span]) {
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

    pub(crate) fn cast_ray(&self, ray: &Ray, max_range: f64, stop: &StopRule<'_>) -> RayHit {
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
                    self.sphere_spans(o, d, spheres, &mut inline);
                    &inline[..spheres.len()]
                } else {
                    let mut v = vec![Span::default(); spheres.len()];
                    self.sphere_spans(o, d, spheres, &mut v);
                    heap = v;
                    &heap
                }
            }
            _ => &[],
        };
        self.march(o64, dir, t_start, t1, tmax64, max_range, stop, spans)
    }

    /// The traversal proper (see the module docs); `t_start`, `t1` and
    /// `tmax64` in grid units.
    ///
    /// One function of about 300 lines, a hot kernel kept whole on
    /// purpose: the same traversal split into a driver and four functions
    /// (the block-level tests, the sub-block test, the jump and the voxel
    /// steps over a shared cursor), with results bit for bit the same, cast
    /// the EXPLORATION rays of the Scenario 1 map 4 % to 21 % slower per ray
    /// (thread CPU time, alternating rounds: the cursor and the jump left
    /// registers for memory). The pieces it shares with the renderer (the
    /// ray and its plane times, box exits, cube boxes, sub-block bits) are
    /// in module `traverse`.
    #[allow(clippy::too_many_arguments, clippy::too_many_lines)]
    #[inline(always)]
    fn march(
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
        let ray = CastRay::new(
            [o64.x as f32, o64.y as f32, o64.z as f32],
            [dir.x as f32, dir.y as f32, dir.z as f32],
        );
        let (o, d, step) = (ray.o, ray.d, ray.step);
        let tmax = tmax64 as f32;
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
        let next_boundary = |idx: &[i32; 3], a: usize| ray.exit_time(a, idx[a]);
        let mut tnext = [
            next_boundary(&idx, 0),
            next_boundary(&idx, 1),
            next_boundary(&idx, 2),
        ];
        let box_exit = |lo: [i32; 3], hi: [i32; 3]| ray.box_exit(lo, hi);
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
                let ss = sub_bits(subs, sub_bit(sc));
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
                            entry = entry.max(ray.entry_time(a, idx[a]));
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
                            self.counts_unknown(spans, spheres, idx, t, t_out)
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
    fn counts_unknown(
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

    /// Casts from `origin` along `dir` (any non-zero length); a convenience
    /// for callers without a [`Ray`].
    pub fn cast_from(
        &self,
        origin: Point3<f64>,
        dir: nbv_core::nalgebra::Vector3<f64>,
        max_range: f64,
        stop: &StopRule<'_>,
    ) -> RayHit {
        self.cast_ray(&Ray { origin, dir }, max_range, stop)
    }
}
