//! The lecture's camera: an eye and a parallelogram view plane sampled on a
//! grid of `rows × cols` cell centres.

use embedded_graphics_core::geometry::Size;

use crate::error::{Field, SceneError};
use crate::real::Real;
use crate::sphere::check_finite;
use crate::vector::Vec3;

/// The largest width or height of the sampling grid.
///
/// Sample `j` of `cols` sits at `(2j + 1)/(2·cols)` of the view plane; with
/// at most 16384 columns, `2j + 1 < 2^15`, which keeps that fraction's
/// numerator times any raw 16-bit value inside `i32`, and any raw 32-bit
/// value inside `i64`.
pub const MAX_RESOLUTION: u32 = 16384;

/// An eye `e`, a view plane given by its corners (top-left, top-right,
/// bottom-right, bottom-left) and the size of the sampling grid.
///
/// ```
/// use fixray::{Camera, Vec3};
/// let cam = Camera::<f32>::lecture(160, 120).unwrap();
/// assert_eq!(cam.eye(), Vec3::new(0.0, 0.0, -1.0));
/// // A view plane that is not a parallelogram is refused.
/// let mut corners = cam.view_plane();
/// corners[2].x = 2.0;
/// assert!(Camera::new(cam.eye(), corners, 160, 120).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera<S> {
    eye: Vec3<S>,
    view_plane: [Vec3<S>; 4],
    width: u32,
    height: u32,
}

impl<S: Real> Camera<S> {
    /// Creates a camera, refusing non-finite values, a view plane that is
    /// not a parallelogram (TL + BR = TR + BL) or is degenerate, an eye in
    /// the plane of the view plane, and a width or height outside
    /// `1..=MAX_RESOLUTION`.
    ///
    /// The parallelogram test allows a few units in the last place of the
    /// format, so that corners rounded from decimal (a view plane turned
    /// away from the axes) are accepted; the grid uses TL, TR and BL only.
    pub fn new(
        eye: Vec3<S>,
        view_plane: [Vec3<S>; 4],
        width: u32,
        height: u32,
    ) -> Result<Self, SceneError> {
        if !(1..=MAX_RESOLUTION).contains(&width) || !(1..=MAX_RESOLUTION).contains(&height) {
            return Err(SceneError::ResolutionOutOfRange { width, height });
        }
        check_finite(eye.to_array(), Field::Eye)?;
        for (i, corner) in (0u8..).zip(view_plane) {
            check_finite(corner.to_array(), Field::ViewPlane(i))?;
        }
        let points = [
            view_plane[0],
            view_plane[1],
            view_plane[2],
            view_plane[3],
            eye,
        ]
        .map(Vec3::to_f64);
        let magnitude = points.iter().fold(0.0f64, |m, v| m.max(v.max_abs()));
        // Rounding slack: a few units in the last place of the inputs, plus
        // a relative 1e-9 for corners written as rounded decimals.
        let slack = 4.0 * S::FORMAT.ulp_at(magnitude);
        // Test in coordinates scaled by a power of two (exact) to about 1:
        // the products below would overflow f64 for coordinates near 1e77
        // and underflow near 1e-77, and every such value is a valid f64.
        let unit = crate::real::pow2_f64(-libm::frexp(magnitude).1);
        let [tl, tr, br, bl, e] = points.map(|p| p.scale(unit));
        let slack = slack * unit;
        let across = tr.minus(tl);
        let down = bl.minus(tl);
        let extent = across.length().max(down.length());
        let slack = slack + 1e-9 * extent;
        let residual = tl.plus(br).minus(tr).minus(bl).max_abs();
        if residual.is_nan() || residual > slack {
            return Err(SceneError::NotParallelogram {
                residual: residual / unit,
            });
        }
        let normal = across.cross(down);
        let area = normal.length();
        // NaN-safe: a NaN area or extent is degenerate too.
        if area.is_nan() || area <= 1e-12 * extent * extent || extent.is_nan() || extent <= 0.0 {
            return Err(SceneError::DegenerateViewPlane);
        }
        let eye_distance = libm::fabs(normal.dot(e.minus(tl))) / area;
        if eye_distance.is_nan() || eye_distance <= slack {
            return Err(SceneError::EyeInViewPlane);
        }
        Ok(Self {
            eye,
            view_plane,
            width,
            height,
        })
    }

    /// The lecture's camera: `e = (0, 0, −1)` and the view plane
    /// `(−1, 1, 0), (1, 1, 0), (1, −1, 0), (−1, −1, 0)`.
    ///
    /// Fails only for formats that cannot hold ±1 (such as I0F16 or I1F15),
    /// or for a bad resolution.
    pub fn lecture(width: u32, height: u32) -> Result<Self, SceneError> {
        let v = |x: f64, y: f64, z: f64, field: Field| -> Result<Vec3<S>, SceneError> {
            Vec3::new(x, y, z).try_map(|c| {
                S::checked_from_f64(c).ok_or(SceneError::DoesNotFit {
                    field,
                    value: c,
                    format: S::FORMAT,
                })
            })
        };
        Self::new(
            v(0.0, 0.0, -1.0, Field::Eye)?,
            [
                v(-1.0, 1.0, 0.0, Field::ViewPlane(0))?,
                v(1.0, 1.0, 0.0, Field::ViewPlane(1))?,
                v(1.0, -1.0, 0.0, Field::ViewPlane(2))?,
                v(-1.0, -1.0, 0.0, Field::ViewPlane(3))?,
            ],
            width,
            height,
        )
    }

    /// The eye `e`.
    pub const fn eye(&self) -> Vec3<S> {
        self.eye
    }

    /// The corners: top-left, top-right, bottom-right, bottom-left.
    pub const fn view_plane(&self) -> [Vec3<S>; 4] {
        self.view_plane
    }

    /// Columns of the grid: the image width.
    pub const fn width(&self) -> u32 {
        self.width
    }

    /// Rows of the grid: the image height.
    pub const fn height(&self) -> u32 {
        self.height
    }

    /// The image size, `width × height`.
    pub const fn size(&self) -> Size {
        Size::new(self.width, self.height)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fixed::types::{I0F16, I16F16};

    #[test]
    fn lecture_camera_in_every_width() {
        assert!(Camera::<f64>::lecture(1, 1).is_ok());
        assert!(Camera::<I16F16>::lecture(16384, 16384).is_ok());
        assert!(matches!(
            Camera::<I0F16>::lecture(4, 4),
            Err(SceneError::DoesNotFit {
                field: Field::Eye,
                ..
            })
        ));
    }

    #[test]
    fn refuses_bad_resolutions() {
        for (w, h) in [(0, 1), (1, 0), (16385, 1), (1, 16385)] {
            assert_eq!(
                Camera::<f32>::lecture(w, h),
                Err(SceneError::ResolutionOutOfRange {
                    width: w,
                    height: h
                })
            );
        }
    }

    #[test]
    fn refuses_eye_in_plane_and_degenerate_planes() {
        let cam = Camera::<f64>::lecture(2, 2).unwrap();
        let plane = cam.view_plane();
        assert_eq!(
            Camera::new(Vec3::new(0.3, 5.0, 0.0), plane, 2, 2),
            Err(SceneError::EyeInViewPlane)
        );
        let flat = [plane[0], plane[0], plane[0], plane[0]];
        assert_eq!(
            Camera::new(cam.eye(), flat, 2, 2),
            Err(SceneError::DegenerateViewPlane)
        );
        let line = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(3.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
        ];
        assert_eq!(
            Camera::new(cam.eye(), line, 2, 2),
            Err(SceneError::DegenerateViewPlane)
        );
        let nan = Vec3::new(f64::NAN, 0.0, 0.0);
        assert_eq!(
            Camera::new(nan, plane, 2, 2),
            Err(SceneError::NotFinite { field: Field::Eye })
        );
    }

    #[test]
    fn extreme_f64_magnitudes_are_valid_cameras() {
        for scale in [1e-300, 1e-80, 1e80, 1e300] {
            let lecture = Camera::<f64>::lecture(2, 2).unwrap();
            let plane = lecture.view_plane().map(|c| c.map(|x| x * scale));
            let eye = lecture.eye().map(|x| x * scale);
            assert!(Camera::new(eye, plane, 2, 2).is_ok(), "{scale}");
            assert_eq!(
                Camera::new(plane[0], plane, 2, 2),
                Err(SceneError::EyeInViewPlane),
                "{scale}"
            );
        }
    }

    #[test]
    fn accepts_a_rotated_plane_written_in_decimals() {
        // The lecture's plane turned 30° about y, corners rounded to 6 digits.
        let (c, s) = (0.866025, 0.5);
        let plane = [
            Vec3::new(-c, 1.0, s),
            Vec3::new(c, 1.0, -s),
            Vec3::new(c, -1.0, -s),
            Vec3::new(-c, -1.0, s),
        ];
        let eye = Vec3::new(-0.5, 0.0, -0.866025);
        assert!(Camera::new(eye, plane, 8, 8).is_ok());
        let mut skewed = plane;
        skewed[2].z += 0.001;
        assert!(matches!(
            Camera::new(eye, skewed, 8, 8),
            Err(SceneError::NotParallelogram { .. })
        ));
    }
}
