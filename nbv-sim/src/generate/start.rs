//! The start feet pose: inside the arena, clear of every object by
//! `start_clearance`, at least `min_start_distance` from the POI, heading
//! towards the POI within `heading_spread`.

use super::arena::Arena;
use super::layout::{draw, mm, Layout};
use super::{GenerateError, GeneratorParams};
use rand::rngs::StdRng;
use rand::Rng;

/// Draws the start `(x, y)` and heading `theta` (metres, radians) for a POI
/// at `poi_xy`, clear of the objects in `lay`.
pub(super) fn draw_start(
    p: &GeneratorParams,
    arena: &Arena,
    lay: &Layout,
    poi_xy: [f64; 2],
    rng: &mut StdRng,
) -> Result<([f64; 2], f64), GenerateError> {
    let start_margin = p.start_clearance + arena.th;
    let Some((sx_r, sy_r)) = arena.interior(start_margin) else {
        return Err(GenerateError::Layout {
            parameter: "start_clearance",
            what: "the start pose".into(),
            attempts: 0,
        });
    };
    let mut start = None;
    for _ in 0..p.attempts {
        let s = [mm(draw(rng, sx_r)), mm(draw(rng, sy_r))];
        let far = (s[0] - poi_xy[0]).hypot(s[1] - poi_xy[1]) >= p.min_start_distance;
        let clear = lay
            .rects
            .iter()
            .all(|r| r.distance_to(s) >= p.start_clearance);
        if far && clear {
            start = Some(s);
            break;
        }
    }
    let Some(start_xy) = start else {
        return Err(GenerateError::Layout {
            parameter: "min_start_distance",
            what: "the start pose".into(),
            attempts: p.attempts,
        });
    };
    let to_poi = (poi_xy[1] - start_xy[1]).atan2(poi_xy[0] - start_xy[0]);
    let theta = mm(to_poi + rng.random_range(-1.0..=1.0) * p.heading_spread);
    Ok((start_xy, theta))
}
