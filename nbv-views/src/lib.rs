//! # nbv-views
//!
//! Candidate view generation, the 2D pre-filter and the gains of the paper
//! (Sections III-B to III-E):
//!
//! | paper | here |
//! |---|---|
//! | GenPOIViewPoses, eq. (3)-(6) | [`target_views`] |
//! | GenExplorationViewPoses, eq. (7)-(9) | [`exploration_views`], [`frontier_normal`] |
//! | FilterPoses (III-E) | [`filter_poses`] |
//! | the [`nbv_core::ViewGenerator`] of Algorithm 1 | [`NbvViewGenerator`] |
//! | EvaluatePoses, eq. (10)-(11) | [`RayCastGain`] |
//! | other gains of the NBV literature | [`UnobservedVoxelGain`], [`OcclusionAwareGain`], [`RearSideVoxelGain`], [`RearSideEntropyGain`] |
//! | your own gain | [`PerRayGain`] over a [`RayScore`] (or a closure) |
//!
//! The crate knows movement primitives only as core data
//! ([`nbv_core::PrimitiveView`]: an id and the final camera pose in the feet
//! frame), never a particular robot, and its gains run on any
//! [`nbv_core::VolumeMap`]. [`DenseStateMap`] is a small exact
//! `VolumeMap` (and [`nbv_core::Fusion`]) for tests and examples.
//!
//! ```
//! use nbv_views::{NbvViewGenerator, RayCastGain, ViewParams};
//! let generator = NbvViewGenerator::new(Vec::new(), Vec::new(), ViewParams::default())?;
//! let gain = RayCastGain::default(); // 160 x 120 virtual image, r_max = 2 m
//! assert_eq!(generator.params().heading_count(), 192);
//! assert_eq!(gain.config().pixel_weight(), 16.0);
//! # Ok::<(), nbv_views::ViewsError>(())
//! ```
#![cfg_attr(not(test), deny(clippy::unwrap_used))]
#![cfg_attr(test, allow(clippy::unwrap_used))]

pub mod dense;
pub mod error;
pub mod exploration;
pub mod gain;
pub mod generator;
pub mod params;
pub mod target;

pub use dense::DenseStateMap;
pub use error::ViewsError;
pub use exploration::{exploration_views, frontier_normal, ExplorationStats};
pub use gain::{
    march, GainConfig, OcclusionAwareGain, OcclusionAwareParams, PerRayGain, RayCastGain,
    RayContext, RaySample, RayScore, RearSideEntropyGain, RearSideParams, RearSideVoxelGain,
    StopPolicy, UnobservedVoxelGain,
};
pub use generator::{filter_poses, FilterStats, GenerationCounts, NbvViewGenerator};
pub use params::{SoleOutline, ViewParams};
pub use target::{target_views, TargetStats};
