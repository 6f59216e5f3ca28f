//! Loading a design: read the file, apply command-line overrides to the raw spec
//! ([`Overrides`]), then validate everything once and convert it to SI ([`Design`]).

use std::path::Path;

use crate::config::design::Design;
use crate::config::error::{DesignError, FileError};
use crate::config::overrides::Overrides;
use crate::config::spec::DesignSpec;
use crate::config::validate::validate;

/// Reads and validates a design file; the design's default name is the file stem.
pub fn load_design(path: &Path, overrides: &Overrides) -> Result<Design, DesignError> {
    let text = std::fs::read_to_string(path).map_err(FileError::read(path))?;
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned());
    let stem = stem.unwrap_or_else(|| "design".to_string());
    parse_labelled(&text, &stem, &path.display().to_string(), overrides)
}

/// Validates a design given as text; `default_name` is used when the file has no `name`.
pub fn parse_design(
    text: &str,
    default_name: &str,
    overrides: &Overrides,
) -> Result<Design, DesignError> {
    parse_labelled(text, default_name, default_name, overrides)
}

fn parse_labelled(
    text: &str,
    default_name: &str,
    file: &str,
    overrides: &Overrides,
) -> Result<Design, DesignError> {
    let mut spec: DesignSpec = toml::from_str(text).map_err(|e| FileError::toml(file, e))?;
    let origins = overrides.apply(&mut spec)?;
    validate(spec, default_name, &origins)
}
