//! The 2D ground-plane grid (M2D, MU and M2D^e of Section III-C and III-E):
//! cells, world lookups and the disc dilation.

use crate::error::CoreError;
use nalgebra::Point2;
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

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::grid::VoxelGrid;
    use nalgebra::Point3;

    /// A `w` x `h` grid of 1 m cells at the origin, `occ` occupied.
    pub(in crate::grid) fn grid(w: usize, h: usize, occ: &[(usize, usize)]) -> Grid2D<bool> {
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
}
