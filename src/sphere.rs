//! A sphere with an ambient and a diffuse material.

use crate::error::{Field, SceneError};
use crate::real::Real;
use crate::validate::{check_finite, check_unit_color};
use crate::vector::Vec3;

/// A sphere: centre `q`, radius `r > 0`, ambient coefficients
/// `ρa ∈ [0, 1]³` and diffuse coefficients `ρd ∈ [0, 1]³` (0 unless set
/// with [`Sphere::with_diffuse`]: ambient only, the lecture's model).
///
/// The geometry is in the number format `S`; `ρa` and `ρd` are colours, kept in
/// `f32` whatever the format, so that no format's precision changes it
/// (it is quantized once, with the light, when a renderer is prepared, and
/// the reference quantizes the same values). `f32` holds each coefficient
/// to within 2^−25 relative, far below one level of 1/255, and keeps a
/// sphere of `I16F16` as small as its geometry's format would.
///
/// ```
/// use fixray::{Field, SceneError, Sphere, Vec3};
/// let s = Sphere::new(Vec3::new(0.0f32, 0.0, 3.0), 1.0, [0.8, 0.2, 0.4]).unwrap();
/// assert_eq!(s.radius(), 1.0);
/// // On its own, a sphere has no index in a scene: the error names none.
/// assert_eq!(
///     Sphere::new(Vec3::new(0.0f32, 0.0, 3.0), 0.0, [0.8, 0.2, 0.4]),
///     Err(SceneError::NonPositiveRadius { field: Field::SphereRadius(None), value: 0.0 })
/// );
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere<S> {
    center: Vec3<S>,
    radius: S,
    ambient: [f32; 3],
    diffuse: [f32; 3],
}

impl<S: Real> Sphere<S> {
    /// Creates a sphere, refusing a radius ≤ 0, a non-finite value or an
    /// ambient coefficient outside `[0, 1]`. The radius is judged on its
    /// value in `S`, exactly: the smallest positive value is accepted.
    pub fn new(center: Vec3<S>, radius: S, ambient: [f64; 3]) -> Result<Self, SceneError> {
        check_finite(&center.to_f64().to_array(), Field::SphereCenter(None))?;
        check_finite(&[radius.to_f64()], Field::SphereRadius(None))?;
        // Exact in `S`; `to_f64` keeps the sign of every non-zero value.
        if radius <= S::ZERO {
            return Err(SceneError::NonPositiveRadius {
                field: Field::SphereRadius(None),
                value: radius.to_f64(),
            });
        }
        check_unit_color(ambient, Field::SphereAmbient(None))?;
        Ok(Self::from_checked(center, radius, ambient))
    }

    /// A sphere whose values the caller has checked
    /// ([`crate::validate::check_sphere`]).
    pub(crate) fn from_checked(center: Vec3<S>, radius: S, ambient: [f64; 3]) -> Self {
        Self {
            center,
            radius,
            ambient: color_to_f32(ambient),
            diffuse: [0.0; 3],
        }
    }

    /// The same sphere with diffuse coefficients `ρd`, each in `[0, 1]`:
    /// the share of each light's intensity it reflects (see
    /// [`crate::Light`]). Refuses a component outside `[0, 1]`.
    ///
    /// ```
    /// use fixray::{Sphere, Vec3};
    /// let s = Sphere::new(Vec3::new(0.0f32, 0.0, 3.0), 1.0, [0.2; 3])?.with_diffuse([0.5, 0.25, 0.0])?;
    /// assert_eq!(s.diffuse(), [0.5, 0.25, 0.0]);
    /// # Ok::<(), fixray::SceneError>(())
    /// ```
    pub fn with_diffuse(self, diffuse: [f64; 3]) -> Result<Self, SceneError> {
        check_unit_color(diffuse, Field::SphereDiffuse(None))?;
        Ok(self.with_checked_diffuse(diffuse))
    }

    /// [`Sphere::with_diffuse`] of coefficients the caller has checked.
    pub(crate) fn with_checked_diffuse(self, diffuse: [f64; 3]) -> Self {
        Self {
            diffuse: color_to_f32(diffuse),
            ..self
        }
    }

    /// The centre `q`.
    pub const fn center(&self) -> Vec3<S> {
        self.center
    }

    /// The radius `r`, always `> 0`.
    pub const fn radius(&self) -> S {
        self.radius
    }

    /// The ambient coefficients `ρa`, each in `[0, 1]`, as stored (the
    /// given values rounded to `f32`).
    pub fn ambient(&self) -> [f64; 3] {
        self.ambient.map(f64::from)
    }

    /// The diffuse coefficients `ρd`, each in `[0, 1]`, as stored.
    pub fn diffuse(&self) -> [f64; 3] {
        self.diffuse.map(f64::from)
    }

    /// Whether the sphere reflects any light: some `ρd` component is
    /// above 0. A sphere that does not is ambient only, whatever the
    /// lights, and costs nothing more than in an unlit scene.
    pub fn is_diffuse(&self) -> bool {
        self.diffuse.iter().any(|&c| c > 0.0)
    }
}

/// A colour in `[0, 1]³` rounded to nearest in `f32`: it stays in `[0, 1]`.
pub(crate) fn color_to_f32(c: [f64; 3]) -> [f32; 3] {
    let [r, g, b] = c;
    [r as f32, g as f32, b as f32]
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
                field: Field::SphereRadius(None)
            })
        ));
        let nan_center = Vec3::new(0.0, f64::INFINITY, 0.0);
        assert!(matches!(
            Sphere::new(nan_center, 1.0, rho),
            Err(SceneError::NotFinite {
                field: Field::SphereCenter(None)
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
        assert!(Sphere::new(c, I8F8::DELTA, [0.0; 3]).is_ok());
        assert!(Sphere::new(c, I8F8::ZERO, [0.0; 3]).is_err());
        assert!(Sphere::new(c, -I8F8::DELTA, [0.0; 3]).is_err());
        // Colours are not values of the format: 0.9 stays 0.9 in I8F8.
        let s = Sphere::new(c, I8F8::ONE, [0.9, 1.0, 0.1]).unwrap();
        assert_eq!(s.ambient(), [0.9f32, 1.0, 0.1].map(f64::from));
    }
}
