//! Settings of the whole-body IK: iterations, damping, tolerances, balance
//! margin and step limit.

use serde::{Deserialize, Serialize};

/// Settings of [`WholeBodyIk`](super::WholeBodyIk).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct IkConfig {
    /// Iteration cap (default 60).
    pub max_iterations: usize,
    /// Damping `l1` of the primary level (feet, balance), unitless (default 1e-4).
    pub damping: f64,
    /// Damping `l2` of the target level, unitless (default 3e-2).
    pub target_damping: f64,
    /// Position tolerance of every task, metres (default 1e-4).
    pub position_tolerance: f64,
    /// Orientation tolerance of every task, radians (default 1e-3).
    pub orientation_tolerance: f64,
    /// The CoM's ground projection must stay this far inside the support
    /// polygon, metres (default 0.01).
    pub com_margin: f64,
    /// Largest change of one unknown per iteration, rad or m (default 0.2).
    pub max_step: f64,
    /// Stop as unreachable after this many iterations without a 0.1 %
    /// improvement of the weighted error (default 8).
    pub stall_iterations: usize,
    /// Whether the base pose is an unknown (true: floating base, default) or
    /// kept at the seed's.
    pub floating_base: bool,
}

impl Default for IkConfig {
    fn default() -> Self {
        Self {
            max_iterations: 60,
            damping: 1e-4,
            target_damping: 3e-2,
            position_tolerance: 1e-4,
            orientation_tolerance: 1e-3,
            com_margin: 0.01,
            max_step: 0.2,
            stall_iterations: 8,
            floating_base: true,
        }
    }
}
