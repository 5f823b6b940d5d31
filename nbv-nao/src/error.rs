//! The crate's error type.

use thiserror::Error;

/// Errors of the NAO model, the primitive library and reachability.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum NaoError {
    /// The kinematics layer failed (URDF, FK, IK input).
    #[error(transparent)]
    Kin(#[from] nbv_kin::KinError),
    /// A parameter outside its admissible range.
    #[error("invalid parameter {field} = {value}: expected {expected}")]
    InvalidParameter {
        /// Which parameter (e.g. "t_sampling").
        field: &'static str,
        /// The offending value.
        value: f64,
        /// What would be admissible.
        expected: &'static str,
    },
    /// The camera mount has a non-finite number or a non-positive box size.
    #[error("invalid camera mount: {reason}")]
    InvalidMount {
        /// What is wrong.
        reason: String,
    },
    /// The model lacks a link or joint the NAO code needs.
    #[error("the robot model has no {kind} named {name:?}")]
    MissingElement {
        /// "link" or "joint".
        kind: &'static str,
        /// The missing name.
        name: String,
    },
    /// Reading or writing a library file failed.
    #[error("cannot {action} {path}: {source}")]
    Io {
        /// "read" or "write".
        action: &'static str,
        /// The file.
        path: String,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The library file is not valid JSON for a primitive library.
    #[error("primitive library {path} is not valid: {source}")]
    Json {
        /// The file, or `"<string>"`.
        path: String,
        /// The parser's error (with line and column).
        source: serde_json::Error,
    },
    /// The library was written by another format version.
    #[error("primitive library has format version {found}, this build reads version {expected}; regenerate it with `cargo run --release --example primitives -- --out FILE`")]
    VersionMismatch {
        /// Version in the file.
        found: u32,
        /// Version this build writes and reads.
        expected: u32,
    },
    /// The library parses but contradicts itself or the model it is used with.
    #[error("primitive library is inconsistent: {reason}")]
    Inconsistent {
        /// What is wrong (which primitive, which field).
        reason: String,
    },
    /// No primitive with this id in the library.
    #[error("no movement primitive with id {id}")]
    UnknownPrimitive {
        /// The id asked for.
        id: u32,
    },
}
