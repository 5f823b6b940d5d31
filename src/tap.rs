//! A tap on what a robot does, for run recordings: [`Tapped`] wraps any
//! executor that keeps a [`BodyLog`] (the simulated NAO, the real NAO over
//! NAOqi) and hands a [`FrameTap`] its clock, each depth frame with the
//! whole-body configuration it was taken in, the fused surface before each
//! planning step and each walk (see `nbv::record`, feature `record`, for
//! the MCAP recorder; `scenario --record` and `nao_real --record` use it).
//!
//! Everything else is delegated unchanged, so a tapped run equals an
//! untapped one (tested by the recording tests: same report).

use nbv_core::{
    Candidate, DepthFrame, ExecError, ExecutionReport, FeetPose, FreeRegion, MotionExecutor,
    PlanAttempt, PlanningContext,
};
use nbv_kin::Configuration;
use nbv_nao::{BodyLog, WalkRecord};
use nbv_tsdf::TsdfVolume;
use std::cell::RefCell;

/// Receives what a robot does, for run recordings (see the module docs).
pub trait FrameTap {
    /// The robot's clock, seconds (called before the others).
    fn clock(&mut self, t_s: f64);
    /// One depth frame and the configuration it was captured in (`None`
    /// when the executor logged none for it).
    fn frame(&mut self, frame: &DepthFrame, config: Option<&Configuration>);
    /// The fused surface after the initial scan or an observation.
    fn mesh(&mut self, mesh: &nbv_tsdf::Mesh);
    /// A walk just made.
    fn walked(&mut self, walk: &WalkRecord);
}

/// An executor with a [`FrameTap`] on what it does (see the module docs).
/// Without a tap (`None`) it is the executor itself.
pub struct Tapped<'a, X> {
    inner: X,
    tap: Option<&'a RefCell<dyn FrameTap + 'a>>,
    /// The surface is due at the next planning step (after a scan).
    mesh_due: bool,
}

impl<'a, X> Tapped<'a, X>
where
    X: MotionExecutor<TsdfVolume> + BodyLog,
{
    /// Wraps `inner`; `tap` receives what it does.
    pub fn new(inner: X, tap: Option<&'a RefCell<dyn FrameTap + 'a>>) -> Self {
        Self {
            inner,
            tap,
            mesh_due: false,
        }
    }

    /// The wrapped executor.
    pub fn inner(&self) -> &X {
        &self.inner
    }

    /// The wrapped executor, mutably (what it does outside the planner's
    /// calls is not tapped).
    pub fn inner_mut(&mut self) -> &mut X {
        &mut self.inner
    }

    /// Unwraps the executor.
    pub fn into_inner(self) -> X {
        self.inner
    }

    fn sweep(&mut self, sink: &mut dyn FnMut(DepthFrame), scan: bool) -> Result<f64, ExecError> {
        let Some(tap) = self.tap else {
            return if scan {
                self.inner.initial_scan(sink)
            } else {
                self.inner.observe(sink)
            };
        };
        let before = self.inner.frame_configurations().len();
        let mut frames = Vec::new();
        let mut copy = |f: DepthFrame| {
            frames.push(f.clone());
            sink(f);
        };
        let t = if scan {
            self.inner.initial_scan(&mut copy)
        } else {
            self.inner.observe(&mut copy)
        };
        let configs = self
            .inner
            .frame_configurations()
            .get(before..)
            .unwrap_or(&[]);
        let mut tap = tap.borrow_mut();
        for (k, f) in frames.iter().enumerate() {
            tap.clock(f.stamp);
            tap.frame(f, configs.get(k));
        }
        tap.clock(self.inner.clock());
        self.mesh_due = true;
        t
    }
}

impl<X> MotionExecutor<TsdfVolume> for Tapped<'_, X>
where
    X: MotionExecutor<TsdfVolume> + BodyLog,
{
    type Plan = X::Plan;

    fn initial_scan(&mut self, sink: &mut dyn FnMut(DepthFrame)) -> Result<f64, ExecError> {
        self.sweep(sink, true)
    }

    fn plan(
        &mut self,
        ctx: &PlanningContext<'_, TsdfVolume>,
        candidate: &Candidate,
    ) -> Result<PlanAttempt<Self::Plan>, ExecError> {
        if let (Some(tap), true) = (self.tap, self.mesh_due) {
            self.mesh_due = false;
            tap.borrow_mut().mesh(&ctx.map.mesh(None));
        }
        self.inner.plan(ctx, candidate)
    }

    fn execute(&mut self, plan: &Self::Plan) -> Result<ExecutionReport, ExecError> {
        let walks = self.inner.walks().len();
        let r = self.inner.execute(plan);
        if let Some(tap) = self.tap {
            let mut tap = tap.borrow_mut();
            tap.clock(self.inner.clock());
            for w in self.inner.walks().get(walks..).unwrap_or(&[]) {
                tap.walked(w);
            }
        }
        r
    }

    fn observe(&mut self, sink: &mut dyn FnMut(DepthFrame)) -> Result<f64, ExecError> {
        self.sweep(sink, false)
    }

    fn feet_pose(&self) -> Result<FeetPose, ExecError> {
        self.inner.feet_pose()
    }

    fn body_regions(&self) -> Vec<FreeRegion> {
        self.inner.body_regions()
    }

    fn blind_regions(&self) -> Vec<FreeRegion> {
        self.inner.blind_regions()
    }
}
