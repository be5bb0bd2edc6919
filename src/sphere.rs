//! A sphere with an ambient material.

use crate::error::{Field, SceneError};
use crate::real::Real;
use crate::vector::Vec3;

/// A sphere: centre `q`, radius `r > 0` and ambient coefficients
/// `ρa ∈ [0, 1]³`.
///
/// ```
/// use fixray::{Sphere, Vec3};
/// let s = Sphere::new(Vec3::new(0.0f32, 0.0, 3.0), 1.0, [0.8, 0.2, 0.4]).unwrap();
/// assert_eq!(s.radius(), 1.0);
/// assert!(Sphere::new(Vec3::new(0.0f32, 0.0, 3.0), 0.0, [0.8, 0.2, 0.4]).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere<S> {
    center: Vec3<S>,
    radius: S,
    ambient: [S; 3],
}

impl<S: Real> Sphere<S> {
    /// Creates a sphere, refusing a radius ≤ 0, a non-finite value or an
    /// ambient coefficient outside `[0, 1]`.
    pub fn new(center: Vec3<S>, radius: S, ambient: [S; 3]) -> Result<Self, SceneError> {
        check_finite(center.to_array(), Field::SphereCenter(0))?;
        check_finite([radius], Field::SphereRadius(0))?;
        if radius <= S::ZERO {
            return Err(SceneError::NonPositiveRadius {
                field: Field::SphereRadius(0),
                value: radius.to_f64(),
            });
        }
        check_unit_color(ambient, Field::SphereAmbient(0))?;
        Ok(Self {
            center,
            radius,
            ambient,
        })
    }

    /// The centre `q`.
    pub const fn center(&self) -> Vec3<S> {
        self.center
    }

    /// The radius `r`, always `> 0`.
    pub const fn radius(&self) -> S {
        self.radius
    }

    /// The ambient coefficients `ρa`, each in `[0, 1]`.
    pub const fn ambient(&self) -> [S; 3] {
        self.ambient
    }
}

/// Refuses NaN and ±inf.
pub(crate) fn check_finite<S: Real, const K: usize>(
    values: [S; K],
    field: Field,
) -> Result<(), SceneError> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(SceneError::NotFinite { field })
    }
}

/// Refuses a colour component outside `[0, 1]` (or not finite).
pub(crate) fn check_unit_color<S: Real>(color: [S; 3], field: Field) -> Result<(), SceneError> {
    check_finite(color, field)?;
    for c in color {
        let value = c.to_f64();
        if !(0.0..=1.0).contains(&value) {
            return Err(SceneError::ColorOutOfRange { field, value });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use fixed::types::I8F8;

    #[test]
    fn refuses_bad_spheres() {
        let c = Vec3::new(0.0f64, 0.0, 3.0);
        let rho = [0.5; 3];
        assert!(matches!(
            Sphere::new(c, -1.0, rho),
            Err(SceneError::NonPositiveRadius { .. })
        ));
        assert!(matches!(
            Sphere::new(c, f64::NAN, rho),
            Err(SceneError::NotFinite {
                field: Field::SphereRadius(0)
            })
        ));
        let nan_center = Vec3::new(0.0, f64::INFINITY, 0.0);
        assert!(matches!(
            Sphere::new(nan_center, 1.0, rho),
            Err(SceneError::NotFinite {
                field: Field::SphereCenter(0)
            })
        ));
        assert!(
            matches!(Sphere::new(c, 1.0, [0.5, 1.01, 0.5]), Err(SceneError::ColorOutOfRange { value, .. }) if value == 1.01)
        );
        assert!(matches!(
            Sphere::new(c, 1.0, [-0.0, 0.5, -0.01]),
            Err(SceneError::ColorOutOfRange { .. })
        ));
        assert!(Sphere::new(c, 1e-300, [0.0, 1.0, 0.0]).is_ok());
    }

    #[test]
    fn smallest_fixed_radius_is_accepted() {
        let c = Vec3::new(I8F8::ZERO, I8F8::ZERO, I8F8::ONE);
        assert!(Sphere::new(c, I8F8::DELTA, [I8F8::ZERO; 3]).is_ok());
        assert!(Sphere::new(c, I8F8::ZERO, [I8F8::ZERO; 3]).is_err());
    }
}
