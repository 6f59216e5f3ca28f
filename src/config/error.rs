//! Why a design could not be loaded: every error names the field (or flag), the value as written
//! and what is allowed.

use std::fmt::Display;
use std::path::PathBuf;

use crate::config::materials;
use crate::config::units::QuantityError;

/// Why a design could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum DesignError {
    /// The file could not be read.
    #[error("cannot read design file {}: {source}", path.display())]
    Read {
        /// The path.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// TOML syntax, an unknown key, a missing key or a wrong type; the toml crate's text, which
    /// carries the line and the allowed keys.
    #[error("{file}: {message}")]
    Toml {
        /// File (or design name) it came from.
        file: String,
        /// The toml crate's message.
        message: String,
    },
    /// A unit string that does not parse or has the wrong dimension.
    #[error(transparent)]
    Unit(#[from] QuantityError),
    /// A value out of its range.
    #[error("{field} = {value}: {reason}")]
    Invalid {
        /// Field path (`mechanism.frequency`), with the flag if it came from the command line.
        field: String,
        /// The value as written.
        value: String,
        /// What is wrong and what is allowed.
        reason: String,
    },
    /// Keys that exclude each other, or a key another one needs.
    #[error("{section}: {reason}")]
    Conflict {
        /// Section (`[mechanism]`) or "command line".
        section: String,
        /// What to give instead.
        reason: String,
    },
    /// A material that cannot become a contact law.
    #[error("{field}: {source}")]
    Material {
        /// Field path of the material.
        field: String,
        /// Why.
        source: materials::MaterialError,
    },
}

pub(crate) fn invalid(
    field: impl Into<String>,
    value: impl Display,
    reason: impl Into<String>,
) -> DesignError {
    DesignError::Invalid {
        field: field.into(),
        value: crate::config::units::cut(&value.to_string(), crate::config::units::MAX_ECHO_CHARS),
        reason: reason.into(),
    }
}

pub(crate) fn conflict(section: &str, reason: impl Into<String>) -> DesignError {
    DesignError::Conflict {
        section: section.to_string(),
        reason: reason.into(),
    }
}
