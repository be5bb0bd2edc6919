//! The one validator: whether a scene's values, rounded to a number format,
//! make a valid scene.
//!
//! [`crate::Camera::new`], [`crate::Sphere::new`], [`crate::Scene::check_format`],
//! [`crate::Scene::to_format`] (and so the scene-file loader, the firmware's
//! compiled-in scene and [`crate::Analysis`]) all call these functions, so that
//! no two entry points can disagree about a scene.
//!
//! A value is refused when it is not finite, does not fit the format, or is
//! out of its domain (a colour outside `[0, 1]`, a radius `≤ 0`, as given
//! or after rounding). The camera is refused only when its rounded values
//! really are degenerate: in fixed point, whose values are integers times
//! `2^−F`, that is decided exactly in integers; in floating point, where a
//! value's magnitude is unbounded, by `f64` arithmetic with a rigorous bound
//! on its own rounding (so only values within about `2^−49` relative of a
//! degenerate camera are refused, far finer than any format's spacing).
//! Precision alone is never a reason to refuse: a camera one unit of `i16f0`
//! in front of its view plane is valid, and renders (coarsely).

use crate::error::{Field, SceneError};
use crate::format::Format;
use crate::real::{Real, pow2_f64};
use crate::scene::Scene;
use crate::vector::Vec3;

/// The camera's points in the order the checks use: TL, TR, BR, BL, eye.
pub(crate) type Points<T> = [[T; 3]; 5];

/// Refuses a width or height outside `1..=MAX_RESOLUTION`.
pub(crate) fn check_resolution(width: u32, height: u32) -> Result<(), SceneError> {
    let range = 1..=crate::MAX_RESOLUTION;
    if range.contains(&width) && range.contains(&height) {
        Ok(())
    } else {
        Err(SceneError::ResolutionOutOfRange { width, height })
    }
}

/// Refuses NaN and ±inf.
pub(crate) fn check_finite(values: &[f64], field: Field) -> Result<(), SceneError> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(SceneError::NotFinite { field })
    }
}

/// Refuses a colour component outside `[0, 1]` (or not finite). Colours are
/// not values of the geometry's format: no format changes or refuses them.
pub(crate) fn check_unit_color(color: [f64; 3], field: Field) -> Result<(), SceneError> {
    check_finite(&color, field)?;
    match color.iter().find(|c| !(0.0..=1.0).contains(*c)) {
        Some(&value) => Err(SceneError::ColorOutOfRange { field, value }),
        None => Ok(()),
    }
}

/// Refuses a radius that is not finite or not greater than 0, as given.
pub(crate) fn check_radius(radius: f64, field: Field) -> Result<(), SceneError> {
    check_finite(&[radius], field)?;
    // NaN-safe: a NaN was refused above.
    if radius > 0.0 {
        Ok(())
    } else {
        Err(SceneError::NonPositiveRadius {
            field,
            value: radius,
        })
    }
}

/// `x` rounded to `format`, or [`SceneError::DoesNotFit`].
///
/// The result is exact in `f64`: rounding an `f64` to a coarser grid keeps
/// at most its 53 significant bits, and a finer grid keeps it unchanged.
pub(crate) fn round(format: Format, x: f64, field: Field) -> Result<f64, SceneError> {
    if format.fits(x) {
        Ok(format.round(x))
    } else {
        Err(SceneError::DoesNotFit {
            field,
            value: x,
            format,
        })
    }
}

/// The four corners satisfy `TL + BR = TR + BL`, up to the rounding of the
/// given values: 4 units in the last place of the format they are given in
/// (rounding each corner moves the residual by at most 2), plus a relative
/// `1e-9` for corners written as rounded decimals (a plane turned away from
/// the axes). This is a consistency check of the input, not a degeneracy:
/// the grid uses TL, TR and BL only, so it is made on the given values and
/// not again after rounding into another format.
pub(crate) fn check_parallelogram(
    corners: [Vec3<f64>; 4],
    given: Format,
) -> Result<(), SceneError> {
    let magnitude = corners.iter().fold(0.0f64, |m, v| m.max(v.max_abs()));
    let slack = 4.0 * given.ulp_at(magnitude).max(Format::F64.ulp_at(magnitude));
    // Test in coordinates scaled by a power of two (exact) to about 1: the
    // products below would overflow f64 near 1e154 and underflow near 1e-154.
    let unit = pow2_f64(-libm::frexp(magnitude).1);
    // Destructured rather than `array::map`, which costs flash per use.
    let [tl, tr, br, bl] = corners;
    let (tl, tr, br, bl) = (
        tl.scale(unit),
        tr.scale(unit),
        br.scale(unit),
        bl.scale(unit),
    );
    let extent = tr.minus(tl).length().max(bl.minus(tl).length());
    let slack = slack * unit + 1e-9 * extent;
    let residual = tl.plus(br).minus(tr).minus(bl).max_abs();
    if residual.is_nan() || residual > slack {
        return Err(SceneError::NotParallelogram {
            residual: residual / unit,
        });
    }
    Ok(())
}

/// Refuses a degenerate view plane (TR − TL and BL − TL parallel, or one of
/// zero length) and an eye in its plane, for the exact values
/// `raw·2^−F` of a fixed-point format: the common factor `2^−F` does not
/// change whether a cross product or a triple product is zero, so the test
/// runs on the raw integers, exactly.
///
/// `narrow` says every raw value lies within `i32` (a format of at most 32
/// bits): the products then fit `i128`. Otherwise they are formed in 256
/// bits. Callers pass a constant, so a firmware of 16- or 32-bit fixed
/// point links only the narrow test.
#[inline(always)]
pub(crate) fn check_degenerate_fixed(raw: Points<i64>, narrow: bool) -> Result<(), SceneError> {
    if narrow {
        degenerate_in::<i128>(raw)
    } else {
        degenerate_in::<I256>(raw)
    }
}

/// [`check_degenerate_fixed`] in the integer type `R`.
// Out of line: one copy per width (flash).
#[inline(never)]
fn degenerate_in<R: ExactInt>(raw: Points<i64>) -> Result<(), SceneError> {
    let [tl, tr, _, bl, eye] = raw;
    let diff = |[x, y, z]: [i64; 3]| {
        let [x0, y0, z0] = tl;
        [R::diff(x, x0), R::diff(y, y0), R::diff(z, z0)]
    };
    let (a, b, c) = (diff(tr), diff(bl), diff(eye));
    let normal = [
        a[1].mul(b[2]).sub(a[2].mul(b[1])),
        a[2].mul(b[0]).sub(a[0].mul(b[2])),
        a[0].mul(b[1]).sub(a[1].mul(b[0])),
    ];
    if normal.iter().all(|n| n.is_zero()) {
        return Err(SceneError::DegenerateViewPlane);
    }
    let volume = c[0]
        .mul(normal[0])
        .add(c[1].mul(normal[1]))
        .add(c[2].mul(normal[2]));
    if volume.is_zero() {
        return Err(SceneError::EyeInViewPlane);
    }
    Ok(())
}

/// The integer operations of the exact camera test, exact for its
/// magnitudes.
///
/// Differences of raw values are below 2^64 (2^32 for narrow ones), their
/// two-term products below 2^129 (2^65), and the triple product below 2^195
/// (2^99): inside `I256`, and inside `i128` for narrow values, so the
/// wrapping operations below never wrap.
trait ExactInt: Copy {
    fn diff(a: i64, b: i64) -> Self;
    fn add(self, rhs: Self) -> Self;
    fn sub(self, rhs: Self) -> Self;
    fn mul(self, rhs: Self) -> Self;
    fn is_zero(self) -> bool;
}

impl ExactInt for i128 {
    fn diff(a: i64, b: i64) -> Self {
        i128::from(a) - i128::from(b)
    }
    fn add(self, rhs: Self) -> Self {
        self.wrapping_add(rhs)
    }
    fn sub(self, rhs: Self) -> Self {
        self.wrapping_sub(rhs)
    }
    fn mul(self, rhs: Self) -> Self {
        self.wrapping_mul(rhs)
    }
    fn is_zero(self) -> bool {
        self == 0
    }
}

impl ExactInt for I256 {
    fn diff(a: i64, b: i64) -> Self {
        I256::from_i128(i128::from(a) - i128::from(b))
    }
    fn add(self, rhs: Self) -> Self {
        I256::add(self, rhs)
    }
    fn sub(self, rhs: Self) -> Self {
        I256::sub(self, rhs)
    }
    fn mul(self, rhs: Self) -> Self {
        I256::mul(self, rhs)
    }
    fn is_zero(self) -> bool {
        I256::is_zero(self)
    }
}

/// [`check_degenerate_fixed`] for floating-point values (already exact in
/// `f64`): the cross and triple products are evaluated in `f64`, and the
/// camera is refused only when a product is not certainly non-zero, that
/// is, when it is within the bound of its own evaluation's rounding.
#[inline(never)]
pub(crate) fn check_degenerate_float(points: Points<f64>) -> Result<(), SceneError> {
    let magnitude = points
        .iter()
        .flatten()
        .fold(0.0f64, |m, &x| m.max(libm::fabs(x)));
    if magnitude == 0.0 {
        return Err(SceneError::DegenerateViewPlane);
    }
    // Scaled by a power of two to at most 1, exactly (but for values 2^1000
    // below the largest, whose underflow `tiny` covers): no product below
    // can overflow.
    let unit = pow2_f64(-libm::frexp(magnitude).1);
    let [tl, tr, _, bl, eye] = points;
    let v = |[x, y, z]: [f64; 3]| Vec3::new(x, y, z).scale(unit);
    let (tl, tr, bl, eye) = (v(tl), v(tr), v(bl), v(eye));
    let (a, b, c) = (tr.minus(tl), bl.minus(tl), eye.minus(tl));
    // ε = 2^−53 per operation; a difference, two products and their
    // difference make n's error at most about 4ε of the sum of the
    // products' magnitudes; the triple product about 7ε of its permanent
    // (Shewchuk's orient3d bound, 7ε + 56ε²). 8ε and 16ε cover both with
    // room. `tiny` covers underflow: each of the dozen operations loses at
    // most 2^−1075 absolute below the normal range.
    let tiny = pow2_f64(-1000);
    let eps = pow2_f64(-53);
    let cross =
        |x: f64, y: f64, z: f64, w: f64| (x * y - z * w, libm::fabs(x * y) + libm::fabs(z * w));
    let (nx, px) = cross(a.y, b.z, a.z, b.y);
    let (ny, py) = cross(a.z, b.x, a.x, b.z);
    let (nz, pz) = cross(a.x, b.y, a.y, b.x);
    let zero = |n: f64, p: f64| libm::fabs(n) <= 8.0 * eps * p + tiny;
    if zero(nx, px) && zero(ny, py) && zero(nz, pz) {
        return Err(SceneError::DegenerateViewPlane);
    }
    let volume = c.x * nx + c.y * ny + c.z * nz;
    let permanent = libm::fabs(c.x) * px + libm::fabs(c.y) * py + libm::fabs(c.z) * pz;
    // NaN-safe: a NaN volume is not certainly non-zero either.
    if volume.is_nan() || libm::fabs(volume) <= 16.0 * eps * permanent + tiny {
        return Err(SceneError::EyeInViewPlane);
    }
    Ok(())
}

/// The camera check of a format's rounded values: exact for fixed point.
///
/// `rounded` are values of `format`, exact in `f64` (see [`round`]).
// Inlined, so that a conversion to one format keeps only its own branch.
#[inline(always)]
pub(crate) fn check_degenerate(format: Format, rounded: Points<f64>) -> Result<(), SceneError> {
    match format.frac_bits() {
        Some(frac) => {
            // value·2^F is an integer below 2^63 in magnitude (the value
            // fits the format), exact in f64: the cast is exact.
            let scale = pow2_f64(i32::from(frac));
            let raw = |[x, y, z]: [f64; 3]| [x, y, z].map(|c| (c * scale) as i64);
            let [tl, tr, br, bl, eye] = rounded;
            let narrow = format.bits() <= 32;
            check_degenerate_fixed([raw(tl), raw(tr), raw(br), raw(bl), raw(eye)], narrow)
        }
        None => check_degenerate_float(rounded),
    }
}

/// The whole camera check of values given in `given` (`f64` for a scene
/// description) for rendering in `format`: the resolution, finite values,
/// the parallelogram (on the given values), each value rounded into
/// `format`, and the degeneracy of the rounded values.
// Inlined, so that a conversion to one format keeps only its own
// degeneracy test (see `check_degenerate`).
#[inline(always)]
pub(crate) fn check_camera(
    format: Format,
    given: Format,
    eye: Vec3<f64>,
    view_plane: [Vec3<f64>; 4],
    width: u32,
    height: u32,
) -> Result<(), SceneError> {
    check_camera_given(given, eye, view_plane, width, height)?;
    let rounded = round_camera(format, eye, view_plane)?;
    check_degenerate(format, rounded)
}

/// The part of [`check_camera`] that does not depend on the target
/// format: the resolution, finite values and the parallelogram.
pub(crate) fn check_camera_given(
    given: Format,
    eye: Vec3<f64>,
    view_plane: [Vec3<f64>; 4],
    width: u32,
    height: u32,
) -> Result<(), SceneError> {
    check_resolution(width, height)?;
    check_finite(&eye.to_array(), Field::Eye)?;
    for (i, corner) in (0u8..).zip(view_plane) {
        check_finite(&corner.to_array(), Field::ViewPlane(i))?;
    }
    check_parallelogram(view_plane, given)
}

/// The camera's values rounded into `format` (TL, TR, BR, BL, eye), or the
/// first that does not fit, the eye first as a scene file lists it.
// Out of line: the conversion of every format shares one copy (flash).
#[inline(never)]
fn round_camera(
    format: Format,
    eye: Vec3<f64>,
    view_plane: [Vec3<f64>; 4],
) -> Result<Points<f64>, SceneError> {
    let point = |v: Vec3<f64>, field: Field| -> Result<[f64; 3], SceneError> {
        Ok([
            round(format, v.x, field)?,
            round(format, v.y, field)?,
            round(format, v.z, field)?,
        ])
    };
    let e = point(eye, Field::Eye)?;
    let [tl, tr, br, bl] = view_plane;
    let rounded = [
        point(tl, Field::ViewPlane(0))?,
        point(tr, Field::ViewPlane(1))?,
        point(br, Field::ViewPlane(2))?,
        point(bl, Field::ViewPlane(3))?,
        e,
    ];
    Ok(rounded)
}

/// The sphere check of values given in `f64` for rendering in `format`:
/// finite values, a radius `> 0`, `ρa ∈ [0, 1]³`, each geometric value
/// rounded into `format`, and a rounded radius still `> 0`. The errors
/// name sphere `index` (`None` for a sphere outside a scene).
pub(crate) fn check_sphere(
    format: Format,
    index: Option<usize>,
    center: Vec3<f64>,
    radius: f64,
    ambient: [f64; 3],
) -> Result<(), SceneError> {
    let (center_field, radius_field) = (Field::SphereCenter(index), Field::SphereRadius(index));
    check_sphere_given(index, center, radius, ambient)?;
    for c in center.to_array() {
        round(format, c, center_field)?;
    }
    if round(format, radius, radius_field)? > 0.0 {
        Ok(())
    } else {
        Err(SceneError::RadiusRoundsToZero {
            field: radius_field,
            value: radius,
            format,
        })
    }
}

/// The part of [`check_sphere`] that does not depend on the target format:
/// finite values, a radius `> 0` and `ρa ∈ [0, 1]³`, as given.
pub(crate) fn check_sphere_given(
    index: Option<usize>,
    center: Vec3<f64>,
    radius: f64,
    ambient: [f64; 3],
) -> Result<(), SceneError> {
    check_finite(&center.to_array(), Field::SphereCenter(index))?;
    check_radius(radius, Field::SphereRadius(index))?;
    check_unit_color(ambient, Field::SphereAmbient(index))
}

/// The light check of values given in `f64` for rendering in `format`:
/// a finite position whose coordinates fit `format` and an intensity in
/// `[0, 1]³`. The errors name light `index` (`None` outside a scene).
pub(crate) fn check_light(
    format: Format,
    index: Option<usize>,
    position: Vec3<f64>,
    intensity: [f64; 3],
) -> Result<(), SceneError> {
    check_light_given(index, position, intensity)?;
    for c in position.to_array() {
        round(format, c, Field::LightPosition(index))?;
    }
    Ok(())
}

/// The part of [`check_light`] that does not depend on the target format.
pub(crate) fn check_light_given(
    index: Option<usize>,
    position: Vec3<f64>,
    intensity: [f64; 3],
) -> Result<(), SceneError> {
    check_finite(&position.to_array(), Field::LightPosition(index))?;
    check_unit_color(intensity, Field::LightIntensity(index))
}

/// A value of a fixed-point format, exactly: `raw·2^−frac`.
///
/// `f64` holds every value of every format but the 64-bit fixed-point
/// values of more than 53 significant bits; the conversion from a 64-bit
/// fixed-point scene into a fixed-point format reads its values this way
/// instead ([`read_exactly`]), so that rounding happens once.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Exact {
    raw: i64,
    frac: u8,
}

impl Exact {
    /// The value of `x`, for a fixed-point `S`; `None` for floats.
    fn of<S: Real>(x: S) -> Option<Self> {
        Some(Self {
            raw: x.raw_bits()?,
            frac: S::FORMAT.frac_bits()?,
        })
    }

    /// The nearest `f64` (as [`Real::to_f64`] reads it): for the checks
    /// that do not depend on the target format, and for messages.
    fn to_f64(self) -> f64 {
        // The cast rounds to nearest; the power of two scales exactly.
        self.raw as f64 * pow2_f64(-i32::from(self.frac))
    }
}

/// `x` rounded to nearest, ties to even (as [`Format::round`] and the
/// conversions round), in the fixed-point `format`: its raw integer, or
/// [`SceneError::DoesNotFit`] (also for a floating-point `format`, which
/// callers never pass).
pub(crate) fn round_exact(format: Format, x: Exact, field: Field) -> Result<i64, SceneError> {
    let refused = SceneError::DoesNotFit {
        field,
        value: x.to_f64(),
        format,
    };
    let Some(frac) = format.frac_bits() else {
        return Err(refused);
    };
    let raw = i128::from(x.raw);
    let rounded = match frac.checked_sub(x.frac) {
        // A finer grid: exact. |raw| ≤ 2^63 and the shift at most 64, so
        // the result stays within ±2^127 (only −2^127 reaches it).
        Some(up) => raw << up,
        None => {
            // 1..=64 bits dropped: floor, then up past the half, or at the
            // half to the even neighbour.
            let down = x.frac - frac;
            let floor = raw >> down;
            let rest = raw - (floor << down);
            let half = 1i128 << (down - 1);
            if rest > half || (rest == half && floor & 1 == 1) {
                floor + 1
            } else {
                floor
            }
        }
    };
    let top = 1i128 << (format.bits() - 1);
    match i64::try_from(rounded) {
        Ok(raw) if (-top..top).contains(&rounded) => Ok(raw),
        _ => Err(refused),
    }
}

/// The one exact reading of a 64-bit fixed-point scene for a fixed-point
/// `format`: [`check_camera`]'s and [`check_sphere`]'s checks, in their
/// order, on the exact values ([`Exact`]) and their exact rounding
/// ([`round_exact`]). Returns the camera's rounded raw values (TL, TR, BR,
/// BL, eye) and hands each sphere's (index, centre, radius, `ρa`) to
/// `sphere`, whose error ends the reading. [`Scene::check_format`] and
/// [`Scene::to_format`] both read through it, so they agree exactly.
///
/// `None` unless `S` is 64-bit fixed point and `format` fixed point: every
/// other value is exact in `f64`, and read through it.
pub(crate) fn read_exactly<S: Real, const N: usize, const L: usize>(
    scene: &Scene<S, N, L>,
    format: Format,
    mut sphere: impl FnMut(usize, [i64; 3], i64, [f64; 3]) -> Result<(), SceneError>,
) -> Option<Result<Points<i64>, SceneError>> {
    if S::FORMAT.bits() != 64 || !S::FORMAT.is_fixed() || !format.is_fixed() {
        return None;
    }
    let point = |v: Vec3<S>| Some([Exact::of(v.x)?, Exact::of(v.y)?, Exact::of(v.z)?]);
    let cam = scene.camera();
    let [tl, tr, br, bl] = cam.view_plane();
    let plane = [point(tl)?, point(tr)?, point(br)?, point(bl)?];
    let (width, height) = (cam.width(), cam.height());
    let camera =
        match check_camera_exact(format, S::FORMAT, point(cam.eye())?, plane, width, height) {
            Ok(camera) => camera,
            Err(e) => return Some(Err(e)),
        };
    for (i, s) in scene.spheres().iter().enumerate() {
        let (center, radius) = (point(s.center())?, Exact::of(s.radius())?);
        let read = check_sphere_exact(format, i, center, radius, s.ambient())
            .and_then(|(center, radius)| sphere(i, center, radius, s.ambient()));
        if let Err(e) = read {
            return Some(Err(e));
        }
    }
    Some(Ok(camera))
}

/// A light's position in a 64-bit fixed-point scene ([`read_exactly`]'s
/// case) rounded exactly into `format`: its raw values, or the error that
/// it does not fit. Any rounding of a position is a valid light.
pub(crate) fn read_light_exactly<S: Real>(
    position: Vec3<S>,
    format: Format,
    field: Field,
) -> Result<[i64; 3], SceneError> {
    match [
        Exact::of(position.x),
        Exact::of(position.y),
        Exact::of(position.z),
    ] {
        [Some(x), Some(y), Some(z)] => round_point(format, [x, y, z], field),
        // Only floats have no raw value, and they are not read this way.
        _ => Err(SceneError::NotFinite { field }),
    }
}

/// The nearest `f64` of each coordinate.
fn approx(p: [Exact; 3]) -> Vec3<f64> {
    Vec3::new(p[0].to_f64(), p[1].to_f64(), p[2].to_f64())
}

/// [`round_exact`] of each coordinate.
fn round_point(format: Format, p: [Exact; 3], field: Field) -> Result<[i64; 3], SceneError> {
    Ok([
        round_exact(format, p[0], field)?,
        round_exact(format, p[1], field)?,
        round_exact(format, p[2], field)?,
    ])
}

/// [`check_camera`] of exact values given in the 64-bit fixed-point format
/// `given` for the fixed-point `format`, in its order: the rounded raw values (TL,
/// TR, BR, BL, eye).
fn check_camera_exact(
    format: Format,
    given: Format,
    eye: [Exact; 3],
    view_plane: [[Exact; 3]; 4],
    width: u32,
    height: u32,
) -> Result<Points<i64>, SceneError> {
    check_camera_given(given, approx(eye), view_plane.map(approx), width, height)?;
    let eye = round_point(format, eye, Field::Eye)?;
    let [tl, tr, br, bl] = view_plane;
    let raw = [
        round_point(format, tl, Field::ViewPlane(0))?,
        round_point(format, tr, Field::ViewPlane(1))?,
        round_point(format, br, Field::ViewPlane(2))?,
        round_point(format, bl, Field::ViewPlane(3))?,
        eye,
    ];
    check_degenerate_fixed(raw, format.bits() <= 32)?;
    Ok(raw)
}

/// [`check_sphere`] of exact values for the fixed-point `format`, in its
/// order: the rounded raw centre and radius of sphere `index`.
fn check_sphere_exact(
    format: Format,
    index: usize,
    center: [Exact; 3],
    radius: Exact,
    ambient: [f64; 3],
) -> Result<([i64; 3], i64), SceneError> {
    let index = Some(index);
    let radius_field = Field::SphereRadius(index);
    check_sphere_given(index, approx(center), radius.to_f64(), ambient)?;
    let center = round_point(format, center, Field::SphereCenter(index))?;
    match round_exact(format, radius, radius_field)? {
        rounded if rounded > 0 => Ok((center, rounded)),
        _ => Err(SceneError::RadiusRoundsToZero {
            field: radius_field,
            value: radius.to_f64(),
            format,
        }),
    }
}

/// `x` rounded to nearest in `format` as the conversion rounds it (exactly
/// from the raw value where `S` is 64-bit fixed point and `format` fixed
/// point, see [`read_exactly`]; through `f64` otherwise), as an `f64`:
/// exact for every format of at most 32 bits. NaN where an exactly read
/// value does not fit `format`.
pub(crate) fn rounded<S: Real>(x: S, format: Format) -> f64 {
    let exact = S::FORMAT.bits() == 64 && format.is_fixed();
    match (Exact::of(x), format.frac_bits()) {
        // The field only names an error, which NaN stands for here.
        (Some(e), Some(frac)) if exact => {
            round_exact(format, e, Field::Eye).map_or(f64::NAN, |raw| Exact { raw, frac }.to_f64())
        }
        _ => format.round(x.to_f64()),
    }
}

/// A signed 256-bit integer in two's complement, little-endian limbs: just
/// enough for the exact triple product of 64-bit coordinates. Every result
/// the camera check forms is below 2^195 in magnitude, so the arithmetic
/// modulo 2^256 is exact.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct I256([u64; 4]);

impl I256 {
    fn from_i128(x: i128) -> Self {
        let bits = x as u128;
        let sign = if x < 0 { u64::MAX } else { 0 };
        Self([bits as u64, (bits >> 64) as u64, sign, sign])
    }

    fn is_zero(self) -> bool {
        self.0 == [0; 4]
    }

    // Out of line, as `mul`: a dozen uses, one copy (flash).
    #[inline(never)]
    fn add(self, rhs: Self) -> Self {
        let mut out = [0u64; 4];
        let mut carry = 0u128;
        for (o, (a, b)) in out.iter_mut().zip(self.0.iter().zip(rhs.0)) {
            let t = u128::from(*a) + u128::from(b) + carry;
            *o = t as u64;
            carry = t >> 64;
        }
        Self(out)
    }

    fn neg(self) -> Self {
        Self(self.0.map(|limb| !limb)).add(Self::from_i128(1))
    }

    fn sub(self, rhs: Self) -> Self {
        self.add(rhs.neg())
    }

    /// The product modulo 2^256 (exact for the magnitudes above).
    #[inline(never)]
    fn mul(self, rhs: Self) -> Self {
        let mut out = [0u64; 4];
        for (i, &a) in self.0.iter().enumerate() {
            let mut carry = 0u128;
            // Limb i·j lands in limb i + j; those past 3 are dropped (mod 2^256).
            for (o, &b) in out.iter_mut().skip(i).zip(rhs.0.iter()) {
                // a·b + o + carry < 2^128: (2^64 − 1)² + 2·(2^64 − 1) = 2^128 − 1.
                let t = u128::from(a) * u128::from(b) + u128::from(*o) + carry;
                *o = t as u64;
                carry = t >> 64;
            }
        }
        Self(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `check_format` rounds with `Format::fits`/`Format::round`, the
    /// conversion with `Real::checked_from_f64`: they must agree, at every
    /// edge, for the two to be one check.
    #[test]
    fn format_rounding_is_the_conversion() {
        struct Agree;
        impl crate::FormatVisitor for Agree {
            type Output = ();
            fn visit<S: crate::Real>(self) {
                let format = S::FORMAT;
                let ulp = format.ulp_at(1.0);
                let mut values = vec![0.0, 1.0, -1.0, 0.5, 1e-300, 1e300, f64::NAN, f64::INFINITY];
                if let Some((lo, hi)) = format.range() {
                    for edge in [lo, hi] {
                        for k in [-1.5, -1.0, -0.5, -0.25, 0.0, 0.25, 0.5, 1.0, 1.5] {
                            values.push(edge + k * format.ulp_at(edge));
                        }
                    }
                }
                for k in [0.5, 1.5, 2.5, -0.5, -2.5, 0.49, 0.51] {
                    values.push(k * ulp);
                }
                for x in values {
                    let converted = S::checked_from_f64(x);
                    assert_eq!(format.fits(x), converted.is_some(), "{format}: {x}");
                    if let Some(c) = converted {
                        assert_eq!(format.round(x), c.to_f64(), "{format}: {x}");
                    }
                }
            }
        }
        for format in crate::CANDIDATE_FORMATS {
            crate::with_format(format, Agree);
        }
    }

    #[test]
    fn wide_integers_are_exact() {
        let big = I256::from_i128(i128::from(i64::MAX) * 2 + 1); // 2^64 − 1
        let square = big.mul(big); // 2^128 − 2^65 + 1
        let cube = square.mul(big);
        assert!(!cube.is_zero());
        assert!(cube.sub(cube).is_zero());
        assert_eq!(big.neg().mul(big.neg()), square);
        assert_eq!(big.neg().mul(big), square.neg());
        assert_eq!(
            I256::from_i128(-3).mul(I256::from_i128(7)),
            I256::from_i128(-21)
        );
        // (2^64 − 1)³ − (2^64 − 1)²·(2^64 − 1) = 0, through another order.
        assert!(cube.sub(big.mul(square)).is_zero());
        assert!(!cube.sub(square).is_zero());
    }

    /// The narrow and the wide test, which must agree on narrow values.
    fn check_degenerate_fixed_both(raw: Points<i64>) -> Result<(), SceneError> {
        let wide = check_degenerate_fixed(raw, false);
        assert_eq!(check_degenerate_fixed(raw, true), wide);
        wide
    }

    fn lecture(eye: [i64; 3]) -> Points<i64> {
        [[-1, 1, 0], [1, 1, 0], [1, -1, 0], [-1, -1, 0], eye]
    }

    #[test]
    fn fixed_refusals_are_exactly_degenerate() {
        // One unit in front of the plane is valid, in any fixed format.
        assert_eq!(check_degenerate_fixed_both(lecture([0, 0, -1])), Ok(()));
        assert_eq!(check_degenerate_fixed_both(lecture([5, -7, 1])), Ok(()));
        // In the plane: the triple product is exactly 0.
        assert_eq!(
            check_degenerate_fixed_both(lecture([9, 4, 0])),
            Err(SceneError::EyeInViewPlane)
        );
        // Collinear corners: the cross product is exactly 0.
        let line = [[0, 0, 0], [1, 1, 1], [3, 3, 3], [2, 2, 2], [0, 0, -1]];
        assert_eq!(
            check_degenerate_fixed_both(line),
            Err(SceneError::DegenerateViewPlane)
        );
        // At the edge of 64-bit raw values the products pass 2^128, and a
        // difference of one unit still counts.
        let (lo, hi) = (i64::MIN, i64::MAX);
        let edge = [[lo, hi, 0], [hi, hi, 0], [hi, lo, 0], [lo, lo, 0]];
        let at = |z: i64| [edge[0], edge[1], edge[2], edge[3], [0, 0, z]];
        assert_eq!(check_degenerate_fixed(at(-1), false), Ok(()));
        assert_eq!(check_degenerate_fixed(at(lo), false), Ok(()));
        assert_eq!(
            check_degenerate_fixed(at(0), false),
            Err(SceneError::EyeInViewPlane)
        );
        // A plane tilted by one unit over the full range: not degenerate.
        let tilted = [
            [lo, hi, 0],
            [hi, hi, 1],
            [hi, lo, 1],
            [lo, lo, 0],
            [0, 0, 0],
        ];
        assert_eq!(check_degenerate_fixed(tilted, false), Ok(()));
    }

    #[test]
    fn float_refusals_are_degenerate_within_f64_rounding() {
        let f = |p: Points<i64>| p.map(|v| v.map(|x| x as f64));
        assert_eq!(check_degenerate_float(f(lecture([0, 0, -1]))), Ok(()));
        assert_eq!(
            check_degenerate_float(f(lecture([3, 2, 0]))),
            Err(SceneError::EyeInViewPlane)
        );
        // 1e-300 in front of a plane of size 1 is certainly not in it.
        let mut near = f(lecture([0, 0, 0]));
        near[4][2] = -1e-300;
        assert_eq!(check_degenerate_float(near), Ok(()));
        for scale in [1e-300, 1e300] {
            let scaled = f(lecture([0, 0, -1])).map(|p| p.map(|x| x * scale));
            assert_eq!(check_degenerate_float(scaled), Ok(()), "{scale}");
        }
        let zero = [[0.0; 3]; 5];
        assert_eq!(
            check_degenerate_float(zero),
            Err(SceneError::DegenerateViewPlane)
        );
    }

    /// An `I32F32` scene with a sphere at `(x, y, 3)`, radius 1.
    fn i32f32_scene(x: i64, y: i64) -> Scene<fixed::types::I32F32, 1> {
        use fixed::types::I32F32;
        let n = I32F32::from_num;
        let mut scene =
            Scene::new(crate::Camera::lecture(4, 4).unwrap(), [1.0; 3], [0.0; 3]).unwrap();
        let center = Vec3::new(I32F32::from_bits(x), I32F32::from_bits(y), n(3));
        scene
            .push(crate::Sphere::new(center, n(1), [0.5; 3]).unwrap())
            .unwrap();
        scene
    }

    /// `to_format` into every format, for comparing with `check_format`.
    struct Converts<'a>(&'a Scene<fixed::types::I32F32, 1>);

    impl crate::FormatVisitor for Converts<'_> {
        type Output = Result<(), SceneError>;
        fn visit<S: Real>(self) -> Self::Output {
            self.0.to_format::<S, 1>().map(drop)
        }
    }

    /// Raw `2^63 − 8`: `2^31 − 2^−29` in I32F32, 60 significant bits at the
    /// top of the range. `f64` rounds it up to `2^31`, which I32F32 cannot
    /// hold: read through `f64`, the scene's own format refused it.
    #[test]
    fn a_value_beyond_f64_converts_where_check_format_accepts_it() {
        use fixed::types::I32F32;
        let top = i64::MAX - 7;
        assert_eq!(top.count_ones(), 60);
        assert_eq!(I32F32::from_bits(top).to_f64(), 2f64.powi(31));
        let scene = i32f32_scene(top, 0);
        assert_eq!(scene.check_format(I32F32::FORMAT), Ok(()));
        assert_eq!(scene.to_format::<I32F32, 1>().as_ref(), Ok(&scene));
        let mut accepting = 0;
        for format in crate::CANDIDATE_FORMATS {
            let check = scene.check_format(format);
            assert_eq!(
                check,
                crate::with_format(format, Converts(&scene)),
                "{format}"
            );
            accepting += usize::from(check.is_ok());
        }
        // I32F32 up to I64F0, f32 and f64 (which read it as 2^31).
        assert_eq!(accepting, 33 + 2);
        // Rounded once into I33F31: 2^62 − 4 raw, not 2^62.
        let wider = scene.to_format::<fixed::types::I33F31, 1>().unwrap();
        assert_eq!(wider.spheres()[0].center().x.to_bits(), (1 << 62) - 4);
    }

    /// `2^30 + ½ + 2^−32`: rounded once into I32F0 it is `2^30 + 1`; read
    /// through `f64` first it would be the tie `2^30 + ½`, and then `2^30`.
    /// The span path reads it the same way.
    #[test]
    fn a_value_beyond_f64_is_rounded_once() {
        use fixed::types::I32F0;
        let scene = i32f32_scene(0, (1 << 62) + (1 << 31) + 1);
        let rounded = scene.to_format::<I32F0, 1>().unwrap();
        assert_eq!(
            rounded.spheres()[0].center().y,
            I32F0::from_num((1 << 30) + 1)
        );
        assert_eq!(scene.check_format(I32F0::FORMAT), Ok(()));
        let spans = crate::span::Spans::<1>::for_scene(&scene, I32F0::FORMAT);
        assert!(spans.is_ok());
        assert_eq!(
            spans,
            crate::span::Spans::for_scene(&rounded, I32F0::FORMAT)
        );
    }

    #[test]
    fn exact_rounding_ties_to_even_and_refuses_past_the_range() {
        let i8f8 = Format::fixed(8, 8).unwrap();
        let at = |raw: i64, frac: u8, format| round_exact(format, Exact { raw, frac }, Field::Eye);
        // Two fraction bits dropped: 0.25 and 0.75 of a unit, and the ties.
        for (raw, expected) in [
            (4 * 3 + 1, 3),
            (4 * 3 + 3, 4),
            (4 * 3 + 2, 4),
            (4 * 2 + 2, 2),
        ] {
            assert_eq!(at(raw, 10, i8f8), Ok(expected), "{raw}");
            assert_eq!(at(-raw, 10, i8f8), Ok(-expected), "-{raw}");
        }
        // Finer: exact; the top of the range and one step past it.
        assert_eq!(at(i64::from(i16::MAX), 8, i8f8), Ok(i64::from(i16::MAX)));
        assert_eq!(at(i64::from(i16::MIN), 8, i8f8), Ok(i64::from(i16::MIN)));
        assert!(at(i64::from(i16::MAX) + 1, 8, i8f8).is_err());
        // −128 − 2^−9 is a tie, to the even −128; −128 − 3·2^−9 rounds past it.
        assert_eq!(
            at(i64::from(i16::MIN) * 2 - 1, 9, i8f8),
            Ok(i64::from(i16::MIN))
        );
        assert!(at(i64::from(i16::MIN) * 2 - 3, 9, i8f8).is_err());
        let i0f64 = Format::fixed(0, 64).unwrap();
        let i64f0 = Format::fixed(64, 0).unwrap();
        assert_eq!(
            at(-1, 0, i0f64),
            Err(SceneError::DoesNotFit {
                field: Field::Eye,
                value: -1.0,
                format: i0f64
            })
        );
        // Sixty-four bits dropped: −½ and −1½ are ties, to 0 and −2.
        assert_eq!(at(i64::MIN, 64, i64f0), Ok(0));
        assert_eq!(at(-3, 1, i64f0), Ok(-2));
        assert_eq!(at(i64::MAX, 0, i64f0), Ok(i64::MAX));
    }
}
