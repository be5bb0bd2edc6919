//! A point light source.

use crate::error::{Field, SceneError};
use crate::real::Real;
use crate::sphere::color_to_f32;
use crate::validate::{check_finite, check_unit_color};
use crate::vector::Vec3;

/// A point light: a position and an intensity `Ip ∈ [0, 1]³`.
///
/// The position is geometry, in the number format `S`, as the spheres'
/// centres are; the intensity is a colour, kept in `f32` whatever the
/// format (see [`crate::Sphere`]).
///
/// A point `p` of a sphere with unit normal `N` receives
/// `Ip·ρd·max(0, N·L)` from the light (`L` the unit vector from `p` to the
/// light) iff the segment from `p` to the light meets no other sphere: see
/// [`crate::Scene`] for the whole model and its rules.
///
/// ```
/// use fixray::{Field, Light, SceneError, Vec3};
/// let lamp = Light::new(Vec3::new(2.0f32, 3.0, -1.0), [1.0, 0.9, 0.8])?;
/// assert_eq!(lamp.intensity(), [1.0, 0.9f32 as f64, 0.8f32 as f64]);
/// assert!(matches!(
///     Light::new(Vec3::new(0.0f32, 0.0, 0.0), [1.2, 0.0, 0.0]),
///     Err(SceneError::ColorOutOfRange { field: Field::LightIntensity(None), .. })
/// ));
/// # Ok::<(), SceneError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Light<S> {
    position: Vec3<S>,
    intensity: [f32; 3],
}

impl<S: Real> Light<S> {
    /// Creates a light, refusing a non-finite position or an intensity
    /// component outside `[0, 1]`.
    pub fn new(position: Vec3<S>, intensity: [f64; 3]) -> Result<Self, SceneError> {
        check_finite(&position.to_f64().to_array(), Field::LightPosition(None))?;
        check_unit_color(intensity, Field::LightIntensity(None))?;
        Ok(Self::from_checked(position, intensity))
    }

    /// A light whose values the caller has checked.
    pub(crate) fn from_checked(position: Vec3<S>, intensity: [f64; 3]) -> Self {
        Self {
            position,
            intensity: color_to_f32(intensity),
        }
    }

    /// The position.
    pub const fn position(&self) -> Vec3<S> {
        self.position
    }

    /// The intensity `Ip`, as stored (the given values rounded to `f32`).
    pub fn intensity(&self) -> [f64; 3] {
        self.intensity.map(f64::from)
    }
}
