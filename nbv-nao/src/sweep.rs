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

impl HeadSweep {
    /// The (HeadYaw, HeadPitch) poses of the initial scan, rad, in the
    /// order the head visits them: a serpentine, left to right on the first
    /// pitch row, right to left on the next, each pitch clamped to the
    /// NAO's yaw-dependent pitch limits ([`crate::head_pitch_limits`]).
    pub fn scan_order(&self) -> Vec<(f64, f64)> {
        let mut out = Vec::with_capacity(self.scan_yaws.len() * self.scan_pitches.len());
        for (k, &pitch) in self.scan_pitches.iter().enumerate() {
            let mut row = |yaw: f64| {
                let (lo, hi) = crate::head_pitch_limits(yaw);
                out.push((yaw, pitch.clamp(lo, hi)));
            };
            if k % 2 == 0 {
                self.scan_yaws.iter().for_each(|&y| row(y));
            } else {
                self.scan_yaws.iter().rev().for_each(|&y| row(y));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::HeadSweep;

    #[test]
    fn scan_order_is_a_clamped_serpentine() {
        let s = HeadSweep {
            scan_yaws: vec![-2.0, 0.0, 2.0],
            scan_pitches: vec![-0.6, 0.5],
            ..HeadSweep::default()
        };
        let o = s.scan_order();
        let rows: [(f64, [f64; 3]); 2] = [(-0.6, [-2.0, 0.0, 2.0]), (0.5, [2.0, 0.0, -2.0])];
        let want: Vec<(f64, f64)> = rows
            .iter()
            .flat_map(|&(pitch, yaws)| {
                yaws.map(|yaw| {
                    let (lo, hi) = crate::head_pitch_limits(yaw);
                    (yaw, pitch.clamp(lo, hi))
                })
            })
            .collect();
        assert_eq!(o, want);
        // The limits bind somewhere in this sweep, so the clamp is tested.
        assert!(o
            .iter()
            .zip(rows.iter().flat_map(|r| [r.0; 3]))
            .any(|(p, pitch)| p.1 != pitch));
    }
}
