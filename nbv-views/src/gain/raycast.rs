//! The paper's gain, eq. (10)-(11).

use super::cover::PixelMask;
use super::{par_gains, GainConfig, RayTable};
use crate::error::ViewsError;
use nalgebra::{Isometry3, Point3};
use nbv_core::geom::isometry_is_finite;
use nbv_core::{
    Aabb, Behavior, Candidate, Connectivity, FeetPose, GainEvaluator, GroundMaps, PlanningContext,
    Poi, Ray, RayStop, Sphere, StopRule, VolumeMap,
};

/// The gain of Section III-D: a ray through each pixel of the virtual depth
/// image stops at an occupied voxel, or at an unknown voxel (EXPLORATION:
/// anywhere, [`StopRule::OccupiedOrUnknown`]; TARGET: only inside the POI
/// sphere, [`StopRule::OccupiedOrUnknownInside`], eq. 10); the view scores
/// `g_i = sum of delta^2` over the rays that stopped at an unknown voxel
/// (eq. 11), `delta` the distance travelled, metres. It rewards views that
/// see much unknown space (of the POI region in TARGET), far away.
///
/// Two refinements make the gain count only what the observation can
/// reveal (without them a view can keep a high gain that its observations
/// never deliver, and Algorithm 1 never ends):
///
/// - **The sensor's near limit.** A depth camera measures nothing closer
///   than `min_range` (z-depth; 0.5 m for the Xtion). A ray that meets
///   unknown space (or a surface) before that distance cannot reveal what
///   lies there or behind it: whatever is in that unknown space, the pixel
///   returns nothing the map can fuse. Such a ray scores 0. In TARGET this
///   matters most: the rule passes through unknown voxels outside the POI
///   sphere, so a view close to an unobserved occluder (a pen wall within
///   `min_range` of the camera) would count the POI's unknown voxels behind
///   it for ever.
/// - **EXPLORATION counts only unknown space that can matter**
///   ([`ExplorationReach`]): an unknown voxel counts when its ground cell
///   is connected to the robot's cell through cells that are not known to
///   be blocked (M2D cells that hold no occupied voxel in `[z_low, z_max]`).
///   Unknown space behind closed, observed walls can open no path to the
///   POI and is not worth a walk; a ray that stops there scores 0. The map
///   bounds limit the rest: a ray that leaves the map stops with
///   [`RayStop::LeftMap`], which scores 0.
///
/// Units: full-resolution pixels times m^2 (see [`crate::gain`]), so the
/// default `g_th` = 5500 applies at any virtual resolution.
///
/// TARGET fast path: a ray that never comes within one voxel of the POI
/// sphere cannot stop at a counted unknown voxel, so it is not cast, and
/// the others are cast only to one voxel past the sphere's far side. Nor is
/// a ray that crosses none of the boxes of
/// [`VolumeMap::unknown_cover`] (the map's boxes around the sphere's
/// unknown voxels, projected into the view), so a view costs little once
/// the POI is mostly observed. The near-limit test casts the first
/// `min_range` of a ray again only when the ray scored. The result is the
/// same as casting every ray to `max_range` (tested).
///
/// Upper bounds for lazy EvaluatePoses ([`GainEvaluator::bounds`], no ray
/// cast, both admissible, tested): TARGET from the unknown cover's boxes
/// projected into the view with their farthest distances; EXPLORATION per
/// 4 x 4 tile of pixels, from the distance by which every ray of the tile
/// must have stopped ([`VolumeMap::stops_every_ray_within`] along the
/// tile's centre ray: a ball that meets only non-empty voxels, or lies
/// outside the map). The EXPLORATION bound does not see whether a ray
/// stops at an occupied voxel (scoring 0) or an unknown one, so it is
/// about four times the gain in Scenario 1, which is enough to rule out 16
/// to 43 % of the candidates in its first three EXPLORATION iterations
/// (BENCHMARKS.md).
///
/// ```
/// use nbv_views::{GainConfig, RayCastGain};
/// let gain = RayCastGain::new(GainConfig { width: 80, height: 60, ..Default::default() })?;
/// assert_eq!(gain.config().pixel_weight(), 64.0);
/// # Ok::<(), nbv_views::ViewsError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct RayCastGain {
    table: RayTable,
}

impl Default for RayCastGain {
    fn default() -> Self {
        Self {
            table: RayTable::build(GainConfig::default()),
        }
    }
}

impl RayCastGain {
    /// The evaluator with a virtual camera; errors on a bad configuration.
    pub fn new(config: GainConfig) -> Result<Self, ViewsError> {
        Ok(Self {
            table: RayTable::new(config)?,
        })
    }

    /// The virtual camera.
    pub fn config(&self) -> &GainConfig {
        &self.table.config
    }

    /// The gain of one camera pose (optical frame, world), in full-resolution
    /// pixel units times m^2, with EXPLORATION counting unknown space
    /// anywhere (no [`ExplorationReach`]; see [`Self::view_gain_in`]).
    /// Thread-safe.
    pub fn view_gain<M: VolumeMap + ?Sized>(
        &self,
        map: &M,
        poi: &Poi,
        behavior: Behavior,
        view: &Isometry3<f64>,
    ) -> f64 {
        self.view_gain_in(map, poi, behavior, view, None)
    }

    /// [`Self::view_gain`] with EXPLORATION limited to the unknown space
    /// that `reach` says can matter (`None`: all of it;
    /// [`GainEvaluator::evaluate`] uses the reach of its planning context).
    /// TARGET ignores `reach`.
    pub fn view_gain_in<M: VolumeMap + ?Sized>(
        &self,
        map: &M,
        poi: &Poi,
        behavior: Behavior,
        view: &Isometry3<f64>,
        reach: Option<&ExplorationReach>,
    ) -> f64 {
        match behavior {
            Behavior::Exploration => self.exploration_gain(map, reach, view),
            Behavior::Target => self.target_gain(map, poi, &TargetCover::of(map, poi), view, true),
        }
    }

    /// The EXPLORATION gain of one view.
    fn exploration_gain<M: VolumeMap + ?Sized>(
        &self,
        map: &M,
        reach: Option<&ExplorationReach>,
        view: &Isometry3<f64>,
    ) -> f64 {
        let max_range = self.table.config.max_range;
        let near = &self.table.near;
        // Half a voxel past the stop: inside the unknown voxel that stopped
        // the ray, whose ground cell decides.
        let inside = 0.5 * map.voxel_size();
        self.table.sum_view(view, |i, ray| {
            let hit = map.cast(ray, max_range, &StopRule::OccupiedOrUnknown);
            if hit.stop != RayStop::Unknown || hit.distance < near[i] {
                return 0.0;
            }
            if let Some(r) = reach {
                if !r.matters(&ray.at(hit.distance + inside)) {
                    return 0.0;
                }
            }
            hit.distance * hit.distance
        })
    }

    /// The TARGET gain of one view.
    fn target_gain<M: VolumeMap + ?Sized>(
        &self,
        map: &M,
        poi: &Poi,
        cover: &TargetCover,
        view: &Isometry3<f64>,
        near_unknown_hides: bool,
    ) -> f64 {
        if cover.boxes.is_empty() || !isometry_is_finite(view) {
            return 0.0;
        }
        let max_range = self.table.config.max_range;
        let spheres = [*poi];
        let stop = StopRule::OccupiedOrUnknownInside(&spheres);
        // A voxel whose centre is inside the sphere lies within half a
        // voxel diagonal of it.
        let grown = Sphere {
            center: poi.center,
            radius: poi.radius + 0.87 * map.voxel_size(),
        };
        let near = &self.table.near;
        let ray_gain = |i: usize, ray: &Ray| match exit_distance(ray, &grown) {
            Some(t_exit) if t_exit > 0.0 => {
                let hit = map.cast(ray, max_range.min(t_exit), &stop);
                if hit.stop != RayStop::Unknown || hit.distance < near[i] {
                    return 0.0;
                }
                // The TARGET rule passes through unknown voxels outside the
                // sphere; one nearer than min_range hides the rest of the ray
                // from the sensor (the prospective score leaves such voxels
                // to be seen: only an occupied one hides the ray).
                let rule = if near_unknown_hides {
                    StopRule::OccupiedOrUnknown
                } else {
                    StopRule::Occupied
                };
                match map.cast(ray, near[i], &rule).stop {
                    RayStop::Unknown | RayStop::Occupied => 0.0,
                    RayStop::MaxRange | RayStop::LeftMap => hit.distance * hit.distance,
                }
            }
            _ => 0.0,
        };
        if !cover.use_mask {
            return self.table.sum_view(view, ray_gain);
        }
        let mask = PixelMask::of_boxes(&self.table.config.virtual_intrinsics(), view, &cover.boxes);
        self.table.sum_view_masked(view, &mask, ray_gain)
    }
}

impl RayCastGain {
    /// An admissible upper bound of [`Self::target_gain`] (see
    /// [`GainEvaluator::bounds`]): a ray scores only if it stops in a box of
    /// the cover, after at most the distance to that box's farthest corner,
    /// to the far side of the grown sphere, and `max_range`; the boxes
    /// farthest first, each pixel in a box's projection counts its box's
    /// squared distance. No rays are cast.
    fn target_bound(
        &self,
        poi: &Poi,
        voxel: f64,
        cover: &TargetCover,
        view: &Isometry3<f64>,
    ) -> f64 {
        if cover.boxes.is_empty() || !isometry_is_finite(view) {
            return 0.0;
        }
        let origin = nalgebra::Point3::from(view.translation.vector);
        let reach = self
            .table
            .config
            .max_range
            .min((poi.center - origin).norm() + poi.radius + 0.87 * voxel);
        // The cast returns distances rounded through f32 grid units: allow
        // a relative 1e-6 on the distance, and 1e-9 on the sum's rounding.
        let reach = reach * (1.0 + 1e-6) + 1e-9;
        let k = self.table.config.virtual_intrinsics();
        let sum = PixelMask::squared_reach_bound(&k, view, &cover.boxes, reach);
        if sum == 0.0 {
            // No pixel sees a box: the gain is exactly 0.
            return 0.0;
        }
        sum * (1.0 + 1e-6) * (1.0 + 1e-9) * self.table.weight
    }
}

impl RayCastGain {
    /// An admissible upper bound of [`Self::exploration_gain`] (see
    /// [`GainEvaluator::bounds`]), occlusion-aware: per tile of
    /// [`super::TILE`] x [`super::TILE`] pixels, the first ray parameter `t`
    /// (a multiple of four voxels) at which
    /// [`VolumeMap::stops_every_ray_within`] the ball of radius
    /// `t * chord` around the tile's centre ray: every pixel's ray passes
    /// through that ball at parameter `t`, so it has stopped (or left the
    /// map) by then and scores at most `t^2`; `max_range^2` when no such
    /// `t` is found before `max_range`, and nothing when `t` is nearer than
    /// every pixel's near limit (`min_range`). One lookup of a few blocks per
    /// step, no ray cast.
    fn exploration_bound<M: VolumeMap + ?Sized>(&self, map: &M, view: &Isometry3<f64>) -> f64 {
        if !isometry_is_finite(view) {
            return 0.0;
        }
        let max_range = self.table.config.max_range;
        let voxel = map.voxel_size();
        let step = 4.0 * voxel;
        let origin = Point3::from(view.translation.vector);
        let rot = view.rotation.to_rotation_matrix();
        let mut sum = 0.0;
        for tile in &self.table.tiles {
            let dir = rot * tile.dir;
            // A tenth of a voxel for the rounding of the traversal's
            // distances (f32 grid units).
            let reach = map
                .first_stopping_ball(origin, dir, tile.chord, step, max_range)
                .map_or(max_range, |t| t + 0.1 * voxel);
            let reach = reach.min(max_range);
            // Every ray of the tile stops before its pixel's near limit:
            // none scores.
            if reach < tile.near {
                continue;
            }
            sum += tile.pixels as f64 * reach * reach;
        }
        // The cast rounds its distances through f32 grid units (a relative
        // 1e-6 allowed, as for TARGET), and the sums round differently.
        sum * (1.0 + 1e-6) * (1.0 + 1e-9) * self.table.weight
    }
}

/// [`VolumeMap::unknown_cover`] of the POI sphere, and whether projecting
/// it into each view is worth it; found once for all views of a call.
struct TargetCover {
    boxes: Vec<Aabb>,
    use_mask: bool,
}

impl TargetCover {
    fn of<M: VolumeMap + ?Sized>(map: &M, poi: &Poi) -> Self {
        let mut boxes = Vec::new();
        map.unknown_cover(poi, &mut boxes);
        // The mask pays for itself when the cover is a small part of the
        // sphere (most of the POI observed); when the boxes fill half of
        // it or more, projecting them costs more than the rays it culls.
        // Either way the gain is the same.
        let cover_volume: f64 = boxes.iter().map(|b| b.extent().product()).sum();
        let sphere_volume = 4.0 / 3.0 * std::f64::consts::PI * poi.radius.powi(3);
        let use_mask = cover_volume < 0.5 * sphere_volume;
        Self { boxes, use_mask }
    }
}

/// Where unknown space can matter to EXPLORATION: the cells of M2D
/// connected (4-neighbours) to the robot's cell through cells that hold no
/// occupied voxel in `[z_low, z_max]` (free cells of M2D and cells of MU).
/// Unknown space in any other cell lies behind observed obstacles that
/// close it off from the robot: seeing it can open no path.
#[derive(Debug, Clone)]
pub struct ExplorationReach {
    conn: Connectivity,
    here: Option<u32>,
}

impl ExplorationReach {
    /// The reach of a robot with its feet at `feet` on `ground`. When the
    /// robot's cell is blocked or outside the maps, nothing matters.
    pub fn new(ground: &GroundMaps, feet: FeetPose) -> Self {
        let conn = Connectivity::new(&ground.known_blocked());
        let here = conn.label_at(feet.x, feet.y);
        Self { conn, here }
    }

    /// Whether unknown space at `p` (world) can matter.
    #[inline]
    pub fn matters(&self, p: &Point3<f64>) -> bool {
        self.here.is_some() && self.conn.label_at(p.x, p.y) == self.here
    }
}

/// The ray parameter where `ray` leaves `s`, or `None` when it misses.
#[inline]
pub(crate) fn exit_distance(ray: &Ray, s: &Sphere) -> Option<f64> {
    let (t0, t1) = sphere_interval(ray, s)?;
    let _ = t0;
    Some(t1)
}

/// Entry and exit ray parameters through a sphere, `None` when it misses.
#[inline]
pub(crate) fn sphere_interval(ray: &Ray, s: &Sphere) -> Option<(f64, f64)> {
    let oc = ray.origin - s.center;
    let b = ray.dir.dot(&oc);
    let c = oc.norm_squared() - s.radius * s.radius;
    let disc = b * b - c;
    if disc.is_nan() || disc <= 0.0 {
        return None;
    }
    let r = disc.sqrt();
    Some((-b - r, -b + r))
}

impl<M: VolumeMap + ?Sized> GainEvaluator<M> for RayCastGain {
    fn evaluate(
        &self,
        ctx: &PlanningContext<'_, M>,
        behavior: Behavior,
        views: &[Candidate],
        gains: &mut Vec<f64>,
    ) {
        match behavior {
            Behavior::Exploration => {
                let reach = ExplorationReach::new(ctx.ground, ctx.feet);
                par_gains(views, gains, |c| {
                    self.exploration_gain(ctx.map, Some(&reach), &c.view)
                })
            }
            Behavior::Target => {
                // Where the POI's unknown voxels are, once for all views.
                let cover = TargetCover::of(ctx.map, ctx.poi);
                par_gains(views, gains, |c| {
                    self.target_gain(ctx.map, ctx.poi, &cover, &c.view, true)
                });
            }
        }
    }

    /// The TARGET rule without the near-limit test on unknown space: a ray
    /// that meets unknown space outside the POI sphere within `min_range`
    /// still counts (exploring may show that space empty); one that meets an
    /// occupied voxel there, or an unknown voxel of the sphere nearer than
    /// `min_range`, does not. At least the TARGET gain, at most its bound.
    fn prospective_target(
        &self,
        ctx: &PlanningContext<'_, M>,
        views: &[Candidate],
        gains: &mut Vec<f64>,
    ) {
        let cover = TargetCover::of(ctx.map, ctx.poi);
        par_gains(views, gains, |c| {
            self.target_gain(ctx.map, ctx.poi, &cover, &c.view, false)
        });
    }

    /// TARGET: the unknown cover's boxes (`VolumeMap::unknown_cover`) projected
    /// with their farthest distances (no ray cast). EXPLORATION: per tile of
    /// pixels, the distance by which `VolumeMap::stops_every_ray_within`
    /// shows every ray of the tile stopped (no ray cast).
    fn bounds(
        &self,
        ctx: &PlanningContext<'_, M>,
        behavior: Behavior,
        views: &[Candidate],
        bounds: &mut Vec<f64>,
    ) {
        match behavior {
            Behavior::Exploration => {
                par_gains(views, bounds, |c| self.exploration_bound(ctx.map, &c.view));
            }
            Behavior::Target => {
                let cover = TargetCover::of(ctx.map, ctx.poi);
                let voxel = ctx.map.voxel_size();
                par_gains(views, bounds, |c| {
                    self.target_bound(ctx.poi, voxel, &cover, &c.view)
                });
            }
        }
    }
}
