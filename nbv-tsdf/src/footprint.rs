//! The image footprint of a block's bounding sphere or box: the block
//! culling of integration and the range map of depth rendering.

use nbv_core::nalgebra::Vector3;
use nbv_core::CameraIntrinsics;

/// Where a sphere projects into an image: continuous pixel coordinates
/// (pixel centres at integers) and the sphere's camera z-depth range,
/// metres. Conservative: every point of the sphere projects inside.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Footprint {
    pub u0: f64,
    pub u1: f64,
    pub v0: f64,
    pub v1: f64,
    pub zmin: f64,
    pub zmax: f64,
    /// The sphere reaches within 1 mm of the camera plane: the bounds are
    /// the whole image, except along an image axis on which the sphere lies
    /// wholly on one side of the optical axis (see [`sphere_footprint`]).
    pub near: bool,
}

/// The footprint of the sphere of `radius` metres centred at `c` (camera
/// optical frame); `None` when it lies wholly behind the camera.
#[inline]
pub(crate) fn sphere_footprint(
    c: &Vector3<f64>,
    radius: f64,
    k: &CameraIntrinsics,
) -> Option<Footprint> {
    box_footprint(c, &Vector3::repeat(radius), k)
}

/// The footprint of the camera-frame axis-aligned box centred at `c` with
/// half-extents `half` (metres, optical frame); `None` when it lies wholly
/// behind the camera. A world box of half-side `h` seen with camera
/// rotation `R` fits in the camera-frame box of half-extents
/// `h (|R_a0| + |R_a1| + |R_a2|)` along axis `a`, which is never larger
/// than its bounding sphere's cube.
#[inline]
pub(crate) fn box_footprint(
    c: &Vector3<f64>,
    half: &Vector3<f64>,
    k: &CameraIntrinsics,
) -> Option<Footprint> {
    let (zmin, zmax) = (c.z - half.z, c.z + half.z);
    if zmax <= 0.0 {
        return None;
    }
    if zmin <= 1e-3 {
        // Along an image axis on which the box lies wholly on one side of
        // the optical axis, its points in front of the camera project
        // beyond the bound that its extreme coordinate at its largest
        // depth gives (`x / z >= (c.x - h.x) / zmax` when `c.x - h.x > 0`,
        // and so on); otherwise that axis is the whole image.
        let bounds = |x: f64, r: f64, f: f64, cc: f64, n: usize| {
            if f > 0.0 && x - r > 0.0 {
                (f * (x - r) / zmax + cc, n as f64)
            } else if f > 0.0 && x + r < 0.0 {
                (-1.0, f * (x + r) / zmax + cc)
            } else {
                (-1.0, n as f64)
            }
        };
        let (u0, u1) = bounds(c.x, half.x, k.fx, k.cx, k.width);
        let (v0, v1) = bounds(c.y, half.y, k.fy, k.cy, k.height);
        return Some(Footprint {
            u0,
            u1,
            v0,
            v1,
            zmin,
            zmax,
            near: true,
        });
    }
    // x / z over the box is extreme at its corners (z > 0).
    let range = |x: f64, r: f64| {
        let q = [
            (x - r) / zmin,
            (x - r) / zmax,
            (x + r) / zmin,
            (x + r) / zmax,
        ];
        (
            q.iter().copied().fold(f64::INFINITY, f64::min),
            q.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        )
    };
    let (x0, x1) = range(c.x, half.x);
    let (y0, y1) = range(c.y, half.y);
    Some(Footprint {
        u0: k.fx * x0 + k.cx,
        u1: k.fx * x1 + k.cx,
        v0: k.fy * y0 + k.cy,
        v1: k.fy * y1 + k.cy,
        zmin,
        zmax,
        near: false,
    })
}

impl Footprint {
    /// The pixels `floor(u + 0.5)`, `floor(v + 0.5)` the footprint covers,
    /// widened by `margin` pixels on every side and clamped to a `w` x `h`
    /// image, as `[u0, u1, v0, v1]` (inclusive); `None` when it misses the
    /// image. The truncating casts are floors for the values `>= 0` they
    /// see (no libm call).
    #[inline]
    pub fn pixels(&self, w: usize, h: usize, margin: f64) -> Option<[usize; 4]> {
        let (lo, hi) = (0.5 - margin, 0.5 + margin);
        let (uf0, uf1, vf0, vf1) = (self.u0 + lo, self.u1 + hi, self.v0 + lo, self.v1 + hi);
        if !(uf1 >= 0.0 && vf1 >= 0.0 && uf0 < w as f64 && vf0 < h as f64) {
            return None;
        }
        Some([
            uf0.max(0.0) as usize,
            (uf1 as usize).min(w - 1),
            vf0.max(0.0) as usize,
            (vf1 as usize).min(h - 1),
        ])
    }
}
