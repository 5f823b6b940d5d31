//! The head sweeps both NAO executors make: the pan-and-tilt InitialScan
//! (Algorithm 1 line 1) and the up-and-down Observation (line 23).

use serde::{Deserialize, Serialize};

/// Head angles and speed of InitialScan and Observation, shared by the
/// simulated and the real NAO.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HeadSweep {
    /// HeadYaw values of the initial scan, rad (default -2.0 to 2.0 in 0.25 steps).
    pub scan_yaws: Vec<f64>,
    /// HeadPitch values of the initial scan, rad, positive down (default -0.6,
    /// -0.15, 0.25, 0.5: up far enough that the space above the robot up to
    /// `z_max` is seen, down far enough that the floor next to the feet is).
    pub scan_pitches: Vec<f64>,
    /// HeadPitch offsets of the observation sweep, rad (default -0.3 to 0.3 in 0.15 steps).
    pub observe_pitch_offsets: Vec<f64>,
    /// Head speed of the sweeps, rad/s (default 0.3).
    pub head_speed: f64,
}

impl Default for HeadSweep {
    fn default() -> Self {
        Self {
            scan_yaws: (0..17).map(|k| -2.0 + 0.25 * k as f64).collect(),
            scan_pitches: vec![-0.6, -0.15, 0.25, 0.5],
            observe_pitch_offsets: vec![-0.3, -0.15, 0.0, 0.15, 0.3],
            head_speed: 0.3,
        }
    }
}
