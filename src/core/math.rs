//! Small vector helpers on nalgebra's 2-vectors.

/// A 2D vector [m, m/s or N, by context].
pub type Vec2 = nalgebra::Vector2<f64>;

/// The tangent `t̂ = (n_y, −n_x)` of a contact with normal `n̂` (physics convention of the
/// README "Model": with it both torques are `+F_S R`).
#[inline(always)]
pub fn tangent(n: Vec2) -> Vec2 {
    Vec2::new(n.y, -n.x)
}
