//! Write your own gain from a per-ray score: [`RayScore`] and [`PerRayGain`].

use super::{par_gains, GainConfig, RayTable};
use crate::error::ViewsError;
use nbv_core::{
    Behavior, Candidate, GainEvaluator, PlanningContext, Poi, Ray, RayHit, StopRule, VolumeMap,
    VoxelState,
};

/// Where a ray stops before it is scored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopPolicy {
    /// Eq. (10) by behaviour: TARGET stops at occupied voxels and at unknown
    /// voxels inside the POI sphere, EXPLORATION at any occupied or unknown
    /// voxel (default).
    #[default]
    Paper,
    /// Only at occupied voxels (unknown space is seen through).
    Occupied,
    /// At any occupied or unknown voxel, in both behaviours.
    OccupiedOrUnknown,
}

/// What a [`RayScore`] sees of the iteration: the map, the POI, the
/// behaviour and the range limit.
#[derive(Clone, Copy)]
pub struct RayContext<'a> {
    /// M3D.
    pub map: &'a dyn VolumeMap,
    /// The primary POI.
    pub poi: &'a Poi,
    /// The behaviour being evaluated.
    pub behavior: Behavior,
    /// Longest ray, metres ([`GainConfig::max_range`]).
    pub max_range: f64,
}

/// One cast ray of a virtual depth image.
#[derive(Clone, Copy)]
pub struct RaySample<'a> {
    /// Pixel `(u, v)` of the virtual image.
    pub pixel: (usize, usize),
    /// The world ray (origin at the camera, unit direction).
    pub ray: &'a Ray,
    /// Where and why it stopped under the evaluator's [`StopPolicy`].
    pub hit: &'a RayHit,
    /// The iteration.
    pub ctx: &'a RayContext<'a>,
}

/// A per-ray score: the gain of a view is the sum of the scores of its rays,
/// times the pixel weight (full-resolution pixel units, see
/// [`crate::gain`]). Any `Fn(&RaySample) -> f64 + Sync` closure is one.
///
/// Scores must be finite and `>= 0`: the planner stops with
/// `PlannerError::Evaluator` on a gain that is not.
pub trait RayScore: Sync {
    /// The score of one ray.
    fn score(&self, sample: &RaySample<'_>) -> f64;
}

impl<F> RayScore for F
where
    F: Fn(&RaySample<'_>) -> f64 + Sync,
{
    fn score(&self, sample: &RaySample<'_>) -> f64 {
        self(sample)
    }
}

/// A [`GainEvaluator`] from a per-ray score: casts one ray per virtual pixel
/// with the [`StopPolicy`] and sums the scores. Parallel over views and
/// deterministic like every evaluator of [`crate::gain`].
///
/// A gain that counts the rays ending in unknown space, ignoring distance:
///
/// ```
/// use nbv_core::{nalgebra::{Point3, Vector3, Isometry3, UnitQuaternion}, Aabb, Behavior, VoxelState};
/// use nbv_views::{DenseStateMap, GainConfig, PerRayGain, RaySample};
///
/// let gain = PerRayGain::new(GainConfig::default(), |s: &RaySample| {
///     if s.hit.is_unknown() { 1.0 } else { 0.0 }
/// })?;
///
/// // A room that is empty up to x = 1 m and unknown beyond; the camera looks along +x.
/// let bounds = Aabb::new(Point3::new(-0.5, -1.5, -1.5), Point3::new(2.0, 1.5, 1.5))?;
/// let map = DenseStateMap::from_fn(bounds, 0.05, |p| {
///     if p.x < 1.0 { VoxelState::Empty } else { VoxelState::Unknown }
/// })?;
/// let look_along_x = UnitQuaternion::face_towards(&Vector3::x(), &-Vector3::z());
/// let view = Isometry3::from_parts(Point3::origin().into(), look_along_x);
/// let poi = nbv_core::Sphere { center: Point3::new(1.5, 0.0, 0.0), radius: 0.5 };
/// let g = gain.view_gain(&map, &poi, Behavior::Exploration, &view);
/// assert_eq!(g, 640.0 * 480.0); // every ray, in full-resolution pixels
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// Plug it into the planner as the `E` of `Planner<M, G, E, X>`.
#[derive(Debug, Clone)]
pub struct PerRayGain<S> {
    table: RayTable,
    score: S,
    stop: StopPolicy,
}

impl<S: RayScore> PerRayGain<S> {
    /// A gain from a score with the [`StopPolicy::Paper`] stop rule; errors on
    /// a bad virtual camera.
    pub fn new(config: GainConfig, score: S) -> Result<Self, ViewsError> {
        Ok(Self {
            table: RayTable::new(config)?,
            score,
            stop: StopPolicy::Paper,
        })
    }

    /// The same gain with another stop rule.
    pub fn with_stop(mut self, stop: StopPolicy) -> Self {
        self.stop = stop;
        self
    }

    /// The virtual camera.
    pub fn config(&self) -> &GainConfig {
        &self.table.config
    }

    /// The score.
    pub fn score(&self) -> &S {
        &self.score
    }

    /// The gain of one camera pose (optical frame, world). Thread-safe.
    pub fn view_gain<M: VolumeMap>(
        &self,
        map: &M,
        poi: &Poi,
        behavior: Behavior,
        view: &nalgebra::Isometry3<f64>,
    ) -> f64 {
        let spheres = [*poi];
        let stop = match (self.stop, behavior) {
            (StopPolicy::Paper, Behavior::Target) => StopRule::OccupiedOrUnknownInside(&spheres),
            (StopPolicy::Paper, Behavior::Exploration) | (StopPolicy::OccupiedOrUnknown, _) => {
                StopRule::OccupiedOrUnknown
            }
            (StopPolicy::Occupied, _) => StopRule::Occupied,
        };
        let ctx = RayContext {
            map,
            poi,
            behavior,
            max_range: self.table.config.max_range,
        };
        let w = self.table.config.width;
        self.table.sum_view(view, |i, ray| {
            let hit = map.cast(ray, ctx.max_range, &stop);
            self.score.score(&RaySample {
                pixel: (i % w, i / w),
                ray,
                hit: &hit,
                ctx: &ctx,
            })
        })
    }
}

impl<M: VolumeMap, S: RayScore> GainEvaluator<M> for PerRayGain<S> {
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

/// Walks `ray` from `t_from` to `t_to` metres in steps of `step` metres,
/// calling `f(t, state)` with the state at the middle of each step
/// (`t = t_from + (k + 1/2) step`), until `f` returns `false`. Returns the
/// number of samples visited. With `step` = the voxel size this visits
/// about one sample per voxel (a voxel crossed at a corner may be missed or
/// seen twice); it allocates nothing. A non-positive or NaN `step` visits nothing.
pub fn march<M: VolumeMap + ?Sized>(
    map: &M,
    ray: &Ray,
    t_from: f64,
    t_to: f64,
    step: f64,
    mut f: impl FnMut(f64, VoxelState) -> bool,
) -> usize {
    if step.is_nan() || step <= 0.0 || t_to.is_nan() || t_from.is_nan() || t_to <= t_from {
        return 0;
    }
    let n = ((t_to - t_from) / step).ceil().min(1e7) as usize;
    for k in 0..n {
        let t = t_from + (k as f64 + 0.5) * step;
        if t > t_to {
            return k;
        }
        if !f(t, map.state(ray.at(t))) {
            return k + 1;
        }
    }
    n
}
