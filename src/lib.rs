//! # nbv
//!
//! Humanoid Next-Best-View planning under occlusions using whole-body
//! movement primitives: the facade that re-exports the workspace crates.
//! See the README for the crate map; [`prelude`] holds the names most
//! programs need.

pub use nbv_core as core;
pub use nbv_kin as kin;
pub use nbv_nao as nao;
pub use nbv_sim as sim;
pub use nbv_tsdf as tsdf;
pub use nbv_views as views;

pub mod checkpoint;
pub mod image;
#[cfg(feature = "viz")]
pub mod mesh_render;
pub mod prelude;
#[cfg(feature = "record")]
pub mod record;
pub mod report_table;
pub mod scenario;
pub mod tap;
#[cfg(feature = "viz")]
pub mod viz;
