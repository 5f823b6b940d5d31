//! Footstep planning on the 2D map (PlanWalkTo, Section III-E).
//!
//! The paper walks the robot to a candidate feet pose `p_i` only when the
//! footstep planner of Garimort and Hornung (its reference \[15\]) finds a
//! collision-free sequence of footsteps in the enlarged occupancy map M2D^e.
//! This module is that planner, generic over a biped's step set:
//!
//! - [`FootstepParams`]: the discrete step set relative to the support foot
//!   (default: the NAO's 12 steps, mirrored for the right foot), the step
//!   limits, the sole rectangle (0.16 x 0.088 m), the feet separation
//!   (0.095 m), the goal tolerance (2 cm, 0.1 rad, the paper's), the state
//!   lattice, the costs and the search budget.
//! - [`FootstepMap`]: M2D^e prepared for foot checks (distance transform for
//!   a fast accept, an exact rectangle-versus-cell test near obstacles).
//! - [`FootstepPlanner::plan`]: weighted A* with ARA* anytime refinement and
//!   a 2D Dijkstra distance-to-goal heuristic computed once per query; final
//!   goal-directed adjustment steps reach the goal tolerance.
//!
//! - [`FootstepReach`]: an admissible infeasibility test, once per map: the
//!   components of the cells where a foot centre may stand, linked by single
//!   steps; [`FootstepPlanner::plan_on_bounded`] rejects a goal outside the
//!   start's component at once ([`FootstepError::NotConnected`]) instead of
//!   searching until the budget runs out.
//!
//! FilterPoses' test "the current and the goal cell are connected through
//! free cells of M2D^e" (one flood fill per map, O(1) per query) is
//! [`nbv_core::Connectivity`], re-exported here as [`Connectivity`].
//!
//! ```
//! use nbv_core::{FeetPose, Grid2D, nalgebra::Point2};
//! use nbv_kin::footstep::FootstepPlanner;
//!
//! // A free 3 x 2 m floor at 5 cm cells.
//! let floor = Grid2D::filled(Point2::origin(), 0.05, 60, 40, false).unwrap();
//! let planner = FootstepPlanner::default();
//! let plan = planner
//!     .plan(&floor, FeetPose::new(0.5, 1.0, 0.0), FeetPose::new(2.0, 1.0, 0.0))
//!     .unwrap();
//! assert!(plan.steps.len() >= 2);
//! ```

mod geometry;
mod heuristic;
mod map;
mod params;
mod reach;
mod search;
mod types;

pub use geometry::{foot_of, midpoint, step_offset};
pub use map::FootstepMap;
pub use nbv_core::Connectivity;
pub use params::{nao_step_set, FootstepParams, StepLimits, StepOffset};
pub use reach::FootstepReach;
pub use search::{FootstepPlanner, FootstepWorkspace, StepCheck};
pub use types::{Footstep, FootstepError, FootstepPlan, Leg};
