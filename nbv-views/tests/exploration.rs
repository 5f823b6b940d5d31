//! EXPLORATION views (eq. 7-9): the ground-projected optical axis points
//! along -n_h, the axis passes through the secondary POI, and the normal of
//! a straight frontier is the outward normal.
#![allow(clippy::unwrap_used)]
mod common;

use common::prim_set;
use nbv_core::nalgebra::{Point2, Vector3};
use nbv_core::{Grid2D, GroundMaps};
use nbv_views::{exploration_views, frontier_normal, ViewParams};

fn maps(unknown: impl Fn(f64, f64) -> bool) -> GroundMaps {
    let mut mu = Grid2D::filled(Point2::new(0.0, 0.0), 0.05, 60, 60, false).unwrap();
    for j in 0..60 {
        for i in 0..60 {
            let c = mu.cell_center(i, j);
            mu.data[j * 60 + i] = unknown(c.x, c.y);
        }
    }
    GroundMaps::from_m2d_mu(mu.clone(), mu, 2)
}

#[test]
fn straight_frontier_normal_points_to_free_space() {
    let g = maps(|x, _| x > 1.5);
    assert_eq!(g.frontier.len(), 60);
    let p = ViewParams::default();
    // Rows within 2 cells of the grid's edge lose part of N12 (left out).
    for &(i, j) in g.frontier.iter().filter(|c| c.1 >= 2 && c.1 < 58) {
        assert_eq!(i, 30);
        let n = frontier_normal(&g.mu, i, j, &p).unwrap();
        assert!(
            (n - nbv_core::nalgebra::Vector2::new(-1.0, 0.0)).norm() < 1e-9,
            "{n:?} at {j}"
        );
    }
}

#[test]
fn projected_axes_point_along_minus_normal() {
    // A round unknown blob: normals point radially outward.
    let g = maps(|x, y| (x - 1.5).hypot(y - 1.5) < 0.6);
    let params = ViewParams::default();
    let prims = prim_set();
    let mut out = Vec::new();
    let s = exploration_views(&prims, &g, &params, &mut out);
    assert!(s.frontier_cells > 20 && s.views > 0, "{s:?}");
    assert_eq!(
        s.views,
        (s.frontier_cells - s.degenerate_normals) * (s.primitives - s.unusable_primitives)
    );
    for c in &out {
        let (i, j) = g.mu.cell_of(c.aim.x, c.aim.y).unwrap();
        let n = frontier_normal(&g.mu, i, j, &params).unwrap();
        // The blob's normal is roughly radial, outward.
        let radial = nbv_core::nalgebra::Vector2::new(c.aim.x - 1.5, c.aim.y - 1.5).normalize();
        assert!(n.dot(&radial) > 0.7, "normal {n:?} vs radial {radial:?}");
        let z = c.view.rotation * Vector3::z();
        let proj = nbv_core::nalgebra::Vector2::new(z.x, z.y).normalize();
        let ang = (proj.x * -n.y - proj.y * -n.x).atan2(proj.dot(&-n)).abs();
        assert!(ang <= params.s_theta / 2.0, "axis off -n_h by {ang} rad");
        // The optical axis passes through the secondary POI, within range.
        let w = c.aim.coords - c.view.translation.vector;
        let along = w.dot(&z);
        assert!((w - z * along).norm() < 1e-3);
        assert!(along > params.r_min && along < params.r_max);
        assert!((c.aim.z - params.z_expl).abs() < 1e-12);
        // The feet stand on the free side of the frontier.
        let f = nbv_core::nalgebra::Vector2::new(c.feet.x - c.aim.x, c.feet.y - c.aim.y);
        assert!(f.dot(&n) > 0.0);
    }
}

#[test]
fn isolated_unknown_cells_have_degenerate_normals() {
    // A checkerboard of unknown cells: every neighbourhood is balanced.
    let g = maps(|x, y| ((x / 0.05).floor() as i64 + (y / 0.05).floor() as i64) % 2 == 0);
    let mut out = Vec::new();
    let s = exploration_views(&prim_set(), &g, &ViewParams::default(), &mut out);
    assert!(s.frontier_cells > 0);
    // Interior cells of a checkerboard have symmetric neighbourhoods.
    assert!(s.degenerate_normals > s.frontier_cells / 2, "{s:?}");
}
