//! A scene: a camera, an ambient light, a background and up to `N` spheres.

use heapless::Vec;

use crate::camera::Camera;
use crate::error::{Field, SceneError};
use crate::real::Real;
use crate::sphere::{Sphere, check_unit_color};
use crate::vector::Vec3;

/// Everything a frame depends on, with room for `N` spheres.
///
/// The sphere list is a fixed-capacity [`heapless::Vec`]: adding a sphere
/// past `N` is an error, never an allocation or a panic.
///
/// ```
/// use fixray::{Camera, Scene, SceneError, Sphere, Vec3};
/// let mut scene = Scene::<f32, 1>::new(Camera::lecture(4, 4)?, [1.0; 3], [0.0; 3])?;
/// let ball = Sphere::new(Vec3::new(0.0, 0.0, 3.0), 1.0, [0.8, 0.2, 0.4])?;
/// scene.push(ball)?;
/// assert_eq!(scene.push(ball), Err(SceneError::CapacityExceeded { capacity: 1 }));
/// # Ok::<(), SceneError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Scene<S, const N: usize> {
    camera: Camera<S>,
    ambient: [S; 3],
    background: [S; 3],
    spheres: Vec<Sphere<S>, N>,
}

impl<S: Real, const N: usize> Scene<S, N> {
    /// Creates an empty scene with ambient light `Ia` and a background
    /// colour, each component in `[0, 1]`.
    pub fn new(camera: Camera<S>, ambient: [S; 3], background: [S; 3]) -> Result<Self, SceneError> {
        check_unit_color(ambient, Field::AmbientLight)?;
        check_unit_color(background, Field::Background)?;
        Ok(Self {
            camera,
            ambient,
            background,
            spheres: Vec::new(),
        })
    }

    /// Appends a sphere; it is drawn in front of later spheres on an exact
    /// depth tie.
    pub fn push(&mut self, sphere: Sphere<S>) -> Result<(), SceneError> {
        self.spheres
            .push(sphere)
            .map_err(|_| SceneError::CapacityExceeded { capacity: N })
    }

    /// The camera.
    pub const fn camera(&self) -> &Camera<S> {
        &self.camera
    }

    /// The ambient light `Ia`.
    pub const fn ambient(&self) -> [S; 3] {
        self.ambient
    }

    /// The background colour.
    pub const fn background(&self) -> [S; 3] {
        self.background
    }

    /// The spheres, in drawing-priority order.
    pub fn spheres(&self) -> &[Sphere<S>] {
        &self.spheres
    }

    /// The same scene in another number format (and capacity), rounding
    /// each value to nearest.
    ///
    /// Fails with [`SceneError::DoesNotFit`] naming the first value the
    /// target format cannot represent, or with the validation error of the
    /// converted scene (rounding can, for example, turn a tiny radius into 0).
    ///
    /// ```
    /// use fixed::types::I8F8;
    /// use fixray::{Camera, Field, Scene, SceneError, Sphere, Vec3};
    /// let mut scene = Scene::<f64, 4>::new(Camera::lecture(4, 4)?, [1.0; 3], [0.0; 3])?;
    /// scene.push(Sphere::new(Vec3::new(0.0, 0.0, 300.0), 1.0, [0.5; 3])?)?;
    /// let err = scene.to_format::<I8F8, 4>().unwrap_err();
    /// assert!(matches!(err, SceneError::DoesNotFit { field: Field::SphereCenter(0), value: 300.0, .. }));
    /// # Ok::<(), SceneError>(())
    /// ```
    pub fn to_format<T: Real, const M: usize>(&self) -> Result<Scene<T, M>, SceneError> {
        let vector = |v: Vec3<S>, field: Field| v.try_map(|c| convert(c, field));
        let color = |c: [S; 3], field: Field| -> Result<[T; 3], SceneError> {
            Ok([
                convert(c[0], field)?,
                convert(c[1], field)?,
                convert(c[2], field)?,
            ])
        };
        let cam = &self.camera;
        let plane = cam.view_plane();
        let camera = Camera::new(
            vector(cam.eye(), Field::Eye)?,
            [
                vector(plane[0], Field::ViewPlane(0))?,
                vector(plane[1], Field::ViewPlane(1))?,
                vector(plane[2], Field::ViewPlane(2))?,
                vector(plane[3], Field::ViewPlane(3))?,
            ],
            cam.width(),
            cam.height(),
        )?;
        let mut scene = Scene::new(
            camera,
            color(self.ambient, Field::AmbientLight)?,
            color(self.background, Field::Background)?,
        )?;
        for (i, s) in self.spheres.iter().enumerate() {
            let field = Field::SphereRadius(i);
            let radius: T = convert(s.radius(), field)?;
            if radius <= T::ZERO {
                // The source radius is > 0 (validated): it vanished in T.
                return Err(SceneError::RadiusRoundsToZero {
                    field,
                    value: s.radius().to_f64(),
                    format: T::FORMAT,
                });
            }
            let sphere = Sphere::new(
                vector(s.center(), Field::SphereCenter(i))?,
                radius,
                color(s.ambient(), Field::SphereAmbient(i))?,
            )
            .map_err(|e| e.for_sphere(i))?;
            scene.push(sphere)?;
        }
        Ok(scene)
    }
}

fn convert<S: Real, T: Real>(value: S, field: Field) -> Result<T, SceneError> {
    let value = value.to_f64();
    T::checked_from_f64(value).ok_or(SceneError::DoesNotFit {
        field,
        value,
        format: T::FORMAT,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use fixed::types::{I8F8, I16F16};

    fn one_sphere(radius: f64) -> Scene<f64, 2> {
        let mut scene = Scene::new(Camera::lecture(4, 4).unwrap(), [1.0; 3], [0.0; 3]).unwrap();
        scene
            .push(Sphere::new(Vec3::new(0.0, 0.0, 3.0), radius, [0.5; 3]).unwrap())
            .unwrap();
        scene
    }

    #[test]
    fn conversion_names_the_sphere_that_breaks() {
        let mut scene = one_sphere(1.0);
        scene
            .push(Sphere::new(Vec3::new(0.0, 0.0, 3.0), 0.001, [0.5; 3]).unwrap())
            .unwrap();
        // 0.001 rounds to 0 in I8F8 (ulp 1/256): refused, naming sphere 1
        // and the radius as given.
        let err = scene.to_format::<I8F8, 2>().unwrap_err();
        assert_eq!(
            err,
            SceneError::RadiusRoundsToZero {
                field: Field::SphereRadius(1),
                value: 0.001,
                format: I8F8::FORMAT
            }
        );
        assert_eq!(
            err.to_string(),
            "sphere[1].radius = 0.001 rounds to 0 in the i8f8 format; a radius must be greater than 0"
        );
        assert!(scene.to_format::<I16F16, 2>().is_ok());
        assert_eq!(
            scene.to_format::<f64, 1>(),
            Err(SceneError::CapacityExceeded { capacity: 1 })
        );
    }

    #[test]
    fn refuses_out_of_range_light() {
        let cam = Camera::<f32>::lecture(1, 1).unwrap();
        assert!(matches!(
            Scene::<f32, 1>::new(cam, [1.5, 0.0, 0.0], [0.0; 3]),
            Err(SceneError::ColorOutOfRange {
                field: Field::AmbientLight,
                ..
            })
        ));
        assert!(matches!(
            Scene::<f32, 1>::new(cam, [1.0; 3], [0.0, f32::NAN, 0.0]),
            Err(SceneError::NotFinite {
                field: Field::Background
            })
        ));
    }

    #[test]
    fn round_trip_keeps_values() {
        let scene = one_sphere(1.0);
        let back = scene
            .to_format::<f32, 2>()
            .unwrap()
            .to_format::<f64, 2>()
            .unwrap();
        assert_eq!(back, scene);
    }
}
