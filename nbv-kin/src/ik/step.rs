//! One iteration's step: the prioritised damped least-squares solve of
//! the module docs (null-space projection of the target level onto the
//! primary one), the active set on the joint limits, and the update of the
//! base pose and joints with the step limited to `max_step`.

use super::{IkConfig, IkWorkspace};
use crate::error::KinError;
use crate::model::{RobotModel, LIMIT_TOLERANCE};
use faer::dyn_stack::MemStack;
use faer::linalg::cholesky::llt;
use faer::{Par, Spec};
use faer_ext::IntoFaer;
use nalgebra::{DMatrix, Isometry3, Translation3, UnitQuaternion, Vector3};

/// Solves the step into `ws.dx` from the first `m1` primary and `m2` target
/// rows, locking (masking) the joints that it would push through a limit
/// they already touch and solving again, up to 4 times.
pub(super) fn constrained_step(
    cfg: &IkConfig,
    model: &RobotModel,
    ws: &mut IkWorkspace,
    m1: usize,
    m2: usize,
    iterations: usize,
) -> Result<(), KinError> {
    let dof = model.dof();
    let n = 6 + dof;
    for _attempt in 0..4 {
        if !step(cfg, ws, m1, m2, n) {
            return Err(KinError::Unreachable {
                task: "numerical failure (Cholesky)".into(),
                residual: f64::NAN,
                iterations,
            });
        }
        let mut locked = false;
        for i in 0..dof {
            if ws.mask[i] == 0.0 {
                continue;
            }
            let lim = model.effective_limits(i);
            let x = ws.q[i] + ws.dx[6 + i];
            if x > lim.upper + LIMIT_TOLERANCE || x < lim.lower - LIMIT_TOLERANCE {
                // Lock only joints already at (or very near) the limit in the
                // step's direction; others may travel up to it.
                let at_limit = (ws.dx[6 + i] > 0.0 && ws.q[i] >= lim.upper - 1e-6)
                    || (ws.dx[6 + i] < 0.0 && ws.q[i] <= lim.lower + 1e-6);
                if at_limit {
                    ws.mask[i] = 0.0;
                    locked = true;
                }
            }
        }
        if !locked {
            break;
        }
        // Zero the locked columns and solve again.
        for i in 0..dof {
            if ws.mask[i] == 0.0 {
                for r in 0..m1 {
                    ws.a1[(r, 6 + i)] = 0.0;
                }
                for r in 0..m2 {
                    ws.a2[(r, 6 + i)] = 0.0;
                }
            }
        }
    }
    Ok(())
}

/// Applies `ws.dx`, scaled down so that no unknown moves more than
/// `max_step`, to `base` (when floating) and to `ws.q`, clamped into the limits.
pub(super) fn apply_step(
    cfg: &IkConfig,
    model: &RobotModel,
    ws: &mut IkWorkspace,
    base: &mut Isometry3<f64>,
) {
    let dof = model.dof();
    let n = 6 + dof;
    let mut mx = 0.0f64;
    for k in 0..n {
        mx = mx.max(ws.dx[k].abs());
    }
    let scale = if mx > cfg.max_step {
        cfg.max_step / mx
    } else {
        1.0
    };
    if cfg.floating_base {
        let dp = Vector3::new(ws.dx[0], ws.dx[1], ws.dx[2]) * scale;
        let dw = Vector3::new(ws.dx[3], ws.dx[4], ws.dx[5]) * scale;
        *base = Isometry3::from_parts(
            Translation3::from(base.translation.vector + dp),
            UnitQuaternion::from_scaled_axis(dw) * base.rotation,
        );
    }
    for i in 0..dof {
        let lim = model.effective_limits(i);
        ws.q[i] = lim.clamp(ws.q[i] + ws.dx[6 + i] * scale * ws.mask[i]);
    }
}

/// One prioritised step into `ws.dx` from the first `m1` rows of
/// `a1`/`e1` and `m2` rows of `a2`/`e2`. Returns false when a
/// factorisation fails.
fn step(cfg: &IkConfig, ws: &mut IkWorkspace, m1: usize, m2: usize, n: usize) -> bool {
    let l1 = cfg.damping * cfg.damping;
    let l2 = cfg.target_damping * cfg.target_damping;
    let Some(buf) = ws.stack.as_mut() else {
        return false;
    };
    let stack = MemStack::new(buf);
    ws.dx.fill(0.0);
    // dx1 and the projection data.
    if m1 > 0 {
        let a1 = ws.a1.view((0, 0), (m1, n));
        {
            let mut m = ws.m1.view_mut((0, 0), (m1, m1));
            m.gemm(1.0, &a1, &a1.transpose(), 0.0);
            for i in 0..m1 {
                m[(i, i)] += l1;
            }
        }
        // rhs1 = [e1 | (J2 A1^T)^T] = [e1 | A1 J2^T]
        for i in 0..m1 {
            ws.rhs1[(i, 0)] = ws.e1[i];
        }
        if m2 > 0 {
            let a2 = ws.a2.view((0, 0), (m2, n));
            let mut r = ws.rhs1.view_mut((0, 1), (m1, m2));
            r.gemm(1.0, &a1, &a2.transpose(), 0.0);
        }
        if !chol_solve(&mut ws.m1, m1, &mut ws.rhs1, 1 + m2, stack) {
            return false;
        }
        let a1 = ws.a1.view((0, 0), (m1, n));
        let y1 = ws.rhs1.view((0, 0), (m1, 1));
        let mut dx = ws.dx.rows_mut(0, n);
        dx.gemv(1.0, &a1.transpose(), &y1.column(0), 0.0);
    }
    if m2 == 0 {
        return true;
    }
    // r2 = e2 - J2 dx1
    {
        let a2 = ws.a2.view((0, 0), (m2, n));
        let mut r2 = ws.tmp2.rows_mut(0, m2);
        r2.copy_from(&ws.e2.rows(0, m2));
        r2.gemv(-1.0, &a2, &ws.dx.rows(0, n), 1.0);
    }
    // A2p = J2 - Z^T A1 with Z = (M1)^-1 A1 J2^T (in rhs1 columns 1..).
    {
        let mut p = ws.a2p.view_mut((0, 0), (m2, n));
        p.copy_from(&ws.a2.view((0, 0), (m2, n)));
        if m1 > 0 {
            let z = ws.rhs1.view((0, 1), (m1, m2));
            let a1 = ws.a1.view((0, 0), (m1, n));
            p.gemm(-1.0, &z.transpose(), &a1, 1.0);
        }
        let mut m = ws.m2.view_mut((0, 0), (m2, m2));
        m.gemm(1.0, &p, &p.transpose(), 0.0);
        for i in 0..m2 {
            m[(i, i)] += l2;
        }
    }
    for i in 0..m2 {
        ws.y2[(i, 0)] = ws.tmp2[i];
    }
    let ok = chol_solve(&mut ws.m2, m2, &mut ws.y2, 1, stack);
    if ok {
        // dx2 = A2p^T y2, limited to `max_step` on its own so that a large
        // secondary step never slows the primary one (the final scaling
        // applies to the sum).
        let p = ws.a2p.view((0, 0), (m2, n));
        let y = ws.y2.view((0, 0), (m2, 1));
        let mut d2 = ws.dx2.rows_mut(0, n);
        d2.gemv(1.0, &p.transpose(), &y.column(0), 0.0);
        let mx = d2.amax();
        let mut s = if mx > cfg.max_step {
            cfg.max_step / mx
        } else {
            1.0
        };
        // While the primary tasks are off by more than their tolerance,
        // shrink the secondary step: its linearisation error would
        // otherwise keep the feet from settling.
        if ws.primary_weight > 1.0 {
            s /= ws.primary_weight;
        }
        let mut dx = ws.dx.rows_mut(0, n);
        dx.axpy(s, &ws.dx2.rows(0, n), 1.0);
    }
    ok
}

/// Factor `m` (n x n, SPD) in place with faer and solve `rhs` in place.
fn chol_solve(
    m: &mut DMatrix<f64>,
    n: usize,
    rhs: &mut DMatrix<f64>,
    ncols: usize,
    stack: &mut MemStack,
) -> bool {
    let a = m.view_mut((0, 0), (n, n)).into_faer();
    if llt::factor::cholesky_in_place(a, Default::default(), Par::Seq, stack, Spec::default())
        .is_err()
    {
        return false;
    }
    let l = m.view((0, 0), (n, n)).into_faer();
    let b = rhs.view_mut((0, 0), (n, ncols)).into_faer();
    llt::solve::solve_in_place(l, b, Par::Seq, stack);
    true
}
