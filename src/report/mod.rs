//! Reports: terminal tables (comfy-table), Markdown, and charts (plotters).
pub mod charts;
pub mod design_report;
pub mod fonts;
pub mod paper_figures;
pub mod tables;
