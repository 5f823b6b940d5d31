//! The crate's error type.
//!
//! Every scene-file error names the file, and where it can, the line and the
//! field, so that a person can fix the file without reading code.

use thiserror::Error;

/// Errors of scene loading, validation and the simulated world.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SimError {
    /// The file could not be read.
    #[error("{file}: cannot read the file: {message}")]
    Io {
        /// The path that failed.
        file: String,
        /// The operating system's message.
        message: String,
    },
    /// TOML syntax or schema error (unknown field, wrong type, missing
    /// field). `message` is toml's, which names the line, the column and the
    /// key.
    #[error("{file}: {message}")]
    Parse {
        /// The scene file (or `<string>`).
        file: String,
        /// The parser's message, including line and column.
        message: String,
    },
    /// A value that is present and well-typed but not acceptable (a
    /// negative size, a field that the object's kind does not take, ...).
    #[error("{file}:{line}: {what}: {field} {message}")]
    Invalid {
        /// The scene file (or `<string>`).
        file: String,
        /// Line (1-based) of the table that holds the value.
        line: usize,
        /// Which part of the scene: `object 'panel'`, `poi`, `sensor`, ...
        what: String,
        /// The field, as spelled in the file.
        field: String,
        /// What is wrong, with the offending value.
        message: String,
    },
    /// A value that must be finite is NaN or infinite.
    #[error("{file}:{line}: {what}: {field} must be finite, got {value}")]
    NotFinite {
        /// The scene file (or `<string>`).
        file: String,
        /// Line (1-based) of the table that holds the value.
        line: usize,
        /// Which part of the scene.
        what: String,
        /// The field, as spelled in the file.
        field: String,
        /// The offending value.
        value: f64,
    },
    /// The scene has no `[floor]` table: every scene needs a floor at z = 0.
    #[error("{file}: the scene has no floor: add a `[floor]` table (kind = \"plane\" or \"box\", top at z = 0)")]
    NoFloor {
        /// The scene file (or `<string>`).
        file: String,
    },
    /// Two objects share a name (names identify contacts, so they must be unique).
    #[error("{file}:{line}: object name '{name}' is used twice (first on line {first_line})")]
    DuplicateName {
        /// The scene file (or `<string>`).
        file: String,
        /// Line of the second use.
        line: usize,
        /// Line of the first use.
        first_line: usize,
        /// The name.
        name: String,
    },
    /// The POI sphere does not lie inside the map volume.
    #[error("{file}: the POI sphere (centre [{x}, {y}, {z}], radius {radius} m) is not inside the map volume [{min:?} .. {max:?}]", x = center[0], y = center[1], z = center[2])]
    PoiOutsideVolume {
        /// The scene file (or `<string>`).
        file: String,
        /// POI centre, metres.
        center: [f64; 3],
        /// POI radius, metres.
        radius: f64,
        /// Volume lower corner, metres.
        min: [f64; 3],
        /// Volume upper corner, metres.
        max: [f64; 3],
    },
    /// The robot's start footprint overlaps an object.
    #[error("{file}: the start pose ({x}, {y}) puts the robot's footprint (radius {radius} m) inside object '{object}'")]
    StartInObstacle {
        /// The scene file (or `<string>`).
        file: String,
        /// Start x, metres.
        x: f64,
        /// Start y, metres.
        y: f64,
        /// Footprint radius, metres.
        radius: f64,
        /// The object it overlaps.
        object: String,
    },
    /// The start pose is outside the map volume.
    #[error("{file}: the start pose ({x}, {y}) is outside the map volume")]
    StartOutsideVolume {
        /// The scene file (or `<string>`).
        file: String,
        /// Start x, metres.
        x: f64,
        /// Start y, metres.
        y: f64,
    },
    /// The depth sensor's range is empty or invalid.
    #[error("{file}: sensor range must satisfy 0 <= min_range < max_range and max_range > 0, got min_range = {min_range} m, max_range = {max_range} m")]
    SensorRange {
        /// The scene file (or `<string>`).
        file: String,
        /// Closest valid depth, metres.
        min_range: f64,
        /// Farthest valid depth, metres.
        max_range: f64,
    },
    /// A triangle mesh file is malformed.
    #[error("{file}: object '{object}': mesh '{path}' line {line}: {message}")]
    Mesh {
        /// The scene file (or `<string>`).
        file: String,
        /// The object that references the mesh.
        object: String,
        /// The mesh path as resolved.
        path: String,
        /// Line (1-based) in the mesh file; 0 when not line-related.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A geometric query that parry does not support for this pair of shapes.
    #[error("unsupported shape pair in {query}: {detail}")]
    Unsupported {
        /// The query.
        query: &'static str,
        /// Which shapes.
        detail: String,
    },
    /// A bad argument to a world query (NaN pose, bad intrinsics).
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
}
