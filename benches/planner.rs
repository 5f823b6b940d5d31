//! The planner's own overhead per Algorithm 1 iteration: sorting the gains,
//! the reachability loop, bookkeeping of the report and events, with fake
//! components that cost next to nothing (a batch copy, a gain copy, a
//! counter). A regression in `Planner::run` shows here, not in the maps.
//!
//! Each sample is one run of `ITERATIONS` iterations; divide by it for the
//! per-iteration cost. Cases: batch size N (candidates generated and
//! evaluated per iteration) and K (reachability checks until a feasible one).
use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkId, Criterion, Throughput};
use nbv_core::nalgebra::{Isometry3, Point2, Point3};
use nbv_core::{
    Aabb, Behavior, Candidate, DepthFrame, ExecError, ExecutionReport, FeetPose, Fusion,
    GainEvaluator, Grid2D, GroundMapParams, GroundMaps, IntegrationStats, MapError, MotionExecutor,
    PlanAttempt, PlanOutcome, Planner, PlannerConfig, PlanningContext, Poi, PrimitiveId, Ray,
    RayHit, RayStop, RobotRegions, StopRule, ViewGenerator, VolumeMap, VoxelGrid, VoxelState,
};
use std::hint::black_box;

/// Iterations per run.
const ITERATIONS: usize = 100;

struct Map;

impl VolumeMap for Map {
    fn voxel_size(&self) -> f64 {
        0.011
    }
    fn bounds(&self) -> Aabb {
        Aabb {
            min: Point3::new(-5.0, -5.0, 0.0),
            max: Point3::new(5.0, 5.0, 3.0),
        }
    }
    fn state(&self, _p: Point3<f64>) -> VoxelState {
        VoxelState::Unknown
    }
    fn cast(&self, _ray: &Ray, max_range: f64, _stop: &StopRule<'_>) -> RayHit {
        RayHit {
            distance: max_range,
            stop: RayStop::MaxRange,
        }
    }
    fn ground_maps(&self, p: &GroundMapParams, _: &RobotRegions) -> Result<GroundMaps, MapError> {
        // 1 x 1 grids: three tiny allocations, the least a map can return.
        let g = Grid2D::filled(Point2::origin(), p.cell, 1, 1, false)?;
        Ok(GroundMaps {
            m2d: g.clone(),
            mu: g.clone(),
            m2d_e: g,
            frontier: Vec::new(),
        })
    }
    fn collision_grid(&self, p: &GroundMapParams, _: &RobotRegions) -> Result<VoxelGrid, MapError> {
        Ok(VoxelGrid::new(Point3::origin(), p.cell, [1, 1, 1])?)
    }
    fn unknown_in_sphere(&self, _center: Point3<f64>, _radius: f64) -> usize {
        0
    }
}

impl Fusion for Map {
    fn integrate(&mut self, _frame: &DepthFrame) -> Result<IntegrationStats, MapError> {
        Ok(IntegrationStats::default())
    }
}

/// Copies a prebuilt batch.
struct Gen(Vec<Candidate>);

impl<M: VolumeMap> ViewGenerator<M> for Gen {
    fn generate(&self, _ctx: &PlanningContext<'_, M>, _b: Behavior, out: &mut Vec<Candidate>) {
        out.extend_from_slice(&self.0);
    }
}

/// Copies precomputed gains (all above g_th, pseudo-random order, some ties).
struct Eval(Vec<f64>);

impl<M: VolumeMap> GainEvaluator<M> for Eval {
    fn evaluate(
        &self,
        _ctx: &PlanningContext<'_, M>,
        _b: Behavior,
        views: &[Candidate],
        gains: &mut Vec<f64>,
    ) {
        gains.clear();
        if views.len() == self.0.len() {
            gains.extend_from_slice(&self.0);
        } else {
            // The planner re-scores the chosen view after its observation:
            // it revealed everything (0), so nothing is remembered as
            // fruitless and every iteration runs the same loop.
            gains.resize(views.len(), 0.0);
        }
    }
}

/// The K-th reachability check of each iteration is feasible.
struct Exec {
    k: usize,
    checks: usize,
}

impl<M: VolumeMap> MotionExecutor<M> for Exec {
    type Plan = ();
    fn initial_scan(&mut self, _sink: &mut dyn FnMut(DepthFrame)) -> Result<f64, ExecError> {
        Ok(0.0)
    }
    fn plan(
        &mut self,
        _ctx: &PlanningContext<'_, M>,
        _c: &Candidate,
    ) -> Result<PlanAttempt<()>, ExecError> {
        self.checks += 1;
        let outcome = if self.checks == self.k {
            self.checks = 0;
            PlanOutcome::Feasible(())
        } else {
            PlanOutcome::PrimitiveCollision
        };
        Ok(PlanAttempt {
            outcome,
            collision_s: 0.0,
            walk_plan_s: 0.0,
        })
    }
    fn execute(&mut self, _plan: &()) -> Result<ExecutionReport, ExecError> {
        Ok(ExecutionReport::default())
    }
    fn observe(&mut self, _sink: &mut dyn FnMut(DepthFrame)) -> Result<f64, ExecError> {
        Ok(0.0)
    }
    fn feet_pose(&self) -> Result<FeetPose, ExecError> {
        Ok(FeetPose::default())
    }
}

fn inputs(n: usize) -> (Vec<Candidate>, Vec<f64>) {
    let cands = (0..n)
        .map(|i| Candidate {
            view: Isometry3::translation(i as f64 * 1e-3, 0.0, 1.0),
            feet: FeetPose::new(i as f64 * 1e-3, 0.0, 0.0),
            primitive: PrimitiveId(i as u32),
            aim: Point3::new(0.0, 0.0, 0.5),
        })
        .collect();
    // A fixed LCG: the same gains every run; quantised so ties occur.
    let mut s: u64 = 0x2545_f491_4f6c_dd1d;
    let gains = (0..n)
        .map(|_| {
            s = s
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            6000.0 + ((s >> 40) % 4096) as f64
        })
        .collect();
    (cands, gains)
}

type BenchPlanner = Planner<Map, Gen, Eval, Exec>;

fn make(n: usize, k: usize) -> BenchPlanner {
    let (cands, gains) = inputs(n);
    let poi = Poi {
        center: Point3::new(0.0, 0.0, 0.5),
        radius: 0.5,
    };
    let cfg = PlannerConfig {
        max_iterations: ITERATIONS,
        ..PlannerConfig::default()
    };
    Planner::new(
        Map,
        Gen(cands),
        Eval(gains),
        Exec { k, checks: 0 },
        poi,
        cfg,
    )
    .expect("valid benchmark planner")
}

fn planner_overhead(c: &mut Criterion) {
    let mut g = c.benchmark_group("planner_run_100_iterations");
    g.throughput(Throughput::Elements(ITERATIONS as u64));
    for (n, k) in [(10, 1), (1000, 1), (1000, 100), (10_000, 1)] {
        g.bench_with_input(
            BenchmarkId::new(format!("n{n}"), format!("k{k}")),
            &(n, k),
            |b, &(n, k)| {
                b.iter_batched(
                    || make(n, k),
                    |mut p| {
                        let report = p.run(&mut ()).expect("benchmark run");
                        assert_eq!(report.iterations.len(), ITERATIONS);
                        black_box(report)
                    },
                    BatchSize::LargeInput,
                )
            },
        );
    }
    g.finish();
}

criterion_group!(benches, planner_overhead);
criterion_main!(benches);
