//! What a NAO executor did, kept for recordings and pictures: the
//! configuration of every captured depth frame, the walks with their
//! footsteps, the robot clock.
//!
//! Both executors ([`crate::sim_executor::SimulatedNao`] and
//! [`crate::qi::NaoqiExecutor`]) implement [`BodyLog`], so one recorder
//! (the facade's `nbv::record` with `scenario --record` and
//! `nao_real --record`) serves the simulated and the real robot. The log
//! never feeds back into planning: a run with a recorder attached equals
//! one without.

use nbv_core::FeetPose;
use nbv_kin::Configuration;

/// The footsteps of one executed walk (Algorithm 1's WalkTo), for pictures,
/// recordings and reports.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WalkRecord {
    /// Feet pose before the walk (the executor's belief: ground truth in
    /// simulation, odometry on the real robot).
    pub from: FeetPose,
    /// Feet pose reached: the simulated robot's true pose after the steps
    /// (placement noise included); on the real robot the plan's goal, as
    /// the next planning step reads the odometry itself.
    pub to: FeetPose,
    /// The footstep centres in walking order, `true` for the left foot.
    pub steps: Vec<(bool, FeetPose)>,
}

/// Read access to what an executor has done so far, in order.
pub trait BodyLog {
    /// Robot time accounted so far, seconds.
    fn clock(&self) -> f64;
    /// The configuration (base pose in the world and joint angles) of every
    /// depth frame handed to the planner so far, one per frame, in order.
    fn frame_configurations(&self) -> &[Configuration];
    /// The walks executed so far, in order (a plan without steps adds none).
    fn walks(&self) -> &[WalkRecord];
}
