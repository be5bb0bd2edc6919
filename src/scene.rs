//! A scene: a camera, an ambient light, a background, up to `N` spheres and
//! up to `L` point lights.

use heapless::Vec;

use crate::camera::{Camera, convert_checked, convert_point, from_raw, from_raw_point};
use crate::error::{Field, SceneError};
use crate::format::Format;
use crate::light::Light;
use crate::real::Real;
use crate::sphere::{Sphere, color_to_f32};
use crate::validate::{
    check_camera, check_light, check_light_given, check_sphere, check_sphere_given,
    check_unit_color, read_exactly, read_light_exactly,
};
use crate::vector::Vec3;

/// Everything a frame depends on, with room for `N` spheres and `L` point
/// lights (none by default: the lecture's ambient-only model, at no cost).
///
/// The geometry (camera, centres, radii) is in the number format `S`. The
/// colours (`Ia`, the background, each sphere's `ρa`) are kept in `f32`
/// whatever `S` (see [`Sphere`]): they are quantized once, when a renderer
/// is prepared, from the same values the reference uses, so no format's
/// precision changes them.
///
/// The sphere list is a fixed-capacity [`heapless::Vec`]: adding a sphere
/// past `N` is an error, never an allocation or a panic. So is the light
/// list, of capacity `L`.
///
/// # Lights
///
/// A pixel showing sphere `i` at the point `p`, with unit outward normal
/// `N`, gets
///
/// `Ia·ρa + Σ over the lights visible from p of Ip·ρd·max(0, N·L)`,
///
/// `L` the unit vector from `p` to the light, each channel clamped to
/// `[0, 1]` and then quantized as the ambient colour is
/// ([`crate::quantize`]). A light is visible from `p` iff the segment from
/// `p` to it meets no *other* sphere at a parameter `0 < t < 1` of the
/// lecture's quadratic: hard shadows.
///
/// The hit sphere itself is left out of its own shadow test, and that is
/// exact, not an approximation: a sphere is convex, so the segment from a
/// point on it to a light passes through it iff `N·L < 0`, where the
/// diffuse term is 0 already. Testing it would only let the rounding of `p`
/// decide the `t ≈ 0` root, which is what speckles a surface with "shadow
/// acne". A light on or inside sphere `i` lights none of its outer
/// surface (`N·L ≤ 0` everywhere on it), and a light inside another sphere
/// is hidden from every point outside that sphere.
///
/// A scene in `f64` is the plain description (as read from a file or built
/// in code); [`Scene::to_format`] is the one conversion to a format, and
/// [`Scene::check_format`] the check it makes.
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
pub struct Scene<S, const N: usize, const L: usize = 0> {
    camera: Camera<S>,
    ambient: [f32; 3],
    background: [f32; 3],
    spheres: Vec<Sphere<S>, N>,
    lights: Vec<Light<S>, L>,
}

impl<S: Real, const N: usize, const L: usize> Scene<S, N, L> {
    /// Creates an empty scene with ambient light `Ia` and a background
    /// colour, each component in `[0, 1]`.
    pub fn new(
        camera: Camera<S>,
        ambient: [f64; 3],
        background: [f64; 3],
    ) -> Result<Self, SceneError> {
        check_unit_color(ambient, Field::AmbientLight)?;
        check_unit_color(background, Field::Background)?;
        Ok(Self {
            camera,
            ambient: color_to_f32(ambient),
            background: color_to_f32(background),
            spheres: Vec::new(),
            lights: Vec::new(),
        })
    }

    /// Appends a sphere; it is drawn in front of later spheres on an exact
    /// depth tie.
    pub fn push(&mut self, sphere: Sphere<S>) -> Result<(), SceneError> {
        self.spheres
            .push(sphere)
            .map_err(|_| SceneError::CapacityExceeded { capacity: N })
    }

    /// Appends a point light.
    ///
    /// ```
    /// use fixray::{Camera, Light, Scene, SceneError, Vec3};
    /// let mut scene = Scene::<f32, 4, 1>::new(Camera::lecture(4, 4)?, [0.2; 3], [0.0; 3])?;
    /// let lamp = Light::new(Vec3::new(5.0, 5.0, -5.0), [1.0; 3])?;
    /// scene.push_light(lamp)?;
    /// assert_eq!(scene.push_light(lamp), Err(SceneError::LightCapacityExceeded { capacity: 1 }));
    /// # Ok::<(), SceneError>(())
    /// ```
    pub fn push_light(&mut self, light: Light<S>) -> Result<(), SceneError> {
        self.lights
            .push(light)
            .map_err(|_| SceneError::LightCapacityExceeded { capacity: L })
    }

    /// The point lights.
    pub fn lights(&self) -> &[Light<S>] {
        &self.lights
    }

    /// Whether any pixel can be shaded: some light, and some sphere with
    /// a diffuse coefficient above 0. A scene that is not lit renders
    /// exactly as the ambient-only model, at its cost.
    pub fn is_lit(&self) -> bool {
        !self.lights.is_empty() && self.spheres.iter().any(Sphere::is_diffuse)
    }

    /// The camera.
    pub const fn camera(&self) -> &Camera<S> {
        &self.camera
    }

    /// The ambient light `Ia`, as stored (rounded to `f32`).
    pub fn ambient(&self) -> [f64; 3] {
        self.ambient.map(f64::from)
    }

    /// The background colour, as stored (rounded to `f32`).
    pub fn background(&self) -> [f64; 3] {
        self.background.map(f64::from)
    }

    /// The spheres, in drawing-priority order.
    pub fn spheres(&self) -> &[Sphere<S>] {
        &self.spheres
    }

    /// Whether [`Scene::to_format`] into `format` succeeds, and if not, the
    /// error it returns: the one check of a scene's values in a format,
    /// which [`crate::Analysis`] and [`crate::auto_format`] ask, so that a
    /// format they accept always converts and renders.
    ///
    /// A scene's own format always accepts it (its constructors made the
    /// same checks). In another format a scene is refused only for a value
    /// that does not fit, a positive radius that rounds to 0, or a camera
    /// whose rounded values are degenerate, judged exactly (see
    /// [`Camera::new`]); never for precision, and never for a colour.
    ///
    /// ```
    /// use fixray::{Camera, Field, Format, Scene, SceneError, Sphere, Vec3};
    /// let mut scene = Scene::<f64, 1>::new(Camera::lecture(4, 4)?, [1.0; 3], [0.0; 3])?;
    /// scene.push(Sphere::new(Vec3::new(0.0, 0.0, 3.0), 0.001, [0.9; 3])?)?;
    /// let i8f8: Format = "i8f8".parse().unwrap();
    /// assert!(matches!(
    ///     scene.check_format(i8f8),
    ///     Err(SceneError::RadiusRoundsToZero { field: Field::SphereRadius(Some(0)), .. })
    /// ));
    /// assert_eq!(scene.check_format("i16f16".parse().unwrap()), Ok(()));
    /// # Ok::<(), SceneError>(())
    /// ```
    pub fn check_format(&self, format: Format) -> Result<(), SceneError> {
        if format == S::FORMAT {
            return Ok(());
        }
        if let Some(read) = read_exactly(self, format, |_, _, _, _| Ok(())) {
            read?;
            for (i, light) in self.lights.iter().enumerate() {
                let field = Field::LightPosition(Some(i));
                read_light_exactly(light.position(), format, field)?;
            }
            return Ok(());
        }
        let cam = &self.camera;
        check_camera(
            format,
            S::FORMAT,
            cam.eye().to_f64(),
            cam.view_plane().map(Vec3::to_f64),
            cam.width(),
            cam.height(),
        )?;
        for (i, s) in self.spheres.iter().enumerate() {
            check_sphere(
                format,
                Some(i),
                s.center().to_f64(),
                s.radius().to_f64(),
                s.ambient(),
            )?;
        }
        for (i, light) in self.lights.iter().enumerate() {
            check_light(
                format,
                Some(i),
                light.position().to_f64(),
                light.intensity(),
            )?;
        }
        Ok(())
    }

    /// The same scene in another number format (and capacity), rounding
    /// each geometric value to nearest; the colours are kept unchanged.
    ///
    /// Fails with the error [`Scene::check_format`] gives: a value that
    /// does not fit ([`SceneError::DoesNotFit`]), a radius that rounds to 0,
    /// a camera degenerate in the format; or with
    /// [`SceneError::CapacityExceeded`].
    ///
    /// Each value is rounded once, from its exact value: a scene's own
    /// format keeps it unchanged. The values are read through `f64`, which
    /// holds every value of every format but the 64-bit fixed-point values
    /// of more than 53 significant bits; from a 64-bit fixed-point scene
    /// into a fixed-point format they are read from their raw integers
    /// instead, by the same reading as [`Scene::check_format`]'s. (Into
    /// `f32` such a value is rounded to `f64` first; check and conversion
    /// read it alike.)
    ///
    /// ```
    /// use fixed::types::I8F8;
    /// use fixray::{Camera, Field, Scene, SceneError, Sphere, Vec3};
    /// let mut scene = Scene::<f64, 4>::new(Camera::lecture(4, 4)?, [1.0; 3], [0.0; 3])?;
    /// scene.push(Sphere::new(Vec3::new(0.0, 0.0, 300.0), 1.0, [0.5; 3])?)?;
    /// let err = scene.to_format::<I8F8, 4>().unwrap_err();
    /// assert!(matches!(err, SceneError::DoesNotFit { field: Field::SphereCenter(Some(0)), value: 300.0, .. }));
    /// # Ok::<(), SceneError>(())
    /// ```
    pub fn to_format<T: Real, const M: usize>(&self) -> Result<Scene<T, M, L>, SceneError> {
        let mut spheres = Vec::new();
        let exact = read_exactly(self, T::FORMAT, |i, center, radius, rho| {
            let center = from_raw_point(center, Field::SphereCenter(Some(i)))?;
            let radius = from_raw(radius, Field::SphereRadius(Some(i)))?;
            let diffuse = self.spheres.get(i).map_or([0.0; 3], Sphere::diffuse);
            spheres
                .push(Sphere::from_checked(center, radius, rho).with_checked_diffuse(diffuse))
                .map_err(|_| SceneError::CapacityExceeded { capacity: M })
        });
        if let Some(camera) = exact {
            let cam = &self.camera;
            let mut scene = Scene {
                camera: Camera::from_raw_values(camera?, cam.width(), cam.height())?,
                ambient: self.ambient,
                background: self.background,
                spheres,
                lights: Vec::new(),
            };
            for (i, light) in self.lights.iter().enumerate() {
                let field = Field::LightPosition(Some(i));
                let raw = read_light_exactly(light.position(), T::FORMAT, field)?;
                let position = from_raw_point(raw, field)?;
                scene.push_light(Light::from_checked(position, light.intensity()))?;
            }
            return Ok(scene);
        }
        let cam = &self.camera;
        let mut scene = Scene::convert(
            S::FORMAT,
            cam.eye().to_f64(),
            cam.view_plane().map(Vec3::to_f64),
            cam.width(),
            cam.height(),
            self.ambient(),
            self.background(),
            self.spheres
                .iter()
                .map(|s| (s.center().to_f64(), s.radius().to_f64(), s.ambient())),
        )?;
        for (converted, sphere) in scene.spheres.iter_mut().zip(&self.spheres) {
            *converted = converted.with_checked_diffuse(sphere.diffuse());
        }
        for light in &self.lights {
            scene.push_light_values(light.position().to_f64(), light.intensity())?;
        }
        Ok(scene)
    }

    /// Appends a light from its values in `f64`, rounding the position to
    /// nearest in this format: the one conversion of a light, which
    /// [`Scene::to_format`], the scene-file loader and the firmware use. Its
    /// check is [`Scene::check_format`]'s: a finite position that fits the
    /// format and an intensity in `[0, 1]`; any rounding of a position is
    /// a valid light. Errors name the light's index.
    pub fn push_light_values(
        &mut self,
        position: Vec3<f64>,
        intensity: [f64; 3],
    ) -> Result<(), SceneError> {
        let index = Some(self.lights.len());
        check_light_given(index, position, intensity)?;
        let position = convert_point(position, Field::LightPosition(index))?;
        self.push_light(Light::from_checked(position, intensity))
    }

    /// The spheres, to replace one with a sphere of the same format (for
    /// example [`Sphere::with_diffuse`] of it): every [`Sphere`] is valid.
    pub fn spheres_mut(&mut self) -> &mut [Sphere<S>] {
        &mut self.spheres
    }

    /// A scene in this format from its values in `f64`: eye, view-plane
    /// corners (TL, TR, BR, BL), grid size, ambient light, background and
    /// the spheres as (centre, radius, `ρa`), in priority order.
    ///
    /// This is the one conversion: [`Scene::to_format`], the scene-file
    /// loader and the firmware's compiled-in scene all use it, and its
    /// checks are [`Scene::check_format`]'s. Each geometric value is
    /// rounded to nearest; colours are kept in `f32`, whatever the format. Firmware can call it
    /// on constants without an `f64` copy of the scene on the stack. Every
    /// error names its field, with the sphere's index, when it is made.
    ///
    /// ```
    /// use fixed::types::I8F8;
    /// use fixray::{Field, Scene, SceneError, Vec3};
    /// let plane = [[-1.0, 1.0], [1.0, 1.0], [1.0, -1.0], [-1.0, -1.0]].map(|[x, y]| Vec3::new(x, y, 0.0));
    /// let sphere = (Vec3::new(0.0, 0.0, 3.0), 0.001, [0.5; 3]);
    /// let err = Scene::<I8F8, 1>::from_f64_values(Vec3::new(0.0, 0.0, -1.0), plane, 4, 4, [1.0; 3], [0.0; 3], [sphere]);
    /// assert!(matches!(err, Err(SceneError::RadiusRoundsToZero { field: Field::SphereRadius(Some(0)), .. })));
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
        Self::convert(
            Format::F64,
            eye,
            view_plane,
            width,
            height,
            ambient,
            background,
            spheres,
        )
    }

    /// [`Scene::from_f64_values`] of values given in the format `given`
    /// (exact in `f64`), whose rounding the parallelogram test allows for.
    #[allow(clippy::too_many_arguments)] // the scene's values, one by one
    fn convert<I>(
        given: Format,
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
        let camera = Camera::convert(given, eye, view_plane, width, height)?;
        // `Scene::new`'s checks, with the scene built in place: a
        // `Result<Scene>` temporary would be one more copy on the stack.
        check_unit_color(ambient, Field::AmbientLight)?;
        check_unit_color(background, Field::Background)?;
        let mut scene = Self {
            camera,
            ambient: color_to_f32(ambient),
            background: color_to_f32(background),
            spheres: Vec::new(),
            lights: Vec::new(),
        };
        for (i, (center, radius, rho)) in spheres.into_iter().enumerate() {
            // `validate::check_sphere`, with the rounding done by the
            // conversion itself (as in `Camera::convert`).
            check_sphere_given(Some(i), center, radius, rho)?;
            let field = Field::SphereRadius(Some(i));
            let center = convert_point(center, Field::SphereCenter(Some(i)))?;
            let rounded: S = convert_checked(radius, field)?;
            if rounded <= S::ZERO {
                return Err(SceneError::RadiusRoundsToZero {
                    field,
                    value: radius,
                    format: S::FORMAT,
                });
            }
            scene.push(Sphere::from_checked(center, rounded, rho))?;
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
                field: Field::SphereRadius(Some(1)),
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
            Scene::<f32, 1>::new(cam, [1.0; 3], [0.0, f64::NAN, 0.0]),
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
