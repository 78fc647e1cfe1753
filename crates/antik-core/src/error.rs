//! The library's one error type.

use std::path::PathBuf;

/// Everything that can go wrong in antik, with the file, row, joint, field or
/// parameter at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A robot description (TOML file, URDF or built-in table) is invalid.
    #[error("{source_name}: {location}field `{field}`: {message}")]
    RobotField {
        /// File name, or `built-in NAME`.
        source_name: String,
        /// `joint N: ` (1-based) or empty for top-level fields.
        location: String,
        /// The offending field.
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// A robot description is invalid as a whole (no joints, broken chain, ...).
    #[error("{source_name}: {message}")]
    Robot {
        /// File name, or `built-in NAME`.
        source_name: String,
        /// What is wrong.
        message: String,
    },
    /// A robot name that is neither built in nor a readable file.
    #[error(
        "unknown robot `{name}`: not a built-in ({builtins}) and not a .toml or .urdf file{suggestion}"
    )]
    UnknownRobot {
        /// What was asked for.
        name: String,
        /// The built-in names, comma separated.
        builtins: String,
        /// `; did you mean `x`?`, or empty.
        suggestion: String,
    },
    /// A solver parameter out of its range.
    #[error("parameter `{name}` = {value}: {message}")]
    Parameter {
        /// Parameter name as the user writes it.
        name: String,
        /// The rejected value, printed.
        value: String,
        /// The allowed range or the reason.
        message: String,
    },
    /// A pose file, or one row of it, is malformed.
    #[error("{file}: {location}{message}")]
    Pose {
        /// The file.
        file: String,
        /// `row N, column `c`: ` (1-based data rows) or empty.
        location: String,
        /// What is wrong.
        message: String,
    },
    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// Writing an output file failed (a full disk, a closed pipe, no permission).
    #[error("{}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// An output path that cannot be written: a directory, a link where the partial
    /// file goes, a partial file another run is writing.
    #[error("{}: {message}", path.display())]
    OutputPath {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A trajectory's poses are out of order (a path comes back after another).
    #[error("row {}: {message}", row + 1)]
    Trajectory {
        /// The pose's global row (0-based; shown 1-based).
        row: u64,
        /// What is wrong.
        message: String,
    },
    /// The GPU backend could not be created or failed.
    #[error("GPU backend: {0}")]
    Gpu(String),
    /// The run was interrupted (Ctrl-C or a cancel flag).
    #[error("interrupted")]
    Interrupted,
    /// Writing a plot failed.
    #[error("plot {path}: {message}")]
    Plot {
        /// Output file.
        path: String,
        /// Reason.
        message: String,
    },
}

/// `Result` with [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// A parameter error.
    pub fn param(name: &str, value: impl std::fmt::Display, message: impl Into<String>) -> Self {
        Error::Parameter {
            name: name.into(),
            value: value.to_string(),
            message: message.into(),
        }
    }

    /// A failed write of the output `path`.
    pub fn write(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Write {
            path: path.into(),
            source,
        }
    }

    /// A bad input file (a pose, seed, map or placement file): `file`, and why,
    /// at no row in particular.
    pub fn file(file: &str, message: impl Into<String>) -> Self {
        Error::Pose {
            file: file.into(),
            location: String::new(),
            message: message.into(),
        }
    }

    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}
