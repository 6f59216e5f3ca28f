//! Reports: terminal tables (comfy-table), written reports as one [`document::Document`]
//! rendered to Markdown ([`markdown`]) and to self-contained HTML ([`html`]), charts (plotters)
//! and pictures of the bed ([`snapshots`]).
pub mod charts;
pub mod convergence;
pub mod design_report;
pub mod document;
pub mod fonts;
pub mod html;
pub mod markdown;
pub mod paper_figures;
pub mod pockets;
pub mod provenance;
pub mod regime;
pub mod response;
pub mod snapshots;
pub mod tables;
