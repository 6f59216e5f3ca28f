//! Reports: terminal tables (comfy-table), Markdown, and charts (plotters).
pub mod tables;
