//! Ray casting with the stop rules of eq. (10) and empty-space skipping
//! (Section III-D).
//!
//! A ray is marched through the voxel grid with the Amanatides-Woo traversal
//! in grid units (`f32`), visiting voxels in the order a naive voxel-by-voxel
//! march visits them. Before stepping voxel by voxel through a block, the
//! block's summary bits are read: a block that cannot stop the ray (see the
//! crate docs) is crossed in one jump to its exit face. Unallocated blocks
//! are all unknown, so under `StopRule::Occupied`, and outside the spheres of
//! `OccupiedOrUnknownInside`, unobserved space is skipped as fast as observed
//! free space.
//!
//! The returned distance is the ray parameter (metres) where the ray enters
//! the voxel it stopped in (0 when the origin is inside that voxel). Space
//! outside the grid never stops a ray: a ray that leaves the grid before
//! `max_range` returns [`RayStop::LeftMap`] with the distance of the exit
//! (0 when it never enters the grid).

use crate::volume::{
    voxel_linear, TsdfVolume, BLOCK_MASK, BLOCK_SHIFT, BLOCK_SIDE, HAS_OCCUPIED, HAS_UNKNOWN,
    NO_BLOCK, SUPER_SHIFT,
};

/// Voxels along a super-block's edge.
const SUPER_VOXELS: i32 = 1 << SUPER_SHIFT;
use nbv_core::nalgebra::Point3;
use nbv_core::{Ray, RayHit, RayStop, Sphere, StopRule};

impl TsdfVolume {
    /// Whether a cube of `side` voxels (a block or a super-block) at cube
    /// coordinates `b` with summary `s` can be crossed without looking at
    /// its voxels.
    #[inline]
    fn skippable(&self, s: u8, b: [i32; 3], side: i32, stop: &StopRule<'_>) -> bool {
        match stop {
            StopRule::Occupied => s & HAS_OCCUPIED == 0,
            StopRule::OccupiedOrUnknown => s == 0,
            StopRule::OccupiedOrUnknownInside(spheres) => {
                s & HAS_OCCUPIED == 0
                    && (s & HAS_UNKNOWN == 0 || !self.cube_touches_spheres(b, side, spheres))
            }
        }
    }

    /// Whether any voxel centre of the cube `b` of `side` voxels may lie
    /// inside one of the spheres.
    fn cube_touches_spheres(&self, b: [i32; 3], side: i32, spheres: &[Sphere]) -> bool {
        let vs = self.cfg.voxel_size;
        spheres.iter().any(|s| {
            let mut d2 = 0.0;
            for (a, &ba) in b.iter().enumerate() {
                let lo = self.origin[a] + (ba as f64 * side as f64 + 0.5) * vs;
                let hi = lo + (side as f64 - 1.0) * vs;
                let c = s.center[a];
                let e = if c < lo {
                    lo - c
                } else if c > hi {
                    c - hi
                } else {
                    0.0
                };
                d2 += e * e;
            }
            d2 < s.radius * s.radius
        })
    }

    pub(crate) fn cast_ray(&self, ray: &Ray, max_range: f64, stop: &StopRule<'_>) -> RayHit {
        let vs = self.cfg.voxel_size;
        if max_range.is_nan() || max_range <= 0.0 {
            return RayHit {
                distance: 0.0,
                stop: RayStop::MaxRange,
            };
        }
        let n = ray.dir.norm();
        let left = |t: f64| RayHit {
            distance: t.max(0.0),
            stop: RayStop::LeftMap,
        };
        if !(n.is_finite() && n > 0.0 && ray.origin.iter().all(|v| v.is_finite())) {
            return left(0.0);
        }
        let dir = ray.dir / n;
        // Grid-unit origin and the slab test against [0, dims].
        let o64 = (ray.origin.coords - self.origin) / vs;
        let mut t0 = f64::NEG_INFINITY;
        let mut t1 = f64::INFINITY;
        for a in 0..3 {
            let (oa, da, na) = (o64[a], dir[a], self.dims[a] as f64);
            if da == 0.0 {
                if oa < 0.0 || oa >= na {
                    return left(0.0);
                }
            } else {
                let (mut ta, mut tb) = ((0.0 - oa) / da, (na - oa) / da);
                if ta > tb {
                    std::mem::swap(&mut ta, &mut tb);
                }
                t0 = t0.max(ta);
                t1 = t1.min(tb);
            }
        }
        let tmax64 = max_range / vs;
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
        let at_end = |t_exit: f64| {
            if t_exit > tmax64 {
                RayHit {
                    distance: max_range,
                    stop: RayStop::MaxRange,
                }
            } else {
                left(t_exit * vs)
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
            let p = o[a] + d[a] * t;
            idx[a] = (p.floor() as i32).clamp(0, dims[a] - 1);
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

        loop {
            if t > tmax {
                return at_end(t as f64);
            }
            let b = [
                idx[0] >> BLOCK_SHIFT,
                idx[1] >> BLOCK_SHIFT,
                idx[2] >> BLOCK_SHIFT,
            ];
            let bl = self.block_linear(b[0] as usize, b[1] as usize, b[2] as usize);
            // Two levels of skipping: the super-block, then the block.
            let sb = [
                idx[0] >> SUPER_SHIFT,
                idx[1] >> SUPER_SHIFT,
                idx[2] >> SUPER_SHIFT,
            ];
            let sl =
                (sb[2] as usize * self.sdims[1] + sb[1] as usize) * self.sdims[0] + sb[0] as usize;
            let jump = if self.skippable(self.super_summary[sl], sb, SUPER_VOXELS, stop) {
                Some((sb, SUPER_VOXELS))
            } else if self.skippable(self.summary[bl], b, BLOCK_SIDE as i32, stop) {
                Some((b, BLOCK_SIDE as i32))
            } else {
                None
            };
            if let Some((cube, side)) = jump {
                // Jump to the cube's exit face.
                let mut texit = f32::INFINITY;
                let mut ax = 0usize;
                for a in 0..3 {
                    if step[a] == 0 {
                        continue;
                    }
                    let face = if step[a] > 0 {
                        (cube[a] + 1) * side
                    } else {
                        cube[a] * side
                    };
                    let tt = (face as f32 - o[a]) * inv[a];
                    if tt < texit {
                        texit = tt;
                        ax = a;
                    }
                }
                let texit = texit.max(t);
                if texit as f64 >= t1 {
                    return at_end(t1);
                }
                if texit > tmax {
                    return at_end(texit as f64);
                }
                for a in 0..3 {
                    let lo = cube[a] * side;
                    if a == ax {
                        idx[a] = if step[a] > 0 { lo + side } else { lo - 1 };
                    } else {
                        let p = (o[a] + d[a] * texit).floor() as i32;
                        idx[a] = p.clamp(lo, lo + side - 1).clamp(0, dims[a] - 1);
                    }
                }
                if idx[ax] < 0 || idx[ax] >= dims[ax] {
                    return at_end(t1);
                }
                t = texit;
                for (a, tn) in tnext.iter_mut().enumerate() {
                    *tn = next_boundary(&idx, a);
                }
                continue;
            }

            // Voxel by voxel inside this block.
            let slot = self.index[bl];
            loop {
                let vox = if slot == NO_BLOCK {
                    Default::default()
                } else {
                    self.blocks[slot as usize][voxel_linear(
                        idx[0] as usize & BLOCK_MASK,
                        idx[1] as usize & BLOCK_MASK,
                        idx[2] as usize & BLOCK_MASK,
                    )]
                };
                let hit = if vox.weight == 0 {
                    match stop {
                        StopRule::Occupied => false,
                        StopRule::OccupiedOrUnknown => true,
                        StopRule::OccupiedOrUnknownInside(spheres) => {
                            let c = self.voxel_center(idx[0] as i64, idx[1] as i64, idx[2] as i64);
                            spheres.iter().any(|s| s.contains(&c))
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
                let a = if tnext[0] <= tnext[1] && tnext[0] <= tnext[2] {
                    0
                } else if tnext[1] <= tnext[2] {
                    1
                } else {
                    2
                };
                t = tnext[a];
                idx[a] += step[a];
                if idx[a] < 0 || idx[a] >= dims[a] {
                    return at_end(t1);
                }
                if t > tmax {
                    return at_end(t as f64);
                }
                tnext[a] = next_boundary(&idx, a);
                if idx[a] >> BLOCK_SHIFT != b[a] {
                    break;
                }
            }
        }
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
