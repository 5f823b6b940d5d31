//! Checks of an IK query before the solve: the seed's size, finiteness
//! and limits, the indices of the fixed links, target and held joints, and
//! the support polygon (convex, non-degenerate), turned into typed errors.

use super::{Configuration, IkProblem, IkWorkspace};
use crate::error::KinError;
use crate::model::RobotModel;
use nalgebra::{Isometry3, Point2, Vector2};

/// Checks `problem` and `seed` against `model`; fills `ws.held`, `ws.q`
/// (the seed clamped into the limits) and `ws.half_planes`.
pub(super) fn validate(
    model: &RobotModel,
    problem: &IkProblem,
    seed: &Configuration,
    ws: &mut IkWorkspace,
) -> Result<(), KinError> {
    let nl = model.links().len();
    let bad = |reason: String| Err(KinError::InvalidProblem { reason });
    if seed.q.len() != model.dof() {
        return Err(KinError::DofMismatch {
            got: seed.q.len(),
            expected: model.dof(),
        });
    }
    let finite_iso = |p: &Isometry3<f64>| {
        p.translation.vector.iter().all(|x| x.is_finite())
            && p.rotation.coords.iter().all(|x| x.is_finite())
    };
    if !finite_iso(&seed.base) {
        return bad("the seed's base pose is not finite".into());
    }
    for (l, p) in &problem.fixed_links {
        if *l >= nl {
            return bad(format!(
                "fixed link index {l} out of range (model has {nl} links)"
            ));
        }
        if !finite_iso(p) {
            return bad(format!(
                "pose of fixed link `{}` is not finite",
                model.link_names()[*l]
            ));
        }
    }
    if let Some(t) = &problem.target {
        if t.link >= nl {
            return bad(format!("target link index {} out of range", t.link));
        }
        if t.position
            .is_some_and(|p| !p.coords.iter().all(|x| x.is_finite()))
            || t.orientation
                .is_some_and(|q| !q.coords.iter().all(|x| x.is_finite()))
        {
            return bad("the target pose is not finite".into());
        }
    }
    ws.held.clear();
    ws.held.resize(model.dof(), false);
    for &h in &problem.held_joints {
        if h >= model.dof() {
            return bad(format!(
                "held joint index {h} out of range (dof {})",
                model.dof()
            ));
        }
        ws.held[h] = true;
    }
    // Seed within limits (small excursions are clamped).
    ws.q.clear();
    for (j, &x) in seed.q.iter().enumerate() {
        let lim = model.effective_limits(j);
        if !x.is_finite() || !lim.contains(x, 1e-6) {
            return Err(KinError::OutOfLimits {
                joint: model.joint_names()[j].clone(),
                position: x,
                lower: lim.lower,
                upper: lim.upper,
            });
        }
        ws.q.push(lim.clamp(x));
    }
    support_half_planes(&problem.support_polygon, &mut ws.half_planes)
}

/// The support polygon's edges as half-planes `n . p >= off` (inside), `n`
/// the unit inward normal, into `out`; the polygon must be empty (no
/// balance constraint) or convex with at least 3 distinct vertices and a
/// non-zero area, either orientation.
fn support_half_planes(
    poly: &[Point2<f64>],
    out: &mut Vec<(Vector2<f64>, f64)>,
) -> Result<(), KinError> {
    let bad = |reason: String| Err(KinError::InvalidProblem { reason });
    out.clear();
    if !poly.is_empty() {
        if poly.len() < 3 {
            return bad(format!(
                "support polygon has {} vertices, needs >= 3",
                poly.len()
            ));
        }
        if poly.iter().any(|p| !p.x.is_finite() || !p.y.is_finite()) {
            return bad("support polygon vertex not finite".into());
        }
        let mut area = 0.0;
        for i in 0..poly.len() {
            let a = poly[i];
            let b = poly[(i + 1) % poly.len()];
            area += a.x * b.y - b.x * a.y;
        }
        if area.abs() < 1e-12 {
            return bad("support polygon has zero area".into());
        }
        let s = area.signum();
        for i in 0..poly.len() {
            let a = poly[i];
            let b = poly[(i + 1) % poly.len()];
            let c = poly[(i + 2) % poly.len()];
            let e = b - a;
            let len = e.norm();
            if len < 1e-12 {
                return bad(format!(
                    "support polygon has a repeated vertex at index {i}"
                ));
            }
            let cross = e.x * (c - b).y - e.y * (c - b).x;
            if cross * s < -1e-12 {
                return bad("support polygon is not convex".into());
            }
            let n = Vector2::new(-e.y, e.x) * (s / len);
            out.push((n, n.dot(&a.coords)));
        }
    }
    Ok(())
}
