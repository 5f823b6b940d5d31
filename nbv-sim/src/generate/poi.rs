//! The POI and what carries it: its position for the placement drawn
//! ([`PoiPlacement`]), the stand or open table, the object on it (a cone, a
//! cylinder, a sphere or a vase mesh), and for a sealed POI the pen around it.

use super::arena::Arena;
use super::layout::{draw, mm, push_table, Layout, Rect};
use super::meshes::vase_mesh;
use super::{GenerateError, GeneratorParams, ObjectShape, ObjectSpec, PoiPlacement};
use rand::rngs::StdRng;
use rand::Rng;
use std::f64::consts::PI;

/// The placed POI, metres.
pub(super) struct PoiSite {
    /// POI sphere radius `r_poi`.
    pub(super) radius: f64,
    /// POI sphere centre: above the object, halfway up it.
    pub(super) center: [f64; 3],
    /// Centre of the stand (and of the object) in the plane.
    pub(super) xy: [f64; 2],
    /// Half the stand's side.
    pub(super) stand_half: f64,
    /// The middle of the opening an outside POI lies past (zero otherwise).
    pub(super) opening_mid: [f64; 2],
    /// Names of the objects that carry or enclose the POI, the POI object first.
    pub(super) objects: Vec<String>,
}

impl PoiSite {
    /// Draws the POI and adds its stand (or table), its object and, when
    /// sealed, its pen to `lay`.
    pub(super) fn place(
        p: &GeneratorParams,
        arena: &Arena,
        placement: PoiPlacement,
        seed: u64,
        rng: &mut StdRng,
        lay: &mut Layout,
    ) -> Result<Self, GenerateError> {
        let radius = mm(draw(rng, p.poi_radius));
        let stand_h = mm(draw(rng, p.stand_height));
        let stand_half = mm(rng.random_range(0.15..=0.25));
        let (xy, opening_mid) = position(p, arena, placement, stand_half, rng)?;
        let (top, objects) = push_object(lay, placement, xy, stand_h, stand_half, seed, rng);
        let center = [xy[0], xy[1], mm(0.5 * (stand_h + top))];
        let mut site = PoiSite {
            radius,
            center,
            xy,
            stand_half,
            opening_mid,
            objects,
        };
        if placement == PoiPlacement::Sealed {
            site.push_pen(p, arena.th, rng, lay);
        }
        Ok(site)
    }

    /// The sealed pen: four walls around the stand, taller than the camera.
    fn push_pen(&mut self, p: &GeneratorParams, th: f64, rng: &mut StdRng, lay: &mut Layout) {
        let ph = mm(draw(rng, p.pen_height));
        let half = mm(self.stand_half + rng.random_range(0.05..=0.15));
        let (x, y) = (self.xy[0], self.xy[1]);
        let l = 2.0 * half + 2.0 * th;
        for (name, c, s) in [
            ("pen_south", [x, y - half - th / 2.0], [l, th]),
            ("pen_north", [x, y + half + th / 2.0], [l, th]),
            ("pen_west", [x - half - th / 2.0, y], [th, 2.0 * half]),
            ("pen_east", [x + half + th / 2.0, y], [th, 2.0 * half]),
        ] {
            lay.boxed(
                name.into(),
                [mm(c[0]), mm(c[1]), ph / 2.0],
                [mm(s[0]), mm(s[1]), ph],
                0.0,
            );
            self.objects.push(name.to_string());
        }
    }
}

/// The POI's position in the plane and, for an outside POI, the middle of
/// its opening: past an opening for [`PoiPlacement::OutsideOpening`],
/// inside the arena 0.6 m plus the stand from the walls otherwise.
fn position(
    p: &GeneratorParams,
    arena: &Arena,
    placement: PoiPlacement,
    stand_half: f64,
    rng: &mut StdRng,
) -> Result<([f64; 2], [f64; 2]), GenerateError> {
    let (w, d, th) = (arena.w, arena.d, arena.th);
    let openings = &arena.openings;
    let mut poi_xy = [0.0; 2];
    let mut opening_mid = [0.0; 2];
    let mut found = false;
    for _ in 0..p.attempts {
        match placement {
            PoiPlacement::OutsideOpening => {
                let &(side, a, b) = &openings[rng.random_range(0..openings.len())];
                let along = mm(0.5 * (a + b) + rng.random_range(-0.4..=0.4));
                let out = mm(th + draw(rng, p.outside_distance));
                (poi_xy, opening_mid) = match side {
                    0 => ([along, -out], [0.5 * (a + b), 0.0]),
                    1 => ([along, d + out], [0.5 * (a + b), d]),
                    2 => ([-out, along], [0.0, 0.5 * (a + b)]),
                    _ => ([w + out, along], [w, 0.5 * (a + b)]),
                };
                found = true;
            }
            _ => {
                let margin = 0.6 + stand_half;
                let Some((rx, ry)) = arena.interior(margin) else {
                    break;
                };
                poi_xy = [mm(draw(rng, rx)), mm(draw(rng, ry))];
                found = true;
            }
        }
        if found {
            break;
        }
    }
    if !found {
        return Err(GenerateError::Layout {
            parameter: "arena_width",
            what: format!("the POI ({})", placement.name()),
            attempts: p.attempts,
        });
    }
    Ok((poi_xy, opening_mid))
}

/// Adds the stand (an open table for [`PoiPlacement::OpenTable`]) of height
/// `stand_h` and the POI object on it; returns the object's top height and
/// the names of the POI objects (the object, then its stand or table top).
fn push_object(
    lay: &mut Layout,
    placement: PoiPlacement,
    poi_xy: [f64; 2],
    stand_h: f64,
    stand_half: f64,
    seed: u64,
    rng: &mut StdRng,
) -> (f64, Vec<String>) {
    let obj_kind = rng.random_range(0..4usize);
    let obj_r = mm(rng.random_range(0.06..=0.12));
    let obj_h = mm(rng.random_range(0.15..=0.35));
    let legged = placement == PoiPlacement::OpenTable;
    let stand_top = stand_h;
    if legged {
        push_table(
            lay,
            "poi_table",
            [poi_xy[0], poi_xy[1]],
            [2.0 * stand_half; 2],
            stand_h,
            0.0,
        );
    } else {
        lay.boxed(
            "poi_stand".into(),
            [poi_xy[0], poi_xy[1], stand_h / 2.0],
            [2.0 * stand_half, 2.0 * stand_half, stand_h],
            0.0,
        );
    }
    let (shape, center_z, yaw) = match obj_kind {
        0 => (
            ObjectShape::Cone(obj_r, obj_h),
            stand_top + obj_h / 2.0,
            0.0,
        ),
        1 => (
            ObjectShape::Cylinder(obj_r, obj_h),
            stand_top + obj_h / 2.0,
            0.0,
        ),
        2 => (ObjectShape::Sphere(obj_r), stand_top + obj_r, 0.0),
        _ => {
            let (vertices, triangles) = vase_mesh(obj_r, obj_h);
            (
                ObjectShape::Mesh {
                    file: format!("gen_{seed}_vase.obj"),
                    vertices,
                    triangles,
                },
                stand_top,
                mm(rng.random_range(-PI..PI)),
            )
        }
    };
    let poi_obj_top = match &shape {
        ObjectShape::Sphere(r) => stand_top + 2.0 * r,
        _ => stand_top + obj_h,
    };
    lay.push(
        ObjectSpec {
            name: "poi_object".into(),
            shape,
            center: [poi_xy[0], poi_xy[1], center_z],
            yaw,
        },
        Rect::rotated(poi_xy, 2.0 * obj_r, 2.0 * obj_r, 0.0),
    );
    let objects = vec![
        "poi_object".to_string(),
        if legged { "poi_table_top" } else { "poi_stand" }.to_string(),
    ];
    (poi_obj_top, objects)
}
