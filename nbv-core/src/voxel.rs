//! Voxel states and ray-cast stop rules (Section III-D, eq. 10).

use crate::geom::Sphere;
use serde::{Deserialize, Serialize};

/// State of a voxel of M3D (KinFu semantics): unknown when the weight is 0,
/// occupied when the weight is positive and the TSDF value negative, empty
/// otherwise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum VoxelState {
    /// Never observed (`w = 0`), or outside the map.
    Unknown,
    /// Observed free space (`w > 0`, `f >= 0`).
    Empty,
    /// Observed surface or inside an object (`w > 0`, `f < 0`).
    Occupied,
}

/// When a cast ray stops (eq. 10).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StopRule<'a> {
    /// Stop only at occupied voxels; unknown space is passed through
    /// (used to render the fused surface).
    Occupied,
    /// Stop at the first occupied or unknown voxel (EXPLORATION behaviour).
    OccupiedOrUnknown,
    /// Stop at occupied voxels anywhere and at unknown voxels only inside one
    /// of the spheres (TARGET behaviour: the POI sphere, eq. 10).
    OccupiedOrUnknownInside(&'a [Sphere]),
}

/// Why a cast ray stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RayStop {
    /// Reached an occupied voxel.
    Occupied,
    /// Reached an unknown voxel that the stop rule counts.
    Unknown,
    /// Travelled `max_range` through empty or ignored space.
    MaxRange,
    /// Left the map's bounds (or never entered them).
    LeftMap,
}

/// Result of [`crate::VolumeMap::cast`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RayHit {
    /// Distance travelled from the ray origin to the stop, metres
    /// (`delta` of eq. 11).
    pub distance: f64,
    /// Why the ray stopped.
    pub stop: RayStop,
}

impl RayHit {
    /// Whether the ray stopped at an unknown voxel (`U_o = 1` of eq. 11).
    pub fn is_unknown(&self) -> bool {
        self.stop == RayStop::Unknown
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_unknown_stops_count_for_the_gain() {
        for (stop, unknown) in [
            (RayStop::Unknown, true),
            (RayStop::Occupied, false),
            (RayStop::MaxRange, false),
            (RayStop::LeftMap, false),
        ] {
            let hit = RayHit {
                distance: 1.0,
                stop,
            };
            assert_eq!(hit.is_unknown(), unknown);
        }
    }

    #[test]
    fn states_and_stops_serialise_in_snake_case() {
        assert_eq!(
            serde_json::to_string(&VoxelState::Occupied).unwrap(),
            "\"occupied\""
        );
        assert_eq!(
            serde_json::to_string(&RayStop::MaxRange).unwrap(),
            "\"max_range\""
        );
        let back: VoxelState = serde_json::from_str("\"unknown\"").unwrap();
        assert_eq!(back, VoxelState::Unknown);
    }
}
