//! The oracle's true gain against analytic cases (a cube on a plane, seen
//! from in front, from behind a wall, above the image but inside the head
//! sweep) and its ranking rule.

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, UnitQuaternion, Vector3};
use nbv_bench::methods::{OracleGain, SAMPLE_WEIGHT};
use nbv_core::{Behavior, Candidate, FeetPose, Poi, PrimitiveId};
use nbv_sim::{PoiTruth, Scene, World};
use nbv_tsdf::{TsdfConfig, TsdfVolume};
use std::sync::Arc;

const E: f64 = 0.03;
const G_TH: f64 = 5500.0;

fn scene(wall: bool) -> Scene {
    let mut s = String::from(
        r#"
[volume]
min = [-1.5, -1.5, -0.3]
max = [1.5, 1.5, 1.2]
[floor]
kind = "plane"
[start]
x = 0.0
y = -1.0
[poi]
center = [0.0, 0.0, 0.15]
radius = 0.4
[[object]]
name = "cube"
kind = "box"
center = [0.0, 0.0, 0.15]
size = [0.3, 0.3, 0.3]
"#,
    );
    if wall {
        s.push_str(
            "[[object]]\nname = \"wall\"\nkind = \"box\"\ncenter = [0.0, -0.7, 0.6]\nsize = [1.2, 0.02, 1.2]\n",
        );
    }
    Scene::from_toml_str(&s).expect("scene")
}

/// Optical frame (z forward, x right, y down) at `eye` looking at `target`.
fn look_at(eye: Point3<f64>, target: Point3<f64>) -> Isometry3<f64> {
    let f = (target - eye).normalize();
    let r = f.cross(&Vector3::z()).normalize();
    let d = f.cross(&r);
    let rot = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[r, d, f]));
    Isometry3::from_parts(eye.into(), UnitQuaternion::from_rotation_matrix(&rot))
}

fn view(eye: Point3<f64>, target: Point3<f64>) -> Candidate {
    Candidate {
        view: look_at(eye, target),
        feet: FeetPose::new(eye.x, eye.y, 0.0),
        primitive: PrimitiveId(0),
        aim: target,
    }
}

fn oracle(scene: &Scene, sweep: &[f64]) -> (OracleGain<()>, usize) {
    let world = Arc::new(World::new(scene).expect("world"));
    let poi = Poi {
        center: Point3::new(0.0, 0.0, 0.15),
        radius: 0.4,
    };
    let truth = Arc::new(PoiTruth::new(&world, poi, E, scene.volume.min));
    let n = truth.samples.len();
    let cam = scene.sensor.intrinsics.scaled(80, 60);
    let o = OracleGain::new((), G_TH, world, truth, cam, 100_000).with_sweep(sweep);
    (o, n)
}

fn empty_map(scene: &Scene) -> TsdfVolume {
    TsdfVolume::new(TsdfConfig::with_bounds(scene.volume, E, 3.0)).expect("map")
}

#[test]
fn true_gain_sees_the_near_faces_not_through_a_wall() {
    let open = scene(false);
    let map = empty_map(&open);
    let (o, n) = oracle(&open, &[0.0]);
    let c = Point3::new(0.0, 0.0, 0.15);
    let front = view(Point3::new(0.0, -1.2, 0.8), c);
    let away = view(Point3::new(0.0, -1.2, 0.8), Point3::new(0.0, -2.0, 0.8));
    let g = o.true_gains(&map, &[front, away]);
    // From the south and above: the top and the south face (about two of
    // the five exposed faces, and the floor in view), never all samples.
    assert!(
        g[0] > 0.2 * n as f64 && g[0] < 0.8 * n as f64,
        "{g:?} of {n}"
    );
    assert_eq!(g[1], 0.0);
    // The same view with a wall between it and the cube sees nothing.
    let walled = scene(true);
    let (o, _) = oracle(&walled, &[0.0]);
    let g = o.true_gains(&empty_map(&walled), &[front]);
    assert_eq!(g[0], 0.0, "{g:?}");
}

#[test]
fn the_head_sweep_sees_what_the_view_alone_misses() {
    let open = scene(false);
    let map = empty_map(&open);
    // Aimed 0.6 rad above the cube centre: outside the view's half field of view
    // (0.40 rad vertically), inside the sweep's +-0.3 rad.
    let eye = Point3::new(0.0, -1.2, 0.6);
    let c = Point3::new(0.0, 0.0, 0.15);
    let d: Vector3<f64> = c - eye;
    let elev = d.z.atan2(d.x.hypot(d.y)) + 0.6;
    let target = eye + Vector3::new(0.0, elev.cos(), elev.sin());
    let up = view(eye, target);
    let (single, _) = oracle(&open, &[0.0]);
    let (swept, _) = oracle(&open, &[-0.3, -0.15, 0.0, 0.15, 0.3]);
    assert_eq!(single.true_gains(&map, &[up])[0], 0.0);
    assert!(swept.true_gains(&map, &[up])[0] > 0.0);
}

#[test]
fn the_rule_ranks_true_gain_first_then_the_paper_gain() {
    let (o, _) = oracle(&scene(false), &[0.0]);
    for b in [Behavior::Target, Behavior::Exploration] {
        // Below g_th: the paper's gain, whatever the truth.
        assert_eq!(o.gain_of(100.0, 50.0, b), 100.0);
        // One more true sample outranks any paper gain.
        assert!(o.gain_of(G_TH, 2.0, b) > o.gain_of(1e8, 1.0, b));
        // Equal true gains: the paper's gain decides.
        assert!(o.gain_of(2e4, 3.0, b) > o.gain_of(1e4, 3.0, b));
        assert!(o.gain_of(G_TH, 1.0, b) >= G_TH + SAMPLE_WEIGHT);
    }
    // Nothing of the POI in view: not acceptable in TARGET (below g_th), the
    // paper's order in EXPLORATION.
    let t = o.gain_of(1e5, 0.0, Behavior::Target);
    assert!(t < G_TH && t > 0.0);
    assert!(o.gain_of(2e5, 0.0, Behavior::Target) > t);
    assert_eq!(o.gain_of(1e5, 0.0, Behavior::Exploration), 1e5);
}

/// An evaluator whose prospective TARGET score (7) differs from its gains (1).
struct Marked;

impl nbv_core::GainEvaluator<TsdfVolume> for Marked {
    fn evaluate(
        &self,
        _ctx: &nbv_core::PlanningContext<'_, TsdfVolume>,
        _behavior: Behavior,
        views: &[Candidate],
        gains: &mut Vec<f64>,
    ) {
        gains.clear();
        gains.resize(views.len(), 1.0);
    }
    fn prospective_target(
        &self,
        _ctx: &nbv_core::PlanningContext<'_, TsdfVolume>,
        views: &[Candidate],
        gains: &mut Vec<f64>,
    ) {
        gains.clear();
        gains.resize(views.len(), 7.0);
    }
}

#[test]
fn every_method_forwards_the_prospective_target_score() {
    // The planner's check for TARGET views left scores with
    // `prospective_target`; a wrapper that left it to the provided method
    // would score the check with the plain TARGET gain (here 1, not 7).
    use nbv_bench::methods::{Measured, RandomGain};
    use nbv_bench::DynGain;
    use nbv_core::{GainEvaluator, GroundMapParams, PlanningContext, RobotRegions, VolumeMap};
    let s = scene(false);
    let map = empty_map(&s);
    let world = Arc::new(World::new(&s).expect("world"));
    let truth = Arc::new(PoiTruth::new(&world, s.poi, E, s.volume.min));
    let params = GroundMapParams::default();
    let none = RobotRegions::none();
    let ground = map.ground_maps(&params, &none).expect("ground");
    let collision = map.collision_grid(&params, &none).expect("collision");
    let ctx = PlanningContext {
        map: &map,
        poi: &s.poi,
        feet: FeetPose::new(0.0, -1.0, 0.0),
        ground: &ground,
        collision: &collision,
        ground_params: &params,
        regions: &none,
    };
    let views = [view(Point3::new(0.0, -1.0, 0.5), s.poi.center)];
    let cam = s.sensor.intrinsics.scaled(80, 60);
    let methods: Vec<(&str, Box<dyn DynGain>)> = vec![
        ("random", Box::new(RandomGain::new(Marked, G_TH, 1))),
        (
            "oracle",
            Box::new(OracleGain::new(
                Marked,
                G_TH,
                world.clone(),
                truth.clone(),
                cam,
                1000,
            )),
        ),
        (
            "measured",
            Box::new(Measured::new(Marked, truth.clone(), Default::default())),
        ),
    ];
    for (name, m) in &methods {
        let mut g = Vec::new();
        m.prospective_target(&ctx, &views, &mut g);
        assert_eq!(g, vec![7.0], "{name}");
    }
}
