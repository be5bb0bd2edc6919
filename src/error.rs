//! Typed errors for building a scene.

use core::fmt;

use crate::format::Format;

/// Which input value an error is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Field {
    /// The camera's eye point.
    Eye,
    /// A view-plane corner: 0 = top-left, 1 = top-right, 2 = bottom-right,
    /// 3 = bottom-left.
    ViewPlane(u8),
    /// The ambient light `Ia`.
    AmbientLight,
    /// The background colour.
    Background,
    /// The centre of the sphere with this index in its scene (`None` for a
    /// sphere built on its own, [`crate::Sphere::new`]).
    SphereCenter(Option<usize>),
    /// The radius of the sphere with this index (`None`: on its own).
    SphereRadius(Option<usize>),
    /// The ambient coefficients `ρa` of the sphere with this index (`None`:
    /// on its own).
    SphereAmbient(Option<usize>),
    /// The diffuse coefficients `ρd` of the sphere with this index (`None`:
    /// on its own).
    SphereDiffuse(Option<usize>),
    /// The position of the light with this index (`None`: on its own).
    LightPosition(Option<usize>),
    /// The intensity `Ip` of the light with this index (`None`: on its own).
    LightIntensity(Option<usize>),
}

impl fmt::Display for Field {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        const CORNERS: [&str; 4] = ["top-left", "top-right", "bottom-right", "bottom-left"];
        match *self {
            Field::Eye => f.write_str("camera.eye"),
            Field::ViewPlane(i) => {
                let name = CORNERS.get(usize::from(i)).copied().unwrap_or("?");
                write!(f, "camera.view_plane[{i}] ({name})")
            }
            Field::AmbientLight => f.write_str("ambient"),
            Field::Background => f.write_str("background"),
            Field::SphereCenter(i) => write!(f, "{}.center", SphereName(i)),
            Field::SphereRadius(i) => write!(f, "{}.radius", SphereName(i)),
            Field::SphereAmbient(i) => write!(f, "{}.ambient", SphereName(i)),
            Field::SphereDiffuse(i) => write!(f, "{}.diffuse", SphereName(i)),
            Field::LightPosition(i) => write!(f, "{}.position", LightName(i)),
            Field::LightIntensity(i) => write!(f, "{}.intensity", LightName(i)),
        }
    }
}

/// `sphere[i]`, or `sphere` for one outside a scene.
struct SphereName(Option<usize>);

impl fmt::Display for SphereName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Some(i) => write!(f, "sphere[{i}]"),
            None => f.write_str("sphere"),
        }
    }
}

/// `light[i]`, or `light` for one outside a scene.
struct LightName(Option<usize>);

impl fmt::Display for LightName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Some(i) => write!(f, "light[{i}]"),
            None => f.write_str("light"),
        }
    }
}

/// Why a scene, camera or sphere was refused.
///
/// Each error names its field when it is made: an error about a sphere of
/// a scene carries that sphere's index, one from [`crate::Sphere::new`]
/// (a sphere on its own) carries none.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SceneError {
    /// The sphere list is full.
    CapacityExceeded {
        /// The scene's capacity `N`.
        capacity: usize,
    },
    /// The light list is full.
    LightCapacityExceeded {
        /// The scene's light capacity `L`.
        capacity: usize,
    },
    /// A radius that is zero or negative, as given.
    NonPositiveRadius {
        /// Which sphere.
        field: Field,
        /// The radius given.
        value: f64,
    },
    /// A positive radius that rounds to 0 in the number format (the one
    /// error for it, from the conversion and the analysis alike).
    RadiusRoundsToZero {
        /// Which sphere.
        field: Field,
        /// The radius given.
        value: f64,
        /// The format it vanishes in.
        format: Format,
    },
    /// NaN or ±inf.
    NotFinite {
        /// Where.
        field: Field,
    },
    /// A colour component outside `[0, 1]`.
    ColorOutOfRange {
        /// Where.
        field: Field,
        /// The component given.
        value: f64,
    },
    /// A value the number format cannot represent.
    DoesNotFit {
        /// Where.
        field: Field,
        /// The value given.
        value: f64,
        /// The format it does not fit.
        format: Format,
    },
    /// The four corners do not satisfy TL + BR = TR + BL.
    NotParallelogram {
        /// The largest component of `TL + BR − TR − BL`.
        residual: f64,
    },
    /// The view plane's edges are parallel or of zero length, exactly, for
    /// the values in the format (see [`crate::Camera::new`]).
    DegenerateViewPlane,
    /// The eye lies in the plane of the view plane, exactly, for the
    /// values in the format, so no ray leaves it.
    EyeInViewPlane,
    /// A width or height of 0 or above [`crate::MAX_RESOLUTION`].
    ResolutionOutOfRange {
        /// Columns asked for.
        width: u32,
        /// Rows asked for.
        height: u32,
    },
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            SceneError::CapacityExceeded { capacity } => {
                write!(f, "too many spheres: the scene holds at most {capacity}")
            }
            SceneError::LightCapacityExceeded { capacity } => {
                write!(f, "too many lights: the scene holds at most {capacity}")
            }
            SceneError::NonPositiveRadius { field, value } => {
                write!(f, "{field} = {value}: a radius must be greater than 0")
            }
            SceneError::RadiusRoundsToZero {
                field,
                value,
                format,
            } => {
                write!(
                    f,
                    "{field} = {value} rounds to 0 in the {format} format; a radius must be greater than 0"
                )
            }
            SceneError::NotFinite { field } => write!(f, "{field}: NaN or infinity is not allowed"),
            SceneError::ColorOutOfRange { field, value } => {
                write!(f, "{field}: component {value} is outside [0, 1]")
            }
            SceneError::DoesNotFit {
                field,
                value,
                format,
            } => {
                write!(f, "{field}: {value} does not fit the {format} format")?;
                if let Some((lo, hi)) = format.range() {
                    write!(f, " (range {lo} to {hi})")?;
                }
                Ok(())
            }
            SceneError::NotParallelogram { residual } => write!(
                f,
                "camera.view_plane is not a parallelogram: top-left + bottom-right differs from top-right + bottom-left by {residual}"
            ),
            SceneError::DegenerateViewPlane => f.write_str(
                "camera.view_plane is degenerate: its edges are parallel or of zero length",
            ),
            SceneError::EyeInViewPlane => {
                f.write_str("camera.eye lies in the plane of the view plane")
            }
            SceneError::ResolutionOutOfRange { width, height } => write!(
                f,
                "resolution {width}x{height}: width and height must be in 1..={}",
                crate::MAX_RESOLUTION
            ),
        }
    }
}

impl core::error::Error for SceneError {}
