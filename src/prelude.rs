//! The names most programs built on this library need, in one `use`:
//!
//! ```no_run
//! use nbv::prelude::*;
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! // The paper's Scenario 1 on the simulated NAO with a gain of your own:
//! // one point per ray that ends in unknown space (Section III-D's rays,
//! // your per-ray score).
//! let (scene, world) = load_scene(std::path::Path::new("scenes/scenario1.toml"))?;
//! let (model, library) = load_robot()?;
//! let gain = PerRayGain::new(
//!     GainConfig { sensor: scene.sensor.intrinsics, ..GainConfig::default() },
//!     |s: &RaySample<'_>| if s.hit.stop == RayStop::Unknown { 1.0 } else { 0.0 },
//! )?;
//! let run = run_scenario_with(&scene, world, model, library,
//!                             &ScenarioOptions::default(), gain, &mut ())?;
//! println!("{:?} after {} NBVs", run.report.termination, run.report.iterations.len());
//! # Ok(())
//! # }
//! ```
//!
//! It holds the five traits and the planner (Algorithm 1), the core data
//! types, the TSDF map, the view generator and gains, the NAO's model,
//! primitive library and simulated executor, the simulated world, and the
//! scenario runner of the examples. Everything else stays under the
//! crate paths (`nbv::core`, `nbv::tsdf`, ...).

pub use crate::scenario::{
    load_robot, load_scene, run_scenario, run_scenario_with, Method, ScenarioOptions,
};
pub use nbv_core::nalgebra::{Isometry3, Point3, Vector3};
pub use nbv_core::{
    Aabb, Behavior, CameraIntrinsics, Candidate, DepthFrame, DepthImage, ExecError, FeetPose,
    Fusion, GainEvaluator, Localizer, MotionExecutor, Planner, PlannerConfig, PlannerError,
    PlannerObserver, PlanningContext, Poi, RayStop, RobotRegions, RunReport, Sphere, Termination,
    ViewGenerator, VolumeMap, VoxelState,
};
pub use nbv_nao::sim_executor::{SimNaoConfig, SimulatedNao};
pub use nbv_nao::{NaoModel, PrimitiveLibrary, PrimitiveSet};
pub use nbv_sim::{Scene, World};
pub use nbv_tsdf::{TsdfConfig, TsdfVolume};
pub use nbv_views::{GainConfig, NbvViewGenerator, PerRayGain, RayCastGain, RaySample, ViewParams};
