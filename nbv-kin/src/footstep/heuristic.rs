//! The search heuristic: a 2D Dijkstra distance-to-goal over the free cells
//! of the grid, computed once per query from the goal feet's cells.
//!
//! Moves are 8-connected without cutting corners (a diagonal move needs both
//! orthogonal neighbours free), so a cell has a finite distance exactly when
//! it is 4-connected to a goal foot cell through free cells. Consecutive foot
//! centres of a plan are joined by a 4-connected chain of free cells (the
//! planner checks it), so a foot on a cell with an infinite distance can
//! never reach the goal: such states are pruned, and a start that is not
//! connected to the goal is reported as "no path" without any search.

use nbv_core::Grid2D;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Item {
    pub(crate) d: f64,
    pub(crate) k: u32,
}

impl Eq for Item {}

impl Ord for Item {
    fn cmp(&self, o: &Self) -> Ordering {
        // Min-heap on d, then on the cell index (deterministic ties).
        o.d.total_cmp(&self.d).then_with(|| o.k.cmp(&self.k))
    }
}

impl PartialOrd for Item {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// Fills `dist` (metres, `f64::INFINITY` where unreachable) with the
/// shortest 8-connected path length from any of `seeds` (cell indices) over
/// the free cells of `occupied`.
pub(crate) fn dijkstra(
    occupied: &Grid2D<bool>,
    seeds: &[usize],
    dist: &mut Vec<f64>,
    heap: &mut BinaryHeap<Item>,
) {
    let (w, h) = (occupied.width, occupied.height);
    dist.clear();
    dist.resize(w * h, f64::INFINITY);
    heap.clear();
    for &s in seeds {
        if s < w * h && !occupied.data[s] && dist[s] > 0.0 {
            dist[s] = 0.0;
            heap.push(Item {
                d: 0.0,
                k: s as u32,
            });
        }
    }
    let c = occupied.cell;
    let cd = c * std::f64::consts::SQRT_2;
    let free = |i: i64, j: i64| -> bool {
        i >= 0
            && j >= 0
            && i < w as i64
            && j < h as i64
            && !occupied.data[j as usize * w + i as usize]
    };
    while let Some(Item { d, k }) = heap.pop() {
        let k = k as usize;
        if d > dist[k] {
            continue;
        }
        let (i, j) = ((k % w) as i64, (k / w) as i64);
        for dj in -1i64..=1 {
            for di in -1i64..=1 {
                if di == 0 && dj == 0 {
                    continue;
                }
                let (a, b) = (i + di, j + dj);
                if !free(a, b) {
                    continue;
                }
                let step = if di != 0 && dj != 0 {
                    if !free(i + di, j) || !free(i, j + dj) {
                        continue;
                    }
                    cd
                } else {
                    c
                };
                let n = b as usize * w + a as usize;
                let nd = d + step;
                if nd < dist[n] {
                    dist[n] = nd;
                    heap.push(Item { d: nd, k: n as u32 });
                }
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use nbv_core::nalgebra::Point2;

    #[test]
    fn distances_go_around_a_wall_and_stop_at_closed_ones() {
        // 7 x 5, wall at column 3 except the top row.
        let mut g = Grid2D::filled(Point2::origin(), 1.0, 7, 5, false).unwrap();
        for j in 0..4 {
            *g.get_mut(3, j).unwrap() = true;
        }
        let mut dist = Vec::new();
        let mut heap = BinaryHeap::new();
        dijkstra(&g, &[0], &mut dist, &mut heap);
        // (6, 0): up the left side to row 4, over, and down: no corner cutting.
        let d = dist[6];
        assert!(d.is_finite() && d > 6.0 + 2.0, "{d}");
        // Close the gap: unreachable.
        *g.get_mut(3, 4).unwrap() = true;
        dijkstra(&g, &[0], &mut dist, &mut heap);
        assert!(dist[6].is_infinite());
        assert!((dist[2 * 7 + 2] - 2.0 * std::f64::consts::SQRT_2).abs() < 1e-12);
    }
}
