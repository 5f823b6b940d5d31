//! A cheap, admissible infeasibility test for PlanWalkTo (Section III-E):
//! before the footstep search runs toward a goal, decide whether a plan can
//! exist at all.
//!
//! The search of [`FootstepPlanner`](super::FootstepPlanner) only ever
//! places a foot where the sole rectangle is free
//! ([`FootstepMap::foot_free`]) and joins consecutive foot centres by a
//! 4-connected chain of free cells ([`FootstepMap::segment_free`]); two
//! consecutive foot centres are at most one step apart (the farthest corner
//! of [`StepLimits`](super::StepLimits)). A goal that is "connected" on the
//! map but only through passages no foot fits in is not pruned by the
//! search's heuristic, and the search then explores every state it can
//! reach until its budget runs out: hundreds of milliseconds per unreachable
//! candidate. [`FootstepReach`] is a relaxation of that search, computed
//! once per map and then O(1) per query:
//!
//! - **Standable cells**, a superset of the cells that can hold a foot
//!   centre: a free foot contains the disc of radius
//!   `r = min(foot_length, foot_width) / 2` around its centre, so a cell is
//!   standable when some point of it has that disc free of occupied cells
//!   and inside the grid. It is tested on an `m x m` lattice of points per
//!   cell with the radius shrunk by the lattice's covering radius `delta`
//!   (every point of the cell lies within `delta` of a lattice point, so a
//!   free disc anywhere in the cell leaves the shrunk disc free at a lattice
//!   point): the test can only err towards "standable".
//! - **Links** between standable cells, a superset of the single steps: two
//!   standable cells that are 8-neighbours; and two standable cells joined by
//!   an 8-connected path of at most `ceil(sqrt2 * R / cell) + 2` free,
//!   non-standable cells whose centres are at most `R + sqrt2 * cell` apart
//!   (`R` = the longest step). Every chain of free cells of a real step
//!   splits at its standable cells into pieces of these two kinds.
//!
//! A footstep plan is a sequence of foot centres on standable cells, each
//! linked to the previous one, from a start foot to feet within the goal
//! tolerance of both goal feet; so when no component of the links holds a
//! start foot's cell and cells within the tolerance of both goal feet, no
//! plan exists ([`FootstepError::NotConnected`]). The test never rejects a
//! goal the search can reach (tested against the full search on random maps
//! in `tests/footstep_props.rs`); it may accept goals the search cannot reach
//! (the lateral spacing of the feet and their headings are not modelled:
//! a passage wider than one foot but narrower than two passes the test, and
//! the search then decides).

use super::geometry::foot_of;
use super::map::FootstepMap;
use super::params::FootstepParams;
use super::types::{FootstepError, Leg};
use nbv_core::FeetPose;
use std::collections::VecDeque;
use std::f64::consts::SQRT_2;

/// Label of a cell that cannot hold a foot centre.
const NOT_STANDABLE: u32 = u32::MAX;
/// Slack, metres, on every comparison: only ever towards accepting (the
/// foot test itself forgives overlaps below 1e-9 m).
const SLACK: f64 = 1e-7;

/// The connected components of the cells where a foot centre may stand,
/// linked by single steps (see the module docs): an admissible bound of the
/// footstep search. Build it once per map with [`FootstepReach::new`] and
/// query it per candidate with [`FootstepReach::may_reach`], or let
/// [`FootstepPlanner::plan_on_bounded`](super::FootstepPlanner::plan_on_bounded)
/// do it.
#[derive(Debug, Clone, PartialEq)]
pub struct FootstepReach {
    /// Geometry of the map it was built for.
    origin: (f64, f64),
    cell: f64,
    width: usize,
    height: usize,
    /// Fingerprint of the map's occupancy (see [`occupancy_hash`]).
    hash: u64,
    /// Component label per cell, [`NOT_STANDABLE`] for cells no foot centre can be in.
    labels: Vec<u32>,
    components: usize,
    separation: f64,
    tolerance: f64,
}

/// A 64-bit fingerprint of a grid's occupancy (FNV-1a over the cells and the
/// dimensions), to tell whether a [`FootstepReach`] was built for a map.
pub(crate) fn occupancy_hash(map: &FootstepMap<'_>) -> u64 {
    let g = map.grid();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |b: u64| {
        h ^= b;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    };
    eat(g.width as u64);
    eat(g.height as u64);
    eat(g.cell.to_bits());
    eat(g.origin.x.to_bits());
    eat(g.origin.y.to_bits());
    // Eight cells per mixed word.
    for chunk in g.data.chunks(64) {
        let mut w = 0u64;
        for (k, &o) in chunk.iter().enumerate() {
            w |= u64::from(o) << k;
        }
        eat(w);
    }
    h
}

/// Union-find with path halving and union by size.
struct Dsu {
    parent: Vec<u32>,
    size: Vec<u32>,
}

impl Dsu {
    fn new(n: usize) -> Self {
        Self {
            parent: (0..n as u32).collect(),
            size: vec![1; n],
        }
    }
    fn find(&mut self, mut a: u32) -> u32 {
        while self.parent[a as usize] != a {
            let p = self.parent[self.parent[a as usize] as usize];
            self.parent[a as usize] = p;
            a = p;
        }
        a
    }
    fn union(&mut self, a: u32, b: u32) {
        let (mut x, mut y) = (self.find(a), self.find(b));
        if x == y {
            return;
        }
        if self.size[x as usize] < self.size[y as usize] {
            std::mem::swap(&mut x, &mut y);
        }
        self.parent[y as usize] = x;
        self.size[x as usize] += self.size[y as usize];
    }
}

/// The standable cells of `map` (see the module docs): a cell is
/// standable when some point of it has the disc inscribed in the sole free
/// of occupied cells and inside the grid, tested on a lattice of points per
/// cell with the radius shrunk by the lattice's covering radius (the test
/// can only err towards "standable").
fn standable_cells(map: &FootstepMap<'_>, params: &FootstepParams) -> Vec<bool> {
    let g = map.grid();
    let (w, h) = (g.width, g.height);
    let c = g.cell;
    // Disc inscribed in the sole, and its test lattice.
    let r_in = 0.5 * params.foot_length.min(params.foot_width);
    let m = ((c / (SQRT_2 * 0.25 * r_in)).ceil() as usize).clamp(1, 16);
    let sub = c / m as f64;
    let delta = sub / SQRT_2;
    let r = r_in - delta - SLACK;
    let mut standable = vec![false; w * h];
    for j in 0..h {
        for i in 0..w {
            let k = j * w + i;
            if g.data[k] {
                continue;
            }
            standable[k] = r <= 0.0 || cell_standable(map, i, j, r, m);
        }
    }
    standable
}

/// Whether free cell `(i, j)` has a point, on an `m x m` lattice, whose disc
/// of radius `r > 0` is free of occupied cells and inside the grid.
fn cell_standable(map: &FootstepMap<'_>, i: usize, j: usize, r: f64, m: usize) -> bool {
    let g = map.grid();
    let (w, h) = (g.width, g.height);
    let c = g.cell;
    let (x0, y0) = (g.origin.x, g.origin.y);
    let (x1, y1) = (x0 + w as f64 * c, y0 + h as f64 * c);
    let sub = c / m as f64;
    let reach_cells = ((r.max(0.0) / c).ceil() as i64) + 1;
    let d = map.clearance(i, j);
    let (cx0, cy0) = (x0 + i as f64 * c, y0 + j as f64 * c);
    let border = (cx0 - x0)
        .min(x1 - (cx0 + c))
        .min(cy0 - y0)
        .min(y1 - (cy0 + c));
    if d + SLACK < r {
        // Every point of the cell is within d of the nearest occupied cell
        // (d is centre to centre, the largest distance from a point of this
        // cell to that cell).
        return false;
    }
    if d - SQRT_2 * c >= r && border >= r {
        return true;
    }
    let blocked = |a: i64, b: i64| {
        a < 0 || b < 0 || a >= w as i64 || b >= h as i64 || g.data[b as usize * w + a as usize]
    };
    for sj in 0..m {
        for si in 0..m {
            let sx = cx0 + (si as f64 + 0.5) * sub;
            let sy = cy0 + (sj as f64 + 0.5) * sub;
            if sx - x0 + SLACK < r
                || x1 - sx + SLACK < r
                || sy - y0 + SLACK < r
                || y1 - sy + SLACK < r
            {
                continue;
            }
            let mut free = true;
            'cells: for b in (j as i64 - reach_cells)..=(j as i64 + reach_cells) {
                for a in (i as i64 - reach_cells)..=(i as i64 + reach_cells) {
                    if !blocked(a, b) {
                        continue;
                    }
                    let qx0 = x0 + a as f64 * c;
                    let qy0 = y0 + b as f64 * c;
                    let dx = (qx0 - sx).max(sx - (qx0 + c)).max(0.0);
                    let dy = (qy0 - sy).max(sy - (qy0 + c)).max(0.0);
                    if dx.hypot(dy) + SLACK < r {
                        free = false;
                        break 'cells;
                    }
                }
            }
            if free {
                return true;
            }
        }
    }
    false
}

/// Links standable 8-neighbours (forward neighbours only: each pair once).
fn link_neighbours(standable: &[bool], w: usize, h: usize, dsu: &mut Dsu) {
    for j in 0..h {
        for i in 0..w {
            let k = j * w + i;
            if !standable[k] {
                continue;
            }
            // Right, and the three above.
            if i + 1 < w && standable[k + 1] {
                dsu.union(k as u32, (k + 1) as u32);
            }
            if j + 1 < h {
                let up = k + w;
                if standable[up] {
                    dsu.union(k as u32, up as u32);
                }
                if i + 1 < w && standable[up + 1] {
                    dsu.union(k as u32, (up + 1) as u32);
                }
                if i > 0 && standable[up - 1] {
                    dsu.union(k as u32, (up - 1) as u32);
                }
            }
        }
    }
}

/// Links standable cells joined by a short 8-connected path of free cells
/// that cannot hold a foot (at most one step of `params` apart).
fn link_gaps(map: &FootstepMap<'_>, params: &FootstepParams, standable: &[bool], dsu: &mut Dsu) {
    let g = map.grid();
    let (w, h) = (g.width, g.height);
    let c = g.cell;
    let l = &params.limits;
    let step = l
        .min
        .x
        .abs()
        .max(l.max.x.abs())
        .hypot(l.min.y.abs().max(l.max.y.abs()));
    let max_gap = step + SQRT_2 * c + SLACK;
    let max_depth = (SQRT_2 * step / c).ceil() as u32 + 2;
    let free_gap = |k: usize| !g.data[k] && !standable[k];
    let mut stamp = vec![u32::MAX; w * h];
    let mut queue: VecDeque<(usize, u32)> = VecDeque::new();
    let neighbours = |k: usize| {
        let (i, j) = ((k % w) as i64, (k / w) as i64);
        (-1i64..=1).flat_map(move |dj| {
            (-1i64..=1).filter_map(move |di| {
                let (a, b) = (i + di, j + dj);
                ((di, dj) != (0, 0) && a >= 0 && b >= 0 && a < w as i64 && b < h as i64)
                    .then(|| b as usize * w + a as usize)
            })
        })
    };
    for k in 0..w * h {
        if !standable[k] || !neighbours(k).any(free_gap) {
            continue;
        }
        let (ci, cj) = ((k % w) as f64, (k / w) as f64);
        queue.clear();
        for n in neighbours(k) {
            if free_gap(n) && stamp[n] != k as u32 {
                stamp[n] = k as u32;
                queue.push_back((n, 1));
            }
        }
        while let Some((u, d)) = queue.pop_front() {
            for n in neighbours(u) {
                if standable[n] {
                    if n != k {
                        let (ni, nj) = ((n % w) as f64, (n / w) as f64);
                        if (ni - ci).hypot(nj - cj) * c <= max_gap {
                            dsu.union(k as u32, n as u32);
                        }
                    }
                } else if free_gap(n) && d < max_depth && stamp[n] != k as u32 {
                    stamp[n] = k as u32;
                    queue.push_back((n, d + 1));
                }
            }
        }
    }
}

impl FootstepReach {
    /// Labels the standable cells of `map` and links them by single steps
    /// of `params` (step limits, foot size, separation and goal tolerance).
    /// O(cells) plus a short search around obstacles (criterion bench
    /// `footsteps_large/map_20x20m_reach_bound`, BENCHMARKS.md). Errors on
    /// invalid `params`.
    pub fn new(map: &FootstepMap<'_>, params: &FootstepParams) -> Result<Self, FootstepError> {
        params.validate()?;
        let g = map.grid();
        let (w, h) = (g.width, g.height);
        let standable = standable_cells(map, params);
        let mut dsu = Dsu::new(w * h);
        link_neighbours(&standable, w, h, &mut dsu);
        link_gaps(map, params, &standable, &mut dsu);

        // Dense component labels in cell order.
        let mut labels = vec![NOT_STANDABLE; w * h];
        let mut root_label = vec![NOT_STANDABLE; w * h];
        let mut components = 0usize;
        for k in 0..w * h {
            if !standable[k] {
                continue;
            }
            let root = dsu.find(k as u32) as usize;
            if root_label[root] == NOT_STANDABLE {
                root_label[root] = components as u32;
                components += 1;
            }
            labels[k] = root_label[root];
        }
        Ok(Self {
            origin: (g.origin.x, g.origin.y),
            cell: g.cell,
            width: w,
            height: h,
            hash: occupancy_hash(map),
            labels,
            components,
            separation: params.separation,
            tolerance: params.goal_position_tolerance,
        })
    }

    /// Whether this bound was built for `map` (same geometry and occupancy).
    pub fn matches(&self, map: &FootstepMap<'_>) -> bool {
        occupancy_hash(map) == self.hash
    }

    /// Number of components of linked standable cells.
    pub fn components(&self) -> usize {
        self.components
    }

    /// Whether a foot centre may stand somewhere in cell `(i, j)` (the
    /// relaxed test of the module docs; `false` outside the grid).
    pub fn standable(&self, i: usize, j: usize) -> bool {
        i < self.width && j < self.height && self.labels[j * self.width + i] != NOT_STANDABLE
    }

    /// Component label of the standable cell containing `(x, y)`, metres;
    /// `None` outside the grid or on a cell no foot centre can be in.
    pub fn label_at(&self, x: f64, y: f64) -> Option<u32> {
        let fi = ((x - self.origin.0) / self.cell).floor();
        let fj = ((y - self.origin.1) / self.cell).floor();
        if !(fi >= 0.0 && fj >= 0.0) || fi >= self.width as f64 || fj >= self.height as f64 {
            return None;
        }
        let l = self.labels[fj as usize * self.width + fi as usize];
        (l != NOT_STANDABLE).then_some(l)
    }

    /// Labels of the standable cells within the goal tolerance of `(x, y)`.
    fn labels_near(&self, x: f64, y: f64, out: &mut Vec<u32>) {
        out.clear();
        let t = self.tolerance + SLACK;
        let c = self.cell;
        let lo_i = (((x - t - self.origin.0) / c).floor() as i64).max(0);
        let hi_i = (((x + t - self.origin.0) / c).floor() as i64).min(self.width as i64 - 1);
        let lo_j = (((y - t - self.origin.1) / c).floor() as i64).max(0);
        let hi_j = (((y + t - self.origin.1) / c).floor() as i64).min(self.height as i64 - 1);
        for j in lo_j..=hi_j {
            for i in lo_i..=hi_i {
                let l = self.labels[j as usize * self.width + i as usize];
                if l == NOT_STANDABLE {
                    continue;
                }
                let qx = self.origin.0 + i as f64 * c;
                let qy = self.origin.1 + j as f64 * c;
                let dx = (qx - x).max(x - (qx + c)).max(0.0);
                let dy = (qy - y).max(y - (qy + c)).max(0.0);
                if dx.hypot(dy) <= t && !out.contains(&l) {
                    out.push(l);
                }
            }
        }
    }

    /// Whether a footstep plan from the feet midpoint pose `start` to `goal`
    /// may exist: `false` only when none can (no component of linked
    /// standable cells holds a start foot and feet within the goal tolerance
    /// of both goal feet). Non-finite poses give `true` (the planner reports
    /// them).
    pub fn may_reach(&self, start: &FeetPose, goal: &FeetPose) -> bool {
        if !(start.is_finite() && goal.is_finite()) {
            return true;
        }
        let s = self.separation;
        let mut from = Vec::with_capacity(2);
        for leg in [Leg::Left, Leg::Right] {
            let f = foot_of(start, leg, s);
            match self.label_at(f.x, f.y) {
                Some(l) => from.push(l),
                // A start foot on a cell the relaxation calls unstandable is
                // in collision; the planner reports it.
                None => return true,
            }
        }
        let (mut near_l, mut near_r) = (Vec::new(), Vec::new());
        let gl = foot_of(goal, Leg::Left, s);
        let gr = foot_of(goal, Leg::Right, s);
        self.labels_near(gl.x, gl.y, &mut near_l);
        self.labels_near(gr.x, gr.y, &mut near_r);
        from.iter()
            .any(|l| near_l.contains(l) && near_r.contains(l))
    }
}
