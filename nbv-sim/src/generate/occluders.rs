//! The objects that make a placement what it is, placed once the start is
//! known: the panel hiding a POI behind it from the start, and the low bench
//! that may block an outside POI's opening.

use super::arena::Arena;
use super::layout::{draw, mm, Layout, Rect};
use super::poi::PoiSite;
use super::{GenerateError, GeneratorParams};
use rand::rngs::StdRng;
use rand::Rng;
use std::f64::consts::FRAC_PI_2;

/// The occluder of a POI behind a panel: across the line from the start,
/// 0.35 to 0.6 m from the POI's stand, inside the arena and clear of the start.
pub(super) fn push_occluder(
    p: &GeneratorParams,
    arena: &Arena,
    poi: &PoiSite,
    start_xy: [f64; 2],
    rng: &mut StdRng,
    lay: &mut Layout,
) -> Result<(), GenerateError> {
    let poi_xy = poi.xy;
    let dir = [start_xy[0] - poi_xy[0], start_xy[1] - poi_xy[1]];
    let n = dir[0].hypot(dir[1]);
    let u = [dir[0] / n, dir[1] / n];
    for _ in 0..p.attempts {
        let dist = poi.stand_half + rng.random_range(0.35..=0.6);
        let lateral = rng.random_range(-0.2..=0.2);
        let c = [
            mm(poi_xy[0] + u[0] * dist - u[1] * lateral),
            mm(poi_xy[1] + u[1] * dist + u[0] * lateral),
        ];
        let pw = mm(draw(rng, p.panel_width));
        let ph = mm(draw(rng, p.panel_height));
        let yaw = mm(u[1].atan2(u[0]) + FRAC_PI_2);
        let rect = Rect::rotated(c, pw, 0.02, yaw);
        if rect.within(arena.w, arena.d) && rect.distance_to(start_xy) >= p.start_clearance {
            lay.boxed(
                "occluder".into(),
                [c[0], c[1], ph / 2.0],
                [pw, 0.02, ph],
                yaw,
            );
            return Ok(());
        }
    }
    Err(GenerateError::Layout {
        parameter: "panel_width",
        what: "the occluding panel".into(),
        attempts: p.attempts,
    })
}

/// A low bench inside an outside POI's opening, half the time (the coin is
/// drawn by the caller), where it keeps clear of the start.
pub(super) fn push_opening_bench(
    p: &GeneratorParams,
    arena: &Arena,
    opening_mid: [f64; 2],
    start_xy: [f64; 2],
    rng: &mut StdRng,
    lay: &mut Layout,
) {
    let (w, d) = (arena.w, arena.d);
    let bh = mm(draw(rng, p.bench_height));
    let c = opening_mid;
    let (center, size) = if c[1] == 0.0 || c[1] == d {
        let y = if c[1] == 0.0 { 0.2 } else { d - 0.2 };
        ([c[0], y, bh / 2.0], [1.0, 0.3, bh])
    } else {
        let x = if c[0] == 0.0 { 0.2 } else { w - 0.2 };
        ([x, c[1], bh / 2.0], [0.3, 1.0, bh])
    };
    let rect = Rect::rotated([center[0], center[1]], size[0], size[1], 0.0);
    if rect.distance_to(start_xy) >= p.start_clearance {
        lay.boxed(
            "opening_bench".into(),
            [mm(center[0]), mm(center[1]), center[2]],
            size,
            0.0,
        );
    }
}
