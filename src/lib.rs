//! nbv facade
pub use nbv_core as core;
