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
        let cam = &self.camera;
        Scene::from_f64_values(
            cam.eye().to_f64(),
            cam.view_plane().map(Vec3::to_f64),
            cam.width(),
            cam.height(),
            self.ambient.map(Real::to_f64),
            self.background.map(Real::to_f64),
            self.spheres.iter().map(|s| {
                (
                    s.center().to_f64(),
                    s.radius().to_f64(),
                    s.ambient().map(Real::to_f64),
                )
            }),
        )
    }

    /// A scene in this format from its values in `f64`: eye, view-plane
    /// corners (TL, TR, BR, BL), grid size, ambient light, background and
    /// the spheres as (centre, radius, `ρa`), in priority order.
    ///
    /// Each value is rounded to nearest, and the result is validated as the
    /// constructors do. [`Scene::to_format`] is this function; firmware can
    /// call it on constants without an `f64` copy of the scene on the stack.
    /// Fails with [`SceneError::DoesNotFit`] naming the first value the
    /// format cannot represent, [`SceneError::RadiusRoundsToZero`] for a
    /// positive radius that vanishes in it, or a validation error.
    ///
    /// ```
    /// use fixed::types::I8F8;
    /// use fixray::{Field, Scene, SceneError, Vec3};
    /// let plane = [[-1.0, 1.0], [1.0, 1.0], [1.0, -1.0], [-1.0, -1.0]].map(|[x, y]| Vec3::new(x, y, 0.0));
    /// let sphere = (Vec3::new(0.0, 0.0, 3.0), 0.001, [0.5; 3]);
    /// let err = Scene::<I8F8, 1>::from_f64_values(Vec3::new(0.0, 0.0, -1.0), plane, 4, 4, [1.0; 3], [0.0; 3], [sphere]);
    /// assert!(matches!(err, Err(SceneError::RadiusRoundsToZero { field: Field::SphereRadius(0), .. })));
    /// ```
    pub fn from_f64_values<I>(
        eye: Vec3<f64>,
        view_plane: [Vec3<f64>; 4],
        width: u32,
        height: u32,
        ambient: [f64; 3],
        background: [f64; 3],
        spheres: I,
    ) -> Result<Self, SceneError>
    where
        I: IntoIterator<Item = (Vec3<f64>, f64, [f64; 3])>,
    {
        let vector = |v: Vec3<f64>, field: Field| v.try_map(|c| convert(c, field));
        let color = |c: [f64; 3], field: Field| -> Result<[S; 3], SceneError> {
            Ok([
                convert(c[0], field)?,
                convert(c[1], field)?,
                convert(c[2], field)?,
            ])
        };
        let camera = Camera::new(
            vector(eye, Field::Eye)?,
            [
                vector(view_plane[0], Field::ViewPlane(0))?,
                vector(view_plane[1], Field::ViewPlane(1))?,
                vector(view_plane[2], Field::ViewPlane(2))?,
                vector(view_plane[3], Field::ViewPlane(3))?,
            ],
            width,
            height,
        )?;
        let mut scene = Scene::new(
            camera,
            color(ambient, Field::AmbientLight)?,
            color(background, Field::Background)?,
        )?;
        for (i, (center, radius_value, rho)) in spheres.into_iter().enumerate() {
            let field = Field::SphereRadius(i);
            let radius: S = convert(radius_value, field)?;
            if radius <= S::ZERO && radius_value > 0.0 {
                return Err(SceneError::RadiusRoundsToZero {
                    field,
                    value: radius_value,
                    format: S::FORMAT,
                });
            }
            let sphere = Sphere::new(
                vector(center, Field::SphereCenter(i))?,
                radius,
                color(rho, Field::SphereAmbient(i))?,
            )
            .map_err(|e| e.for_sphere(i))?;
            scene.push(sphere)?;
        }
        Ok(scene)
    }

    /// The same scene at another resolution: the camera's eye and view
    /// plane are kept, and the grid becomes `width` columns × `height` rows.
    /// Fails with [`SceneError::ResolutionOutOfRange`] outside
    /// `1..=MAX_RESOLUTION`, as [`Camera::new`] does.
    ///
    /// ```
    /// use fixray::{Camera, Scene, SceneError};
    /// use embedded_graphics_core::geometry::Size;
    /// let scene = Scene::<f32, 1>::new(Camera::lecture(160, 120)?, [1.0; 3], [0.0; 3])?;
    /// assert_eq!(scene.with_size(64, 48)?.camera().size(), Size::new(64, 48));
    /// assert!(matches!(scene.with_size(0, 48), Err(SceneError::ResolutionOutOfRange { .. })));
    /// # Ok::<(), SceneError>(())
    /// ```
    pub fn with_size(&self, width: u32, height: u32) -> Result<Self, SceneError> {
        let camera = Camera::new(self.camera.eye(), self.camera.view_plane(), width, height)?;
        Ok(Self {
            camera,
            ..self.clone()
        })
    }
}

fn convert<T: Real>(value: f64, field: Field) -> Result<T, SceneError> {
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
