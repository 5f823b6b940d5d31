//! Whole-body inverse kinematics with a floating base and fixed feet
//! (Section III-A: the movement primitives lean the torso and turn the head
//! while both soles stay on the ground and the robot stays balanced).
//!
//! The unknowns are the base twist (3 translation + 3 rotation, world frame)
//! and the independent joints `q`; a mimic joint follows its source through
//! the Jacobian columns, so the coupling holds by construction. Held joints
//! and joints pushing against a limit get a zero column.
//!
//! Two priority levels, solved each iteration by null-space projected damped
//! least squares:
//!
//! 1. the fixed links (both soles: 6 rows each) and the centre-of-mass
//!    inequalities (one row per edge of the support polygon, shrunk by
//!    `com_margin`, that the CoM's ground projection is about to cross);
//! 2. the view target (orientation and/or position of one link).
//!
//! With `A1` the primary Jacobian, `dx1 = A1^T (A1 A1^T + l1^2 I)^-1 e1`;
//! the target Jacobian projected into the primary null space is
//! `A2 = J2 - J2 A1^T (A1 A1^T + l1^2 I)^-1 A1`, and
//! `dx = dx1 + A2^T (A2 A2^T + l2^2 I)^-1 (e2 - J2 dx1)`. The two small
//! symmetric positive definite systems are factored by faer's Cholesky (the
//! Jacobian is wide, so no QR: see dependencies.md). Joints that a step
//! would push through a limit are locked (active set) and the step solved
//! again; the iterate is finally clamped into the limits.
//!
//! A target the solver cannot reach within the tolerances is an error
//! ([`KinError::Unreachable`]) carrying the residual, never a silent best
//! effort.

//!
//! The files follow the solve: `problem` (the query and the answer),
//! `config`, `validate` (the query's checks), `rows` (both levels' rows at
//! an iterate), `step` (the prioritised solve, the active set, the update)
//! and `workspace` (the reusable buffers).

mod config;
mod problem;
mod rows;
mod step;
mod validate;
mod workspace;

pub use config::IkConfig;
pub use problem::{Configuration, IkProblem, IkSolution, LinkTarget};
pub use workspace::IkWorkspace;

use crate::error::KinError;
use crate::model::RobotModel;
use nalgebra::{Isometry3, UnitQuaternion};
use serde::{Deserialize, Serialize};

/// Whole-body IK solver (see the module docs).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct WholeBodyIk {
    /// Settings.
    pub config: IkConfig,
}

/// The errors at the last iterate.
struct Errors {
    /// Weighted primary error (1 = at tolerance).
    primary: f64,
    /// Weighted target error.
    target: f64,
    /// Worst primary task (`Some(link)`: a fixed link, `None`: the CoM) and its residual.
    worst: Option<(Option<usize>, f64)>,
    /// Target residual (m, rad combined).
    target_residual: f64,
}

impl WholeBodyIk {
    /// A solver with the given settings.
    pub fn new(config: IkConfig) -> Self {
        Self { config }
    }

    /// From a warm start `seed`. An unreachable target is
    /// `Err(KinError::Unreachable { residual, .. })`; so is a posture whose
    /// feet or balance constraints cannot be met.
    pub fn solve(
        &self,
        model: &RobotModel,
        problem: &IkProblem,
        seed: &Configuration,
        ws: &mut IkWorkspace,
    ) -> Result<IkSolution, KinError> {
        validate::validate(model, problem, seed, ws)?;
        let cfg = &self.config;
        let dof = model.dof();
        let n = 6 + dof;
        let m1max = 6 * problem.fixed_links.len() + ws.half_planes.len();
        ws.prepare(m1max, n, dof);

        let mut base = seed.base;
        let mut best = f64::INFINITY;
        let mut since_best = 0usize;
        let mut iterations = 0usize;
        let mut errs;
        loop {
            model.fk_unchecked(&ws.q, &mut ws.kin);
            let rot = base.rotation.to_rotation_matrix().into_inner();
            let primary = rows::primary_rows(cfg, model, problem, &base, &rot, ws);
            let target = rows::target_rows(cfg, model, problem, &base, &rot, ws);
            errs = Errors {
                primary: primary.weight,
                target: target.weight,
                worst: primary.worst,
                target_residual: target.residual,
            };
            if primary.weight <= 1.0 && target.weight <= 1.0 {
                break;
            }
            let total = primary.weight.max(target.weight);
            if total < best * (1.0 - 1e-3) {
                best = total;
                since_best = 0;
            } else {
                since_best += 1;
            }
            if iterations >= cfg.max_iterations || since_best >= cfg.stall_iterations {
                break;
            }
            iterations += 1;

            // Step with an active set on the joint limits.
            ws.primary_weight = primary.weight;
            for (i, w) in ws.mask.iter_mut().enumerate() {
                *w = if ws.held[i] { 0.0 } else { 1.0 };
            }
            step::constrained_step(cfg, model, ws, primary.rows, target.rows, iterations)?;
            step::apply_step(cfg, model, ws, &mut base);
        }
        finish(model, problem, &errs, base, iterations, ws)
    }
}

/// The answer at the last iterate: [`KinError::Unreachable`] naming the
/// target or the worst primary task when out of tolerance, the posture otherwise.
fn finish(
    model: &RobotModel,
    problem: &IkProblem,
    errs: &Errors,
    mut base: Isometry3<f64>,
    iterations: usize,
    ws: &IkWorkspace,
) -> Result<IkSolution, KinError> {
    // A target out of reach also disturbs the feet and balance rows while the
    // solver strains for it: report the target, the cause.
    if errs.target > 1.0 {
        let link = problem.target.map(|t| t.link).unwrap_or(0);
        return Err(KinError::Unreachable {
            task: format!("target {}", model.link_names()[link]),
            residual: errs.target_residual,
            iterations,
        });
    }
    if errs.primary > 1.0 {
        let (which, residual) = errs.worst.unwrap_or((None, f64::NAN));
        let task = match which {
            Some(l) => format!("fixed link {}", model.link_names()[l]),
            None => "center of mass".to_string(),
        };
        return Err(KinError::Unreachable {
            task,
            residual,
            iterations,
        });
    }
    // Base rotation renormalised (composition of many small rotations).
    base.rotation = UnitQuaternion::new_normalize(base.rotation.into_inner());
    Ok(IkSolution {
        config: Configuration {
            base,
            q: ws.q.clone(),
        },
        residual: errs.target_residual,
        iterations,
    })
}
