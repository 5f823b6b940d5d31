//! Reachability of a candidate (Algorithm 1, line 20; Section III-E):
//! CheckMovPrimitiveCollisions (every sample of the candidate's primitive,
//! with the feet at `p_i`, against M'3D) and then PlanWalkTo: the walking
//! posture at `p_i`, footsteps from the current feet pose to `p_i` on M2D^e
//! searched with the whole walking body tested at every step
//! ([`crate::walk::WalkStepCheck`]), then the whole body along the plan's
//! steps against M'3D ([`crate::walk::WalkClearance::check`], the last
//! word). This is the `plan` half of the
//! NAO's `MotionExecutor`; the execution half belongs to the simulated and
//! the real robot.
//!
//! The robot's own body is never an obstacle: the cells and voxels it
//! occupies now, and the unknown ones it has swept while walking, are freed
//! by the planner (`MotionExecutor::body_regions` and `blind_regions`, see
//! [`crate::known_free`]) before M2D^e and M'3D are built.

use crate::error::NaoError;
use crate::library::{PrimitiveLibrary, PrimitiveSet};
use crate::model::NaoModel;
use crate::walk::{WalkClearance, WalkStepCheck};
use nbv_core::{
    Candidate, ExecError, FeetPose, FreeRegion, Grid2D, PlanAttempt, PlanOutcome, PlanningContext,
    PrimitiveId, PrimitiveView, VolumeMap,
};
use nbv_kin::footstep::{
    FootstepError, FootstepMap, FootstepParams, FootstepPlan, FootstepPlanner, FootstepReach,
    FootstepWorkspace, StepCheck,
};
use nbv_kin::{Configuration, GridContact, KinWorkspace, PosedShape};
use serde::{Deserialize, Serialize};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// A reachability proof: the walk and the primitive to play at its end.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NaoPlan {
    /// Footsteps from the current feet pose to `feet_goal` (PlanWalkTo).
    pub footsteps: FootstepPlan,
    /// The primitive to play once there (ExecuteMovPrimitive).
    pub primitive: PrimitiveId,
    /// `p_i`, the feet pose the primitive was checked at.
    pub feet_goal: FeetPose,
}

/// Collision check of primitives and footstep planning for the NAO.
#[derive(Debug, Clone)]
pub struct NaoReachability {
    /// The robot model (collision primitives posed by FK).
    pub model: Arc<NaoModel>,
    /// The primitive library the candidates' ids refer to.
    pub library: Arc<PrimitiveLibrary>,
    /// PlanWalkTo (default: the NAO's step set and the paper's tolerances).
    pub planner: FootstepPlanner,
    /// The whole-body check of each footstep plan (default
    /// `Some(WalkClearance::default())`); `None` keeps only the soles out
    /// of M2D^e, as the paper's planner does. Known problem: at the coarse
    /// set-up (2 cm voxels) it makes every TARGET walk of Scenario 1
    /// infeasible at the start (RForeArm within 3 cm of an occupied or
    /// unknown cell of M'3D while turning in place; cause not found yet);
    /// without it the standard method touches a barrier in Scenario 2.
    pub walk_clearance: Option<WalkClearance>,
    /// The footstep planner's admissible bound for the last M2D^e seen
    /// (built once per map, reused for every candidate of an iteration).
    walk_cache: WalkCache,
}

/// The last M2D^e that [`NaoReachability::plan`] planned on, with its
/// [`FootstepReach`] and the footstep parameters it was built with. A
/// query on an equal grid and equal parameters reuses it; anything else
/// rebuilds it. Cloning gives an empty cache.
#[derive(Debug, Default)]
struct WalkCache {
    slot: Mutex<Option<Arc<CachedReach>>>,
}

#[derive(Debug)]
struct CachedReach {
    grid: Grid2D<bool>,
    params: FootstepParams,
    reach: FootstepReach,
}

impl Clone for WalkCache {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl From<NaoError> for ExecError {
    fn from(e: NaoError) -> Self {
        match e {
            NaoError::UnknownPrimitive { .. } | NaoError::InvalidParameter { .. } => {
                ExecError::invalid_request_from("", e)
            }
            other => ExecError::other_from("", other),
        }
    }
}

impl NaoReachability {
    /// Reachability with the default footstep planner. Errors when the
    /// library was generated for another model or camera mount.
    pub fn new(model: Arc<NaoModel>, library: Arc<PrimitiveLibrary>) -> Result<Self, NaoError> {
        library.check_compatible(model.robot.joint_names(), &model.mount)?;
        library.validate()?;
        Ok(Self {
            model,
            library,
            planner: FootstepPlanner::default(),
            walk_clearance: Some(WalkClearance::default()),
            walk_cache: WalkCache::default(),
        })
    }

    /// PlanWalkTo on `grid` (M2D^e): the footstep planner with its
    /// admissible bound ([`FootstepPlanner::plan_on_bounded`]), the bound
    /// built once per map and parameters and reused while they stay the
    /// same. A goal the bound rejects is [`FootstepError::NotConnected`]
    /// without a search; every other query gives what
    /// [`FootstepPlanner::plan`] gives.
    pub fn plan_walk(
        &self,
        grid: &Grid2D<bool>,
        start: FeetPose,
        goal: FeetPose,
    ) -> Result<FootstepPlan, FootstepError> {
        self.plan_walk_with(grid, start, goal, None)
    }

    /// [`Self::plan_walk`] whose search also applies `check` to its steps
    /// ([`FootstepPlanner::plan_on_checked`]) when there is one.
    pub fn plan_walk_with(
        &self,
        grid: &Grid2D<bool>,
        start: FeetPose,
        goal: FeetPose,
        check: Option<&mut dyn StepCheck>,
    ) -> Result<FootstepPlan, FootstepError> {
        let params = &self.planner.params;
        let map = FootstepMap::new(grid, params)?;
        let cached = {
            // A poisoned lock only means another thread panicked while it
            // held the slot; the slot holds a complete value or nothing.
            let slot = self
                .walk_cache
                .slot
                .lock()
                .unwrap_or_else(|e| e.into_inner());
            slot.as_ref()
                .filter(|c| c.grid == *grid && c.params == *params)
                .cloned()
        };
        let cached = match cached {
            Some(c) => c,
            None => {
                let c = Arc::new(CachedReach {
                    grid: grid.clone(),
                    params: params.clone(),
                    reach: FootstepReach::new(&map, params)?,
                });
                *self
                    .walk_cache
                    .slot
                    .lock()
                    .unwrap_or_else(|e| e.into_inner()) = Some(Arc::clone(&c));
                c
            }
        };
        let mut ws = FootstepWorkspace::default();
        match check {
            Some(c) => {
                self.planner
                    .plan_on_checked(&map, Some(&cached.reach), start, goal, &mut ws, c)
            }
            None => self
                .planner
                .plan_on_bounded(&map, &cached.reach, start, goal, &mut ws),
        }
    }

    /// The views of one set for the view generator (id, `F_T_C`, duration).
    pub fn views(&self, set: PrimitiveSet) -> Vec<PrimitiveView> {
        self.library.views(set)
    }

    /// The regions the standing robot's body occupies at `feet` (to be
    /// freed in the planning maps): its collision shapes, each a box in the
    /// feet frame ([`crate::known_free::body_regions`]).
    pub fn body_regions(&self, feet: FeetPose) -> Result<Vec<FreeRegion>, NaoError> {
        crate::known_free::body_regions(&self.model, &self.model.standing(), &feet)
    }

    /// CheckMovPrimitiveCollisions: every sample of primitive `id` with the
    /// feet at `feet`, against `grid` (M'3D). Returns the first contact, or
    /// the smallest clearance over all samples when there is none.
    pub fn check_primitive(
        &self,
        id: PrimitiveId,
        feet: FeetPose,
        grid: &nbv_core::VoxelGrid,
    ) -> Result<GridContact, NaoError> {
        let prim = self
            .library
            .get(id)
            .ok_or(NaoError::UnknownPrimitive { id: id.0 })?;
        if !feet.is_finite() {
            return Err(NaoError::InvalidParameter {
                field: "feet pose",
                value: f64::NAN,
                expected: "finite x, y, theta",
            });
        }
        let w_t_f = feet.to_isometry();
        let mut ws = KinWorkspace::default();
        let mut shapes: Vec<PosedShape> = Vec::new();
        let mut best = GridContact {
            hit: false,
            min_clearance: f64::INFINITY,
            link: None,
        };
        let mut config = Configuration {
            base: w_t_f,
            q: Vec::new(),
        };
        for (q, base) in prim.samples.iter().zip(&prim.base_in_feet) {
            config.base = w_t_f * base;
            config.q.clear();
            config.q.extend_from_slice(q);
            self.model.posed_shapes(&config, &mut ws, &mut shapes)?;
            let c = self.model.collision.check_grid(&shapes, grid);
            if c.hit {
                return Ok(c);
            }
            if c.min_clearance < best.min_clearance {
                best = c;
            }
        }
        Ok(best)
    }

    /// The walking posture at the candidate's feet `p_i`
    /// ([`WalkClearance::check_pose`] against `ctx.collision`), tested
    /// before the footstep search when the whole-body check is on and the
    /// walk is not empty (the feet are not already within the goal
    /// tolerances of `p_i`). A walk ends with the body standing at `p_i`
    /// (within the 2 cm / 0.1 rad goal tolerance), so a goal whose own
    /// walking posture is within the margin is rejected without a search.
    /// Returns the obstructing link.
    fn goal_obstruction<M: VolumeMap + ?Sized>(
        &self,
        ctx: &PlanningContext<'_, M>,
        c: &Candidate,
    ) -> Result<Option<String>, NaoError> {
        match &self.walk_clearance {
            Some(w) if !self.planner.at_goal(&ctx.feet, &c.feet) => {
                w.check_pose(&self.model, c.feet, ctx.collision)
            }
            _ => Ok(None),
        }
    }

    /// Algorithm 1 line 20 for one candidate: the collision check of its
    /// primitive at `p_i` against `ctx.collision`, then (only if it passes)
    /// the walking posture at `p_i` ([`WalkClearance::check_pose`]; a walk
    /// ends with the body there, so a goal whose own posture is within the
    /// margin is `WalkInfeasible` without a search), the
    /// footstep plan from `ctx.feet` to `p_i` on `ctx.ground.m2d_e`
    /// ([`Self::plan_walk`]: the footstep planner after its admissible
    /// bound) and the whole-body check of that plan against `ctx.collision`
    /// ([`Self::walk_clearance`]; a plan that fails it is
    /// `WalkInfeasible`), each timed (the whole-body check counts as
    /// PlanWalkTo). Errors on an id that is not in the library or a
    /// non-finite candidate.
    pub fn plan<M: VolumeMap + ?Sized>(
        &self,
        ctx: &PlanningContext<'_, M>,
        c: &Candidate,
    ) -> Result<PlanAttempt<NaoPlan>, NaoError> {
        if !c.is_finite() {
            return Err(NaoError::InvalidParameter {
                field: "candidate",
                value: f64::NAN,
                expected: "finite view, feet pose and aim point",
            });
        }
        let t0 = Instant::now();
        let contact = self.check_primitive(c.primitive, c.feet, ctx.collision)?;
        let collision_s = t0.elapsed().as_secs_f64();
        if contact.hit {
            return Ok(PlanAttempt {
                outcome: PlanOutcome::PrimitiveCollision,
                collision_s,
                walk_plan_s: 0.0,
            });
        }
        let t1 = Instant::now();
        if let Some(link) = self.goal_obstruction(ctx, c)? {
            return Ok(PlanAttempt {
                outcome: PlanOutcome::WalkInfeasible {
                    reason: format!(
                        "whole-body clearance: link {link} within the walking margin of an occupied or unknown cell at the goal feet ({:.3}, {:.3}, {:.3}); no footstep search",
                        c.feet.x, c.feet.y, c.feet.theta
                    ),
                },
                collision_s,
                walk_plan_s: t1.elapsed().as_secs_f64(),
            });
        }
        let mut walk = self.plan_walk(&ctx.ground.m2d_e, ctx.feet, c.feet);
        let mut obstruction = None;
        if let (Ok(plan), Some(w)) = (&walk, &self.walk_clearance) {
            obstruction = w.check(&self.model, ctx.feet, plan, ctx.collision)?;
            if obstruction.is_some() {
                // The soles' plan hits the body: search again, with the
                // walking body tested at every step.
                let mut check = WalkStepCheck::new(w, &self.model, ctx.collision)?;
                let first = obstruction.take();
                walk = self.plan_walk_with(&ctx.ground.m2d_e, ctx.feet, c.feet, Some(&mut check));
                match &walk {
                    Ok(plan) => obstruction = w.check(&self.model, ctx.feet, plan, ctx.collision)?,
                    Err(e) => {
                        return Ok(PlanAttempt {
                            outcome: PlanOutcome::WalkInfeasible {
                                reason: format!(
                                    "{}; searched again with the walking body tested at every step: {e}",
                                    first.map(|o| o.to_string()).unwrap_or_default()
                                ),
                            },
                            collision_s,
                            walk_plan_s: t1.elapsed().as_secs_f64(),
                        })
                    }
                }
            }
        }
        let outcome = match walk {
            Ok(footsteps) => match obstruction {
                Some(o) => PlanOutcome::WalkInfeasible {
                    reason: o.to_string(),
                },
                None => PlanOutcome::Feasible(NaoPlan {
                    footsteps,
                    primitive: c.primitive,
                    feet_goal: c.feet,
                }),
            },
            Err(e) => PlanOutcome::WalkInfeasible {
                reason: e.to_string(),
            },
        };
        let walk_plan_s = t1.elapsed().as_secs_f64();
        Ok(PlanAttempt {
            outcome,
            collision_s,
            walk_plan_s,
        })
    }
}
