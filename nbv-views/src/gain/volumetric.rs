//! Volumetric gains from the NBV literature, as compared by Delmerico et al.,
//! "A comparison of volumetric information gain metrics for active 3D object
//! reconstruction", Autonomous Robots 42 (2018), adapted to the ternary map
//! of this workspace (unknown / empty / occupied, no probabilities).
//!
//! Every ray of the virtual image is first cast with [`StopRule::Occupied`]
//! to `max_range` (the fast path of the map); the voxels before the stop are
//! then visited with [`march`] at one sample per voxel size (the trait has
//! no voxel iterator, so a voxel crossed at a corner may be missed or seen
//! twice). In TARGET only voxels inside the POI sphere count, and rays that
//! miss the sphere are not cast; in EXPLORATION every voxel counts.
//! Scores are per sample (voxel), times the pixel weight (full-resolution
//! pixels, see [`crate::gain`]).

use super::per_ray::march;
use super::raycast::sphere_interval;
use super::{par_gains, GainConfig, RayTable};
use crate::error::ViewsError;
use nalgebra::Isometry3;
use nbv_core::{
    Behavior, Candidate, GainEvaluator, PlanningContext, Poi, Ray, RayStop, StopRule, VolumeMap,
    VoxelState,
};
use serde::{Deserialize, Serialize};

/// Binary entropy of an occupancy probability, bits.
#[inline]
fn entropy(p: f64) -> f64 {
    if !(p > 0.0 && p < 1.0) {
        return 0.0;
    }
    -(p * p.log2() + (1.0 - p) * (1.0 - p).log2())
}

/// The parameter range along `ray` in which voxels count, clipped to
/// `[0, t_max]`: the POI sphere in TARGET, everything in EXPLORATION.
#[inline]
fn counted(ray: &Ray, poi: &Poi, behavior: Behavior, t_max: f64) -> Option<(f64, f64)> {
    let (a, b) = match behavior {
        Behavior::Exploration => (0.0, t_max),
        Behavior::Target => {
            let (a, b) = sphere_interval(ray, poi)?;
            (a.max(0.0), b.min(t_max))
        }
    };
    (b > a).then_some((a, b))
}

/// What one ray of the virtual image contributes.
trait RayKernel: Sync {
    fn ray<M: VolumeMap + ?Sized>(
        &self,
        map: &M,
        ray: &Ray,
        poi: &Poi,
        behavior: Behavior,
        max_range: f64,
    ) -> f64;
}

macro_rules! volumetric_gain {
    ($name:ident, $params:ty, $doc:literal) => {
        #[doc = $doc]
        #[derive(Debug, Clone, PartialEq)]
        pub struct $name {
            table: RayTable,
            params: $params,
        }

        impl Default for $name {
            fn default() -> Self {
                Self {
                    table: RayTable::build(GainConfig::default()),
                    params: <$params>::default(),
                }
            }
        }

        impl $name {
            /// The evaluator with a virtual camera and parameters; errors on
            /// a bad configuration.
            pub fn new(config: GainConfig, params: $params) -> Result<Self, ViewsError> {
                params.validate()?;
                Ok(Self {
                    table: RayTable::new(config)?,
                    params,
                })
            }

            /// The virtual camera.
            pub fn config(&self) -> &GainConfig {
                &self.table.config
            }

            /// The parameters.
            pub fn params(&self) -> &$params {
                &self.params
            }

            /// The gain of one camera pose (optical frame, world). Thread-safe.
            pub fn view_gain<M: VolumeMap + ?Sized>(
                &self,
                map: &M,
                poi: &Poi,
                behavior: Behavior,
                view: &Isometry3<f64>,
            ) -> f64 {
                let r = self.table.config.max_range;
                self.table
                    .sum_view(view, |_, ray| self.ray(map, ray, poi, behavior, r))
            }
        }

        impl<M: VolumeMap + ?Sized> GainEvaluator<M> for $name {
            fn evaluate(
                &self,
                ctx: &PlanningContext<'_, M>,
                behavior: Behavior,
                views: &[Candidate],
                gains: &mut Vec<f64>,
            ) {
                par_gains(views, gains, |c| {
                    self.view_gain(ctx.map, ctx.poi, behavior, &c.view)
                });
            }
        }
    };
}

/// No parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct NoParams;

impl NoParams {
    fn validate(&self) -> Result<(), ViewsError> {
        Ok(())
    }
}

volumetric_gain!(
    UnobservedVoxelGain,
    NoParams,
    "Unobserved-voxel count (Delmerico et al. 2018, \"unobserved voxel\"): \
     the number of unknown voxels each ray traverses before its first \
     occupied voxel or `max_range`. It rewards views that see much unknown \
     space, however deep, regardless of distance; unknown space in front of \
     the POI counts as much as the POI's own (in TARGET only voxels inside \
     the POI sphere count). Units: voxels times full-resolution pixel weight."
);

impl UnobservedVoxelGain {
    /// The evaluator with a virtual camera (it has no other parameter).
    pub fn with_config(config: GainConfig) -> Result<Self, ViewsError> {
        Self::new(config, NoParams)
    }
}

/// The counted stretch of a ray (see `counted`) that is visible: cut at
/// the first occupied voxel, found by one cast over the counted range.
#[inline]
fn visible_counted<M: VolumeMap + ?Sized>(
    map: &M,
    ray: &Ray,
    poi: &Poi,
    behavior: Behavior,
    max_range: f64,
) -> Option<(f64, f64)> {
    let (_, b) = counted(ray, poi, behavior, max_range)?;
    let end = map.cast(ray, b, &StopRule::Occupied).distance.min(b);
    counted(ray, poi, behavior, end)
}

impl RayKernel for UnobservedVoxelGain {
    fn ray<M: VolumeMap + ?Sized>(
        &self,
        map: &M,
        ray: &Ray,
        poi: &Poi,
        behavior: Behavior,
        max_range: f64,
    ) -> f64 {
        let Some((a, b)) = visible_counted(map, ray, poi, behavior, max_range) else {
            return 0.0;
        };
        let mut n = 0usize;
        march(map, ray, a, b, map.voxel_size(), |_, s| {
            n += usize::from(s == VoxelState::Unknown);
            true
        });
        n as f64
    }
}

/// Parameters of [`OcclusionAwareGain`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct OcclusionAwareParams {
    /// Occupancy probability given to unknown voxels (default 0.5: one bit of entropy).
    pub p_unknown: f64,
    /// Occupancy probability given to empty voxels (default 0.0: observed
    /// free space is certain, has no entropy and does not occlude; raise it
    /// to model an uncertain map as an occupancy grid would).
    pub p_empty: f64,
    /// A ray stops once its visibility falls below this (default 1e-4).
    pub min_visibility: f64,
}

impl Default for OcclusionAwareParams {
    fn default() -> Self {
        Self {
            p_unknown: 0.5,
            p_empty: 0.0,
            min_visibility: 1e-4,
        }
    }
}

impl OcclusionAwareParams {
    fn validate(&self) -> Result<(), ViewsError> {
        for (name, v) in [
            ("p_unknown", self.p_unknown),
            ("p_empty", self.p_empty),
            ("min_visibility", self.min_visibility),
        ] {
            if !(0.0..1.0).contains(&v) {
                return Err(ViewsError::InvalidParameter {
                    name,
                    value: v,
                    expected: "in [0, 1)",
                });
            }
        }
        Ok(())
    }
}

volumetric_gain!(
    OcclusionAwareGain,
    OcclusionAwareParams,
    "Occlusion-aware volumetric information (Delmerico et al. 2018, after \
     Isler et al. 2016): along each ray, up to its first occupied voxel, the \
     sum of `P_v(x) H(x)` where `H` is the binary entropy of the voxel's \
     occupancy probability (unknown 0.5, empty `p_empty`) and `P_v` the \
     probability that the voxel is visible, the product of `1 - p` of the \
     voxels before it. It rewards views that see unknown space close to the \
     observed boundary, and discounts unknown space hidden behind more \
     unknown space. Units: bits times full-resolution pixel weight."
);

impl RayKernel for OcclusionAwareGain {
    fn ray<M: VolumeMap + ?Sized>(
        &self,
        map: &M,
        ray: &Ray,
        poi: &Poi,
        behavior: Behavior,
        max_range: f64,
    ) -> f64 {
        let Some((a, b)) = visible_counted(map, ray, poi, behavior, max_range) else {
            return 0.0;
        };
        let p = &self.params;
        let (h_unknown, h_empty) = (entropy(p.p_unknown), entropy(p.p_empty));
        let mut vis = 1.0;
        let mut sum = 0.0;
        // Visibility depends on everything in front, so walk from the camera.
        march(map, ray, 0.0, b, map.voxel_size(), |t, s| {
            let (pr, h) = match s {
                VoxelState::Unknown => (p.p_unknown, h_unknown),
                VoxelState::Empty => (p.p_empty, h_empty),
                VoxelState::Occupied => return false,
            };
            if t >= a {
                sum += vis * h;
            }
            vis *= 1.0 - pr;
            vis >= p.min_visibility
        });
        sum
    }
}

/// Parameters of [`RearSideVoxelGain`] and [`RearSideEntropyGain`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RearSideParams {
    /// How deep behind the first occupied voxel to look, metres (default 0.1):
    /// the occupied band of a surface is crossed within this depth.
    pub max_depth: f64,
}

impl Default for RearSideParams {
    fn default() -> Self {
        Self { max_depth: 0.1 }
    }
}

impl RearSideParams {
    fn validate(&self) -> Result<(), ViewsError> {
        if !self.max_depth.is_finite() || self.max_depth <= 0.0 {
            return Err(ViewsError::InvalidParameter {
                name: "max_depth",
                value: self.max_depth,
                expected: "finite and > 0 metres",
            });
        }
        Ok(())
    }
}

volumetric_gain!(
    RearSideVoxelGain,
    RearSideParams,
    "Rear-side voxel count (Delmerico et al. 2018, \"rear side voxel\"): a \
     ray scores 1 when it hits an occupied voxel and the first non-occupied \
     voxel behind that surface (within `max_depth`) is unknown. It rewards \
     views of observed surfaces whose back is still unobserved, i.e. views \
     that look at the object from the side not yet seen (in TARGET the rear \
     voxel must lie inside the POI sphere). Units: rays times full-resolution \
     pixel weight."
);

/// Walks behind an occupied hit at `t_hit`: skips the occupied band, then
/// calls `f` for each further sample until it returns false, within `depth`.
#[inline]
fn behind<M: VolumeMap + ?Sized>(
    map: &M,
    ray: &Ray,
    t_hit: f64,
    depth: f64,
    mut f: impl FnMut(f64, VoxelState) -> bool,
) {
    let mut in_band = true;
    march(map, ray, t_hit, t_hit + depth, map.voxel_size(), |t, s| {
        if in_band && s == VoxelState::Occupied {
            return true;
        }
        in_band = false;
        f(t, s)
    });
}

/// The surface a rear-side gain looks behind: the distance to the first
/// occupied voxel along `ray`, within `max_range` and, in TARGET, before the
/// ray leaves the POI sphere; `None` when there is none.
fn rear_surface<M: VolumeMap + ?Sized>(
    map: &M,
    ray: &Ray,
    poi: &Poi,
    behavior: Behavior,
    max_range: f64,
) -> Option<f64> {
    let limit = match behavior {
        Behavior::Exploration => max_range,
        Behavior::Target => match sphere_interval(ray, poi) {
            Some((_, b)) if b > 0.0 => b.min(max_range),
            _ => return None,
        },
    };
    let hit = map.cast(ray, limit, &StopRule::Occupied);
    (hit.stop == RayStop::Occupied).then_some(hit.distance)
}

impl RayKernel for RearSideVoxelGain {
    fn ray<M: VolumeMap + ?Sized>(
        &self,
        map: &M,
        ray: &Ray,
        poi: &Poi,
        behavior: Behavior,
        max_range: f64,
    ) -> f64 {
        let Some(hit_distance) = rear_surface(map, ray, poi, behavior, max_range) else {
            return 0.0;
        };
        let mut score = 0.0;
        behind(map, ray, hit_distance, self.params.max_depth, |t, s| {
            let inside = behavior == Behavior::Exploration || poi.contains(&ray.at(t));
            if s == VoxelState::Unknown && inside {
                score = 1.0;
            }
            false
        });
        score
    }
}

volumetric_gain!(
    RearSideEntropyGain,
    RearSideParams,
    "Rear-side entropy (Delmerico et al. 2018, \"rear side entropy\"): for a \
     ray that hits an occupied voxel, the entropy (1 bit per unknown voxel) \
     of the unknown voxels directly behind the surface, up to the first \
     known voxel or `max_depth`. Like [`RearSideVoxelGain`] it rewards views \
     of surfaces with an unseen back, but weights them by how much unknown \
     space lies behind (in TARGET only voxels inside the POI sphere count). \
     Units: bits times full-resolution pixel weight."
);

impl RayKernel for RearSideEntropyGain {
    fn ray<M: VolumeMap + ?Sized>(
        &self,
        map: &M,
        ray: &Ray,
        poi: &Poi,
        behavior: Behavior,
        max_range: f64,
    ) -> f64 {
        let Some(hit_distance) = rear_surface(map, ray, poi, behavior, max_range) else {
            return 0.0;
        };
        let mut bits = 0.0;
        behind(map, ray, hit_distance, self.params.max_depth, |t, s| {
            if s != VoxelState::Unknown {
                return false;
            }
            if behavior == Behavior::Exploration || poi.contains(&ray.at(t)) {
                bits += 1.0;
            }
            true
        });
        bits
    }
}
