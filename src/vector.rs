//! A three-component vector over any [`Real`].

use crate::real::Real;

/// A point or direction in 3-D space.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Vec3<S> {
    /// x, to the right in the lecture's default camera.
    pub x: S,
    /// y, up.
    pub y: S,
    /// z, into the screen.
    pub z: S,
}

impl<S> Vec3<S> {
    /// Creates a vector.
    ///
    /// ```
    /// use fixray::Vec3;
    /// let v = Vec3::new(1.0f32, 2.0, 3.0);
    /// assert_eq!(v.y, 2.0);
    /// ```
    pub const fn new(x: S, y: S, z: S) -> Self {
        Self { x, y, z }
    }

    /// Applies `f` to each component.
    // `#[inline]` here and on `map_with`, `saturating_add` and
    // `saturating_dot`: they are the per-pixel path's inner loop (a ray's
    // direction, each sphere's test). Without the hint LLVM kept
    // `map_with` a call per sphere test; with it an f32 frame of the bench
    // takes about 15 % less on the host.
    #[inline]
    pub fn map<T>(self, mut f: impl FnMut(S) -> T) -> Vec3<T> {
        Vec3::new(f(self.x), f(self.y), f(self.z))
    }

    /// Applies `f` to each component, failing with the first error.
    ///
    /// ```
    /// use fixray::Vec3;
    /// use fixed::types::I8F8;
    /// let v = Vec3::new(1.0, 200.0, 3.0);
    /// assert!(v.try_map(|c| I8F8::checked_from_num(c).ok_or(c)).is_err());
    /// ```
    pub fn try_map<T, E>(self, mut f: impl FnMut(S) -> Result<T, E>) -> Result<Vec3<T>, E> {
        Ok(Vec3::new(f(self.x)?, f(self.y)?, f(self.z)?))
    }

    /// Combines two vectors component-wise.
    #[inline]
    pub fn map_with<T, U>(self, other: Vec3<T>, mut f: impl FnMut(S, T) -> U) -> Vec3<U> {
        Vec3::new(f(self.x, other.x), f(self.y, other.y), f(self.z, other.z))
    }

    /// The components as an array.
    pub fn to_array(self) -> [S; 3] {
        [self.x, self.y, self.z]
    }
}

impl<S: Real> Vec3<S> {
    /// Component-wise sum, clamped to the format's range.
    #[inline]
    pub fn saturating_add(self, rhs: Self) -> Self {
        Vec3::new(
            self.x.saturating_add(rhs.x),
            self.y.saturating_add(rhs.y),
            self.z.saturating_add(rhs.z),
        )
    }

    /// The dot product, clamped to the format's range.
    ///
    /// Each product and each partial sum saturates, so an out-of-range dot
    /// product gives MAX or MIN, never a wrapped value. The render path keeps
    /// both vectors at most `W` long, where `3·W²` fits (see [`Real`]).
    #[inline]
    pub fn saturating_dot(self, rhs: Self) -> S {
        self.x
            .saturating_mul_nearest(rhs.x)
            .saturating_add(self.y.saturating_mul_nearest(rhs.y))
            .saturating_add(self.z.saturating_mul_nearest(rhs.z))
    }

    /// `(self − rhs) · 2^−shift` per component, without intermediate
    /// overflow (see [`Real::saturating_scaled_diff`]).
    pub fn saturating_scaled_diff(self, rhs: Self, shift: i32) -> Self {
        Vec3::new(
            self.x.saturating_scaled_diff(rhs.x, shift),
            self.y.saturating_scaled_diff(rhs.y, shift),
            self.z.saturating_scaled_diff(rhs.z, shift),
        )
    }

    /// The vector in `f64`.
    pub fn to_f64(self) -> Vec3<f64> {
        self.map(Real::to_f64)
    }
}

impl Vec3<f64> {
    /// Difference, for the f64 reference and the analysis.
    pub fn minus(self, rhs: Self) -> Self {
        Vec3::new(self.x - rhs.x, self.y - rhs.y, self.z - rhs.z)
    }

    /// Sum, for the f64 reference and the analysis.
    pub fn plus(self, rhs: Self) -> Self {
        Vec3::new(self.x + rhs.x, self.y + rhs.y, self.z + rhs.z)
    }

    /// Scalar multiple.
    pub fn scale(self, k: f64) -> Self {
        self.map(|c| c * k)
    }

    /// Dot product.
    pub fn dot(self, rhs: Self) -> f64 {
        self.x * rhs.x + self.y * rhs.y + self.z * rhs.z
    }

    /// Cross product.
    pub fn cross(self, rhs: Self) -> Self {
        Vec3::new(
            self.y * rhs.z - self.z * rhs.y,
            self.z * rhs.x - self.x * rhs.z,
            self.x * rhs.y - self.y * rhs.x,
        )
    }

    /// Euclidean length.
    pub fn length(self) -> f64 {
        libm::sqrt(self.dot(self))
    }

    /// The largest absolute component.
    pub fn max_abs(self) -> f64 {
        libm::fabs(self.x)
            .max(libm::fabs(self.y))
            .max(libm::fabs(self.z))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fixed::types::I16F16;

    #[test]
    fn dot_saturates_instead_of_wrapping() {
        let big = Vec3::new(I16F16::MAX, I16F16::MAX, I16F16::MAX);
        assert_eq!(big.saturating_dot(big), I16F16::MAX);
        let neg = Vec3::new(I16F16::MIN, I16F16::MIN, I16F16::MIN);
        assert_eq!(big.saturating_dot(neg), I16F16::MIN);
    }

    #[test]
    fn f64_helpers() {
        let a = Vec3::new(1.0, 0.0, 0.0);
        let b = Vec3::new(0.0, 1.0, 0.0);
        assert_eq!(a.cross(b), Vec3::new(0.0, 0.0, 1.0));
        assert_eq!(a.plus(b).minus(b), a);
        assert_eq!(Vec3::new(3.0, -4.0, 0.0).length(), 5.0);
        assert_eq!(Vec3::new(3.0, -4.0, 0.0).max_abs(), 4.0);
    }
}
