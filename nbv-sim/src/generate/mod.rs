//! Seeded scene generator: arenas the planner was never tuned on (the
//! closed-loop tests and the benchmark's `generated` suite).
//!
//! The paper evaluates on two hand-built arenas (Section IV-B, Fig. 7). This
//! module draws scenes of the same family from a seed: a rectangular arena
//! with low walls and openings, a POI on an object placed in one of four
//! ways ([`PoiPlacement`]: behind a panel inside the arena, outside the
//! arena past an opening, on an open table, or sealed inside a pen taller
//! than the camera), plus clutter (panels, legged tables, low benches and
//! triangle-mesh screens). Every scene is valid for the robot: the start
//! pose is clear of every object by [`GeneratorParams::start_clearance`]
//! and the POI sphere lies inside the map volume. Nothing in it depends on
//! the planner: the same rules serve every method.
//!
//! [`generate`] returns a [`GeneratedScene`]: the [`Scene`] itself, usable
//! at once, and what is needed to write it in the TOML scene format
//! ([`GeneratedScene::to_toml`], [`GeneratedScene::write`]); reading the
//! written file back gives a scene equal to the generated one, field for
//! field. The same parameters and seed give the same scene on every machine
//! (one `StdRng` stream, drawn in a fixed order).
//!
//! One file per step, in the order the random stream is drawn: the
//! placement (here), the `arena` (extent, openings, walls), the `poi` and
//! its stand, the `start` pose, the placement's `occluders`, then the
//! `clutter`; `layout` holds the footprints they keep clear of, `meshes`
//! the mesh objects, `file` the TOML writer.

mod arena;
mod clutter;
mod error;
mod file;
mod layout;
mod meshes;
mod occluders;
mod params;
mod poi;
mod spec;
mod start;

pub use error::GenerateError;
pub use params::GeneratorParams;
pub use spec::{GeneratedScene, ObjectShape, ObjectSpec, PoiPlacement};

use crate::scene::{Floor, Footprint, Scene, SensorConfig};
use arena::Arena;
use layout::Layout;
use nalgebra::Point3;
use nbv_core::{Aabb, FeetPose, Poi};
use poi::PoiSite;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::path::Path;

/// Whole layouts tried before [`generate`] gives up with the last layout error.
const LAYOUT_TRIES: usize = 20;

/// Generates one scene from `params` and `seed`.
///
/// A layout whose objects cannot all be placed (an occluder that does not
/// fit between this start and this POI, ...) is drawn again from the same
/// random stream, up to 20 times; then the last [`GenerateError::Layout`]
/// is returned. Deterministic: the same parameters and seed give the same
/// scene.
pub fn generate(params: &GeneratorParams, seed: u64) -> Result<GeneratedScene, GenerateError> {
    params.validate()?;
    let mut rng = StdRng::seed_from_u64(seed);
    // The POI placement is drawn once, so that layouts that are harder to
    // fit do not shift the mix of placements.
    let placement = draw_placement(params, &mut rng);
    let mut last = None;
    for _ in 0..LAYOUT_TRIES {
        match generate_once(params, seed, placement, &mut rng) {
            Err(e @ GenerateError::Layout { .. }) => last = Some(e),
            other => return other,
        }
    }
    Err(last.unwrap_or(GenerateError::Layout {
        parameter: "attempts",
        what: "a layout".into(),
        attempts: 0,
    }))
}

/// Draws the POI placement with the weights `placement_weights`.
fn draw_placement(p: &GeneratorParams, rng: &mut StdRng) -> PoiPlacement {
    let total: f64 = p.placement_weights.iter().sum();
    let mut u = rng.random_range(0.0..total);
    let mut placement = PoiPlacement::Sealed;
    for (k, pl) in [
        PoiPlacement::BehindPanel,
        PoiPlacement::OutsideOpening,
        PoiPlacement::OpenTable,
        PoiPlacement::Sealed,
    ]
    .into_iter()
    .enumerate()
    {
        if u < p.placement_weights[k] {
            placement = pl;
            break;
        }
        u -= p.placement_weights[k];
    }
    placement
}

/// One layout drawn from `rng`: arena, POI, volume, start, the placement's
/// occluders, clutter; the scene assembled and checked.
fn generate_once(
    p: &GeneratorParams,
    seed: u64,
    placement: PoiPlacement,
    rng: &mut StdRng,
) -> Result<GeneratedScene, GenerateError> {
    let arena = Arena::draw(p, placement, rng)?;
    let mut lay = Layout::default();
    arena.push_walls(&mut lay);
    let poi = PoiSite::place(p, &arena, placement, seed, rng, &mut lay)?;
    let (vmin, vmax) = arena.volume(p, poi.center, poi.radius)?;
    let (start_xy, theta) = start::draw_start(p, &arena, &lay, poi.xy, rng)?;
    if placement == PoiPlacement::BehindPanel {
        occluders::push_occluder(p, &arena, &poi, start_xy, rng, &mut lay)?;
    }
    if placement == PoiPlacement::OutsideOpening && rng.random_bool(0.5) {
        occluders::push_opening_bench(p, &arena, poi.opening_mid, start_xy, rng, &mut lay);
    }
    clutter::push_clutter(p, &arena, start_xy, seed, rng, &mut lay)?;

    let name = format!("gen_{seed}");
    let sensor = SensorConfig {
        seed,
        ..SensorConfig::default()
    };
    let mut generated = GeneratedScene {
        scene: Scene {
            name: name.clone(),
            objects: Vec::new(),
            floor: Floor::Plane,
            volume: Aabb {
                min: Point3::from(vmin),
                max: Point3::from(vmax),
            },
            start: FeetPose::new(start_xy[0], start_xy[1], theta),
            footprint: Footprint::default(),
            poi: Poi {
                center: Point3::from(poi.center),
                radius: poi.radius,
            },
            sensor,
            source: format!("{name}.toml"),
        },
        seed,
        placement,
        objects: lay.objects,
        poi_objects: poi.objects,
    };
    generated.rebuild_objects(Path::new(""));
    generated.scene.validate()?;
    Ok(generated)
}
