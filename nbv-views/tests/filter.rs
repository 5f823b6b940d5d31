//! FilterPoses never keeps a candidate whose feet cell is occupied in
//! M2D^e, outside it, or not connected to the robot's cell; and keeps every
//! other one (checked against an independent breadth-first search).
#![allow(clippy::unwrap_used)]
mod common;

use nbv_core::nalgebra::{Isometry3, Point2, Point3};
use nbv_core::{Candidate, FeetPose, Grid2D, GroundMaps, PrimitiveId};
use nbv_views::filter_poses;
use proptest::prelude::*;
use std::collections::VecDeque;

fn reachable(occ: &Grid2D<bool>, from: (usize, usize)) -> Vec<bool> {
    let (w, h) = (occ.width, occ.height);
    let mut seen = vec![false; w * h];
    if occ.data[from.1 * w + from.0] {
        return seen;
    }
    let mut q = VecDeque::from([from]);
    seen[from.1 * w + from.0] = true;
    while let Some((i, j)) = q.pop_front() {
        let mut n = Vec::new();
        if i > 0 {
            n.push((i - 1, j));
        }
        if j > 0 {
            n.push((i, j - 1));
        }
        if i + 1 < w {
            n.push((i + 1, j));
        }
        if j + 1 < h {
            n.push((i, j + 1));
        }
        for (a, b) in n {
            let k = b * w + a;
            if !occ.data[k] && !seen[k] {
                seen[k] = true;
                q.push_back((a, b));
            }
        }
    }
    seen
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn filter_keeps_exactly_the_free_connected_cells(
        w in 1usize..14, h in 1usize..14,
        cells in proptest::collection::vec(any::<bool>(), 196),
        density in 0.0f64..0.6,
        noise in proptest::collection::vec(0.0f64..1.0, 196),
        robot in (-0.2f64..0.9, -0.2f64..0.9),
        feet in proptest::collection::vec((-0.2f64..0.9, -0.2f64..0.9), 0..40),
    ) {
        let mut occ = Grid2D::filled(Point2::new(0.0, 0.0), 0.05, w, h, false).unwrap();
        for k in 0..w * h {
            occ.data[k] = cells[k] && noise[k] < density * 1.6;
        }
        let ground = GroundMaps::from_m2d_mu(occ.clone(), Grid2D::like(&occ, false), 0);
        let mut cands: Vec<Candidate> = feet.iter().enumerate().map(|(i, &(x, y))| Candidate {
            view: Isometry3::identity(),
            feet: FeetPose::new(x, y, 0.1 * i as f64),
            primitive: PrimitiveId(i as u32),
            aim: Point3::origin(),
        }).collect();
        let all = cands.clone();
        let stats = filter_poses(&ground, FeetPose::new(robot.0, robot.1, 0.0), &mut cands);
        let seen = occ.cell_of(robot.0, robot.1).map(|c| reachable(&ground.m2d_e, c));
        let expected: Vec<_> = all.iter().filter(|c| {
            match (occ.cell_of(c.feet.x, c.feet.y), &seen) {
                (Some((i, j)), Some(seen)) => !ground.m2d_e.data[j * w + i] && seen[j * w + i],
                _ => false,
            }
        }).copied().collect();
        prop_assert_eq!(&cands, &expected);
        for c in &cands {
            prop_assert_eq!(ground.m2d_e.at_world(c.feet.x, c.feet.y), Some(&false));
        }
        prop_assert_eq!(stats.input, all.len());
        prop_assert_eq!(stats.kept + stats.occupied + stats.disconnected, stats.input);
        prop_assert_eq!(stats.kept, expected.len());
    }
}

#[test]
fn a_wall_separates_the_room() {
    // Column 5 is a wall in a 10 x 4 grid of 5 cm cells; dilation 0.
    let mut occ = Grid2D::filled(Point2::new(0.0, 0.0), 0.05, 10, 4, false).unwrap();
    for j in 0..4 {
        *occ.get_mut(5, j).unwrap() = true;
    }
    let ground = GroundMaps::from_m2d_mu(occ.clone(), Grid2D::like(&occ, false), 0);
    let mk = |x: f64| Candidate {
        view: Isometry3::identity(),
        feet: FeetPose::new(x, 0.1, 0.0),
        primitive: PrimitiveId(0),
        aim: Point3::origin(),
    };
    let mut c = vec![mk(0.1), mk(0.27), mk(0.4), mk(0.6)];
    let s = filter_poses(&ground, FeetPose::new(0.02, 0.02, 0.0), &mut c);
    assert_eq!(c, vec![mk(0.1)]);
    assert_eq!((s.occupied, s.disconnected), (2, 1));
}
