//! Footstep planner benchmarks (Section III-E): 4 m across a 4 x 3 m arena with
//! obstacles at 5 cm cells (target < 20 ms) and 10 m across a 20 x 20 m map
//! (target < 200 ms). Each query includes the per-query Dijkstra heuristic;
//! `plan` also includes the map preparation (distance transform).
use criterion::{criterion_group, criterion_main, Criterion};
use nbv::core::nalgebra::Point2;
use nbv::core::{FeetPose, Grid2D};
use nbv::kin::footstep::{FootstepMap, FootstepPlanner, FootstepReach, FootstepWorkspace};
use std::hint::black_box;

fn block(g: &mut Grid2D<bool>, x0: f64, y0: f64, x1: f64, y1: f64) {
    for j in 0..g.height {
        for i in 0..g.width {
            let c = g.cell_center(i, j);
            if c.x >= x0 && c.x <= x1 && c.y >= y0 && c.y <= y1 {
                g.data[j * g.width + i] = true;
            }
        }
    }
}

/// A 4 x 3 m arena at 5 cm cells with box obstacles (dilated like M2D^e).
fn arena() -> Grid2D<bool> {
    let mut g = Grid2D::filled(Point2::origin(), 0.05, 80, 60, false).expect("grid");
    for (x0, y0, x1, y1) in [
        (1.0, 0.0, 1.3, 1.6),
        (1.9, 1.2, 2.3, 1.7),
        (2.6, 1.9, 3.0, 3.0),
        (0.5, 2.0, 0.9, 2.4),
        (3.0, 0.5, 3.4, 0.9),
    ] {
        block(&mut g, x0, y0, x1, y1);
    }
    g.dilated(2)
}

/// A 20 x 20 m map at 5 cm cells with walls and boxes.
fn large() -> Grid2D<bool> {
    let mut g = Grid2D::filled(Point2::origin(), 0.05, 400, 400, false).expect("grid");
    for (x0, y0, x1, y1) in [
        (8.0, 5.0, 8.3, 14.0),
        (11.5, 0.0, 11.8, 9.0),
        (11.5, 11.0, 11.8, 20.0),
        (6.0, 9.0, 6.5, 9.5),
        (13.0, 12.0, 14.0, 13.0),
        (9.5, 15.0, 10.5, 16.0),
    ] {
        block(&mut g, x0, y0, x1, y1);
    }
    g.dilated(2)
}

fn bench(c: &mut Criterion) {
    let planner = FootstepPlanner::default();

    let a = arena();
    let (s, t) = (FeetPose::new(0.4, 0.4, 0.0), FeetPose::new(3.6, 2.8, 0.0));
    let plan = planner.plan(&a, s, t).expect("arena plan");
    eprintln!(
        "arena: {} steps, cost {:.3}, {} expanded, weight {}",
        plan.steps.len(),
        plan.cost,
        plan.expanded,
        plan.weight
    );
    c.bench_function("footsteps/arena_4x3m_4m_plan", |b| {
        b.iter(|| planner.plan(black_box(&a), s, t).expect("plan"))
    });
    let map = FootstepMap::new(&a, &planner.params).expect("map");
    let mut ws = FootstepWorkspace::default();
    c.bench_function("footsteps/arena_4x3m_4m_plan_on_prepared", |b| {
        b.iter(|| {
            planner
                .plan_on(black_box(&map), s, t, &mut ws)
                .expect("plan")
        })
    });

    let l = large();
    let (s, t) = (
        FeetPose::new(5.0, 10.0, 0.0),
        FeetPose::new(15.0, 10.0, 0.0),
    );
    let plan = planner.plan(&l, s, t).expect("large plan");
    eprintln!(
        "20x20: {} steps, cost {:.3}, {} expanded, weight {}",
        plan.steps.len(),
        plan.cost,
        plan.expanded,
        plan.weight
    );
    let mut g = c.benchmark_group("footsteps_large");
    g.sample_size(20);
    g.bench_function("map_20x20m_10m_plan", |b| {
        b.iter(|| planner.plan(black_box(&l), s, t).expect("plan"))
    });
    let map = FootstepMap::new(&l, &planner.params).expect("map");
    g.bench_function("map_20x20m_10m_plan_on_prepared", |b| {
        b.iter(|| {
            planner
                .plan_on(black_box(&map), s, t, &mut ws)
                .expect("plan")
        })
    });
    g.bench_function("map_20x20m_prepare", |b| {
        b.iter(|| FootstepMap::new(black_box(&l), &planner.params).expect("map"))
    });
    // The admissible bound of PlanWalkTo, built once per map (in `plan` above).
    g.bench_function("map_20x20m_reach_bound", |b| {
        b.iter(|| FootstepReach::new(black_box(&map), &planner.params).expect("bound"))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
