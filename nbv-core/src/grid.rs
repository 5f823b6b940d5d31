//! 2D grids (M2D, MU, M2D^e; Section III-C and III-E), the 3D occupancy grid
//! M'3D (Section III-E), ground-map parameters and grid connectivity
//! (FilterPoses' "connected by adjacent free cells").

use crate::error::CoreError;
use nalgebra::{Point2, Point3, Vector2};
use serde::{Deserialize, Serialize};

/// A row-major 2D grid on the ground plane. Cell `(i, j)` (column `i` along
/// x, row `j` along y) covers `[origin.x + i*cell, origin.x + (i+1)*cell) x
/// [origin.y + j*cell, origin.y + (j+1)*cell)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Grid2D<T> {
    /// World coordinates of the lower-left corner of cell (0, 0), metres.
    pub origin: Point2<f64>,
    /// Cell edge, metres (the paper's `e_d`, default 0.05).
    pub cell: f64,
    /// Cells along x.
    pub width: usize,
    /// Cells along y.
    pub height: usize,
    /// Row-major data, `data[j * width + i]`.
    pub data: Vec<T>,
}

impl<T: Clone> Grid2D<T> {
    /// A grid filled with `value`. Errors on a non-positive or NaN cell size.
    pub fn filled(
        origin: Point2<f64>,
        cell: f64,
        width: usize,
        height: usize,
        value: T,
    ) -> Result<Self, CoreError> {
        if !cell.is_finite() || cell <= 0.0 {
            return Err(CoreError::OutOfRange {
                what: "grid cell size",
                value: cell,
                expected: "finite and > 0",
            });
        }
        if !origin.x.is_finite() || !origin.y.is_finite() {
            return Err(CoreError::NotFinite {
                what: "grid origin",
                value: f64::NAN,
            });
        }
        Ok(Self {
            origin,
            cell,
            width,
            height,
            data: vec![value; width * height],
        })
    }

    /// A grid with the same geometry filled with `value`.
    pub fn like<U: Clone>(other: &Grid2D<U>, value: T) -> Self {
        Self {
            origin: other.origin,
            cell: other.cell,
            width: other.width,
            height: other.height,
            data: vec![value; other.width * other.height],
        }
    }
}

impl<T> Grid2D<T> {
    /// The cell that contains world point `(x, y)`, or `None` outside the grid or for NaN.
    #[inline]
    pub fn cell_of(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        let fi = ((x - self.origin.x) / self.cell).floor();
        let fj = ((y - self.origin.y) / self.cell).floor();
        if !(fi >= 0.0 && fj >= 0.0) || fi >= self.width as f64 || fj >= self.height as f64 {
            return None;
        }
        Some((fi as usize, fj as usize))
    }

    /// World coordinates of the centre of cell `(i, j)`, metres.
    #[inline]
    pub fn cell_center(&self, i: usize, j: usize) -> Point2<f64> {
        Point2::new(
            self.origin.x + (i as f64 + 0.5) * self.cell,
            self.origin.y + (j as f64 + 0.5) * self.cell,
        )
    }

    /// Linear index of `(i, j)`.
    #[inline]
    pub fn index(&self, i: usize, j: usize) -> usize {
        j * self.width + i
    }

    /// The value at `(i, j)`, `None` out of bounds.
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> Option<&T> {
        (i < self.width && j < self.height).then(|| &self.data[j * self.width + i])
    }

    /// Mutable value at `(i, j)`, `None` out of bounds.
    #[inline]
    pub fn get_mut(&mut self, i: usize, j: usize) -> Option<&mut T> {
        (i < self.width && j < self.height).then(|| &mut self.data[j * self.width + i])
    }

    /// The value at world point `(x, y)`, `None` outside.
    pub fn at_world(&self, x: f64, y: f64) -> Option<&T> {
        self.cell_of(x, y).and_then(|(i, j)| self.get(i, j))
    }
}

impl Grid2D<bool> {
    /// `self` dilated by `r` cells with a disc-shaped (Euclidean) structuring
    /// element: M2D^e of Section III-E from M2D, with `r = r_e`.
    pub fn dilated(&self, r: usize) -> Self {
        if r == 0 {
            return self.clone();
        }
        let ri = r as i64;
        let offsets: Vec<(i64, i64)> = (-ri..=ri)
            .flat_map(|dj| (-ri..=ri).map(move |di| (di, dj)))
            .filter(|(di, dj)| di * di + dj * dj <= ri * ri)
            .collect();
        let mut out = Self::like(self, false);
        let (w, h) = (self.width as i64, self.height as i64);
        for j in 0..h {
            for i in 0..w {
                if !self.data[(j * w + i) as usize] {
                    continue;
                }
                for &(di, dj) in &offsets {
                    let (a, b) = (i + di, j + dj);
                    if a >= 0 && b >= 0 && a < w && b < h {
                        out.data[(b * w + a) as usize] = true;
                    }
                }
            }
        }
        out
    }

    /// Number of `true` cells.
    pub fn count(&self) -> usize {
        self.data.iter().filter(|&&b| b).count()
    }
}

/// Label of blocked cells in [`Connectivity`].
pub const CONNECTIVITY_BLOCKED: u32 = u32::MAX;

/// Connected components of the free (`false`) cells of an occupancy grid,
/// 4-connected: one flood fill per map, then O(1) per query. This is the
/// connectivity test of FilterPoses (Section III-E).
#[derive(Debug, Clone, PartialEq)]
pub struct Connectivity {
    labels: Grid2D<u32>,
}

impl Connectivity {
    /// Labels every free cell of `occupied` (true = occupied).
    pub fn new(occupied: &Grid2D<bool>) -> Self {
        let mut labels = Grid2D::like(occupied, CONNECTIVITY_BLOCKED);
        let mut next = 0u32;
        let mut stack = Vec::new();
        let (w, h) = (occupied.width, occupied.height);
        for start in 0..w * h {
            if occupied.data[start] || labels.data[start] != CONNECTIVITY_BLOCKED {
                continue;
            }
            labels.data[start] = next;
            stack.push(start);
            while let Some(k) = stack.pop() {
                let (i, j) = (k % w, k / w);
                let mut visit = |n: usize| {
                    if !occupied.data[n] && labels.data[n] == CONNECTIVITY_BLOCKED {
                        labels.data[n] = next;
                        stack.push(n);
                    }
                };
                if i > 0 {
                    visit(k - 1);
                }
                if i + 1 < w {
                    visit(k + 1);
                }
                if j > 0 {
                    visit(k - w);
                }
                if j + 1 < h {
                    visit(k + w);
                }
            }
            next += 1;
        }
        Self { labels }
    }

    /// Component label of the cell containing `(x, y)`; `None` when blocked or outside.
    pub fn label_at(&self, x: f64, y: f64) -> Option<u32> {
        self.labels
            .at_world(x, y)
            .copied()
            .filter(|&l| l != CONNECTIVITY_BLOCKED)
    }

    /// Whether two world points lie in free cells of the same component.
    pub fn connected(&self, a: (f64, f64), b: (f64, f64)) -> bool {
        match (self.label_at(a.0, a.1), self.label_at(b.0, b.1)) {
            (Some(x), Some(y)) => x == y,
            _ => false,
        }
    }

    /// The label grid (blocked cells hold [`CONNECTIVITY_BLOCKED`]).
    pub fn labels(&self) -> &Grid2D<u32> {
        &self.labels
    }
}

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
}

impl Default for GroundMapParams {
    fn default() -> Self {
        Self {
            cell: 0.05,
            z_min: 0.15,
            z_max: 0.85,
            dilation: 2,
        }
    }
}

impl GroundMapParams {
    /// Checks positive cell size and `z_min < z_max`, all finite. (The
    /// robot's regions are checked by [`crate::RobotRegions::validate`].)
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
        Ok(())
    }
}

/// The 2D maps of Section III-C and III-E, all with the same geometry.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundMaps {
    /// M2D: true where an unknown or occupied voxel with z in `[z_min, z_max]` lies above.
    pub m2d: Grid2D<bool>,
    /// MU: true where such a voxel is unknown and none is occupied.
    pub mu: Grid2D<bool>,
    /// M2D^e: M2D dilated by `r_e` cells.
    pub m2d_e: Grid2D<bool>,
    /// Frontier cells of eq. (7): MU cells with a 4-neighbour free in M2D, `(i, j)`.
    pub frontier: Vec<(usize, usize)>,
}

impl GroundMaps {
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

/// A dense 3D boolean occupancy grid: M'3D of Section III-E (true = a voxel
/// of M3D in this cell is unknown or occupied). Cell `(i, j, k)` covers
/// `origin + [i, i+1) x [j, j+1) x [k, k+1)` cells.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VoxelGrid {
    /// Lower corner of cell (0, 0, 0), world, metres.
    pub origin: Point3<f64>,
    /// Cell edge, metres (default `e_d` = 0.05).
    pub cell: f64,
    /// Cells along x, y, z.
    pub dims: [usize; 3],
    /// `data[(k * dims[1] + j) * dims[0] + i]`.
    pub data: Vec<bool>,
}

impl VoxelGrid {
    /// An all-free grid. Errors on a non-positive cell size.
    pub fn new(origin: Point3<f64>, cell: f64, dims: [usize; 3]) -> Result<Self, CoreError> {
        if !cell.is_finite() || cell <= 0.0 {
            return Err(CoreError::OutOfRange {
                what: "voxel grid cell",
                value: cell,
                expected: "finite and > 0",
            });
        }
        Ok(Self {
            origin,
            cell,
            dims,
            data: vec![false; dims[0] * dims[1] * dims[2]],
        })
    }

    /// Linear index of `(i, j, k)`.
    #[inline]
    pub fn index(&self, i: usize, j: usize, k: usize) -> usize {
        (k * self.dims[1] + j) * self.dims[0] + i
    }

    /// Cell containing a world point; `None` outside or NaN.
    #[inline]
    pub fn cell_of(&self, p: &Point3<f64>) -> Option<[usize; 3]> {
        let mut c = [0usize; 3];
        for a in 0..3 {
            let f = ((p[a] - self.origin[a]) / self.cell).floor();
            if f.is_nan() || f < 0.0 || f >= self.dims[a] as f64 {
                return None;
            }
            c[a] = f as usize;
        }
        Some(c)
    }

    /// Whether cell `(i, j, k)` is occupied; out of bounds is free.
    #[inline]
    pub fn occupied(&self, i: usize, j: usize, k: usize) -> bool {
        i < self.dims[0] && j < self.dims[1] && k < self.dims[2] && self.data[self.index(i, j, k)]
    }

    /// Sets a cell (ignored out of bounds).
    #[inline]
    pub fn set(&mut self, i: usize, j: usize, k: usize, v: bool) {
        if i < self.dims[0] && j < self.dims[1] && k < self.dims[2] {
            let idx = self.index(i, j, k);
            self.data[idx] = v;
        }
    }

    /// Centre of a cell, world, metres.
    pub fn cell_center(&self, i: usize, j: usize, k: usize) -> Point3<f64> {
        self.origin
            + nalgebra::Vector3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * self.cell
    }

    /// Number of occupied cells.
    pub fn count(&self) -> usize {
        self.data.iter().filter(|&&b| b).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn grid(w: usize, h: usize, occ: &[(usize, usize)]) -> Grid2D<bool> {
        let mut g = Grid2D::filled(Point2::origin(), 1.0, w, h, false).unwrap();
        for &(i, j) in occ {
            *g.get_mut(i, j).unwrap() = true;
        }
        g
    }

    #[test]
    fn dilation_is_a_disc() {
        let g = grid(9, 9, &[(4, 4)]);
        let d = g.dilated(2);
        // A radius-2 disc on the lattice has 13 cells.
        assert_eq!(d.count(), 13);
        assert!(d.get(4, 2).copied().unwrap() && d.get(6, 4).copied().unwrap());
        assert!(!d.get(6, 6).copied().unwrap());
    }

    #[test]
    fn connectivity_separates_a_walled_room() {
        // A wall at column 3 splits a 7 x 5 grid.
        let wall: Vec<_> = (0..5).map(|j| (3, j)).collect();
        let c = Connectivity::new(&grid(7, 5, &wall));
        assert!(c.connected((0.5, 0.5), (2.5, 4.5)));
        assert!(!c.connected((0.5, 0.5), (4.5, 0.5)));
        assert!(
            !c.connected((3.5, 0.5), (3.5, 0.5)),
            "a blocked cell is connected to nothing"
        );
        assert!(
            !c.connected((-1.0, 0.5), (0.5, 0.5)),
            "outside the grid is not connected"
        );
    }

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
    fn cell_lookup_rejects_nan_and_outside() {
        let g = grid(3, 3, &[]);
        assert_eq!(g.cell_of(f64::NAN, 0.0), None);
        assert_eq!(g.cell_of(3.0, 0.0), None);
        assert_eq!(g.cell_of(2.99, 0.0), Some((2, 0)));
        let v = VoxelGrid::new(Point3::origin(), 0.5, [2, 2, 2]).unwrap();
        assert_eq!(v.cell_of(&Point3::new(0.9, 0.1, f64::NAN)), None);
        assert_eq!(v.cell_of(&Point3::new(0.9, 0.1, 0.6)), Some([1, 0, 1]));
    }
    #[test]
    fn cell_centre_and_lookup_agree() {
        let g = Grid2D::filled(Point2::new(-1.0, 2.0), 0.05, 40, 20, 0u8).unwrap();
        for (i, j) in [(0, 0), (39, 19), (7, 13)] {
            let c = g.cell_center(i, j);
            assert_eq!(g.cell_of(c.x, c.y), Some((i, j)));
            assert_eq!(g.index(i, j), j * 40 + i);
        }
        // The lower edge belongs to the cell, the upper edge to the next.
        assert_eq!(g.cell_of(-1.0, 2.0), Some((0, 0)));
        assert_eq!(g.cell_of(-1.0 + 40.0 * 0.05, 2.0), None);
        assert_eq!(g.get(40, 0), None);
        assert_eq!(g.at_world(-1.01, 2.0), None);
    }

    #[test]
    fn grid_construction_rejects_bad_cells() {
        for cell in [0.0, -0.1, f64::NAN, f64::INFINITY] {
            assert!(Grid2D::filled(Point2::origin(), cell, 2, 2, false).is_err());
            assert!(VoxelGrid::new(Point3::origin(), cell, [1, 1, 1]).is_err());
        }
        assert!(Grid2D::filled(Point2::new(f64::NAN, 0.0), 1.0, 2, 2, false).is_err());
        let like = Grid2D::like(&grid(3, 2, &[]), 7u32);
        assert_eq!((like.width, like.height, like.data.len()), (3, 2, 6));
        assert!(like.data.iter().all(|&v| v == 7));
    }

    #[test]
    fn dilation_by_zero_is_identity_and_clips_at_borders() {
        let g = grid(4, 4, &[(0, 0)]);
        assert_eq!(g.dilated(0), g);
        // Radius 1 at a corner: the cell and its two in-grid 4-neighbours.
        assert_eq!(g.dilated(1).count(), 3);
    }

    #[test]
    fn voxel_grid_set_get_and_bounds() {
        let mut v = VoxelGrid::new(Point3::new(0.0, 0.0, 0.15), 0.05, [3, 4, 5]).unwrap();
        v.set(2, 3, 4, true);
        v.set(3, 0, 0, true); // out of bounds: ignored
        assert!(v.occupied(2, 3, 4));
        assert!(!v.occupied(3, 0, 0));
        assert_eq!(v.count(), 1);
        assert_eq!(v.index(2, 3, 4), (4 * 4 + 3) * 3 + 2);
        let c = v.cell_center(2, 3, 4);
        assert_eq!(v.cell_of(&c), Some([2, 3, 4]));
        assert!((c.z - (0.15 + 4.5 * 0.05)).abs() < 1e-12);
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
    fn connectivity_labels_components() {
        // Two free islands separated by an occupied row.
        let wall: Vec<_> = (0..4).map(|i| (i, 1)).collect();
        let c = Connectivity::new(&grid(4, 3, &wall));
        let a = c.label_at(0.5, 0.5).unwrap();
        let b = c.label_at(3.5, 2.5).unwrap();
        assert_ne!(a, b);
        assert_eq!(c.label_at(1.5, 1.5), None);
        assert_eq!(c.labels().data[4], CONNECTIVITY_BLOCKED);
        assert!(c.connected((0.5, 0.5), (3.5, 0.5)));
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
