//! The rigid box: flat walls as half-planes, in the box frame `[0, L] × [0, H]`.

/// The inner box. In the lab frame the left wall is at `x_box(t)`, the right wall at
/// `x_box(t) + length`, the floor at `y = 0` and the lid (if any) at `y = height`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Container {
    /// Inner length `L` along the shaking direction [m].
    pub length: f64,
    /// Inner height [m]; `None` is an open top (side walls without end).
    pub height: Option<f64>,
}
