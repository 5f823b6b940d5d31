//! The EXPLORATION rule's cast on the Scenario 1 map.
//!
//! Scenario 1 is run at full resolution (the `scenario` example's
//! defaults, seed 1) up to its first EXPLORATION iteration; the map and the
//! filtered candidates of that iteration are kept (a gain evaluator that
//! records them and then evaluates as the paper's), and `RayCastGain`'s
//! EXPLORATION evaluation of every 10th candidate (160 x 120 rays each) is
//! timed on that map, and so are the admissible upper bounds of the same
//! views' gains (`GainEvaluator::bounds`, no ray cast). Setting it up runs
//! six planner iterations (minutes on 2 cores). Results: BENCHMARKS.md.
//!
//! With `NBV_BENCH_CACHE=DIR` set, the map and candidates are read from
//! `DIR/scenario1_exploration.{tsdf,json}` when both are there, and written
//! there after the run otherwise (for repeated and A/B runs; delete the
//! files after a change to the planner, the map or the scene).
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use nbv::core::{Behavior, Candidate, GainEvaluator, PlanningContext};
use nbv::scenario::{load_robot, load_scene, paper_gain, run_scenario_with, ScenarioOptions};
use nbv::tsdf::TsdfVolume;
use nbv::views::RayCastGain;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The paper's gain, keeping the map and candidates of the first
/// EXPLORATION evaluation.
struct Keep {
    gain: RayCastGain,
    kept: Mutex<Option<(TsdfVolume, Vec<Candidate>)>>,
}

impl GainEvaluator<TsdfVolume> for &Keep {
    fn evaluate(
        &self,
        ctx: &PlanningContext<'_, TsdfVolume>,
        behavior: Behavior,
        views: &[Candidate],
        gains: &mut Vec<f64>,
    ) {
        if behavior == Behavior::Exploration {
            let mut kept = self.kept.lock().expect("lock");
            if kept.is_none() {
                *kept = Some((ctx.map.clone(), views.to_vec()));
            }
        }
        self.gain.evaluate(ctx, behavior, views, gains);
    }
    fn prospective_target(
        &self,
        ctx: &PlanningContext<'_, TsdfVolume>,
        views: &[Candidate],
        gains: &mut Vec<f64>,
    ) {
        self.gain.prospective_target(ctx, views, gains);
    }
}

fn scenario_cast(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/scenario1.toml");
    let (scene, world) = load_scene(&path).expect("scene loads");
    let mut options = ScenarioOptions::default();
    options.planner.max_iterations = 6;
    let keep = Keep {
        gain: paper_gain(&scene, &options).expect("gain"),
        kept: Mutex::new(None),
    };
    let cache = std::env::var_os("NBV_BENCH_CACHE").map(PathBuf::from);
    let files = cache.as_ref().map(|d| {
        (
            d.join("scenario1_exploration.tsdf"),
            d.join("scenario1_exploration.json"),
        )
    });
    let cached = files.as_ref().and_then(|(m, c)| {
        let map = TsdfVolume::load(m).ok()?;
        let cands: Vec<Candidate> = serde_json::from_slice(&std::fs::read(c).ok()?).ok()?;
        Some((map, cands))
    });
    let (map, cands) = match cached {
        Some(kept) => kept,
        None => {
            let (model, library) = load_robot().expect("the NAO model and its primitives load");
            run_scenario_with(&scene, world, model, library, &options, &keep, &mut ())
                .expect("run");
            let (map, cands) = keep.kept.lock().expect("lock").take().expect(
                "Scenario 1 reaches EXPLORATION within six iterations (the sixth is its first)",
            );
            if let (Some(dir), Some((m, c))) = (&cache, &files) {
                std::fs::create_dir_all(dir).expect("cache folder");
                map.save(m).expect("map saved");
                std::fs::write(c, serde_json::to_vec(&cands).expect("candidates"))
                    .expect("candidates saved");
            }
            (map, cands)
        }
    };
    let sub: Vec<Candidate> = cands.iter().step_by(10).copied().collect();
    eprintln!(
        "Scenario 1, first EXPLORATION iteration: {} candidates, {} timed",
        cands.len(),
        sub.len()
    );
    let params = nbv::core::GroundMapParams::default();
    let ground = nbv::core::VolumeMap::ground_maps(&map, &params, &nbv::core::RobotRegions::none())
        .expect("ground maps");
    let collision =
        nbv::core::VolumeMap::collision_grid(&map, &params, &nbv::core::RobotRegions::none())
            .expect("collision grid");
    let poi = scene.poi;
    let ctx = PlanningContext {
        map: &map,
        poi: &poi,
        feet: nbv::core::FeetPose::default(),
        ground: &ground,
        collision: &collision,
        ground_params: &params,
        regions: &nbv::core::RobotRegions::none(),
    };
    let gain = &keep.gain;
    let (w, h) = (gain.config().width, gain.config().height);
    let mut gains = Vec::new();
    let mut group = c.benchmark_group("scenario1_map");
    group.sample_size(10);
    group.throughput(Throughput::Elements((sub.len() * w * h) as u64));
    group.bench_function(
        format!("exploration_rule_{}_views/{w}x{h}", sub.len()),
        |b| b.iter(|| gain.evaluate(&ctx, Behavior::Exploration, &sub, &mut gains)),
    );
    let mut bounds = Vec::new();
    group.bench_function(
        format!("exploration_bounds_{}_views/{w}x{h}", sub.len()),
        |b| b.iter(|| gain.bounds(&ctx, Behavior::Exploration, &sub, &mut bounds)),
    );
    group.finish();
}

criterion_group!(benches, scenario_cast);
criterion_main!(benches);
