//! The search: weighted A* with ARA* anytime refinement over a lattice of
//! footstep states.
//!
//! A state is the pair of feet after a step: the standing foot (the lattice
//! key: leg, and its pose binned to `lattice_resolution` and
//! `lattice_angle_bins`) and the foot before it, which is the state's
//! predecessor. The successors of a state depend only on the standing foot,
//! so duplicates are detected on it. Each stored node keeps its exact
//! continuous pose and an immutable parent link; a cheaper path to a known
//! lattice cell makes a new node rather than editing the old one, so every
//! emitted step is exactly a step of the set (or an adjustment step) from
//! its true predecessor.
//!
//! Successors of a state: the step set of the swing leg, plus one
//! goal-directed adjustment step, the swing foot's goal pose relative to the
//! standing foot clipped to the step limits (it lands exactly on the goal
//! when the goal is within one step). A placement is kept when the foot
//! rectangle is free, the chain of cells between the two foot centres is
//! free, and the foot's cell is connected to the goal (finite heuristic).
//! The goal is reached when both feet are within the tolerance of their goal
//! poses.
//!
//! With a [`StepCheck`] ([`FootstepPlanner::plan_on_checked`]) the search
//! also tests the step into each state it expands (and into each goal
//! state) with that check, the feet midpoint moving from the state before
//! to the state after; a state that fails is not expanded and frees its
//! lattice cell. The NAO's reachability checks the whole walking body
//! this way (Section III-E's PlanWalkTo made safe for the body, not only
//! the soles), so the search finds a plan that the whole-body check
//! accepts rather than one it rejects.
//!
//! Budget: the expansion counts `max_expansions` (first plan) and
//! `refine_expansions` (refinement) make the result a pure function of the
//! input; the wall-time cap `time_cap` (none by default) is an opt-in guard
//! that makes it depend on the machine.

use super::geometry::{compose_sc, foot_of, midpoint, mirror, step_offset};
use super::heuristic::{dijkstra, Item};
use super::map::FootstepMap;
use super::params::{FootstepParams, StepOffset};
use super::reach::FootstepReach;
use super::types::{Footstep, FootstepError, FootstepPlan, Leg};
use nbv_core::geom::wrap_angle;
use nbv_core::{FeetPose, Grid2D};
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};
use std::hash::{BuildHasherDefault, Hasher};
use std::time::Instant;

/// Parent index of the two root nodes (the start feet).
const NO_PARENT: u32 = u32::MAX;
/// Check the wall clock every this many expansions.
const CLOCK_EVERY: usize = 256;

/// A test of more than the soles along a walk (the whole body, say), for
/// [`FootstepPlanner::plan_on_checked`]: the search expands a state, and
/// accepts a goal state, only when the step into it passes.
pub trait StepCheck {
    /// Whether the body stays clear while the feet midpoint ([`midpoint`]
    /// of the two feet) moves from `from` to `to`, the midpoints before and
    /// after one step.
    fn step_clear(&mut self, from: &FeetPose, to: &FeetPose) -> bool;
}

/// Multiplicative hasher for the packed lattice keys (deterministic, fast).
#[derive(Default, Clone, Copy)]
pub(crate) struct KeyHasher(u64);

impl Hasher for KeyHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0.rotate_left(5) ^ b as u64).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
        }
    }
    fn write_u64(&mut self, v: u64) {
        // splitmix64 finaliser: every key bit reaches the low (bucket) bits.
        let mut z = v ^ self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        self.0 = z ^ (z >> 31);
    }
}

#[derive(Debug, Clone, Copy)]
struct Node {
    pose: FeetPose,
    leg: Leg,
    g: f64,
    h: f64,
    parent: u32,
    key: u64,
    /// ARA* iteration in which this lattice cell was expanded (0 = never).
    closed: u32,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Open {
    f: f64,
    h: f64,
    n: u32,
}

impl Eq for Open {}

impl Ord for Open {
    fn cmp(&self, o: &Self) -> Ordering {
        // Min-heap on f, then h, then creation order.
        o.f.total_cmp(&self.f)
            .then_with(|| o.h.total_cmp(&self.h))
            .then_with(|| o.n.cmp(&self.n))
    }
}

impl PartialOrd for Open {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// Reusable scratch of the footstep search (heuristic grid, lattice index,
/// node store, open list). Reusing one across queries avoids reallocating;
/// results do not depend on what it held before.
#[derive(Default)]
pub struct FootstepWorkspace {
    dist: Vec<f64>,
    dheap: BinaryHeap<Item>,
    nodes: Vec<Node>,
    index: HashMap<u64, u32, BuildHasherDefault<KeyHasher>>,
    open: BinaryHeap<Open>,
    incons: Vec<u32>,
    steps: [Vec<StepOffset>; 2],
}

/// The footstep planner (PlanWalkTo of Algorithm 1, Section III-E).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FootstepPlanner {
    /// Step set, foot, tolerances, lattice, costs and budget.
    pub params: FootstepParams,
}

/// Per-query constants of the search.
struct Query<'m, 'g> {
    map: &'m FootstepMap<'g>,
    /// The start feet midpoint (where the first step's check starts).
    start: FeetPose,
    goal: [FeetPose; 2],
    hscale: f64,
    inv_res: f64,
    bin: f64,
    bins: i64,
}

#[inline]
fn leg_ix(l: Leg) -> usize {
    match l {
        Leg::Left => 0,
        Leg::Right => 1,
    }
}

impl Query<'_, '_> {
    #[inline]
    fn key(&self, p: &FeetPose, leg: Leg) -> u64 {
        let g = self.map.grid();
        let ix = ((p.x - g.origin.x) * self.inv_res).floor() as i64;
        let iy = ((p.y - g.origin.y) * self.inv_res).floor() as i64;
        let ib = ((p.theta / self.bin).round() as i64).rem_euclid(self.bins);
        ((leg_ix(leg) as u64) << 63)
            | (((ib as u64) & 0xff) << 48)
            | (((ix as u64) & 0xff_ffff) << 24)
            | ((iy as u64) & 0xff_ffff)
    }

    /// Heuristic of a foot pose (infinite when its cell is not connected to the goal).
    #[inline]
    fn h(&self, p: &FeetPose, dist: &[f64]) -> f64 {
        match self.map.grid().cell_of(p.x, p.y) {
            Some((i, j)) => dist[self.map.grid().index(i, j)] * self.hscale,
            None => f64::INFINITY,
        }
    }
}

impl FootstepPlanner {
    /// A planner with the given parameters.
    pub fn new(params: FootstepParams) -> Self {
        Self { params }
    }

    /// Plans footsteps from the feet midpoint pose `start` to `goal` on
    /// `occupied` (M2D^e, `true` = occupied; outside the grid counts as
    /// occupied). Convenience for [`FootstepMap::new`], [`FootstepReach::new`]
    /// and [`Self::plan_on_bounded`] with a fresh workspace.
    pub fn plan(
        &self,
        occupied: &Grid2D<bool>,
        start: FeetPose,
        goal: FeetPose,
    ) -> Result<FootstepPlan, FootstepError> {
        let map = FootstepMap::new(occupied, &self.params)?;
        let reach = FootstepReach::new(&map, &self.params)?;
        self.plan_on_bounded(&map, &reach, start, goal, &mut FootstepWorkspace::default())
    }

    /// Whether both feet of the midpoint pose `mid` are free on `map`.
    pub fn feet_free(&self, map: &FootstepMap<'_>, mid: &FeetPose) -> bool {
        let s = self.params.separation;
        map.foot_free(&foot_of(mid, Leg::Left, s)) && map.foot_free(&foot_of(mid, Leg::Right, s))
    }

    /// Whether the feet at midpoint `start` are already within the goal
    /// tolerances of the feet at `goal` (both feet, position and heading):
    /// then every plan from `start` to `goal` is the empty plan.
    pub fn at_goal(&self, start: &FeetPose, goal: &FeetPose) -> bool {
        let s = self.params.separation;
        [Leg::Left, Leg::Right]
            .into_iter()
            .all(|l| near(&self.params, &foot_of(start, l, s), &foot_of(goal, l, s)))
    }

    /// Plans on a prepared map, reusing `ws`. The map must have been
    /// prepared with the same foot size as `self.params`.
    pub fn plan_on(
        &self,
        map: &FootstepMap<'_>,
        start: FeetPose,
        goal: FeetPose,
        ws: &mut FootstepWorkspace,
    ) -> Result<FootstepPlan, FootstepError> {
        self.plan_impl(map, None, start, goal, ws, None)
    }

    /// [`Self::plan_on`] with the admissible infeasibility test `reach`
    /// (built for the same `map` and these parameters, see
    /// [`FootstepReach`]) between the checks of the start and goal feet and
    /// the search: a goal that no plan can reach is
    /// [`FootstepError::NotConnected`] at once, without a search. Every
    /// other query gives what [`Self::plan_on`] gives. Errors with
    /// [`FootstepError::InvalidMap`] when `reach` was built for another map.
    pub fn plan_on_bounded(
        &self,
        map: &FootstepMap<'_>,
        reach: &FootstepReach,
        start: FeetPose,
        goal: FeetPose,
        ws: &mut FootstepWorkspace,
    ) -> Result<FootstepPlan, FootstepError> {
        self.plan_impl(map, Some(reach), start, goal, ws, None)
    }

    /// [`Self::plan_on_bounded`] (or [`Self::plan_on`] without `reach`)
    /// that also applies `check` to the steps of the search: a state whose
    /// step from its predecessor fails the check is not expanded, and a goal
    /// state whose last step fails it is not a goal (the first step starts
    /// at `start` itself). Every step of a returned plan has passed `check`;
    /// a plan around what the check rejects is found when the lattice holds
    /// one within the budget, and a query the check blocks everywhere ends
    /// as [`FootstepError::NoPath`] or [`FootstepError::BudgetExhausted`].
    /// Without rejections by `check` the result is that of
    /// [`Self::plan_on_bounded`].
    pub fn plan_on_checked(
        &self,
        map: &FootstepMap<'_>,
        reach: Option<&FootstepReach>,
        start: FeetPose,
        goal: FeetPose,
        ws: &mut FootstepWorkspace,
        check: &mut dyn StepCheck,
    ) -> Result<FootstepPlan, FootstepError> {
        self.plan_impl(map, reach, start, goal, ws, Some(check))
    }

    fn plan_impl(
        &self,
        map: &FootstepMap<'_>,
        reach: Option<&FootstepReach>,
        start: FeetPose,
        goal: FeetPose,
        ws: &mut FootstepWorkspace,
        mut check: Option<&mut dyn StepCheck>,
    ) -> Result<FootstepPlan, FootstepError> {
        let t0 = Instant::now();
        let p = &self.params;
        let (start_feet, goal_feet) = self.query_feet(map, &start, &goal)?;
        if near(p, &start_feet[0], &goal_feet[0]) && near(p, &start_feet[1], &goal_feet[1]) {
            return Ok(FootstepPlan {
                steps: Vec::new(),
                cost: 0.0,
                expanded: 0,
                weight: 1.0,
            });
        }
        if let Some(reach) = reach {
            if !reach.matches(map) {
                return Err(FootstepError::InvalidMap {
                    what: "the FootstepReach was built for another map",
                });
            }
            if !reach.may_reach(&start, &goal) {
                return Err(FootstepError::NotConnected);
            }
        }
        let q = self.prepare(map, start, &start_feet, goal_feet, ws)?;
        let mut s = SearchState {
            eps: p.initial_weight,
            iter: 1,
            expanded: 0,
            best_goal: None,
            first_at: None,
            stop: None,
        };
        let mut weight = f64::INFINITY;
        loop {
            self.improve_path(&q, ws, &mut s, t0, &mut check);
            if s.stop.is_some() || s.best_goal.is_none() {
                break;
            }
            weight = s.eps;
            if s.eps <= 1.0 {
                break;
            }
            // Next ARA* iteration: OPEN += INCONS, re-keyed with the smaller weight.
            s.eps = (s.eps - p.weight_decrement).max(1.0);
            s.iter += 1;
            let mut items: Vec<u32> = ws.open.drain().map(|o| o.n).collect();
            items.append(&mut ws.incons);
            for n in items {
                let node = &ws.nodes[n as usize];
                if ws.index.get(&node.key) == Some(&n) {
                    ws.open.push(Open {
                        f: node.g + s.eps * node.h,
                        h: node.h,
                        n,
                    });
                }
            }
        }
        let elapsed_s = t0.elapsed().as_secs_f64();
        let Some((cost, last)) = s.best_goal else {
            return Err(if s.stop.is_some() {
                FootstepError::BudgetExhausted {
                    expanded: s.expanded,
                    elapsed_s,
                }
            } else {
                FootstepError::NoPath
            });
        };
        Ok(FootstepPlan {
            steps: ws.path_to(last),
            cost,
            expanded: s.expanded,
            weight,
        })
    }

    /// Validates the parameters and the query and returns the start and
    /// goal feet (left, right), both free on `map`.
    fn query_feet(
        &self,
        map: &FootstepMap<'_>,
        start: &FeetPose,
        goal: &FeetPose,
    ) -> Result<([FeetPose; 2], [FeetPose; 2]), FootstepError> {
        self.params.validate()?;
        for (what, v) in [
            ("start x", start.x),
            ("start y", start.y),
            ("start theta", start.theta),
            ("goal x", goal.x),
            ("goal y", goal.y),
            ("goal theta", goal.theta),
        ] {
            if !v.is_finite() {
                return Err(FootstepError::InvalidPose { what, value: v });
            }
        }
        let grid = map.grid();
        for (what, q) in [("start", start), ("goal", goal)] {
            if !map.contains(q.x, q.y) {
                return Err(FootstepError::OutOfMap {
                    what,
                    x: q.x,
                    y: q.y,
                    x_min: grid.origin.x,
                    x_max: grid.origin.x + grid.width as f64 * grid.cell,
                    y_min: grid.origin.y,
                    y_max: grid.origin.y + grid.height as f64 * grid.cell,
                });
            }
        }
        let sep = self.params.separation;
        let feet = |m: &FeetPose| [foot_of(m, Leg::Left, sep), foot_of(m, Leg::Right, sep)];
        let (start_feet, goal_feet) = (feet(start), feet(goal));
        if !start_feet.iter().all(|f| map.foot_free(f)) {
            return Err(FootstepError::StartInCollision);
        }
        if !goal_feet.iter().all(|f| map.foot_free(f)) {
            return Err(FootstepError::GoalInCollision);
        }
        Ok((start_feet, goal_feet))
    }

    /// The per-query constants, the heuristic grid, the step sets and the
    /// roots and start states in `ws`. [`FootstepError::NoPath`] when no
    /// start state is connected to the goal.
    fn prepare<'m, 'g>(
        &self,
        map: &'m FootstepMap<'g>,
        start: FeetPose,
        start_feet: &[FeetPose; 2],
        goal_feet: [FeetPose; 2],
        ws: &mut FootstepWorkspace,
    ) -> Result<Query<'m, 'g>, FootstepError> {
        let p = &self.params;
        let grid = map.grid();
        // Heuristic, once per query.
        let mut seeds = [0usize; 2];
        for (s, f) in seeds.iter_mut().zip(&goal_feet) {
            // Free feet have their centre cell inside the grid.
            let (i, j) = grid.cell_of(f.x, f.y).unwrap_or((0, 0));
            *s = grid.index(i, j);
        }
        dijkstra(grid, &seeds, &mut ws.dist, &mut ws.dheap);
        let q = Query {
            map,
            start,
            goal: goal_feet,
            hscale: 1.0 + p.step_cost / p.max_advance().max(1e-6),
            inv_res: 1.0 / p.lattice_resolution,
            bin: std::f64::consts::TAU / p.lattice_angle_bins as f64,
            bins: p.lattice_angle_bins as i64,
        };

        // Step sets per swing leg.
        ws.steps[0].clear();
        ws.steps[0].extend(p.steps.iter().copied());
        ws.steps[1].clear();
        ws.steps[1].extend(p.steps.iter().map(mirror));

        ws.nodes.clear();
        ws.index.clear();
        ws.open.clear();
        ws.incons.clear();
        // Roots 0 (left) and 1 (right): the start feet as the "previous"
        // foot of the start states 2 (standing on the right foot, left
        // swings next) and 3 (standing on the left foot).
        for (k, leg) in [Leg::Left, Leg::Right].into_iter().enumerate() {
            ws.nodes.push(Node {
                pose: start_feet[k],
                leg,
                g: 0.0,
                h: 0.0,
                parent: NO_PARENT,
                key: u64::MAX,
                closed: 0,
            });
        }
        let mut any_start = false;
        for (k, leg) in [Leg::Right, Leg::Left].into_iter().enumerate() {
            let pose = start_feet[leg_ix(leg)];
            let h = q.h(&pose, &ws.dist);
            let key = q.key(&pose, leg);
            let n = ws.nodes.len() as u32;
            ws.nodes.push(Node {
                pose,
                leg,
                g: 0.0,
                h,
                parent: k as u32,
                key,
                closed: 0,
            });
            if h.is_finite() {
                ws.index.insert(key, n);
                ws.open.push(Open {
                    f: p.initial_weight * h,
                    h,
                    n,
                });
                any_start = true;
            }
        }
        if any_start {
            Ok(q)
        } else {
            Err(FootstepError::NoPath)
        }
    }

    /// ImprovePath(eps) of ARA*: expands the open list until its best `f`
    /// is no better than the best goal, or the budget ends (`s.stop`).
    fn improve_path(
        &self,
        q: &Query<'_, '_>,
        ws: &mut FootstepWorkspace,
        s: &mut SearchState,
        t0: Instant,
        check: &mut Option<&mut dyn StepCheck>,
    ) {
        let p = &self.params;
        loop {
            let g_goal = s.best_goal.map_or(f64::INFINITY, |b| b.0);
            let Some(top) = ws.open.peek().copied() else {
                return;
            };
            if top.f >= g_goal {
                return;
            }
            if s.expanded >= p.max_expansions
                || s.first_at
                    .is_some_and(|f| s.expanded - f >= p.refine_expansions)
            {
                s.stop = Some(Stop::Budget);
                return;
            }
            if s.expanded.is_multiple_of(CLOCK_EVERY) && t0.elapsed().as_secs_f64() > p.time_cap {
                s.stop = Some(Stop::Time);
                return;
            }
            ws.open.pop();
            let n = top.n;
            let node = ws.nodes[n as usize];
            if ws.index.get(&node.key) != Some(&n) || node.closed == s.iter {
                continue;
            }
            ws.nodes[n as usize].closed = s.iter;
            s.expanded += 1;
            if let Some(c) = check.as_deref_mut() {
                // Nodes 0..4 are the roots and the start states.
                if n >= 4 && !ws.step_clear(q, node.parent, &node.pose, node.leg, c) {
                    // Free the lattice cell for a state that reaches it
                    // from elsewhere.
                    ws.index.remove(&node.key);
                    continue;
                }
            }
            self.expand(q, ws, s, n, &node, check);
        }
    }

    /// Generates the successors of node `n` (`node`): the step set of the
    /// swing leg and the adjustment step towards its goal.
    fn expand(
        &self,
        q: &Query<'_, '_>,
        ws: &mut FootstepWorkspace,
        s: &mut SearchState,
        n: u32,
        node: &Node,
        check: &mut Option<&mut dyn StepCheck>,
    ) {
        let p = &self.params;
        let swing = node.leg.other();
        let sc = node.pose.theta.sin_cos();
        let si = leg_ix(swing);
        let nsteps = ws.steps[si].len();
        for k in 0..=nsteps {
            let off = if k < nsteps {
                ws.steps[si][k]
            } else {
                // Adjustment step towards the swing foot's goal.
                let rel = step_offset(&node.pose, &q.goal[si], swing);
                let c = p.limits.clip(&rel);
                match swing {
                    Leg::Left => c,
                    Leg::Right => mirror(&c),
                }
            };
            let landing = compose_sc(&node.pose, sc, &off);
            let off_l = match swing {
                Leg::Left => off,
                Leg::Right => mirror(&off),
            };
            let g_new = node.g + p.step_cost_of(&off_l);
            if g_new >= s.best_goal.map_or(f64::INFINITY, |b| b.0) {
                continue;
            }
            let h = q.h(&landing, &ws.dist);
            if !h.is_finite() {
                continue;
            }
            let is_goal =
                near(p, &landing, &q.goal[si]) && near(p, &node.pose, &q.goal[leg_ix(node.leg)]);
            let key = q.key(&landing, swing);
            let old = if is_goal {
                None
            } else {
                match ws.index.get(&key) {
                    Some(&o) if ws.nodes[o as usize].g <= g_new => continue,
                    Some(&o) => Some(o),
                    None => None,
                }
            };
            if !q.map.foot_free(&landing)
                || !q
                    .map
                    .segment_free(node.pose.x, node.pose.y, landing.x, landing.y)
            {
                continue;
            }
            let idx = ws.nodes.len() as u32;
            let closed = old.map_or(0, |o| ws.nodes[o as usize].closed);
            ws.nodes.push(Node {
                pose: landing,
                leg: swing,
                g: g_new,
                h,
                parent: n,
                key,
                closed,
            });
            if is_goal {
                if let Some(c) = check.as_deref_mut() {
                    if !ws.step_clear(q, n, &landing, swing, c) {
                        ws.nodes.pop();
                        continue;
                    }
                }
                s.best_goal = Some((g_new, idx));
                s.first_at.get_or_insert(s.expanded);
                continue;
            }
            ws.index.insert(key, idx);
            if closed == s.iter {
                ws.incons.push(idx);
            } else {
                ws.open.push(Open {
                    f: g_new + s.eps * h,
                    h,
                    n: idx,
                });
            }
        }
    }
}

/// Whether foot pose `a` is within the goal tolerances of `b`.
#[inline]
fn near(p: &FootstepParams, a: &FeetPose, b: &FeetPose) -> bool {
    a.distance(b) <= p.goal_position_tolerance
        && wrap_angle(a.theta - b.theta).abs() <= p.goal_angle_tolerance
}

/// Why a search stopped before it proved its result.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Stop {
    /// `max_expansions` or `refine_expansions` reached.
    Budget,
    /// `time_cap` passed.
    Time,
}

/// The mutable state of one ARA* search.
struct SearchState {
    /// Current weight of the heuristic.
    eps: f64,
    /// ARA* iteration (1-based).
    iter: u32,
    /// Expansions so far, over all iterations.
    expanded: usize,
    /// Cost and node of the best goal state found.
    best_goal: Option<(f64, u32)>,
    /// Expansions when the first goal was found.
    first_at: Option<usize>,
    /// Set when the budget stopped the search.
    stop: Option<Stop>,
}

impl FootstepWorkspace {
    /// The feet midpoint of the state that node `n` stands in (its pose and
    /// its parent's; the start midpoint for the start states and roots).
    fn state_midpoint(&self, q: &Query<'_, '_>, n: u32) -> FeetPose {
        if n < 4 {
            return q.start;
        }
        let node = &self.nodes[n as usize];
        let other = &self.nodes[node.parent as usize].pose;
        match node.leg {
            Leg::Left => midpoint(&node.pose, other),
            Leg::Right => midpoint(other, &node.pose),
        }
    }

    /// `check` of the step that lands `leg`'s foot at `landing` from the
    /// state of node `from` (whose standing foot is the other leg).
    fn step_clear(
        &self,
        q: &Query<'_, '_>,
        from: u32,
        landing: &FeetPose,
        leg: Leg,
        check: &mut dyn StepCheck,
    ) -> bool {
        let a = self.state_midpoint(q, from);
        let stand = &self.nodes[from as usize].pose;
        let b = match leg {
            Leg::Left => midpoint(landing, stand),
            Leg::Right => midpoint(stand, landing),
        };
        check.step_clear(&a, &b)
    }

    /// The steps from the start to node `last` (nodes 0..4 are the roots
    /// and the start states: not steps).
    fn path_to(&self, last: u32) -> Vec<Footstep> {
        let mut steps = Vec::new();
        let mut k = last;
        while k >= 4 {
            let node = &self.nodes[k as usize];
            steps.push(Footstep {
                leg: node.leg,
                pose: node.pose,
            });
            k = node.parent;
        }
        steps.reverse();
        steps
    }
}
