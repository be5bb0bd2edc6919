//! Range and error analysis of a scene for a number format, and the `auto`
//! choice of format.
//!
//! # Range
//!
//! The renderer rescales every sphere and the ray directions by powers of
//! two into the format's working magnitude (see [`crate::Renderer`]), and
//! forms every difference of points in a double-width intermediate. So no
//! derived quantity (|e − q| + r, |s − e|, A, B, C) can leave the range:
//! a format accepts a scene exactly when every input value fits it.
//!
//! # Silhouette error
//!
//! Let `ε` be the format's [relative resolution](Format::relative_resolution)
//! and `U = ε·W` its spacing at the working magnitude. Per sphere, in the
//! sphere's scale (`|f| + r ≤ W`):
//!
//! - the direction `u` is off by a relative `δu ≤ 3·U/|d|min + 3·ε`: three
//!   roundings of each component of `d`, whose shortest length is the eye's
//!   distance to the plane, and the normalization;
//! - the distance `h = |p|` from the centre to the ray is off by
//!   `δh ≤ 4·U + |f|·δu + δ(h²)/(2r)`, where `δ(h²)` is `2.5·U` for fixed
//!   point (absolute roundings of `p·p` and `r²`) and `3·ε·r²` for floats;
//! - inputs rounded into the format move the centre, the radius and the eye
//!   by half an ulp per component each, and the view-plane corners likewise.
//!
//! A change `δh` moves the silhouette by the angle `δh/L`, where
//! `L = √(|f|² − r²)` is the length of the tangent from the eye. One pixel
//! subtends at least `θ = pitch·h_e/reach²` (the grid pitch, the eye's
//! distance `h_e` to the plane and the farthest corner `reach`). The bound is
//! twice the worst sphere's `δθ/θ`, in pixels.
//!
//! The tests in `tests/numerics.rs` check it against the f64 reference on
//! named extremes and random scenes.

use crate::format::Format;
use crate::real::Real;
use crate::scene::Scene;
use crate::error::{Field, SceneError};
use crate::vector::Vec3;

/// What a format can do with a scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Analysis {
    /// The format analysed.
    pub format: Format,
    /// The first input value that does not fit the format, if any; the
    /// format then refuses the scene.
    pub refusal: Option<SceneError>,
    /// The silhouette error bound in pixels: every pixel farther than
    /// `max(bound, 1)` from a reference silhouette shows the reference's
    /// sphere.
    pub silhouette_bound: f64,
}

/// Safety factor over the first-order error estimate.
const SAFETY: f64 = 2.0;

impl Analysis {
    /// Analyses `scene` (in any format) for rendering in `format`.
    ///
    /// When `format` differs from the scene's own, the rounding of each
    /// input into `format` is part of the bound: the reference is the
    /// scene as given.
    pub fn new<T: Real, const N: usize>(scene: &Scene<T, N>, format: Format) -> Self {
        let input_rounding = T::FORMAT != format;
        let refusal = first_misfit(scene, format);
        let camera = scene.camera();
        let eye = camera.eye().to_f64();
        let [tl, tr, br, bl] = camera.view_plane().map(Vec3::to_f64);
        let across = tr.sub(tl);
        let down = bl.sub(tl);
        let normal = across.cross(down);
        let area = normal.length();
        let eye_distance = libm::fabs(normal.dot(eye.sub(tl))) / area;
        let reach = [tl, tr, br, bl].iter().fold(0.0f64, |m, c| m.max(c.sub(eye).length()));
        let skew = area / (across.length() * down.length());
        let pitch = (across.length() / f64::from(camera.width())).min(down.length() / f64::from(camera.height())) * skew;
        let pixel_angle = pitch * eye_distance / (reach * reach);

        let eps = format.relative_resolution();
        // |d| ≥ eye_distance and the directions are scaled so reach ≤ W.
        let direction_error = 3.0 * eps * (2.0 * reach / eye_distance) + 3.0 * eps;
        let half_ulp = |m: f64| if input_rounding { 0.5 * format.ulp_at(m) * 1.75 } else { 0.0 };
        let corner_rounding = [tl, tr, bl].iter().fold(0.0f64, |m, c| m.max(half_ulp(c.max_abs())));
        let direction_error = direction_error + (corner_rounding + half_ulp(eye.max_abs())) / eye_distance;

        let mut worst = 0.0f64;
        for sphere in scene.spheres() {
            let center = sphere.center().to_f64();
            let r = sphere.radius().to_f64();
            let dist = center.sub(eye).length();
            if dist <= r {
                continue; // the eye is inside: the sphere has no silhouette
            }
            let tangent = libm::sqrt((dist - r) * (dist + r));
            // Scaled units: the sphere's extent is brought to between W/2
            // and W, so one U there is at most 2ε·(|f| + r) here.
            let unit = 2.0 * eps * (dist + r);
            let squares = match format {
                Format::Fixed { .. } => 1.25 * unit * unit / r,
                _ => 1.5 * eps * r,
            };
            let rounding = half_ulp(center.max_abs()) + half_ulp(r) + half_ulp(eye.max_abs());
            let dh = 4.0 * unit + dist * direction_error + squares + rounding;
            worst = worst.max(dh / tangent);
        }
        let silhouette_bound = SAFETY * worst / pixel_angle;
        Self { format, refusal, silhouette_bound: if silhouette_bound.is_finite() { silhouette_bound } else { f64::MAX } }
    }

    /// Whether the format renders the scene (every input fits).
    pub const fn accepted(&self) -> bool {
        self.refusal.is_none()
    }

    /// Whether the format renders the scene with a silhouette error under
    /// one pixel: it then differs from the reference only at silhouettes.
    pub fn correct(&self) -> bool {
        self.accepted() && self.silhouette_bound < 1.0
    }
}

/// The first scene value that `format` cannot represent.
fn first_misfit<T: Real, const N: usize>(scene: &Scene<T, N>, format: Format) -> Option<SceneError> {
    let check = |values: &[T], field: Field| {
        values.iter().map(|v| v.to_f64()).find(|&v| !format.fits(v)).map(|value| SceneError::DoesNotFit { field, value, format })
    };
    let camera = scene.camera();
    check(&camera.eye().to_array(), Field::Eye)
        .or_else(|| (0u8..).zip(camera.view_plane()).find_map(|(i, c)| check(&c.to_array(), Field::ViewPlane(i))))
        .or_else(|| {
            scene.spheres().iter().enumerate().find_map(|(i, s)| {
                check(&s.center().to_array(), Field::SphereCenter(i)).or_else(|| check(&[s.radius()], Field::SphereRadius(i)))
            })
        })
}

/// Every format `auto` may pick, cheapest first: narrowest storage first,
/// then the cheapest arithmetic (fixed before float at the same width).
/// Within a width, more fraction bits mean a finer resolution after
/// rescaling, so those come first.
pub const CANDIDATE_FORMATS: [Format; 117] = candidates();

const fn candidates() -> [Format; 117] {
    let mut out = [Format::F64; 117];
    let mut n = 0;
    let widths = [16u8, 32, 64];
    let mut w = 0;
    while w < widths.len() {
        let bits = widths[w];
        let mut frac = bits as i32;
        while frac >= 0 {
            out[n] = Format::Fixed { bits, frac: frac as u8 };
            n += 1;
            frac -= 1;
        }
        if bits == 32 {
            out[n] = Format::F32;
            n += 1;
        }
        w += 1;
    }
    out[n] = Format::F64;
    out
}

/// The cheapest format that renders `scene` correctly (silhouette bound
/// under one pixel), or `f64` when none does.
///
/// ```
/// use fixray::{auto_format, Camera, Format, Scene, Sphere, Vec3};
/// let mut scene = Scene::<f64, 1>::new(Camera::lecture(64, 64)?, [1.0; 3], [0.0; 3])?;
/// scene.push(Sphere::new(Vec3::new(0.0, 0.0, 40000.0), 20000.0, [0.5; 3])?)?;
/// // 40000 does not fit any 16-bit format, nor i16f16.
/// let choice = auto_format(&scene);
/// assert!(matches!(choice, Format::Fixed { bits: 32, frac } if frac < 16));
/// # Ok::<(), fixray::SceneError>(())
/// ```
pub fn auto_format<T: Real, const N: usize>(scene: &Scene<T, N>) -> Format {
    CANDIDATE_FORMATS.iter().copied().find(|&f| Analysis::new(scene, f).correct()).unwrap_or(Format::F64)
}

/// The narrowest format (in [`CANDIDATE_FORMATS`] order) that accepts
/// every input of `scene`, whatever its error.
pub fn smallest_accepting_format<T: Real, const N: usize>(scene: &Scene<T, N>) -> Format {
    CANDIDATE_FORMATS.iter().copied().find(|&f| first_misfit(scene, f).is_none()).unwrap_or(Format::F64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Camera, Sphere};

    #[test]
    fn candidates_are_complete_and_ordered() {
        assert_eq!(CANDIDATE_FORMATS[0], Format::Fixed { bits: 16, frac: 16 });
        assert_eq!(CANDIDATE_FORMATS[16], Format::Fixed { bits: 16, frac: 0 });
        assert_eq!(CANDIDATE_FORMATS[17], Format::Fixed { bits: 32, frac: 32 });
        assert_eq!(CANDIDATE_FORMATS[50], Format::F32);
        assert_eq!(CANDIDATE_FORMATS[116], Format::F64);
    }

    #[test]
    fn refusal_names_the_value() {
        let mut scene = Scene::<f64, 1>::new(Camera::lecture(8, 8).unwrap(), [1.0; 3], [0.0; 3]).unwrap();
        scene.push(Sphere::new(Vec3::new(0.0, 0.0, 40000.0), 1.0, [0.5; 3]).unwrap()).unwrap();
        let i16f16 = Format::Fixed { bits: 32, frac: 16 };
        let a = Analysis::new(&scene, i16f16);
        assert_eq!(a.refusal, Some(SceneError::DoesNotFit { field: Field::SphereCenter(0), value: 40000.0, format: i16f16 }));
        assert_eq!(smallest_accepting_format(&scene), Format::Fixed { bits: 32, frac: 15 });
    }
}
