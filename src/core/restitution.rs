//! Coefficient of restitution of the viscoelastic Hertz contact (README "Model", physics §5).
