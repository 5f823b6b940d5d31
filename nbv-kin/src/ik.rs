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

use crate::error::KinError;
use crate::fk::KinWorkspace;
use crate::model::{RobotModel, LIMIT_TOLERANCE};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt;
use faer::{Par, Spec};
use faer_ext::IntoFaer;
use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix3, Point2, Point3, Translation3, UnitQuaternion, Vector2,
    Vector3,
};
use serde::{Deserialize, Serialize};

/// Floating-base configuration: the root link's pose in the world plus the
/// independent joints (`RobotModel::joint_names` order).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Configuration {
    /// Pose of the root link in the world (maps root coordinates into world).
    pub base: Isometry3<f64>,
    /// Independent joint positions, rad or m.
    pub q: Vec<f64>,
}

impl Configuration {
    /// The root at the world origin and every joint at 0 clamped into its limits.
    pub fn zero(model: &RobotModel) -> Self {
        Self {
            base: Isometry3::identity(),
            q: (0..model.dof())
                .map(|j| model.joint_limits(j).clamp(0.0))
                .collect(),
        }
    }

    /// World pose of `link` after `model.forward_kinematics(&self.q, ws)`.
    pub fn link_world_pose(&self, ws: &KinWorkspace, link: usize) -> Isometry3<f64> {
        self.base * ws.link_pose(link)
    }
}

/// Settings of [`WholeBodyIk`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct IkConfig {
    /// Iteration cap (default 60).
    pub max_iterations: usize,
    /// Damping `l1` of the primary level (feet, balance), unitless (default 1e-4).
    pub damping: f64,
    /// Damping `l2` of the target level, unitless (default 3e-2).
    pub target_damping: f64,
    /// Position tolerance of every task, metres (default 1e-4).
    pub position_tolerance: f64,
    /// Orientation tolerance of every task, radians (default 1e-3).
    pub orientation_tolerance: f64,
    /// The CoM's ground projection must stay this far inside the support
    /// polygon, metres (default 0.01).
    pub com_margin: f64,
    /// Largest change of one unknown per iteration, rad or m (default 0.2).
    pub max_step: f64,
    /// Stop as unreachable after this many iterations without a 0.1 %
    /// improvement of the weighted error (default 8).
    pub stall_iterations: usize,
    /// Whether the base pose is an unknown (true: floating base, default) or
    /// kept at the seed's.
    pub floating_base: bool,
}

impl Default for IkConfig {
    fn default() -> Self {
        Self {
            max_iterations: 60,
            damping: 1e-4,
            target_damping: 3e-2,
            position_tolerance: 1e-4,
            orientation_tolerance: 1e-3,
            com_margin: 0.01,
            max_step: 0.2,
            stall_iterations: 8,
            floating_base: true,
        }
    }
}

/// A pose target for one link (world frame).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinkTarget {
    /// Link index.
    pub link: usize,
    /// Desired world orientation of the link frame, or `None`.
    pub orientation: Option<UnitQuaternion<f64>>,
    /// Desired world position of the link origin, metres, or `None`.
    pub position: Option<Point3<f64>>,
}

/// One IK query.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct IkProblem {
    /// Links (the soles) held at world poses (highest priority).
    pub fixed_links: Vec<(usize, Isometry3<f64>)>,
    /// Convex support polygon, world xy, either orientation, at least 3
    /// vertices; the CoM must project inside it shrunk by
    /// `IkConfig::com_margin`. Empty: no balance constraint.
    pub support_polygon: Vec<Point2<f64>>,
    /// The view target (lower priority than feet and balance).
    pub target: Option<LinkTarget>,
    /// Independent joints kept at their seed value (the arms).
    pub held_joints: Vec<usize>,
}

/// A solved posture.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IkSolution {
    /// The configuration (base and joints).
    pub config: Configuration,
    /// Target residual at the end: `sqrt(|e_pos|^2 + |e_rot|^2)` (m, rad); 0 without target.
    pub residual: f64,
    /// Iterations used.
    pub iterations: usize,
}

/// Scratch space of [`WholeBodyIk::solve`]; reuse it across solves (it only
/// grows, so a warm solve allocates nothing but the returned `q`).
#[derive(Default)]
pub struct IkWorkspace {
    kin: KinWorkspace,
    jl: DMatrix<f64>,
    jc: DMatrix<f64>,
    a1: DMatrix<f64>,
    e1: DVector<f64>,
    a2: DMatrix<f64>,
    e2: DVector<f64>,
    m1: DMatrix<f64>,
    rhs1: DMatrix<f64>,
    m2: DMatrix<f64>,
    y2: DMatrix<f64>,
    a2p: DMatrix<f64>,
    tmp2: DVector<f64>,
    dx: DVector<f64>,
    dx2: DVector<f64>,
    primary_weight: f64,
    mask: Vec<f64>,
    held: Vec<bool>,
    q: Vec<f64>,
    half_planes: Vec<(Vector2<f64>, f64)>,
    stack: Option<MemBuffer>,
    stack_dim: usize,
}

impl std::fmt::Debug for IkWorkspace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("IkWorkspace").finish_non_exhaustive()
    }
}

/// Whole-body IK solver (see the module docs).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct WholeBodyIk {
    /// Settings.
    pub config: IkConfig,
}

/// Task errors are clamped to this norm (m or rad) per 3-vector before a
/// step (error clamping keeps steps in the linear range).
const MAX_TASK_ERROR: f64 = 0.1;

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

fn ensure_mat(m: &mut DMatrix<f64>, r: usize, c: usize) {
    if m.nrows() < r || m.ncols() < c {
        *m = DMatrix::zeros(r.max(m.nrows()), c.max(m.ncols()));
    }
}
fn ensure_vec(v: &mut DVector<f64>, n: usize) {
    if v.len() < n {
        *v = DVector::zeros(n);
    }
}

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

    fn validate(
        &self,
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
        // Support polygon half-planes: n . p >= off (inside), n unit inward.
        ws.half_planes.clear();
        let poly = &problem.support_polygon;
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
                ws.half_planes.push((n, n.dot(&a.coords)));
            }
        }
        Ok(())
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
        self.validate(model, problem, seed, ws)?;
        let cfg = &self.config;
        let dof = model.dof();
        let n = 6 + dof;
        let m1max = 6 * problem.fixed_links.len() + ws.half_planes.len();
        let m2max = 6;
        ensure_mat(&mut ws.a1, m1max.max(1), n);
        ensure_vec(&mut ws.e1, m1max.max(1));
        ensure_mat(&mut ws.a2, m2max, n);
        ensure_vec(&mut ws.e2, m2max);
        ensure_mat(&mut ws.m1, m1max.max(1), m1max.max(1));
        ensure_mat(&mut ws.rhs1, m1max.max(1), 1 + m2max);
        ensure_mat(&mut ws.m2, m2max, m2max);
        ensure_mat(&mut ws.y2, m2max, 1);
        ensure_mat(&mut ws.a2p, m2max, n);
        ensure_vec(&mut ws.tmp2, m2max);
        ensure_vec(&mut ws.dx, n);
        ensure_vec(&mut ws.dx2, n);
        let need = m1max.max(m2max).max(1);
        if ws.stack.is_none() || ws.stack_dim < need {
            let req =
                llt::factor::cholesky_in_place_scratch::<f64>(need, Par::Seq, Spec::default()).or(
                    llt::solve::solve_in_place_scratch::<f64>(need, 1 + m2max, Par::Seq),
                );
            ws.stack = Some(MemBuffer::new(req));
            ws.stack_dim = need;
        }
        ws.mask.clear();
        ws.mask.resize(dof, 1.0);

        let mut base = seed.base;
        let pos_tol = cfg.position_tolerance;
        let ori_tol = cfg.orientation_tolerance;
        let mut best = f64::INFINITY;
        let mut since_best = 0usize;
        let mut iterations = 0usize;
        let mut errs;
        loop {
            model.fk_unchecked(&ws.q, &mut ws.kin);
            let rot = base.rotation.to_rotation_matrix().into_inner();
            // ---- primary rows
            let mut m1 = 0usize;
            let mut primary = 0.0f64;
            let mut worst: Option<(Option<usize>, f64)> = None;
            for &(link, target) in &problem.fixed_links {
                let pose = base * ws.kin.link_pose(link);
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
                    &rot,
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
                    &rot,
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
                let c = base * c_root;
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
            // ---- target rows
            let mut m2 = 0usize;
            let mut target_w = 0.0f64;
            let mut target_residual = 0.0f64;
            if let Some(t) = &problem.target {
                let pose = base * ws.kin.link_pose(t.link);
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
                        &rot,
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
                        &rot,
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
            errs = Errors {
                primary,
                target: target_w,
                worst,
                target_residual,
            };
            if primary <= 1.0 && target_w <= 1.0 {
                break;
            }
            let total = primary.max(target_w);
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

            // ---- step with active set on the joint limits
            ws.primary_weight = primary;
            for (i, w) in ws.mask.iter_mut().enumerate() {
                *w = if ws.held[i] { 0.0 } else { 1.0 };
            }
            for _attempt in 0..4 {
                if !self.step(ws, m1, m2, n) {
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
            // Scale the step.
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
                base = Isometry3::from_parts(
                    Translation3::from(base.translation.vector + dp),
                    UnitQuaternion::from_scaled_axis(dw) * base.rotation,
                );
            }
            for i in 0..dof {
                let lim = model.effective_limits(i);
                ws.q[i] = lim.clamp(ws.q[i] + ws.dx[6 + i] * scale * ws.mask[i]);
            }
        }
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

    /// One prioritised step into `ws.dx` from the first `m1` rows of
    /// `a1`/`e1` and `m2` rows of `a2`/`e2`. Returns false when a
    /// factorisation fails.
    fn step(&self, ws: &mut IkWorkspace, m1: usize, m2: usize, n: usize) -> bool {
        let l1 = self.config.damping * self.config.damping;
        let l2 = self.config.target_damping * self.config.target_damping;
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
            let mut s = if mx > self.config.max_step {
                self.config.max_step / mx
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
}
