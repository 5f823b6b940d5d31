//! Value types of the footstep planner: legs, footsteps, plans and errors.

use nbv_core::FeetPose;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A leg of a biped. Serialised as `"left"` / `"right"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Leg {
    /// The left leg (+y in the feet frame).
    Left,
    /// The right leg (-y in the feet frame).
    Right,
}

impl Leg {
    /// The other leg.
    #[inline]
    pub fn other(self) -> Leg {
        match self {
            Leg::Left => Leg::Right,
            Leg::Right => Leg::Left,
        }
    }

    /// `+1` for the left leg, `-1` for the right one (the side of the feet
    /// frame's y axis the foot stands on).
    #[inline]
    pub fn side(self) -> f64 {
        match self {
            Leg::Left => 1.0,
            Leg::Right => -1.0,
        }
    }

    /// Lower-case name, `"left"` or `"right"`.
    pub fn name(self) -> &'static str {
        match self {
            Leg::Left => "left",
            Leg::Right => "right",
        }
    }
}

/// One placement of a foot: which leg moves and where its foot centre lands
/// (`x`, `y` metres and heading `theta` radians, world frame). Serialised flat:
/// `{"leg": "left", "x": .., "y": .., "theta": ..}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Footstep {
    /// The leg that swings and lands.
    pub leg: Leg,
    /// The landing pose of the foot centre (the centre of the sole rectangle), world.
    #[serde(flatten)]
    pub pose: FeetPose,
}

/// A footstep plan from the start feet to the goal feet.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FootstepPlan {
    /// The footsteps in execution order (empty when the start is already
    /// within the goal tolerance). Consecutive steps alternate legs.
    pub steps: Vec<Footstep>,
    /// Sum of the step costs (metre-equivalents, see
    /// [`FootstepParams`](super::FootstepParams)).
    pub cost: f64,
    /// States expanded by the search, over all anytime iterations.
    pub expanded: usize,
    /// Suboptimality weight of the last completed (ARA*) search iteration:
    /// the plan's cost is at most `weight` times the optimum with respect to
    /// the heuristic. `1.0` for a fully refined plan; `f64::INFINITY` when the
    /// expansion budget stopped the first iteration after a plan was found
    /// but before its bound was established.
    pub weight: f64,
}

/// Why a footstep plan could not be made.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum FootstepError {
    /// A start or goal pose component is NaN or infinite.
    #[error("{what} is not finite ({value}); pass finite x, y (metres) and theta (radians)")]
    InvalidPose {
        /// Which value ("start x", "goal theta", ...).
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The start or goal feet midpoint lies outside the occupancy grid.
    #[error(
        "{what} ({x:.3}, {y:.3}) lies outside the map (x in [{x_min:.3}, {x_max:.3}), \
         y in [{y_min:.3}, {y_max:.3}))"
    )]
    OutOfMap {
        /// "start" or "goal".
        what: &'static str,
        /// The pose's x, metres.
        x: f64,
        /// The pose's y, metres.
        y: f64,
        /// The map's lower x bound, metres.
        x_min: f64,
        /// The map's upper x bound, metres.
        x_max: f64,
        /// The map's lower y bound, metres.
        y_min: f64,
        /// The map's upper y bound, metres.
        y_max: f64,
    },
    /// A start foot overlaps an occupied cell of M2D^e or leaves the map.
    #[error("the start feet overlap occupied cells of the map (or leave it)")]
    StartInCollision,
    /// A goal foot overlaps an occupied cell of M2D^e or leaves the map.
    #[error("the goal feet overlap occupied cells of the map (or leave it)")]
    GoalInCollision,
    /// No collision-free footstep sequence exists (the search space was
    /// exhausted, or the goal is not connected to the start through free cells).
    #[error("no collision-free footstep path exists from the start to the goal")]
    NoPath,
    /// The admissible bound [`FootstepReach`](super::FootstepReach) proves
    /// that no plan exists, before any search: the goal feet are not
    /// connected to the start feet through cells of M2D^e where a foot can
    /// stand, one step apart at most.
    #[error(
        "goal not connected to start in M2D^e: no chain of cells where a foot can stand \
         (each at most one step from the last) joins the start feet to the goal feet; \
         the goal is enclosed, or only passages narrower than a foot lead to it"
    )]
    NotConnected,
    /// The expansion budget (or the wall-time safety cap) ran out before any
    /// plan was found. The message leaves the wall time out (it is in
    /// `elapsed_s`), so that a run report that records it stays the same
    /// from run to run.
    #[error(
        "search budget exhausted after {expanded} expansions without a plan; \
         raise FootstepParams::max_expansions or time_cap"
    )]
    BudgetExhausted {
        /// States expanded.
        expanded: usize,
        /// Wall time spent, seconds.
        elapsed_s: f64,
    },
    /// A planner parameter is out of its admissible range.
    #[error("footstep parameter {what} = {value} is invalid: expected {expected}")]
    InvalidParams {
        /// The parameter.
        what: &'static str,
        /// The offending value.
        value: f64,
        /// The admissible range.
        expected: &'static str,
    },
    /// The occupancy grid is malformed (zero size, bad cell, data length).
    #[error("invalid occupancy grid: {what}")]
    InvalidMap {
        /// What is wrong with it.
        what: &'static str,
    },
}
