//! The rows of the two priority levels at the current iterate: the fixed
//! links (6 rows each) and the active centre-of-mass half-planes of the
//! primary level, the view target (position and/or orientation) of the
//! second, each row a world-frame task Jacobian over the base twist and
//! the (masked) joints, with its clamped task error.

use super::{IkConfig, IkProblem, IkWorkspace};
use crate::model::RobotModel;
use nalgebra::{DMatrix, Isometry3, Matrix3, Vector2, Vector3};

/// The primary level at the current iterate.
pub(super) struct PrimaryRows {
    /// Rows written into `a1`/`e1`.
    pub(super) rows: usize,
    /// Weighted primary error (1 = at tolerance).
    pub(super) weight: f64,
    /// Worst primary task (`Some(link)`: a fixed link, `None`: the CoM) and its residual.
    pub(super) worst: Option<(Option<usize>, f64)>,
}

/// The target level at the current iterate.
pub(super) struct TargetRows {
    /// Rows written into `a2`/`e2`.
    pub(super) rows: usize,
    /// Weighted target error (1 = at tolerance).
    pub(super) weight: f64,
    /// Target residual `sqrt(|e_pos|^2 + |e_rot|^2)` (m, rad combined).
    pub(super) residual: f64,
}

/// Writes the primary rows (fixed links, then the CoM half-planes the
/// CoM is within [`COM_SLACK`] of crossing) for the base pose `base`
/// (rotation matrix `rot`), after `model.fk_unchecked(&ws.q, &mut ws.kin)`.
pub(super) fn primary_rows(
    cfg: &IkConfig,
    model: &RobotModel,
    problem: &IkProblem,
    base: &Isometry3<f64>,
    rot: &Matrix3<f64>,
    ws: &mut IkWorkspace,
) -> PrimaryRows {
    let (pos_tol, ori_tol) = (cfg.position_tolerance, cfg.orientation_tolerance);
    let dof = model.dof();
    let mut m1 = 0usize;
    let mut primary = 0.0f64;
    let mut worst: Option<(Option<usize>, f64)> = None;
    for &(link, target) in &problem.fixed_links {
        let pose = *base * ws.kin.link_pose(link);
        let ep = target.translation.vector - pose.translation.vector;
        let eo = (target.rotation * pose.rotation.inverse()).scaled_axis();
        let w = (ep.norm() / pos_tol).max(eo.norm() / ori_tol);
        if w > primary {
            primary = w;
            worst = Some((Some(link), (ep.norm_squared() + eo.norm_squared()).sqrt()));
        }
        model.jacobian(&ws.kin, link, &mut ws.jl);
        let r = pose.translation.vector - base.translation.vector;
        write_rows(
            &mut ws.a1,
            m1,
            true,
            &r,
            rot,
            &ws.jl,
            0,
            &ws.mask,
            cfg.floating_base,
        );
        write_rows(
            &mut ws.a1,
            m1 + 3,
            false,
            &r,
            rot,
            &ws.jl,
            3,
            &ws.mask,
            cfg.floating_base,
        );
        for k in 0..3 {
            ws.e1[m1 + k] = ep[k];
            ws.e1[m1 + 3 + k] = eo[k];
        }
        m1 += 6;
    }
    if !ws.half_planes.is_empty() {
        let c_root = model.center_of_mass(&ws.kin);
        let c = *base * c_root;
        let cxy = Vector2::new(c.x, c.y);
        let mut com_rows_ready = false;
        for hp in 0..ws.half_planes.len() {
            let (nrm, off) = ws.half_planes[hp];
            let d = nrm.dot(&cxy) - off - cfg.com_margin;
            if -d / pos_tol > primary {
                primary = -d / pos_tol;
                worst = Some((None, -d));
            }
            if d < COM_SLACK {
                if !com_rows_ready {
                    model.com_jacobian(&ws.kin, &mut ws.jc);
                    com_rows_ready = true;
                }
                // row = n^T (xy rows of [I, -[r]x, R Jc])
                let r = c.coords - base.translation.vector;
                let a = &mut ws.a1;
                let bw = if cfg.floating_base { 1.0 } else { 0.0 };
                a[(m1, 0)] = nrm.x * bw;
                a[(m1, 1)] = nrm.y * bw;
                a[(m1, 2)] = 0.0;
                // -[r]x rows 0 and 1
                let s0 = Vector3::new(0.0, r.z, -r.y);
                let s1 = Vector3::new(-r.z, 0.0, r.x);
                let sr = (s0 * nrm.x + s1 * nrm.y) * bw;
                a[(m1, 3)] = sr.x;
                a[(m1, 4)] = sr.y;
                a[(m1, 5)] = sr.z;
                for i in 0..dof {
                    let v = rot * Vector3::new(ws.jc[(0, i)], ws.jc[(1, i)], ws.jc[(2, i)]);
                    a[(m1, 6 + i)] = (nrm.x * v.x + nrm.y * v.y) * ws.mask[i];
                }
                ws.e1[m1] = COM_SLACK - d;
                m1 += 1;
            }
        }
    }
    PrimaryRows {
        rows: m1,
        weight: primary,
        worst,
    }
}

/// Writes the target rows (position, then orientation, as the target asks)
/// for the base pose `base` (rotation matrix `rot`).
pub(super) fn target_rows(
    cfg: &IkConfig,
    model: &RobotModel,
    problem: &IkProblem,
    base: &Isometry3<f64>,
    rot: &Matrix3<f64>,
    ws: &mut IkWorkspace,
) -> TargetRows {
    let (pos_tol, ori_tol) = (cfg.position_tolerance, cfg.orientation_tolerance);
    let mut m2 = 0usize;
    let mut target_w = 0.0f64;
    let mut target_residual = 0.0f64;
    if let Some(t) = &problem.target {
        let pose = *base * ws.kin.link_pose(t.link);
        model.jacobian(&ws.kin, t.link, &mut ws.jl);
        let r = pose.translation.vector - base.translation.vector;
        let mut sq = 0.0;
        if let Some(p) = t.position {
            let ep = p.coords - pose.translation.vector;
            let epc = clamp_norm(ep, MAX_TASK_ERROR);
            write_rows(
                &mut ws.a2,
                m2,
                true,
                &r,
                rot,
                &ws.jl,
                0,
                &ws.mask,
                cfg.floating_base,
            );
            for k in 0..3 {
                ws.e2[m2 + k] = epc[k];
            }
            target_w = target_w.max(ep.norm() / pos_tol);
            sq += ep.norm_squared();
            m2 += 3;
        }
        if let Some(o) = t.orientation {
            let eo = (o * pose.rotation.inverse()).scaled_axis();
            let eoc = clamp_norm(eo, MAX_TASK_ERROR);
            write_rows(
                &mut ws.a2,
                m2,
                false,
                &r,
                rot,
                &ws.jl,
                3,
                &ws.mask,
                cfg.floating_base,
            );
            for k in 0..3 {
                ws.e2[m2 + k] = eoc[k];
            }
            target_w = target_w.max(eo.norm() / ori_tol);
            sq += eo.norm_squared();
            m2 += 3;
        }
        target_residual = sq.sqrt();
    }
    TargetRows {
        rows: m2,
        weight: target_w,
        residual: target_residual,
    }
}

/// Task errors are clamped to this norm (m or rad) per 3-vector before a
/// step (error clamping keeps steps in the linear range).
const MAX_TASK_ERROR: f64 = 0.1;

/// `v` scaled down to norm `max` when longer.
fn clamp_norm(v: Vector3<f64>, max: f64) -> Vector3<f64> {
    let n = v.norm();
    if n > max {
        v * (max / n)
    } else {
        v
    }
}

/// Margin inside the shrunk polygon that an active CoM row aims for, metres.
const COM_SLACK: f64 = 2e-4;

/// Writes `-[r]x` (the negated cross-product matrix of `r`) at `(row, col)`.
fn skew_neg_into(m: &mut DMatrix<f64>, row: usize, col: usize, r: &Vector3<f64>) {
    // -[r]x
    m[(row, col)] = 0.0;
    m[(row, col + 1)] = r.z;
    m[(row, col + 2)] = -r.y;
    m[(row + 1, col)] = -r.z;
    m[(row + 1, col + 1)] = 0.0;
    m[(row + 1, col + 2)] = r.x;
    m[(row + 2, col)] = r.y;
    m[(row + 2, col + 1)] = -r.x;
    m[(row + 2, col + 2)] = 0.0;
}

/// Writes 3 rows of a world-frame task Jacobian: `base_lin` selects the base
/// translation block (identity) or zero, `r` the lever arm for the base
/// rotation (None: identity block, angular rows), `jr` rows `jr0..jr0+3` of a
/// root-frame Jacobian rotated by `rot`.
#[allow(clippy::too_many_arguments)]
fn write_rows(
    a: &mut DMatrix<f64>,
    row: usize,
    linear: bool,
    r: &Vector3<f64>,
    rot: &Matrix3<f64>,
    j: &DMatrix<f64>,
    jr0: usize,
    mask: &[f64],
    base: bool,
) {
    let bw = if base { 1.0 } else { 0.0 };
    for k in 0..3 {
        for c in 0..3 {
            a[(row + k, c)] = if linear && k == c { bw } else { 0.0 };
            a[(row + k, 3 + c)] = if !linear && k == c { bw } else { 0.0 };
        }
    }
    if linear {
        skew_neg_into(a, row, 3, r);
        if !base {
            for k in 0..3 {
                for c in 3..6 {
                    a[(row + k, c)] = 0.0;
                }
            }
        }
    }
    for (i, &w) in mask.iter().enumerate() {
        let v = Vector3::new(j[(jr0, i)], j[(jr0 + 1, i)], j[(jr0 + 2, i)]);
        let v = rot * v * w;
        a[(row, 6 + i)] = v.x;
        a[(row + 1, 6 + i)] = v.y;
        a[(row + 2, 6 + i)] = v.z;
    }
}
