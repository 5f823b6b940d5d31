//! The simulated NAO: a [`MotionExecutor`] that walks, leans and looks in an
//! `nbv_sim::World` (Section III-E's WalkTo, ExecuteMovPrimitive,
//! Observation and InitialScan, Section IV's set-up).
//!
//! - **InitialScan**: standing at the start pose, the head pans and tilts over
//!   a grid of (yaw, pitch) values, capturing one frame at each.
//! - **WalkTo**: the footstep plan is followed step by step; each step moves
//!   one foot (with optional Gaussian placement noise). With the
//!   reachability's whole-body check on, the walking body (the standing
//!   posture and both extremes of the arm swing,
//!   [`crate::walk::WalkClearance::postures`]) is checked against the true
//!   scene at the poses that check tested (the feet midpoints interpolated
//!   between steps); without it, the standing body at every step.
//! - **ExecuteMovPrimitive**: the primitive's joint samples are played with
//!   the feet at the reached pose; every sample is checked against the true
//!   scene. A contact stops the robot with [`ExecError::Contact`], which the
//!   planner records.
//! - **Observation**: from the primitive's final posture the head sweeps up
//!   and down (offsets of HeadPitch within its yaw-dependent limits), one
//!   frame per offset; then the primitive is played back to standing.
//!
//! Depth frames are rendered by ray casting the scene and the robot's own
//! posed collision shapes; pixels that see the robot are set to a depth
//! below the sensor's `min_range` (which the map ignores) before the frame is
//! handed over, so the robot never enters its own map and never carves.
//! A surface closer than the sensor's `min_range` is reported with its true
//! (too small) depth rather than as 0, which the map ignores: so a 0 pixel
//! always means "nothing within `max_range`", and the map may carve free
//! space along it (`nbv_tsdf::TsdfConfig::carve_no_return`). A real Xtion
//! reports both as 0; enable that carving on a real robot only where no
//! return means open space.
//! - **Known free** ([`crate::known_free`]): the body's collision shapes at
//!   standing where the feet are now (free whatever the map holds), and the
//!   walking body's hull where the feet are now, at every pose a walk passed
//!   through without a contact, and the start clearance
//!   ([`SimNaoConfig::start_clearance`]) at the start pose (unknown counts as
//!   empty there, observed obstacles still count).
//!
//! Frames are stamped with the ground-truth sensor pose (optionally noisy,
//! see [`SimNaoConfig::pose_noise`]).
//!
//! Robot time is accounted so that the report has Table II's WalkTo and
//! ExecuteMovPrimitive + Observation rows: a step takes
//! [`SimNaoConfig::step_duration`], a primitive its duration, a head sweep
//! its angular travel over [`HeadSweep::head_speed`] plus one frame
//! period per captured frame.

use crate::known_free::BodyHull;
use crate::library::{MovementPrimitive, PrimitiveLibrary};
pub use crate::log::WalkRecord;
use crate::model::NaoModel;
use crate::reach::{NaoPlan, NaoReachability};
use crate::sweep::HeadSweep;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use nbv_core::PrimitiveId;
use nbv_core::{
    CameraIntrinsics, Candidate, DepthFrame, ExecError, ExecutionReport, FeetPose, FreeRegion,
    MotionExecutor, PlanAttempt, PlanningContext, VolumeMap,
};
use nbv_kin::{Configuration, KinWorkspace, PosedShape};
use nbv_sim::{DepthNoise, World};
use rand::SeedableRng;
use rand_chacha::ChaCha12Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Configuration of [`SimulatedNao`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimNaoConfig {
    /// Intrinsics of the rendered depth frames (default: the Xtion at 640 x 480).
    pub capture: CameraIntrinsics,
    /// Depth noise coefficient c of sigma_z = c z^2, 1/m (default 1.425e-3; 0 = no noise).
    pub noise_coeff: f64,
    /// Seed of every random draw (depth noise, placement noise) (default 0).
    pub seed: u64,
    /// Duration of one footstep, seconds (default 1.0, a cautious NAO step;
    /// this project's choice: the paper gives walk times only, about 1.5 min
    /// a walk on average, Table II's 86.6 s and 93.4 s).
    pub step_duration: f64,
    /// Standard deviation of the footstep placement noise, metres (default 0).
    pub placement_noise: f64,
    /// Standard deviation of the heading noise per footstep, rad (default 0).
    pub heading_noise: f64,
    /// InitialScan and Observation head angles and speed (defaults of [`HeadSweep`]).
    pub sweep: HeadSweep,
    /// Time per captured frame, seconds (default 0.5: the robot pauses for KinFu).
    pub frame_period: f64,
    /// Standard deviation of the sensor-pose noise handed to the map, metres
    /// and radians (default 0: motion-capture accuracy is assumed perfect).
    pub pose_noise: f64,
    /// Radius of the vertical cylinder around the *start* feet pose where
    /// unknown space counts as free (observed obstacles still count),
    /// metres (default [`START_CLEARANCE`], 0.6; 0 = none). It is an assumption about
    /// the start, made because nothing can observe it: the head camera does
    /// not see the floor within about half a metre of its own feet, and the
    /// robot has not walked there (see [`crate::known_free`]). It stays at
    /// the start pose; it does not follow the robot.
    #[serde(default = "default_start_clearance")]
    pub start_clearance: f64,
}

/// Default of [`SimNaoConfig::start_clearance`] and
/// `NaoqiConfig::start_clearance`, metres.
pub const START_CLEARANCE: f64 = 0.6;

/// Top of the start clearance, metres (above every map's `z_max`: the
/// space above the head is not seen from below either).
pub const START_CLEARANCE_TOP: f64 = 3.0;

fn default_start_clearance() -> f64 {
    START_CLEARANCE
}

impl Default for SimNaoConfig {
    fn default() -> Self {
        Self {
            capture: CameraIntrinsics::xtion(),
            noise_coeff: 1.425e-3,
            seed: 0,
            step_duration: 1.0,
            placement_noise: 0.0,
            heading_noise: 0.0,
            sweep: HeadSweep::default(),
            frame_period: 0.5,
            pose_noise: 0.0,
            start_clearance: START_CLEARANCE,
        }
    }
}

/// A plan of the simulated NAO (the NAO's reachability proof) plus what it
/// was made from, kept so that pictures can show it.
pub type SimPlan = NaoPlan;

/// The simulated NAO in a simulated world.
pub struct SimulatedNao {
    model: Arc<NaoModel>,
    library: Arc<PrimitiveLibrary>,
    reach: NaoReachability,
    world: Arc<World>,
    config: SimNaoConfig,
    feet: FeetPose,
    /// ChaCha12, the algorithm of `rand`'s `StdRng` (the same stream for
    /// the same seed), named so that its position can be saved.
    rng: ChaCha12Rng,
    clock: f64,
    ws: KinWorkspace,
    kin_shapes: Vec<PosedShape>,
    sim_shapes: Vec<nbv_sim::PosedShape>,
    /// Final posture of the last executed primitive (world base pose, q),
    /// observed from by `observe`.
    posture: Option<(Configuration, f64, PrimitiveId)>,
    /// Whole-body configuration of every depth frame captured, in order.
    frame_configs: Vec<Configuration>,
    walks: Vec<WalkRecord>,
    /// Where the robot started (the start clearance stays there).
    start: FeetPose,
    /// The body's collision shapes at standing, boxes in the feet frame.
    body: Vec<BodyHull>,
    /// The walking body's hull in the feet frame.
    hull: BodyHull,
    /// Every feet pose a walk passed through without a contact.
    swept: Vec<FeetPose>,
}

impl std::fmt::Debug for SimulatedNao {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SimulatedNao")
            .field("feet", &self.feet)
            .field("clock", &self.clock)
            .finish()
    }
}

fn exec_err(e: impl std::error::Error + Send + Sync + 'static) -> ExecError {
    ExecError::other_from("", e)
}

/// `e` with the motion it happened in (`primitive P sample k`, ...) in front
/// (of an [`ExecError::Other`] or [`ExecError::InvalidRequest`]; others as
/// they are).
fn in_motion(e: ExecError, what: &str) -> ExecError {
    match e {
        e @ (ExecError::Other { .. } | ExecError::InvalidRequest { .. }) => e.in_context(what),
        e => e,
    }
}

impl SimulatedNao {
    /// A simulated NAO standing at `start` in `world`, planning with `reach`
    /// (which owns the primitive library it checks) and playing primitives
    /// of `library`. Errors when the config has non-finite or negative values
    /// or the start pose is not finite.
    pub fn new(
        model: Arc<NaoModel>,
        library: Arc<PrimitiveLibrary>,
        reach: NaoReachability,
        world: Arc<World>,
        start: FeetPose,
        config: SimNaoConfig,
    ) -> Result<Self, ExecError> {
        start
            .validate()
            .map_err(|e| ExecError::invalid_request_from("start pose", e))?;
        config
            .capture
            .validate()
            .map_err(|e| ExecError::invalid_request_from("capture intrinsics", e))?;
        for (what, v) in [
            ("noise_coeff", config.noise_coeff),
            ("step_duration", config.step_duration),
            ("placement_noise", config.placement_noise),
            ("heading_noise", config.heading_noise),
            ("frame_period", config.frame_period),
            ("pose_noise", config.pose_noise),
            ("start_clearance", config.start_clearance),
        ] {
            if !v.is_finite() || v < 0.0 {
                return Err(ExecError::invalid_request(format!(
                    "{what} must be finite and >= 0, got {v}"
                )));
            }
        }
        if !config.sweep.head_speed.is_finite() || config.sweep.head_speed <= 0.0 {
            return Err(ExecError::invalid_request(format!(
                "head_speed must be > 0, got {}",
                config.sweep.head_speed
            )));
        }
        let rng = ChaCha12Rng::seed_from_u64(config.seed);
        let hull = BodyHull::walking(&model, reach.walk_clearance.as_ref()).map_err(exec_err)?;
        let body = BodyHull::shapes(&model, &model.standing()).map_err(exec_err)?;
        Ok(Self {
            model,
            library,
            reach,
            world,
            config,
            feet: start,
            rng,
            clock: 0.0,
            ws: KinWorkspace::default(),
            kin_shapes: Vec::new(),
            sim_shapes: Vec::new(),
            posture: None,
            frame_configs: Vec::new(),
            walks: Vec::new(),
            start,
            body,
            hull,
            swept: Vec::new(),
        })
    }

    /// Robot time elapsed, seconds.
    pub fn clock(&self) -> f64 {
        self.clock
    }

    /// The walks executed so far, in order.
    pub fn walks(&self) -> &[WalkRecord] {
        &self.walks
    }

    /// The reachability checker.
    pub fn reachability(&self) -> &NaoReachability {
        &self.reach
    }

    /// The true feet pose now.
    pub fn true_feet(&self) -> FeetPose {
        self.feet
    }

    /// The whole-body configuration (base in the world, joint angles) of
    /// every depth frame captured so far, in capture order (for run
    /// recordings: the link frames of each frame).
    pub fn frame_configurations(&self) -> &[Configuration] {
        &self.frame_configs
    }

    /// Poses the body's collision shapes for `config` (base in the world);
    /// a joint outside its limits is an
    /// [`ExecError::InvalidRequest`] naming the joint (callers add the motion).
    fn pose_body(&mut self, config: &Configuration) -> Result<(), ExecError> {
        self.model
            .posed_shapes(config, &mut self.ws, &mut self.kin_shapes)
            .map_err(exec_err)?;
        self.sim_shapes.clear();
        self.sim_shapes
            .extend(self.kin_shapes.iter().map(|s| (s.pose, s.shape.clone())));
        Ok(())
    }

    /// Checks the posed body against the true scene.
    fn check_contact(&self, what: &str) -> Result<(), ExecError> {
        match self.world.try_first_contact(&self.sim_shapes) {
            Ok(None) => Ok(()),
            Ok(Some(c)) => {
                let link = self
                    .kin_shapes
                    .get(c.shape)
                    .and_then(|s| self.model.robot.link_names().get(s.link))
                    .map(String::as_str)
                    .unwrap_or("?");
                Err(ExecError::Contact {
                    what: format!("{what}: link {link} touches '{}'", c.object),
                })
            }
            Err(e) => Err(exec_err(e)),
        }
    }

    /// A configuration in the world: the feet frame at `feet`, the torso at
    /// `base_in_feet`, joints `q`.
    fn world_config(feet: &FeetPose, base_in_feet: &Isometry3<f64>, q: &[f64]) -> Configuration {
        Configuration {
            base: feet.to_isometry() * base_in_feet,
            q: q.to_vec(),
        }
    }

    /// Renders one frame from `config` and hands it to `sink`.
    fn capture(
        &mut self,
        config: &Configuration,
        sink: &mut dyn FnMut(DepthFrame),
    ) -> Result<(), ExecError> {
        let cam = self
            .model
            .camera_pose(config, &mut self.ws)
            .map_err(exec_err)?;
        self.frame_configs.push(config.clone());
        self.pose_body(config)?;
        let noise = (self.config.noise_coeff > 0.0)
            .then(|| DepthNoise::from_rng(&mut self.rng, self.config.noise_coeff));
        // Rendered without the near limit: a surface closer than the sensor's
        // `min_range` keeps its (too small) depth, which the map ignores, so
        // that "no return" (0) always means "nothing within max_range".
        let render = CameraIntrinsics {
            min_range: 0.0,
            ..self.config.capture
        };
        // The sensor's own housing encloses the optical frame: it is never in
        // its own image, so it is left out of the rendered body.
        let camera_link = self.model.links.camera;
        let visible: Vec<nbv_sim::PosedShape> = self
            .kin_shapes
            .iter()
            .filter(|s| s.link != camera_link)
            .map(|s| (s.pose, s.shape.clone()))
            .collect();
        let (mut image, mask) = self
            .world
            .render_depth(&cam, &render, &visible, noise)
            .map_err(exec_err)?;
        // Pixels that see the robot are marked "too close" (a depth below
        // min_range, which the map ignores), not "no return": a no-return
        // pixel may carve free space through the robot into the scene.
        let masked = (self.config.capture.min_range * 0.5) as f32;
        for (d, m) in image.data.iter_mut().zip(&mask) {
            if *m {
                *d = masked;
            }
        }
        let pose = if self.config.pose_noise > 0.0 {
            let n = Normal::new(0.0, self.config.pose_noise).map_err(exec_err)?;
            let t = Vector3::new(
                n.sample(&mut self.rng),
                n.sample(&mut self.rng),
                n.sample(&mut self.rng),
            );
            let r = Vector3::new(
                n.sample(&mut self.rng),
                n.sample(&mut self.rng),
                n.sample(&mut self.rng),
            );
            Isometry3::from_parts(Translation3::from(t), UnitQuaternion::from_scaled_axis(r)) * cam
        } else {
            cam
        };
        self.clock += self.config.frame_period;
        sink(DepthFrame {
            image,
            intrinsics: self.config.capture,
            pose,
            stamp: self.clock,
        });
        Ok(())
    }

    fn primitive(&self, plan: &NaoPlan) -> Result<&MovementPrimitive, ExecError> {
        self.library.get(plan.primitive).ok_or_else(|| {
            ExecError::invalid_request(format!(
                "primitive {:?} is not in the library",
                plan.primitive
            ))
        })
    }

    /// Plays the footsteps; returns the robot time.
    fn walk(&mut self, plan: &NaoPlan) -> Result<(f64, usize), ExecError> {
        // With the whole-body check on, the robot walks the postures and
        // poses the check tested; without it, the standing posture at each
        // step (what the paper's planner vouches for).
        let checked = self.reach.walk_clearance;
        let walking = checked.unwrap_or_default();
        let postures = match checked {
            Some(w) => w.postures(&self.model),
            None => vec![self.model.standing()],
        };
        let start = self.feet;
        let place = Normal::new(0.0, self.config.placement_noise.max(1e-300)).map_err(exec_err)?;
        let turn = Normal::new(0.0, self.config.heading_noise.max(1e-300)).map_err(exec_err)?;
        let (pn, hn) = (self.config.placement_noise, self.config.heading_noise);
        let rng = &mut self.rng;
        let (mids, steps) = crate::walk::midpoints(&self.model, start, &plan.footsteps, |mut p| {
            if pn > 0.0 {
                p.x += place.sample(rng);
                p.y += place.sample(rng);
            }
            if hn > 0.0 {
                p.theta += turn.sample(rng);
            }
            p
        });
        let mut record = WalkRecord {
            from: start,
            to: start,
            steps: Vec::new(),
        };
        let mut t = 0.0;
        let mut poses = Vec::new();
        for (k, pair) in mids.windows(2).enumerate() {
            record.steps.push(steps[k]);
            t += self.config.step_duration;
            // The poses the body passes through (the whole-body check's);
            // without that check only the step's end is tested.
            crate::walk::interpolate(
                &pair[0],
                &pair[1],
                walking.max_translation,
                walking.max_rotation,
                &mut poses,
            );
            let tested = if checked.is_some() {
                0
            } else {
                poses.len() - 1
            };
            for (n, feet) in poses.iter().enumerate().skip(tested) {
                self.feet = *feet;
                for p in &postures {
                    let c = Self::world_config(feet, &p.base, &p.q);
                    self.pose_body(&c)?;
                    if let Err(e) = self.check_contact("walking") {
                        self.clock += t;
                        record.to = self.feet;
                        self.walks.push(record);
                        // The poses tested before the contact were swept clear.
                        if checked.is_some() {
                            self.swept.extend_from_slice(&poses[..n]);
                        }
                        return Err(e);
                    }
                }
            }
            self.swept.extend_from_slice(&poses);
            self.feet = pair[1];
        }
        // The footstep planner stops within its goal tolerance; the robot
        // stands where its feet are.
        record.to = self.feet;
        self.walks.push(record);
        Ok((t, plan.footsteps.steps.len()))
    }
}

impl crate::log::BodyLog for SimulatedNao {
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

/// Where the random draws of a [`SimulatedNao`] stand: the ChaCha12
/// generator's seed, stream and word position (`rand_chacha`'s own
/// accessors), enough to go on with the same draws.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RngState {
    /// The 32-byte seed.
    pub seed: [u8; 32],
    /// The stream number.
    pub stream: u64,
    /// The position in the stream, 32-bit words (as decimal text: JSON
    /// numbers do not hold 128 bits).
    pub word_pos: String,
}

/// What a [`SimulatedNao`] carries from one planner iteration to the next
/// (see [`SimulatedNao::state`]): saved with the planner's state and the
/// map, it lets a new robot built like this one go on exactly as this one
/// would (same draws of noise, same clock, same feet).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimNaoState {
    /// The true feet pose.
    pub feet: FeetPose,
    /// Robot time elapsed, seconds.
    pub clock: f64,
    /// The random generator's position.
    pub rng: RngState,
    /// The final posture of an executed primitive not yet observed from
    /// (`None` between planner iterations: each observation clears it).
    pub posture: Option<(Configuration, f64, PrimitiveId)>,
    /// The walks made so far, in order.
    pub walks: Vec<WalkRecord>,
    /// The feet poses walked without a contact so far (what the walking
    /// body swept: the blind regions, see [`crate::known_free`]).
    #[serde(default)]
    pub swept: Vec<FeetPose>,
}

impl SimulatedNao {
    /// The robot's state now: what the next motion depends on beyond the
    /// configuration, the model, the library and the world it was built
    /// with. The frames' configurations ([`Self::frame_configurations`],
    /// kept for recordings) are not part of it.
    pub fn state(&self) -> SimNaoState {
        SimNaoState {
            feet: self.feet,
            clock: self.clock,
            rng: RngState {
                seed: self.rng.get_seed(),
                stream: self.rng.get_stream(),
                word_pos: self.rng.get_word_pos().to_string(),
            },
            posture: self.posture.clone(),
            walks: self.walks.clone(),
            swept: self.swept.clone(),
        }
    }

    /// Puts the robot in `state` (from [`Self::state`] of a robot built
    /// with the same model, library, world and configuration). Errors,
    /// leaving the robot as it was, on a non-finite feet pose or clock, a
    /// word position that is not a decimal number, or a posture whose joint
    /// count is not the model's.
    pub fn restore(&mut self, state: SimNaoState) -> Result<(), ExecError> {
        state
            .feet
            .validate()
            .map_err(|e| ExecError::invalid_request_from("saved feet pose", e))?;
        if !state.clock.is_finite() || state.clock < 0.0 {
            return Err(ExecError::invalid_request(format!(
                "saved clock {} s is not finite and >= 0",
                state.clock
            )));
        }
        let word_pos: u128 = state.rng.word_pos.parse().map_err(|_| {
            ExecError::invalid_request(format!(
                "saved random word position '{}' is not a decimal number",
                state.rng.word_pos
            ))
        })?;
        if let Some(f) = state.swept.iter().find(|f| !f.is_finite()) {
            return Err(ExecError::invalid_request(format!(
                "saved swept feet pose ({}, {}, {}) is not finite",
                f.x, f.y, f.theta
            )));
        }
        if let Some((c, _, _)) = &state.posture {
            let n = self.model.standing().q.len();
            if c.q.len() != n {
                return Err(ExecError::invalid_request(format!(
                    "saved posture has {} joints, the model {n}",
                    c.q.len()
                )));
            }
        }
        let mut rng = ChaCha12Rng::from_seed(state.rng.seed);
        rng.set_stream(state.rng.stream);
        rng.set_word_pos(word_pos);
        self.rng = rng;
        self.feet = state.feet;
        self.clock = state.clock;
        self.posture = state.posture;
        self.walks = state.walks;
        self.swept = state.swept;
        Ok(())
    }
}

impl<M: VolumeMap + ?Sized> MotionExecutor<M> for SimulatedNao {
    type Plan = SimPlan;

    fn initial_scan(&mut self, sink: &mut dyn FnMut(DepthFrame)) -> Result<f64, ExecError> {
        let t0 = self.clock;
        let standing = self.model.standing();
        let (hy, hp) = (self.model.joints.head_yaw, self.model.joints.head_pitch);
        let mut last = (0.0, 0.0);
        for (yaw, pitch) in self.config.sweep.scan_order() {
            let mut q = standing.q.clone();
            q[hy] = yaw;
            q[hp] = pitch;
            self.clock +=
                ((yaw - last.0).abs().max((pitch - last.1).abs())) / self.config.sweep.head_speed;
            last = (yaw, pitch);
            let c = Self::world_config(&self.feet, &standing.base, &q);
            self.capture(&c, sink)?;
        }
        Ok(self.clock - t0)
    }

    fn plan(
        &mut self,
        ctx: &PlanningContext<'_, M>,
        candidate: &Candidate,
    ) -> Result<PlanAttempt<SimPlan>, ExecError> {
        self.reach.plan(ctx, candidate).map_err(ExecError::from)
    }

    fn execute(&mut self, plan: &SimPlan) -> Result<ExecutionReport, ExecError> {
        self.posture = None;
        let (walk_s, steps) = self.walk(plan)?;
        self.clock += walk_s;
        let prim = self.primitive(plan)?.clone();
        let dt = if prim.samples.len() > 1 {
            prim.duration / (prim.samples.len() - 1) as f64
        } else {
            0.0
        };
        for (k, (q, base)) in prim.samples.iter().zip(&prim.base_in_feet).enumerate() {
            let c = Self::world_config(&self.feet, base, q);
            self.pose_body(&c)
                .map_err(|e| in_motion(e, &format!("primitive {:?} sample {k}", prim.id)))?;
            if let Err(e) = self.check_contact(&format!("primitive {:?} sample {k}", prim.id)) {
                self.clock += k as f64 * dt;
                return Err(e);
            }
        }
        self.clock += prim.duration;
        if let (Some(q), Some(base)) = (prim.samples.last(), prim.base_in_feet.last()) {
            self.posture = Some((
                Self::world_config(&self.feet, base, q),
                prim.duration,
                prim.id,
            ));
        }
        Ok(ExecutionReport {
            walk_s,
            primitive_s: prim.duration,
            steps,
        })
    }

    fn observe(&mut self, sink: &mut dyn FnMut(DepthFrame)) -> Result<f64, ExecError> {
        let t0 = self.clock;
        let (config, back, what) = match self.posture.take() {
            Some((c, back, id)) => (c, back, format!("observation sweep after primitive {id:?}")),
            None => {
                let s = self.model.standing();
                (
                    Self::world_config(&self.feet, &s.base, &s.q),
                    0.0,
                    "observation sweep at standing".to_string(),
                )
            }
        };
        let (hy, hp) = (self.model.joints.head_yaw, self.model.joints.head_pitch);
        // The yaw-dependent limits, within the URDF's own (the table's
        // corner values exceed the URDF limit in the sixth decimal).
        let (lo, hi) = crate::head_pitch_limits(config.q[hy]);
        let urdf = self.model.robot.joint_limits(hp);
        let (lo, hi) = (lo.max(urdf.lower), hi.min(urdf.upper));
        let p0 = config.q[hp];
        let mut last = p0;
        let offsets = self.config.sweep.observe_pitch_offsets.clone();
        for off in offsets {
            let mut c = config.clone();
            c.q[hp] = (p0 + off).clamp(lo, hi);
            self.clock += (c.q[hp] - last).abs() / self.config.sweep.head_speed;
            last = c.q[hp];
            self.pose_body(&c).map_err(|e| in_motion(e, &what))?;
            self.check_contact("observation sweep")?;
            self.capture(&c, sink).map_err(|e| in_motion(e, &what))?;
        }
        // Back to the primitive's final head pitch, then back to standing.
        self.clock += (last - p0).abs() / self.config.sweep.head_speed + back;
        Ok(self.clock - t0)
    }

    fn feet_pose(&self) -> Result<FeetPose, ExecError> {
        Ok(self.feet)
    }

    /// The body's collision shapes at standing (the robot stands whenever
    /// the planner asks: after an observation it has played its primitive
    /// back), each a box in the feet frame, at the feet now.
    fn body_regions(&self) -> Vec<FreeRegion> {
        self.body.iter().map(|b| b.at(&self.feet)).collect()
    }

    /// The walking body's hull at the feet now and at every pose a walk
    /// passed through without a contact, and the start clearance.
    fn blind_regions(&self) -> Vec<FreeRegion> {
        let mut out = Vec::with_capacity(self.swept.len() + 2);
        out.extend(crate::known_free::swept_regions(
            &self.hull,
            std::slice::from_ref(&self.feet),
        ));
        out.extend(crate::known_free::swept_regions(&self.hull, &self.swept));
        out.extend(crate::known_free::start_region(
            &self.start,
            self.config.start_clearance,
            START_CLEARANCE_TOP,
        ));
        out
    }
}

#[cfg(test)]
mod rng_tests {
    use super::*;
    use rand::rngs::StdRng;
    use rand::RngCore;

    #[test]
    fn chacha12_draws_what_std_rng_draws_and_resumes_mid_block() {
        for seed in [0u64, 7, 1 << 40] {
            let mut a = StdRng::seed_from_u64(seed);
            let mut b = ChaCha12Rng::seed_from_u64(seed);
            for _ in 0..100 {
                assert_eq!(a.next_u64(), b.next_u64());
            }
            // An odd number of 32-bit words: the position is inside a block.
            b.next_u32();
            let (s, st, pos) = (b.get_seed(), b.get_stream(), b.get_word_pos());
            let mut c = ChaCha12Rng::from_seed(s);
            c.set_stream(st);
            c.set_word_pos(pos.to_string().parse().unwrap());
            for _ in 0..100 {
                assert_eq!(b.next_u64(), c.next_u64());
            }
        }
    }
}
