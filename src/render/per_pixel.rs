//! The per-pixel path: a ray per pixel in the format's own arithmetic, for
//! every scene and format the exact span path refuses.
//!
//! # How the arithmetic stays in range
//!
//! Nothing is computed in absolute coordinates. Each sphere is moved to the
//! eye (`f = q − e`) and scaled by its own power of two `2^−k` so that
//! `|f| + r ≤ W`, the format's working magnitude (see [`crate::Real`]). The ray
//! directions are scaled by one more power of two so that the view-plane
//! corners lie within `W` of the eye, and then each direction is normalized
//! to length `W`. Every quantity of the hit test is then a length of at most
//! `W` or a product of two such, and `3·W²` fits the format: no step can
//! overflow, whatever the scene's absolute range.
//!
//! Because every sphere is scaled to the same magnitude, each keeps the
//! format's full relative resolution, however near or far it is: a small
//! sphere near the eye and a large one far away are resolved alike. Depths
//! of different spheres are compared with their exponents, exactly
//! ([`crate::Real::scaled_lt`]).
//!
//! # The hit test
//!
//! With unit direction `u` (stored as `W·u`), `b = f·u` is the distance
//! along the ray to the point nearest the centre, and `p = f − b·u` the
//! vector from there to the centre. The ray hits iff `Δ = r² − |p|² ≥ 0`,
//! at `τ = b ∓ √Δ`. This is the geometric discriminant of *Ray Tracing
//! Gems* ch. 7: `|p|²` is small near a silhouette, so it is not the
//! difference of two large numbers as `B² − AC` is. The sign of `Δ` is
//! decided exactly, in a double-width type
//! ([`crate::Real::checked_root_of_squares_diff`]): rounding `r²` to the
//! format would cost a small, far sphere (small `r` after scaling) its
//! precision. `f32` decides the clear cases in `f32` first, with a proven
//! margin, and takes a clear hit's root from that `Δ`.
//!
//! # Footprints
//!
//! The analysis bounds how far (in pixels) the format's hit test can put a
//! silhouette from the exact one. Each sphere's [`Footprint`] is its exact
//! silhouette's bounding box widened by that bound and one pixel, so a
//! pixel tests only the spheres whose footprint holds it, with the same
//! result as testing all of them; a pixel in none needs no ray. A row
//! lists the spheres whose footprints it crosses once, so a pixel looks
//! only at those.

use embedded_graphics_core::geometry::Size;
use embedded_graphics_core::primitives::Rectangle;
use heapless::Vec;

use embedded_graphics_core::pixelcolor::Rgb888;

use super::{Cursor, Palette, Shader, Tracer};
use crate::real::{MulRatio, RatioWalk, Real, RootDivisor};
use crate::scene::Scene;
use crate::vector::Vec3;

/// A sphere ready for the hit test, relative to the eye and rescaled.
#[derive(Debug, Clone, Copy, PartialEq)]
struct PreparedSphere<S> {
    /// `(q − e)·2^−exp`.
    offset: Vec3<S>,
    /// `r·2^−exp`.
    radius: S,
    /// The sphere's scale exponent `k`: `|q − e| + r ≤ W·2^k`.
    exp: i32,
    /// The pixels whose rays can hit it in the format's arithmetic; the
    /// hit test is skipped everywhere else.
    footprint: Footprint,
}

/// A rectangle of pixels, rows `top..bottom` and columns `left..right`,
/// outside which the format's hit test reports no hit on a sphere: the
/// exact silhouette's bounding box, widened by the analysis' silhouette
/// bound and one pixel. Skipping a sphere outside it changes no pixel, so
/// a pixel pays for the spheres whose box holds it, not for the scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Footprint {
    // u16: a grid is at most `MAX_RESOLUTION` = 2^14 cells a side, and the
    // renderer holds one footprint a sphere, twice in a lit scene.
    top: u16,
    bottom: u16,
    left: u16,
    right: u16,
}

impl Footprint {
    /// Every pixel of a grid of `size`: no culling.
    fn all(size: Size) -> Self {
        let cells = |n: u32| u16::try_from(n).unwrap_or(u16::MAX);
        Self {
            top: 0,
            bottom: cells(size.height),
            left: 0,
            right: cells(size.width),
        }
    }

    /// Whether the pixel (`row`, `col`) lies inside.
    #[inline]
    fn contains(&self, row: u32, col: u32) -> bool {
        self.holds_row(row) && self.holds_col(col)
    }

    /// Whether row `row` crosses it.
    #[inline]
    fn holds_row(&self, row: u32) -> bool {
        u32::from(self.top) <= row && row < u32::from(self.bottom)
    }

    /// Whether column `col` crosses it.
    #[inline]
    fn holds_col(&self, col: u32) -> bool {
        u32::from(self.left) <= col && col < u32::from(self.right)
    }

    /// The footprint of the sphere at `center` of radius `radius`, seen
    /// from `eye` through the view plane `[tl, tr, bl]` (all in f64, from
    /// the format's values) on a grid of `size`, widened by `margin`
    /// pixels each way: every pixel whose sample lies within `margin`
    /// pixels (Chebyshev, the analysis' unit) of the exact hit set.
    /// [`Footprint::all`] wherever that set is not a bounded ellipse (the
    /// eye inside or on the sphere, the sphere reaching the eye's plane)
    /// or its box is ill-conditioned.
    ///
    /// With `D(x, y) = O + x·A + y·B` the ray through plane coordinates
    /// `x, y ∈ [0, 1]`, `f̂` the unit vector to the centre and `s = r/|f|`,
    /// the ray meets the sphere's cone iff
    /// `Q(x, y) = s²·|D|² − |D − (D·f̂)f̂|² ≥ 0`. Both terms are of the size
    /// of `s²|D|²` near the silhouette, so `Q` is formed without the
    /// cancellation of `(D·f)² − |D|²(|f|² − r²)`, and every vector is first
    /// scaled to magnitude 1, so no square overflows f64 at any range.
    /// The box's sides are the roots of the discriminants of `Q` in `y`
    /// (for the columns) and in `x` (for the rows).
    // Out of line: its f64 temporaries stay off the stack of the setup
    // that calls it (a lit setup on a 16 KiB part has little to spare).
    #[inline(never)]
    fn of_sphere(
        size: Size,
        eye: Vec3<f64>,
        [tl, tr, bl]: [Vec3<f64>; 3],
        center: Vec3<f64>,
        radius: f64,
        margin: f64,
    ) -> Self {
        let all = Self::all(size);
        let to_center = center.minus(eye);
        let reach = to_center.max_abs();
        let (origin, across, down) = (tl.minus(eye), tr.minus(tl), bl.minus(tl));
        let view = origin.max_abs().max(across.max_abs()).max(down.max_abs());
        if !(reach > 0.0 && reach.is_finite() && view > 0.0 && view.is_finite()) {
            return all;
        }
        let distance = to_center.scale(1.0 / reach).length();
        let sine = (radius / reach) / distance;
        // The eye inside, on or within rounding of the sphere: no cone.
        if !(sine < 1.0 - 1e-9 && margin.is_finite()) {
            return all;
        }
        let axis = to_center.scale(1.0 / (reach * distance));
        let s2 = sine * sine;
        let [o, a, b] = [origin, across, down].map(|v| v.scale(1.0 / view));
        let perp = |v: Vec3<f64>| v.minus(axis.scale(v.dot(axis)));
        let [po, pa, pb] = [o, a, b].map(perp);
        // Q = qxx·x² + 2qxy·xy + qyy·y² + 2qx·x + 2qy·y + q0, each
        // coefficient with the size of its two terms (for the guards).
        let term = |u: Vec3<f64>, v: Vec3<f64>, pu: Vec3<f64>, pv: Vec3<f64>| {
            (
                s2 * u.dot(v) - pu.dot(pv),
                s2 * libm::fabs(u.dot(v)) + libm::fabs(pu.dot(pv)),
            )
        };
        let ((qxx, magnitude_xx), (qyy, magnitude_yy)) = (term(a, a, pa, pa), term(b, b, pb, pb));
        let (qxy, _) = term(a, b, pa, pb);
        let ((qx, _), (qy, _), (q0, _)) =
            (term(o, a, po, pa), term(o, b, po, pb), term(o, o, po, po));
        // A bounded ellipse iff the quadratic part is negative definite.
        // Near a parabola (a coefficient or the determinant small against
        // its terms) rounding could move the sides by much: every pixel.
        let det = qxx * qyy - qxy * qxy;
        let clear = |q: f64, magnitude: f64| q < -1e-6 * magnitude;
        if !(clear(qxx, magnitude_xx) && clear(qyy, magnitude_yy) && det > 1e-3 * qxx * qyy) {
            return all;
        }
        // The extent in one coordinate: where the discriminant of Q in the
        // other, −det·t² + 2·c1·t + c0, is ≥ 0, i.e. `mid ± half`.
        let extent = |p1: f64, p0: f64, pp: f64, pc: f64| {
            let c1 = qxy * p1 - pp * p0;
            let c0 = p1 * p1 - pp * pc;
            let half = libm::sqrt((c1 * c1 + det * c0).max(0.0)) / det;
            (c1 / det, half)
        };
        let (x_mid, x_half) = extent(qy, qx, qyy, q0);
        let (y_mid, y_half) = extent(qx, qy, qxx, q0);
        let span = |mid: f64, half: f64, cells: u32| -> Option<(u16, u16)> {
            // Slack for the rounding of this f64 computation, which the
            // guards above keep to relative errors far below 1e-6.
            let half = half * (1.0 + 1e-6) + 1e-6 * libm::fabs(mid);
            let cells_f = f64::from(cells);
            // Sample j is at (j + ½)/cells: the cells whose sample lies
            // within `margin` cells of [mid − half, mid + half].
            let first = libm::ceil((mid - half) * cells_f - 0.5 - margin);
            let last = libm::floor((mid + half) * cells_f - 0.5 + margin);
            if !(first.is_finite() && last.is_finite()) {
                return None;
            }
            // `max`/`min`, not `clamp`, which asserts its bounds' order.
            let first = first.max(0.0).min(cells_f);
            let end = (last + 1.0).max(first).min(cells_f);
            // Whole numbers in [0, cells], cells ≤ MAX_RESOLUTION < 2^16:
            // the casts are exact.
            Some((first as u16, end as u16))
        };
        match (
            span(x_mid, x_half, size.width),
            span(y_mid, y_half, size.height),
        ) {
            (Some((left, right)), Some((top, bottom))) => Self {
                top,
                bottom,
                left,
                right,
            },
            _ => all,
        }
    }
}

/// A hit, in the sphere's scale.
#[derive(Debug, Clone, Copy)]
struct HitParts<S> {
    /// The ray parameter `τ > 0`.
    tau: S,
    /// `p = f − b·u/W`: the centre seen from the ray's closest point.
    closest: Vec3<S>,
    /// `√Δ = √(r² − |p|²)`.
    root: S,
    /// Whether `τ = b − √Δ` (else `b + √Δ`, from inside the sphere).
    near: bool,
}

/// What a trace found out about the visible sphere at a pixel, for its
/// shading ([`super::Shader::shade_along`]): the ray (length `W`) and its
/// foot on the sphere, `b = f·u/W` and `p = f − b·u/W`
/// ([`PerPixel::foot`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Traced<S> {
    ray: Vec3<S>,
    along: S,
    closest: Vec3<S>,
}

impl<S: Real> Traced<S> {
    /// Itself, as a `Traced<T>` where `T` is `S` (the shading's format the
    /// tracer's); else `None`. A comparison of types, which each build
    /// decides at compile time: no value is converted, so none can round
    /// (and an f32 does not pass through the Cortex-M4F's soft f64).
    pub(super) fn in_format<T: Real>(self) -> Option<Traced<T>> {
        (&self as &dyn core::any::Any)
            .downcast_ref::<Traced<T>>()
            .copied()
    }
}

/// One row's start on the per-pixel path ([`PerPixel::row_candidates`]).
#[derive(Debug, Clone)]
struct RowCandidates<S, const N: usize> {
    row: u32,
    /// [`PerPixel::row_term`] of the row (zero when no sphere is a
    /// candidate, and then unused).
    term: Vec3<S>,
    /// The indices of the spheres whose footprints the row crosses.
    spheres: Vec<usize, N>,
}

/// The per-pixel path's prepared geometry.
#[derive(Debug, Clone)]
pub(super) struct PerPixel<S, const N: usize> {
    /// `(TL − e)·2^−view_exp`: the ray to the top-left corner.
    origin: Vec3<S>,
    /// `(TR − TL)·2^−view_exp`.
    across: Vec3<S>,
    /// `(BL − TL)·2^−view_exp`.
    down: Vec3<S>,
    /// The grid: the samples' denominators `2·cols` and `2·rows`.
    size: Size,
    spheres: Vec<PreparedSphere<S>, N>,
}

/// The shift `k` that brings a magnitude `m ≥ 0` to at most `2^work_exp`
/// (and above half of it): `m·2^−k ≤ W`.
pub(crate) fn fit_shift(magnitude: f64, work_exp: i32) -> i32 {
    if magnitude.is_nan() || magnitude <= 0.0 || magnitude.is_infinite() {
        return 0;
    }
    // m = mantissa·2^e with mantissa ∈ [0.5, 1), so m < 2^e.
    let (_, exp) = libm::frexp(magnitude);
    exp - work_exp
}

impl<S: Real, const N: usize> PerPixel<S, N> {
    /// Prepares `scene`'s spheres, each with every pixel as its footprint
    /// until [`PerPixel::cull`].
    pub(super) fn new<const L: usize>(scene: &Scene<S, N, L>) -> Self {
        let camera = scene.camera();
        let size = camera.size();
        let eye = camera.eye();
        let [tl, tr, br, bl] = camera.view_plane();
        // Every sample lies in the parallelogram, so the farthest corner
        // bounds |s − e| over the whole grid.
        let e = eye.to_f64();
        let reach = [tl, tr, br, bl]
            .iter()
            .fold(0.0f64, |m, c| m.max(c.to_f64().minus(e).length()));
        let view_exp = fit_shift(reach, S::WORK_EXP);

        let mut spheres = Vec::new();
        for sphere in scene.spheres() {
            let center = sphere.center();
            let extent = center.to_f64().minus(e).length() + sphere.radius().to_f64();
            let exp = fit_shift(extent, S::WORK_EXP);
            let prepared = PreparedSphere {
                offset: center.saturating_scaled_diff(eye, exp),
                radius: sphere.radius().saturating_scale_down(exp),
                exp,
                footprint: Footprint::all(size),
            };
            // Same capacity as the scene: this push cannot fail.
            let _ = spheres.push(prepared);
        }
        Self {
            origin: tl.saturating_scaled_diff(eye, view_exp),
            across: tr.saturating_scaled_diff(tl, view_exp),
            down: bl.saturating_scaled_diff(tl, view_exp),
            size,
            spheres,
        }
    }

    /// Gives each sphere of `scene` (the one this was prepared from) its
    /// [`Footprint`] for `bound`, the analysis' silhouette bound of the
    /// scene in its own format, in pixels. A pass of its own, after
    /// [`PerPixel::new`], so that its f64 work is never on the stack with
    /// the spheres being prepared.
    #[inline(never)]
    pub(super) fn cull<const L: usize>(&mut self, scene: &Scene<S, N, L>, bound: f64) {
        let camera = scene.camera();
        let eye = camera.eye().to_f64();
        let [tl, tr, _, bl] = camera.view_plane().map(Vec3::to_f64);
        for (prepared, sphere) in self.spheres.iter_mut().zip(scene.spheres()) {
            prepared.footprint = Footprint::of_sphere(
                camera.size(),
                eye,
                [tl, tr, bl],
                sphere.center().to_f64(),
                sphere.radius().to_f64(),
                // One pixel more than the bound: the box's own rounding.
                bound + 1.0,
            );
        }
    }

    /// The part of [`PerPixel::direction`] that depends on the row
    /// alone, `(BL − TL)·(2i + 1)/(2·rows)`, for a row's pixels to share.
    pub(super) fn row_term(&self, row: u32) -> Vec3<S> {
        // (2i + 1)/(2·rows) ≤ 1, so the term cannot exceed its edge vector.
        let den = 2 * self.size.height;
        self.down.map(|c| c.saturating_mul_ratio(2 * row + 1, den))
    }

    /// The part of the ray direction that depends on the column alone,
    /// `(TR − TL)·(2j + 1)/(2·cols)`.
    fn column_term(&self, col: u32) -> Vec3<S> {
        // (2j + 1)/(2·cols) ≤ 1, so the term cannot exceed its edge vector.
        let den = 2 * self.size.width;
        self.across
            .map(|c| c.saturating_mul_ratio(2 * col + 1, den))
    }

    /// [`PerPixel::column_term`]'s ratios with their wide division done,
    /// for a draw to share: [`MulRatio::saturating_at`] gives the same
    /// terms bit for bit. Held by the draw (and by a lit row's
    /// [`super::shade::RowRays`]), not here, so that the setup's copies of
    /// this geometry stay small (a lit setup on a 16 KiB core).
    pub(super) fn column_ratios(&self) -> Vec3<MulRatio<S>> {
        let den = 2 * self.size.width;
        self.across.map(|c| MulRatio::new(c, den))
    }

    /// [`PerPixel::column_term`] from a draw's
    /// [`PerPixel::column_ratios`]: the same terms.
    #[inline]
    pub(super) fn column_term_prepared(&self, columns: &Vec3<MulRatio<S>>, col: u32) -> Vec3<S> {
        // Floating point divides at each use either way: its own term, at
        // compile time, without the ratios' dispatch.
        if S::FORMAT.is_fixed() {
            columns.map(|ratio| ratio.saturating_at(2 * col + 1))
        } else {
            self.column_term(col)
        }
    }

    /// The ray direction of a sample from its row's and its column's
    /// terms, normalized to length `W`; `None` if it rounds to zero. The
    /// tracer and the shading form it from the same terms (both walked
    /// along a row by [`ColumnTerms`], bit for bit the single pixel's), so
    /// they see the same ray.
    pub(super) fn direction(&self, row_term: Vec3<S>, column_term: Vec3<S>) -> Option<Vec3<S>> {
        // Neither term can exceed its edge vector, and their sum with the
        // origin is a sample inside the corners' reach.
        let d = self
            .origin
            .saturating_add(column_term)
            .saturating_add(row_term);
        // |d| ≤ W (every sample is inside the corners' reach), so d·d ≤ W².
        // Three quotients by its root, |d| floored: one divisor, prepared
        // with the root.
        let length = RootDivisor::new(d.saturating_dot(d));
        if length.is_zero() {
            return None;
        }
        // |c| ≤ |d|, so c·W/|d| ≤ W (up to the root's rounding).
        Some(d.map(|c| length.checked_quotient(c).unwrap_or(S::ZERO)))
    }

    /// Sphere `index`'s scale exponent.
    pub(super) fn sphere_exp(&self, index: usize) -> Option<i32> {
        self.spheres.get(index).map(|s| s.exp)
    }

    /// Sphere `index`'s radius, in its scale (the length of
    /// [`PerPixel::surface`]'s `m`).
    pub(super) fn sphere_radius(&self, index: usize) -> Option<S> {
        self.spheres.get(index).map(|s| s.radius)
    }

    /// Where direction `u` (length `W`) hits sphere `index`: the hit point
    /// relative to the centre, `m = −p ∓ √Δ·u/W` (of length `r`), in the
    /// sphere's scale ([`PerPixel::sphere_radius`]). `m` is formed from the small
    /// terms `p` and `√Δ`, not as `τ·u − f`, which would lose `|f|/r` of the
    /// precision on a far sphere.
    pub(super) fn surface(&self, index: usize, u: Vec3<S>) -> Option<Vec3<S>> {
        let sphere = self.spheres.get(index)?;
        let (along, closest) = Self::foot(sphere, u);
        self.surface_of(
            index,
            &Traced {
                ray: u,
                along,
                closest,
            },
        )
    }

    /// [`PerPixel::surface`] of the ray and foot a trace found on sphere
    /// `index` (this geometry's, or one bit for bit the same): the foot is
    /// not formed again.
    pub(super) fn surface_of(&self, index: usize, traced: &Traced<S>) -> Option<Vec3<S>> {
        let sphere = self.spheres.get(index)?;
        let u = traced.ray;
        let hit = Self::hit_parts_at(sphere, traced.along, traced.closest)?;
        // √Δ ≤ r ≤ W and |u_i| ≤ W: each product over W is at most r.
        let along = u.map(|ui| {
            ui.saturating_mul_nearest(hit.root)
                .saturating_scale_down(S::WORK_EXP)
        });
        let m = hit.closest.map_with(along, |pi, ai| {
            let minus_p = S::ZERO.saturating_sub(pi);
            if hit.near {
                minus_p.saturating_sub(ai)
            } else {
                minus_p.saturating_add(ai)
            }
        });
        Some(m)
    }

    /// The hit test's parts: `τ`, `p` and `√Δ`, and whether `τ` is the near
    /// root (the eye outside the sphere) or the far one. (The tests'; the
    /// draws take the foot once, [`PerPixel::hit_parts_at`].)
    #[cfg(test)]
    fn hit_parts(sphere: &PreparedSphere<S>, u: Vec3<S>) -> Option<HitParts<S>> {
        let (b, p) = Self::foot(sphere, u);
        Self::hit_parts_at(sphere, b, p)
    }

    /// `b = f·u/W`, how far along `u` the centre's foot lies, and
    /// `p = f − b·u/W`, the centre seen from it.
    #[inline]
    fn foot(sphere: &PreparedSphere<S>, u: Vec3<S>) -> (S, Vec3<S>) {
        let f = sphere.offset;
        // |f|, |u| ≤ W: the dot product is at most W², /W gives |b| ≤ |f|.
        let b = f.saturating_dot(u).saturating_scale_down(S::WORK_EXP);
        // b·u_i ≤ W², /W ≤ W; p is the centre seen from the closest point.
        let p = f.map_with(u, |fi, ui| {
            fi.saturating_sub(
                ui.saturating_mul_nearest(b)
                    .saturating_scale_down(S::WORK_EXP),
            )
        });
        (b, p)
    }

    /// [`PerPixel::hit_parts`] from the ray's [`PerPixel::foot`] on the sphere.
    #[inline]
    fn hit_parts_at(sphere: &PreparedSphere<S>, b: S, p: Vec3<S>) -> Option<HitParts<S>> {
        // √Δ = √(r² − p·p), with Δ exact: a miss iff Δ < 0. √Δ ≤ r and
        // b ≤ |f|, so b + √Δ ≤ |f| + r ≤ W.
        let root = sphere.radius.checked_root_of_squares_diff(p.to_array())?;
        let near = b.saturating_sub(root);
        let parts = |tau, near| HitParts {
            tau,
            closest: p,
            root,
            near,
        };
        if near > S::ZERO {
            return Some(parts(near, true));
        }
        let far = b.saturating_add(root);
        if far > S::ZERO {
            Some(parts(far, false))
        } else {
            None
        }
    }

    /// The sphere visible at (`row`, `col`).
    fn trace(&self, row: u32, col: u32) -> Option<usize> {
        // One pixel: its row's term (three divisions) only where some
        // footprint holds it, as a draw would.
        if !self.spheres.iter().any(|s| s.footprint.contains(row, col)) {
            return None;
        }
        self.trace_in_row(&self.row_candidates(row), col, || self.column_term(col))
            .map(|(index, _)| index)
    }

    /// The spheres whose footprints row `row` crosses, in order, and the
    /// row's part of the ray direction: what each pixel of the row starts
    /// from, so that a pixel pays for the spheres of its row only.
    fn row_candidates(&self, row: u32) -> RowCandidates<S, N> {
        let mut spheres = Vec::new();
        for (index, sphere) in self.spheres.iter().enumerate() {
            if sphere.footprint.holds_row(row) {
                // As many entries as spheres: this push cannot fail.
                let _ = spheres.push(index);
            }
        }
        // No pixel of a row without candidates asks for a ray.
        let term = if spheres.is_empty() {
            Vec3::new(S::ZERO, S::ZERO, S::ZERO)
        } else {
            self.row_term(row)
        };
        RowCandidates { row, term, spheres }
    }

    /// The sphere visible at column `col` of the row `row` lists, whose
    /// [`PerPixel::column_term`] `column_term` gives. A pixel in no
    /// sphere's footprint shows the background without a ray: there no
    /// hit test can report a hit. The spheres are tested in order, so a
    /// tie still goes to the first. With the sphere, the ray that hit it
    /// ([`PerPixel::direction`]) and its foot there, for the shading.
    fn trace_in_row(
        &self,
        row: &RowCandidates<S, N>,
        col: u32,
        column_term: impl FnOnce() -> Vec3<S>,
    ) -> Option<(usize, Traced<S>)> {
        let mut candidates = row
            .spheres
            .iter()
            .filter_map(|&index| Some((index, self.spheres.get(index)?)))
            .filter(|(_, sphere)| sphere.footprint.holds_col(col))
            .peekable();
        candidates.peek()?;
        let u = self.direction(row.term, column_term())?;
        // In fixed point the first sphere hit is found by `hits_ahead`,
        // without a root: its τ (a root) is taken only if a second one is
        // hit. Then, as before, the nearest τ, the earlier sphere on a tie:
        // the same answer. A float's `hits_ahead` takes the root itself, so
        // there every hit's τ is taken at once (lazily, a two-hit pixel took
        // its first root twice: 9 % more instructions for f32 on a
        // Cortex-M0, 14 % on a Cortex-M4F).
        let lazy = S::FORMAT.is_fixed();
        let mut first = None;
        // The nearest hit: the sphere, its τ and scale, and the ray's foot.
        let mut nearest: Option<(usize, S, i32, S, Vec3<S>)> = None;
        for (index, sphere) in candidates {
            let (b, p) = Self::foot(sphere, u);
            if lazy && nearest.is_none() && first.is_none() {
                if sphere.radius.hits_ahead(p.to_array(), b) {
                    first = Some((index, sphere, b, p));
                }
                continue;
            }
            let Some(tau) = Self::hit_parts_at(sphere, b, p).map(|hit| hit.tau) else {
                continue;
            };
            if let Some((index, sphere, b, p)) = first.take() {
                // `hits_ahead` said so: its parts exist.
                let tau = Self::hit_parts_at(sphere, b, p).map_or(S::ZERO, |hit| hit.tau);
                nearest = Some((index, tau, sphere.exp, b, p));
            }
            let closer = match nearest {
                None => true,
                Some((_, best, best_exp, ..)) => tau.scaled_lt(sphere.exp, best, best_exp),
            };
            if closer {
                nearest = Some((index, tau, sphere.exp, b, p));
            }
        }
        let (index, along, closest) = match (nearest, first) {
            (Some((index, _, _, b, p)), _) | (None, Some((index, _, b, p))) => (index, b, p),
            (None, None) => return None,
        };
        Some((
            index,
            Traced {
                ray: u,
                along,
                closest,
            },
        ))
    }
}

/// A draw's column terms ([`PerPixel::column_term_prepared`]) from its
/// [`PerPixel::column_ratios`], the same terms bit for bit: in a
/// fixed-point format walked by additions ([`RatioWalk`]) from column to
/// column, where each was three wide divisions' worth (a 32-bit division
/// each, and on a host a 64-bit format's `RawRatio::nearest` was a tenth
/// of its frame). The walk serves a column that follows the latest one
/// asked for; any other restarts it. The column terms do not depend on
/// the row, so a walk may carry across rows. The per-pixel draw holds one,
/// and so does a lit row's shading state ([`super::shade::RowRays`]).
#[derive(Debug, Clone, Copy)]
pub(super) struct ColumnTerms<S> {
    ratios: Vec3<MulRatio<S>>,
    walk: Option<ColumnWalk>,
}

/// [`ColumnTerms`]' walk, at column `next`.
#[derive(Debug, Clone, Copy)]
struct ColumnWalk {
    next: u32,
    terms: [RatioWalk; 3],
}

impl<S: Real> ColumnTerms<S> {
    /// The column terms of `eye`'s rays, no walk started yet.
    pub(super) fn new<const N: usize>(eye: &PerPixel<S, N>) -> Self {
        Self {
            ratios: eye.column_ratios(),
            walk: None,
        }
    }

    /// The column term of column `col` of `eye`'s rays (the `eye` these
    /// terms were made from): by the walk where `col` follows the latest
    /// column asked for, else by [`PerPixel::column_term_prepared`], and
    /// the walk starts there.
    #[inline]
    pub(super) fn at<const N: usize>(&mut self, eye: &PerPixel<S, N>, col: u32) -> Vec3<S> {
        // Floating point divides at each use either way (its ratios have
        // no walk): no walk to start at each pixel.
        if !S::FORMAT.is_fixed() {
            return eye.column_term_prepared(&self.ratios, col);
        }
        if self.walk.is_none_or(|walk| walk.next != col) {
            self.start_walk(2 * col + 1);
        }
        if let Some(walk) = &mut self.walk {
            walk.next = col.wrapping_add(1);
            let term = walk.terms.each_mut().map(|step| {
                let value = step.value();
                step.advance();
                S::checked_from_raw_bits(value)
            });
            if let [Some(x), Some(y), Some(z)] = term {
                return Vec3::new(x, y, z);
            }
        }
        // No walk, or a value beyond the format: the method's own (which
        // saturates).
        eye.column_term_prepared(&self.ratios, col)
    }

    /// The walk of the column terms from `num = 2·col + 1`, or none (a
    /// floating-point format's ratios, or a `num` a walk does not cover).
    /// Out of line: once a run.
    #[inline(never)]
    fn start_walk(&mut self, num: u32) {
        let [x, y, z] = self.ratios.to_array().map(|ratio| ratio.walk_from(num));
        self.walk = match (x, y, z) {
            (Some(x), Some(y), Some(z)) => Some(ColumnWalk {
                next: num / 2,
                terms: [x, y, z],
            }),
            _ => None,
        };
    }
}

/// The colours of an area on the per-pixel path, in the target's colour
/// type: one pixel's state.
pub(super) struct PerPixelPixels<'a, S, C, Sh: Shader, const N: usize> {
    per_pixel: &'a PerPixel<S, N>,
    palette: Palette<C, N>,
    shader: &'a Sh,
    cursor: Cursor,
    /// The column terms, for every row of the draw.
    columns: ColumnTerms<S>,
    /// The current row's candidate spheres and part of the ray direction.
    candidates: Option<RowCandidates<S, N>>,
    /// The shared shading state of the latest row with a lit pixel.
    row: Sh::Row,
}

impl<S: Real, C: Copy + From<Rgb888>, Sh: Shader, const N: usize> Iterator
    for PerPixelPixels<'_, S, C, Sh, N>
{
    type Item = C;

    fn next(&mut self) -> Option<C> {
        let (row, col, _) = self.cursor.next()?;
        let per_pixel = self.per_pixel;
        let candidates = match &mut self.candidates {
            Some(candidates) if candidates.row == row => candidates,
            cached => cached.insert(per_pixel.row_candidates(row)),
        };
        let columns = &mut self.columns;
        let visible = per_pixel.trace_in_row(candidates, col, || columns.at(per_pixel, col));
        let lit = visible.filter(|&(index, _)| self.shader.lights_sphere(index));
        let Some((index, traced)) = lit else {
            return Some(self.palette.color(visible.map(|(index, _)| index)));
        };
        // Borrowed, not copied: the row's state is a few dozen bytes (a
        // memcpy call a lit pixel on a Cortex-M).
        self.shader.row(row, &mut self.row);
        // The tracer's ray and foot: a shading in this format forms
        // neither again.
        Some(
            self.shader
                .lit_color_along(&self.palette, &mut self.row, col, index, traced),
        )
    }
}

impl<S: Real, const N: usize> Tracer<N> for PerPixel<S, N> {
    type Pixels<'a, C: Copy + From<Rgb888> + 'a, Sh: Shader + 'a>
        = PerPixelPixels<'a, S, C, Sh, N>
    where
        Self: 'a;

    fn pixels<'a, C: Copy + From<Rgb888> + 'a, Sh: Shader + 'a>(
        &'a self,
        palette: Palette<C, N>,
        shader: &'a Sh,
        area: &Rectangle,
    ) -> Self::Pixels<'a, C, Sh> {
        PerPixelPixels {
            per_pixel: self,
            palette,
            shader,
            cursor: Cursor::new(area),
            columns: ColumnTerms::new(self),
            candidates: None,
            row: Sh::Row::default(),
        }
    }

    fn trace(&self, row: u32, col: u32) -> Option<usize> {
        PerPixel::trace(self, row, col)
    }
}

#[cfg(all(test, feature = "per-pixel"))]
mod tests {
    use super::*;
    use crate::render::{Path, Renderer};
    use crate::{Camera, Sphere};
    use fixed::types::{I16F16, I32F32};

    type Ball = ([f64; 3], f64);

    /// A scene of `balls` seen by a camera whose eye, view plane and
    /// scale are given: `scale` multiplies every coordinate.
    fn scene(balls: &[Ball], eye: [f64; 3], skew: f64, scale: f64, size: u32) -> Scene<f64, 8> {
        let v = |x: f64, y: f64, z: f64| Vec3::new(x * scale, y * scale, z * scale);
        let corners = [
            v(-1.0 + skew, 1.0, 0.0),
            v(1.0 + skew, 1.0, 0.0),
            v(1.0 - skew, -1.0, 0.0),
            v(-1.0 - skew, -1.0, 0.0),
        ];
        let camera = Camera::new(v(eye[0], eye[1], eye[2]), corners, size, size).unwrap();
        let mut scene = Scene::new(camera, [1.0; 3], [0.0; 3]).unwrap();
        for &(c, r) in balls {
            let _ = scene.push(Sphere::new(v(c[0], c[1], c[2]), r * scale, [0.5; 3]).unwrap());
        }
        scene
    }

    /// The per-pixel renderer's geometry, with its footprints (`None` if
    /// the scene takes the span path in `S`).
    fn culled<S: Real>(scene: &Scene<S, 8>) -> Option<PerPixel<S, 8>> {
        match Renderer::new(scene).path {
            Path::PerPixel(per_pixel, ..) => Some(per_pixel),
            Path::Spans(_) => None,
        }
    }

    /// Every hit the format's test reports, on every sphere (hidden ones
    /// too), lies inside that sphere's footprint, so the culled trace is
    /// the full one at every pixel. Returns the pixels that paid a hit
    /// test with and without footprints.
    fn footprints_hold<S: Real>(scene: &Scene<f64, 8>) -> (usize, usize) {
        let Ok(scene) = scene.to_format::<S, 8>() else {
            return (0, 0);
        };
        let Some(culled) = culled(&scene) else {
            return (0, 0);
        };
        let full = PerPixel::new(&scene);
        let size = scene.camera().size();
        let columns = full.column_ratios();
        let mut tests = (0, 0);
        for row in 0..size.height {
            let term = full.row_term(row);
            // A fixed-point format's ratios walk from column 0.
            let mut walk = columns.map(|ratio| ratio.walk_from(1));
            for col in 0..size.width {
                assert_eq!(
                    culled.trace(row, col),
                    full.trace(row, col),
                    "{} at ({row}, {col})",
                    S::FORMAT
                );
                // The draw's column terms are the single pixel's.
                assert_eq!(
                    full.column_term_prepared(&columns, col),
                    full.column_term(col),
                    "{} at column {col}",
                    S::FORMAT
                );
                // And so are the terms walked along the row from its start.
                assert_eq!(
                    walk.map(|t| t.and_then(|t| S::checked_from_raw_bits(t.value()))),
                    full.column_term(col)
                        .map(|t| S::FORMAT.is_fixed().then_some(t)),
                    "{} walked to column {col}",
                    S::FORMAT
                );
                for t in [&mut walk.x, &mut walk.y, &mut walk.z]
                    .into_iter()
                    .flatten()
                {
                    t.advance();
                }
                let Some(u) = full.direction(term, full.column_term(col)) else {
                    continue;
                };
                for (sphere, kept) in full.spheres.iter().zip(&culled.spheres) {
                    tests.1 += 1;
                    if kept.footprint.contains(row, col) {
                        tests.0 += 1;
                    } else {
                        assert!(
                            PerPixel::<S, 8>::hit_parts(sphere, u).is_none(),
                            "{}: a hit at ({row}, {col}) outside {:?}",
                            S::FORMAT,
                            kept.footprint
                        );
                    }
                }
            }
        }
        // And a draw (the split ratios) colours every pixel as the
        // single-pixel calls (the plain ratios) do.
        let renderer = Renderer::new(&scene);
        let all = Rectangle::new(embedded_graphics_core::geometry::Point::zero(), size);
        let one_by_one = (0..size.height)
            .flat_map(|row| (0..size.width).map(move |col| (row, col)))
            .map(|(row, col)| renderer.color(row, col));
        assert!(
            renderer.colors(&all).eq(one_by_one),
            "{}: draw ≠ pixels",
            S::FORMAT
        );
        tests
    }

    #[test]
    fn a_trace_crosses_only_into_its_own_format() {
        // 2^31 − 2^−32: 64 significant bits, which no f64 holds.
        let traced = Traced {
            ray: Vec3::new(I32F32::MAX, I32F32::MIN, I32F32::DELTA),
            along: I32F32::from_bits(1),
            closest: Vec3::new(I32F32::MIN, I32F32::ZERO, I32F32::MAX),
        };
        assert_eq!(traced.in_format::<I32F32>(), Some(traced));
        assert_eq!(traced.in_format::<fixed::types::I40F24>(), None);
        assert_eq!(traced.in_format::<f64>(), None);
        let traced = Traced {
            ray: Vec3::new(1.0 + f32::EPSILON, -0.0, f32::MAX),
            along: f32::MIN_POSITIVE,
            closest: Vec3::new(0.5, 0.25, 0.125),
        };
        assert_eq!(traced.in_format::<f32>(), Some(traced));
        assert_eq!(traced.in_format::<f64>(), None);
        assert_eq!(traced.in_format::<I16F16>(), None);
    }

    fn every_format(scene: &Scene<f64, 8>) -> (usize, usize) {
        let sums = [
            footprints_hold::<f64>(scene),
            footprints_hold::<f32>(scene),
            footprints_hold::<I32F32>(scene),
            footprints_hold::<I16F16>(scene),
        ];
        sums.iter().fold((0, 0), |a, b| (a.0 + b.0, a.1 + b.1))
    }

    /// A draw's [`ColumnTerms`], asked for columns in the orders a draw
    /// asks (runs, gaps, a new row from its left, backwards), give the
    /// single pixel's terms; a scene the format cannot hold gives none.
    fn column_terms_hold<S: Real>(scene: &Scene<f64, 8>) -> usize {
        let Ok(scene) = scene.to_format::<S, 8>() else {
            return 0;
        };
        let eye = PerPixel::new(&scene);
        let width = scene.camera().size().width;
        let last = width - 1;
        // A run, a gap, the row's end and the next row's start, backwards.
        let runs: [&[u32]; 4] = [
            &[0, 1, 2, 3],
            &[7, 8, 9],
            &[last - 1, last, 0, 1],
            &[5, 4, 3],
        ];
        let mut terms = ColumnTerms::new(&eye);
        for &col in runs.iter().copied().flatten() {
            assert_eq!(
                terms.at(&eye, col),
                eye.column_term(col),
                "{} at column {col}",
                S::FORMAT
            );
        }
        runs.iter().map(|run| run.len()).sum()
    }

    #[test]
    fn column_terms_walk_to_the_single_pixels_terms() {
        let balls = [([0.0, 0.0, 3.0], 0.8)];
        // An odd width, a skewed plane, and one the narrow formats cannot
        // hold (then only the others count).
        for (skew, scale) in [(0.0, 1.0), (0.37, 1.0), (0.1, 40.0)] {
            let scene = scene(&balls, [0.0, 0.0, -1.0], skew, scale, 37);
            let checked = column_terms_hold::<f64>(&scene)
                + column_terms_hold::<f32>(&scene)
                + column_terms_hold::<I32F32>(&scene)
                + column_terms_hold::<I16F16>(&scene)
                + column_terms_hold::<fixed::types::I8F8>(&scene)
                + column_terms_hold::<fixed::types::I2F30>(&scene);
            assert!(checked >= 4 * 14, "{checked} terms checked");
        }
    }

    #[test]
    fn footprints_cull_and_change_no_pixel() {
        // Six spheres of the bench's kind: most rays test one or none.
        let balls = [
            ([0.0, 0.0, 3.0], 0.8),
            ([-1.5, 1.0, 5.0], 0.6),
            ([1.6, -1.2, 4.0], 0.7),
            ([0.4, 1.8, 6.0], 0.5),
            ([-1.0, -1.5, 2.5], 0.4),
            ([2.0, 1.5, 7.0], 1.0),
        ];
        let (tested, all) = every_format(&scene(&balls, [0.0, 0.0, -1.0], 0.0, 1.0, 32));
        assert!(all > 0 && tested * 3 < all, "{tested} of {all} tests kept");
    }

    #[test]
    fn footprints_at_the_edges_of_the_cone() {
        let eye = [0.0, 0.0, -1.0];
        let cases: [&[Ball]; 7] = [
            // The sphere reaching the eye's plane: a parabola or hyperbola
            // on the view plane, every pixel.
            &[([0.0, 0.0, -1.0], 1.5)],
            &[([3.0, 0.0, -1.0], 2.9)],
            // The eye on, and just off, the surface.
            &[([0.0, 0.0, 1.0], 2.0)],
            &[([0.0, 0.0, 1.0], 1.999_999)],
            // Behind the eye: the cone's other nappe crosses the plane.
            &[([0.2, 0.1, -6.0], 1.0)],
            // Off the frame, and a sub-pixel sphere far away.
            &[([9.0, 9.0, 3.0], 1.0), ([0.013, -0.021, 900.0], 0.05)],
            // Tangent to the centre column, grazing the frame's edge.
            &[([0.5, 0.0, 3.0], 0.5), ([4.0, 0.0, 3.0], 2.0)],
        ];
        for balls in cases {
            every_format(&scene(balls, eye, 0.0, 1.0, 24));
            every_format(&scene(balls, eye, 0.4, 1.0, 24));
        }
    }

    #[test]
    fn footprints_at_the_extremes_of_f64() {
        // Squares of these coordinates overflow or underflow f64 (and the
        // analysis gives no bound there, so no renderer culls): the box
        // scales every vector to magnitude 1 first, so it is the same box
        // at every scale.
        let size = Size::new(64, 48);
        let at = |scale: f64| {
            let v = |x: f64, y: f64, z: f64| Vec3::new(x * scale, y * scale, z * scale);
            let view = [v(-1.2, 1.0, 0.0), v(0.8, 1.0, 0.0), v(-0.8, -1.0, 0.0)];
            let eye = v(0.1, 0.0, -1.0);
            Footprint::of_sphere(size, eye, view, v(0.3, -0.2, 4.0), scale, 1.0)
        };
        let unit = at(1.0);
        assert!(
            unit.right - unit.left < 32 && unit.bottom - unit.top < 24 && unit.left > 0,
            "{unit:?}"
        );
        for scale in [
            1e-300,
            0.5f64.powi(1000),
            1e-150,
            1e150,
            2.0f64.powi(1000),
            1e300,
        ] {
            assert_eq!(at(scale), unit, "at scale {scale}");
        }
        // Infinite or NaN inputs keep every pixel.
        assert_eq!(at(f64::INFINITY), Footprint::all(size));
        assert_eq!(at(f64::NAN), Footprint::all(size));
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(48))]

        /// Random spheres, anywhere around a moved and skewed camera.
        #[test]
        fn footprints_never_drop_a_hit(
            balls in proptest::collection::vec(
                ((-4.0..4.0f64, -4.0..4.0f64, -6.0..12.0f64), 0.01..3.0f64),
                1..=6,
            ),
            eye in (-0.5..0.5f64, -0.5..0.5f64, -3.0..-0.2f64),
            skew in -0.6..0.6f64,
        ) {
            let balls: std::vec::Vec<Ball> =
                balls.iter().map(|&((x, y, z), r)| ([x, y, z], r)).collect();
            every_format(&scene(&balls, [eye.0, eye.1, eye.2], skew, 1.0, 20));
        }
    }
}
