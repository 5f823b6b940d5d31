//! The generator's typed errors: each names the parameter of
//! [`GeneratorParams`](super::GeneratorParams) to change.

use crate::error::SimError;

/// Errors of the scene generator. Every variant names the parameter of
/// [`GeneratorParams`](super::GeneratorParams) to change.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GenerateError {
    /// A parameter is out of its domain (negative size, NaN, inverted range).
    #[error("generator parameter `{parameter}`: {message}")]
    Invalid {
        /// The field of [`GeneratorParams`](super::GeneratorParams).
        parameter: &'static str,
        /// What is wrong, with the value.
        message: String,
    },
    /// The POI sphere cannot lie inside the map volume.
    #[error("generator parameter `{parameter}`: the POI sphere (centre {center:?}, radius {radius} m) does not fit in the map volume [{min:?} .. {max:?}]")]
    PoiOutsideVolume {
        /// The parameter that decides (`poi_radius`, `volume_margin`, ...).
        parameter: &'static str,
        /// POI centre, metres.
        center: [f64; 3],
        /// POI radius, metres.
        radius: f64,
        /// Volume lower corner, metres.
        min: [f64; 3],
        /// Volume upper corner, metres.
        max: [f64; 3],
    },
    /// No layout satisfying the clearances was found.
    #[error("generator parameter `{parameter}`: cannot place {what} after {attempts} attempts (the arena is too small for the objects and clearances asked for)")]
    Layout {
        /// The parameter to relax.
        parameter: &'static str,
        /// What could not be placed.
        what: String,
        /// Attempts made.
        attempts: usize,
    },
    /// The generated scene failed the scene checks (a bug of the generator).
    #[error("generated scene is invalid: {0}")]
    Scene(#[from] SimError),
    /// Writing the scene or its meshes failed.
    #[error("{path}: cannot write: {message}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's message.
        message: String,
    },
}
