//! Lazy EvaluatePoses: Algorithm 1 lines 11-20 with exact gains computed
//! only where they can change the outcome.
//!
//! Line 12 visits the candidates in decreasing gain (ties: lower index
//! first) and stops at the first feasible one, at the first one below
//! `g_th`, or when the check budget is spent. Only the candidates it
//! visits, and the one that ends it, need their exact gain; every other
//! gain is needed only to know that it is not larger. [`select`] takes an
//! admissible upper bound per candidate (`gain <= bound`, `+inf` when
//! none is known) and computes exact gains in decreasing order of bound,
//! in batches, until the next candidate of line 12's order is known: the
//! evaluated candidate with the highest (gain, lower index) whose key is
//! above every unevaluated candidate's (bound, index) key, or the proof
//! that every remaining gain is below `g_th` (every remaining bound and
//! every evaluated gain is). The reachability checks therefore see the same
//! candidates, with the same exact gains, in the same order as when every
//! gain is computed first ([`select_eager`], the reference); a property
//! test checks both on random gains, bounds and feasibility.
//!
//! The best gain of the batch (the report's `best_gain`) is also exact:
//! when a candidate is visited it is the first visited one's gain (line
//! 12's first candidate has the highest gain), otherwise evaluation goes on
//! in bound order until the highest exact gain is at least every remaining
//! bound.
//!
//! Batches: the unevaluated candidates are taken in decreasing bound,
//! [`FIRST_BATCH`] of them at first and twice as many in each following
//! batch of the same call (a bound that let the first batch through is
//! probably loose for the next ones too), but only those whose bound can
//! still matter. Candidates without a bound (`+inf`) always go together in
//! one batch, so an evaluator that gives no bounds is called once with
//! every candidate, in index order, as before. The schedule depends on
//! nothing but the bounds and gains, so the number of exact evaluations is
//! deterministic (it does not depend on the number of threads).

use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Candidates in the first batch of exact evaluations of a [`select`] call
/// (candidates without a bound not counted); each next batch is twice as large.
pub const FIRST_BATCH: usize = 16;

/// A gain or a bound that breaks the contract of [`select`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SelectError {
    /// The exact evaluation wrote another number of gains than asked for.
    #[error("{got} gains for {expected} candidates")]
    GainCount {
        /// Gains asked for.
        expected: usize,
        /// Gains written.
        got: usize,
    },
    /// An exact gain is NaN, infinite or negative.
    #[error("gain {gain} of candidate {index} is not finite and >= 0")]
    InvalidGain {
        /// Candidate index.
        index: usize,
        /// The gain.
        gain: f64,
    },
    /// A bound is NaN or negative.
    #[error("upper bound {bound} of candidate {index} is NaN or negative")]
    InvalidBound {
        /// Candidate index.
        index: usize,
        /// The bound.
        bound: f64,
    },
    /// An exact gain is above the bound given for it: the bound is not
    /// admissible and the lazy order could differ from the exact one.
    #[error("gain {gain} of candidate {index} exceeds its upper bound {bound}")]
    Inadmissible {
        /// Candidate index.
        index: usize,
        /// The exact gain.
        gain: f64,
        /// The bound.
        bound: f64,
    },
}

/// What one selection did: the same from [`select`] and [`select_eager`]
/// except for `gains`, `exact` and `evaluated`.
#[derive(Debug, Clone, PartialEq)]
pub struct Selection<P> {
    /// The reachability checks made, in order: (candidate index, exact gain).
    pub checks: Vec<(usize, f64)>,
    /// The feasible candidate chosen: (index, exact gain, what the check
    /// returned).
    pub chosen: Option<(usize, f64, P)>,
    /// Whether line 13's branch was taken: the next candidate was below
    /// `g_th`, or there were no candidates. `false` with no choice means
    /// every candidate visited was infeasible or the check budget was spent.
    pub low_gain: bool,
    /// The highest exact gain of the batch, `None` when it is empty.
    pub best_gain: Option<f64>,
    /// Per candidate: its exact gain where `exact` is set, its bound elsewhere.
    pub gains: Vec<f64>,
    /// Per candidate: whether its gain was computed exactly.
    pub exact: Vec<bool>,
    /// Candidates whose gain was computed exactly.
    pub evaluated: usize,
}

/// A candidate in line 12's order: the greater comes first (higher value,
/// then lower index). Values are not NaN here.
#[derive(Debug, Clone, Copy)]
struct Ranked {
    value: f64,
    index: usize,
}

impl Ord for Ranked {
    fn cmp(&self, other: &Self) -> Ordering {
        self.value
            .total_cmp(&other.value)
            .then(other.index.cmp(&self.index))
    }
}

impl PartialOrd for Ranked {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl PartialEq for Ranked {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Ranked {}

/// The next candidate of line 12's order.
enum Next {
    /// This candidate, with its exact gain.
    Candidate(usize, f64),
    /// Some remain, and every remaining gain is below `g_th`.
    Below,
    /// None remain.
    Exhausted,
}

/// Every bound must be `>= 0` or `+inf`, not NaN.
pub(crate) fn check_bounds(bounds: &[f64]) -> Result<(), SelectError> {
    match bounds.iter().position(|b| b.is_nan() || *b < 0.0) {
        Some(index) => Err(SelectError::InvalidBound {
            index,
            bound: bounds[index],
        }),
        None => Ok(()),
    }
}

/// `gains[k]`, the exact gain of candidate `indices[k]`, must be one per
/// index, finite, `>= 0` and at most its bound `bounds[indices[k]]`.
pub(crate) fn check_exact(
    indices: &[usize],
    gains: &[f64],
    bounds: &[f64],
) -> Result<(), SelectError> {
    if gains.len() != indices.len() {
        return Err(SelectError::GainCount {
            expected: indices.len(),
            got: gains.len(),
        });
    }
    for (&index, &g) in indices.iter().zip(gains) {
        if !g.is_finite() || g < 0.0 {
            return Err(SelectError::InvalidGain { index, gain: g });
        }
        if g > bounds[index] {
            return Err(SelectError::Inadmissible {
                index,
                gain: g,
                bound: bounds[index],
            });
        }
    }
    Ok(())
}

/// Lines 11-20 with lazy gains: see the module docs.
///
/// - `bounds`: one admissible upper bound per candidate, `>= 0`, `+inf`
///   where none is known (a NaN or negative bound is an error).
/// - `exact(indices, out)`: clears `out` and writes the exact gains of the
///   candidates `indices` (ascending), in that order. Errors it returns are
///   passed on.
/// - `skip(index, gain)`: whether line 12 passes over a candidate that it
///   reaches with a gain of at least `g_th`, without a check and without
///   counting it against `max_checks` (the planner's memory of fruitless
///   candidates, [`super::memory`]); `|_, _| false` for the plain listing.
/// - `check(index, gain)`: the reachability check of a candidate;
///   `Some(plan)` when it is feasible, which ends the selection.
/// - `gain_threshold`: `g_th`; `max_checks`: the most checks made.
///
/// Exact gains must be finite, `>= 0` and at most their bound, otherwise
/// the selection ends with the [`SelectError`]. `-0.0` counts as `+0.0`.
pub fn select<P, E: From<SelectError>>(
    bounds: &[f64],
    gain_threshold: f64,
    max_checks: usize,
    mut exact: impl FnMut(&[usize], &mut Vec<f64>) -> Result<(), E>,
    skip: impl FnMut(usize, f64) -> bool,
    check: impl FnMut(usize, f64) -> Result<Option<P>, E>,
) -> Result<Selection<P>, E> {
    let n = bounds.len();
    check_bounds(bounds)?;
    let mut st = State {
        gains: bounds.iter().map(|b| b + 0.0).collect(),
        exact: vec![false; n],
        evaluated: 0,
        unevaluated: bounds
            .iter()
            .enumerate()
            .map(|(index, &b)| Ranked {
                value: b + 0.0,
                index,
            })
            .collect(),
        ready: BinaryHeap::new(),
        batch: FIRST_BATCH,
        indices: Vec::new(),
        out: Vec::new(),
        g_th: gain_threshold,
    };
    let visit = visit_in_order(
        &mut || st.next(&mut exact),
        gain_threshold,
        max_checks,
        skip,
        check,
    )?;
    let best_gain = match visit.first_gain {
        Some(g) => Some(g),
        None if n == 0 => None,
        None => Some(st.best(&mut exact)?),
    };
    Ok(Selection {
        checks: visit.checks,
        chosen: visit.chosen,
        low_gain: visit.low_gain,
        best_gain,
        gains: st.gains,
        exact: st.exact,
        evaluated: st.evaluated,
    })
}

/// The reference: every gain given, lines 12-20 as Algorithm 1 states
/// them (the planner's loop before lazy evaluation). Gains must be finite
/// and `>= 0` (not checked here).
pub fn select_eager<P, E>(
    gains: &[f64],
    gain_threshold: f64,
    max_checks: usize,
    skip: impl FnMut(usize, f64) -> bool,
    check: impl FnMut(usize, f64) -> Result<Option<P>, E>,
) -> Result<Selection<P>, E> {
    let mut heap: BinaryHeap<Ranked> = gains
        .iter()
        .enumerate()
        .map(|(index, &g)| Ranked {
            value: g + 0.0,
            index,
        })
        .collect();
    let mut next = || {
        Ok(match heap.pop() {
            Some(r) => Next::Candidate(r.index, r.value),
            None => Next::Exhausted,
        })
    };
    let visit = visit_in_order(&mut next, gain_threshold, max_checks, skip, check)?;
    Ok(Selection {
        checks: visit.checks,
        chosen: visit.chosen,
        low_gain: visit.low_gain,
        best_gain: gains.iter().map(|g| g + 0.0).reduce(f64::max),
        gains: gains.iter().map(|g| g + 0.0).collect(),
        exact: vec![true; gains.len()],
        evaluated: gains.len(),
    })
}

struct Visit<P> {
    checks: Vec<(usize, f64)>,
    chosen: Option<(usize, f64, P)>,
    low_gain: bool,
    /// The gain of the first candidate line 12 reached, if any.
    first_gain: Option<f64>,
}

/// Lines 12-20 over candidates given in order by `next`.
fn visit_in_order<P, E>(
    next: &mut dyn FnMut() -> Result<Next, E>,
    gain_threshold: f64,
    max_checks: usize,
    mut skip: impl FnMut(usize, f64) -> bool,
    mut check: impl FnMut(usize, f64) -> Result<Option<P>, E>,
) -> Result<Visit<P>, E> {
    let mut v = Visit {
        checks: Vec::new(),
        chosen: None,
        low_gain: false,
        first_gain: None,
    };
    let mut first = true;
    loop {
        match next()? {
            Next::Exhausted => {
                // No candidates at all counts as low gain.
                v.low_gain = first;
                break;
            }
            Next::Below => {
                v.low_gain = true;
                break;
            }
            Next::Candidate(i, g) => {
                if first {
                    v.first_gain = Some(g);
                }
                first = false;
                // Line 13.
                if g < gain_threshold {
                    v.low_gain = true;
                    break;
                }
                if skip(i, g) {
                    continue;
                }
                if v.checks.len() >= max_checks {
                    break;
                }
                // Line 20.
                v.checks.push((i, g));
                if let Some(plan) = check(i, g)? {
                    v.chosen = Some((i, g, plan));
                    break;
                }
            }
        }
    }
    Ok(v)
}

/// The lazy side's bookkeeping.
struct State {
    gains: Vec<f64>,
    exact: Vec<bool>,
    evaluated: usize,
    /// Candidates not yet evaluated, by bound.
    unevaluated: BinaryHeap<Ranked>,
    /// Evaluated candidates not yet visited, by exact gain.
    ready: BinaryHeap<Ranked>,
    /// Size of the next batch (candidates with a finite bound).
    batch: usize,
    indices: Vec<usize>,
    out: Vec<f64>,
    g_th: f64,
}

impl State {
    /// The next candidate of line 12's order, evaluating as needed.
    fn next<E: From<SelectError>>(
        &mut self,
        exact: &mut impl FnMut(&[usize], &mut Vec<f64>) -> Result<(), E>,
    ) -> Result<Next, E> {
        loop {
            let r = self.ready.peek().copied();
            let Some(u) = self.unevaluated.peek().copied() else {
                return Ok(match self.ready.pop() {
                    Some(r) => Next::Candidate(r.index, r.value),
                    None => Next::Exhausted,
                });
            };
            if let Some(r) = r {
                // An unevaluated candidate's key is at least its true key,
                // so a ready one above every unevaluated key comes next.
                if r > u {
                    self.ready.pop();
                    return Ok(Next::Candidate(r.index, r.value));
                }
            }
            if u.value < self.g_th && r.is_none_or(|r| r.value < self.g_th) {
                return Ok(Next::Below);
            }
            // `u` is needed: its bound is at least g_th (if it were below,
            // `r` would be at least g_th and above `u`) and its key is
            // above `r`'s.
            let g_th = self.g_th;
            self.evaluate(exact, |c| c.value >= g_th && r.is_none_or(|r| *c > r))?;
        }
    }

    /// The highest exact gain, evaluating until it is at least every
    /// remaining bound (called only before any candidate was visited).
    fn best<E: From<SelectError>>(
        &mut self,
        exact: &mut impl FnMut(&[usize], &mut Vec<f64>) -> Result<(), E>,
    ) -> Result<f64, E> {
        loop {
            let r = self.ready.peek().copied();
            let Some(u) = self.unevaluated.peek().copied() else {
                break;
            };
            if r.is_some_and(|r| r.value >= u.value) {
                break;
            }
            self.evaluate(exact, |c| r.is_none_or(|r| c.value > r.value))?;
        }
        Ok(self.ready.peek().map_or(0.0, |r| r.value))
    }

    /// Evaluates the next batch: unevaluated candidates in decreasing
    /// bound while `needed` holds (the first one must satisfy it), at most
    /// `self.batch` with a finite bound, then doubles the batch size.
    fn evaluate<E: From<SelectError>>(
        &mut self,
        exact: &mut impl FnMut(&[usize], &mut Vec<f64>) -> Result<(), E>,
        needed: impl Fn(&Ranked) -> bool,
    ) -> Result<(), E> {
        self.indices.clear();
        let mut finite = 0;
        while let Some(u) = self.unevaluated.peek() {
            if !needed(u) || (u.value.is_finite() && finite >= self.batch) {
                break;
            }
            finite += usize::from(u.value.is_finite());
            self.indices.push(u.index);
            self.unevaluated.pop();
        }
        debug_assert!(!self.indices.is_empty(), "a batch evaluates something");
        self.indices.sort_unstable();
        if finite > 0 {
            self.batch = self.batch.saturating_mul(2);
        }
        self.out.clear();
        exact(&self.indices, &mut self.out)?;
        // `gains` still holds the bounds of the candidates just evaluated.
        check_exact(&self.indices, &self.out, &self.gains)?;
        for (&index, &g) in self.indices.iter().zip(&self.out) {
            let g = g + 0.0;
            self.gains[index] = g;
            self.exact[index] = true;
            self.evaluated += 1;
            self.ready.push(Ranked { value: g, index });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::convert::Infallible;

    #[derive(Debug, PartialEq)]
    enum TestError {
        Select(SelectError),
    }

    impl From<SelectError> for TestError {
        fn from(e: SelectError) -> Self {
            Self::Select(e)
        }
    }

    /// Runs both sides on the same gains, bounds and feasibility; returns
    /// (lazy, eager) and the indices the lazy side evaluated, per call.
    #[allow(clippy::type_complexity)]
    fn both(
        gains: &[f64],
        bounds: &[f64],
        feasible: &[bool],
        g_th: f64,
        max_checks: usize,
    ) -> (Selection<()>, Selection<()>, Vec<Vec<usize>>) {
        both_skipping(gains, bounds, feasible, g_th, max_checks, &|_| false)
    }

    /// [`both`] with the candidates for which `skipped` is true passed over.
    #[allow(clippy::type_complexity)]
    fn both_skipping(
        gains: &[f64],
        bounds: &[f64],
        feasible: &[bool],
        g_th: f64,
        max_checks: usize,
        skipped: &dyn Fn(usize) -> bool,
    ) -> (Selection<()>, Selection<()>, Vec<Vec<usize>>) {
        let mut calls = Vec::new();
        let lazy = select::<(), TestError>(
            bounds,
            g_th,
            max_checks,
            |idx, out| {
                calls.push(idx.to_vec());
                out.extend(idx.iter().map(|&i| gains[i]));
                Ok(())
            },
            |i, _| skipped(i),
            |i, _| Ok(feasible[i].then_some(())),
        )
        .expect("valid gains and bounds");
        let eager = select_eager::<(), Infallible>(
            gains,
            g_th,
            max_checks,
            |i, _| skipped(i),
            |i, _| Ok(feasible[i].then_some(())),
        )
        .expect("infallible");
        (lazy, eager, calls)
    }

    fn same(lazy: &Selection<()>, eager: &Selection<()>) {
        assert_eq!(lazy.checks, eager.checks);
        assert_eq!(lazy.chosen, eager.chosen);
        assert_eq!(lazy.low_gain, eager.low_gain);
        assert_eq!(
            lazy.best_gain.map(f64::to_bits),
            eager.best_gain.map(f64::to_bits)
        );
        for (i, (&g, &e)) in lazy.gains.iter().zip(&lazy.exact).enumerate() {
            if e {
                assert_eq!(g.to_bits(), eager.gains[i].to_bits());
            } else {
                assert!(g >= eager.gains[i]);
            }
        }
        assert_eq!(lazy.exact.iter().filter(|e| **e).count(), lazy.evaluated);
    }

    /// A case: gains from a small set (many ties), bounds = gain + slack
    /// (0, small, large or none), feasibility, g_th and the check budget.
    fn case() -> impl Strategy<Value = (Vec<f64>, Vec<f64>, Vec<bool>, f64, usize)> {
        (0usize..60).prop_flat_map(|n| {
            (
                prop::collection::vec((0u32..12, 0u32..5, any::<bool>()), n),
                0u32..12,
                1usize..8,
            )
                .prop_map(|(c, th, max_checks)| {
                    let gains: Vec<f64> = c.iter().map(|(g, _, _)| *g as f64 * 1000.0).collect();
                    let bounds = c
                        .iter()
                        .map(|(g, s, _)| {
                            let g = *g as f64 * 1000.0;
                            match s {
                                0 => g,
                                1 => g + 1.0,
                                2 => g + 2500.0,
                                3 => g * 3.0 + 7000.0,
                                _ => f64::INFINITY,
                            }
                        })
                        .collect();
                    let feasible = c.iter().map(|(_, _, f)| *f).collect();
                    (gains, bounds, feasible, th as f64 * 1000.0, max_checks)
                })
        })
    }

    proptest! {
        #[test]
        fn lazy_selection_is_the_eager_one(
            (gains, bounds, feasible, g_th, max_checks) in case()
        ) {
            let (lazy, eager, calls) = both(&gains, &bounds, &feasible, g_th, max_checks);
            same(&lazy, &eager);
            // Each candidate is evaluated at most once, each batch ascending.
            let mut seen = vec![false; gains.len()];
            for call in &calls {
                prop_assert!(call.windows(2).all(|w| w[0] < w[1]));
                for &i in call {
                    prop_assert!(!seen[i]);
                    seen[i] = true;
                }
            }
        }

        #[test]
        fn lazy_selection_is_the_eager_one_with_skipped_candidates(
            (gains, bounds, feasible, g_th, max_checks) in case(),
            every in 1usize..5,
        ) {
            // Every `every`-th candidate is remembered as fruitless.
            let skipped = |i: usize| i.is_multiple_of(every);
            let (lazy, eager, _) =
                both_skipping(&gains, &bounds, &feasible, g_th, max_checks, &skipped);
            same(&lazy, &eager);
            prop_assert!(lazy.checks.iter().all(|&(i, _)| !skipped(i)));
        }

        #[test]
        fn proportional_bounds_with_many_refusals(
            c in prop::collection::vec((0u32..10_000, 10u32..160, 0u32..10), 1..400),
            th in 0u32..40,
            max_checks in 1usize..300,
        ) {
            // As RayCastGain's EXPLORATION bounds on Scenario 1: each bound
            // 1x to 16x its gain, and most of the best candidates refused
            // (there the 185th in gain order was the first feasible one).
            let gains: Vec<f64> = c.iter().map(|(g, _, _)| *g as f64 * 100.0).collect();
            let bounds: Vec<f64> =
                c.iter().map(|(g, f, _)| *g as f64 * 100.0 * *f as f64 / 10.0).collect();
            let feasible: Vec<bool> = c.iter().map(|(_, _, r)| *r == 0).collect();
            let (lazy, eager, _) = both(&gains, &bounds, &feasible, th as f64 * 1000.0, max_checks);
            same(&lazy, &eager);
        }

        #[test]
        fn exact_bounds_evaluate_few_candidates(
            gains in prop::collection::vec(0u32..1000, 1..200),
        ) {
            // Bounds equal to the gains, everything feasible: the first
            // batch decides (lazy order is the exact order).
            let gains: Vec<f64> = gains.iter().map(|g| *g as f64 * 100.0).collect();
            let feasible = vec![true; gains.len()];
            let (lazy, eager, calls) = both(&gains, &gains, &feasible, 5500.0, usize::MAX);
            same(&lazy, &eager);
            prop_assert_eq!(calls.len(), 1);
            prop_assert!(lazy.evaluated <= FIRST_BATCH);
        }
    }

    #[test]
    fn without_bounds_every_gain_is_evaluated_in_one_call_in_index_order() {
        let gains = [3000.0, 9000.0, 6000.0, 9000.0];
        let bounds = [f64::INFINITY; 4];
        let (lazy, eager, calls) = both(&gains, &bounds, &[false, false, true, true], 5500.0, 10);
        same(&lazy, &eager);
        assert_eq!(calls, vec![vec![0, 1, 2, 3]]);
        assert_eq!(lazy.checks, vec![(1, 9000.0), (3, 9000.0)]);
        assert_eq!(lazy.chosen, Some((3, 9000.0, ())));
    }

    #[test]
    fn a_bound_below_g_th_is_never_evaluated() {
        // Candidate 0 is chosen (gain 9000); candidate 1's bound is below
        // g_th; 2 is in the first batch (its bound 8000 might have beaten 0).
        let gains = [9000.0, 1000.0, 7000.0];
        let bounds = [9500.0, 5000.0, 8000.0];
        let (lazy, eager, calls) = both(&gains, &bounds, &[true; 3], 5500.0, 10);
        same(&lazy, &eager);
        assert_eq!(calls, vec![vec![0, 2]]);
        assert_eq!(lazy.evaluated, 2);
        assert!(!lazy.exact[1]);
        assert_eq!(lazy.gains, vec![9000.0, 5000.0, 7000.0]);
    }

    #[test]
    fn a_batch_stops_at_the_bounds_that_cannot_matter() {
        // 2 * FIRST_BATCH candidates with bounds 20_000 - 100 i: the first
        // batch holds the top FIRST_BATCH bounds, whose best gain (19 000,
        // feasible) is above every bound left.
        let n = 2 * FIRST_BATCH;
        let bounds: Vec<f64> = (0..n).map(|i| 20_000.0 - 100.0 * i as f64).collect();
        let gains: Vec<f64> = (0..n)
            .map(|i| if i == 3 { 19_000.0 } else { 6000.0 })
            .collect();
        let (lazy, eager, calls) = both(&gains, &bounds, &vec![true; n], 5500.0, 10);
        same(&lazy, &eager);
        assert_eq!(calls, vec![(0..FIRST_BATCH).collect::<Vec<_>>()]);
        assert_eq!(lazy.chosen, Some((3, 19_000.0, ())));
    }

    #[test]
    fn low_gain_still_reports_the_exact_best_gain() {
        // FIRST_BATCH candidates with bound 5000 (one of gain 4000), then
        // FIRST_BATCH with bound 2500: all below g_th, the best gain is
        // known after the first batch.
        let n = 2 * FIRST_BATCH;
        let bounds: Vec<f64> = (0..n)
            .map(|i| if i < FIRST_BATCH { 5000.0 } else { 2500.0 })
            .collect();
        let gains: Vec<f64> = (0..n)
            .map(|i| if i == 5 { 4000.0 } else { 100.0 })
            .collect();
        let (lazy, eager, calls) = both(&gains, &bounds, &vec![true; n], 5500.0, 10);
        same(&lazy, &eager);
        assert!(lazy.low_gain && lazy.checks.is_empty());
        assert_eq!(lazy.best_gain, Some(4000.0));
        assert_eq!(calls.len(), 1);
        assert_eq!(lazy.evaluated, FIRST_BATCH);
    }

    #[test]
    fn no_candidates_is_low_gain_without_a_best_gain() {
        let (lazy, eager, calls) = both(&[], &[], &[], 5500.0, 10);
        same(&lazy, &eager);
        assert!(lazy.low_gain && calls.is_empty() && lazy.best_gain.is_none());
    }

    #[test]
    fn bad_bounds_and_gains_are_typed_errors() {
        let run = |bounds: &[f64], gains: &[f64]| {
            select::<(), TestError>(
                bounds,
                5500.0,
                10,
                |idx, out| {
                    out.extend(idx.iter().map(|&i| gains[i]));
                    Ok(())
                },
                |_, _| false,
                |_, _| Ok(Some(())),
            )
            .map(|_| ())
            .unwrap_err()
        };
        assert!(matches!(
            run(&[1.0, f64::NAN], &[1.0, 1.0]),
            TestError::Select(SelectError::InvalidBound { index: 1, bound }) if bound.is_nan()
        ));
        assert_eq!(
            run(&[-1.0], &[0.0]),
            TestError::Select(SelectError::InvalidBound {
                index: 0,
                bound: -1.0
            })
        );
        assert_eq!(
            run(&[6000.0, 9000.0], &[7000.0, 1.0]),
            TestError::Select(SelectError::Inadmissible {
                index: 0,
                gain: 7000.0,
                bound: 6000.0
            })
        );
        assert_eq!(
            run(&[9000.0], &[f64::INFINITY]),
            TestError::Select(SelectError::InvalidGain {
                index: 0,
                gain: f64::INFINITY
            })
        );
    }

    #[test]
    fn a_wrong_gain_count_is_a_typed_error() {
        let e = select::<(), TestError>(
            &[f64::INFINITY; 3],
            5500.0,
            10,
            |_, out| {
                out.push(1.0);
                Ok(())
            },
            |_, _| false,
            |_, _| Ok(Some(())),
        )
        .unwrap_err();
        assert_eq!(
            e,
            TestError::Select(SelectError::GainCount {
                expected: 3,
                got: 1
            })
        );
    }
}
