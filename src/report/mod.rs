//! Reports: terminal tables (comfy-table), Markdown, and charts (plotters).
pub mod charts;
pub mod convergence;
pub mod design_report;
pub mod fonts;
pub mod paper_figures;
pub mod regime;
pub mod tables;
