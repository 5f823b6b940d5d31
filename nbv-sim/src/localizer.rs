//! A ground-truth [`Localizer`] for simulation, with optional Gaussian noise.
//!
//! The executor records the true sensor pose of every frame it renders
//! (`record_sensor_pose`) and the true feet pose after every step
//! (`set_feet_pose`); the localizer answers the planner with those poses,
//! optionally perturbed. The noise is a pure function of the seed and the
//! stamp (sensor) or of the seed and the update counter (feet), so the same
//! seed gives the same run and asking twice gives the same answer.

use crate::noise::{gaussian, splitmix64};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use nbv_core::{FeetPose, LocalizationError, Localizer, Stamp};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// Noise of the ground-truth localizer (all zero = exact).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LocalizerNoise {
    /// Std dev of the sensor position, per axis, metres (default 0; the
    /// paper's motion capture is about 0.01 m accurate).
    pub sensor_position_sigma: f64,
    /// Std dev of the sensor rotation, per axis (small-angle), radians (default 0).
    pub sensor_rotation_sigma: f64,
    /// Std dev of the feet x and y, metres (default 0).
    pub feet_position_sigma: f64,
    /// Std dev of the feet heading, radians (default 0).
    pub feet_theta_sigma: f64,
    /// Seed (default 0).
    pub seed: u64,
}

impl Default for LocalizerNoise {
    fn default() -> Self {
        Self {
            sensor_position_sigma: 0.0,
            sensor_rotation_sigma: 0.0,
            feet_position_sigma: 0.0,
            feet_theta_sigma: 0.0,
            seed: 0,
        }
    }
}

/// Default number of sensor poses kept for stamp look-ups.
pub const DEFAULT_HISTORY: usize = 4096;

/// Ground-truth localizer: the poses the simulator set, optionally noisy.
#[derive(Debug, Clone)]
pub struct GroundTruthLocalizer {
    history: VecDeque<(Stamp, Isometry3<f64>)>,
    capacity: usize,
    feet: FeetPose,
    feet_updates: u64,
    noise: Option<LocalizerNoise>,
}

impl GroundTruthLocalizer {
    /// An exact localizer with the robot at `feet`.
    pub fn new(feet: FeetPose) -> Self {
        Self {
            history: VecDeque::new(),
            capacity: DEFAULT_HISTORY,
            feet,
            feet_updates: 0,
            noise: None,
        }
    }

    /// The same with noise.
    pub fn with_noise(feet: FeetPose, noise: LocalizerNoise) -> Self {
        Self {
            noise: Some(noise),
            ..Self::new(feet)
        }
    }

    /// Records the true sensor pose at `stamp` (stamps should increase; an
    /// equal stamp replaces the previous pose).
    pub fn record_sensor_pose(&mut self, stamp: Stamp, pose: Isometry3<f64>) {
        if let Some(last) = self.history.back_mut() {
            if last.0 == stamp {
                last.1 = pose;
                return;
            }
        }
        if self.history.len() == self.capacity {
            self.history.pop_front();
        }
        self.history.push_back((stamp, pose));
    }

    /// Sets the true feet pose.
    pub fn set_feet_pose(&mut self, feet: FeetPose) {
        self.feet = feet;
        self.feet_updates += 1;
    }

    /// The true feet pose (no noise).
    pub fn true_feet_pose(&self) -> FeetPose {
        self.feet
    }

    /// The true sensor pose recorded at or before `stamp`.
    pub fn true_sensor_pose(&self, stamp: Stamp) -> Result<Isometry3<f64>, LocalizationError> {
        if !stamp.is_finite() {
            return Err(LocalizationError::unavailable(
                stamp,
                "the stamp is not finite",
            ));
        }
        let idx = self.history.partition_point(|(t, _)| *t <= stamp);
        if idx == 0 {
            return Err(LocalizationError::unavailable(
                stamp,
                if self.history.is_empty() {
                    "no sensor pose has been recorded"
                } else {
                    "the stamp is older than every recorded pose"
                },
            ));
        }
        Ok(self.history[idx - 1].1)
    }
}

impl Localizer for GroundTruthLocalizer {
    fn sensor_pose(&self, stamp: Stamp) -> Result<Isometry3<f64>, LocalizationError> {
        let pose = self.true_sensor_pose(stamp)?;
        let Some(n) = self.noise else {
            return Ok(pose);
        };
        let key = splitmix64(n.seed ^ 0x5E45_0000) ^ stamp.to_bits();
        let g = |i: u64| gaussian(key, i);
        let dt = Vector3::new(g(0), g(1), g(2)) * n.sensor_position_sigma;
        let dr = Vector3::new(g(3), g(4), g(5)) * n.sensor_rotation_sigma;
        Ok(Isometry3::from_parts(
            Translation3::from(pose.translation.vector + dt),
            UnitQuaternion::from_scaled_axis(dr) * pose.rotation,
        ))
    }

    fn feet_pose(&self) -> Result<FeetPose, LocalizationError> {
        let Some(n) = self.noise else {
            return Ok(self.feet);
        };
        let key = splitmix64(n.seed ^ 0xFEE7_0000) ^ self.feet_updates;
        let g = |i: u64| gaussian(key, i);
        Ok(FeetPose::new(
            self.feet.x + n.feet_position_sigma * g(0),
            self.feet.y + n.feet_position_sigma * g(1),
            nbv_core::geom::wrap_angle(self.feet.theta + n.feet_theta_sigma * g(2)),
        ))
    }
}
