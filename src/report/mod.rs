//! Reports: terminal tables (comfy-table), Markdown, and charts (plotters).
