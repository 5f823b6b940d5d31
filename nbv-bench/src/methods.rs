//! The benchmark's methods as gain evaluators a user could write.
//!
//! `proposed` and `standard` are the paper's (Section IV-B): the gain of
//! eq. (10)-(11) over the whole-body or the head-only primitive sets.
//! `random` and `oracle` keep the proposed method's candidates (the same
//! `ViewGenerator`) and change only the ranking, through the
//! [`GainEvaluator`] trait:
//!
//! - [`RandomGain`]: a uniformly random order of the candidates, seeded;
//!   the planner executes the first feasible one, so the choice is a
//!   uniformly random feasible candidate of the current behaviour.
//! - [`OracleGain`]: the candidates ranked by the true surface coverage each
//!   view would add ([`nbv_sim::PoiTruth`], seen through the true geometry
//!   over the observation's head sweep), the paper's gain breaking ties: an
//!   upper-bound-style baseline of what a gain can choose from these
//!   candidates (greedy, one view ahead).
//!
//! Both choose from the same pool as the paper's method: the generated and
//! filtered candidates whose paper gain reaches `g_th` (the ones Algorithm 1
//! would accept). [`RandomGain`] rewrites those gains into `[g_th, 2 g_th)`
//! in its order; the others keep their paper gain, below `g_th`. So the
//! behaviour switch and the termination stay Algorithm 1's, decided by the
//! paper's gain, and the planner's reachability checks stop at the same
//! candidates. [`OracleGain`] keeps that pool too, with one use of the
//! truth: in TARGET a view that would add no POI surface is not acceptable
//! (when none would, the planner switches to EXPLORATION at once); in
//! EXPLORATION, where usually no view sees the POI, it ranks by the paper's
//! exploration gain, as the proposed method does.
//!
//! [`Measured`] wraps any evaluator and records the ground-truth metrics of
//! the map each time an iteration first evaluates (the map after the
//! previous observation).

use nalgebra::Point3;
use nbv_core::{Behavior, CameraIntrinsics, Candidate, GainEvaluator, PlanningContext, VolumeMap};
use nbv_sim::{PoiTruth, World};
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

/// One draw of SplitMix64: a pure function of its input.
fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Rewrites the gains (the paper's) that reach `g_th` into `[g_th, 2 g_th)`
/// in the order of `score` (higher first); gains below `g_th` stay as they
/// are, so the planner still stops its checks at them.
fn lift(gains: &mut [f64], score: &[f64], threshold: f64) {
    let top = gains
        .iter()
        .zip(score)
        .filter(|(g, _)| **g >= threshold)
        .map(|(_, s)| *s)
        .fold(0.0, f64::max);
    for (g, s) in gains.iter_mut().zip(score) {
        if *g >= threshold {
            *g = threshold * (1.0 + 0.999 * if top > 0.0 { s / top } else { 0.0 });
        }
    }
}

/// A uniformly random, seeded order of the candidates (see the module docs).
pub struct RandomGain<E> {
    inner: E,
    threshold: f64,
    seed: u64,
    calls: AtomicU64,
}

impl<E> RandomGain<E> {
    /// Random ranking over `inner`'s candidates; `threshold` is the
    /// planner's `g_th`; `seed` fixes every draw.
    pub fn new(inner: E, threshold: f64, seed: u64) -> Self {
        Self {
            inner,
            threshold,
            seed,
            calls: AtomicU64::new(0),
        }
    }
}

impl<M: VolumeMap + ?Sized, E: GainEvaluator<M>> GainEvaluator<M> for RandomGain<E> {
    fn evaluate(
        &self,
        ctx: &PlanningContext<'_, M>,
        behavior: Behavior,
        views: &[Candidate],
        gains: &mut Vec<f64>,
    ) {
        self.inner.evaluate(ctx, behavior, views, gains);
        // The planner calls in a fixed order, so the call count is a
        // deterministic stream position.
        let call = self.calls.fetch_add(1, Ordering::Relaxed);
        let base = splitmix(self.seed ^ splitmix(call));
        let score: Vec<f64> = (0..gains.len() as u64)
            .map(|i| (splitmix(base ^ splitmix(i)) >> 11) as f64 / (1u64 << 53) as f64)
            .collect();
        lift(gains, &score, self.threshold);
    }

    /// The inner evaluator's: whether a TARGET view could still be worth
    /// going to does not depend on how this method ranks the views.
    fn prospective_target(
        &self,
        ctx: &PlanningContext<'_, M>,
        views: &[Candidate],
        gains: &mut Vec<f64>,
    ) {
        self.inner.prospective_target(ctx, views, gains);
    }
}

/// Weight of one surface sample in the oracle's gain: larger than any gain
/// of eq. (11) (at most `W H r_max^2` full-resolution pixels times m^2:
/// 1.2e6 for the Xtion at `r_max` = 2 m, below 1e9 for any camera up to
/// 4096 x 4096 pixels and 7.5 m), so that the true coverage gain ranks
/// first and the paper's gain only breaks its ties.
pub const SAMPLE_WEIGHT: f64 = 1e9;

/// Ranks the candidates by the true coverage gain of their view (see the module docs).
///
/// A view's *true gain* `s` is the number of surface samples of the POI
/// ([`PoiTruth::samples`]) not yet covered by the map that the camera at
/// the view sees unoccluded by the true geometry (every object, observed
/// or not) within the sensor's range: estimated from at most
/// `max_samples` of them, taken evenly, and scaled back to all of them.
/// The oracle's gain of a candidate whose paper gain `p` reaches `g_th`
/// (Algorithm 1's acceptable pool) is
///
/// - `p + SAMPLE_WEIGHT * s` when `s > 0`: the true gain ranks, the paper's
///   gain breaks ties;
/// - in TARGET with `s = 0`: `g_th p / (p + g_th)`, below `g_th`. The view
///   adds nothing of the POI, so it is not acceptable; when no view of the
///   pool sees new POI surface, Algorithm 1 switches to EXPLORATION at once
///   (line 13) instead of executing views that cannot add coverage;
/// - in EXPLORATION with `s = 0`: `p`. Nothing of the POI is in view, and
///   the truth has no better measure of what an exploration view opens up
///   than the paper's exploration gain, so the oracle explores like the
///   proposed method and ends like Algorithm 1 (no view reaches `g_th`).
///
/// Candidates below `g_th` keep their paper gain. The gain depends on the
/// candidate and the map only (not on the other candidates of the batch),
/// so the planner's re-scoring of a chosen view after its observation, and
/// its memory of fruitless views, read it as they read the paper's gain: a
/// view whose observation covered what it saw loses its `s`.
pub struct OracleGain<E> {
    inner: E,
    threshold: f64,
    world: Arc<World>,
    truth: Arc<PoiTruth>,
    camera: CameraIntrinsics,
    max_samples: usize,
    pitch_offsets: Vec<f64>,
}

impl<E> OracleGain<E> {
    /// The oracle over `inner`'s candidates (`inner` is the paper's gain);
    /// `threshold` is the planner's `g_th`; a view's true gain is taken
    /// from at most `max_samples` not yet covered surface samples (at
    /// least 1) seen by `camera` (the sensor's field of view and range).
    pub fn new(
        inner: E,
        threshold: f64,
        world: Arc<World>,
        truth: Arc<PoiTruth>,
        camera: CameraIntrinsics,
        max_samples: usize,
    ) -> Self {
        Self {
            inner,
            threshold,
            world,
            truth,
            camera,
            max_samples: max_samples.max(1),
            pitch_offsets: vec![0.0],
        }
    }

    /// The observation's head sweep: frames at these head pitch offsets
    /// from the view, radians (default `[0]`, the view alone; the
    /// simulated NAO's is `[-0.3, -0.15, 0, 0.15, 0.3]`,
    /// `nbv_nao::HeadSweep`). A sample counts as seen when one frame sees
    /// it; the offsets turn the view about its own x axis (the head's pitch
    /// axis taken through the optical centre, a few centimetres off the
    /// real one). An empty list is the view alone.
    pub fn with_sweep(mut self, pitch_offsets: &[f64]) -> Self {
        self.pitch_offsets = if pitch_offsets.is_empty() {
            vec![0.0]
        } else {
            pitch_offsets.to_vec()
        };
        self
    }

    /// Whether the point `c` (camera frame) is in the image and within range.
    fn in_image(k: &CameraIntrinsics, c: &Point3<f64>) -> bool {
        if c.z < k.min_range || c.z > k.max_range {
            return false;
        }
        let u = k.fx * c.x / c.z + k.cx;
        let v = k.fy * c.y / c.z + k.cy;
        u >= 0.0 && v >= 0.0 && u < k.width as f64 && v < k.height as f64
    }

    /// Whether one of the `frames` (camera poses sharing one optical
    /// centre) sees the surface point `p`: in its image, within range, and
    /// the first hit of the true geometry within 1.5 voxels of `p`.
    fn sees(
        world: &World,
        k: &CameraIntrinsics,
        voxel: f64,
        frames: &[nalgebra::Isometry3<f64>],
        p: &Point3<f64>,
    ) -> bool {
        if !frames
            .iter()
            .any(|f| Self::in_image(k, &f.inverse_transform_point(p)))
        {
            return false;
        }
        let eye = Point3::from(frames[0].translation.vector);
        let d = p - eye;
        let dist = d.norm();
        let tol = 1.5 * voxel;
        match world.cast_ray(eye, d / dist, dist + tol, &[]) {
            Some(hit) => hit.toi >= dist - tol,
            None => true,
        }
    }

    /// The oracle's gain of a view from its paper gain `paper` and its true
    /// gain `seen` in `behavior` (the rule of [`OracleGain`]).
    pub fn gain_of(&self, paper: f64, seen: f64, behavior: Behavior) -> f64 {
        let threshold = self.threshold;
        if paper < threshold {
            paper
        } else if seen > 0.0 {
            paper + SAMPLE_WEIGHT * seen
        } else {
            match behavior {
                Behavior::Target => threshold * paper / (paper + threshold),
                Behavior::Exploration => paper,
            }
        }
    }

    /// The true gain of each view on `map`: the estimated number of not
    /// yet covered POI surface samples it sees.
    pub fn true_gains<M: VolumeMap + ?Sized>(&self, map: &M, views: &[Candidate]) -> Vec<f64> {
        let mask = self.truth.covered_mask(map);
        let open: Vec<Point3<f64>> = self
            .truth
            .samples
            .iter()
            .zip(&mask)
            .filter(|(_, &c)| !c)
            .map(|(s, _)| s.point)
            .collect();
        let stride = open.len().div_ceil(self.max_samples).max(1);
        let probe: Vec<Point3<f64>> = open.into_iter().step_by(stride).collect();
        let (world, cam, voxel) = (&*self.world, &self.camera, self.truth.voxel_size);
        let offsets = &self.pitch_offsets;
        views
            .par_iter()
            .map(|c| {
                let frames: Vec<nalgebra::Isometry3<f64>> = offsets
                    .iter()
                    .map(|&a| {
                        c.view
                            * nalgebra::UnitQuaternion::from_axis_angle(
                                &nalgebra::Vector3::x_axis(),
                                a,
                            )
                    })
                    .collect();
                let seen = probe
                    .iter()
                    .filter(|p| Self::sees(world, cam, voxel, &frames, p))
                    .count();
                (seen * stride) as f64
            })
            .collect()
    }
}

impl<M: VolumeMap + ?Sized, E: GainEvaluator<M>> GainEvaluator<M> for OracleGain<E> {
    fn evaluate(
        &self,
        ctx: &PlanningContext<'_, M>,
        behavior: Behavior,
        views: &[Candidate],
        gains: &mut Vec<f64>,
    ) {
        self.inner.evaluate(ctx, behavior, views, gains);
        let seen = self.true_gains(ctx.map, views);
        for (g, s) in gains.iter_mut().zip(seen) {
            *g = self.gain_of(*g, s, behavior);
        }
    }

    /// The inner (paper) evaluator's, as for the random method: the oracle
    /// ranks the views, it does not decide when exploring has a purpose.
    fn prospective_target(
        &self,
        ctx: &PlanningContext<'_, M>,
        views: &[Candidate],
        gains: &mut Vec<f64>,
    ) {
        self.inner.prospective_target(ctx, views, gains);
    }
}

/// Ground truth of the map at one point of a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TruthPoint {
    /// Fraction of the true POI surface covered.
    pub coverage: f64,
    /// The same over the objects only (the floor left out).
    pub objects_coverage: f64,
    /// Observable unknown POI voxels.
    pub observable_unknown: usize,
}

impl TruthPoint {
    /// Measures `map` against `truth`.
    pub fn measure<M: VolumeMap + ?Sized>(truth: &PoiTruth, map: &M) -> Self {
        let c = truth.coverage(map);
        Self {
            coverage: c.fraction,
            objects_coverage: c.objects_fraction,
            observable_unknown: truth.observable_unknown(map),
        }
    }
}

/// What [`Measured`] and the run's observer share: the iteration in
/// progress and the measurement taken at its first evaluation.
#[derive(Debug, Default)]
pub struct MeasureLog {
    /// Iteration in progress (set by the observer at `IterationStart`).
    pub iteration: Option<usize>,
    /// `(iteration, truth of the map when it first evaluated)`.
    pub points: Vec<(usize, TruthPoint)>,
}

/// Wraps an evaluator and measures the map at each iteration's first evaluation.
pub struct Measured<E> {
    inner: E,
    truth: Arc<PoiTruth>,
    log: Arc<Mutex<MeasureLog>>,
}

impl<E> Measured<E> {
    /// Wraps `inner`; measurements go to `log`.
    pub fn new(inner: E, truth: Arc<PoiTruth>, log: Arc<Mutex<MeasureLog>>) -> Self {
        Self { inner, truth, log }
    }
}

impl<M: VolumeMap + ?Sized, E: GainEvaluator<M>> GainEvaluator<M> for Measured<E> {
    fn evaluate(
        &self,
        ctx: &PlanningContext<'_, M>,
        behavior: Behavior,
        views: &[Candidate],
        gains: &mut Vec<f64>,
    ) {
        if let Ok(mut log) = self.log.lock() {
            if let Some(it) = log.iteration {
                if log.points.last().map(|p| p.0) != Some(it) {
                    let point = TruthPoint::measure(&self.truth, ctx.map);
                    log.points.push((it, point));
                }
            }
        }
        self.inner.evaluate(ctx, behavior, views, gains);
    }

    fn prospective_target(
        &self,
        ctx: &PlanningContext<'_, M>,
        views: &[Candidate],
        gains: &mut Vec<f64>,
    ) {
        self.inner.prospective_target(ctx, views, gains);
    }
}
