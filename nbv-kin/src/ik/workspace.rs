//! Reusable scratch space of the solver: the Jacobians, the two levels'
//! systems and the factorisation's stack, sized once and only grown.

use crate::fk::KinWorkspace;
use faer::dyn_stack::MemBuffer;
use faer::linalg::cholesky::llt;
use faer::{Par, Spec};
use nalgebra::{DMatrix, DVector, Vector2};

/// Scratch space of [`WholeBodyIk::solve`](super::WholeBodyIk::solve);
/// reuse it across solves (it only grows, so a warm solve allocates nothing
/// but the returned `q`).
#[derive(Default)]
pub struct IkWorkspace {
    pub(super) kin: KinWorkspace,
    pub(super) jl: DMatrix<f64>,
    pub(super) jc: DMatrix<f64>,
    pub(super) a1: DMatrix<f64>,
    pub(super) e1: DVector<f64>,
    pub(super) a2: DMatrix<f64>,
    pub(super) e2: DVector<f64>,
    pub(super) m1: DMatrix<f64>,
    pub(super) rhs1: DMatrix<f64>,
    pub(super) m2: DMatrix<f64>,
    pub(super) y2: DMatrix<f64>,
    pub(super) a2p: DMatrix<f64>,
    pub(super) tmp2: DVector<f64>,
    pub(super) dx: DVector<f64>,
    pub(super) dx2: DVector<f64>,
    pub(super) primary_weight: f64,
    pub(super) mask: Vec<f64>,
    pub(super) held: Vec<bool>,
    pub(super) q: Vec<f64>,
    pub(super) half_planes: Vec<(Vector2<f64>, f64)>,
    pub(super) stack: Option<MemBuffer>,
    pub(super) stack_dim: usize,
}

impl std::fmt::Debug for IkWorkspace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("IkWorkspace").finish_non_exhaustive()
    }
}

/// Rows of the target level: position and orientation, 3 each.
pub(super) const TARGET_ROWS: usize = 6;

impl IkWorkspace {
    /// Grows the buffers for up to `m1max` primary rows and `n` unknowns
    /// (`dof` of them joints), allocates the factorisation stack if needed,
    /// and unmasks every joint.
    pub(super) fn prepare(&mut self, m1max: usize, n: usize, dof: usize) {
        let m2max = TARGET_ROWS;
        let ws = self;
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
    }
}

/// Grows `m` to at least `r` x `c` (contents lost when it grows).
fn ensure_mat(m: &mut DMatrix<f64>, r: usize, c: usize) {
    if m.nrows() < r || m.ncols() < c {
        *m = DMatrix::zeros(r.max(m.nrows()), c.max(m.ncols()));
    }
}

/// Grows `v` to at least `n` entries (contents lost when it grows).
fn ensure_vec(v: &mut DVector<f64>, n: usize) {
    if v.len() < n {
        *v = DVector::zeros(n);
    }
}
