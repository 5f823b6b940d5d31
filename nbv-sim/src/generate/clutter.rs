//! Clutter, drawn in a fixed order after the POI and the start: panels,
//! low benches, empty legged tables and triangle-mesh screens, each placed
//! by rejection sampling inside the arena, `clutter_gap` from every other
//! object and `start_clearance` from the start.

use super::arena::Arena;
use super::layout::{draw, draw_count, mm, push_table, Layout, Rect};
use super::meshes::screen_mesh;
use super::{GenerateError, GeneratorParams, ObjectShape, ObjectSpec};
use rand::rngs::StdRng;
use rand::Rng;
use std::f64::consts::FRAC_PI_2;

/// The family of a clutter object, in drawing order.
#[derive(Clone, Copy)]
enum Kind {
    Panel,
    Bench,
    Table,
    Screen,
}

/// One clutter object before it is placed: name, footprint and height, metres.
struct Item {
    kind: Kind,
    name: String,
    /// Footprint along the object's x.
    sx: f64,
    /// Footprint along the object's y.
    sy: f64,
    /// Height (0 for a screen, whose heights are drawn when placed).
    height: f64,
}

impl Item {
    /// Draws the `i`-th object's size, of family `kind`.
    fn draw(kind: Kind, i: usize, p: &GeneratorParams, rng: &mut StdRng) -> Self {
        let (name, sx, sy) = match kind {
            Kind::Panel => (format!("panel_{i}"), mm(draw(rng, p.panel_width)), 0.02),
            Kind::Bench => (
                format!("bench_{i}"),
                mm(rng.random_range(0.6..=1.5)),
                mm(rng.random_range(0.25..=0.4)),
            ),
            Kind::Table => (
                format!("table_{i}"),
                mm(rng.random_range(0.4..=0.8)),
                mm(rng.random_range(0.4..=0.8)),
            ),
            Kind::Screen => (format!("screen_{i}"), mm(rng.random_range(0.6..=1.2)), 0.03),
        };
        let height = match kind {
            Kind::Panel => mm(draw(rng, p.panel_height)),
            Kind::Bench => mm(draw(rng, p.bench_height)),
            Kind::Table => mm(draw(rng, p.table_height)),
            Kind::Screen => 0.0,
        };
        Item {
            kind,
            name,
            sx,
            sy,
            height,
        }
    }

    /// Adds the object at `c`, rotated by `yaw`.
    fn push(
        &self,
        p: &GeneratorParams,
        seed: u64,
        c: [f64; 2],
        yaw: f64,
        rng: &mut StdRng,
        lay: &mut Layout,
    ) {
        let rect = Rect::rotated(c, self.sx, self.sy, yaw);
        let Item {
            name,
            sx,
            sy,
            height,
            ..
        } = self;
        let (sx, sy, height) = (*sx, *sy, *height);
        match self.kind {
            Kind::Panel | Kind::Bench => lay.boxed(
                name.clone(),
                [c[0], c[1], height / 2.0],
                [sx, sy, height],
                yaw,
            ),
            Kind::Table => push_table(lay, name, c, [sx, sy], height, yaw),
            Kind::Screen => {
                let z0 = mm(rng.random_range(p.screen_span[0]..=p.screen_span[0] + 0.05));
                let z1 =
                    mm(rng
                        .random_range((p.screen_span[1] - 0.05).max(z0 + 0.05)..=p.screen_span[1]));
                let (vertices, triangles) = screen_mesh(sx, z0, z1);
                lay.push(
                    ObjectSpec {
                        name: name.clone(),
                        shape: ObjectShape::Mesh {
                            file: format!("gen_{seed}_{name}.obj"),
                            vertices,
                            triangles,
                        },
                        center: [c[0], c[1], 0.0],
                        yaw,
                    },
                    rect,
                );
            }
        }
    }
}

/// Draws the clutter counts and places each object; the first `lo` of each
/// family must find room ([`GenerateError::Layout`] naming the family's
/// parameter), the rest are dropped where none is left.
pub(super) fn push_clutter(
    p: &GeneratorParams,
    arena: &Arena,
    start_xy: [f64; 2],
    seed: u64,
    rng: &mut StdRng,
    lay: &mut Layout,
) -> Result<(), GenerateError> {
    let (w, d) = (arena.w, arena.d);
    let n_panels = draw_count(rng, p.panels);
    let n_benches = draw_count(rng, p.benches);
    let n_tables = draw_count(rng, p.tables);
    let n_screens = draw_count(rng, p.screens);
    let kinds = std::iter::repeat_n(0, n_panels)
        .chain(std::iter::repeat_n(1, n_benches))
        .chain(std::iter::repeat_n(2, n_tables))
        .chain(std::iter::repeat_n(3, n_screens));
    let families = [Kind::Panel, Kind::Bench, Kind::Table, Kind::Screen];
    let params = ["panels", "benches", "tables", "screens"];
    let mut of_kind = [0usize; 4];
    for (i, kind) in kinds.enumerate() {
        let required = of_kind[kind] < [p.panels[0], p.benches[0], p.tables[0], p.screens[0]][kind];
        of_kind[kind] += 1;
        let item = Item::draw(families[kind], i, p, rng);
        let mut done = false;
        for _ in 0..p.attempts {
            let c = [mm(rng.random_range(0.0..=w)), mm(rng.random_range(0.0..=d))];
            let yaw = mm(rng.random_range(-FRAC_PI_2..FRAC_PI_2));
            let rect = Rect::rotated(c, item.sx, item.sy, yaw);
            if !rect.within(w, d)
                || !lay.clear_of(&rect, p.clutter_gap)
                || rect.distance_to(start_xy) < p.start_clearance
            {
                continue;
            }
            item.push(p, seed, c, yaw, rng, lay);
            done = true;
            break;
        }
        if !done && required {
            return Err(GenerateError::Layout {
                parameter: params[kind],
                what: format!("object '{}'", item.name),
                attempts: p.attempts,
            });
        }
    }
    Ok(())
}
