//! GenExplorationViewPoses: view poses aimed at secondary POIs on the
//! frontier of unknown space (Section III-C, eq. (7)-(9)).
//!
//! For every frontier cell `(u_h, v_h)` of MU (eq. 7, computed with the
//! ground maps: [`nbv_core::GroundMaps::frontier`]) a secondary POI `o_h` is
//! placed at the cell centre, `z_expl` above the ground. The outward normal
//! of eq. (8),
//!
//! ```text
//! n_h = sum over (u, v) in N12 of  -((u, v) - (u_h, v_h)) / |(u, v) - (u_h, v_h)| * (MU(u, v) - 1/2)
//! ```
//!
//! points toward empty cells and away from unknown ones (N12: the cells
//! within `2 e_d`, i.e. [`crate::ViewParams::normal_radius_cells`]; cells
//! outside the grid are left out, which is the same as weighting them 0).
//! A normal shorter than [`crate::ViewParams::min_normal_norm`] is
//! degenerate and its cell is skipped.
//!
//! Eq. (9) fixes the feet heading so that the ground projection of the
//! optical axis points along `-n_h`: with `phi_l` the angle from the feet x
//! axis to the projected axis (known from `F_T_C`) and `psi_h =
//! atan2(-n_y, -n_x)`, `theta_{l,h} = psi_h - phi_l`. The feet position then
//! follows as in Section III-B with the heading fixed: `d_l` from the z row
//! of eq. (4) with `z_expl` in place of `z_poi` (and the same sensor-range
//! test), then `(x, y)` from the first two rows.

use crate::params::ViewParams;
use crate::target::{camera_origin_axis, feet_for, solve_distance};
use nalgebra::{Point3, Vector2};
use nbv_core::{Candidate, GroundMaps, PrimitiveView};

/// What one GenExplorationViewPoses call did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct ExplorationStats {
    /// Primitives considered.
    pub primitives: usize,
    /// Primitives that give no view at `z_expl` (axis horizontal or
    /// vertical, or `d_l` outside `(r_min, r_max)`).
    pub unusable_primitives: usize,
    /// Frontier cells of MU.
    pub frontier_cells: usize,
    /// Frontier cells skipped because their normal (eq. 8) is degenerate.
    pub degenerate_normals: usize,
    /// Views generated.
    pub views: usize,
}

/// The outward unit normal of eq. (8) at cell `(i, j)` of MU, or `None` when
/// it is degenerate (or the cell is outside the grid).
pub fn frontier_normal(
    mu: &nbv_core::Grid2D<bool>,
    i: usize,
    j: usize,
    params: &ViewParams,
) -> Option<Vector2<f64>> {
    if i >= mu.width || j >= mu.height {
        return None;
    }
    let r = params.normal_radius_cells;
    let ri = r.floor() as i64;
    let mut n = Vector2::zeros();
    for dj in -ri..=ri {
        for di in -ri..=ri {
            let d2 = (di * di + dj * dj) as f64;
            if d2 == 0.0 || d2 > r * r + 1e-9 {
                continue;
            }
            let (u, v) = (i as i64 + di, j as i64 + dj);
            if u < 0 || v < 0 || u >= mu.width as i64 || v >= mu.height as i64 {
                continue;
            }
            let m = if mu.data[v as usize * mu.width + u as usize] {
                1.0
            } else {
                0.0
            };
            let dir = Vector2::new(di as f64, dj as f64) / d2.sqrt();
            n -= dir * (m - 0.5);
        }
    }
    let norm = n.norm();
    (norm.is_finite() && norm > params.min_normal_norm && norm > 0.0).then(|| n / norm)
}

/// GenExplorationViewPoses (eq. (7)-(9)): appends to `out` one candidate per
/// usable primitive of `primitives` (the exploration set) and frontier cell
/// with a non-degenerate normal.
pub fn exploration_views(
    primitives: &[PrimitiveView],
    ground: &GroundMaps,
    params: &ViewParams,
    out: &mut Vec<Candidate>,
) -> ExplorationStats {
    let mut stats = ExplorationStats {
        primitives: primitives.len(),
        frontier_cells: ground.frontier.len(),
        ..Default::default()
    };
    // Per primitive: camera origin, axis, d_l at z_expl and the angle phi_l
    // of the ground-projected axis in the feet frame.
    let usable: Vec<_> = primitives
        .iter()
        .filter_map(|p| {
            let (t, a) = camera_origin_axis(&p.camera_in_feet);
            if !t.iter().chain(a.iter()).all(|v| v.is_finite()) {
                return None;
            }
            if a.x.hypot(a.y) <= params.min_axis_xy {
                return None;
            }
            let d = solve_distance(&t, &a, params.z_expl, params)?;
            Some((p, t, a, d, a.y.atan2(a.x)))
        })
        .collect();
    stats.unusable_primitives = primitives.len() - usable.len();
    for &(i, j) in &ground.frontier {
        let Some(n) = frontier_normal(&ground.mu, i, j, params) else {
            stats.degenerate_normals += 1;
            continue;
        };
        let c = ground.mu.cell_center(i, j);
        let aim = Point3::new(c.x, c.y, params.z_expl);
        let psi = (-n.y).atan2(-n.x);
        for (p, t, a, d, phi) in &usable {
            let theta = nbv_core::geom::wrap_angle(psi - phi);
            let feet = feet_for(t, a, *d, theta, &aim);
            out.push(Candidate {
                view: feet.to_isometry() * p.camera_in_feet,
                feet,
                primitive: p.id,
                aim,
            });
            stats.views += 1;
        }
    }
    stats
}
