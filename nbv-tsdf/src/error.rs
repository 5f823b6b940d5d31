//! The crate's error type.

use nbv_core::{CoreError, MapError};
use std::path::PathBuf;
use thiserror::Error;

/// Errors of the TSDF volume, its configuration and its file output.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum TsdfError {
    /// A configuration field is out of range.
    #[error("invalid TSDF configuration: {field} = {value} ({expected})")]
    InvalidConfig {
        /// The field of [`crate::TsdfConfig`].
        field: &'static str,
        /// The offending value.
        value: f64,
        /// What the field must be.
        expected: &'static str,
    },
    /// The bounds would need more voxels or blocks than the index can address.
    #[error("volume of {voxels} voxels ({blocks} blocks) is too large; use a larger voxel size or smaller bounds (at most {max_blocks} blocks)")]
    TooLarge {
        /// Voxels the bounds would need.
        voxels: u128,
        /// Blocks the bounds would need.
        blocks: u128,
        /// The largest supported block count.
        max_blocks: u128,
    },
    /// A core value type was invalid (NaN bounds, empty box).
    #[error(transparent)]
    Core(#[from] CoreError),
    /// A map operation failed.
    #[error(transparent)]
    Map(#[from] MapError),
    /// Writing or reading a file failed.
    #[error("I/O error on {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
}
