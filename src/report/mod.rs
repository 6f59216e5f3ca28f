//! Reports: terminal tables (comfy-table), Markdown, and charts (plotters).
pub mod charts;
pub mod fonts;
pub mod paper_figures;
pub mod tables;
