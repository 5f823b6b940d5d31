//! The arena: its extent, the low walls split around their openings, and
//! the map volume around it (the arena plus a margin).

use super::layout::{draw, draw_count, mm, Layout};
use super::{GenerateError, GeneratorParams, PoiPlacement};
use rand::rngs::StdRng;
use rand::Rng;

/// An opening in a wall: the side (0 = south, y = 0; 1 = north, y = d;
/// 2 = west, x = 0; 3 = east, x = w) and its start and end along the wall, metres.
pub(super) type Opening = (usize, f64, f64);

/// The drawn arena: extent, walls and openings, metres.
pub(super) struct Arena {
    /// Extent along x.
    pub(super) w: f64,
    /// Extent along y.
    pub(super) d: f64,
    /// Wall height.
    pub(super) wall_h: f64,
    /// Wall thickness.
    pub(super) th: f64,
    /// The openings, in the order drawn.
    pub(super) openings: Vec<Opening>,
}

impl Arena {
    /// Draws the extent, the wall height and the openings (at least one for
    /// [`PoiPlacement::OutsideOpening`]), each opening 0.3 m clear of the
    /// corners and of the other openings on its side.
    pub(super) fn draw(
        p: &GeneratorParams,
        placement: PoiPlacement,
        rng: &mut StdRng,
    ) -> Result<Self, GenerateError> {
        let w = mm(draw(rng, p.arena_width));
        let d = mm(draw(rng, p.arena_depth));
        let wall_h = mm(draw(rng, p.wall_height));
        let th = p.wall_thickness;

        let min_openings = if placement == PoiPlacement::OutsideOpening {
            p.openings[0].max(1)
        } else {
            p.openings[0]
        };
        let n_open = draw_count(rng, [min_openings, p.openings[1].max(min_openings)]);

        let mut openings: Vec<Opening> = Vec::new();
        for k in 0..n_open {
            let mut placed = false;
            for _ in 0..p.attempts {
                let side = rng.random_range(0..4usize);
                let len = if side < 2 { w } else { d };
                let ow = mm(draw(rng, p.opening_width));
                if ow + 0.6 > len {
                    continue;
                }
                let s = mm(rng.random_range(0.3..=(len - 0.3 - ow)));
                let clash = openings
                    .iter()
                    .any(|&(o, a, b)| o == side && s < b + 0.3 && s + ow > a - 0.3);
                if !clash {
                    openings.push((side, s, s + ow));
                    placed = true;
                    break;
                }
            }
            if !placed {
                return Err(GenerateError::Layout {
                    parameter: "openings",
                    what: format!("opening {}", k + 1),
                    attempts: p.attempts,
                });
            }
        }
        Ok(Arena {
            w,
            d,
            wall_h,
            th,
            openings,
        })
    }

    /// The interior ranges `([x0, x1], [y0, y1])` at margin `m` from the
    /// walls' inner faces, `None` when the arena is narrower than `2 m`.
    pub(super) fn interior(&self, m: f64) -> Option<([f64; 2], [f64; 2])> {
        let (w, d) = (self.w, self.d);
        (w > 2.0 * m && d > 2.0 * m).then_some(([m, w - m], [m, d - m]))
    }

    /// Adds the walls, split around the openings, corners overlapping by
    /// the thickness: `wall_<side>_<k>`.
    pub(super) fn push_walls(&self, lay: &mut Layout) {
        let (w, d, wall_h, th) = (self.w, self.d, self.wall_h, self.th);
        for side in 0..4usize {
            let len = if side < 2 { w } else { d };
            let mut gaps: Vec<(f64, f64)> = self
                .openings
                .iter()
                .filter(|o| o.0 == side)
                .map(|o| (o.1, o.2))
                .collect();
            gaps.sort_by(|a, b| a.0.total_cmp(&b.0));
            // Segments along the wall, with the corner overlap of the thickness.
            let mut segs = Vec::new();
            let mut a = -th;
            for (g0, g1) in gaps {
                segs.push((a, g0));
                a = g1;
            }
            segs.push((a, len + th));
            let names = ["south", "north", "west", "east"];
            for (k, (s0, s1)) in segs.into_iter().enumerate() {
                let mid = mm(0.5 * (s0 + s1));
                let l = mm(s1 - s0);
                let (center, size) = match side {
                    0 => ([mid, mm(-th / 2.0), wall_h / 2.0], [l, th, wall_h]),
                    1 => ([mid, mm(d + th / 2.0), wall_h / 2.0], [l, th, wall_h]),
                    2 => ([mm(-th / 2.0), mid, wall_h / 2.0], [th, l, wall_h]),
                    _ => ([mm(w + th / 2.0), mid, wall_h / 2.0], [th, l, wall_h]),
                };
                lay.boxed(format!("wall_{}_{k}", names[side]), center, size, 0.0);
            }
        }
    }

    /// The map volume `(min, max)`: the arena and the margin in x and y,
    /// `volume_z` in z; [`GenerateError::PoiOutsideVolume`] when the POI
    /// sphere (`center`, `radius`) does not fit in it.
    pub(super) fn volume(
        &self,
        p: &GeneratorParams,
        center: [f64; 3],
        radius: f64,
    ) -> Result<([f64; 3], [f64; 3]), GenerateError> {
        let (w, d, th) = (self.w, self.d, self.th);
        let vmin = [
            mm(-p.volume_margin - th),
            mm(-p.volume_margin - th),
            p.volume_z[0],
        ];
        let vmax = [
            mm(w + p.volume_margin + th),
            mm(d + p.volume_margin + th),
            p.volume_z[1],
        ];
        let fits = (0..3).all(|i| center[i] - radius >= vmin[i] && center[i] + radius <= vmax[i]);
        if !fits {
            let vertical = center[2] - radius < vmin[2] || center[2] + radius > vmax[2];
            return Err(GenerateError::PoiOutsideVolume {
                parameter: if vertical {
                    "volume_z"
                } else {
                    "volume_margin"
                },
                center,
                radius,
                min: vmin,
                max: vmax,
            });
        }
        Ok((vmin, vmax))
    }
}
