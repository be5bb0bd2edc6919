//! The lecture's camera: an eye and a parallelogram view plane sampled on a
//! grid of `rows × cols` cell centres.

use embedded_graphics_core::geometry::Size;

use crate::error::{Field, SceneError};
use crate::format::Format;
use crate::real::Real;
use crate::validate::{Points, check_camera_given, check_degenerate_fixed, check_degenerate_float};
use crate::vector::Vec3;

/// The lecture camera's eye and view-plane corners (TL, TR, BR, BL).
pub(crate) fn lecture_values() -> (Vec3<f64>, [Vec3<f64>; 4]) {
    let corner = |x: f64, y: f64| Vec3::new(x, y, 0.0);
    (
        Vec3::new(0.0, 0.0, -1.0),
        [
            corner(-1.0, 1.0),
            corner(1.0, 1.0),
            corner(1.0, -1.0),
            corner(-1.0, -1.0),
        ],
    )
}

/// `x` in `T`, for a value already checked to fit (see
/// [`crate::validate::round`], which rounds as this does): no conversion
/// fails, the error is only the panic-free way to say so.
pub(crate) fn convert_checked<T: Real>(x: f64, field: Field) -> Result<T, SceneError> {
    T::checked_from_f64(x).ok_or(SceneError::DoesNotFit {
        field,
        value: x,
        format: T::FORMAT,
    })
}

/// The value of raw integer `raw` in `T`, for a raw value already checked
/// to fit (see [`crate::validate::read_exactly`]): as [`convert_checked`],
/// the error is only the panic-free way to say that none fails.
pub(crate) fn from_raw<T: Real>(raw: i64, field: Field) -> Result<T, SceneError> {
    T::checked_from_raw_bits(raw).ok_or(SceneError::DoesNotFit {
        field,
        value: raw as f64 * crate::real::pow2_f64(-i32::from(T::FORMAT.frac_bits().unwrap_or(0))),
        format: T::FORMAT,
    })
}

/// [`from_raw`] of a point.
pub(crate) fn from_raw_point<T: Real>(p: [i64; 3], field: Field) -> Result<Vec3<T>, SceneError> {
    let [x, y, z] = p;
    Ok(Vec3::new(
        from_raw(x, field)?,
        from_raw(y, field)?,
        from_raw(z, field)?,
    ))
}

/// [`convert_checked`] of a point.
// Out of line: the camera's five points and every centre share one copy.
#[inline(never)]
pub(crate) fn convert_point<T: Real>(p: Vec3<f64>, field: Field) -> Result<Vec3<T>, SceneError> {
    Ok(Vec3::new(
        convert_checked(p.x, field)?,
        convert_checked(p.y, field)?,
        convert_checked(p.z, field)?,
    ))
}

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
    /// not a parallelogram (TL + BR = TR + BL, up to the rounding of its
    /// corners: 4 units in the last place of `S` and a relative 1e-9 for
    /// corners written as decimals; the grid uses TL, TR and BL only), a
    /// degenerate view plane, an eye in the plane of the view plane, and a
    /// width or height outside `1..=MAX_RESOLUTION`.
    ///
    /// Degenerate means degenerate for these values, exactly: in fixed
    /// point the cross and triple products are computed exactly in
    /// integers, so an eye one unit of the format in front of the plane is
    /// valid. In floating point they are computed in `f64`, and refused
    /// only when within the bound of that computation's own rounding.
    ///
    /// ```
    /// use fixed::types::I16F0;
    /// use fixray::{Camera, SceneError, Vec3};
    /// let n = |x: i16| I16F0::from_num(x);
    /// let plane = [(-1, 1), (1, 1), (1, -1), (-1, -1)].map(|(x, y)| Vec3::new(n(x), n(y), n(0)));
    /// // One unit in front of the plane: valid, even with no fraction bits.
    /// assert!(Camera::new(Vec3::new(n(0), n(0), n(-1)), plane, 4, 4).is_ok());
    /// assert_eq!(Camera::new(Vec3::new(n(7), n(3), n(0)), plane, 4, 4), Err(SceneError::EyeInViewPlane));
    /// ```
    pub fn new(
        eye: Vec3<S>,
        view_plane: [Vec3<S>; 4],
        width: u32,
        height: u32,
    ) -> Result<Self, SceneError> {
        let [tl, tr, br, bl] = view_plane;
        let f = Vec3::to_f64;
        check_camera_given(
            S::FORMAT,
            f(eye),
            [f(tl), f(tr), f(br), f(bl)],
            width,
            height,
        )?;
        check_degenerate_values(eye, view_plane)?;
        Ok(Self::from_checked(eye, view_plane, width, height))
    }

    /// The camera of values given in `f64`, rounded to nearest in `S`: the
    /// camera part of [`crate::Scene::from_f64_values`], with its checks
    /// ([`crate::Scene::check_format`] makes the same).
    ///
    /// ```
    /// use fixed::types::{I8F8, I16F0};
    /// use fixray::{Camera, Field, SceneError, Vec3};
    /// let plane = [(-1.0, 1.0), (1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)].map(|(x, y)| Vec3::new(x, y, 0.0));
    /// // 0.4 rounds to 0 in I16F0: the rounded eye is in the plane.
    /// let eye = Vec3::new(0.0, 0.0, -0.4);
    /// assert!(Camera::<I8F8>::from_f64_values(eye, plane, 4, 4).is_ok());
    /// assert_eq!(Camera::<I16F0>::from_f64_values(eye, plane, 4, 4), Err(SceneError::EyeInViewPlane));
    /// let far = Vec3::new(0.0, 0.0, -300.0);
    /// assert!(matches!(
    ///     Camera::<I8F8>::from_f64_values(far, plane, 4, 4),
    ///     Err(SceneError::DoesNotFit { field: Field::Eye, .. })
    /// ));
    /// ```
    pub fn from_f64_values(
        eye: Vec3<f64>,
        view_plane: [Vec3<f64>; 4],
        width: u32,
        height: u32,
    ) -> Result<Self, SceneError> {
        Self::convert(Format::F64, eye, view_plane, width, height)
    }

    /// [`Camera::from_f64_values`] of values given in the format `given`
    /// (exact in `f64`), whose rounding the parallelogram test allows for.
    pub(crate) fn convert(
        given: Format,
        eye: Vec3<f64>,
        view_plane: [Vec3<f64>; 4],
        width: u32,
        height: u32,
    ) -> Result<Self, SceneError> {
        // The checks of `validate::check_camera`, with the rounding done by
        // the conversion itself (`Real::checked_from_f64` rounds as
        // `Format::round` does, and refuses what `Format::fits` refuses):
        // the same refusals, in the same order, and one copy of the code
        // in a firmware of one format.
        check_camera_given(given, eye, view_plane, width, height)?;
        let v = convert_point::<S>;
        let eye = v(eye, Field::Eye)?;
        let [tl, tr, br, bl] = view_plane;
        let view_plane = [
            v(tl, Field::ViewPlane(0))?,
            v(tr, Field::ViewPlane(1))?,
            v(br, Field::ViewPlane(2))?,
            v(bl, Field::ViewPlane(3))?,
        ];
        check_degenerate_values(eye, view_plane)?;
        Ok(Self::from_checked(eye, view_plane, width, height))
    }

    /// A camera whose values the caller has checked.
    const fn from_checked(eye: Vec3<S>, view_plane: [Vec3<S>; 4], width: u32, height: u32) -> Self {
        Self {
            eye,
            view_plane,
            width,
            height,
        }
    }

    /// The camera of raw values of `S` (TL, TR, BR, BL, eye) that
    /// [`crate::validate::read_exactly`] has checked.
    pub(crate) fn from_raw_values(
        raw: Points<i64>,
        width: u32,
        height: u32,
    ) -> Result<Self, SceneError> {
        let [tl, tr, br, bl, eye] = raw;
        let view_plane = [
            from_raw_point(tl, Field::ViewPlane(0))?,
            from_raw_point(tr, Field::ViewPlane(1))?,
            from_raw_point(br, Field::ViewPlane(2))?,
            from_raw_point(bl, Field::ViewPlane(3))?,
        ];
        let eye = from_raw_point(eye, Field::Eye)?;
        Ok(Self::from_checked(eye, view_plane, width, height))
    }

    /// The lecture's camera: `e = (0, 0, −1)` and the view plane
    /// `(−1, 1, 0), (1, 1, 0), (1, −1, 0), (−1, −1, 0)`, converted by
    /// [`Camera::from_f64_values`].
    ///
    /// Fails only for formats that cannot hold ±1 (such as I0F16 or I1F15),
    /// or for a bad resolution.
    pub fn lecture(width: u32, height: u32) -> Result<Self, SceneError> {
        let (eye, view_plane) = lecture_values();
        Self::from_f64_values(eye, view_plane, width, height)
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

/// The degeneracy test of a camera's values in `S` (see
/// [`crate::validate`]): exact in integers for fixed point, on the raw
/// values, which are exact even where `to_f64` rounds.
fn check_degenerate_values<S: Real>(
    eye: Vec3<S>,
    view_plane: [Vec3<S>; 4],
) -> Result<(), SceneError> {
    let [tl, tr, br, bl] = view_plane;
    let raw = |v: Vec3<S>| -> Option<[i64; 3]> {
        Some([v.x.raw_bits()?, v.y.raw_bits()?, v.z.raw_bits()?])
    };
    match (raw(tl), raw(tr), raw(br), raw(bl), raw(eye)) {
        (Some(tl), Some(tr), Some(br), Some(bl), Some(e)) => {
            // Values of a format of at most 32 bits lie within i32.
            check_degenerate_fixed([tl, tr, br, bl, e], S::FORMAT.bits() <= 32)
        }
        _ => {
            let f = |v: Vec3<S>| v.to_f64().to_array();
            check_degenerate_float([f(tl), f(tr), f(br), f(bl), f(eye)])
        }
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
