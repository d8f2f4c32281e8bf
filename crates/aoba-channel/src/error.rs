//! Errors of the channel crate; each names the file, field or value at fault.

use std::path::PathBuf;

/// Everything that can go wrong while building or querying channels.
#[derive(Debug, thiserror::Error)]
pub enum ChannelError {
    /// A file could not be read or written.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error. Shown in the message and so deliberately
        /// not chained as `source`, or `{:#}` would print it twice.
        error: std::io::Error,
    },
    /// A scene description is malformed or inconsistent.
    #[error("scene {origin}: {field}: {message}")]
    Scene {
        /// Where the scene came from (file name or preset).
        origin: String,
        /// The offending field, e.g. `buildings[3].height`.
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// No preset of that name exists.
    #[error("unknown scenario `{0}` (built-in: {1})")]
    UnknownScenario(String, String),
    /// The scene has no base station with that id.
    #[error("unknown base station {id} in scene `{scene}` (it has: {available})")]
    UnknownBaseStation {
        /// The requested id.
        id: u32,
        /// Scene name.
        scene: String,
        /// The ids the scene has.
        available: String,
    },
    /// A position lies inside a building.
    #[error("position ({x}, {y}, {z}) lies inside building `{building}`")]
    InsideBuilding {
        /// x coordinate.
        x: f64,
        /// y coordinate.
        y: f64,
        /// z coordinate.
        z: f64,
        /// The building's name.
        building: String,
    },
    /// A position is not usable (NaN, infinite, below the ground).
    #[error("invalid position ({x}, {y}, {z}): {reason}")]
    InvalidPosition {
        /// x coordinate.
        x: f64,
        /// y coordinate.
        y: f64,
        /// z coordinate.
        z: f64,
        /// Why it is rejected.
        reason: String,
    },
    /// A parameter is out of its valid range.
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name.
        name: String,
        /// Its value as text.
        value: String,
        /// Why it is rejected.
        reason: String,
    },
    /// An input data file is malformed.
    #[error("{path}: {message}")]
    Format {
        /// The file (and line where known).
        path: String,
        /// What is wrong.
        message: String,
    },
}

/// Result alias of this crate.
pub type Result<T, E = ChannelError> = std::result::Result<T, E>;

impl ChannelError {
    /// Shorthand for a scene error.
    pub fn scene(origin: &str, field: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Scene {
            origin: origin.to_string(),
            field: field.into(),
            message: message.into(),
        }
    }
    /// Shorthand for an invalid parameter.
    pub fn param(name: &str, value: impl ToString, reason: impl Into<String>) -> Self {
        Self::InvalidParameter {
            name: name.to_string(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}
