//! Connected components of a grid's free cells: FilterPoses' "connected by
//! adjacent free cells" (Section III-E).

use super::Grid2D;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::grid2d::tests::grid;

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
}
