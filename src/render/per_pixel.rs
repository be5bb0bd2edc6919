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
//! difference of two large numbers as `B² − AC` is. `Δ` itself is formed
//! exactly in a double-width type ([`crate::Real::checked_root_of_squares_diff`]):
//! rounding `r²` to the format would cost a small, far sphere (small `r`
//! after scaling) its precision.

use embedded_graphics_core::geometry::Size;
use embedded_graphics_core::primitives::Rectangle;
use heapless::Vec;

use embedded_graphics_core::pixelcolor::Rgb888;

use super::{Cursor, Palette, Shader, Tracer};
use crate::real::Real;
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

/// The per-pixel path's prepared geometry.
#[derive(Debug, Clone)]
pub(super) struct PerPixel<S, const N: usize> {
    /// `(TL − e)·2^−view_exp`: the ray to the top-left corner.
    origin: Vec3<S>,
    /// `(TR − TL)·2^−view_exp`.
    across: Vec3<S>,
    /// `(BL − TL)·2^−view_exp`.
    down: Vec3<S>,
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
    pub(super) fn new<const L: usize>(scene: &Scene<S, N, L>) -> Self {
        let camera = scene.camera();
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
            };
            // Same capacity as the scene: this push cannot fail.
            let _ = spheres.push(prepared);
        }
        Self {
            origin: tl.saturating_scaled_diff(eye, view_exp),
            across: tr.saturating_scaled_diff(tl, view_exp),
            down: bl.saturating_scaled_diff(tl, view_exp),
            spheres,
        }
    }

    /// The ray direction through the centre of cell (`row`, `col`),
    /// normalized to length `W`; `None` if it rounds to zero.
    pub(super) fn direction(&self, size: Size, row: u32, col: u32) -> Option<Vec3<S>> {
        self.direction_in_row(size, self.row_term(size, row), col)
    }

    /// The part of [`PerPixel::direction`] that depends on the row alone,
    /// `(BL − TL)·(2i + 1)/(2·rows)`, for a row's pixels to share.
    pub(super) fn row_term(&self, size: Size, row: u32) -> Vec3<S> {
        // (2i + 1)/(2·rows) ≤ 1, so the term cannot exceed its edge vector.
        self.down
            .map(|c| c.saturating_mul_ratio(2 * row + 1, 2 * size.height))
    }

    /// [`PerPixel::direction`] of column `col` in the row of `row_term`:
    /// the same operations in the same order, so the same value.
    pub(super) fn direction_in_row(
        &self,
        size: Size,
        row_term: Vec3<S>,
        col: u32,
    ) -> Option<Vec3<S>> {
        // (2j + 1)/(2·cols) ≤ 1, so neither term can exceed its edge vector.
        let d = self
            .origin
            .saturating_add(
                self.across
                    .map(|c| c.saturating_mul_ratio(2 * col + 1, 2 * size.width)),
            )
            .saturating_add(row_term);
        // |d| ≤ W (every sample is inside the corners' reach), so d·d ≤ W².
        let length = d.saturating_dot(d).clamped_sqrt();
        if length == S::ZERO {
            return None;
        }
        let w = S::saturating_pow2(S::WORK_EXP);
        // |c| ≤ |d|, so c·W/|d| ≤ W (up to the root's rounding).
        Some(d.map(|c| c.checked_mul_div(w, length).unwrap_or(S::ZERO)))
    }

    /// The ray parameter `τ > 0` at which direction `u` (length `W`) first
    /// hits `sphere`, in the sphere's scale.
    #[inline]
    fn hit(sphere: &PreparedSphere<S>, u: Vec3<S>) -> Option<S> {
        Self::hit_parts(sphere, u).map(|hit| hit.tau)
    }

    /// Sphere `index`'s scale exponent.
    pub(super) fn sphere_exp(&self, index: usize) -> Option<i32> {
        self.spheres.get(index).map(|s| s.exp)
    }

    /// Where direction `u` (length `W`) hits sphere `index`: the hit point
    /// relative to the centre, `m = −p ∓ √Δ·u/W` (of length `r`), and the
    /// radius, both in the sphere's scale. `m` is formed from the small
    /// terms `p` and `√Δ`, not as `τ·u − f`, which would lose `|f|/r` of the
    /// precision on a far sphere.
    pub(super) fn surface(&self, index: usize, u: Vec3<S>) -> Option<(Vec3<S>, S)> {
        let sphere = self.spheres.get(index)?;
        let hit = Self::hit_parts(sphere, u)?;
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
        Some((m, sphere.radius))
    }

    /// The hit test's parts: `τ`, `p` and `√Δ`, and whether `τ` is the near
    /// root (the eye outside the sphere) or the far one.
    #[inline]
    fn hit_parts(sphere: &PreparedSphere<S>, u: Vec3<S>) -> Option<HitParts<S>> {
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

    /// The sphere visible at (`row`, `col`) of a grid of `size`.
    fn trace(&self, size: Size, row: u32, col: u32) -> Option<usize> {
        let u = self.direction(size, row, col)?;
        let mut nearest: Option<(usize, S, i32)> = None;
        for (index, sphere) in self.spheres.iter().enumerate() {
            if let Some(tau) = Self::hit(sphere, u) {
                let closer = match nearest {
                    None => true,
                    Some((_, best, best_exp)) => tau.scaled_lt(sphere.exp, best, best_exp),
                };
                if closer {
                    nearest = Some((index, tau, sphere.exp));
                }
            }
        }
        nearest.map(|(index, _, _)| index)
    }
}

/// The colours of an area on the per-pixel path, in the target's colour
/// type: one pixel's state.
pub(super) struct PerPixelPixels<'a, S, C, Sh: Shader, const N: usize> {
    per_pixel: &'a PerPixel<S, N>,
    size: Size,
    palette: Palette<C, N>,
    shader: &'a Sh,
    cursor: Cursor,
    /// The current row's shared shading state, once a pixel needs it.
    row: Option<(u32, Sh::Row)>,
}

impl<S: Real, C: Copy + From<Rgb888>, Sh: Shader, const N: usize> Iterator
    for PerPixelPixels<'_, S, C, Sh, N>
{
    type Item = C;

    fn next(&mut self) -> Option<C> {
        let (row, col, _) = self.cursor.next()?;
        let visible = self.per_pixel.trace(self.size, row, col);
        let lit = visible.filter(|&index| self.shader.lights_sphere(index));
        let Some(index) = lit else {
            return Some(self.palette.color(visible));
        };
        let rays = match self.row {
            Some((at, rays)) if at == row => rays,
            _ => {
                let rays = self.shader.row(self.size, row);
                self.row = Some((row, rays));
                rays
            }
        };
        Some(self.shader.color(&self.palette, &rays, col, Some(index)))
    }
}

impl<S: Real, const N: usize> Tracer<N> for PerPixel<S, N> {
    type Pixels<'a, C: Copy + From<Rgb888> + 'a, Sh: Shader + 'a>
        = PerPixelPixels<'a, S, C, Sh, N>
    where
        Self: 'a;

    fn pixels<'a, C: Copy + From<Rgb888> + 'a, Sh: Shader + 'a>(
        &'a self,
        size: Size,
        palette: Palette<C, N>,
        shader: &'a Sh,
        area: &Rectangle,
    ) -> Self::Pixels<'a, C, Sh> {
        PerPixelPixels {
            per_pixel: self,
            size,
            palette,
            shader,
            cursor: Cursor::new(area),
            row: None,
        }
    }

    fn trace(&self, size: Size, row: u32, col: u32) -> Option<usize> {
        PerPixel::trace(self, size, row, col)
    }
}
