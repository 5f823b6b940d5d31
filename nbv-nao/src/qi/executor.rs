//! The real NAO as an [`nbv_core::MotionExecutor`], driven over qi: the
//! same reachability half as the simulated robot
//! ([`NaoReachability`]), with the motions sent to NAOqi:
//!
//! - wake and stand, at the first motion (never in `new`, which only
//!   checks): `ALMotion.wakeUp()`, `ALRobotPosture.goToPosture("StandInit",
//!   speed)`;
//! - WalkTo: `ALMotion.setFootSteps(legs, steps, times, true)` with every
//!   step of the footstep plan expressed relative to the other (support)
//!   foot, as NAOqi expects, then `waitUntilMoveIsFinished()`; or one
//!   `moveTo(x, y, theta)` to the plan's feet goal in the robot frame
//!   ([`WalkMode::MoveTo`]);
//! - ExecuteMovPrimitive: `ALMotion.angleInterpolation(names, angles,
//!   times, true)` with the primitive's joint samples (every `T_sampling`,
//!   Table I: 50 ms) per joint; after the observation the samples are played
//!   in reverse back to standing;
//! - Observation / InitialScan: head sweeps with `angleInterpolation` on
//!   HeadYaw / HeadPitch, one depth frame from a [`DepthSource`] per stop,
//!   stamped with the camera pose of the commanded posture at the odometry
//!   feet pose;
//! - localisation: `getRobotPosition(true)` (odometry) mapped into the world
//!   by the pose the robot started at ([`NaoqiOdometry`], a
//!   [`nbv_core::Localizer`]).
//!
//! - faults: `stopMove` (or `killMove`) on any motion error; a fall, a lost
//!   connection or a timeout stops the run ([`nbv_core::ExecError::Stopped`]);
//!   at the end `goToPosture("Crouch")` and `rest()` ([`NaoqiExecutor::finish`]).
//!   See [`NaoqiExecutor`]'s safety notes.
//!
//! ## Plugging in a live camera
//!
//! Implement [`DepthSource`] for the driver of the head camera (an OpenNI2
//! or librealsense binding, or a ROS bridge): `capture` must block until a
//! frame taken *after* the call began is available, and return it in metres
//! with 0 for "no return". The executor only calls it while the robot stands
//! still at a stop of a head sweep. [`TumDepthPlayback`] replays a recorded
//! TUM RGB-D directory instead.

use crate::known_free::BodyHull;
use crate::library::{MovementPrimitive, PrimitiveLibrary};
use crate::log::WalkRecord;
use crate::model::NaoModel;
use crate::qi::{QiError, ServiceProxy, Session, Value};
use crate::reach::{NaoPlan, NaoReachability};
use crate::sweep::HeadSweep;
use nalgebra::Isometry3;
use nbv_core::{
    CameraIntrinsics, Candidate, DepthFrame, DepthImage, ExecError, ExecutionReport, FeetPose,
    FreeRegion, LocalizationError, Localizer, MotionExecutor, PlanAttempt, PlanningContext, Stamp,
    VolumeMap,
};
use nbv_kin::footstep::Leg;
use nbv_kin::{Configuration, KinWorkspace};
use serde::{Deserialize, Serialize};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// A depth camera: one frame per call.
pub trait DepthSource {
    /// The next depth image (metres, 0 = no return) and its intrinsics.
    fn capture(&mut self) -> Result<(DepthImage, CameraIntrinsics), ExecError>;

    /// Checks the source before the robot moves ([`NaoqiExecutor::new`]
    /// calls it): the default captures one frame and checks that its
    /// intrinsics are valid and match the image's size. A recorded source
    /// should check every frame it will play instead.
    fn check(&mut self) -> Result<(), ExecError> {
        let (image, intrinsics) = self.capture()?;
        check_frame_size(
            &intrinsics,
            image.width,
            image.height,
            "the depth source's first frame",
        )
    }
}

pub use nbv_sim::tum::{TumDepthPlayback, MAX_DEPTH_PIXELS};

fn check_frame_size(
    intrinsics: &CameraIntrinsics,
    width: usize,
    height: usize,
    what: &str,
) -> Result<(), ExecError> {
    intrinsics
        .validate()
        .map_err(|e| ExecError::invalid_request_from("depth intrinsics", e))?;
    if (width, height) != (intrinsics.width, intrinsics.height) {
        return Err(ExecError::invalid_request(format!(
            "{what} is {width}x{height}, the depth intrinsics are {}x{}",
            intrinsics.width, intrinsics.height
        )));
    }
    Ok(())
}

/// A recorded TUM RGB-D directory as the head camera (see
/// [`nbv_sim::tum`]): each capture is the next frame, wrapping around.
impl DepthSource for TumDepthPlayback {
    fn capture(&mut self) -> Result<(DepthImage, CameraIntrinsics), ExecError> {
        self.next_frame()
            .map_err(|e| ExecError::invalid_request_from("", e))
    }

    /// The intrinsics, then [`TumDepthPlayback::check_frames`]: every
    /// frame's header, none consumed.
    fn check(&mut self) -> Result<(), ExecError> {
        self.intrinsics
            .validate()
            .map_err(|e| ExecError::invalid_request_from("depth intrinsics", e))?;
        self.check_frames()
            .map_err(|e| ExecError::invalid_request_from("", e))
    }
}

/// How footstep plans are walked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum WalkMode {
    /// `setFootSteps` with every planned step (default).
    #[default]
    FootSteps,
    /// One `moveTo` to the plan's feet goal (NAOqi plans the steps).
    MoveTo,
}

/// Configuration of [`NaoqiExecutor`]; fields missing from a serialized
/// form take their defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct NaoqiConfig {
    /// Speed fraction of `goToPosture`, 0..1 (default 0.5).
    pub posture_speed: f64,
    /// Duration of one footstep sent to `setFootSteps`, seconds (default 1.0).
    pub step_duration: f64,
    /// Extra time allowed beyond a motion's own duration before the call
    /// times out, seconds (default 30).
    pub motion_timeout_margin: f64,
    /// How plans are walked (default [`WalkMode::FootSteps`]).
    pub walk: WalkMode,
    /// InitialScan and Observation head angles and speed (defaults of [`HeadSweep`]).
    pub sweep: HeadSweep,
    /// Radius of the vertical cylinder around the *start* feet pose where
    /// unknown space counts as free while observed obstacles still count,
    /// metres (default 0.6, as
    /// [`SimNaoConfig::start_clearance`](crate::sim_executor::SimNaoConfig::start_clearance);
    /// 0 = none). The head camera cannot see the floor next to the robot's
    /// own feet and the robot has not walked there, so without it every
    /// walk from the start pose is blocked: place the robot with that much
    /// room around it. Elsewhere only the body and what it swept are known
    /// free ([`crate::known_free`]).
    pub start_clearance: f64,
    /// Whether [`NaoqiExecutor::finish`] (and dropping the executor) sets
    /// the robot to a safe posture: `goToPosture("Crouch")`, then `rest()`
    /// (after a fall only `rest()`, the robot is not made to get up)
    /// (default true).
    pub safe_posture_at_end: bool,
    /// Timeout of the calls made to stop the robot after a fault
    /// (`stopMove`, `killMove`, `getPostureFamily`, the liveness check before
    /// the safe posture), seconds (default 5).
    pub stop_timeout_s: f64,
}

impl Default for NaoqiConfig {
    fn default() -> Self {
        Self {
            posture_speed: 0.5,
            step_duration: 1.0,
            motion_timeout_margin: 30.0,
            walk: WalkMode::FootSteps,
            sweep: HeadSweep::default(),
            start_clearance: crate::sim_executor::START_CLEARANCE,
            safe_posture_at_end: true,
            stop_timeout_s: 5.0,
        }
    }
}

impl NaoqiConfig {
    /// Checks every field: speeds and durations finite and > 0 (the posture
    /// speed at most 1), margins and radii finite and >= 0, head angles
    /// finite. [`NaoqiExecutor::new`] calls it before talking to the robot.
    pub fn validate(&self) -> Result<(), ExecError> {
        let bad = |what: &str, v: f64, want: &str| {
            Err(ExecError::invalid_request(format!(
                "NaoqiConfig::{what} must be {want}, got {v}"
            )))
        };
        if !(self.posture_speed.is_finite()
            && self.posture_speed > 0.0
            && self.posture_speed <= 1.0)
        {
            return bad("posture_speed", self.posture_speed, "in (0, 1]");
        }
        for (what, v) in [
            ("step_duration", self.step_duration),
            ("sweep.head_speed", self.sweep.head_speed),
            ("stop_timeout_s", self.stop_timeout_s),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(what, v, "finite and > 0");
            }
        }
        for (what, v) in [
            ("motion_timeout_margin", self.motion_timeout_margin),
            ("start_clearance", self.start_clearance),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(what, v, "finite and >= 0");
            }
        }
        let angles = self
            .sweep
            .scan_yaws
            .iter()
            .chain(&self.sweep.scan_pitches)
            .chain(&self.sweep.observe_pitch_offsets);
        if let Some(a) = angles.copied().find(|a| !a.is_finite()) {
            return bad("sweep angles", a, "finite");
        }
        Ok(())
    }
}

fn exec_err(e: QiError) -> ExecError {
    match e {
        QiError::Timeout { target, timeout_ms } => ExecError::Timeout {
            what: target,
            seconds: timeout_ms as f64 / 1000.0,
        },
        QiError::SignatureMismatch { .. }
        | QiError::NoSuchMethod { .. }
        | QiError::NoSuchService { .. } => ExecError::invalid_request_from("", e),
        e => ExecError::communication_from("", e),
    }
}

fn floats(v: &Value, what: &str) -> Result<Vec<f64>, ExecError> {
    v.as_slice()
        .ok_or_else(|| ExecError::communication(format!("{what} did not return a list")))?
        .iter()
        .map(|x| {
            x.as_f64()
                .ok_or_else(|| ExecError::communication(format!("{what} returned a non-number")))
        })
        .collect()
}

fn f32s(xs: impl IntoIterator<Item = f64>) -> Value {
    Value::List(xs.into_iter().map(|x| Value::Float(x as f32)).collect())
}

/// Odometry of a NAO as a [`Localizer`]: `getRobotPosition(true)` mapped into
/// the world by the pose the robot had when the odometry was anchored, and
/// the camera pose from `getAngles` through the model's kinematics.
pub struct NaoqiOdometry {
    motion: Arc<ServiceProxy>,
    model: Arc<NaoModel>,
    joint_names: Vec<String>,
    /// World pose of the odometry frame's origin.
    origin: FeetPose,
    ws: Mutex<KinWorkspace>,
}

impl std::fmt::Debug for NaoqiOdometry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NaoqiOdometry")
            .field("origin", &self.origin)
            .finish()
    }
}

impl NaoqiOdometry {
    /// Anchors the odometry so that the robot is at `now_in_world` now.
    pub fn anchor(
        motion: Arc<ServiceProxy>,
        model: Arc<NaoModel>,
        now_in_world: FeetPose,
    ) -> Result<Self, ExecError> {
        let odom = Self::raw(&motion)?;
        let origin = now_in_world.compose(&odom.relative(&FeetPose::new(0.0, 0.0, 0.0)));
        Ok(Self {
            joint_names: model.robot.joint_names().to_vec(),
            motion,
            model,
            origin,
            ws: Mutex::new(KinWorkspace::default()),
        })
    }

    fn raw(motion: &ServiceProxy) -> Result<FeetPose, ExecError> {
        let v = motion
            .call("getRobotPosition", &[Value::Bool(true)])
            .map_err(exec_err)?;
        let p = floats(&v, "ALMotion.getRobotPosition")?;
        match p.as_slice() {
            [x, y, t, ..] if p.iter().all(|v| v.is_finite()) => Ok(FeetPose::new(*x, *y, *t)),
            _ => Err(ExecError::communication(format!(
                "ALMotion.getRobotPosition returned {p:?}, expected [x, y, theta]"
            ))),
        }
    }

    /// The feet pose in the world now.
    pub fn feet(&self) -> Result<FeetPose, ExecError> {
        Ok(self.origin.compose(&Self::raw(&self.motion)?))
    }

    /// The measured joint angles, in the model's joint order.
    pub fn joint_angles(&self) -> Result<Vec<f64>, ExecError> {
        let names = Value::List(
            self.joint_names
                .iter()
                .map(|n| Value::str(n.clone()))
                .collect(),
        );
        let v = self
            .motion
            .call("getAngles", &[names, Value::Bool(true)])
            .map_err(exec_err)?;
        let q = floats(&v, "ALMotion.getAngles")?;
        if q.len() != self.joint_names.len() {
            return Err(ExecError::communication(format!(
                "ALMotion.getAngles returned {} angles for {} joints",
                q.len(),
                self.joint_names.len()
            )));
        }
        Ok(q)
    }
}

impl Localizer for NaoqiOdometry {
    fn sensor_pose(&self, stamp: Stamp) -> Result<Isometry3<f64>, LocalizationError> {
        let unavailable = |e: ExecError| LocalizationError::unavailable_from(stamp, e);
        let feet = self.feet().map_err(unavailable)?;
        let q = self.joint_angles().map_err(unavailable)?;
        let standing = self.model.standing();
        let config = Configuration {
            base: feet.to_isometry() * standing.base,
            q,
        };
        let mut ws = self.ws.lock().unwrap_or_else(|p| p.into_inner());
        self.model
            .camera_pose(&config, &mut ws)
            .map_err(|e| LocalizationError::unavailable_from(stamp, e))
    }

    fn feet_pose(&self) -> Result<FeetPose, LocalizationError> {
        self.feet().map_err(LocalizationError::lost_from)
    }
}

/// The NAO over NAOqi.
///
/// ## Safety
///
/// - [`NaoqiExecutor::new`] moves nothing: it checks the configuration, that
///   ALMotion and ALRobotPosture answer, and the depth source
///   ([`DepthSource::check`]). The robot is woken up and stood up by the
///   first motion (`initial_scan`, or `execute` / `observe` without one),
///   so that everything else (map, POI, planner settings) can be checked in
///   between.
/// - Any error of a motion command stops the motion (`stopMove`, and
///   `killMove` when that fails). A fall (the error says so, or
///   `getPostureFamily` reports the robot lying), a lost connection or a
///   timeout is a *fault*: the executor refuses every later motion and
///   returns [`ExecError::Stopped`], on which the planner ends the run with
///   [`nbv_core::Termination::RobotFault`]. Any other refused command
///   (collision protection, a joint refused) returns the robot to standing
///   and is an ordinary failure the planner records (a fault when standing
///   fails).
/// - [`NaoqiExecutor::finish`] sets the robot to a safe posture at the end
///   of the run (see [`NaoqiConfig::safe_posture_at_end`]); dropping an
///   executor that was woken and not finished calls it.
pub struct NaoqiExecutor<D: DepthSource> {
    motion: Arc<ServiceProxy>,
    posture: ServiceProxy,
    model: Arc<NaoModel>,
    library: Arc<PrimitiveLibrary>,
    reach: NaoReachability,
    depth: D,
    config: NaoqiConfig,
    odometry: NaoqiOdometry,
    ws: KinWorkspace,
    clock: f64,
    /// The primitive last played and the feet it was played at (observed
    /// from, then played back).
    posture_now: Option<(MovementPrimitive, FeetPose)>,
    /// World feet pose the robot stands at when woken.
    start: FeetPose,
    /// The body's collision shapes at standing, boxes in the feet frame.
    body: Vec<BodyHull>,
    /// The walking body's hull in the feet frame.
    hull: BodyHull,
    /// The feet poses of the footsteps walked without an error (the
    /// commanded ones, interpolated), world.
    swept: Vec<FeetPose>,
    /// Whether `wakeUp` and the first stand were sent.
    awake: bool,
    /// The fault that stopped the robot, if any.
    fault: Option<ExecError>,
    /// Whether [`NaoqiExecutor::finish`] ran.
    finished: bool,
    /// The commanded configuration of every frame handed over (see
    /// [`crate::BodyLog`]).
    frame_configs: Vec<Configuration>,
    /// The walks sent, in order.
    walks: Vec<WalkRecord>,
}

impl<D: DepthSource> std::fmt::Debug for NaoqiExecutor<D> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NaoqiExecutor")
            .field("clock", &self.clock)
            .field("awake", &self.awake)
            .field("fault", &self.fault)
            .finish()
    }
}

/// Which NAOqi service a command goes to.
#[derive(Debug, Clone, Copy)]
enum Service {
    Motion,
    Posture,
}

/// Posture families of `ALRobotPosture.getPostureFamily` that mean the robot
/// lies on the ground.
const FALLEN_FAMILIES: [&str; 5] = [
    "LyingBelly",
    "LyingBack",
    "LyingLeft",
    "LyingRight",
    "Lying",
];

impl<D: DepthSource> NaoqiExecutor<D> {
    /// Connects the executor without moving the robot: checks `config`,
    /// that ALMotion and ALRobotPosture answer (`robotIsWakeUp`,
    /// `getPostureFamily`), the depth source ([`DepthSource::check`]), and
    /// anchors the odometry so that the robot is at `start` (world). The
    /// robot is woken up and stood up by the first motion (see the
    /// type's docs).
    pub fn new(
        session: &Session,
        model: Arc<NaoModel>,
        library: Arc<PrimitiveLibrary>,
        mut depth: D,
        config: NaoqiConfig,
        start: FeetPose,
    ) -> Result<Self, ExecError> {
        config.validate()?;
        if !start.is_finite() {
            return Err(ExecError::invalid_request(format!(
                "start feet pose ({}, {}, {}) is not finite",
                start.x, start.y, start.theta
            )));
        }
        let reach =
            NaoReachability::new(model.clone(), library.clone()).map_err(ExecError::from)?;
        let motion = Arc::new(session.service("ALMotion").map_err(exec_err)?);
        let posture = session.service("ALRobotPosture").map_err(exec_err)?;
        let probe = Duration::from_secs_f64(config.stop_timeout_s.min(3600.0));
        motion
            .call_with_timeout("robotIsWakeUp", &[], probe)
            .map_err(exec_err)?;
        posture
            .call_with_timeout("getPostureFamily", &[], probe)
            .map_err(exec_err)?;
        depth.check()?;
        let hull =
            BodyHull::walking(&model, reach.walk_clearance.as_ref()).map_err(ExecError::from)?;
        let body = BodyHull::shapes(&model, &model.standing()).map_err(ExecError::from)?;
        Ok(Self {
            odometry: NaoqiOdometry::anchor(motion.clone(), model.clone(), start)?,
            motion,
            posture,
            model,
            library,
            reach,
            depth,
            config,
            ws: KinWorkspace::default(),
            clock: 0.0,
            posture_now: None,
            start,
            body,
            hull,
            swept: Vec::new(),
            awake: false,
            fault: None,
            finished: false,
            frame_configs: Vec::new(),
            walks: Vec::new(),
        })
    }

    /// The odometry localizer (shares the ALMotion proxy).
    pub fn odometry(&self) -> &NaoqiOdometry {
        &self.odometry
    }

    /// Robot time accounted so far, seconds.
    pub fn clock(&self) -> f64 {
        self.clock
    }

    /// The fault that stopped the robot, if any (see the type's docs).
    pub fn fault(&self) -> Option<&ExecError> {
        self.fault.as_ref()
    }

    /// Whether the robot was woken up (a motion was sent).
    pub fn is_awake(&self) -> bool {
        self.awake
    }

    fn timeout(&self, motion_s: f64) -> Duration {
        Duration::from_secs_f64(
            (motion_s.max(0.0) + self.config.motion_timeout_margin).clamp(1.0, 3600.0),
        )
    }

    fn stop_timeout(&self) -> Duration {
        Duration::from_secs_f64(self.config.stop_timeout_s.clamp(0.001, 3600.0))
    }

    fn proxy(&self, service: Service) -> &ServiceProxy {
        match service {
            Service::Motion => &self.motion,
            Service::Posture => &self.posture,
        }
    }

    /// A command that moves the robot: refused after a fault; an error
    /// stops the motion and is classified (see the type's docs).
    fn command(
        &mut self,
        service: Service,
        method: &str,
        args: &[Value],
        timeout: Duration,
    ) -> Result<Value, ExecError> {
        if let Some(f) = &self.fault {
            return Err(ExecError::Stopped(Box::new(f.clone())));
        }
        let result = self.proxy(service).call_with_timeout(method, args, timeout);
        result.map_err(|e| self.on_motion_error(service, method, e))
    }

    /// `stopMove`, then `killMove` when `stopMove` fails; errors when neither answers.
    fn stop_motion(&self) -> Result<(), ExecError> {
        let t = self.stop_timeout();
        match self.motion.call_with_timeout("stopMove", &[], t) {
            Ok(_) => Ok(()),
            Err(_) => self
                .motion
                .call_with_timeout("killMove", &[], t)
                .map(|_| ())
                .map_err(exec_err),
        }
    }

    /// Whether the robot lies on the ground (`getPostureFamily`); false when
    /// that cannot be read.
    fn lying(&self) -> bool {
        self.posture
            .call_with_timeout("getPostureFamily", &[], self.stop_timeout())
            .ok()
            .and_then(|v| v.as_str().map(|s| FALLEN_FAMILIES.contains(&s)))
            .unwrap_or(false)
    }

    /// Marks the fault and returns [`ExecError::Stopped`] with it.
    fn fail(&mut self, cause: ExecError) -> ExecError {
        tracing::warn!("NAOqi executor stopped the robot: {cause}");
        self.posture_now = None;
        self.fault = Some(cause.clone());
        ExecError::Stopped(Box::new(cause))
    }

    fn on_motion_error(&mut self, service: Service, method: &str, e: QiError) -> ExecError {
        let target = format!(
            "{}.{method}",
            match service {
                Service::Motion => "ALMotion",
                Service::Posture => "ALRobotPosture",
            }
        );
        let lost =
            e.is_disconnect() || matches!(e, QiError::Timeout { .. } | QiError::Canceled { .. });
        let says_fall = e.to_string().to_ascii_lowercase().contains("fall");
        let stopped = self.stop_motion();
        if lost {
            return self.fail(exec_err(e));
        }
        if says_fall || self.lying() {
            return self.fail(ExecError::fall_from(target, e));
        }
        if let Err(s) = stopped {
            return self.fail(ExecError::communication_from(
                format!("{target} failed and the motion could not be stopped ({s})"),
                e,
            ));
        }
        // refused (collision protection, a joint refused): back to standing
        self.posture_now = None;
        match self.go_to_posture_raw("StandInit") {
            Ok(true) => ExecError::other_from(
                format!("{target} refused; the motion was stopped and the robot stands again"),
                e,
            ),
            Ok(false) => self.fail(ExecError::fall_from(
                format!("{target} refused and the robot could not stand again"),
                e,
            )),
            Err(s) => self.fail(ExecError::communication_from(
                format!("{target} refused and standing again failed ({s})"),
                e,
            )),
        }
    }

    /// `goToPosture(name, posture_speed)` without the fault handling.
    fn go_to_posture_raw(&self, name: &str) -> Result<bool, ExecError> {
        let ok = self
            .posture
            .call_with_timeout(
                "goToPosture",
                &[
                    Value::str(name),
                    Value::Float(self.config.posture_speed as f32),
                ],
                self.timeout(10.0),
            )
            .map_err(exec_err)?;
        Ok(ok.as_bool() == Some(true))
    }

    /// `wakeUp` and the first stand, once; the odometry is anchored again
    /// so that the standing robot is at the start pose.
    pub fn wake(&mut self) -> Result<(), ExecError> {
        if self.awake {
            return Ok(());
        }
        self.awake = true;
        self.command(Service::Motion, "wakeUp", &[], self.timeout(10.0))?;
        self.stand()?;
        self.odometry = NaoqiOdometry::anchor(self.motion.clone(), self.model.clone(), self.start)
            .map_err(|e| self.fail(e))?;
        Ok(())
    }

    /// `goToPosture("StandInit", posture_speed)`; a posture that cannot be
    /// reached is a fall (a fault).
    pub fn stand(&mut self) -> Result<(), ExecError> {
        let ok = self.command(
            Service::Posture,
            "goToPosture",
            &[
                Value::str("StandInit"),
                Value::Float(self.config.posture_speed as f32),
            ],
            self.timeout(10.0),
        )?;
        if ok.as_bool() != Some(true) {
            return Err(self.fail(ExecError::fall(
                "ALRobotPosture.goToPosture(StandInit) failed",
            )));
        }
        Ok(())
    }

    /// Ends the run on the robot, once: when
    /// [`NaoqiConfig::safe_posture_at_end`] and the robot was woken,
    /// `goToPosture("Crouch")` then `rest()` (after a fall only `rest()`;
    /// after a lost connection or a timeout nothing is sent when the robot
    /// does not answer `robotIsWakeUp` within [`NaoqiConfig::stop_timeout_s`]).
    /// Errors name what could not be done.
    pub fn finish(&mut self) -> Result<(), ExecError> {
        if self.finished {
            return Ok(());
        }
        self.finished = true;
        if !self.config.safe_posture_at_end || !self.awake {
            return Ok(());
        }
        let t = self.stop_timeout();
        if self.fault.is_some() {
            self.motion
                .call_with_timeout("robotIsWakeUp", &[], t)
                .map_err(|e| {
                    ExecError::communication_from(
                        "the robot does not answer, not set to a safe posture",
                        e,
                    )
                })?;
        }
        let fell = matches!(self.fault, Some(ExecError::Fall { .. })) || self.lying();
        if !fell {
            match self.go_to_posture_raw("Crouch") {
                Ok(true) => {}
                Ok(false) => tracing::warn!("goToPosture(Crouch) failed; resting anyway"),
                Err(e) => tracing::warn!("goToPosture(Crouch): {e}; resting anyway"),
            }
        }
        self.motion
            .call_with_timeout("rest", &[], self.timeout(10.0))
            .map_err(|e| ExecError::communication_from("ALMotion.rest failed", e))?;
        Ok(())
    }

    /// The feet pose now; a lost connection is a fault.
    fn feet_now(&mut self) -> Result<FeetPose, ExecError> {
        match self.odometry.feet() {
            Ok(f) => Ok(f),
            Err(e @ (ExecError::Communication { .. } | ExecError::Timeout { .. })) => {
                let _ = self.stop_motion();
                Err(self.fail(e))
            }
            Err(e) => Err(e),
        }
    }

    /// `angleInterpolation(names, angles, times, true)`; `angles[j]` and
    /// `times[j]` are joint `j`'s keyframes (times from the call, > 0,
    /// increasing). Every angle is checked against the model's limits
    /// first; `what` names the motion in errors.
    fn interpolate(
        &mut self,
        what: &str,
        names: &[&str],
        angles: Vec<Vec<f64>>,
        times: Vec<Vec<f64>>,
    ) -> Result<f64, ExecError> {
        for (name, a) in names.iter().zip(&angles) {
            let Some(j) = self.model.robot.joint_index(name) else {
                return Err(ExecError::invalid_request(format!(
                    "{what}: joint {name} is not in the model"
                )));
            };
            let l = self.model.robot.joint_limits(j);
            let (lo, hi) = (l.lower, l.upper);
            if let Some((k, v)) = a
                .iter()
                .enumerate()
                .find(|(_, v)| !(v.is_finite() && l.contains(**v, nbv_kin::LIMIT_TOLERANCE)))
            {
                return Err(ExecError::invalid_request(format!(
                    "{what}: joint {name} at {v:.6} rad (keyframe {k}) is outside its limits [{lo:.6}, {hi:.6}]; nothing was sent"
                )));
            }
        }
        let duration = times
            .iter()
            .filter_map(|t| t.last())
            .fold(0.0f64, |a, b| a.max(*b));
        let args = [
            Value::List(names.iter().map(|n| Value::str(*n)).collect()),
            Value::List(angles.into_iter().map(f32s).collect()),
            Value::List(times.into_iter().map(f32s).collect()),
            Value::Bool(true),
        ];
        self.command(
            Service::Motion,
            "angleInterpolation",
            &args,
            self.timeout(duration),
        )?;
        self.clock += duration;
        Ok(duration)
    }

    /// Moves the head to (yaw, pitch) at the sweep's `head_speed`.
    fn head_to(&mut self, from: (f64, f64), yaw: f64, pitch: f64) -> Result<(), ExecError> {
        let t = ((yaw - from.0).abs().max((pitch - from.1).abs()) / self.config.sweep.head_speed)
            .max(0.05);
        self.interpolate(
            "head sweep",
            &["HeadYaw", "HeadPitch"],
            vec![vec![yaw], vec![pitch]],
            vec![vec![t], vec![t]],
        )?;
        Ok(())
    }

    fn capture(
        &mut self,
        config: &Configuration,
        sink: &mut dyn FnMut(DepthFrame),
    ) -> Result<(), ExecError> {
        let pose = self
            .model
            .camera_pose(config, &mut self.ws)
            .map_err(ExecError::from)?;
        let (image, intrinsics) = self.depth.capture()?;
        self.frame_configs.push(config.clone());
        sink(DepthFrame {
            image,
            intrinsics,
            pose,
            stamp: self.clock,
        });
        Ok(())
    }

    /// Plays a primitive's samples (forward, or backward to standing).
    fn play(&mut self, prim: &MovementPrimitive, reverse: bool) -> Result<f64, ExecError> {
        let n = prim.samples.len();
        if n < 2 {
            return Ok(0.0);
        }
        let dt = prim.duration / (n - 1) as f64;
        let order: Vec<usize> = if reverse {
            (0..n - 1).rev().collect()
        } else {
            (1..n).collect()
        };
        let names: Vec<String> = self.library.joint_names.clone();
        let mut angles = vec![Vec::with_capacity(n - 1); names.len()];
        for &k in &order {
            for (j, a) in angles.iter_mut().enumerate() {
                a.push(prim.samples[k].get(j).copied().ok_or_else(|| {
                    ExecError::invalid_request(format!(
                        "primitive {:?} sample {k} lacks joint {j}",
                        prim.id
                    ))
                })?);
            }
        }
        let times: Vec<f64> = (1..n).map(|k| k as f64 * dt).collect();
        let name_refs: Vec<&str> = names.iter().map(String::as_str).collect();
        let what = format!(
            "primitive {:?}{}",
            prim.id,
            if reverse { " (back to standing)" } else { "" }
        );
        self.interpolate(&what, &name_refs, angles, vec![times; names.len()])
    }

    fn walk(&mut self, plan: &NaoPlan) -> Result<(f64, usize), ExecError> {
        if plan.footsteps.steps.is_empty() {
            return Ok((0.0, 0));
        }
        let feet = self.feet_now()?;
        let done = self.send_walk(plan, feet)?;
        self.walks.push(WalkRecord {
            from: feet,
            to: plan.feet_goal,
            steps: plan
                .footsteps
                .steps
                .iter()
                .map(|s| (matches!(s.leg, Leg::Left), s.pose))
                .collect(),
        });
        Ok(done)
    }

    /// Sends the walk of `plan` from `feet` (see [`WalkMode`]) and waits
    /// for it; returns the robot time and the steps.
    fn send_walk(&mut self, plan: &NaoPlan, feet: FeetPose) -> Result<(f64, usize), ExecError> {
        let steps = &plan.footsteps.steps;
        match self.config.walk {
            WalkMode::FootSteps => {
                let (l0, r0) = self.model.standing_soles();
                let mut left = feet.compose(&FeetPose::from_isometry(&l0));
                let mut right = feet.compose(&FeetPose::from_isometry(&r0));
                let mut legs = Vec::with_capacity(steps.len());
                let mut rel = Vec::with_capacity(steps.len());
                for s in steps {
                    let (leg, support) = match s.leg {
                        Leg::Left => ("LLeg", right),
                        Leg::Right => ("RLeg", left),
                    };
                    let r = support.relative(&s.pose);
                    legs.push(Value::str(leg));
                    rel.push(f32s([r.x, r.y, r.theta]));
                    match s.leg {
                        Leg::Left => left = s.pose,
                        Leg::Right => right = s.pose,
                    }
                }
                let d = self.config.step_duration;
                let times = f32s((1..=steps.len()).map(|k| k as f64 * d));
                let total = steps.len() as f64 * d;
                let to = self.timeout(total);
                self.command(
                    Service::Motion,
                    "setFootSteps",
                    &[
                        Value::List(legs),
                        Value::List(rel),
                        times,
                        Value::Bool(true),
                    ],
                    to,
                )?;
                self.command(Service::Motion, "waitUntilMoveIsFinished", &[], to)?;
                self.clock += total;
                // The walked footsteps as commanded (the robot's belief of
                // where it walked), the body swept along their midpoints.
                let (mids, _) = crate::walk::midpoints(&self.model, feet, &plan.footsteps, |p| p);
                let limits = self.reach.walk_clearance.unwrap_or_default();
                crate::known_free::walked_poses(feet, &mids[1..], &limits, &mut self.swept);
                Ok((total, steps.len()))
            }
            WalkMode::MoveTo => {
                let r = feet.relative(&plan.feet_goal);
                let total = steps.len() as f64 * self.config.step_duration;
                let to = self.timeout(total);
                self.command(
                    Service::Motion,
                    "moveTo",
                    &[
                        Value::Float(r.x as f32),
                        Value::Float(r.y as f32),
                        Value::Float(r.theta as f32),
                    ],
                    to,
                )?;
                self.clock += total;
                Ok((total, steps.len()))
            }
        }
    }

    /// The observation sweep at the final posture of `prim` (feet `feet`).
    fn sweep_at(
        &mut self,
        prim: &MovementPrimitive,
        feet: FeetPose,
        sink: &mut dyn FnMut(DepthFrame),
    ) -> Result<(), ExecError> {
        let (Some(q_end), Some(base_end)) = (prim.samples.last(), prim.base_in_feet.last()) else {
            return Err(ExecError::invalid_request(format!(
                "primitive {:?} has no samples",
                prim.id
            )));
        };
        let (q_end, base_end) = (q_end.clone(), *base_end);
        let (hy, hp) = (self.model.joints.head_yaw, self.model.joints.head_pitch);
        let yaw = q_end[hy];
        let p0 = q_end[hp];
        let (lo, hi) = crate::head_pitch_limits(yaw);
        let mut last = (yaw, p0);
        for off in self.config.sweep.observe_pitch_offsets.clone() {
            let p = (p0 + off).clamp(lo, hi);
            self.head_to(last, yaw, p)?;
            last = (yaw, p);
            let mut q = q_end.clone();
            q[hp] = p;
            let c = Configuration {
                base: feet.to_isometry() * base_end,
                q,
            };
            self.capture(&c, sink)?;
        }
        self.head_to(last, yaw, p0)
    }
}

impl<D: DepthSource> crate::log::BodyLog for NaoqiExecutor<D> {
    fn clock(&self) -> f64 {
        self.clock
    }

    fn frame_configurations(&self) -> &[Configuration] {
        &self.frame_configs
    }

    fn walks(&self) -> &[WalkRecord] {
        &self.walks
    }
}

impl<D: DepthSource> Drop for NaoqiExecutor<D> {
    /// Sets the robot to the safe posture when [`NaoqiExecutor::finish`] was
    /// not called (errors are logged).
    fn drop(&mut self) {
        if let Err(e) = self.finish() {
            tracing::warn!("NAOqi executor: {e}");
        }
    }
}

impl<M: VolumeMap + ?Sized, D: DepthSource> MotionExecutor<M> for NaoqiExecutor<D> {
    type Plan = NaoPlan;

    fn initial_scan(&mut self, sink: &mut dyn FnMut(DepthFrame)) -> Result<f64, ExecError> {
        let t0 = self.clock;
        if self.awake {
            self.stand()?;
        } else {
            self.wake()?;
        }
        let feet = self.feet_now()?;
        let standing = self.model.standing();
        let (hy, hp) = (self.model.joints.head_yaw, self.model.joints.head_pitch);
        let mut last = (0.0, 0.0);
        for (yaw, p) in self.config.sweep.scan_order() {
            self.head_to(last, yaw, p)?;
            last = (yaw, p);
            let mut q = standing.q.clone();
            q[hy] = yaw;
            q[hp] = p;
            let c = Configuration {
                base: feet.to_isometry() * standing.base,
                q,
            };
            self.capture(&c, sink)?;
        }
        self.head_to(last, 0.0, 0.0)?;
        Ok(self.clock - t0)
    }

    fn plan(
        &mut self,
        ctx: &PlanningContext<'_, M>,
        candidate: &Candidate,
    ) -> Result<PlanAttempt<NaoPlan>, ExecError> {
        self.reach.plan(ctx, candidate).map_err(ExecError::from)
    }

    fn execute(&mut self, plan: &NaoPlan) -> Result<ExecutionReport, ExecError> {
        let prim = self.library.get(plan.primitive).cloned().ok_or_else(|| {
            ExecError::invalid_request(format!(
                "primitive {:?} is not in the library",
                plan.primitive
            ))
        })?;
        self.wake()?;
        if let Some((p, _)) = self.posture_now.take() {
            // still leaning from an unobserved primitive: back to standing first
            self.play(&p, true)?;
        }
        let (walk_s, steps) = self.walk(plan)?;
        let feet = self.feet_now()?;
        let primitive_s = self.play(&prim, false)?;
        self.posture_now = Some((prim, feet));
        Ok(ExecutionReport {
            walk_s,
            primitive_s,
            steps,
        })
    }

    fn observe(&mut self, sink: &mut dyn FnMut(DepthFrame)) -> Result<f64, ExecError> {
        self.wake()?;
        let t0 = self.clock;
        let standing = self.model.standing();
        let (prim, feet) = match self.posture_now.take() {
            Some(p) => p,
            None => {
                let feet = self.feet_now()?;
                let mut p =
                    MovementPrimitive::clone(self.library.standard.first().ok_or_else(|| {
                        ExecError::invalid_request("the library has no standard primitive")
                    })?);
                p.samples = vec![standing.q.clone()];
                p.base_in_feet = vec![standing.base];
                p.duration = 0.0;
                (p, feet)
            }
        };
        let swept = self.sweep_at(&prim, feet, sink);
        if let Err(e @ ExecError::Stopped(_)) = swept {
            return Err(e);
        }
        // back to standing, also when the sweep failed (a depth frame, a
        // refused head move): the robot must not walk leaning
        self.play(&prim, true)?;
        swept?;
        Ok(self.clock - t0)
    }

    fn feet_pose(&self) -> Result<FeetPose, ExecError> {
        self.odometry.feet()
    }

    /// The body's collision shapes at standing (the robot stands whenever
    /// the planner asks), each a box in the feet frame, at the odometry
    /// feet pose; none when the odometry cannot be read (the planner then
    /// sees the map as it is, and the next call to the robot reports the
    /// error).
    fn body_regions(&self) -> Vec<FreeRegion> {
        match self.odometry.feet() {
            Ok(f) => self.body.iter().map(|b| b.at(&f)).collect(),
            Err(_) => Vec::new(),
        }
    }

    /// The walking body's hull at the odometry feet pose and along every
    /// footstep walk that finished ([`WalkMode::FootSteps`]; a `moveTo`
    /// walk's path is ALMotion's own, so only where it ended counts), and
    /// the start clearance ([`NaoqiConfig::start_clearance`]) at the start.
    fn blind_regions(&self) -> Vec<FreeRegion> {
        let mut out = Vec::with_capacity(self.swept.len() + 2);
        if let Ok(f) = self.odometry.feet() {
            out.extend(crate::known_free::swept_regions(&self.hull, &[f]));
        }
        out.extend(crate::known_free::swept_regions(&self.hull, &self.swept));
        out.extend(crate::known_free::start_region(
            &self.start,
            self.config.start_clearance,
            crate::sim_executor::START_CLEARANCE_TOP,
        ));
        out
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn config_defaults_match_the_simulated_nao() {
        let q = NaoqiConfig::default();
        let s = crate::sim_executor::SimNaoConfig::default();
        assert_eq!(q.start_clearance, s.start_clearance);
        assert_eq!(q.start_clearance, 0.6);
        assert_eq!(q.sweep, s.sweep);
        q.validate().unwrap();
    }

    #[test]
    fn config_validation_names_the_bad_field() {
        let cases: Vec<(NaoqiConfig, &str)> = vec![
            (
                NaoqiConfig {
                    start_clearance: -0.1,
                    ..NaoqiConfig::default()
                },
                "start_clearance",
            ),
            (
                NaoqiConfig {
                    start_clearance: f64::NAN,
                    ..NaoqiConfig::default()
                },
                "start_clearance",
            ),
            (
                NaoqiConfig {
                    start_clearance: f64::INFINITY,
                    ..NaoqiConfig::default()
                },
                "start_clearance",
            ),
            (
                NaoqiConfig {
                    posture_speed: 1.5,
                    ..NaoqiConfig::default()
                },
                "posture_speed",
            ),
            (
                NaoqiConfig {
                    step_duration: 0.0,
                    ..NaoqiConfig::default()
                },
                "step_duration",
            ),
        ];
        for (c, field) in cases {
            match c.validate() {
                Err(ExecError::InvalidRequest { what, source: None }) => {
                    assert!(what.contains(field), "{what}")
                }
                other => panic!("{field}: {other:?}"),
            }
        }
    }
}
