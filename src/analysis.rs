//! Range and error analysis of a scene for a number format, and the `auto`
//! choice of format.
//!
//! # Range
//!
//! The renderer rescales every sphere and the ray directions by powers of
//! two into the format's working magnitude `W` (see [`crate::Renderer`]),
//! and forms every difference of points in a double-width intermediate. So
//! no derived quantity (|e − q| + r, |s − e|, A, B, C) can leave the range:
//! a format accepts a scene exactly when [`Scene::check_format`] does, the
//! check of the one conversion [`Scene::to_format`]: every geometric input
//! value fits it, no radius rounds to zero, and the rounded camera is not
//! exactly degenerate. Colours are not values of the format.
//!
//! # Silhouette error
//!
//! The bound is an angle, converted to pixels by the smallest angle one
//! pixel subtends anywhere on the view plane, `θ = pitch·h/R²` (`pitch` the
//! shorter grid step times the sine of the plane's skew, `h` the eye's
//! distance to the plane, `R` the farthest corner's). The angle is the ray
//! direction's error plus the largest of the sphere and pair terms below.
//!
//! Rounding model, in scaled units (lengths ≤ `W`): a result rounded to
//! nearest is off by `½U` in fixed point (`U = ε·W` the spacing) and by
//! `½ε·|x|` in floating point; a truncation or floor by `U`; fixed-point sums
//! and differences are exact; float power-of-two scaling is exact.
//!
//! - **Ray direction.** Each component of `d = (TL − e) + ρ₁·(TR − TL) +
//!   ρ₂·(BL − TL)` (scaled so that `R ≤ W`) carries the roundings of the
//!   three scaled vectors and of the two ratios: `2.5U` in fixed point. Its
//!   length is at least `h·2^−v`, which gives the angle. Normalizing to
//!   `|u| = W` truncates each component (`U`), a further `√3·U/W`, and
//!   leaves a length error `η` (from the rounded `d·d` and its floor root).
//! - **One sphere** (scale `2^k`, `|f| + r ≤ W` with `f = q − e`): the
//!   centre moves by `|δf| ≤ √3·½U`, the radius by `½U`; `p = f − b·u/W`
//!   has a component error across the ray of `√3·(½U/W + ½U)`, and along
//!   the ray of `2η·|f| + δb`, which enters `|p|²` squared. `Δ = r² − |p|²`
//!   is then exact ([`Real::checked_root_of_squares_diff`]). So `|p|` — the
//!   ray's distance to the centre — is off by at most
//!   `E = δr + |δp⊥| + along²/(2r) + |δf|`, scaled back by `2^k`, plus the
//!   rounding of the inputs into the format when the scene is given in
//!   another one (computed exactly, value by value). The silhouette cone, `sin α = r/|f|`, then widens or
//!   narrows to `sin α = (r ± E)/|f|`; the difference of the two angles is
//!   the sphere's term.
//! - **Depth order of two spheres.** Each computed hit lies within
//!   `E' = E + δb + η·|f| + δ√` of its sphere, measured along the normal
//!   (the error of `τ` times `|n·u|`: the `1/√Δ` of the root cancels).
//!   In `f32` a clear hit takes its root from a `Δ` formed in `f32`, off by
//!   `δΔ ≤ 5u·r²` (`u = 2^−24`), which adds `δΔ/r` to `E'`; hit or miss is
//!   still the exact test's.
//!   Two computed hits can swap only on a ray that meets both shells: the
//!   band of each sphere within `E'₁ + E'₂` of the other. Its arc length
//!   from the intersection circle (on either side, or its whole width when
//!   the spheres do not intersect) over the eye's distance to the band is
//!   the pair's term. Where the spheres meet at an angle `θ₁₂` this is
//!   about `(E'₁ + E'₂)/(τ·sin θ₁₂)`: grazing and tangent spheres get large
//!   bounds, as they must. Spheres identical in every input are exempt: the
//!   renderer computes bit-identical depths and the first wins, as in the
//!   reference.
//! - An eye within `E'` of a sphere's surface cannot tell the near root
//!   from the far one: the bound is then infinite.
//!
//! - **The exact span path.** Where the renderer takes
//!   [`RenderPath::Spans`] (decided here by the same test the renderer
//!   makes, or taken from the renderer itself by [`Prepared`]), its image is the exact image of the scene's values in the
//!   format: every arithmetic term above is zero, and only the rounding of
//!   the inputs remains, in the sphere, pair and near-surface terms alike.
//!
//! All terms are first-order upper bounds; [`SAFETY`] covers the neglected
//! second-order terms. The guarantee is checked, not just derived, by
//! `tests/numerics.rs` (named extremes in every format) and
//! `tests/properties.rs` (random scenes); `examples/error_table.rs` prints
//! the bound next to the measured error.
//!
//! # Colour error of lit pixels
//!
//! In a lit scene ([`Scene::is_lit`]) each lit pixel is shaded in the
//! format's arithmetic on either path, from the per-pixel path's ray and
//! hit. [`Analysis::color_bound`] bounds the resulting error of every
//! channel, in 8-bit levels before quantization, on every lit pixel off
//! the silhouettes and shadow edges, by the same first-order rounding
//! model carried through the normal, the cosine `N·L` and the integer
//! colour sum (the terms are listed on `color_error`). A grazing light
//! costs nothing special; a light near a sphere's surface (`r/ℓ → 1`)
//! makes the cosine ill-conditioned and the bound large, and one within
//! rounding of any sphere's surface makes it infinite. [`Analysis::correct`]
//! and so [`auto_format`] require it under one level. `tests/lights.rs`
//! checks it on the lit bench, on named extremes and on random scenes.
//!
//! A feature smaller than a pixel (a far sphere, a thin protrusion) may
//! fall between the reference's samples and so have no silhouette pixel;
//! the bound still limits how far from the feature a wrong pixel can be.

use crate::error::SceneError;
use crate::format::Format;
use crate::real::{Real, pow2_f64};
#[cfg(feature = "per-pixel")]
use crate::render::Renderer;
use crate::render::{RenderPath, fit_shift, light_reach};
use crate::scene::Scene;
use crate::span::Spans;
use crate::vector::Vec3;

/// What a format can do with a scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Analysis {
    /// The format analysed.
    pub format: Format,
    /// Why the format refuses the scene, if it does: the error
    /// [`Scene::check_format`] gives, which is the error
    /// [`Scene::to_format`] returns, so "accepted here" and "converts and
    /// renders" are the same fact.
    pub refusal: Option<SceneError>,
    /// The silhouette error bound in pixels: every pixel farther than
    /// `max(bound, 1)` from a reference silhouette shows the reference's
    /// sphere. `f64::INFINITY` when nothing can be promised.
    pub silhouette_bound: f64,
    /// The path the renderer takes for the scene in this format. On
    /// [`RenderPath::Spans`] the render is exact for the format's values,
    /// so only the rounding of the inputs enters the bound.
    pub path: RenderPath,
    /// The colour error bound of lit pixels, in 8-bit channel levels
    /// before quantization (0 for a scene that is not lit): on every lit
    /// pixel that is neither on a reference silhouette nor on a shadow
    /// edge (a neighbour showing another sphere, or seeing other lights),
    /// each channel's value is within this of the reference's, so the
    /// quantized colours are equal wherever the reference is farther than
    /// this from a rounding boundary. See [`Analysis::new`]'s colour terms.
    pub color_bound: f64,
    /// The format lit pixels are shaded in: `format` itself, or another
    /// ([`Analysis::shaded`], [`crate::Renderer::shaded`]).
    pub shading: Format,
}

/// Factor over the first-order error terms, for the neglected
/// second-order ones (products of two errors, the curvature of `asin`).
const SAFETY: f64 = 1.5;

/// How far each kind of operation of the render path can be from its exact
/// result, in one format (see the module docs).
#[derive(Debug, Clone, Copy)]
struct Rounding {
    fixed: bool,
    /// Relative resolution `ε`.
    eps: f64,
    /// The spacing `U = ε·W` of fixed point (for floats, `ε` at `W = 1`).
    unit: f64,
    /// The working magnitude `W`.
    w: f64,
    /// Half the smallest subnormal (floats): the floor of any rounding.
    tiny: f64,
    /// How far the hit test's `Δ` can be from the exact one, relative to
    /// `r²`: `f32` takes a clear hit's root from its own `Δ`
    /// ([`crate::real::F32_FILTERED_DELTA_ERROR`]); every other format's
    /// root comes from the exact test's `Δ`, whose error `disc` counts.
    filtered_delta: f64,
}

impl Rounding {
    /// Exact arithmetic: every operation's error is zero.
    const EXACT: Self = Self {
        fixed: true,
        eps: 0.0,
        unit: 0.0,
        w: 1.0,
        tiny: 0.0,
        filtered_delta: 0.0,
    };

    fn new(format: Format) -> Self {
        let eps = format.relative_resolution();
        let w = pow2_f64(format.work_exp());
        let f32 = format == Format::F32;
        Self {
            fixed: format.is_fixed(),
            eps,
            unit: eps * w,
            w,
            tiny: if f32 { pow2_f64(-150) } else { 0.0 },
            filtered_delta: if f32 {
                crate::real::F32_FILTERED_DELTA_ERROR
            } else {
                0.0
            },
        }
    }

    /// Rounding to nearest of a result of magnitude at most `m`.
    fn nearest(&self, m: f64) -> f64 {
        if self.fixed {
            0.5 * self.unit
        } else {
            (0.5 * self.eps * m).max(self.tiny)
        }
    }

    /// A floor or truncation (fixed point); to nearest for floats.
    fn down(&self, m: f64) -> f64 {
        if self.fixed {
            self.unit
        } else {
            self.nearest(m)
        }
    }

    /// A sum or difference: exact in fixed point.
    fn add(&self, m: f64) -> f64 {
        if self.fixed { 0.0 } else { self.nearest(m) }
    }

    /// A power-of-two scaling: exact for floats (but for underflow).
    fn scale(&self, m: f64) -> f64 {
        if self.fixed {
            self.nearest(m)
        } else {
            self.tiny
        }
    }

    /// `x·num/den` or `x·y/z`: one rounding in fixed point, two in floats.
    fn ratio(&self, m: f64) -> f64 {
        if self.fixed {
            self.nearest(m)
        } else {
            2.0 * self.nearest(m)
        }
    }

    /// The dot product of two vectors of length at most `W`: three rounded
    /// products and two sums.
    fn dot(&self) -> f64 {
        let w2 = self.w * self.w;
        3.0 * self.nearest(w2) + 2.0 * self.add(w2)
    }
}

/// The geometry of the view, in `f64`.
struct View {
    eye: Vec3<f64>,
    /// The eye's distance to the view plane.
    eye_distance: f64,
    /// The farthest corner's distance to the eye.
    reach: f64,
    /// The smallest angle a pixel subtends.
    pixel_angle: f64,
}

impl View {
    fn new<T: Real>(camera: &crate::Camera<T>) -> Self {
        let eye = camera.eye().to_f64();
        let [tl, tr, br, bl] = camera.view_plane().map(Vec3::to_f64);
        let across = tr.minus(tl);
        let down = bl.minus(tl);
        let normal = across.cross(down);
        let area = normal.length();
        let eye_distance = libm::fabs(normal.dot(eye.minus(tl))) / area;
        let reach = [tl, tr, br, bl]
            .iter()
            .fold(0.0f64, |m, c| m.max(c.minus(eye).length()));
        // Chebyshev pixel distance ≤ plane distance / (shorter step · sin skew).
        let skew = area / (across.length() * down.length());
        let pitch = (across.length() / f64::from(camera.width()))
            .min(down.length() / f64::from(camera.height()))
            * skew;
        // A plane displacement δs at distance ρ ≤ R from the eye, seen at
        // obliquity cos ψ = h/ρ, subtends at least δs·h/R².
        let pixel_angle = pitch * eye_distance / (reach * reach);
        Self {
            eye,
            eye_distance,
            reach,
            pixel_angle,
        }
    }
}

/// The per-sphere error: how far the computed silhouette (`sil`) and the
/// computed hit points (`depth`) can be from the sphere, in scene units.
#[derive(Debug, Clone, Copy)]
struct SphereError {
    sil: f64,
    depth: f64,
}

/// The rounding of an input into the format, exactly: nothing when the
/// scene is already in it, or for a value it represents (the lecture
/// camera); then, for a shading format of its own, into that one.
#[derive(Debug, Clone, Copy)]
struct InputRounding {
    format: Format,
    rounds: bool,
    /// The shading format's rounding of the format's values, where it
    /// differs from the format.
    then: Option<Format>,
}

impl InputRounding {
    /// The rounding of `scene`'s values into `format`.
    fn new<T: Real, const N: usize, const L: usize>(_: &Scene<T, N, L>, format: Format) -> Self {
        Self {
            format,
            rounds: T::FORMAT != format,
            then: None,
        }
    }

    /// The rounding of `scene`'s values into `format` and then into
    /// `shading`: what the shading of [`crate::Renderer::shaded`] sees.
    fn shaded<T: Real, const N: usize, const L: usize>(
        scene: &Scene<T, N, L>,
        format: Format,
        shading: Format,
    ) -> Self {
        Self {
            then: (shading != format).then_some(shading),
            ..Self::new(scene, format)
        }
    }

    /// How far `x` moves.
    fn of(self, x: f64) -> f64 {
        let into = if self.rounds { self.format.round(x) } else { x };
        match self.then {
            Some(shading) => libm::fabs(shading.round(into) - x),
            None if self.rounds => libm::fabs(into - x),
            None => 0.0,
        }
    }

    /// How far `v` moves, as a length.
    fn of_vector(self, v: Vec3<f64>) -> f64 {
        let (x, y, z) = (self.of(v.x), self.of(v.y), self.of(v.z));
        libm::sqrt(x * x + y * y + z * z)
    }
}

impl Analysis {
    /// Analyses `scene` (in any format) for rendering in `format`.
    ///
    /// When `format` differs from the scene's own, the rounding of each
    /// input into `format` is part of the bound: the reference is the
    /// scene as given.
    ///
    /// This is the check of one candidate format, as [`auto_format`] makes
    /// it: the path is decided by the span path's own test, without
    /// building what only a renderer needs. To render what was analysed,
    /// [`Prepared::new`] converts the scene, builds the renderer and takes
    /// the path from it, once.
    pub fn new<T: Real, const N: usize, const L: usize>(
        scene: &Scene<T, N, L>,
        format: Format,
    ) -> Self {
        Self::shaded(scene, format, format)
    }

    /// [`Analysis::new`] for lit pixels shaded in `shading` rather than in
    /// `format` ([`crate::Renderer::shaded`]): the silhouettes are
    /// `format`'s, the colour bound `shading`'s arithmetic on the inputs
    /// rounded into `format` and then into `shading`.
    ///
    /// ```
    /// use fixray::{Analysis, Camera, Format, Light, Scene, Sphere, Vec3};
    ///
    /// let mut scene = Scene::<f64, 1, 1>::new(Camera::lecture(64, 64)?, [0.2; 3], [0.0; 3])?;
    /// scene.push(Sphere::new(Vec3::new(0.0, 0.0, 3.0), 1.0, [0.5; 3])?.with_diffuse([0.5; 3])?)?;
    /// scene.push_light(Light::new(Vec3::new(2.0, -3.0, 0.0), [1.0; 3])?)?;
    /// let i8f8: Format = "i8f8".parse().unwrap();
    /// let own = Analysis::new(&scene, i8f8);
    /// let f64_shading = Analysis::shaded(&scene, i8f8, Format::F64);
    /// assert_eq!(own.silhouette_bound, f64_shading.silhouette_bound);
    /// assert!(f64_shading.color_bound < own.color_bound);
    /// # Ok::<(), fixray::SceneError>(())
    /// ```
    pub fn shaded<T: Real, const N: usize, const L: usize>(
        scene: &Scene<T, N, L>,
        format: Format,
        shading: Format,
    ) -> Self {
        let path = match Spans::check_scene(scene, format) {
            Ok(()) => RenderPath::Spans,
            Err(reason) => RenderPath::PerPixel { reason },
        };
        Self::on_path(scene, format, shading, path)
    }

    /// The analysis of `scene` in `format`, shaded in `shading`, when the
    /// renderer takes `path` (which [`Analysis::shaded`] and
    /// [`Prepared::new`] decide).
    pub(crate) fn on_path<T: Real, const N: usize, const L: usize>(
        scene: &Scene<T, N, L>,
        format: Format,
        shading_format: Format,
        path: RenderPath,
    ) -> Self {
        #[cfg(test)]
        count::ANALYSES.with(|n| n.set(n.get() + 1));
        let refusal = scene.check_format(format).err();
        let silhouette_bound = Self::silhouette_bound(scene, format, path);
        let color_bound = if scene.is_lit() {
            // Lit pixels are shaded in the shading format's arithmetic on
            // either path, from the per-pixel path's ray and hit in that
            // format: its roundings apply, to the inputs as rounded into
            // `format` and then into it.
            let camera = scene.camera();
            let view = View::new(camera);
            let moved = InputRounding::shaded(scene, format, shading_format);
            let moved3 = |v: Vec3<f64>| moved.of_vector(v);
            let shading = Rounding::new(shading_format);
            let (shading_ray, _) = ray_error(&shading, &view, camera, shading_format, moved3);
            color_error(
                scene,
                shading_format,
                &shading,
                &view,
                shading_ray,
                |x| moved.of(x),
                moved3,
            )
        } else {
            0.0
        };
        Self {
            format,
            refusal,
            silhouette_bound,
            path,
            color_bound: if color_bound.is_nan() {
                f64::INFINITY
            } else {
                color_bound
            },
            shading: shading_format,
        }
    }

    /// [`Analysis::silhouette_bound`] of `scene` in `format` on `path`,
    /// alone: what the per-pixel renderer needs for its footprints.
    // Out of line: the analysis and the per-pixel renderer both ask it,
    // and one copy is most of the analysis' flash on a microcontroller.
    #[inline(never)]
    pub(crate) fn silhouette_bound<T: Real, const N: usize, const L: usize>(
        scene: &Scene<T, N, L>,
        format: Format,
        path: RenderPath,
    ) -> f64 {
        let rounding = InputRounding::new(scene, format);
        if path == RenderPath::Spans && !rounding.rounds {
            // The span path draws the exact image of the scene's values,
            // and a scene already in the format has no input rounding: no
            // silhouette can move. Every term below would be 0, but their
            // f64 work is most of a soft-float setup's analysis (and where
            // an eye lies within f64 rounding of a surface, which the span
            // path's exact test puts outside, they would say infinity).
            return 0.0;
        }
        let camera = scene.camera();
        let view = View::new(camera);
        let rd = match path {
            RenderPath::Spans => Rounding::EXACT,
            RenderPath::PerPixel { .. } => Rounding::new(format),
        };
        let w = rd.w;
        let moved = |x: f64| rounding.of(x);
        let moved3 = |v: Vec3<f64>| rounding.of_vector(v);
        let sqrt3 = libm::sqrt(3.0);

        let eye_rounding = moved3(view.eye);
        let (ray_angle, eta) = ray_error(&rd, &view, camera, format, moved3);
        let dd_error = rd.dot();

        // Per sphere.
        let per_sphere = scene.spheres().iter().map(|sphere| {
            let q = sphere.center().to_f64();
            let r = sphere.radius().to_f64();
            let dist = q.minus(view.eye).length();
            let scale = pow2_f64(-fit_shift(dist + r, format.work_exp()));
            let (d_s, r_s) = (dist * scale, r * scale);
            let df = sqrt3 * rd.nearest(w);
            let dr = rd.scale(r_s);
            let db = dd_error / w + rd.scale(w);
            let dp = rd.nearest(w * w) / w + rd.scale(w) + rd.add(w);
            let along = (2.0 * eta + eta * eta) * d_s + db * (1.0 + eta) + sqrt3 * dp;
            // f32 forms Δ in f64, f64 in itself: four roundings at 2^−53.
            let disc = if rd.fixed {
                0.0
            } else {
                8.0 * pow2_f64(-53) * r_s * r_s
            };
            let dh2 = 2.0 * r_s * (dr + sqrt3 * dp) + along * along + disc;
            let dh = (r_s - libm::sqrt((r_s * r_s - dh2).max(0.0))).max(dh2 / (2.0 * r_s)) + df;
            let input = moved3(q) + moved(r) + eye_rounding;
            let sil = dh / scale + input;
            // A root from a filtered Δ (δΔ ≤ filtered_delta·r²) is off by
            // at most δΔ/√Δ, and so the hit by δΔ/r along the normal.
            let filtered = rd.filtered_delta * r_s;
            let depth = (dh + db + eta * d_s + rd.down(r_s) + rd.add(w) + filtered) / scale + input;
            SphereError { sil, depth }
        });
        // At most N spheres, so no push fails; `collect` into a heapless
        // Vec would carry a panic path (its overflow `expect`).
        let mut errors: heapless::Vec<SphereError, N> = heapless::Vec::new();
        per_sphere.for_each(|e| {
            let _ = errors.push(e);
        });

        let mut worst = 0.0f64;
        for (sphere, error) in scene.spheres().iter().zip(&errors) {
            worst = worst.max(silhouette_angle(
                sphere.center().to_f64().minus(view.eye).length(),
                sphere.radius().to_f64(),
                *error,
            ));
        }
        let spheres = scene.spheres();
        for (i, (a, ea)) in spheres.iter().zip(&errors).enumerate() {
            for (b, eb) in spheres.iter().zip(&errors).skip(i + 1) {
                if a.center() == b.center() && a.radius() == b.radius() {
                    continue; // bit-identical depths: the first wins, as in the reference
                }
                worst = worst.max(pair_angle(&view, a, b, ea.depth + eb.depth));
            }
        }
        let silhouette_bound = SAFETY * (ray_angle + worst) / view.pixel_angle;
        if silhouette_bound.is_nan() {
            f64::INFINITY
        } else {
            silhouette_bound
        }
    }

    /// Whether the format renders the scene (every input fits).
    pub const fn accepted(&self) -> bool {
        self.refusal.is_none()
    }

    /// Whether the format renders the scene with a silhouette error under
    /// one pixel and, where it is lit, a colour error under one level: it
    /// then differs from the reference only at silhouettes and shadow
    /// edges, and by at most one level where a channel is within the
    /// bound of a rounding boundary.
    pub fn correct(&self) -> bool {
        self.accepted() && self.silhouette_bound < 1.0 && self.color_bound < 1.0
    }
}

/// The ray direction's error as an angle, and the error `η` of its length
/// after normalizing, for the roundings `rd`, in the view scale `2^−v`
/// (`R·2^−v ≤ W`), with the rounding of the camera's inputs (`moved3`).
fn ray_error<T: Real>(
    rd: &Rounding,
    view: &View,
    camera: &crate::Camera<T>,
    format: Format,
    moved3: impl Fn(Vec3<f64>) -> f64,
) -> (f64, f64) {
    let (w, sqrt3) = (rd.w, libm::sqrt(3.0));
    let view_scale = pow2_f64(-fit_shift(view.reach, format.work_exp()));
    let component = rd.nearest(w) + 2.0 * (rd.nearest(2.0 * w) + rd.ratio(2.0 * w) + rd.add(w));
    let d_error = sqrt3 * component;
    let d_min = view.eye_distance * view_scale;
    let length_error = rd.dot() / (2.0 * d_min * d_min) + rd.down(w) / d_min;
    let normalize = sqrt3 * rd.ratio(w) / w;
    let eta = length_error / (1.0 - length_error).max(f64::MIN_POSITIVE) + normalize;
    let [tl, tr, _, bl] = camera.view_plane().map(Vec3::to_f64);
    let corner_rounding = [tl, tr, bl].iter().fold(0.0f64, |m, &c| m.max(moved3(c)));
    // A sample point is an affine combination of three corners with
    // weights of total magnitude at most 3.
    let angle = if d_error < 0.5 * d_min && eta < 0.5 {
        d_error / (d_min - d_error)
            + normalize
            + (3.0 * corner_rounding + moved3(view.eye)) / view.eye_distance
    } else {
        f64::INFINITY
    };
    (angle, eta)
}

/// The colour error bound of lit pixels, in levels (see
/// [`Analysis::color_bound`]): the largest over spheres of the sum over
/// lights of `255·Ip·ρd·δcos`, with the integer colour sum's roundings.
///
/// In units of `W` (so every rounding of a scaled length is at most `ε`,
/// `rd.unit/W`), for sphere `i` (`d = |f|`, `r` scaled) and a light at
/// distance `ℓ` from its centre (`w = r/ℓ`), following the arithmetic of
/// [`crate::Renderer`]'s shading:
///
/// - the direction `u` is off by the angle `δθ` ([`ray_error`]), so
///   `δb ≤ 4ε + d·δθ` and `|δp| ≤ 2√3ε + δb + d·δθ`;
/// - `√Δ` is off by `ε + r·|δp|/√Δ`, and by `5u·r²/√Δ` more in `f32`,
///   whose clear hits take the root of a `Δ` formed in `f32`. A pixel off
///   the silhouette has a neighbour one pixel angle `θ` farther out that
///   still hits, so
///   `r − |p| ≥ d·cos α·θ` (`sin α = r/d`) and `√Δ ≥ √(r·d·cos α·θ)`;
/// - the hit point `m` is then off by `|δm| = |δp| + δ√Δ + r·δθ + 2ε`, and
///   `s = (m·ĥ)/r` by `δs = (|δm| + 1.5ε)/r + (√3 + 2)ε` (the dot's three
///   roundings, `ĥ`'s, the quotient's floor and the scaling);
/// - `cos = (s − w)/D`, `D ≥ 1 − w`, has `|∂cos/∂s| ≤ (1 + w)/(1 − w)³`
///   and `|∂cos/∂w| ≤ 1/(1 − w)³`; forming `D²` (three products) and its
///   floor root adds `(1.5ε/(1 − w) + ε)/(1 − w)`, the quotient `ε`, the
///   cosine's 16-bit floor `2^−16`;
/// - the inputs' rounding into the format moves `N` by
///   `(|δq| + δr + δe)(1 + r/√Δ)/r` and `ĥ` and `w` by
///   `(|δq| + |δlight| + δr)/ℓ`;
/// - the sum: each light's gain is rounded (½), the product floored (1)
///   and the base rounded (½), in 1/256 of a level.
///
/// Shadow decisions are not in this bound: a pixel whose lights differ
/// from a neighbour's is a shadow edge, excluded as a silhouette is. A
/// light within rounding of any sphere's surface makes the bound infinite:
/// whether that sphere hides it from a whole region is then undecided.
fn color_error<T: Real, const N: usize, const L: usize>(
    scene: &Scene<T, N, L>,
    format: Format,
    rd: &Rounding,
    view: &View,
    ray_angle: f64,
    moved: impl Fn(f64) -> f64,
    moved3: impl Fn(Vec3<f64>) -> f64,
) -> f64 {
    let eps = rd.unit / rd.w;
    let sqrt3 = libm::sqrt(3.0);
    let eye_rounding = moved3(view.eye);
    // A light within rounding of a sphere's surface cannot be told inside
    // from outside: the sphere then hides it from everything or from
    // nothing, a whole region's light at stake. The light frame's scale
    // is its farthest sphere's reach; `half_power` is rounded in it.
    for light in scene.lights() {
        let at = light.position().to_f64();
        let reach = light_reach(scene.spheres(), at);
        let shift = fit_shift(reach, format.work_exp());
        let frame = pow2_f64(shift) * rd.w;
        for sphere in scene.spheres() {
            let (q, r) = (sphere.center().to_f64(), sphere.radius().to_f64());
            let input = moved3(q) + moved(r) + moved3(at);
            // Exactly on the surface, with every value of the light frame
            // exact in the format: the renderer decides exactly (the power
            // is exactly 0), as the reference does.
            let g = q.minus(at).scale(pow2_f64(-shift));
            let exact_frame = g.to_array().iter().all(|&c| format.round(c) == c)
                && format.round(r * pow2_f64(-shift)) == r * pow2_f64(-shift);
            let power = q.minus(at).dot(q.minus(at)) - r * r;
            if input == 0.0 && power == 0.0 && exact_frame {
                continue;
            }
            let margin = input + 4.0 * eps * frame + 1e-12 * reach;
            if libm::fabs(q.minus(at).length() - r) <= margin {
                return f64::INFINITY;
            }
        }
    }
    let mut worst = 0.0f64;
    for sphere in scene.spheres().iter().filter(|s| s.is_diffuse()) {
        let q = sphere.center().to_f64();
        let r = sphere.radius().to_f64();
        let dist = q.minus(view.eye).length();
        let scale = pow2_f64(-fit_shift(dist + r, format.work_exp()));
        let (d_s, r_s) = (dist * scale, r * scale);
        // The smallest √Δ off the silhouette, in scene units.
        let root_min = if dist > r {
            let cos_alpha = libm::sqrt(1.0 - (r / dist) * (r / dist));
            libm::sqrt(r * dist * cos_alpha * view.pixel_angle)
        } else {
            libm::sqrt(r * r - dist * dist)
        };
        let root_min_s = root_min * scale;
        let db = 4.0 * eps + d_s * ray_angle;
        let dp = 2.0 * sqrt3 * eps + db + d_s * ray_angle;
        // The root's rounding, |p|'s error through it, and a filtered
        // Δ's error (`filtered_delta`·r², over √Δ).
        let droot = eps + r_s * dp / root_min_s + rd.filtered_delta * r_s * r_s / root_min_s;
        let dm = dp + droot + r_s * ray_angle + 2.0 * eps;
        let input_normal = (moved3(q) + moved(r) + eye_rounding) * (1.0 + r / root_min) / r;
        let dn = (dm + 1.5 * eps) / r_s + input_normal;
        let mut levels = 0.5 / 256.0;
        for light in scene.lights() {
            let to_light = light.position().to_f64().minus(q).length();
            if to_light <= r {
                continue; // lights nothing on this sphere
            }
            let w = r / to_light;
            let input_light = (moved3(q) + moved3(light.position().to_f64()) + moved(r)) / to_light;
            let ds = dn + (sqrt3 + 2.0) * eps + input_light;
            let dw = eps + input_light;
            let gap = 1.0 - w;
            let dcos = ((1.0 + w) * ds + dw) / (gap * gap * gap)
                + (1.5 * eps / gap + eps) / gap
                + eps
                + pow2_f64(-16);
            let ip = light.intensity();
            let rho = sphere.diffuse();
            let gain = (0..3).fold(0.0f64, |m, c| m.max(ip[c] * rho[c]));
            levels += 255.0 * gain * dcos.min(1.0) + 1.5 / 256.0;
        }
        worst = worst.max(levels);
    }
    SAFETY * worst
}

/// A scene converted to the format `S` and prepared for rendering, with
/// its analysis in that format: the integer scene of the span path is built
/// once, by the renderer, and the analysis takes the path from it.
///
/// Plain data: no heap, and nothing to go wrong but the conversion, whose
/// error ([`Scene::to_format`]'s, which [`Scene::check_format`] and
/// [`Analysis::refusal`] give too) comes back.
///
/// ```
/// use embedded_graphics::mock_display::MockDisplay;
/// use embedded_graphics::pixelcolor::Rgb888;
/// use fixed::types::I16F16;
/// use fixray::{Analysis, Camera, Prepared, RenderPath, Scene, Sphere, Vec3};
///
/// let mut scene = Scene::<f64, 2>::new(Camera::lecture(4, 4)?, [1.0; 3], [0.0; 3])?;
/// scene.push(Sphere::new(Vec3::new(0.0, 0.0, 3.0), 2.0, [1.0, 0.0, 0.0])?)?;
/// let prepared = Prepared::<I16F16, 2>::new(&scene)?;
/// // The analysis `auto_format` makes of the candidate, on the renderer's own path.
/// assert_eq!(*prepared.analysis(), Analysis::new(&scene, "i16f16".parse().unwrap()));
/// assert_eq!(prepared.renderer().path(), RenderPath::Spans);
/// let mut display = MockDisplay::<Rgb888>::new();
/// prepared.renderer().draw(&mut display)?;
/// display.assert_pattern(&["KKKK", "KRRK", "KRRK", "KKKK"]);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[cfg(feature = "per-pixel")]
#[derive(Debug, Clone)]
pub struct Prepared<S, const N: usize, const L: usize = 0, H = S> {
    analysis: Analysis,
    renderer: Renderer<S, N, L, H>,
}

#[cfg(feature = "per-pixel")]
impl<S: Real, const N: usize, const L: usize> Prepared<S, N, L> {
    /// Converts `scene` into `S` ([`Scene::to_format`]), prepares its
    /// renderer ([`Renderer::new`], which decides the path and builds the
    /// span path's integer scene where it applies), and analyses `scene`
    /// in `S`'s format on that path: as [`Analysis::new`], with the
    /// rounding of the inputs into `S` in the bound.
    pub fn new<T: Real>(scene: &Scene<T, N, L>) -> Result<Self, SceneError> {
        // The renderer's lights from the converted scene itself: no copy
        // of it in `H = S`, as `Renderer::shaded` would make.
        Prepared::with_renderer(scene, |converted| Ok(Renderer::new(converted)))
    }
}

#[cfg(feature = "per-pixel")]
impl<S: Real, const N: usize, const L: usize, H: Real> Prepared<S, N, L, H> {
    /// [`Prepared::new`] with the lit pixels shaded in `H`
    /// ([`Renderer::shaded`]), and its analysis [`Analysis::shaded`]'s.
    pub fn shaded<T: Real>(scene: &Scene<T, N, L>) -> Result<Self, SceneError> {
        Self::with_renderer(scene, Renderer::shaded)
    }

    /// `scene` converted into `S`, its renderer made by `make`, and the
    /// analysis on that renderer's path.
    fn with_renderer<T: Real>(
        scene: &Scene<T, N, L>,
        make: impl FnOnce(&Scene<S, N, L>) -> Result<Renderer<S, N, L, H>, SceneError>,
    ) -> Result<Self, SceneError> {
        let converted = scene.to_format::<S, N>()?;
        let renderer = make(&converted)?;
        let analysis = Analysis::on_path(scene, S::FORMAT, H::FORMAT, renderer.path());
        Ok(Self { analysis, renderer })
    }

    /// The analysis of the scene as given, in `S`'s format.
    pub const fn analysis(&self) -> &Analysis {
        &self.analysis
    }

    /// The renderer of the converted scene.
    pub const fn renderer(&self) -> &Renderer<S, N, L, H> {
        &self.renderer
    }

    /// The renderer, for a caller that keeps it (the analysis is `Copy`).
    pub fn into_renderer(self) -> Renderer<S, N, L, H> {
        self.renderer
    }
}

/// The widening of a sphere's silhouette cone when the ray's distance to
/// the centre is off by `error.sil` (its depth error for an eye near the
/// surface), as an angle.
fn silhouette_angle(dist: f64, r: f64, error: SphereError) -> f64 {
    if libm::fabs(dist - r) <= error.depth {
        return f64::INFINITY; // near and far root are indistinguishable
    }
    if dist < r {
        return 0.0; // the eye is inside: no silhouette
    }
    let e = error.sil;
    if e == 0.0 {
        // Exact geometry (the span path in the scene's own format): the
        // cone cannot widen, and the arcsines below would all be equal.
        return 0.0;
    }
    let cone = libm::asin(r / dist);
    let wider = libm::asin(((r + e) / dist).min(1.0));
    let narrower = libm::asin(((r - e) / dist).max(0.0));
    (wider - cone).max(cone - narrower)
}

/// The angular reach of the depth-order ambiguity of two spheres whose
/// computed hits are each within `error` (the sum of both) of their
/// surfaces: the band of either sphere within `error` of the other, seen
/// from the eye.
fn pair_angle<T: Real>(view: &View, a: &crate::Sphere<T>, b: &crate::Sphere<T>, error: f64) -> f64 {
    let (qa, ra) = (a.center().to_f64(), a.radius().to_f64());
    let (qb, rb) = (b.center().to_f64(), b.radius().to_f64());
    let d = qa.minus(qb).length();
    if d >= ra + rb + error || d <= libm::fabs(ra - rb) - error {
        return 0.0; // the shells are disjoint: the order cannot flip
    }
    // The eye's distance to the band: to either surface, less the shell.
    let near = libm::fabs(qa.minus(view.eye).length() - ra)
        .max(libm::fabs(qb.minus(view.eye).length() - rb))
        - error;
    if near.is_nan() || near <= 0.0 {
        return f64::INFINITY;
    }
    if error == 0.0 {
        // Exact depths (the span path in the scene's own format): each
        // band is the intersection circle itself, of no width
        // (`band_arc(.., 0.0)` is 0), so the order is never in doubt. The
        // arccosines it would take cost the most of a soft-float setup.
        return 0.0;
    }
    let band = band_arc(ra, rb, d, error).max(band_arc(rb, ra, d, error));
    ((band + error) / near).min(core::f64::consts::PI)
}

/// On a sphere of radius `ra`, the arc length from the intersection circle
/// with a sphere of radius `rb` at centre distance `d` to the farthest
/// point within `error` of the other sphere (the band's whole width when
/// they do not intersect).
fn band_arc(ra: f64, rb: f64, d: f64, error: f64) -> f64 {
    if d.is_nan() || d <= 0.0 {
        return core::f64::consts::PI * ra; // concentric: the whole sphere
    }
    // Polar angle φ on sphere a from the axis towards b: |x − q_b|² =
    // ra² + d² − 2·ra·d·cos φ.
    let cos_at = |rho: f64| ((ra * ra + d * d - rho * rho) / (2.0 * ra * d)).clamp(-1.0, 1.0);
    let lo = libm::acos(cos_at((rb - error).max(0.0)));
    let hi = libm::acos(cos_at(rb + error));
    let c0 = (ra * ra + d * d - rb * rb) / (2.0 * ra * d);
    if c0 > -1.0 && c0 < 1.0 {
        let circle = libm::acos(c0);
        ra * (circle - lo).max(hi - circle)
    } else {
        2.0 * ra * (hi - lo)
    }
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
            out[n] = Format::fixed_layout(bits, frac as u8);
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
/// A format on the exact span path ([`RenderPath::Spans`]) is preferred to
/// any on the per-pixel path, whatever its width: its cost per pixel does
/// not depend on the format. Among those, and then among the per-pixel
/// ones, the first in [`CANDIDATE_FORMATS`] order wins: the narrowest
/// storage, and within it the most fraction bits.
///
/// ```
/// use fixray::{auto_format, Analysis, Camera, Format, RenderPath, Scene, Sphere, Vec3};
/// let mut scene = Scene::<f64, 1>::new(Camera::lecture(64, 64)?, [1.0; 3], [0.0; 3])?;
/// scene.push(Sphere::new(Vec3::new(0.0, 0.0, 40000.0), 20000.0, [0.5; 3])?)?;
/// // 40000 does not fit any 16-bit format, nor i16f16.
/// let choice = auto_format(&scene);
/// assert!(choice.bits() == 32 && choice.frac_bits() < Some(16));
/// assert_eq!(Analysis::new(&scene, choice).path, RenderPath::Spans);
/// # Ok::<(), fixray::SceneError>(())
/// ```
pub fn auto_format<T: Real, const N: usize, const L: usize>(scene: &Scene<T, N, L>) -> Format {
    auto_format_with(scene, |_| ())
}

/// [`auto_format`], handing each candidate's analysis to `seen` as it is
/// made, in [`CANDIDATE_FORMATS`] order: so that a caller that reports the
/// candidates (`render --explain`) analyses each once. Each is checked by
/// [`Analysis::new`], which decides the path without building the span
/// path's integer scene.
///
/// ```
/// use fixray::{auto_format, auto_format_with, Camera, Scene, Sphere, Vec3};
/// let mut scene = Scene::<f64, 1>::new(Camera::lecture(64, 64)?, [1.0; 3], [0.0; 3])?;
/// scene.push(Sphere::new(Vec3::new(0.0, 0.0, 3.0), 1.0, [0.5; 3])?)?;
/// let mut refused = 0;
/// let choice = auto_format_with(&scene, |a| refused += usize::from(!a.accepted()));
/// assert_eq!(choice, auto_format(&scene));
/// assert!(refused > 0); // i0f16 cannot hold the eye
/// # Ok::<(), fixray::SceneError>(())
/// ```
pub fn auto_format_with<T: Real, const N: usize, const L: usize>(
    scene: &Scene<T, N, L>,
    seen: impl FnMut(&Analysis),
) -> Format {
    auto_format_shaded_with(scene, None, seen)
}

/// [`auto_format_with`] for lit pixels shaded in `shading`
/// ([`crate::Renderer::shaded`], [`Analysis::shaded`]), or in each
/// candidate itself for `None`: the cheapest format whose silhouettes, and
/// whose colours shaded so, are correct.
///
/// ```
/// use fixray::{auto_format, auto_format_shaded_with, Camera, Format, Light, Scene, Sphere, Vec3};
/// let mut scene = Scene::<f64, 1, 1>::new(Camera::lecture(64, 64)?, [0.2; 3], [0.0; 3])?;
/// scene.push(Sphere::new(Vec3::new(0.0, 0.0, 3.0), 1.0, [0.5; 3])?.with_diffuse([0.5; 3])?)?;
/// scene.push_light(Light::new(Vec3::new(2.0, -3.0, 0.0), [1.0; 3])?)?;
/// assert_eq!(auto_format_shaded_with(&scene, None, |_| ()), auto_format(&scene));
/// // f64 shading has no arithmetic error to speak of: only the inputs'
/// // rounding into the format limits the colour, so a narrower one will do.
/// let shaded = auto_format_shaded_with(&scene, Some(Format::F64), |_| ());
/// assert!(shaded.bits() <= auto_format(&scene).bits());
/// # Ok::<(), fixray::SceneError>(())
/// ```
pub fn auto_format_shaded_with<T: Real, const N: usize, const L: usize>(
    scene: &Scene<T, N, L>,
    shading: Option<Format>,
    mut seen: impl FnMut(&Analysis),
) -> Format {
    let mut per_pixel = None;
    for format in CANDIDATE_FORMATS {
        let analysis = Analysis::shaded(scene, format, shading.unwrap_or(format));
        seen(&analysis);
        if analysis.correct() {
            if analysis.path == RenderPath::Spans {
                return format;
            }
            per_pixel.get_or_insert(format);
        }
    }
    per_pixel.unwrap_or(Format::F64)
}

/// The narrowest format (in [`CANDIDATE_FORMATS`] order) that accepts
/// every input of `scene`, whatever its error.
pub fn smallest_accepting_format<T: Real, const N: usize, const L: usize>(
    scene: &Scene<T, N, L>,
) -> Format {
    CANDIDATE_FORMATS
        .iter()
        .copied()
        .find(|&f| scene.check_format(f).is_ok())
        .unwrap_or(Format::F64)
}

/// What this thread has computed, for the tests that count it: the
/// analyses ([`Analysis::on_path`]) and the integer scenes completed for a
/// renderer (`Spans::decide` with its masks).
#[cfg(test)]
pub(crate) mod count {
    use core::cell::Cell;

    std::thread_local! {
        pub(crate) static ANALYSES: Cell<usize> = const { Cell::new(0) };
        pub(crate) static BUILDS: Cell<usize> = const { Cell::new(0) };
    }

    /// (analyses, integer scenes) so far.
    pub(crate) fn so_far() -> (usize, usize) {
        (ANALYSES.with(Cell::get), BUILDS.with(Cell::get))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Camera, Field, Sphere};

    #[test]
    fn exact_geometry_shortcuts_give_the_formulas_value() {
        // `pair_angle` and `silhouette_angle` return 0 for a zero error
        // without evaluating their arcs: the arcs themselves are 0 there,
        // for every intersecting pair and every cone, down to the rounding.
        let steps: [f64; 9] = [1e-9, 0.01, 0.3, 0.5, 0.99, 1.0, 1.7, 3.0, 1e6];
        for &ra in &steps {
            for &rb in &steps {
                for k in 1..64 {
                    // Centre distances strictly between |ra − rb| and ra + rb.
                    let (lo, hi) = ((ra - rb).abs(), ra + rb);
                    let d = lo + (hi - lo) * f64::from(k) / 64.0;
                    if d <= lo || d >= hi {
                        continue;
                    }
                    assert_eq!(band_arc(ra, rb, d, 0.0), 0.0, "ra {ra} rb {rb} d {d}");
                }
            }
        }
        for &r in &steps {
            for &dist in &[1.000001f64, 1.5, 4.0, 1e3] {
                let dist = dist * r;
                let cone = libm::asin(r / dist);
                assert_eq!(libm::asin((r / dist).min(1.0)) - cone, 0.0);
                let exact = SphereError {
                    sil: 0.0,
                    depth: 0.0,
                };
                assert_eq!(silhouette_angle(dist, r, exact), 0.0);
            }
        }
        // The shortcut keeps the refusals before it: an eye on a surface.
        let on_surface = SphereError {
            sil: 0.0,
            depth: 0.0,
        };
        assert_eq!(silhouette_angle(2.0, 2.0, on_surface), f64::INFINITY);
    }

    /// On the span path a scene already in the format has no silhouette
    /// error, which `silhouette_bound` returns without its f64 terms; the
    /// whole computation gives the same 0 for the same values taken as
    /// f64, which then round into the format by nothing.
    #[test]
    fn span_path_in_its_own_format_has_no_silhouette_error() {
        fn check<S: Real>() {
            let converted = two_spheres().to_format::<S, 4>().unwrap();
            let as_f64 = converted.to_format::<f64, 4>().unwrap();
            let own = Analysis::new(&converted, S::FORMAT);
            let whole = Analysis::new(&as_f64, S::FORMAT);
            assert_eq!(own.path, RenderPath::Spans, "{}", S::FORMAT);
            assert_eq!(whole.path, RenderPath::Spans, "{}", S::FORMAT);
            assert_eq!(own.silhouette_bound, 0.0, "{}", S::FORMAT);
            assert_eq!(whole.silhouette_bound, 0.0, "{}", S::FORMAT);
            // The given f64 values do round: a positive bound.
            let given = Analysis::new(&two_spheres(), S::FORMAT);
            assert!(given.silhouette_bound > 0.0, "{}", S::FORMAT);
        }
        check::<fixed::types::I5F11>();
        check::<fixed::types::I16F16>();
        check::<fixed::types::I12F20>();
    }

    #[test]
    fn candidates_are_complete_and_ordered() {
        let fixed = |int, frac| Format::fixed(int, frac).unwrap();
        assert_eq!(CANDIDATE_FORMATS[0], fixed(0, 16));
        assert_eq!(CANDIDATE_FORMATS[16], fixed(16, 0));
        assert_eq!(CANDIDATE_FORMATS[17], fixed(0, 32));
        assert_eq!(CANDIDATE_FORMATS[50], Format::F32);
        assert_eq!(CANDIDATE_FORMATS[116], Format::F64);
    }

    #[test]
    fn refusal_names_the_value() {
        let mut scene =
            Scene::<f64, 1>::new(Camera::lecture(8, 8).unwrap(), [1.0; 3], [0.0; 3]).unwrap();
        scene
            .push(Sphere::new(Vec3::new(0.0, 0.0, 40000.0), 1.0, [0.5; 3]).unwrap())
            .unwrap();
        let i16f16 = Format::fixed(16, 16).unwrap();
        let a = Analysis::new(&scene, i16f16);
        assert_eq!(
            a.refusal,
            Some(SceneError::DoesNotFit {
                field: Field::SphereCenter(Some(0)),
                value: 40000.0,
                format: i16f16
            })
        );
        assert_eq!(
            smallest_accepting_format(&scene),
            Format::fixed(17, 15).unwrap()
        );
    }

    fn two_spheres() -> Scene<f64, 4> {
        let mut scene =
            Scene::<f64, 4>::new(Camera::lecture(16, 12).unwrap(), [1.0; 3], [0.0; 3]).unwrap();
        for (x, z, r) in [(-0.6, 2.0, 1.2), (0.9, 4.0, 2.5)] {
            scene
                .push(Sphere::new(Vec3::new(x, 0.0, z), r, [0.5; 3]).unwrap())
                .unwrap();
        }
        scene
    }

    /// `auto` analyses each candidate once, in order, and builds no integer
    /// scene: a candidate's check asks the span path's test only. (Before,
    /// each candidate on the span path built one.)
    #[test]
    fn auto_analyses_each_candidate_once_and_builds_nothing() {
        let scene = two_spheres();
        let before = count::so_far();
        let mut seen = std::vec::Vec::new();
        let choice = auto_format_with(&scene, |a| seen.push(a.format));
        let (analyses, builds) = count::so_far();
        assert_eq!(seen.last(), Some(&choice));
        assert_eq!(seen, CANDIDATE_FORMATS[..seen.len()]);
        assert_eq!(Analysis::new(&scene, choice).path, RenderPath::Spans);
        assert_eq!((analyses - before.0, builds - before.1), (seen.len(), 0));

        // The eye on a sphere's surface: no format can promise a bound, so
        // `auto` tries all 117 and falls back to f64, still building none.
        let mut on_eye = scene.clone();
        on_eye
            .push(Sphere::new(Vec3::new(0.0, 0.0, 1.0), 2.0, [0.5; 3]).unwrap())
            .unwrap();
        let before = count::so_far();
        assert_eq!(auto_format(&on_eye), Format::F64);
        let (analyses, builds) = count::so_far();
        assert_eq!((analyses - before.0, builds - before.1), (117, 0));
    }

    /// `Prepared` analyses once and builds the integer scene once, in the
    /// renderer, whose path the analysis takes: the analysis of the same
    /// candidate that `auto` made.
    #[cfg(feature = "per-pixel")]
    #[test]
    fn prepared_builds_the_integer_scene_once() {
        use fixed::types::I16F16;
        let scene = two_spheres();
        let before = count::so_far();
        let prepared = Prepared::<I16F16, 4>::new(&scene).unwrap();
        let after = count::so_far();
        assert_eq!((after.0 - before.0, after.1 - before.1), (1, 1));
        assert_eq!(prepared.renderer().path(), RenderPath::Spans);
        assert_eq!(*prepared.analysis(), Analysis::new(&scene, I16F16::FORMAT));
        // The count is the renderer's own build: a renderer builds one.
        let converted = scene.to_format::<I16F16, 4>().unwrap();
        let renderer = Renderer::new(&converted);
        assert_eq!(count::so_far().1 - after.1, 1);
        let pixels = |r: &Renderer<I16F16, 4>| {
            let area = embedded_graphics_core::primitives::Rectangle::new(
                embedded_graphics_core::geometry::Point::zero(),
                r.size(),
            );
            r.colors(&area).collect::<std::vec::Vec<_>>()
        };
        assert_eq!(pixels(prepared.renderer()), pixels(&renderer));
        // A refused format is the conversion's error, as the analysis says.
        let i2f14 = Format::fixed(2, 14).unwrap();
        assert_eq!(
            Prepared::<fixed::types::I2F14, 4>::new(&scene).err(),
            Analysis::new(&scene, i2f14).refusal
        );
    }
}
