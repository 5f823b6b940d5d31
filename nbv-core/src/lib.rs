//! # nbv-core
//!
//! Shared types, the five pluggable traits and the generic [`Planner`] that
//! drives Algorithm 1 of *"Humanoid Robot Next Best View Planning Under
//! Occlusions Using Body Movement Primitives"* (the paper).
//!
//! The split mirrors the paper's functions so that each can be replaced
//! without touching the others (the same idea as a RANSAC driver over
//! `Estimator` / `Sampler` traits):
//!
//! | trait | paper | responsibility |
//! |---|---|---|
//! | [`VolumeMap`] | M3D (Section III, III-C, III-E) | answer voxel states, cast rays; M2D / MU / M2D^e / M'3D are provided ([`derived`]) |
//! | [`Fusion`] | KinectFusion (Section III) | fuse depth frames into a [`VolumeMap`] |
//! | [`ViewGenerator`] | GenPOIViewPoses, GenExplorationViewPoses, FilterPoses (III-B, III-C, III-E) | candidate triplets (V_i, p_i, J_l(i)) |
//! | [`GainEvaluator`] | EvaluatePoses (III-D, eq. 10-11) | one gain per candidate |
//! | [`MotionExecutor`] | CheckMovPrimitiveCollisions, PlanWalkTo, WalkTo, ExecuteMovPrimitive, Observation, InitialScan | the robot |
//! | [`Localizer`] | motion capture / odometry | sensor and feet poses |
//!
//! A run's [`RunReport`] summarises as the paper's Table II
//! ([`report_table`]).
//!
//! ## Frames and units
//!
//! World W: on the ground, z up (REP-103). Feet frame F: midpoint between the
//! soles, z up, x forward; a feet pose is `(x, y, theta)`. Camera frame C:
//! optical convention (z along the principal axis, x right, y down). Poses are
//! `nalgebra::Isometry3<f64>` mapping the child frame into the parent frame
//! (a camera pose maps camera coordinates into world coordinates). SI units
//! everywhere: metres, radians, seconds.
#![cfg_attr(not(test), deny(clippy::unwrap_used))]
#![cfg_attr(test, allow(clippy::unwrap_used))]

pub mod camera;
pub mod candidate;
pub mod derived;
pub mod error;
pub mod geom;
pub mod grid;
pub mod planner;
pub mod regions;
pub mod report_table;
pub mod traits;
pub mod voxel;

pub use camera::{CameraIntrinsics, DepthFrame, DepthImage, Stamp};
pub use candidate::{Behavior, Candidate, PrimitiveId, PrimitiveView};
pub use error::{CoreError, ErrorSource, ExecError, LocalizationError, MapError, PlannerError};
pub use geom::{Aabb, FeetPose, Poi, Ray, Sphere};
pub use grid::{
    region_counts_as_empty, Connectivity, FreeRegion, Grid2D, GroundMapParams, GroundMaps,
    VoxelGrid, CONNECTIVITY_BLOCKED,
};
pub use planner::{
    CandidateCheck, CheckOutcome, ChosenView, Event, IterationOutcome, IterationRecord, Planner,
    PlannerConfig, PlannerObserver, PlannerState, RunReport, StepDurations, TargetViewsLeft,
    Termination, UnreachablePolicy, DEFAULT_GAIN_THRESHOLD,
};
pub use regions::RobotRegions;
pub use traits::{
    ExecutionReport, Fusion, GainEvaluator, IntegrationStats, Localizer, MotionExecutor,
    PlanAttempt, PlanOutcome, PlanningContext, ViewGenerator, VolumeMap,
};
pub use voxel::{RayHit, RayStop, StopRule, VoxelState};

/// Re-export of the linear-algebra crate used in every public signature.
pub use nalgebra;
