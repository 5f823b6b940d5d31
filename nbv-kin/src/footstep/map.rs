//! The occupancy grid M2D^e prepared for footstep checks (Section III-E):
//! an exact Euclidean distance transform (Felzenszwalb and Huttenlocher) of
//! the occupied cells gives a fast accept far from obstacles; near them the
//! foot rectangle is tested exactly against every occupied cell (separating
//! axes). Cells outside the grid count as occupied.

use super::params::FootstepParams;
use super::types::FootstepError;
use nbv_core::{FeetPose, Grid2D};

/// Value standing for "no occupied cell" in the squared distance transform.
const FAR: f64 = 1e20;
/// Overlap smaller than this (metres) does not count: a foot touching a cell
/// edge is free.
const TOUCH: f64 = 1e-9;

/// An occupancy grid (`true` = occupied, M2D^e) with the precomputation of
/// the foot checks. Build it once per map and plan many queries on it with
/// [`FootstepPlanner::plan_on`](super::FootstepPlanner::plan_on).
#[derive(Debug, Clone)]
pub struct FootstepMap<'a> {
    grid: &'a Grid2D<bool>,
    /// Distance from each cell centre to the nearest occupied cell centre, metres.
    clearance: Vec<f64>,
    half_length: f64,
    half_width: f64,
    /// Half diagonal of the foot, metres.
    circumradius: f64,
}

impl<'a> FootstepMap<'a> {
    /// Prepares `grid` for feet of the size in `params`. Errors on a grid
    /// with a zero dimension, a bad cell size or a data length that does not
    /// match its dimensions, and on bad foot dimensions.
    pub fn new(grid: &'a Grid2D<bool>, params: &FootstepParams) -> Result<Self, FootstepError> {
        if grid.width == 0 || grid.height == 0 {
            return Err(FootstepError::InvalidMap {
                what: "the grid has a zero dimension",
            });
        }
        if grid.data.len() != grid.width * grid.height {
            return Err(FootstepError::InvalidMap {
                what: "data length differs from width * height",
            });
        }
        if !(grid.cell.is_finite() && grid.cell > 0.0) {
            return Err(FootstepError::InvalidMap {
                what: "cell size must be finite and > 0",
            });
        }
        if !(grid.origin.x.is_finite() && grid.origin.y.is_finite()) {
            return Err(FootstepError::InvalidMap {
                what: "origin must be finite",
            });
        }
        if !(params.foot_length.is_finite()
            && params.foot_length > 0.0
            && params.foot_width.is_finite()
            && params.foot_width > 0.0)
        {
            return Err(FootstepError::InvalidParams {
                what: "foot size",
                value: params.foot_length.min(params.foot_width),
                expected: "finite and > 0",
            });
        }
        let clearance = distance_transform(grid);
        let half_length = 0.5 * params.foot_length;
        let half_width = 0.5 * params.foot_width;
        Ok(Self {
            grid,
            clearance,
            half_length,
            half_width,
            circumradius: half_length.hypot(half_width),
        })
    }

    /// The underlying grid.
    pub fn grid(&self) -> &'a Grid2D<bool> {
        self.grid
    }

    /// Distance from the centre of cell `(i, j)` to the centre of the
    /// nearest occupied cell, metres (`f64::INFINITY` for an empty map).
    pub fn clearance(&self, i: usize, j: usize) -> f64 {
        self.clearance[self.grid.index(i, j)]
    }

    /// Whether `(x, y)` lies inside the grid.
    #[inline]
    pub fn contains(&self, x: f64, y: f64) -> bool {
        self.grid.cell_of(x, y).is_some()
    }

    /// Whether cell `(i, j)` (signed, may be outside) is blocked: occupied or outside.
    #[inline]
    fn blocked(&self, i: i64, j: i64) -> bool {
        if i < 0 || j < 0 || i >= self.grid.width as i64 || j >= self.grid.height as i64 {
            return true;
        }
        self.grid.data[j as usize * self.grid.width + i as usize]
    }

    /// Whether a foot (the sole rectangle, centred at `pose`) overlaps no
    /// occupied cell and stays inside the grid.
    pub fn foot_free(&self, pose: &FeetPose) -> bool {
        let g = self.grid;
        let Some((ci, cj)) = g.cell_of(pose.x, pose.y) else {
            return false;
        };
        let k = g.index(ci, cj);
        if g.data[k] {
            return false;
        }
        let x0 = g.origin.x;
        let y0 = g.origin.y;
        let x1 = x0 + g.width as f64 * g.cell;
        let y1 = y0 + g.height as f64 * g.cell;
        let border = (pose.x - x0)
            .min(x1 - pose.x)
            .min(pose.y - y0)
            .min(y1 - pose.y);
        // Fast accept: the point is within cell/sqrt2 of its cell centre, and
        // every point of an occupied cell within cell/sqrt2 of that cell's
        // centre, so no occupied point lies closer than clearance - sqrt2*cell.
        let slack = std::f64::consts::SQRT_2 * g.cell;
        if border >= self.circumradius && self.clearance[k] - slack >= self.circumradius {
            return true;
        }
        // Exact test against every cell under the foot's bounding box.
        let (s, c) = pose.theta.sin_cos();
        let (a, b) = (self.half_length, self.half_width);
        let ex = a * c.abs() + b * s.abs();
        let ey = a * s.abs() + b * c.abs();
        if pose.x - ex < x0 - TOUCH
            || pose.x + ex > x1 + TOUCH
            || pose.y - ey < y0 - TOUCH
            || pose.y + ey > y1 + TOUCH
        {
            return false;
        }
        let inv = 1.0 / g.cell;
        let i_lo = (((pose.x - ex - x0) * inv).floor() as i64).max(0);
        let i_hi = (((pose.x + ex - x0) * inv).floor() as i64).min(g.width as i64 - 1);
        let j_lo = (((pose.y - ey - y0) * inv).floor() as i64).max(0);
        let j_hi = (((pose.y + ey - y0) * inv).floor() as i64).min(g.height as i64 - 1);
        let h = 0.5 * g.cell;
        let su = h * (c.abs() + s.abs());
        for j in j_lo..=j_hi {
            let row = j as usize * g.width;
            let qy = y0 + (j as f64 + 0.5) * g.cell;
            let dy = qy - pose.y;
            if dy.abs() >= ey + h - TOUCH {
                continue;
            }
            for i in i_lo..=i_hi {
                if !g.data[row + i as usize] {
                    continue;
                }
                let qx = x0 + (i as f64 + 0.5) * g.cell;
                let dx = qx - pose.x;
                if dx.abs() >= ex + h - TOUCH {
                    continue;
                }
                let du = dx * c + dy * s;
                let dv = -dx * s + dy * c;
                if du.abs() < a + su - TOUCH && dv.abs() < b + su - TOUCH {
                    return false;
                }
            }
        }
        true
    }

    /// Whether every cell that the segment from `(ax, ay)` to `(bx, by)`
    /// passes through is free and inside the grid (a 4-connected chain of
    /// cells: the legs never straddle an occupied cell).
    pub fn segment_free(&self, ax: f64, ay: f64, bx: f64, by: f64) -> bool {
        let g = self.grid;
        let inv = 1.0 / g.cell;
        let gx0 = (ax - g.origin.x) * inv;
        let gy0 = (ay - g.origin.y) * inv;
        let gx1 = (bx - g.origin.x) * inv;
        let gy1 = (by - g.origin.y) * inv;
        if !(gx0.is_finite() && gy0.is_finite() && gx1.is_finite() && gy1.is_finite()) {
            return false;
        }
        let mut i = gx0.floor() as i64;
        let mut j = gy0.floor() as i64;
        let ie = gx1.floor() as i64;
        let je = gy1.floor() as i64;
        let dx = gx1 - gx0;
        let dy = gy1 - gy0;
        let sx = if dx > 0.0 { 1 } else { -1 };
        let sy = if dy > 0.0 { 1 } else { -1 };
        let tdx = if dx != 0.0 {
            1.0 / dx.abs()
        } else {
            f64::INFINITY
        };
        let tdy = if dy != 0.0 {
            1.0 / dy.abs()
        } else {
            f64::INFINITY
        };
        let mut tmx = if dx > 0.0 {
            (i as f64 + 1.0 - gx0) / dx
        } else if dx < 0.0 {
            (i as f64 - gx0) / dx
        } else {
            f64::INFINITY
        };
        let mut tmy = if dy > 0.0 {
            (j as f64 + 1.0 - gy0) / dy
        } else if dy < 0.0 {
            (j as f64 - gy0) / dy
        } else {
            f64::INFINITY
        };
        let n = (ie - i).abs() + (je - j).abs();
        for _ in 0..n {
            if self.blocked(i, j) {
                return false;
            }
            if tmx < tmy {
                tmx += tdx;
                i += sx;
            } else {
                tmy += tdy;
                j += sy;
            }
        }
        !self.blocked(i, j) && !self.blocked(ie, je)
    }
}

/// Exact Euclidean distance, metres, from each cell centre to the nearest
/// occupied cell centre (Felzenszwalb and Huttenlocher, two 1D passes);
/// `f64::INFINITY` everywhere for a map without occupied cells.
fn distance_transform(grid: &Grid2D<bool>) -> Vec<f64> {
    let (w, h) = (grid.width, grid.height);
    let mut d2: Vec<f64> = grid
        .data
        .iter()
        .map(|&o| if o { 0.0 } else { FAR })
        .collect();
    let n = w.max(h);
    let mut f = vec![0.0; n];
    let mut out = vec![0.0; n];
    let mut v = vec![0usize; n];
    let mut z = vec![0.0; n + 1];
    // Columns (along y).
    for i in 0..w {
        for j in 0..h {
            f[j] = d2[j * w + i];
        }
        dt_1d(&f[..h], &mut out[..h], &mut v, &mut z);
        for j in 0..h {
            d2[j * w + i] = out[j];
        }
    }
    // Rows (along x).
    for j in 0..h {
        f[..w].copy_from_slice(&d2[j * w..(j + 1) * w]);
        dt_1d(&f[..w], &mut out[..w], &mut v, &mut z);
        d2[j * w..(j + 1) * w].copy_from_slice(&out[..w]);
    }
    d2.iter()
        .map(|&s| {
            if s >= 0.5 * FAR {
                f64::INFINITY
            } else {
                s.sqrt() * grid.cell
            }
        })
        .collect()
}

/// 1D squared distance transform of sampled function `f` (lower envelope of
/// parabolas).
fn dt_1d(f: &[f64], d: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    if n == 0 {
        return;
    }
    let mut k = 0usize;
    v[0] = 0;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    for q in 1..n {
        let fq = f[q] + (q * q) as f64;
        let mut s;
        loop {
            let p = v[k];
            s = (fq - (f[p] + (p * p) as f64)) / (2.0 * (q as f64 - p as f64));
            if s <= z[k] && k > 0 {
                k -= 1;
            } else {
                break;
            }
        }
        if s <= z[k] {
            // k == 0 and z[0] = -inf: unreachable, kept for robustness.
            v[0] = q;
            z[1] = f64::INFINITY;
            continue;
        }
        k += 1;
        v[k] = q;
        z[k] = s;
        z[k + 1] = f64::INFINITY;
    }
    k = 0;
    for (q, dq) in d.iter_mut().enumerate() {
        while z[k + 1] < q as f64 {
            k += 1;
        }
        let p = v[k];
        let e = q as f64 - p as f64;
        *dq = e * e + f[p];
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use nbv_core::nalgebra::Point2;

    fn grid(w: usize, h: usize, cell: f64, occ: &[(usize, usize)]) -> Grid2D<bool> {
        let mut g = Grid2D::filled(Point2::origin(), cell, w, h, false).unwrap();
        for &(i, j) in occ {
            *g.get_mut(i, j).unwrap() = true;
        }
        g
    }

    #[test]
    fn distance_transform_matches_brute_force() {
        let occ = [(3, 4), (10, 2), (7, 11), (0, 0), (12, 12)];
        let g = grid(13, 14, 0.1, &occ);
        let d = distance_transform(&g);
        for j in 0..14 {
            for i in 0..13 {
                let b = occ
                    .iter()
                    .map(|&(a, c)| ((a as f64 - i as f64).hypot(c as f64 - j as f64)) * 0.1)
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    (d[j * 13 + i] - b).abs() < 1e-9,
                    "({i},{j}) {} {}",
                    d[j * 13 + i],
                    b
                );
            }
        }
        let empty = grid(5, 3, 0.1, &[]);
        assert!(distance_transform(&empty).iter().all(|v| v.is_infinite()));
    }

    #[test]
    fn foot_check_matches_brute_force_sampling() {
        // One occupied cell; sample foot poses around it and compare with a
        // dense point sampling of the rectangle interior.
        let g = grid(40, 40, 0.02, &[(20, 20)]);
        let params = FootstepParams::default();
        let m = FootstepMap::new(&g, &params).unwrap();
        let (a, b) = (0.08, 0.044);
        let mut n_blocked = 0;
        for k in 0..400 {
            let x = 0.2 + (k % 20) as f64 * 0.021;
            let y = 0.2 + (k / 20) as f64 * 0.021;
            let th = k as f64 * 0.37;
            let p = FeetPose::new(x, y, th);
            let (s, c) = th.sin_cos();
            let mut hit = false;
            for u in 0..=64 {
                for v in 0..=36 {
                    let lu = -a + 2.0 * a * (u as f64 + 0.5) / 65.0;
                    let lv = -b + 2.0 * b * (v as f64 + 0.5) / 37.0;
                    let wx = x + c * lu - s * lv;
                    let wy = y + s * lu + c * lv;
                    if (0.40..0.42).contains(&wx) && (0.40..0.42).contains(&wy) {
                        hit = true;
                    }
                }
            }
            let inside = x - 0.0913 > 0.0 && y - 0.0913 > 0.0;
            assert!(inside);
            if hit {
                n_blocked += 1;
                assert!(!m.foot_free(&p), "sampled overlap missed at {p:?}");
            }
        }
        assert!(n_blocked > 10);
    }

    #[test]
    fn feet_leaving_the_map_are_not_free() {
        let g = grid(20, 20, 0.05, &[]);
        let m = FootstepMap::new(&g, &FootstepParams::default()).unwrap();
        assert!(m.foot_free(&FeetPose::new(0.5, 0.5, 0.3)));
        assert!(!m.foot_free(&FeetPose::new(0.05, 0.5, 0.0)));
        assert!(m.foot_free(&FeetPose::new(0.081, 0.5, 0.0)));
        assert!(m.foot_free(&FeetPose::new(0.5, 0.95, 0.0)));
        assert!(!m.foot_free(&FeetPose::new(0.5, 0.97, 0.0)));
        assert!(!m.foot_free(&FeetPose::new(-0.5, 0.5, 0.0)));
    }

    #[test]
    fn segment_check_sees_cells_between_feet() {
        let g = grid(10, 10, 0.1, &[(5, 5)]);
        let m = FootstepMap::new(&g, &FootstepParams::default()).unwrap();
        assert!(!m.segment_free(0.45, 0.55, 0.65, 0.55));
        assert!(m.segment_free(0.45, 0.45, 0.45, 0.85));
        assert!(!m.segment_free(0.45, 0.45, 0.65, 0.65));
        assert!(m.segment_free(0.15, 0.15, 0.95, 0.25));
    }
}
