//! 2D grids (M2D, MU, M2D^e; Section III-C and III-E), the 3D occupancy grid
//! M'3D (Section III-E), ground-map parameters and grid connectivity
//! (FilterPoses' "connected by adjacent free cells").
//!
//! The grids themselves are in `grid2d`, `voxel` and `connectivity`; this
//! file holds the ground maps and the robot's free regions.

mod connectivity;
mod grid2d;
mod voxel;

pub use connectivity::{Connectivity, CONNECTIVITY_BLOCKED};
pub use grid2d::Grid2D;
pub use voxel::VoxelGrid;

use crate::error::CoreError;
use nalgebra::{Point2, Point3, Vector2};
use serde::{Deserialize, Serialize};

/// A region of space the robot knows to be free of obstacles because its
/// own body is there now or has been there (see
/// [`crate::RobotRegions`] for the two rules that apply them).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum FreeRegion {
    /// Vertical cylinder: centre `(x, y)`, radius and height range, metres.
    Cylinder {
        /// Axis position, metres.
        center: Point2<f64>,
        /// Radius, metres.
        radius: f64,
        /// Bottom, metres.
        z_min: f64,
        /// Top, metres.
        z_max: f64,
    },
    /// Axis-aligned box.
    Box(crate::geom::Aabb),
    /// A box with vertical sides turned by `yaw` about the vertical axis
    /// through `center` (the footprint of a body in its feet frame).
    OrientedBox {
        /// Centre of the footprint, metres.
        center: Point2<f64>,
        /// Heading of the box's first half-extent axis from world x, rad.
        yaw: f64,
        /// Half-extents along the box's own x and y axes, metres.
        half: Vector2<f64>,
        /// Bottom, metres.
        z_min: f64,
        /// Top, metres.
        z_max: f64,
    },
}

impl FreeRegion {
    /// Whether every value is finite and the region has a non-negative size
    /// (radius and half-extents >= 0, `z_min <= z_max`, box `min <= max`).
    pub fn is_valid(&self) -> bool {
        match self {
            FreeRegion::Cylinder {
                center,
                radius,
                z_min,
                z_max,
            } => {
                center.x.is_finite()
                    && center.y.is_finite()
                    && radius.is_finite()
                    && *radius >= 0.0
                    && z_min.is_finite()
                    && z_max.is_finite()
                    && z_min <= z_max
            }
            FreeRegion::Box(b) => {
                (0..3).all(|i| b.min[i].is_finite() && b.max[i].is_finite() && b.min[i] <= b.max[i])
            }
            FreeRegion::OrientedBox {
                center,
                yaw,
                half,
                z_min,
                z_max,
            } => {
                center.x.is_finite()
                    && center.y.is_finite()
                    && yaw.is_finite()
                    && half.iter().all(|h| h.is_finite() && *h >= 0.0)
                    && z_min.is_finite()
                    && z_max.is_finite()
                    && z_min <= z_max
            }
        }
    }

    /// Whether the point lies inside the region (boundary included).
    pub fn contains(&self, p: &Point3<f64>) -> bool {
        match self {
            FreeRegion::Cylinder {
                center,
                radius,
                z_min,
                z_max,
            } => {
                p.z >= *z_min && p.z <= *z_max && (p.x - center.x).hypot(p.y - center.y) <= *radius
            }
            FreeRegion::Box(b) => b.contains(p),
            FreeRegion::OrientedBox {
                center,
                yaw,
                half,
                z_min,
                z_max,
            } => {
                if p.z < *z_min || p.z > *z_max {
                    return false;
                }
                let (s, c) = yaw.sin_cos();
                let (dx, dy) = (p.x - center.x, p.y - center.y);
                (c * dx + s * dy).abs() <= half.x && (-s * dx + c * dy).abs() <= half.y
            }
        }
    }

    /// Whether the region may contain a point of the axis-aligned box
    /// `[lo, hi]`: never false when it does (it may be true when it does
    /// not: an oriented box is tested by its axis-aligned bound).
    pub fn meets_box(&self, lo: &Point3<f64>, hi: &Point3<f64>) -> bool {
        match self {
            FreeRegion::Box(b) => (0..3).all(|a| b.min[a] <= hi[a] && b.max[a] >= lo[a]),
            FreeRegion::Cylinder {
                center,
                radius,
                z_min,
                z_max,
            } => {
                if *z_min > hi.z || *z_max < lo.z {
                    return false;
                }
                let dx = (lo.x - center.x).max(0.0).max(center.x - hi.x);
                let dy = (lo.y - center.y).max(0.0).max(center.y - hi.y);
                dx * dx + dy * dy <= radius * radius
            }
            FreeRegion::OrientedBox {
                center,
                yaw,
                half,
                z_min,
                z_max,
            } => {
                if *z_min > hi.z || *z_max < lo.z {
                    return false;
                }
                let (s, c) = yaw.sin_cos();
                let ex = c.abs() * half.x + s.abs() * half.y;
                let ey = s.abs() * half.x + c.abs() * half.y;
                center.x - ex <= hi.x
                    && center.x + ex >= lo.x
                    && center.y - ey <= hi.y
                    && center.y + ey >= lo.y
            }
        }
    }
}

/// The rule of the derived maps for one voxel centre `c`: whether it
/// counts as empty because of a region, given whether it is `unknown`.
/// A voxel in one of `free` (the body now) counts as empty whatever was
/// observed there; a voxel in one of `blind` (space the body has swept)
/// counts as empty only while it is unknown, so an observed obstacle there
/// still counts. Every [`crate::VolumeMap`] applies this one rule
/// ([`crate::RobotRegions::counts_as_empty`]).
pub fn region_counts_as_empty(
    free: &[FreeRegion],
    blind: &[FreeRegion],
    c: &Point3<f64>,
    unknown: bool,
) -> bool {
    free.iter().any(|r| r.contains(c)) || (unknown && blind.iter().any(|r| r.contains(c)))
}

/// Parameters of the derived maps (Table I defaults).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroundMapParams {
    /// Cell size `e_d` of M2D, MU, M2D^e and M'3D, metres (default 0.05).
    pub cell: f64,
    /// Lowest voxel height that counts, metres (`z_min`, default 0.15).
    pub z_min: f64,
    /// Highest voxel height that counts, metres (`z_max`, default 0.85).
    pub z_max: f64,
    /// Dilation of M2D into M2D^e, cells (`r_e`, default 2).
    pub dilation: usize,
    /// Lowest height of an *observed* obstacle that counts, metres (default
    /// [`GroundMapParams::DEFAULT_Z_LOW`], 0.04; not in the paper).
    ///
    /// Table I's `z_min` of 0.15 m keeps the floor out of the maps, and with
    /// it every obstacle lower than 15 cm: the footstep planner and the
    /// walking check would walk the NAO's feet and shins (ankles 0.045 m above
    /// the soles, knees about 0.15 m) into a 10 cm step or a stand. So an occupied
    /// voxel whose centre lies in `[z_low, z_min)` also sets its cell of M2D
    /// (and so M2D^e) and of M'3D; it is not unknown, so it does not set MU.
    /// Unknown voxels in that layer do not count (as in the paper): the
    /// floor next to a standing robot is seldom seen at this height, and
    /// counting it would wall the robot in. An obstacle lower than `z_low`
    /// (a cable, a door sill) stays invisible, as does one that was never
    /// observed; the default lies above the TSDF's floor (occupied voxels
    /// have their centre behind the observed surface, below z = 0, plus
    /// depth noise of a few millimetres). On a real robot whose camera
    /// height is off by more than a few centimetres the floor itself may
    /// show in this layer; raise `z_low` there. `z_low >= z_min` turns the
    /// layer off (the paper's maps).
    #[serde(default = "GroundMapParams::default_z_low")]
    pub z_low: f64,
}

impl Default for GroundMapParams {
    fn default() -> Self {
        Self {
            cell: 0.05,
            z_min: 0.15,
            z_max: 0.85,
            dilation: 2,
            z_low: Self::DEFAULT_Z_LOW,
        }
    }
}

impl GroundMapParams {
    /// Default of [`GroundMapParams::z_low`], metres (0.04).
    pub const DEFAULT_Z_LOW: f64 = 0.04;

    fn default_z_low() -> f64 {
        Self::DEFAULT_Z_LOW
    }

    /// The lowest voxel height any derived map reads, metres: `z_low` when
    /// the low-obstacle layer is on (`z_low < z_min`), else `z_min`.
    pub fn z_bottom(&self) -> f64 {
        self.z_low.min(self.z_min)
    }

    /// Height of M'3D's lowest cell face, metres: `z_min` lowered by the
    /// whole cells that reach down to [`GroundMapParams::z_bottom`], so
    /// that the cells from `z_min` up are those of the paper's grid
    /// whether the low-obstacle layer is on or off (`z_min` itself when
    /// it is off).
    pub fn collision_floor(&self) -> f64 {
        let n = ((self.z_min - self.z_bottom()) / self.cell - 1e-9)
            .ceil()
            .max(0.0);
        self.z_min - n * self.cell
    }

    /// Whether a voxel whose centre lies at height `z` (metres) in state
    /// `s` counts in the derived maps: unknown or occupied in `[z_min,
    /// z_max]`, occupied in `[z_low, z_min)`.
    #[inline]
    pub fn counts(&self, z: f64, s: crate::VoxelState) -> bool {
        match s {
            crate::VoxelState::Empty => false,
            crate::VoxelState::Unknown => z >= self.z_min && z <= self.z_max,
            crate::VoxelState::Occupied => z >= self.z_bottom() && z <= self.z_max,
        }
    }

    /// Checks positive cell size, `z_min < z_max` and a finite `z_low`.
    /// (The robot's regions are checked by
    /// [`crate::RobotRegions::validate`].)
    pub fn validate(&self) -> Result<(), CoreError> {
        if !self.cell.is_finite() || self.cell <= 0.0 {
            return Err(CoreError::OutOfRange {
                what: "ground map cell",
                value: self.cell,
                expected: "finite and > 0",
            });
        }
        if !self.z_min.is_finite() || !self.z_max.is_finite() || self.z_min >= self.z_max {
            return Err(CoreError::OutOfRange {
                what: "ground map z_min",
                value: self.z_min,
                expected: "finite and < z_max",
            });
        }
        if !self.z_low.is_finite() {
            return Err(CoreError::OutOfRange {
                what: "ground map z_low",
                value: self.z_low,
                expected: "finite (>= z_min turns the low-obstacle layer off)",
            });
        }
        Ok(())
    }
}

/// The 2D maps of Section III-C and III-E, all with the same geometry.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundMaps {
    /// M2D: true where an unknown or occupied voxel with z in `[z_min,
    /// z_max]`, or an occupied one in `[z_low, z_min)`, lies above
    /// ([`GroundMapParams::counts`]).
    pub m2d: Grid2D<bool>,
    /// MU: true where such a voxel is unknown and none is occupied.
    pub mu: Grid2D<bool>,
    /// M2D^e: M2D dilated by `r_e` cells.
    pub m2d_e: Grid2D<bool>,
    /// Frontier cells of eq. (7): MU cells with a 4-neighbour free in M2D, `(i, j)`.
    pub frontier: Vec<(usize, usize)>,
}

impl GroundMaps {
    /// The cells known to be blocked: occupied in M2D and not unknown in MU
    /// (an observed occupied voxel in `[z_low, z_max]`). A path through
    /// unexplored space may cross every other cell; the EXPLORATION reach
    /// (nbv-views' `ExplorationReach`) and the planner's check for TARGET
    /// views left label the cells connected through them
    /// ([`Connectivity`]).
    pub fn known_blocked(&self) -> Grid2D<bool> {
        let mut blocked = Grid2D::like(&self.m2d, false);
        for ((b, &m), &u) in blocked
            .data
            .iter_mut()
            .zip(&self.m2d.data)
            .zip(&self.mu.data)
        {
            *b = m && !u;
        }
        blocked
    }

    /// Builds M2D^e and the frontier (eq. 7) from M2D and MU.
    pub fn from_m2d_mu(m2d: Grid2D<bool>, mu: Grid2D<bool>, dilation: usize) -> Self {
        let m2d_e = m2d.dilated(dilation);
        let (w, h) = (mu.width, mu.height);
        let mut frontier = Vec::new();
        for j in 0..h {
            for i in 0..w {
                if !mu.data[j * w + i] {
                    continue;
                }
                let free = |a: usize, b: usize| !m2d.data[b * w + a];
                let n = (i > 0 && free(i - 1, j))
                    || (i + 1 < w && free(i + 1, j))
                    || (j > 0 && free(i, j - 1))
                    || (j + 1 < h && free(i, j + 1));
                if n {
                    frontier.push((i, j));
                }
            }
        }
        Self {
            m2d,
            mu,
            m2d_e,
            frontier,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::grid2d::tests::grid;
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn frontier_is_unknown_next_to_free() {
        // Unknown column at i = 2 (occupied in M2D, set in MU); free elsewhere.
        let m2d = grid(
            5,
            3,
            &[
                (2, 0),
                (2, 1),
                (2, 2),
                (3, 0),
                (3, 1),
                (3, 2),
                (4, 0),
                (4, 1),
                (4, 2),
            ],
        );
        let mut mu = m2d.clone();
        for j in 0..3 {
            *mu.get_mut(4, j).unwrap() = true;
        }
        let maps = GroundMaps::from_m2d_mu(m2d, mu, 0);
        // Only column 2 touches free column 1; column 4 touches nothing free.
        let mut f = maps.frontier.clone();
        f.sort();
        assert_eq!(f, vec![(2, 0), (2, 1), (2, 2)]);
    }

    #[test]
    fn free_regions_contain_and_validate() {
        let cyl = FreeRegion::Cylinder {
            center: Point2::new(1.0, 1.0),
            radius: 0.2,
            z_min: 0.0,
            z_max: 0.6,
        };
        assert!(cyl.contains(&Point3::new(1.2, 1.0, 0.6)));
        assert!(!cyl.contains(&Point3::new(1.0, 1.0, 0.61)));
        assert!(!cyl.contains(&Point3::new(1.15, 1.15, 0.3)));
        assert!(cyl.is_valid());
        let b = FreeRegion::Box(
            crate::geom::Aabb::new(Point3::origin(), Point3::new(1.0, 1.0, 1.0)).unwrap(),
        );
        assert!(b.contains(&Point3::new(0.5, 0.5, 0.5)) && b.is_valid());
        let bad = [
            FreeRegion::Cylinder {
                center: Point2::new(f64::NAN, 1.0),
                radius: 0.2,
                z_min: 0.0,
                z_max: 0.6,
            },
            FreeRegion::Cylinder {
                center: Point2::new(1.0, 1.0),
                radius: -0.2,
                z_min: 0.0,
                z_max: 0.6,
            },
            FreeRegion::Cylinder {
                center: Point2::new(1.0, 1.0),
                radius: 0.2,
                z_min: 0.7,
                z_max: 0.6,
            },
            FreeRegion::Box(crate::geom::Aabb {
                min: Point3::new(1.0, 0.0, 0.0),
                max: Point3::origin(),
            }),
        ];
        for r in bad {
            assert!(!r.is_valid(), "{r:?}");
            let p = crate::RobotRegions {
                free: vec![cyl, r],
                blind: Vec::new(),
            };
            assert!(p.validate().is_err());
        }
    }

    #[test]
    fn oriented_boxes_contain_and_meet_boxes() {
        let r = FreeRegion::OrientedBox {
            center: Point2::new(1.0, 2.0),
            yaw: std::f64::consts::FRAC_PI_4,
            half: Vector2::new(0.2, 0.1),
            z_min: 0.0,
            z_max: 0.5,
        };
        assert!(r.is_valid());
        let along = |u: f64, v: f64, z: f64| {
            let (s, c) = std::f64::consts::FRAC_PI_4.sin_cos();
            Point3::new(1.0 + c * u - s * v, 2.0 + s * u + c * v, z)
        };
        assert!(r.contains(&along(0.19, 0.09, 0.2)));
        assert!(!r.contains(&along(0.21, 0.0, 0.2)));
        assert!(!r.contains(&along(0.0, 0.11, 0.2)));
        assert!(!r.contains(&along(0.0, 0.0, 0.51)));
        // Every sampled point inside lies in its own box; meets_box is
        // never false where a point of the box is inside.
        for k in 0..200 {
            let (u, v) = ((k % 20) as f64 / 19.0 - 0.5, (k / 20) as f64 / 9.0 - 0.5);
            let p = along(0.4 * u, 0.2 * v, 0.25);
            let e = Vector3::new(0.005, 0.005, 0.005);
            assert!(r.meets_box(&(p - e), &(p + e)), "{p}");
        }
        assert!(!r.meets_box(&Point3::new(2.0, 2.0, 0.0), &Point3::new(2.1, 2.1, 0.4)));
        assert!(!r.meets_box(&Point3::new(0.9, 1.9, 0.6), &Point3::new(1.1, 2.1, 0.9)));
        let mut bad = r;
        if let FreeRegion::OrientedBox { half, .. } = &mut bad {
            half.y = -0.1;
        }
        assert!(!bad.is_valid());
    }

    #[test]
    fn ground_map_params_defaults_are_table_one() {
        let p = GroundMapParams::default();
        assert_eq!(
            (p.cell, p.z_min, p.z_max, p.dilation),
            (0.05, 0.15, 0.85, 2)
        );
        assert!(p.validate().is_ok());
        let mut q = p.clone();
        q.z_max = f64::NAN;
        assert!(q.validate().is_err());
    }

    #[test]
    fn frontier_needs_a_free_four_neighbour() {
        // A lone unknown cell surrounded by unknown-or-occupied M2D cells
        // only diagonally free is not a frontier.
        let mut occ = Vec::new();
        for j in 0..3 {
            for i in 0..3 {
                if (i + j) % 2 == 1 || (i, j) == (1, 1) {
                    occ.push((i, j));
                }
            }
        }
        let m2d = grid(3, 3, &occ);
        let mu = grid(3, 3, &[(1, 1)]);
        let maps = GroundMaps::from_m2d_mu(m2d, mu, 1);
        assert!(maps.frontier.is_empty());
        assert_eq!(maps.m2d_e.count(), 9);
    }
}
