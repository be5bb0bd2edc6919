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
    /// The centre of the sphere with this index.
    SphereCenter(usize),
    /// The radius of the sphere with this index.
    SphereRadius(usize),
    /// The ambient coefficients `ρa` of the sphere with this index.
    SphereAmbient(usize),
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
            Field::SphereCenter(i) => write!(f, "sphere[{i}].center"),
            Field::SphereRadius(i) => write!(f, "sphere[{i}].radius"),
            Field::SphereAmbient(i) => write!(f, "sphere[{i}].ambient"),
        }
    }
}

/// Why a scene, camera or sphere was refused.
///
/// Sphere errors from [`crate::Sphere::new`] carry index 0; [`crate::Scene`]
/// re-labels them with the sphere's position in the list.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SceneError {
    /// The sphere list is full.
    CapacityExceeded {
        /// The scene's capacity `N`.
        capacity: usize,
    },
    /// A radius that is zero or negative.
    NonPositiveRadius {
        /// Which sphere.
        field: Field,
        /// The radius given.
        value: f64,
    },
    /// A positive radius that rounds to 0 in the number format.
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
    /// The view plane's edges are parallel or of zero length.
    DegenerateViewPlane,
    /// The eye lies in the plane of the view plane, so no ray leaves it.
    EyeInViewPlane,
    /// A width or height of 0 or above [`crate::MAX_RESOLUTION`].
    ResolutionOutOfRange {
        /// Columns asked for.
        width: u32,
        /// Rows asked for.
        height: u32,
    },
}

impl SceneError {
    /// The same error, about sphere `index`: [`crate::Sphere::new`] says
    /// sphere 0, a scene builder knows the position in its list.
    ///
    /// ```
    /// use fixray::{Field, SceneError};
    /// let e = SceneError::NotFinite { field: Field::SphereRadius(0) };
    /// assert_eq!(e.for_sphere(3), SceneError::NotFinite { field: Field::SphereRadius(3) });
    /// ```
    pub fn for_sphere(self, index: usize) -> Self {
        let relabel = |field: Field| match field {
            Field::SphereCenter(_) => Field::SphereCenter(index),
            Field::SphereRadius(_) => Field::SphereRadius(index),
            Field::SphereAmbient(_) => Field::SphereAmbient(index),
            other => other,
        };
        match self {
            SceneError::NonPositiveRadius { field, value } => SceneError::NonPositiveRadius {
                field: relabel(field),
                value,
            },
            SceneError::RadiusRoundsToZero {
                field,
                value,
                format,
            } => SceneError::RadiusRoundsToZero {
                field: relabel(field),
                value,
                format,
            },
            SceneError::NotFinite { field } => SceneError::NotFinite {
                field: relabel(field),
            },
            SceneError::ColorOutOfRange { field, value } => SceneError::ColorOutOfRange {
                field: relabel(field),
                value,
            },
            SceneError::DoesNotFit {
                field,
                value,
                format,
            } => SceneError::DoesNotFit {
                field: relabel(field),
                value,
                format,
            },
            other => other,
        }
    }
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            SceneError::CapacityExceeded { capacity } => {
                write!(f, "too many spheres: the scene holds at most {capacity}")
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
