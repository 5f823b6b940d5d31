//! The crate's error type.

use thiserror::Error;

/// Errors of view generation and gain evaluation set-up.
///
/// Generation and evaluation themselves never fail (a degenerate primitive
/// or frontier cell simply yields no view, and is counted); only bad
/// parameters and bad primitives given at construction are errors.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ViewsError {
    /// A parameter outside its admissible range.
    #[error("parameter `{name}` = {value} is invalid: expected {expected}")]
    InvalidParameter {
        /// The field name (e.g. "r_min").
        name: &'static str,
        /// The offending value.
        value: f64,
        /// What would be admissible.
        expected: &'static str,
    },
    /// A movement primitive whose final camera pose has a NaN or infinite component.
    #[error("primitive {id} of the {set} set has a non-finite camera_in_feet pose")]
    NonFinitePrimitive {
        /// The primitive's id.
        id: u32,
        /// "target" or "exploration".
        set: &'static str,
    },
    /// Bad camera intrinsics for the virtual depth image.
    #[error("invalid virtual camera: {0}")]
    Camera(#[from] nbv_core::CoreError),
}
