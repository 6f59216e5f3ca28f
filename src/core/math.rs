//! Small vector helpers on nalgebra's 2- and 3-vectors, and the [`Vector`] and [`Spin`] traits
//! through which the dimension-generic core does arithmetic (see [`super::space`]).

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

/// A 2D vector [m, m/s or N, by context].
pub type Vec2 = nalgebra::Vector2<f64>;

/// A 3D vector [m, m/s, N, rad/s or N m, by context]; `y` is up, `x` the shaking direction and
/// `z` the depth of the box.
pub type Vec3 = nalgebra::Vector3<f64>;

/// The larger of two numbers, `b` if either is NaN, in one instruction on the force pass's
/// critical path (`f64::max` adds four to order NaN). It equals `a.max(b)` but for a NaN `b`
/// (and the sign of equal zeros); the callers' `b` is never NaN (`reports/performance.md`).
#[inline(always)]
pub fn larger(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// The smaller of two numbers, `b` if either is NaN (see [`larger`]).
#[inline(always)]
pub fn smaller(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

/// The tangent `t̂ = (n_y, −n_x)` of a contact with normal `n̂` (physics convention of the
/// README "The model": with it both torques are `+F_S R`).
#[inline(always)]
pub fn tangent(n: Vec2) -> Vec2 {
    Vec2::new(n.y, -n.x)
}

/// What [`Vector`] and [`Spin`] share: plain values that add and scale by a number, shared
/// between the threads of the parallel step.
pub trait Linear:
    Copy
    + Debug
    + PartialEq
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Mul<f64, Output = Self>
    + AddAssign
{
    /// Number of components (1 for a 2D spin, 2 or 3 for a vector).
    const COMPONENTS: usize;
    /// Component `k < COMPONENTS` (x, y, z).
    fn component(&self, k: usize) -> f64;
    /// The value whose component `k` is `f(k)`.
    fn from_components(f: impl FnMut(usize) -> f64) -> Self;
}

impl Linear for f64 {
    const COMPONENTS: usize = 1;
    fn component(&self, _k: usize) -> f64 {
        *self
    }
    fn from_components(mut f: impl FnMut(usize) -> f64) -> Self {
        f(0)
    }
}

impl Linear for Vec2 {
    const COMPONENTS: usize = 2;
    fn component(&self, k: usize) -> f64 {
        self[k]
    }
    fn from_components(mut f: impl FnMut(usize) -> f64) -> Self {
        Vec2::from_fn(|k, _| f(k))
    }
}

impl Linear for Vec3 {
    const COMPONENTS: usize = 3;
    fn component(&self, k: usize) -> f64 {
        self[k]
    }
    fn from_components(mut f: impl FnMut(usize) -> f64) -> Self {
        Vec3::from_fn(|k, _| f(k))
    }
}

/// What the core needs of a position, velocity or force vector. Each method forwards to
/// nalgebra, so generic code does exactly the floating-point operations the 2D code did.
pub trait Vector:
    Linear + Sub<Output = Self> + Div<f64, Output = Self> + Neg<Output = Self> + SubAssign
{
    /// The zero vector.
    fn zeros() -> Self;
    /// `(x, 0, …)`: a velocity along the shaking direction.
    fn along_x(x: f64) -> Self;
    /// Scalar product.
    fn dot(&self, other: &Self) -> f64;
    /// `|v|²`.
    fn norm_squared(&self) -> f64;
    /// Component along the shaking direction.
    fn x(&self) -> f64;
    /// Height (component along `y`, against gravity).
    fn height(&self) -> f64;
    /// The height, for writing.
    fn height_mut(&mut self) -> &mut f64;
    /// Depth (component along `z`; `None` in 2D).
    fn depth(&self) -> Option<f64>;
    /// Whether every component is finite.
    fn is_finite(&self) -> bool;
    /// The part in the plane of motion `(x, y)`: the velocity field's view (identity in 2D).
    fn in_plane(&self) -> Vec2;
}

/// The methods both nalgebra vectors implement alike: zero, dot product, norm, `x`, height.
macro_rules! nalgebra_vector_common {
    ($t:ty) => {
        #[inline(always)]
        fn zeros() -> Self {
            <$t>::zeros()
        }
        #[inline(always)]
        fn dot(&self, other: &Self) -> f64 {
            nalgebra::Matrix::dot(self, other)
        }
        #[inline(always)]
        fn norm_squared(&self) -> f64 {
            nalgebra::Matrix::norm_squared(self)
        }
        #[inline(always)]
        fn x(&self) -> f64 {
            self.x
        }
        #[inline(always)]
        fn height(&self) -> f64 {
            self.y
        }
        #[inline(always)]
        fn height_mut(&mut self) -> &mut f64 {
            &mut self.y
        }
    };
}

impl Vector for Vec2 {
    nalgebra_vector_common!(Vec2);
    #[inline(always)]
    fn along_x(x: f64) -> Self {
        Vec2::new(x, 0.0)
    }
    #[inline(always)]
    fn depth(&self) -> Option<f64> {
        None
    }
    #[inline(always)]
    fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }
    #[inline(always)]
    fn in_plane(&self) -> Vec2 {
        *self
    }
}

impl Vector for Vec3 {
    nalgebra_vector_common!(Vec3);
    #[inline(always)]
    fn along_x(x: f64) -> Self {
        Vec3::new(x, 0.0, 0.0)
    }
    #[inline(always)]
    fn depth(&self) -> Option<f64> {
        Some(self.z)
    }
    #[inline(always)]
    fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }
    #[inline(always)]
    fn in_plane(&self) -> Vec2 {
        Vec2::new(self.x, self.y)
    }
}

/// What the core needs of an angular velocity or a torque: a scalar about `z` in 2D
/// (counter-clockwise positive), a vector in 3D.
pub trait Spin: Linear {
    /// No spin.
    fn zero() -> Self;
    /// Scalar product (`Ω₁Ω₂` in 2D): `(ω k)·ω` is the rotational energy term `k ω²`.
    fn dot(&self, other: &Self) -> f64;
    /// Whether every component is finite.
    fn is_finite(&self) -> bool;
}

impl Spin for f64 {
    #[inline(always)]
    fn zero() -> Self {
        0.0
    }
    #[inline(always)]
    fn dot(&self, other: &Self) -> f64 {
        self * other
    }
    #[inline(always)]
    fn is_finite(&self) -> bool {
        f64::is_finite(*self)
    }
}

impl Spin for Vec3 {
    #[inline(always)]
    fn zero() -> Self {
        Vec3::zeros()
    }
    #[inline(always)]
    fn dot(&self, other: &Self) -> f64 {
        nalgebra::Matrix::dot(self, other)
    }
    #[inline(always)]
    fn is_finite(&self) -> bool {
        Vector::is_finite(self)
    }
}
