//! The dense 3D occupancy grid M'3D (Section III-E).

use crate::error::CoreError;
use nalgebra::Point3;
use serde::{Deserialize, Serialize};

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
}
