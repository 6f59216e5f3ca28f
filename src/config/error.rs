//! Why a design could not be loaded: every error names the field (or flag), the value as written
//! and what is allowed.

use std::fmt::Display;
use std::path::{Path, PathBuf};

use crate::config::materials;
use crate::config::units::{short_number, QuantityError};

/// What can go wrong with any configuration file (a design, a sweep): reading or writing it,
/// its TOML, its unit strings. Shared by [`DesignError`] and the sweep's error.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// A file could not be read.
    #[error("cannot read {}: {error}", path.display())]
    Read {
        /// The path.
        path: PathBuf,
        /// The I/O error.
        error: std::io::Error,
    },
    /// A file could not be written.
    #[error("cannot write {}: {error}", path.display())]
    Write {
        /// The path.
        path: PathBuf,
        /// The I/O error.
        error: std::io::Error,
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
    /// A unit string that does not parse or has the wrong dimension; the error names the field.
    #[error("{}{error}", file.as_ref().map_or(String::new(), |f| format!("{f}: ")))]
    Unit {
        /// The file, when the field's name does not say it.
        file: Option<String>,
        /// The error, naming the field.
        error: Box<QuantityError>,
    },
}

impl FileError {
    /// The error of reading `path`.
    pub fn read(path: &Path) -> impl FnOnce(std::io::Error) -> FileError + '_ {
        move |error| FileError::Read {
            path: path.to_path_buf(),
            error,
        }
    }

    /// The error of writing `path`.
    pub fn write(path: &Path) -> impl FnOnce(std::io::Error) -> FileError + '_ {
        move |error| FileError::Write {
            path: path.to_path_buf(),
            error,
        }
    }

    /// A TOML error of `file`. The toml crate quotes a wrong-typed number as Rust prints it
    /// (`1e308` as 309 digits); such quotes are shortened to e-notation.
    pub fn toml(file: &str, e: toml::de::Error) -> FileError {
        FileError::Toml {
            file: file.to_string(),
            message: short_quoted_numbers(&e.to_string()),
        }
    }
}

/// `text` with every backquoted number longer than 24 characters in e-notation.
fn short_quoted_numbers(text: &str) -> String {
    let mut parts = text.split('`');
    let mut out = parts.next().unwrap_or("").to_string();
    for (k, part) in parts.enumerate() {
        out.push('`');
        // Odd pieces lie between a pair of backquotes.
        if k % 2 == 0 {
            out.push_str(&short_number(part));
        } else {
            out.push_str(part);
        }
    }
    out
}

/// Why a design could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum DesignError {
    /// The file: reading it, its TOML, a unit string.
    #[error(transparent)]
    File(#[from] FileError),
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

impl From<QuantityError> for DesignError {
    fn from(error: QuantityError) -> Self {
        DesignError::File(FileError::Unit {
            file: None,
            error: Box::new(error),
        })
    }
}

pub(crate) fn invalid(
    field: impl Into<String>,
    value: impl Display,
    reason: impl Into<String>,
) -> DesignError {
    use crate::config::units::{cut, MAX_ECHO_CHARS};
    // A bare number echoed as one could type it: `1e-300`, not 300 zeros.
    let shown = short_number(&value.to_string());
    DesignError::Invalid {
        field: field.into(),
        value: cut(&shown, MAX_ECHO_CHARS),
        reason: reason.into(),
    }
}

pub(crate) fn conflict(section: &str, reason: impl Into<String>) -> DesignError {
    DesignError::Conflict {
        section: section.to_string(),
        reason: reason.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::short_quoted_numbers;

    #[test]
    fn long_quoted_numbers_are_shortened() {
        let long = format!("invalid type: floating point `{}`, expected u64", 1e300);
        assert_eq!(
            short_quoted_numbers(&long),
            "invalid type: floating point `1e300`, expected u64"
        );
        let kept = "expected `nan`, found `1.5` at `18446744073709551615`";
        assert_eq!(short_quoted_numbers(kept), kept);
    }
}
