//! What a report was made with: the tool's version, the design hash and the calibration's hash
//! (issue 16): one fingerprint over both files the regime map is built from, the paper-law
//! constants and the pocket surrogate (a design report predicts with either). Every written report carries one line of it, so that a test can check that a
//! committed report matches the current tree, and a reader can tell a stale report.

use crate::config::design::Design;
use crate::format::fingerprint;
use crate::physics::regime::{CALIBRATION_TOML, POCKET_TOML};

/// The calibration files the regime map is built from (embedded at compile time), as the
/// provenance line names them.
pub const CALIBRATION_FILE: &str = "designs/calibration.toml` + `designs/calibration-pocket.toml";

/// What a report was made with.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Provenance {
    /// `granular-damper` version (Cargo.toml).
    pub version: String,
    /// The design, in words (`designs/paper.toml`, or the design's name).
    pub design: String,
    /// [`Design::hash`] of that design.
    pub design_hash: String,
    /// Fingerprint of the files of [`CALIBRATION_FILE`] as built into the tool.
    pub calibration_hash: String,
}

/// The start of the provenance line in every report.
const PREFIX: &str = "Provenance: granular-damper ";

impl Provenance {
    /// The provenance of a report on `design` (named `label`) made by this build.
    pub fn of(label: &str, design: &Design) -> Self {
        Provenance {
            version: env!("CARGO_PKG_VERSION").to_string(),
            design: label.to_string(),
            design_hash: design.hash(),
            calibration_hash: calibration_hash(),
        }
    }

    /// The line written into a report: "Provenance: granular-damper 0.1.0; design `x` hash
    /// `…`; calibration `designs/calibration.toml` + `designs/calibration-pocket.toml` hash `…`."
    pub fn line(&self) -> String {
        format!(
            "{PREFIX}{}; design `{}` hash `{}`; calibration `{CALIBRATION_FILE}` hash `{}`.",
            self.version, self.design, self.design_hash, self.calibration_hash
        )
    }

    /// The provenance line of a report's text, read back; `None` when it has none.
    pub fn find(text: &str) -> Option<Provenance> {
        let line = text.lines().find(|l| l.starts_with(PREFIX))?;
        let rest = &line[PREFIX.len()..];
        let (version, rest) = rest.split_once("; design `")?;
        let (design, rest) = rest.split_once("` hash `")?;
        let (design_hash, rest) = rest.split_once("`; calibration `")?;
        let (_, rest) = rest.split_once("` hash `")?;
        let (calibration_hash, _) = rest.split_once('`')?;
        Some(Provenance {
            version: version.to_string(),
            design: design.to_string(),
            design_hash: design_hash.to_string(),
            calibration_hash: calibration_hash.to_string(),
        })
    }
}

/// Fingerprint of the calibration built into this tool: both files, in that order, so that a
/// change to either makes a committed report stale.
pub fn calibration_hash() -> String {
    let both = [CALIBRATION_TOML.as_bytes(), POCKET_TOML.as_bytes()].concat();
    fingerprint(&both)
}
