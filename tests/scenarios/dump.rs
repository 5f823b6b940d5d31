//! The debugging dump of Scenario 1's first TARGET candidates (the ignored
//! test `dump_scenario1_first_target_candidates`, run by hand): the best
//! candidates by gain, with and without a lean, what each ray of the two
//! best views stops on, and the checks and choices of the run. Environment
//! variables add parts: `DUMP_FEASIBLE` (the best reachable candidates),
//! `DUMP_PRIMS` (primitives by best gain), `DUMP_MAP` (a gain map of
//! look-at views), `DUMP_FULL=1` (full resolution), `DUMP_ITERS` (the whole
//! run, not one iteration).

use super::{options, robot};
use nbv::core::{
    Behavior, Candidate, GainEvaluator, PlanningContext, Ray, RayStop, StopRule, VolumeMap,
};
use nbv::scenario::{load_scene, Method};
use nbv::tsdf::TsdfVolume;
use nbv::views::RayCastGain;
use std::collections::{BTreeMap, HashMap};
use std::path::Path;
use std::sync::{Arc, Mutex};

/// Camera shift of each primitive from the standing posture: forward,
/// lateral, up, metres.
type Shifts = HashMap<u32, (f64, f64, f64)>;

/// The paper's gain, printing what it sees at the first TARGET evaluation.
struct Dump {
    inner: RayCastGain,
    shifts: Shifts,
    done: Mutex<bool>,
    batch: Mutex<Vec<Candidate>>,
    reach: nbv::nao::NaoReachability,
    target_calls: Mutex<usize>,
}

/// What a point of Scenario 1 lies on (by the scene's object boxes).
fn classify(p: &nalgebra::Point3<f64>) -> &'static str {
    if p.z < 0.03 {
        "floor"
    } else if (3.02..3.07).contains(&p.y) && (1.29..2.71).contains(&p.x) && p.z < 0.87 {
        "panel"
    } else if (2.99..3.03).contains(&p.y) && p.z < 0.42 {
        "north wall"
    } else if (2.72..2.99).contains(&p.y) && p.z < 0.22 {
        "low box inside"
    } else if (3.06..3.38).contains(&p.y) && p.z < 0.22 {
        "box outside"
    } else if (p.x - 2.0).abs() < 0.25 && (p.y - 3.9).abs() < 0.25 && p.z < 0.47 {
        "table/cone"
    } else {
        "other"
    }
}

/// The dump shared with the test after the run.
struct ArcGain(Arc<Dump>);

impl GainEvaluator<TsdfVolume> for ArcGain {
    fn evaluate(
        &self,
        ctx: &PlanningContext<'_, TsdfVolume>,
        behavior: Behavior,
        views: &[Candidate],
        gains: &mut Vec<f64>,
    ) {
        self.0.evaluate(ctx, behavior, views, gains)
    }
}

impl GainEvaluator<TsdfVolume> for Dump {
    fn evaluate(
        &self,
        ctx: &PlanningContext<'_, TsdfVolume>,
        behavior: Behavior,
        views: &[Candidate],
        gains: &mut Vec<f64>,
    ) {
        self.inner.evaluate(ctx, behavior, views, gains);
        if behavior == Behavior::Target {
            let mut calls = self.target_calls.lock().expect("dump lock");
            *calls += 1;
            if *calls <= 2 && std::env::var("DUMP_FEASIBLE").is_ok() {
                self.print_feasible(ctx, views, gains, *calls);
            }
        }
        let mut done = self.done.lock().expect("dump lock");
        if behavior != Behavior::Target || *done {
            return;
        }
        *done = true;
        *self.batch.lock().expect("dump lock") = views.to_vec();
        self.print_first_batch(ctx, views, gains);
    }
}

impl Dump {
    /// The three best reachable candidates with a lean (|lateral| >= 5 cm)
    /// and the three best without, among the 600 best by gain.
    fn print_feasible(
        &self,
        ctx: &PlanningContext<'_, TsdfVolume>,
        views: &[Candidate],
        gains: &[f64],
        calls: usize,
    ) {
        let mut idx: Vec<usize> = (0..views.len()).collect();
        idx.sort_by(|&a, &b| gains[b].total_cmp(&gains[a]));
        let (mut lean, mut small) = (0, 0);
        for &i in idx.iter().take(600) {
            let c = &views[i];
            let l = self.shifts[&c.primitive.0].1;
            let is_lean = l.abs() >= 0.05;
            if (is_lean && lean >= 3) || (!is_lean && small >= 3) {
                continue;
            }
            let a = self.reach.plan(ctx, c).expect("reachability check");
            if matches!(a.outcome, nbv::core::PlanOutcome::Feasible(_)) {
                if is_lean {
                    lean += 1;
                } else {
                    small += 1;
                }
                println!(
                    "target call {} feasible prim {:4} lat {l:+.3} feet ({:.3}, {:.3}, {:+.3}) gain {:.0}",
                    calls, c.primitive.0, c.feet.x, c.feet.y, c.feet.theta, gains[i]
                );
            }
            if lean >= 3 && small >= 3 {
                break;
            }
        }
    }

    /// One line about candidate `i`: primitive, camera shift, feet, camera, gain.
    fn row(&self, views: &[Candidate], gains: &[f64], i: usize) -> String {
        let c = &views[i];
        let (fwd, lat, dz) = self.shifts[&c.primitive.0];
        let o = c.view.translation.vector;
        format!(
            "prim {:4} fwd {:+.3} lat {:+.3} dz {:+.3} feet ({:.3}, {:.3}, {:+.3}) cam ({:.3}, {:.3}, {:.3}) gain {:.0}",
            c.primitive.0, fwd, lat, dz, c.feet.x, c.feet.y, c.feet.theta, o.x, o.y, o.z, gains[i]
        )
    }

    /// The first TARGET batch: the 25 best candidates, the 25 best with a
    /// lean, the optional parts, and the rays of the best of each.
    fn print_first_batch(
        &self,
        ctx: &PlanningContext<'_, TsdfVolume>,
        views: &[Candidate],
        gains: &[f64],
    ) {
        let poi = ctx.poi;
        println!(
            "feet now ({:.3}, {:.3}, {:.3}); {} candidates; unknown in sphere {}",
            ctx.feet.x,
            ctx.feet.y,
            ctx.feet.theta,
            views.len(),
            ctx.map.unknown_in_sphere(poi.center, poi.radius)
        );
        let mut idx: Vec<usize> = (0..views.len()).collect();
        idx.sort_by(|&a, &b| gains[b].total_cmp(&gains[a]));
        println!("-- top 25 overall");
        for &i in idx.iter().take(25) {
            println!("{}", self.row(views, gains, i));
        }
        println!("-- top 25 with |lat| >= 0.05");
        let lean: Vec<usize> = idx
            .iter()
            .copied()
            .filter(|&i| self.shifts[&views[i].primitive.0].1.abs() >= 0.05)
            .collect();
        for &i in lean.iter().take(25) {
            println!("{}", self.row(views, gains, i));
        }
        if std::env::var("DUMP_PRIMS").is_ok() {
            self.print_primitives(ctx, views, gains);
        }
        if std::env::var("DUMP_MAP").is_ok() {
            self.print_gain_map(ctx);
        }
        // Per-ray breakdown of the two competitors.
        for (name, i) in [("best overall", idx[0]), ("best lean", lean[0])] {
            self.print_rays(ctx, name, views, gains, i);
        }
    }

    /// The 60 primitives with the best gain: distance from the POI's axis,
    /// camera height, best gain and candidate count.
    fn print_primitives(
        &self,
        ctx: &PlanningContext<'_, TsdfVolume>,
        views: &[Candidate],
        gains: &[f64],
    ) {
        let poi = ctx.poi;
        let mut seen = BTreeMap::new();
        for (i, c) in views.iter().enumerate() {
            let o = c.view.translation.vector;
            let r = ((o.x - poi.center.x).powi(2) + (o.y - poi.center.y).powi(2)).sqrt();
            let e = seen
                .entry(c.primitive.0)
                .or_insert((r, o.z, 0.0f64, 0usize));
            e.2 = e.2.max(gains[i]);
            e.3 += 1;
        }
        let mut rows: Vec<_> = seen.into_iter().collect();
        rows.sort_by(|a, b| b.1 .2.total_cmp(&a.1 .2));
        println!("-- primitives by best gain: id lat R z best n");
        for (id, (r, z, g, n)) in rows.iter().take(60) {
            let (f, l, _) = self.shifts[id];
            println!("   {id:4} fwd {f:+.3} lat {l:+.3} R {r:.3} z {z:.3} best {g:.0} n {n}");
        }
    }

    /// Gain of a level look-at view from camera positions on a grid.
    fn print_gain_map(&self, ctx: &PlanningContext<'_, TsdfVolume>) {
        let poi = ctx.poi;
        println!("-- gain map (k) of look-at views at z 0.55, rows y, cols x 0..4 step 0.1");
        let mut y = 3.0;
        while y > 1.4 {
            let mut line = format!("y {y:.2}:");
            for xi in 0..=40 {
                let x = xi as f64 * 0.1;
                let eye = nalgebra::Point3::new(x, y, 0.55);
                let d = poi.center - eye;
                let g = if d.norm() < 2.0 && d.norm() > 0.5 {
                    let z = d.normalize();
                    let xa = z.cross(&nalgebra::Vector3::z()).normalize();
                    let ya = z.cross(&xa);
                    let rot = nalgebra::UnitQuaternion::from_rotation_matrix(
                        &nalgebra::Rotation3::from_basis_unchecked(&[xa, ya, z]),
                    );
                    let v = nalgebra::Isometry3::from_parts(eye.coords.into(), rot);
                    self.inner.view_gain(ctx.map, poi, Behavior::Target, &v)
                } else {
                    -1.0
                };
                if g < 0.0 {
                    line.push_str("    .");
                } else {
                    line.push_str(&format!("{:5.0}", g / 1000.0));
                }
            }
            println!("{line}");
            y -= 0.05;
        }
    }

    /// What each ray of candidate `i` that crosses the POI sphere stops on,
    /// counted by kind, with the gain of each kind.
    fn print_rays(
        &self,
        ctx: &PlanningContext<'_, TsdfVolume>,
        name: &str,
        views: &[Candidate],
        gains: &[f64],
        i: usize,
    ) {
        let poi = ctx.poi;
        let spheres = [*poi];
        let stop = StopRule::OccupiedOrUnknownInside(&spheres);
        let cfg = self.inner.config();
        let k = cfg.virtual_intrinsics();
        let c = &views[i];
        let mut buckets: BTreeMap<String, (usize, f64)> = Default::default();
        let origin = nalgebra::Point3::from(c.view.translation.vector);
        for v in 0..k.height {
            for u in 0..k.width {
                let dir = c.view.rotation * k.pixel_ray(u, v).normalize();
                let ray = Ray { origin, dir };
                // Does the ray cross the sphere at all?
                let oc = origin - poi.center;
                let b = dir.dot(&oc);
                let disc = b * b - (oc.norm_squared() - poi.radius * poi.radius);
                if disc <= 0.0 || -b + disc.sqrt() <= 0.0 {
                    continue;
                }
                let t_in = (-b - disc.sqrt()).max(0.0);
                let hit = ctx.map.cast(&ray, cfg.max_range, &stop);
                let p = origin + dir * hit.distance;
                let key = ray_key(hit.stop, &p, hit.distance, t_in, cfg.max_range);
                let e = buckets.entry(key).or_default();
                e.0 += 1;
                if hit.stop == RayStop::Unknown {
                    e.1 += hit.distance * hit.distance * cfg.pixel_weight();
                }
            }
        }
        println!("-- {name}: {}", self.row(views, gains, i));
        for (key, (n, g)) in buckets {
            println!("   {n:5} rays  {key}  gain {g:.0}");
        }
    }
}

/// The kind of a ray's stop at `p`, `distance` along it (the sphere entered
/// at `t_in`), for the per-ray breakdown.
fn ray_key(
    stop: RayStop,
    p: &nalgebra::Point3<f64>,
    distance: f64,
    t_in: f64,
    max_range: f64,
) -> String {
    match stop {
        RayStop::Unknown => "unknown".to_string(),
        RayStop::Occupied => {
            let cl = classify(p);
            let at = if distance < t_in {
                "before sphere"
            } else {
                "in sphere"
            };
            if cl == "other" {
                format!(
                    "occupied other at ({:.1}, {:.1}, {:.1}) {}",
                    p.x, p.y, p.z, at
                )
            } else {
                format!("occupied {} {}", cl, at)
            }
        }
        RayStop::MaxRange => {
            if t_in >= max_range {
                "max range before sphere".to_string()
            } else {
                "max range (through known empty)".to_string()
            }
        }
        RayStop::LeftMap => "left map".to_string(),
    }
}

/// Runs Scenario 1 (one iteration unless `DUMP_ITERS`) with the dumping
/// gain and prints the first iteration's checks, every iteration and the
/// chosen views.
pub(crate) fn run() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/scenario1.toml");
    let (scene, world) = load_scene(&path).expect("scene loads");
    let (model, library) = robot();
    let standing = {
        let mut ws = nbv::kin::KinWorkspace::default();
        model
            .camera_pose(&model.standing(), &mut ws)
            .expect("FK of the standing posture")
    };
    let shifts: Shifts = library
        .full
        .iter()
        .map(|p| {
            let d = p.camera_in_feet.translation.vector - standing.translation.vector;
            (p.id.0, (d.x, d.y, d.z))
        })
        .collect();
    let mut opts = options(Method::Proposed);
    if let Ok(s) = std::env::var("DUMP_FULL") {
        if s == "1" {
            opts.voxel_size = 0.011;
            opts.capture_scale = 1.0;
            opts.gain_size = (160, 120);
        }
    }
    if std::env::var("DUMP_ITERS").is_err() {
        opts.planner.max_iterations = 1;
    }
    let shifts_copy: Shifts = shifts.clone();
    let gain = std::sync::Arc::new(Dump {
        inner: nbv::scenario::paper_gain(&scene, &opts).expect("gain"),
        shifts,
        done: Mutex::new(false),
        batch: Mutex::new(Vec::new()),
        reach: nbv::nao::NaoReachability::new(model.clone(), library.clone())
            .expect("reachability"),
        target_calls: Mutex::new(0),
    });
    let r = nbv::scenario::run_scenario_with(
        &scene,
        world,
        model,
        library,
        &opts,
        ArcGain(gain.clone()),
        &mut (),
    )
    .expect("the run completes");
    let batch = gain.batch.lock().expect("dump lock").clone();
    if let Some(first) = r.report.iterations.first() {
        for ch in first.checks.iter().take(40) {
            let c = &batch[ch.index];
            let (f, l, _) = shifts_copy[&c.primitive.0];
            println!(
                "check prim {:4} fwd {f:+.3} lat {l:+.3} feet ({:.3}, {:.3}, {:+.3}) gain {:.0}: {:?}",
                c.primitive.0, c.feet.x, c.feet.y, c.feet.theta, ch.gain, ch.outcome
            );
        }
    }
    for it in &r.report.iterations {
        println!(
            "iter {} {:?} best {:?} filtered {} checks {} outcome {:?} unknown {} chosen {:?}",
            it.index,
            it.behavior,
            it.best_gain.map(|g| g.round()),
            it.filtered,
            it.checks.len(),
            it.outcome,
            it.unknown_poi_voxels,
            it.chosen
                .map(|c| (c.candidate.primitive.0, c.candidate.feet, c.gain.round()))
        );
    }
    println!("termination {:?}", r.report.termination);
    for it in r.report.nbvs() {
        println!(
            "chosen: {:?}",
            it.chosen
                .map(|c| (c.candidate.primitive, c.candidate.feet, c.gain))
        );
    }
}
