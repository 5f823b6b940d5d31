//! The five pluggable traits and the data that flows between them.
//!
//! Each trait has few required methods; everything else is a provided
//! convenience. Components write into buffers the caller owns (`out: &mut
//! Vec<_>`), so a planner loop allocates its scratch space once.

use crate::camera::{DepthFrame, Stamp};
use crate::candidate::{Behavior, Candidate};
use crate::error::{ExecError, LocalizationError, MapError};
use crate::geom::{Aabb, FeetPose, Poi, Ray, Sphere};
use crate::grid::{FreeRegion, GroundMapParams, GroundMaps, VoxelGrid};
use crate::regions::RobotRegions;
use crate::voxel::{RayHit, StopRule, VoxelState};
use nalgebra::{Isometry3, Point3};
use serde::{Deserialize, Serialize};

/// What one depth integration did.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct IntegrationStats {
    /// Pixels with a valid return that were fused.
    pub valid_pixels: usize,
    /// Voxels whose weight or value changed.
    pub updated_voxels: usize,
}

/// M3D: a volume of occupied / empty / unknown voxels (Section III).
/// Implementations: `nbv_tsdf::TsdfVolume`, `nbv_views::DenseStateMap`.
///
/// # What a map must write
///
/// Four methods: [`Self::voxel_size`], [`Self::bounds`], [`Self::state`]
/// and [`Self::cast`]. Everything else is provided, computed from the
/// voxel states by the functions of [`crate::derived`] (whose docs give
/// the voxel grid and the rules of the derived maps):
///
/// | method | provided version |
/// |---|---|
/// | [`Self::voxel_dims`] | the bounds' extent in whole voxels |
/// | [`Self::voxel_state`] | [`Self::state`] at the voxel's centre |
/// | [`Self::ground_maps`] | M2D, MU, frontier, M2D^e, voxel by voxel |
/// | [`Self::collision_grid`] | M'3D, voxel by voxel |
/// | [`Self::unknown_in_sphere`] | a count over the sphere's bounding box |
/// | [`Self::unknown_cover`] | one box per 8^3 voxels ([`crate::derived::RayEntry::Anywhere`]) |
/// | [`Self::stops_every_ray_within`] | `false` (nothing known) |
/// | [`Self::first_stopping_ball`] | the loop over `stops_every_ray_within` |
///
/// A map overrides a provided method only to answer faster (or tighter,
/// for the last three); an override of a derived map must give what the
/// provided version gives on the same voxel states (`nbv_tsdf` tests its
/// overrides that way). Fusing depth frames is the separate [`Fusion`].
///
/// Thread safety: the query methods take `&self` and must be callable from
/// many threads at once (gain evaluation casts rays in parallel), hence the
/// `Sync` bound.
pub trait VolumeMap: Sync {
    /// Edge of one voxel, metres (`e_3D`, default 0.011).
    fn voxel_size(&self) -> f64;
    /// The mapped volume, world, metres: the voxel grid starts at its
    /// `min` corner.
    fn bounds(&self) -> Aabb;
    /// State of the voxel containing `p`; outside the bounds is `Unknown`.
    fn state(&self, p: Point3<f64>) -> VoxelState;
    /// Casts `ray` up to `max_range` metres with the given stop rule.
    fn cast(&self, ray: &Ray, max_range: f64, stop: &StopRule<'_>) -> RayHit;

    /// Voxels along x, y and z of the grid (see [`crate::derived`]). The
    /// provided method rounds the bounds' extent up to whole voxels
    /// ([`crate::derived::grid_dims`]); a map that knows its dimensions
    /// should return them (they must agree).
    fn voxel_dims(&self) -> [usize; 3] {
        crate::derived::grid_dims(&self.bounds(), self.voxel_size())
    }
    /// State of voxel `v` of the grid (`v[a] < voxel_dims()[a]`; outside the
    /// grid is `Unknown`). The provided method asks [`Self::state`] at the
    /// voxel's centre; every derived map reads the voxels through this
    /// method, so a map with direct voxel access should override it.
    fn voxel_state(&self, v: [usize; 3]) -> VoxelState {
        let d = self.voxel_dims();
        if (0..3).any(|a| v[a] >= d[a]) {
            return VoxelState::Unknown;
        }
        self.state(crate::derived::voxel_center(
            &self.bounds().min,
            self.voxel_size(),
            v,
        ))
    }

    /// M2D, MU, their frontier and M2D^e (Section III-C, III-E), with the
    /// robot's `regions` freed ([`RobotRegions`]). Errors on invalid
    /// parameters or regions ([`MapError::InvalidParameter`]) and on maps
    /// too large ([`MapError::Memory`]). Provided:
    /// [`crate::derived::ground_maps`].
    fn ground_maps(
        &self,
        p: &GroundMapParams,
        regions: &RobotRegions,
    ) -> Result<GroundMaps, MapError> {
        crate::derived::ground_maps(self, p, regions)
    }
    /// M'3D: the collision grid at `p.cell` over `[z_min, z_max]` (Section
    /// III-E), with the robot's `regions` freed; errors as
    /// [`Self::ground_maps`]. Provided: [`crate::derived::collision_grid`].
    fn collision_grid(
        &self,
        p: &GroundMapParams,
        regions: &RobotRegions,
    ) -> Result<VoxelGrid, MapError> {
        crate::derived::collision_grid(self, p, regions)
    }
    /// Number of unknown voxels whose centre lies inside the sphere (Fig.
    /// 11). Provided: [`crate::derived::unknown_in_sphere`].
    fn unknown_in_sphere(&self, center: Point3<f64>, radius: f64) -> usize {
        crate::derived::unknown_in_sphere(self, center, radius)
    }

    /// Boxes (world, metres) that together hold every voxel at which a ray
    /// can stop under [`StopRule::OccupiedOrUnknownInside`]`(&[*sphere])`
    /// after travelling a non-zero distance: each such voxel's whole cube,
    /// widened by at least 2 % of a voxel for the rounding of a traversal,
    /// lies inside one box. A ray that crosses none of the boxes scores 0
    /// under the TARGET gain of eq. (11), so it need not be cast (Section
    /// III-D). `out` is cleared first; no boxes means no ray can score.
    /// The boxes must not depend on the number of threads.
    ///
    /// Those voxels are unknown with their centre inside the sphere; a map
    /// whose `cast` steps from voxel to face-adjacent voxel may leave out the
    /// ones whose six face neighbours all stop rays (occupied, or unknown
    /// inside the sphere), which no ray can enter
    /// ([`crate::derived::RayEntry::FaceNeighbours`]).
    ///
    /// The provided method gives one tight box per 8^3 voxels around the
    /// unknown voxels inside the sphere
    /// ([`crate::derived::unknown_cover`] with
    /// [`crate::derived::RayEntry::Anywhere`]: correct for any `cast` that
    /// stops in the grid's voxels).
    fn unknown_cover(&self, sphere: &Sphere, out: &mut Vec<Aabb>) {
        crate::derived::unknown_cover(self, sphere, crate::derived::RayEntry::Anywhere, out)
    }

    /// Whether a ray from `origin` that reaches any point within `radius`
    /// metres of `center` has stopped under [`StopRule::OccupiedOrUnknown`]
    /// (at an occupied or unknown voxel) or left the map before it, so that
    /// the [`RayHit::distance`] of [`Self::cast`] is at most the ray
    /// parameter of that point (with a margin for the traversal's
    /// rounding). Admissible bounds of the EXPLORATION gain are built on
    /// it. `false` is always a correct answer (the default: nothing known).
    fn stops_every_ray_within(
        &self,
        origin: Point3<f64>,
        center: Point3<f64>,
        radius: f64,
    ) -> bool {
        let _ = (origin, center, radius);
        false
    }
    /// The first ray parameter `t` of `step, step + step, ...` (a running
    /// sum, `t < max`, metres) at which
    /// [`Self::stops_every_ray_within`]`(origin, origin + dir * t, t *
    /// chord)` holds, or `None`: a distance by which every ray from
    /// `origin` that is within `t * chord` of `origin + dir * t` at
    /// parameter `t` has stopped. A map may skip the parameters at which it
    /// knows the answer is `false`; the result is that of this loop.
    fn first_stopping_ball(
        &self,
        origin: Point3<f64>,
        dir: nalgebra::Vector3<f64>,
        chord: f64,
        step: f64,
        max: f64,
    ) -> Option<f64> {
        let mut t = step;
        while t < max {
            if self.stops_every_ray_within(origin, origin + dir * t, t * chord) {
                return Some(t);
            }
            t += step;
        }
        None
    }
}

/// A map that depth frames are fused into (Section III: M3D is built by
/// KinectFusion from the head camera's frames). The planner needs it for
/// InitialScan and Observation; generators, evaluators and executors only
/// read the map ([`VolumeMap`]), so a read-only view of a map (a wrapper,
/// an analytic world) implements [`VolumeMap`] alone.
/// Implementations: `nbv_tsdf::TsdfVolume`, `nbv_views::DenseStateMap`.
pub trait Fusion: VolumeMap {
    /// Fuses one depth frame. A frame with a non-finite pose or a malformed
    /// image is an error and leaves the map unchanged.
    fn integrate(&mut self, frame: &DepthFrame) -> Result<IntegrationStats, MapError>;
}

/// Everything a generator, an evaluator and an executor's `plan` may read in
/// one iteration of Algorithm 1.
#[derive(Debug, Clone, Copy)]
pub struct PlanningContext<'a, M: ?Sized> {
    /// M3D.
    pub map: &'a M,
    /// The primary POI and its radius `r_poi`.
    pub poi: &'a Poi,
    /// Where the feet are now.
    pub feet: FeetPose,
    /// M2D, MU, M2D^e and frontier of this iteration (Generate2DMap).
    pub ground: &'a GroundMaps,
    /// M'3D of this iteration.
    pub collision: &'a VoxelGrid,
    /// The parameters the maps were built with.
    pub ground_params: &'a GroundMapParams,
    /// The robot's regions the maps were built with (the planner's
    /// [`crate::PlannerConfig::known_free`] plus the executor's body and
    /// swept regions of this iteration).
    pub regions: &'a RobotRegions,
}

/// Candidate triplets for the current behaviour (GenPOIViewPoses,
/// GenExplorationViewPoses) and the 2D pre-filter (FilterPoses).
pub trait ViewGenerator<M: VolumeMap + ?Sized> {
    /// Appends the candidates for `behavior` to `out` (which the caller clears).
    fn generate(&self, ctx: &PlanningContext<'_, M>, behavior: Behavior, out: &mut Vec<Candidate>);

    /// FilterPoses: removes the candidates that cannot be reached in 2D
    /// (Section III-E). The default keeps everything.
    fn filter(&self, ctx: &PlanningContext<'_, M>, candidates: &mut Vec<Candidate>) {
        let _ = (ctx, candidates);
    }
}

/// EvaluatePoses: one gain per candidate (Section III-D). One call per batch
/// so that implementations can parallelise; the output must not depend on
/// the number of threads.
pub trait GainEvaluator<M: VolumeMap + ?Sized> {
    /// Clears `gains` and writes one finite, non-negative gain per view, in order.
    fn evaluate(
        &self,
        ctx: &PlanningContext<'_, M>,
        behavior: Behavior,
        views: &[Candidate],
        gains: &mut Vec<f64>,
    );

    /// Admissible upper bounds of the gains [`Self::evaluate`] would give:
    /// clears `bounds` and writes one value per view, in order, with
    /// `bound >= gain` for each (`+inf` where nothing cheaper than the gain
    /// itself is known; NaN and negative values are errors). The planner
    /// computes exact gains in decreasing order of bound and only as far as
    /// Algorithm 1's choice needs them
    /// ([`crate::planner::lazy`]); the candidate chosen, the checks made and
    /// the reported best gain are those of evaluating every view. A bound
    /// that an exact gain exceeds ends the run with
    /// `PlannerError::Evaluator`.
    ///
    /// Bounds should cost a small part of an exact gain and must not depend
    /// on the number of threads. The provided method gives `+inf` for every
    /// view (no bound: every gain is computed, in one call of
    /// [`Self::evaluate`] over the whole batch).
    fn bounds(
        &self,
        ctx: &PlanningContext<'_, M>,
        behavior: Behavior,
        views: &[Candidate],
        bounds: &mut Vec<f64>,
    ) {
        let _ = (ctx, behavior);
        bounds.clear();
        bounds.resize(views.len(), f64::INFINITY);
    }

    /// The TARGET gains the views could have once the unknown space near
    /// each camera has been seen: what the planner's check for TARGET
    /// views left scores in EXPLORATION
    /// ([`crate::PlannerConfig::explore_only_for_target_views`]). Exploring
    /// reveals what lies around the places the robot may yet stand at, so a
    /// rule that scores a view 0 because unknown space hides the POI from
    /// its camera *nearby* (the sensor's near limit in nbv-views'
    /// `RayCastGain`) should not do so here. Clears `gains` and
    /// writes one finite, non-negative value per view, each at most the
    /// view's TARGET bound ([`Self::bounds`]); must not depend on the
    /// number of threads.
    ///
    /// The provided method gives the TARGET gains of [`Self::evaluate`]. An
    /// evaluator that wraps another (to log, to re-rank) must forward this
    /// method as it forwards `evaluate`: left to the provided one, the
    /// wrapper scores the check with the inner evaluator's plain TARGET
    /// gains, and a run can end where the inner evaluator would go on.
    fn prospective_target(
        &self,
        ctx: &PlanningContext<'_, M>,
        views: &[Candidate],
        gains: &mut Vec<f64>,
    ) {
        self.evaluate(ctx, Behavior::Target, views, gains);
    }
}

/// Result of a reachability check.
#[derive(Debug, Clone, PartialEq)]
pub enum PlanOutcome<P> {
    /// Collision-free primitive and a walk plan to its feet pose.
    Feasible(P),
    /// CheckMovPrimitiveCollisions failed: the primitive at `p_i` touches M'3D.
    PrimitiveCollision,
    /// PlanWalkTo failed.
    WalkInfeasible {
        /// Why (start in collision, no path, budget spent, ...).
        reason: String,
    },
}

/// A reachability check with its timing (Table II rows).
#[derive(Debug, Clone, PartialEq)]
pub struct PlanAttempt<P> {
    /// What the check found.
    pub outcome: PlanOutcome<P>,
    /// Wall time of CheckMovPrimitiveCollisions, seconds.
    pub collision_s: f64,
    /// Wall time of PlanWalkTo, seconds (0 when the collision check failed first).
    pub walk_plan_s: f64,
}

/// What executing a plan cost in robot time (Table II's WalkTo and
/// ExecuteMovPrimitive rows).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ExecutionReport {
    /// Robot time spent walking, seconds.
    pub walk_s: f64,
    /// Robot time spent playing the primitive, seconds.
    pub primitive_s: f64,
    /// Footsteps taken.
    pub steps: usize,
}

/// The robot: reachability (collision check and walk plan) and execution.
pub trait MotionExecutor<M: VolumeMap + ?Sized> {
    /// A reachability proof that `execute` can carry out (footsteps + primitive).
    type Plan;

    /// InitialScan: frames of the first look-around, handed to `sink` with
    /// their sensor poses. Returns the robot time it took, seconds.
    fn initial_scan(&mut self, sink: &mut dyn FnMut(DepthFrame)) -> Result<f64, ExecError>;

    /// CheckMovPrimitiveCollisions and PlanWalkTo for one candidate.
    fn plan(
        &mut self,
        ctx: &PlanningContext<'_, M>,
        candidate: &Candidate,
    ) -> Result<PlanAttempt<Self::Plan>, ExecError>;

    /// WalkTo and ExecuteMovPrimitive.
    fn execute(&mut self, plan: &Self::Plan) -> Result<ExecutionReport, ExecError>;

    /// Observation: the up-and-down head sweep with fusion enabled; then the
    /// robot returns to standing. Returns the robot time it took, seconds.
    fn observe(&mut self, sink: &mut dyn FnMut(DepthFrame)) -> Result<f64, ExecError>;

    /// Where the feet are now.
    fn feet_pose(&self) -> Result<FeetPose, ExecError>;

    /// What is known free because the robot's body is there now: the
    /// volume of its body at its current posture, in the executor's own
    /// frame of truth (where it believes it stands). Voxels there count as
    /// empty in M2D, MU, M2D^e and M'3D whatever was observed
    /// ([`RobotRegions::free`]): the body occupies that space,
    /// so no obstacle can. The default is none.
    ///
    /// A new robot needs them: its own body is in the map (or unknown under
    /// it), so without a region around the feet the robot's own cell of
    /// M2D^e is not free, FilterPoses (Section III-E: candidates connected
    /// to the robot's cell) removes every candidate, and the run ends with
    /// [`crate::Termination::NoCandidates`]. The planner then emits
    /// [`crate::Event::RobotCellBlocked`] (the examples' progress prints it
    /// as a warning). Return the body, not a ring around it: space next to
    /// the body that the camera has not seen is unknown, and a primitive
    /// whose arm moves there must be rejected.
    fn body_regions(&self) -> Vec<FreeRegion> {
        Vec::new()
    }

    /// What is known free because the robot's body has been there: the
    /// volume its body swept while walking (the walking posture along the
    /// steps it walked, in the executor's frame of truth), and at the start
    /// the volume it stands in. There, unknown voxels count as empty while
    /// observed occupied ones still count
    /// ([`RobotRegions::blind`]): the body passed without
    /// touching anything, but the executor's belief of where it walked may
    /// be off, so what the camera has seen wins. The default is none.
    fn blind_regions(&self) -> Vec<FreeRegion> {
        Vec::new()
    }
}

/// Where the sensor and the feet are (motion capture, odometry, ground truth).
pub trait Localizer {
    /// Camera-to-world pose of the optical frame at `stamp`.
    fn sensor_pose(&self, stamp: Stamp) -> Result<Isometry3<f64>, LocalizationError>;
    /// The current feet pose.
    fn feet_pose(&self) -> Result<FeetPose, LocalizationError>;
}
