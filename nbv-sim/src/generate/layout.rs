//! The layout being built: the objects placed so far with their floor
//! footprints (rotated rectangles bounded by axis-aligned ones), the clearance
//! tests between them, the draws from the generator's random stream, and
//! the legged table (five objects).

use super::{ObjectShape, ObjectSpec};
use rand::rngs::StdRng;
use rand::Rng;

/// An axis-aligned rectangle on the floor (an object's footprint bound).
#[derive(Debug, Clone, Copy)]
pub(super) struct Rect {
    pub(super) min: [f64; 2],
    pub(super) max: [f64; 2],
}

impl Rect {
    /// The bound of a `sx` x `sy` rectangle centred on `c`, rotated by `yaw`.
    pub(super) fn rotated(c: [f64; 2], sx: f64, sy: f64, yaw: f64) -> Self {
        let (s, co) = yaw.sin_cos();
        let hx = 0.5 * (sx * co.abs() + sy * s.abs());
        let hy = 0.5 * (sx * s.abs() + sy * co.abs());
        Rect {
            min: [c[0] - hx, c[1] - hy],
            max: [c[0] + hx, c[1] + hy],
        }
    }

    /// Whether the rectangle lies inside the arena `[0, w] x [0, d]`.
    pub(super) fn within(&self, w: f64, d: f64) -> bool {
        self.min[0] >= 0.0 && self.min[1] >= 0.0 && self.max[0] <= w && self.max[1] <= d
    }

    /// Distance between two rectangles (0 when they overlap).
    pub(super) fn distance(&self, o: &Rect) -> f64 {
        let dx = (o.min[0] - self.max[0])
            .max(self.min[0] - o.max[0])
            .max(0.0);
        let dy = (o.min[1] - self.max[1])
            .max(self.min[1] - o.max[1])
            .max(0.0);
        dx.hypot(dy)
    }

    /// Distance from a point (0 inside).
    pub(super) fn distance_to(&self, p: [f64; 2]) -> f64 {
        let dx = (self.min[0] - p[0]).max(p[0] - self.max[0]).max(0.0);
        let dy = (self.min[1] - p[1]).max(p[1] - self.max[1]).max(0.0);
        dx.hypot(dy)
    }
}

/// Draws uniformly from `[lo, hi]` (the bound when the range is empty).
pub(super) fn draw(rng: &mut StdRng, r: [f64; 2]) -> f64 {
    if r[1] > r[0] {
        rng.random_range(r[0]..=r[1])
    } else {
        r[0]
    }
}

/// Draws a count uniformly from `[lo, hi]`, inclusive.
pub(super) fn draw_count(rng: &mut StdRng, r: [usize; 2]) -> usize {
    rng.random_range(r[0]..=r[1])
}

/// Rounds to the millimetre, so that files read cleanly.
pub(super) fn mm(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

/// The world being built: objects and their footprints.
#[derive(Default)]
pub(super) struct Layout {
    pub(super) objects: Vec<ObjectSpec>,
    pub(super) rects: Vec<Rect>,
}

impl Layout {
    /// Adds an object with its footprint bound.
    pub(super) fn push(&mut self, spec: ObjectSpec, rect: Rect) {
        self.objects.push(spec);
        self.rects.push(rect);
    }

    /// Adds a box of full size `size` centred on `center`, rotated by `yaw` about z.
    pub(super) fn boxed(&mut self, name: String, center: [f64; 3], size: [f64; 3], yaw: f64) {
        let rect = Rect::rotated([center[0], center[1]], size[0], size[1], yaw);
        self.push(
            ObjectSpec {
                name,
                shape: ObjectShape::Box(size),
                center,
                yaw,
            },
            rect,
        );
    }

    /// Whether `r` keeps at least `gap` from every footprint placed so far.
    pub(super) fn clear_of(&self, r: &Rect, gap: f64) -> bool {
        self.rects.iter().all(|o| o.distance(r) >= gap)
    }
}

/// A legged table: a 3 cm top and four 2 cm-radius legs, as five objects
/// named `<name>_top`, `<name>_leg0`..`3`.
pub(super) fn push_table(
    lay: &mut Layout,
    name: &str,
    c: [f64; 2],
    size: [f64; 2],
    height: f64,
    yaw: f64,
) {
    const TOP: f64 = 0.03;
    const LEG_R: f64 = 0.02;
    let rect = Rect::rotated(c, size[0], size[1], yaw);
    lay.push(
        ObjectSpec {
            name: format!("{name}_top"),
            shape: ObjectShape::Box([size[0], size[1], TOP]),
            center: [c[0], c[1], mm(height - TOP / 2.0)],
            yaw,
        },
        rect,
    );
    let (s, co) = yaw.sin_cos();
    let leg_h = mm(height - TOP);
    for (k, (sx, sy)) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .into_iter()
        .enumerate()
    {
        let lx = sx * (size[0] / 2.0 - 0.04);
        let ly = sy * (size[1] / 2.0 - 0.04);
        let x = mm(c[0] + co * lx - s * ly);
        let y = mm(c[1] + s * lx + co * ly);
        lay.push(
            ObjectSpec {
                name: format!("{name}_leg{k}"),
                shape: ObjectShape::Cylinder(LEG_R, leg_h),
                center: [x, y, leg_h / 2.0],
                yaw: 0.0,
            },
            Rect::rotated([x, y], 2.0 * LEG_R, 2.0 * LEG_R, 0.0),
        );
    }
}
