//! [`DenseStateMap`]: a dense grid of voxel states implementing
//! [`VolumeMap`] and [`Fusion`], for tests, examples and as an exact
//! reference for the gains (its `cast` is an exact voxel traversal,
//! Amanatides and Woo 1987). Its derived maps (M2D, MU, M2D^e, M'3D, the
//! unknown count and cover) are the provided ones of [`nbv_core::derived`].
//!
//! It is not a TSDF: `integrate` carves the voxels a depth ray crosses as
//! empty and marks the voxel of the return occupied, nothing more. Use
//! `nbv_tsdf::TsdfVolume` for reconstruction.

use crate::error::ViewsError;
use nalgebra::{Point3, Vector3};
use nbv_core::derived::RayEntry;
use nbv_core::{
    Aabb, DepthFrame, Fusion, IntegrationStats, MapError, Ray, RayHit, RayStop, StopRule,
    VolumeMap, VoxelState,
};

/// Most voxels a [`DenseStateMap`] may hold (2^31, 2 GiB of states).
pub const MAX_DENSE_VOXELS: usize = 1 << 31;

/// A dense, axis-aligned grid of [`VoxelState`]s. Voxel `(i, j, k)` covers
/// `origin + [i, i+1) x [j, j+1) x [k, k+1)` voxels; outside is unknown.
#[derive(Debug, Clone, PartialEq)]
pub struct DenseStateMap {
    origin: Point3<f64>,
    voxel: f64,
    dims: [usize; 3],
    data: Vec<VoxelState>,
}

impl DenseStateMap {
    /// A map covering `bounds` (rounded up to whole voxels) with every voxel
    /// set to `fill`. Errors on a non-positive voxel size or too many voxels.
    pub fn new(bounds: Aabb, voxel: f64, fill: VoxelState) -> Result<Self, ViewsError> {
        if !voxel.is_finite() || voxel <= 0.0 {
            return Err(ViewsError::InvalidParameter {
                name: "voxel",
                value: voxel,
                expected: "finite and > 0 metres",
            });
        }
        let e = bounds.extent();
        let mut dims = [0usize; 3];
        let mut total = 1usize;
        for a in 0..3 {
            let n = (e[a] / voxel - 1e-9).ceil().max(1.0);
            if !n.is_finite() || n > MAX_DENSE_VOXELS as f64 {
                return Err(ViewsError::InvalidParameter {
                    name: "bounds extent / voxel",
                    value: n,
                    expected: "at most 2^31 voxels in all",
                });
            }
            dims[a] = n as usize;
            total = total.saturating_mul(dims[a]);
        }
        if total > MAX_DENSE_VOXELS {
            return Err(ViewsError::InvalidParameter {
                name: "bounds extent / voxel",
                value: total as f64,
                expected: "at most 2^31 voxels in all",
            });
        }
        Ok(Self {
            origin: bounds.min,
            voxel,
            dims,
            data: vec![fill; total],
        })
    }

    /// A map whose voxel states are `f(voxel centre)`.
    pub fn from_fn(
        bounds: Aabb,
        voxel: f64,
        f: impl Fn(&Point3<f64>) -> VoxelState,
    ) -> Result<Self, ViewsError> {
        let mut m = Self::new(bounds, voxel, VoxelState::Unknown)?;
        m.set_where(|p| Some(f(p)));
        Ok(m)
    }

    /// Sets every voxel for which `f(voxel centre)` is `Some(state)`.
    pub fn set_where(&mut self, f: impl Fn(&Point3<f64>) -> Option<VoxelState>) {
        let [nx, ny, nz] = self.dims;
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    if let Some(s) = f(&self.voxel_center(i, j, k)) {
                        self.data[(k * ny + j) * nx + i] = s;
                    }
                }
            }
        }
    }

    /// Voxels along x, y, z.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// Centre of voxel `(i, j, k)`, world, metres.
    pub fn voxel_center(&self, i: usize, j: usize, k: usize) -> Point3<f64> {
        self.origin + Vector3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * self.voxel
    }

    /// The voxel containing `p`, `None` outside or for NaN.
    pub fn voxel_of(&self, p: &Point3<f64>) -> Option<[usize; 3]> {
        let mut c = [0usize; 3];
        for a in 0..3 {
            let f = ((p[a] - self.origin[a]) / self.voxel).floor();
            if f.is_nan() || f < 0.0 || f >= self.dims[a] as f64 {
                return None;
            }
            c[a] = f as usize;
        }
        Some(c)
    }

    #[inline]
    fn idx(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    /// State of voxel `(i, j, k)`; out of bounds is unknown.
    pub fn get(&self, c: [usize; 3]) -> VoxelState {
        if c[0] < self.dims[0] && c[1] < self.dims[1] && c[2] < self.dims[2] {
            self.data[self.idx(c)]
        } else {
            VoxelState::Unknown
        }
    }

    /// Sets the voxel containing `p` (ignored outside the map).
    pub fn set_point(&mut self, p: &Point3<f64>, s: VoxelState) {
        if let Some(c) = self.voxel_of(p) {
            let i = self.idx(c);
            self.data[i] = s;
        }
    }

    fn aabb(&self) -> Aabb {
        let max = self.origin
            + Vector3::new(
                self.dims[0] as f64,
                self.dims[1] as f64,
                self.dims[2] as f64,
            ) * self.voxel;
        Aabb {
            min: self.origin,
            max,
        }
    }

    #[inline]
    fn stops(&self, c: [usize; 3], stop: &StopRule<'_>) -> Option<RayStop> {
        match self.data[self.idx(c)] {
            VoxelState::Occupied => Some(RayStop::Occupied),
            VoxelState::Empty => None,
            VoxelState::Unknown => match stop {
                StopRule::Occupied => None,
                StopRule::OccupiedOrUnknown => Some(RayStop::Unknown),
                StopRule::OccupiedOrUnknownInside(spheres) => {
                    let p = self.voxel_center(c[0], c[1], c[2]);
                    spheres
                        .iter()
                        .any(|s| s.contains(&p))
                        .then_some(RayStop::Unknown)
                }
            },
        }
    }
}

impl VolumeMap for DenseStateMap {
    fn voxel_size(&self) -> f64 {
        self.voxel
    }

    fn bounds(&self) -> Aabb {
        self.aabb()
    }

    fn state(&self, p: Point3<f64>) -> VoxelState {
        self.voxel_of(&p)
            .map_or(VoxelState::Unknown, |c| self.data[self.idx(c)])
    }

    fn cast(&self, ray: &Ray, max_range: f64, stop: &StopRule<'_>) -> RayHit {
        let left = |d: f64| RayHit {
            distance: d,
            stop: RayStop::LeftMap,
        };
        if max_range.is_nan()
            || max_range <= 0.0
            || !ray
                .origin
                .iter()
                .chain(ray.dir.iter())
                .all(|v| v.is_finite())
        {
            return left(0.0);
        }
        let Some((t0, t1)) = self.aabb().ray_interval(ray) else {
            return left(0.0);
        };
        if t1 < 0.0 {
            return left(0.0);
        }
        let t_start = t0.max(0.0);
        if t_start > max_range {
            return RayHit {
                distance: max_range,
                stop: RayStop::MaxRange,
            };
        }
        let p = ray.at(t_start);
        let mut c = [0i64; 3];
        let mut step = [0i64; 3];
        let mut t_max = [f64::INFINITY; 3];
        let mut t_delta = [f64::INFINITY; 3];
        for a in 0..3 {
            let f = ((p[a] - self.origin[a]) / self.voxel).floor() as i64;
            c[a] = f.clamp(0, self.dims[a] as i64 - 1);
            let d = ray.dir[a];
            if d > 0.0 {
                step[a] = 1;
                let b = self.origin[a] + (c[a] + 1) as f64 * self.voxel;
                t_max[a] = (b - ray.origin[a]) / d;
                t_delta[a] = self.voxel / d;
            } else if d < 0.0 {
                step[a] = -1;
                let b = self.origin[a] + c[a] as f64 * self.voxel;
                t_max[a] = (b - ray.origin[a]) / d;
                t_delta[a] = -self.voxel / d;
            }
        }
        let mut t_enter = t_start;
        loop {
            if t_enter > max_range {
                return RayHit {
                    distance: max_range,
                    stop: RayStop::MaxRange,
                };
            }
            let cu = [c[0] as usize, c[1] as usize, c[2] as usize];
            if let Some(s) = self.stops(cu, stop) {
                return RayHit {
                    distance: t_enter,
                    stop: s,
                };
            }
            let a = if t_max[0] <= t_max[1] && t_max[0] <= t_max[2] {
                0
            } else if t_max[1] <= t_max[2] {
                1
            } else {
                2
            };
            t_enter = t_max[a].max(t_enter);
            c[a] += step[a];
            t_max[a] += t_delta[a];
            if c[a] < 0 || c[a] >= self.dims[a] as i64 {
                return if t_enter > max_range {
                    RayHit {
                        distance: max_range,
                        stop: RayStop::MaxRange,
                    }
                } else {
                    left(t_enter)
                };
            }
        }
    }

    fn voxel_dims(&self) -> [usize; 3] {
        self.dims
    }

    fn voxel_state(&self, v: [usize; 3]) -> VoxelState {
        self.get(v)
    }

    /// The provided cover, leaving out the unknown voxels no ray can enter:
    /// `cast` steps from voxel to face-adjacent voxel
    /// ([`RayEntry::FaceNeighbours`]).
    fn unknown_cover(&self, sphere: &nbv_core::Sphere, out: &mut Vec<Aabb>) {
        nbv_core::derived::unknown_cover(self, sphere, RayEntry::FaceNeighbours, out)
    }
}

impl Fusion for DenseStateMap {
    fn integrate(&mut self, frame: &DepthFrame) -> Result<IntegrationStats, MapError> {
        if !nbv_core::geom::isometry_is_finite(&frame.pose) {
            return Err(MapError::NonFinitePose);
        }
        frame.validate()?;
        let k = &frame.intrinsics;
        let mut stats = IntegrationStats::default();
        let o = Point3::from(frame.pose.translation.vector);
        let step = self.voxel * 0.5;
        for v in 0..k.height {
            for u in 0..k.width {
                let Some(z) = frame.image.get(u, v) else {
                    continue;
                };
                let z = z as f64;
                if z < k.min_range || z > k.max_range {
                    continue;
                }
                stats.valid_pixels += 1;
                let r = k.pixel_ray(u, v);
                let dist = z * r.norm();
                let dir = frame.pose.rotation * r.normalize();
                let mut t = 0.0;
                while t < dist - self.voxel {
                    if let Some(c) = self.voxel_of(&(o + dir * t)) {
                        let i = self.idx(c);
                        if self.data[i] != VoxelState::Empty {
                            self.data[i] = VoxelState::Empty;
                            stats.updated_voxels += 1;
                        }
                    }
                    t += step;
                }
                if let Some(c) = self.voxel_of(&(o + dir * dist)) {
                    let i = self.idx(c);
                    if self.data[i] != VoxelState::Occupied {
                        self.data[i] = VoxelState::Occupied;
                        stats.updated_voxels += 1;
                    }
                }
            }
        }
        Ok(stats)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bx(a: [f64; 3], b: [f64; 3]) -> Aabb {
        Aabb::new(Point3::from(a), Point3::from(b)).unwrap()
    }

    #[test]
    fn cast_stops_at_the_first_unknown_voxel_boundary() {
        // Empty for x < 1.0, unknown beyond; 1 cm voxels.
        let m = DenseStateMap::from_fn(bx([0.0, -0.5, -0.5], [2.0, 0.5, 0.5]), 0.01, |p| {
            if p.x < 1.0 {
                VoxelState::Empty
            } else {
                VoxelState::Unknown
            }
        })
        .unwrap();
        let r = Ray::new(Point3::new(0.2, 0.0, 0.0), Vector3::new(1.0, 0.3, 0.1)).unwrap();
        let h = m.cast(&r, 5.0, &StopRule::OccupiedOrUnknown);
        assert_eq!(h.stop, RayStop::Unknown);
        let expect = 0.8 / r.dir.x;
        assert!(
            (h.distance - expect).abs() < 1e-9,
            "{} vs {expect}",
            h.distance
        );
        let h = m.cast(&r, 0.5, &StopRule::OccupiedOrUnknown);
        assert_eq!((h.stop, h.distance), (RayStop::MaxRange, 0.5));
        let h = m.cast(&r, 5.0, &StopRule::Occupied);
        assert_eq!(h.stop, RayStop::LeftMap);
    }

    #[test]
    fn ground_maps_see_unknown_and_occupied_columns() {
        let mut m = DenseStateMap::new(
            bx([0.0, 0.0, 0.0], [1.0, 1.0, 1.0]),
            0.05,
            VoxelState::Empty,
        )
        .unwrap();
        m.set_point(&Point3::new(0.12, 0.12, 0.5), VoxelState::Occupied);
        m.set_point(&Point3::new(0.62, 0.12, 0.5), VoxelState::Unknown);
        let g = m
            .ground_maps(
                &nbv_core::GroundMapParams {
                    dilation: 0,
                    ..Default::default()
                },
                &nbv_core::RobotRegions::none(),
            )
            .unwrap();
        assert!(*g.m2d.at_world(0.12, 0.12).unwrap());
        assert!(!*g.mu.at_world(0.12, 0.12).unwrap());
        assert!(*g.mu.at_world(0.62, 0.12).unwrap());
        assert_eq!(g.m2d.count(), 2);
        assert_eq!(g.frontier.len(), 1);
        assert_eq!(m.unknown_in_sphere(Point3::new(0.62, 0.12, 0.5), 0.05), 1);
    }
}
