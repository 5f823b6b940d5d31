//! Whole-body clearance while walking (Section III-E's PlanWalkTo, made
//! safe for the whole body): the footstep planner keeps the *soles* out of
//! M2D^e, but the arms swing wider than the soles and the torso turns with
//! the feet. [`WalkClearance::check`] follows a footstep plan the way the
//! robot walks it (one foot at a time, the body at the midpoint of the
//! soles, interpolated between consecutive midpoints) and tests the walking
//! posture's collision shapes, taken from the robot model, against M'3D
//! (which counts unknown voxels as occupied), with a margin for the
//! localisation error. The walking posture is the standing posture with
//! the arms swung forward and back about ShoulderPitch by
//! [`WalkClearance::arm_swing`], in phase opposition, as the NAO's walk
//! swings them.
//!
//! [`WalkStepCheck`] is the same test as a check of the footstep search's
//! steps, so that the search finds a plan the whole body can walk.
//!
//! The simulated NAO walks the same postures along the same interpolated
//! poses against the true scene ([`crate::sim_executor`]), so a plan that
//! passes this check touches nothing unless the map is wrong by more than
//! the margin.

use crate::error::NaoError;
use crate::model::NaoModel;
use nalgebra::{Isometry3, Vector3};
use nbv_core::{FeetPose, VoxelGrid};
use nbv_kin::footstep::{FootstepPlan, Leg, StepCheck};
use nbv_kin::{CollisionModel, Configuration, KinWorkspace, PosedShape};
use serde::{Deserialize, Serialize};

/// Parameters of the whole-body walking check.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct WalkClearance {
    /// Amplitude of the arm swing about ShoulderPitch while walking, rad
    /// (default 0.25; ALMotion's walk swings the arms by about this much).
    pub arm_swing: f64,
    /// Smallest clearance between any link and an occupied or unknown cell
    /// of M'3D, metres (default 0.03: localisation and footstep placement
    /// error). At most the collision model's `horizon` (0.05 m), beyond
    /// which clearances are not measured.
    pub margin: f64,
    /// Largest translation of the feet midpoint between two tested poses,
    /// metres (default 0.02).
    pub max_translation: f64,
    /// Largest rotation of the feet midpoint between two tested poses, rad
    /// (default 0.1).
    pub max_rotation: f64,
}

impl Default for WalkClearance {
    fn default() -> Self {
        Self {
            arm_swing: 0.25,
            margin: 0.03,
            max_translation: 0.02,
            max_rotation: 0.1,
        }
    }
}

/// Where a walk is not clear.
#[derive(Debug, Clone, PartialEq)]
pub struct WalkObstruction {
    /// The footstep (0-based) during whose move the body comes too close.
    pub step: usize,
    /// The feet midpoint there.
    pub feet: FeetPose,
    /// The link that comes too close (its URDF name).
    pub link: String,
}

impl std::fmt::Display for WalkObstruction {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "whole-body clearance: link {} within the walking margin of an occupied or unknown cell during step {} at ({:.3}, {:.3}, {:.3})",
            self.link, self.step, self.feet.x, self.feet.y, self.feet.theta
        )
    }
}

/// The planar pose of a sole frame (x, y and the heading of its x axis).
pub(crate) fn planar(iso: &Isometry3<f64>) -> FeetPose {
    let x = iso.rotation * Vector3::x();
    FeetPose::new(iso.translation.x, iso.translation.y, x.y.atan2(x.x))
}

/// The midpoint of two sole poses (the feet frame).
pub(crate) fn midpoint(a: &FeetPose, b: &FeetPose) -> FeetPose {
    let d = nbv_core::geom::wrap_angle(b.theta - a.theta);
    FeetPose::new(
        0.5 * (a.x + b.x),
        0.5 * (a.y + b.y),
        nbv_core::geom::wrap_angle(a.theta + 0.5 * d),
    )
}

/// The feet midpoints of a walk: from `start`, after each footstep of
/// `plan` (soles placed at the standing soles of `model` first), with
/// `place` applied to each step's landing pose (the executor's placement
/// noise; identity for planning). Returns the midpoint before the walk
/// followed by the one after each step.
pub(crate) fn midpoints(
    model: &NaoModel,
    start: FeetPose,
    plan: &FootstepPlan,
    mut place: impl FnMut(FeetPose) -> FeetPose,
) -> (Vec<FeetPose>, Vec<(bool, FeetPose)>) {
    let (l0, r0) = model.standing_soles();
    let iso = start.to_isometry();
    let mut left = planar(&(iso * l0));
    let mut right = planar(&(iso * r0));
    let mut mids = vec![start];
    let mut steps = Vec::with_capacity(plan.steps.len());
    for step in &plan.steps {
        let p = place(step.pose);
        match step.leg {
            Leg::Left => left = p,
            Leg::Right => right = p,
        }
        steps.push((step.leg == Leg::Left, p));
        mids.push(midpoint(&left, &right));
    }
    (mids, steps)
}

/// Poses from `a` to `b` (excluding `a`, including `b`) no farther apart
/// than the translation and rotation limits.
pub(crate) fn interpolate(
    a: &FeetPose,
    b: &FeetPose,
    max_translation: f64,
    max_rotation: f64,
    out: &mut Vec<FeetPose>,
) {
    out.clear();
    let dth = nbv_core::geom::wrap_angle(b.theta - a.theta);
    let dist = (b.x - a.x).hypot(b.y - a.y);
    let n = ((dist / max_translation).ceil())
        .max((dth.abs() / max_rotation).ceil())
        .clamp(1.0, 1000.0) as usize;
    for k in 1..=n {
        let t = k as f64 / n as f64;
        out.push(FeetPose::new(
            a.x + t * (b.x - a.x),
            a.y + t * (b.y - a.y),
            nbv_core::geom::wrap_angle(a.theta + t * dth),
        ));
    }
}

impl WalkClearance {
    /// Checks the values: `arm_swing` in [0, 1] rad, `margin` in [0, 0.05]
    /// m, positive interpolation limits.
    pub fn validate(&self) -> Result<(), NaoError> {
        let bad = |field, value, expected| {
            Err(NaoError::InvalidParameter {
                field,
                value,
                expected,
            })
        };
        if !(self.arm_swing.is_finite() && (0.0..=1.0).contains(&self.arm_swing)) {
            return bad("walk arm_swing", self.arm_swing, "in [0, 1] rad");
        }
        if !(self.margin.is_finite() && (0.0..=0.05).contains(&self.margin)) {
            return bad("walk margin", self.margin, "in [0, 0.05] m");
        }
        if !(self.max_translation.is_finite() && self.max_translation > 0.0) {
            return bad("walk max_translation", self.max_translation, "> 0 m");
        }
        if !(self.max_rotation.is_finite() && self.max_rotation > 0.0) {
            return bad("walk max_rotation", self.max_rotation, "> 0 rad");
        }
        Ok(())
    }

    /// The walking postures in the feet frame: the standing posture and
    /// the two extremes of the arm swing (left arm forward and right arm
    /// back, and the opposite), ShoulderPitch clamped to its limits.
    pub fn postures(&self, model: &NaoModel) -> Vec<Configuration> {
        let standing = model.standing();
        let (l, r) = (model.joints.arms[0], model.joints.arms[5]);
        let mut out = vec![standing.clone()];
        for sign in [1.0, -1.0] {
            let mut c = standing.clone();
            for (j, s) in [(l, -sign), (r, sign)] {
                let lim = model.robot.joint_limits(j);
                let v = c.q[j] + s * self.arm_swing;
                c.q[j] = if lim.lower <= lim.upper {
                    v.clamp(lim.lower, lim.upper)
                } else {
                    v
                };
            }
            out.push(c);
        }
        out
    }

    /// Follows `plan` from `start` (the midpoints after each step,
    /// interpolated) and tests every walking posture against `grid` (M'3D)
    /// with [`Self::margin`]. Returns the first obstruction, or `None` when
    /// the whole body stays clear.
    pub fn check(
        &self,
        model: &NaoModel,
        start: FeetPose,
        plan: &FootstepPlan,
        grid: &VoxelGrid,
    ) -> Result<Option<WalkObstruction>, NaoError> {
        let mut body = WalkingBody::new(self, model)?;
        let (mids, _) = midpoints(model, start, plan, |p| p);
        let mut poses = Vec::new();
        for (k, pair) in mids.windows(2).enumerate() {
            interpolate(
                &pair[0],
                &pair[1],
                self.max_translation,
                self.max_rotation,
                &mut poses,
            );
            for feet in &poses {
                if let Some(link) = body.obstruction(feet, grid)? {
                    return Ok(Some(WalkObstruction {
                        step: k,
                        feet: *feet,
                        link,
                    }));
                }
            }
        }
        Ok(None)
    }

    /// Tests every walking posture with the feet midpoint at `feet` against
    /// `grid` (M'3D) with [`Self::margin`], as [`Self::check`] tests each
    /// pose of a walk. Returns the name of the first link within the margin,
    /// or `None` when the whole body is clear there.
    pub fn check_pose(
        &self,
        model: &NaoModel,
        feet: FeetPose,
        grid: &VoxelGrid,
    ) -> Result<Option<String>, NaoError> {
        WalkingBody::new(self, model)?.obstruction(&feet, grid)
    }
}

/// The walking postures and the collision model with the walking margin,
/// prepared once for the poses of one check.
struct WalkingBody<'a> {
    model: &'a NaoModel,
    collision: CollisionModel,
    postures: Vec<Configuration>,
    ws: KinWorkspace,
    shapes: Vec<PosedShape>,
    config: Configuration,
}

impl<'a> WalkingBody<'a> {
    fn new(w: &WalkClearance, model: &'a NaoModel) -> Result<Self, NaoError> {
        w.validate()?;
        let mut collision: CollisionModel = model.collision.clone();
        collision.margin = w.margin;
        let postures = w.postures(model);
        let config = postures[0].clone();
        Ok(Self {
            model,
            collision,
            postures,
            ws: KinWorkspace::default(),
            shapes: Vec::new(),
            config,
        })
    }

    /// The first link of a walking posture at `feet` within the margin.
    fn obstruction(
        &mut self,
        feet: &FeetPose,
        grid: &VoxelGrid,
    ) -> Result<Option<String>, NaoError> {
        let w_t_f = feet.to_isometry();
        for p in &self.postures {
            self.config.base = w_t_f * p.base;
            self.config.q.clone_from(&p.q);
            self.model
                .posed_shapes(&self.config, &mut self.ws, &mut self.shapes)?;
            let c = self.collision.check_grid(&self.shapes, grid);
            if c.hit {
                let link = c
                    .link
                    .and_then(|l| self.model.robot.link_names().get(l))
                    .cloned()
                    .unwrap_or_else(|| "?".into());
                return Ok(Some(link));
            }
        }
        Ok(None)
    }
}

/// The whole-body check of [`WalkClearance`] as a [`StepCheck`] for the
/// footstep search
/// ([`FootstepPlanner::plan_on_checked`](nbv_kin::footstep::FootstepPlanner::plan_on_checked)):
/// every walking posture is tested at the feet midpoint after each step
/// against M'3D with the margin. The postures' shapes are posed once in the
/// feet frame and moved rigidly with the feet; a pose whose neighbourhood
/// (a square of half side the body's horizontal reach plus the margin and a
/// cell) holds no occupied or unknown column of M'3D is clear without a
/// shape test. It guides the search (the poses between two midpoints are
/// not tested, and results are shared between midpoints within 1 cm and
/// 1/64 turn); [`WalkClearance::check`] of the plan stays the last word.
pub struct WalkStepCheck<'a> {
    grid: &'a VoxelGrid,
    collision: CollisionModel,
    /// Each posture's shapes with the feet frame at the origin.
    postures: Vec<Vec<PosedShape>>,
    shapes: Vec<PosedShape>,
    /// Half side of the square around a pose that must be free of occupied
    /// columns for the pose to be clear without a shape test, metres.
    reach: f64,
    /// Summed-area table of the columns of `grid` holding an occupied cell,
    /// `(nx + 1) x (ny + 1)`.
    columns: Vec<u32>,
    /// Results per rounded midpoint (see [`StepCheck::step_clear`]).
    memo: std::collections::HashMap<(i64, i64, i64), bool>,
}

impl<'a> WalkStepCheck<'a> {
    /// Prepares the check of `w` for `model` on `grid` (M'3D).
    pub fn new(w: &WalkClearance, model: &NaoModel, grid: &'a VoxelGrid) -> Result<Self, NaoError> {
        let mut body = WalkingBody::new(w, model)?;
        let mut postures = Vec::with_capacity(body.postures.len());
        let mut reach = 0.0f64;
        for k in 0..body.postures.len() {
            let p = &body.postures[k];
            body.config.base = p.base;
            body.config.q.clone_from(&p.q);
            model.posed_shapes(&body.config, &mut body.ws, &mut body.shapes)?;
            for s in &body.shapes {
                let b = s.shape.compute_bounding_sphere(&s.pose);
                reach = reach.max(b.center.x.hypot(b.center.y) + b.radius);
            }
            postures.push(body.shapes.clone());
        }
        let [nx, ny, nz] = grid.dims;
        let mut columns = vec![0u32; (nx + 1) * (ny + 1)];
        let ok = grid.data.len() == nx * ny * nz;
        for j in 0..ny {
            for i in 0..nx {
                let occ = ok && (0..nz).any(|k| grid.data[(k * ny + j) * nx + i]);
                columns[(j + 1) * (nx + 1) + i + 1] = u32::from(occ)
                    + columns[j * (nx + 1) + i + 1]
                    + columns[(j + 1) * (nx + 1) + i]
                    - columns[j * (nx + 1) + i];
            }
        }
        Ok(Self {
            grid,
            reach: reach + w.margin + 2.0 * grid.cell,
            collision: body.collision,
            postures,
            shapes: Vec::new(),
            columns,
            memo: std::collections::HashMap::new(),
        })
    }

    /// Whether no column of the grid within the square around `feet` holds
    /// an occupied cell.
    fn surely_clear(&self, feet: &FeetPose) -> bool {
        let g = self.grid;
        let [nx, ny, _] = g.dims;
        let range = |c: f64, o: f64, n: usize| {
            let lo = ((c - self.reach - o) / g.cell).floor().max(0.0);
            let hi = ((c + self.reach - o) / g.cell).floor().min(n as f64 - 1.0);
            (lo <= hi).then_some((lo as usize, hi as usize))
        };
        let (Some((i0, i1)), Some((j0, j1))) =
            (range(feet.x, g.origin.x, nx), range(feet.y, g.origin.y, ny))
        else {
            return feet.is_finite();
        };
        let at = |i: usize, j: usize| self.columns[j * (nx + 1) + i];
        at(i1 + 1, j1 + 1) + at(i0, j0) == at(i0, j1 + 1) + at(i1 + 1, j0)
    }

    /// Whether every walking posture at `feet` is clear.
    fn clear_at(&mut self, feet: &FeetPose) -> bool {
        if self.surely_clear(feet) {
            return true;
        }
        let w_t_f = feet.to_isometry();
        for p in &self.postures {
            self.shapes.clear();
            self.shapes.extend(p.iter().map(|s| PosedShape {
                pose: w_t_f * s.pose,
                ..s.clone()
            }));
            if self.collision.check_grid(&self.shapes, self.grid).hit {
                return false;
            }
        }
        true
    }
}

impl StepCheck for WalkStepCheck<'_> {
    /// The walking postures at the step's end midpoint `to`, the result
    /// remembered per 1 cm and 1/64 turn of the midpoint (a search expands
    /// many states whose midpoints fall together): a guide for the search,
    /// cheaper than the interpolated test of [`WalkClearance::check`], which
    /// stays the last word.
    fn step_clear(&mut self, _from: &FeetPose, to: &FeetPose) -> bool {
        let bin = std::f64::consts::TAU / 64.0;
        let key = (
            (to.x / 0.01).round() as i64,
            (to.y / 0.01).round() as i64,
            ((to.theta / bin).round() as i64).rem_euclid(64),
        );
        if let Some(&c) = self.memo.get(&key) {
            return c;
        }
        let c = self.clear_at(to);
        self.memo.insert(key, c);
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_respects_the_limits_and_ends_at_the_goal() {
        let a = FeetPose::new(0.0, 0.0, 3.0);
        let b = FeetPose::new(0.05, 0.01, -3.0);
        let mut out = Vec::new();
        interpolate(&a, &b, 0.02, 0.1, &mut out);
        assert_eq!(*out.last().unwrap(), b);
        let mut prev = a;
        for p in &out {
            assert!((p.x - prev.x).hypot(p.y - prev.y) <= 0.02 + 1e-12);
            assert!(nbv_core::geom::wrap_angle(p.theta - prev.theta).abs() <= 0.1 + 1e-12);
            prev = *p;
        }
    }

    #[test]
    fn bad_parameters_name_the_field() {
        let w = WalkClearance {
            margin: 0.2,
            ..Default::default()
        };
        assert!(w.validate().unwrap_err().to_string().contains("margin"));
        let w = WalkClearance {
            arm_swing: f64::NAN,
            ..Default::default()
        };
        assert!(w.validate().unwrap_err().to_string().contains("arm_swing"));
    }
}
