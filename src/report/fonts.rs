//! Embedded fonts for the charts.
//!
//! plotters is built with its `ab_glyph` text renderer and no system font lookup, so every chart
//! draws with the DejaVu Sans faces embedded by the `dejavu` crate (DejaVu fonts licence:
//! Bitstream Vera / public-domain changes; keep its notice with binary distributions). They cover
//! Greek letters, sub/superscript digits and the usual math signs (`ω`, `Γ`, `₀`, `⁻²`, `×`, `√`).
//!
//! The faces are registered once per process under the family name [`FAMILY`], regular and bold.

use std::sync::OnceLock;

use plotters::style::{register_font, FontStyle};

/// Family name under which the embedded faces are registered; every chart text uses it.
pub const FAMILY: &str = "sans-serif";

static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();

/// Registers DejaVu Sans (normal and bold) under [`FAMILY`]. Cheap after the first call;
/// thread-safe. Returns a message if a face could not be parsed (it never happens with the
/// bundled bytes, but it is reported rather than panicking).
pub fn ensure_registered() -> Result<(), String> {
    REGISTERED
        .get_or_init(|| {
            register_font(FAMILY, FontStyle::Normal, dejavu::sans::regular())
                .map_err(|_| "embedded DejaVu Sans regular is not a valid font".to_string())?;
            register_font(FAMILY, FontStyle::Bold, dejavu::sans::bold())
                .map_err(|_| "embedded DejaVu Sans bold is not a valid font".to_string())?;
            Ok(())
        })
        .clone()
}
