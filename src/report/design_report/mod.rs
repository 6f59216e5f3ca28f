//! The report of `damper design`: `report.md` (inputs as resolved, summary, warnings, every
//! simulated number with its error and run time), `result.json`, `design.resolved.toml`
//! (`optimum.toml` when tuned), `job.log`, and charts as PNG + SVG.
//!
//! Rooms: [`summary`] (rows and formatters), [`text`] (the report as a [`Document`]),
//! [`charts`] (the pictures); this file writes the files.

mod charts;
mod summary;
mod text;

use std::path::{Path, PathBuf};

use super::charts::{self as chart_files, ChartError};
use crate::config::design::Design;
use crate::design::outcome::DesignOutcome;

pub use charts::phase_diagram;
use charts::{error_chart, history_chart, robustness_chart, tuning_chart};
pub use summary::{summary_rows, summary_table};
pub use text::{document, markdown};

/// Why the report could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A file or folder could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The path.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A chart failed.
    #[error(transparent)]
    Chart(#[from] ChartError),
}

/// A chart of the report.
#[derive(Debug, Clone)]
pub struct ReportChart {
    /// File stem (`phase_diagram`).
    pub stem: String,
    /// Caption in the report.
    pub caption: String,
    /// `stem.png`.
    pub png: PathBuf,
    /// `stem.svg`.
    pub svg: PathBuf,
}

/// What was written.
#[derive(Debug, Clone)]
pub struct ReportFiles {
    /// The folder.
    pub dir: PathBuf,
    /// `report.md`.
    pub markdown: PathBuf,
    /// Every file written, the charts' PNG and SVG included.
    pub files: Vec<PathBuf>,
    /// The charts.
    pub charts: Vec<ReportChart>,
}

/// Writes the report into `dir`: `report.md`, `result.json`, `design.resolved.toml`,
/// `optimum.toml` (when tuned), `job.log` (the lines in `log`) and the charts.
pub fn write(
    o: &DesignOutcome,
    design: &Design,
    dir: &Path,
    log: &[String],
) -> Result<ReportFiles, ReportError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| ReportError::Io { path, source }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let mut files = vec![];
    let mut charts_out = vec![];
    let mut skipped = vec![];
    let mut save = |chart: &dyn Fn(&Path, &str) -> Result<chart_files::ChartFiles, ChartError>,
                    stem: &str,
                    caption: String|
     -> Result<(), ReportError> {
        let f = chart(dir, stem)?;
        charts_out.push(ReportChart {
            stem: stem.into(),
            caption,
            png: f.png,
            svg: f.svg,
        });
        Ok(())
    };
    match phase_diagram(o, design) {
        Some(h) => save(
            &|d, s| chart_files::save(&h, d, s),
            "phase_diagram",
            "The operating point (●), the optimum when the box length moved it, and the robustness \
             points on the phase diagram; grey: b predicted by the scaling laws for this box and \
             grain size; hatched: the solid regimes, where no law exists"
                .into(),
        )?,
        None => skipped.push(
            "phase diagram: g = 0, the gravity-based boundaries do not apply".to_string(),
        ),
    }
    match &o.tuning {
        Some(t) => {
            for (i, v) in t.variables.iter().enumerate() {
                let c = tuning_chart(o, t, i);
                save(
                    &|d, s| chart_files::save(&c, d, s),
                    &format!("tuning_{v}"),
                    format!(
                        "{} against {v}: every evaluation of the tuner (one seed each, error bars \
                         from the run's cycles) and the confirmatory runs",
                        o.objective
                    ),
                )?;
            }
            let c = history_chart(o, t);
            save(
                &|d, s| chart_files::save(&c, d, s),
                "tuning_history",
                "The tuner's evaluations in the order it made them, and the best value so far"
                    .into(),
            )?;
        }
        None => skipped
            .push("tuning charts: the design has no [tune] section, nothing was tuned".to_string()),
    }
    if !o.robustness.is_empty() {
        let c = robustness_chart(o);
        save(
            &|d, s| chart_files::save(&c, d, s),
            "robustness",
            format!(
                "The objective at ±10 % of the amplitude and of the frequency, with the {} at 0 \
                 (same seed); the legend says whether the regime changes",
                o.robustness_of
            ),
        )?;
    }
    let c = error_chart(o);
    save(
        &|d, s| chart_files::save(&c, d, s),
        "error_vs_time",
        "Relative error of b against the run time it cost: each confirmatory run, the mean over seeds, and the 1/√t law"
            .into(),
    )?;
    for c in &charts_out {
        files.push(c.png.clone());
        files.push(c.svg.clone());
    }
    let mut put = |name: &str, text: &str| -> Result<PathBuf, ReportError> {
        let p = dir.join(name);
        std::fs::write(&p, text).map_err(io(&p))?;
        files.push(p.clone());
        Ok(p)
    };
    put("design.resolved.toml", &o.resolved_toml)?;
    if let Some(t) = &o.optimum_toml {
        put("optimum.toml", t)?;
    }
    let json =
        serde_json::to_string_pretty(o).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"));
    put("result.json", &json)?;
    put("job.log", &(log.join("\n") + "\n"))?;
    let md = markdown(o, design, &charts_out, &skipped);
    let markdown = put("report.md", &md)?;
    Ok(ReportFiles {
        dir: dir.to_path_buf(),
        markdown,
        files,
        charts: charts_out,
    })
}
