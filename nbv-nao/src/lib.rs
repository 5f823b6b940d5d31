//! nbv-nao: the NAO model, movement primitives, reachability and executors
//! (Sections III-B, III-E and IV).
//!
//! | module | paper | what |
//! |---|---|---|
//! | [`urdf`] | Section IV-A (NAO H25 + Xtion on the head) | the project's NAO URDF, generated from a template with the camera mount as a parameter ([`nao_urdf`]) |
//! | [`model`] | | [`NaoModel`]: the URDF loaded with nbv-kin, link and joint ids, standing posture, support polygon, self-collision pairs |
//! | [`head_limits`] | | HeadPitch limits as a function of HeadYaw |
//! | [`euler`] | eq. (1)-(2), Table I | the admissible head orientations and their sampling |
//! | [`generate`] | Section III-A | whole-body trajectories with nbv-kin's IK, the sub-trajectory cut, the standard and exploration sets |
//! | [`library`] | Section III-A, III-B | [`PrimitiveLibrary`], its JSON format, [`nbv_core::PrimitiveView`]s for the view generator |
//! | [`reach`] | Algorithm 1 line 20, Section III-E | [`NaoReachability`]: CheckMovPrimitiveCollisions + PlanWalkTo |
//! | [`log`] | | [`BodyLog`]: what an executor did (frame configurations, walks, clock), for recordings |
//! | [`known_free`] | Section III-C, III-E | what is known free near the robot: its body's collision shapes now, the walking body's hull along the walked steps, the start clearance |
//! | [`walk`] | Section III-E | [`WalkClearance`]: the whole body (arm swing included) kept clear of M'3D along a footstep plan |
//!
//! ```no_run
//! use nbv_nao::{NaoModel, PrimitiveLibrary, PrimitiveParams, PrimitiveSet};
//! let model = NaoModel::load()?;
//! let (lib, stats) = PrimitiveLibrary::generate(&model, &PrimitiveParams::default())?;
//! println!("{} whole-body primitives in {:.2} s", lib.full.len(), stats.elapsed_s);
//! let views = lib.views(PrimitiveSet::Full); // for nbv-views
//! # Ok::<(), nbv_nao::NaoError>(())
//! ```

#![cfg_attr(test, allow(clippy::unwrap_used))]

pub mod error;
pub mod euler;
pub mod generate;
pub mod head_limits;
pub mod known_free;
pub mod library;
pub mod log;
pub mod model;
pub mod qi;
pub mod reach;
pub mod sim_executor;
pub mod sweep;
pub mod urdf;
pub mod walk;

pub use error::NaoError;
pub use euler::EulerSampling;
pub use generate::{GenerationStats, HeadGrid, PrimitiveParams, SetStats};
pub use head_limits::{head_pitch_limits, HEAD_PITCH_JOINT_LIMITS};
pub use library::{MovementPrimitive, PrimitiveLibrary, PrimitiveSet, LIBRARY_VERSION};
pub use log::{BodyLog, WalkRecord};
pub use model::{NaoJoints, NaoLinks, NaoModel};
pub use qi::{NaoqiConfig, NaoqiExecutor};
pub use reach::{NaoPlan, NaoReachability};
pub use sim_executor::{SimNaoConfig, SimulatedNao};
pub use sweep::HeadSweep;
pub use urdf::{nao_urdf, CameraMount};
pub use walk::{WalkClearance, WalkObstruction, WalkStepCheck};
