//! What the robot knows to be free because of its own body (Section III-E:
//! the robot's own cells must not block FilterPoses, PlanWalkTo or
//! CheckMovPrimitiveCollisions): the second argument of
//! [`crate::VolumeMap::ground_maps`] and [`crate::VolumeMap::collision_grid`],
//! next to the map parameters of [`crate::GroundMapParams`].

use crate::error::CoreError;
use crate::grid::{region_counts_as_empty, FreeRegion};
use nalgebra::Point3;
use serde::{Deserialize, Serialize};

/// The robot's regions for one set of derived maps (M2D, MU, M2D^e, M'3D).
///
/// Two rules, one per list ([`region_counts_as_empty`]):
/// - a voxel whose centre lies in one of [`Self::free`] (the body now)
///   counts as empty whatever was observed there: the body occupies that
///   space, so no obstacle can;
/// - a voxel whose centre lies in one of [`Self::blind`] (what the body has
///   swept) counts as empty only while it is unknown: the body passed
///   without touching anything, but an observed obstacle there still counts.
///
/// The default is no regions: the derived maps are those of the map alone.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RobotRegions {
    /// Regions whose voxels count as empty whatever was observed there: the
    /// volume the robot's body occupies now (the planner adds
    /// [`crate::MotionExecutor::body_regions`] each iteration; default none).
    #[serde(default)]
    pub free: Vec<FreeRegion>,
    /// Regions whose *unknown* voxels count as empty while observed occupied
    /// ones still count: the volume the robot's body has swept (the planner
    /// adds [`crate::MotionExecutor::blind_regions`] each iteration; default
    /// none).
    #[serde(default)]
    pub blind: Vec<FreeRegion>,
}

impl RobotRegions {
    /// No regions.
    pub fn none() -> Self {
        Self::default()
    }

    /// Whether both lists are empty.
    pub fn is_empty(&self) -> bool {
        self.free.is_empty() && self.blind.is_empty()
    }

    /// Checks that every region is finite with a non-negative size
    /// ([`FreeRegion::is_valid`]); the error names the first bad one by its
    /// index (free regions first, then blind ones).
    pub fn validate(&self) -> Result<(), CoreError> {
        match self
            .free
            .iter()
            .chain(&self.blind)
            .position(|r| !r.is_valid())
        {
            None => Ok(()),
            Some(i) => Err(CoreError::OutOfRange {
                what: "robot region",
                value: i as f64,
                expected: "every free and blind region finite with a non-negative size \
                           (value = its index, free regions first)",
            }),
        }
    }

    /// Whether a world point lies inside one of the free regions.
    pub fn is_free(&self, p: &Point3<f64>) -> bool {
        self.free.iter().any(|r| r.contains(p))
    }

    /// Whether a voxel centred at `c` counts as empty because of a region:
    /// in a free region whatever it holds, in a blind region only while
    /// `unknown` ([`region_counts_as_empty`]).
    pub fn counts_as_empty(&self, c: &Point3<f64>, unknown: bool) -> bool {
        region_counts_as_empty(&self.free, &self.blind, c, unknown)
    }

    /// Appends the regions of `other` to these.
    pub fn extend(&mut self, other: &RobotRegions) {
        self.free.extend_from_slice(&other.free);
        self.blind.extend_from_slice(&other.blind);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point2;

    fn cyl(x: f64) -> FreeRegion {
        FreeRegion::Cylinder {
            center: Point2::new(x, 0.0),
            radius: 0.2,
            z_min: 0.0,
            z_max: 1.0,
        }
    }

    #[test]
    fn free_regions_override_blind_regions_only_unknown() {
        let r = RobotRegions {
            free: vec![cyl(0.0)],
            blind: vec![cyl(1.0)],
        };
        let body = Point3::new(0.1, 0.0, 0.5);
        let swept = Point3::new(1.1, 0.0, 0.5);
        let neither = Point3::new(2.0, 0.0, 0.5);
        // the body: empty whatever was observed
        assert!(r.counts_as_empty(&body, true) && r.counts_as_empty(&body, false));
        // swept: only unknown space counts as empty
        assert!(r.counts_as_empty(&swept, true) && !r.counts_as_empty(&swept, false));
        assert!(!r.counts_as_empty(&neither, true));
        assert!(r.is_free(&body) && !r.is_free(&swept));
        assert!(!r.is_empty() && RobotRegions::none().is_empty());
    }

    #[test]
    fn validation_names_the_bad_region() {
        let mut bad = cyl(0.0);
        if let FreeRegion::Cylinder { radius, .. } = &mut bad {
            *radius = -1.0;
        }
        let ok = RobotRegions {
            free: vec![cyl(0.0)],
            blind: vec![cyl(1.0)],
        };
        assert!(ok.validate().is_ok());
        let mut r = ok.clone();
        r.blind.push(bad);
        let e = r.validate().unwrap_err().to_string();
        assert!(e.contains("robot region") && e.contains('2'), "{e}");
        let mut both = ok.clone();
        both.extend(&r);
        assert_eq!((both.free.len(), both.blind.len()), (2, 3));
        assert!(both.validate().is_err());
    }

    #[test]
    fn regions_round_trip_and_default_when_absent() {
        let r = RobotRegions {
            free: vec![cyl(0.0)],
            blind: vec![],
        };
        let back: RobotRegions = serde_json::from_str(&serde_json::to_string(&r).unwrap()).unwrap();
        assert_eq!(back, r);
        let none: RobotRegions = serde_json::from_str("{}").unwrap();
        assert_eq!(none, RobotRegions::none());
    }
}
