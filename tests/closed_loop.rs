//! The closed loop on small analytic worlds written here (not the
//! repository's scenes), at the coarse set-up (2 cm voxels, 320 x 240
//! frames, 80 x 60 gain images):
//!
//! - a box in open space: every observed TARGET view reveals what its gain
//!   predicted (the gain the same rule gives right after the observation is
//!   a small part of the prediction);
//! - a POI sealed in a pen taller than the camera: no view is executed
//!   again after it revealed nothing, no contact, and the run ends by
//!   Algorithm 1's own termination (it used to repeat the same TARGET view
//!   until the iteration cap).

use nbv::core::{Behavior, IterationOutcome, RunReport};
use nbv::nao::{NaoModel, PrimitiveLibrary, WalkClearance};
use nbv::scenario::{load_robot, run_scenario, Method, ScenarioOptions};
use nbv::sim::{Scene, World};
use std::sync::{Arc, OnceLock};

fn robot() -> (Arc<NaoModel>, Arc<PrimitiveLibrary>) {
    static ROBOT: OnceLock<(Arc<NaoModel>, Arc<PrimitiveLibrary>)> = OnceLock::new();
    ROBOT
        .get_or_init(|| load_robot().expect("the NAO model and its primitives load"))
        .clone()
}

const HEADER: &str = r#"
[volume]
min = [-0.5, -0.5, -0.25]
max = [3.5, 3.5, 1.4]

[floor]
kind = "plane"

[start]
x = 1.5
y = 0.4
theta = 1.5707963267948966

[sensor]
seed = 3
"#;

/// A 30 cm cube on the floor 1.2 m ahead of the robot; the POI sphere
/// around it.
fn open_box() -> String {
    format!(
        r#"name = "open_box"
{HEADER}
[poi]
center = [1.5, 1.6, 0.15]
radius = 0.3

[[object]]
name = "cube"
kind = "box"
center = [1.5, 1.6, 0.15]
size = [0.3, 0.3, 0.3]
"#
    )
}

/// A 1 x 1 m pen of 2 cm boards, 0.9 m high (above the camera), closed on
/// every side, around a POI on the floor.
fn sealed_pen() -> String {
    let mut s = format!(
        r#"name = "sealed_pen"
{HEADER}
[poi]
center = [1.5, 1.9, 0.2]
radius = 0.25
"#
    );
    for (name, c, size) in [
        ("pen_south", [1.5, 1.39, 0.45], [1.04, 0.02, 0.9]),
        ("pen_north", [1.5, 2.41, 0.45], [1.04, 0.02, 0.9]),
        ("pen_west", [0.99, 1.9, 0.45], [0.02, 1.0, 0.9]),
        ("pen_east", [2.01, 1.9, 0.45], [0.02, 1.0, 0.9]),
    ] {
        s.push_str(&format!(
            "\n[[object]]\nname = \"{name}\"\nkind = \"box\"\ncenter = {c:?}\nsize = {size:?}\n"
        ));
    }
    s
}

fn run(toml: &str, method: Method, max_iterations: usize) -> RunReport {
    let scene = Scene::from_toml_str(toml).expect("the test scene parses");
    let world = Arc::new(World::new(&scene).expect("the test world builds"));
    let (model, library) = robot();
    let mut options = ScenarioOptions {
        method,
        seed: 5,
        voxel_size: 0.02,
        capture_scale: 0.5,
        gain_size: (80, 60),
        // The whole-body check of the walks on (the default).
        walk_clearance: Some(WalkClearance::default()),
        ..ScenarioOptions::default()
    };
    options.planner.max_iterations = max_iterations;
    run_scenario(&scene, world, model, library, &options, &mut ())
        .expect("the run completes")
        .report
}

fn ends_by_algorithm_1(r: &RunReport) -> bool {
    r.termination.is_algorithm_end()
}

/// Executed views that were executed before with an unchanged gain after
/// a fruitless observation or a failure (the repetition the planner's
/// memory forbids): (iteration, primitive).
fn fruitless_repeats(r: &RunReport, tolerance: f64) -> Vec<(usize, u32)> {
    let mut out = Vec::new();
    for (k, rec) in r.iterations.iter().enumerate() {
        let Some(c) = rec.chosen else { continue };
        for prev in &r.iterations[..k] {
            let Some(p) = prev.chosen else { continue };
            let same = p.candidate.primitive == c.candidate.primitive
                && (p.candidate.feet.x - c.candidate.feet.x)
                    .hypot(p.candidate.feet.y - c.candidate.feet.y)
                    <= 0.01
                && prev.behavior == rec.behavior;
            let fruitless = match (&prev.outcome, prev.gain_after_observation) {
                (IterationOutcome::ExecutionFailed { .. }, _) => true,
                (_, Some(after)) => after >= (1.0 - tolerance) * p.gain,
                _ => false,
            };
            let reference = match prev.gain_after_observation {
                Some(after) if fruitless && prev.outcome == IterationOutcome::Observed => after,
                _ => p.gain,
            };
            if same && fruitless && (c.gain - reference).abs() <= tolerance * reference {
                out.push((k, c.candidate.primitive.0));
            }
        }
    }
    out
}

#[test]
fn a_box_in_the_open_reveals_what_the_target_gain_predicts() {
    // Four iterations: the TARGET views come first (the open floor around
    // stays to be explored for many more).
    let r = run(&open_box(), Method::Proposed, 4);
    assert_eq!(r.contacts, 0, "{:?}", r.failures);
    let target: Vec<_> = r
        .iterations
        .iter()
        .filter(|it| it.behavior == Behavior::Target && it.outcome == IterationOutcome::Observed)
        .collect();
    assert!(!target.is_empty(), "no TARGET view was observed");
    for it in &target {
        let predicted = it.chosen.expect("an observed view was chosen").gain;
        let after = it
            .gain_after_observation
            .expect("an observed view is scored again");
        println!(
            "open box, iteration {}: predicted {predicted:.0}, after the observation {after:.0}",
            it.index
        );
        assert!(
            after <= 0.25 * predicted,
            "iteration {}: predicted {predicted:.0}, {after:.0} still unrevealed after the observation",
            it.index
        );
    }
    assert!(fruitless_repeats(&r, 0.05).is_empty());
}

#[test]
fn a_sealed_pen_ends_without_repeating_a_fruitless_view() {
    for method in [Method::Proposed, Method::Standard] {
        let r = run(&sealed_pen(), method, 30);
        let name = method.name();
        assert_eq!(r.contacts, 0, "{name}: {:?}", r.failures);
        assert!(ends_by_algorithm_1(&r), "{name}: {:?}", r.termination);
        assert!(
            fruitless_repeats(&r, 0.05).is_empty(),
            "{name}: repeated {:?}",
            fruitless_repeats(&r, 0.05)
        );
        // Nothing inside the pen can be seen: the POI's unknown voxels stay.
        let curve = r.unknown_curve();
        assert!(
            curve.last() >= Some(&(curve[0] * 9 / 10)),
            "{name}: the sealed POI was revealed? {curve:?}"
        );
    }
}
