//! Lights: diffuse shading and hard shadows, for the pixels that need
//! them (the model is [`crate::Scene`]'s).
//!
//! A pixel pays for shading only where its visible sphere has a diffuse
//! coefficient and some light can reach it; a shadow test only for the
//! spheres that can block that light on that sphere. A scene type without
//! lights (`L = 0`) holds none of this and compiles it away.
//!
//! # The arithmetic, in the format `S`
//!
//! Everything is a length of at most `W` or a product of two, as on the
//! per-pixel path ([`super::per_pixel`]), whose ray and hit it reuses:
//!
//! - **Normal.** From the hit's closest-approach vector `p` (centre seen
//!   from the ray's nearest point) and `√Δ`, the hit point relative to the
//!   centre is `m = −p ∓ √Δ·u/W`, of length `r` in the sphere's scale, with
//!   no difference of two large numbers (`t·u − f` would lose
//!   `|f|/r` of the precision on a far sphere). The normal `N = m/r` is
//!   never formed: each light's `N·ĥ` is `(m·ĥ)/r`, one division.
//! - **Cosine.** With `ĥ` the unit vector from the centre to the light and
//!   `w = r/|light − q| < 1` (both set up once per sphere and light),
//!   `N·L = (s − w)/√(1 − 2sw + w²)` for `s = N·ĥ`: a dot product, a root
//!   and a quotient a pixel. Only `s > w` can light the point, and then
//!   `1 − 2sw + w² = (1 − w)² + 2w(1 − s) ≤ 3/2` fits.
//! - **Shadow.** In the light's frame (everything relative to the light,
//!   scaled so that every sphere is within `W` of it), the segment is
//!   `t·P`, `P` the hit point; sphere `j` at `g` blocks it iff
//!   `|P|²t² − 2(P·g)t + c = 0`, `c = |g|² − r²`, has a root in `(0, 1)`,
//!   decided by the signs of `c` and `c₁ = |P − g|² − r²` and, when both are
//!   positive, by the vertex `0 < P·g < |P|²` and `(P·g)² ≥ |P|²c`; every
//!   term is taken over `2W`, so it stays below `W`.
//! - **Which spheres a pixel tests.** Those of the light's mask for the
//!   visible sphere ([`blocker_mask`]: can block it somewhere) whose
//!   [`ShadowWedge`] holds the pixel: the pixels whose rays can meet that
//!   sphere's shadow at all, two integer sides linear in the pixel, set up
//!   once a light and sphere. Both culls are decided on the scene's own
//!   values (in f64, with margin), so a culled test is one the exact
//!   geometry passes; the format's test could differ from it only within
//!   its rounding of a shadow's edge, which the colour bound excludes.
//! - **Roots and quotients.** The ray's length and the cosine's `D` are
//!   floored roots and their quotients truncated, as
//!   [`Real::clamped_sqrt`] and [`Real::checked_mul_div`] define them. A
//!   32-bit format on a Cortex-M0 takes those quotients from the root's own
//!   reciprocal, made exact by the remainder ([`crate::real::RootDivisor`],
//!   [`Real::unit_fraction_over_root`]): the same values, without a
//!   reciprocal or a division of their own. Along a run of lit pixels the
//!   ray's column term is walked by additions ([`ColumnTerms`]), the same
//!   terms again.
//! - **Colour.** Each light adds `⌊K·⌊2^16·cos⌋/2^16⌋` to the channel, with
//!   `K = round(255·256·Ip·ρd)`, on top of `round(255·256·Ia·ρa)`: an
//!   integer sum in 1/256 of a level, clamped to 255 levels and rounded.
//!   The colour error bound is [`crate::Analysis::color_bound`].

use embedded_graphics_core::pixelcolor::Rgb888;
use heapless::Vec;

use super::per_pixel::{ColumnTerms, PerPixel, Traced, fit_shift};
use crate::real::{Divisor, Real, pow2_f64};
use crate::scene::Scene;
use crate::vector::Vec3;

/// The colour sum's unit: 1/256 of an 8-bit level.
const SUBLEVELS: u32 = 256;

/// 255 levels in sum units: `255·256 < 2^16`, so a gain times a cosine of
/// at most `2^16` fits `u32`.
const FULL_SCALE: f64 = 255.0 * SUBLEVELS as f64;

/// Spheres past this index have no bit in a blocker mask and are always
/// tested (conservative, and only in scenes of more than 64 spheres).
const MASK_BITS: usize = 64;

/// A sphere seen from one light, in the light's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Occluder<S> {
    /// `(q − light)·2^−k`.
    center: Vec3<S>,
    /// `(|g|² − r²)/(2W)` of the scaled centre `g` and radius: the sign
    /// says whether the light is outside the sphere.
    half_power: S,
    /// The pixels whose points the sphere can shadow from this light.
    wedge: ShadowWedge,
}

/// The pixels whose rays can meet a sphere's shadow cone from a light
/// (the rays from the light through the sphere): those on the inner side
/// of both planes through the eye and the light that touch the sphere.
/// Each plane's side is a sign of a function linear in the pixel centre,
/// `(2·col + 1, 2·row + 1)`, taken in integers: a pixel test of two
/// products and sums each, where the shadow test it spares is a dozen
/// wide products ([`ShadowWedge::new`]). A sphere that the line from the
/// eye to the light meets (or comes within rounding of) shadows from
/// everywhere: then both sides are zero and hold every pixel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
struct ShadowWedge {
    sides: [PixelSide; 2],
}

/// `base + per_col·(2·col + 1) + per_row·(2·row + 1) ≥ 0`: a half-plane of
/// pixel centres (`base` carries the margin).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
struct PixelSide {
    base: i32,
    per_col: i32,
    per_row: i32,
}

/// What one light adds to one sphere.
#[derive(Debug, Clone, Copy, PartialEq)]
struct LitTerm<S> {
    /// `W·ĥ`: towards the light from the sphere's centre.
    toward: Vec3<S>,
    /// `W·r/|light − q|`, below `W`: the light is outside the sphere.
    near: S,
    /// `(W − near)²`, rounded as a pixel's other products: its part of
    /// the cosine's `D²` that is the same at every pixel.
    gap2: S,
    /// `round(255·256·Ip·ρd)` per channel.
    gain: [u32; 3],
    /// `round(255·256·Ia·ρa)` per channel: the ambient base.
    base: [u32; 3],
    /// Bit `j`: sphere `j` can block this light somewhere on the part of
    /// this sphere that faces it ([`blocker_mask`]).
    blockers: u64,
    /// The sphere's scale exponent minus the light frame's.
    shift: i32,
    /// The sphere's radius `r` in its scale, prepared for the cosine's
    /// quotient by it: once here, where a lit pixel preparing it paid a
    /// reciprocal (about 200 instructions on a Cortex-M0).
    radius: Divisor<S>,
}

/// One light: every sphere in its frame, and its term for each sphere it
/// can light.
#[derive(Debug, Clone)]
struct LightFrame<S, const N: usize> {
    occluders: Vec<Occluder<S>, N>,
    terms: Vec<Option<LitTerm<S>>, N>,
}

/// The state a row's pixels share: its part of the ray direction
/// ([`PerPixel::row_term`]) and the column terms' ratios
/// ([`PerPixel::column_ratios`]), computed once per row: a pixel then pays
/// no wide division for its column term.
#[derive(Debug, Clone, Copy)]
pub(super) struct RowRays<S> {
    row: u32,
    term: Vec3<S>,
    /// Its column terms, walked along a run ([`ColumnTerms`]).
    columns: ColumnTerms<S>,
}

/// A draw's [`RowRays`] of its latest row with a lit pixel, kept for the
/// row's later lit runs (a run can be a pixel or two): one in a capacity
/// of `L` (as [`Lighting`]'s eye), so that a draw of a scene type without
/// lights holds none (the ratios are 72 bytes in a 32-bit format, which
/// an unlit draw's stack would carry).
pub(super) type Row<S, const L: usize> = Vec<RowRays<S>, L>;

/// A scene's lights, prepared: empty (and zero-sized for `L = 0`) for a
/// scene that is not lit.
#[derive(Debug, Clone)]
pub(super) struct Lighting<S, const N: usize, const L: usize> {
    /// The eye's geometry (ray directions, spheres rescaled), for the
    /// normal at a hit. At most one; capacity `L` so that a renderer of a
    /// scene type without lights holds none.
    eye: Vec<PerPixel<S, N>, L>,
    frames: Vec<LightFrame<S, N>, L>,
}

impl<S: Real, const N: usize, const L: usize> Lighting<S, N, L> {
    /// No lights.
    pub(super) const fn none() -> Self {
        Self {
            eye: Vec::new(),
            frames: Vec::new(),
        }
    }

    /// No lights any more.
    fn clear(&mut self) {
        self.eye.clear();
        self.frames.clear();
    }

    /// Prepares the lights of `scene` (in any format) in place, in `S`:
    /// `scene`'s values converted into `S` ([`Scene::to_format`]'s error if
    /// one does not fit, and then no lights), where it is lit. Out of line,
    /// so that the converted copy is off the stack once it returns; an
    /// unlit scene converts nothing.
    #[inline(never)]
    pub(super) fn light_converted<T: Real>(
        &mut self,
        scene: &Scene<T, N, L>,
    ) -> Result<(), crate::SceneError> {
        self.clear();
        if L == 0 || !scene.is_lit() {
            return Ok(());
        }
        // Inline here: this frame already holds only the converted copy,
        // and an out-of-line call added 280 B to the Cortex-M4F's lit setup.
        self.light_lit_inline(&scene.to_format::<S, N>()?);
        Ok(())
    }

    /// Prepares the lights of `scene` in place, in `O(N²·L)` (the blocker
    /// masks): in the renderer's own storage, since a lit scene's frames
    /// are kilobytes (most of the lit bench's 2.9 KB renderer on a
    /// Cortex-M0), and each copy of them through a return value was on the
    /// setup's stack.
    #[inline]
    pub(super) fn light(&mut self, scene: &Scene<S, N, L>) {
        self.clear();
        if L == 0 || !scene.is_lit() {
            return;
        }
        self.light_lit(scene);
    }

    /// [`Lighting::light`] for a lit scene. Out of line, so that its
    /// temporaries (the eye's geometry, the f64 terms) are not on the
    /// stack frame that holds the renderer being built: 400 B less of the
    /// lit bench's setup stack on a Cortex-M0 (8148 → 7748 B).
    #[inline(never)]
    fn light_lit(&mut self, scene: &Scene<S, N, L>) {
        self.light_lit_inline(scene);
    }

    /// The body of [`Lighting::light_lit`], for a caller whose own frame
    /// is small ([`Lighting::light_converted`]).
    #[inline(always)]
    fn light_lit_inline(&mut self, scene: &Scene<S, N, L>) {
        let Self { eye, frames } = self;
        // The normal's geometry only: no pixel is traced with it. Capacity
        // L ≥ 1 here, as the scene has a light: the push cannot fail.
        if eye.push(PerPixel::new(scene)).is_err() {
            return;
        }
        let Some(eye) = eye.first() else {
            return;
        };
        let w = pow2_f64(S::WORK_EXP);
        let spheres = scene.spheres();
        let ia = scene.ambient();
        for light in scene.lights() {
            // As many frames as lights: the push cannot fail.
            let pushed = frames.push(LightFrame {
                occluders: Vec::new(),
                terms: Vec::new(),
            });
            let Some(frame) = frames.last_mut().filter(|_| pushed.is_ok()) else {
                break;
            };
            let at = light.position();
            let origin = at.to_f64();
            let exp = fit_shift(light_reach(spheres, origin), S::WORK_EXP);
            let view = LightFrame::<S, N>::WEDGES.then(|| WedgeView::new(scene.camera(), origin));
            for sphere in spheres {
                let center = sphere.center().saturating_scaled_diff(at, exp);
                let g = center.to_f64();
                let r = sphere.radius().to_f64() * pow2_f64(-exp);
                let half_power =
                    S::checked_from_f64((g.dot(g) - r * r) / (2.0 * w)).unwrap_or(S::ZERO);
                let wedge =
                    view.map_or_else(ShadowWedge::default, |view| ShadowWedge::new(&view, sphere));
                // Same capacity as the scene: these pushes cannot fail.
                let _ = frame.occluders.push(Occluder {
                    center,
                    half_power,
                    wedge,
                });
            }
            for (i, sphere) in spheres.iter().enumerate() {
                let q = sphere.center().to_f64();
                let r = sphere.radius().to_f64();
                let h = origin.minus(q);
                let distance = h.length();
                // A light on or inside the sphere lights none of its outer
                // surface (N·L ≤ 0 everywhere on it).
                let term = if sphere.is_diffuse() && distance > r {
                    let toward = h
                        .scale(w / distance)
                        .try_map(|c| S::checked_from_f64(c).ok_or(()));
                    let near = S::checked_from_f64(w * r / distance);
                    let scale = eye.sphere_exp(i).zip(eye.sphere_radius(i));
                    match (toward, near, scale) {
                        (Ok(toward), Some(near), Some((sphere_exp, radius))) => Some(LitTerm {
                            toward,
                            near,
                            gap2: {
                                let gap = S::saturating_pow2(S::WORK_EXP).saturating_sub(near);
                                gap.saturating_mul_nearest(gap)
                            },
                            gain: units(light.intensity(), sphere.diffuse()),
                            base: units(ia, sphere.ambient()),
                            blockers: blocker_mask(spheres, i, origin),
                            shift: sphere_exp - exp,
                            radius: Divisor::new(radius),
                        }),
                        _ => None,
                    }
                } else {
                    None
                };
                let _ = frame.terms.push(term);
            }
        }
    }

    /// Whether a pixel showing sphere `index` can be shaded at all: some
    /// light has a term for it. Otherwise it shows the ambient colour.
    #[inline]
    pub(super) fn lights_sphere(&self, index: usize) -> bool {
        L > 0
            && self
                .frames
                .iter()
                .any(|frame| matches!(frame.terms.get(index), Some(Some(_))))
    }

    /// Makes `cached` what the pixels of row `row` share, unless it is
    /// already; it stays empty for a scene that is not lit.
    #[inline]
    pub(super) fn row(&self, row: u32, cached: &mut Row<S, L>) {
        if cached.first().is_some_and(|rays| rays.row == row) {
            return;
        }
        self.fill_row(row, cached);
    }

    /// [`Lighting::row`]'s new row, out of line: once per row.
    #[inline(never)]
    fn fill_row(&self, row: u32, cached: &mut Row<S, L>) {
        cached.clear();
        if let Some(eye) = self.eye.first() {
            // Capacity L ≥ 1 where there is an eye: the push cannot fail.
            let _ = cached.push(RowRays {
                row,
                term: eye.row_term(row),
                columns: ColumnTerms::new(eye),
            });
        }
    }

    /// The colour of column `col` of the row of `rays`, which shows sphere
    /// `index`; `None` where no light adds to its ambient colour (every
    /// light shadowed, behind the surface, or none can reach it). Callers
    /// ask [`Lighting::lights_sphere`] first ([`super::Shader::color`]): for
    /// a sphere no light reaches this is `None` too, after a wasted hit.
    /// `traced` is the pixel's ray and its foot on the sphere where the
    /// tracer has formed them in `S` (the per-pixel path's, from the same
    /// geometry and terms as the eye's: the same values); without it the
    /// shading forms its own.
    pub(super) fn shade(
        &self,
        rays: &mut Row<S, L>,
        col: u32,
        index: usize,
        traced: Option<Traced<S>>,
    ) -> Option<Rgb888> {
        let eye = self.eye.first()?;
        let rays = rays.first_mut()?;
        let m = match traced {
            Some(traced) => eye.surface_of(index, &traced)?,
            None => eye.surface(index, eye.direction(rays.term, rays.columns.at(eye, col))?)?,
        };
        let w = S::saturating_pow2(S::WORK_EXP);
        let mut sum = [0u32; 3];
        let mut base = None;
        for frame in &self.frames {
            let Some(Some(term)) = frame.terms.get(index) else {
                continue;
            };
            // s·W = (m·W·ĥ)/r: |m| = r and |W·ĥ| = W (up to rounding), so
            // the dot is at most r·W and the quotient by r, times W, at most
            // W². One division a light, where the unit normal W·m/r would
            // take three a pixel.
            let Some(s_w2) = term
                .radius
                .checked_mul_div(m.saturating_dot(term.toward), w)
            else {
                continue;
            };
            let s = s_w2.saturating_scale_down(S::WORK_EXP);
            if s <= term.near {
                continue; // N·L ≤ 0: the point faces away from the light
            }
            if frame.blocks(index, term, m, [2 * col + 1, 2 * rays.row + 1]) {
                continue;
            }
            // D² = (1 − w)² + 2w(1 − s) ≤ 3/2 for s > w ≥ 0, in units of W².
            let cross = term.near.saturating_mul_nearest(w.saturating_sub(s));
            let d2 = term.gap2.saturating_add(cross).saturating_add(cross);
            // (s − w)/D = N·L ≤ 1 for D = √D² floored: the quotient fits (a
            // zero D is a light at the point itself, which lights nothing).
            // In one step, which a format may take from its root's
            // reciprocal.
            let Some(fraction) = s.saturating_sub(term.near).unit_fraction_over_root(d2) else {
                continue;
            };
            for (acc, gain) in sum.iter_mut().zip(term.gain) {
                // gain < 2^16 and fraction ≤ 2^16: the product fits u32.
                *acc += (gain * fraction) >> 16;
            }
            base = Some(term.base);
        }
        let base = base?;
        let level = |c: usize| {
            let total = (base[c] + sum[c]).min(255 * SUBLEVELS);
            // Rounded to nearest level: ≤ 255 after the clamp.
            ((total + SUBLEVELS / 2) / SUBLEVELS) as u8
        };
        Some(Rgb888::new(level(0), level(1), level(2)))
    }
}

impl<S: Real, const N: usize> LightFrame<S, N> {
    /// Whether the frame's spheres have [`ShadowWedge`]s: where the shadow
    /// test is software (fixed point, or a float without its FPU). A
    /// hardware float's test is a few instructions, which the wedges' own
    /// cost more than spared (the Cortex-M4F's f32-shaded lit bench took
    /// 6 % more instructions with them: 4.81 against 4.54 M).
    const WEDGES: bool = !crate::real::hardware_float(S::FORMAT);

    /// Whether a sphere other than `index` blocks the segment from the hit
    /// point `m` (relative to sphere `index`'s centre, in its scale) to
    /// the light, for the pixel whose centre is at `pixel`, `(2·col + 1,
    /// 2·row + 1)`.
    fn blocks(&self, index: usize, term: &LitTerm<S>, m: Vec3<S>, pixel: [u32; 2]) -> bool {
        if term.blockers == 0 && self.occluders.len() <= MASK_BITS {
            return false;
        }
        let Some(own) = self.occluders.get(index) else {
            return false;
        };
        // The mask's spheres whose wedge holds the pixel, in 32-bit halves:
        // a Cortex-M's 64-bit bit scan is two, and a scene type of at most
        // 32 spheres has no high half.
        let halves = [
            (term.blockers as u32, 0),
            ((term.blockers >> 32) as u32, 32),
        ]
        .map(|(mask, first)| {
            let held = if Self::WEDGES {
                self.in_wedges(mask, first, pixel)
            } else {
                mask
            };
            (held, first)
        });
        let beyond_mask = self.occluders.len() > MASK_BITS;
        if halves.iter().all(|&(mask, _)| mask == 0) && !beyond_mask {
            return false;
        }
        // The hit point seen from the light: |P| ≤ W, as every sphere is
        // within W of the light in its frame.
        let p = own
            .center
            .saturating_add(m.map(|c| c.saturating_scale_down(-term.shift)));
        let a = p.saturating_dot(p).saturating_scale_down(S::WORK_EXP + 1);
        // Those spheres, one set bit at a time; then every sphere past the
        // mask's reach.
        for (mut candidates, first) in halves.into_iter().take(N.div_ceil(32)) {
            while candidates != 0 {
                let j = first + candidates.trailing_zeros() as usize;
                candidates &= candidates - 1;
                if self.occluders.get(j).is_some_and(|o| o.blocks(p, a)) {
                    return true;
                }
            }
        }
        beyond_mask
            && self
                .occluders
                .iter()
                .enumerate()
                .skip(MASK_BITS)
                .any(|(j, o)| {
                    j != index && (!Self::WEDGES || o.wedge.holds(pixel)) && o.blocks(p, a)
                })
    }

    /// The bits of `mask` (sphere `first + k` at bit `k`) whose sphere's
    /// [`ShadowWedge`] holds the pixel: the spheres that can shadow its
    /// point at all.
    #[inline(always)]
    fn in_wedges(&self, mask: u32, first: usize, pixel: [u32; 2]) -> u32 {
        let (mut rest, mut held) = (mask, 0);
        while rest != 0 {
            let bit = rest & rest.wrapping_neg();
            rest &= rest - 1;
            let j = first + bit.trailing_zeros() as usize;
            if self.occluders.get(j).is_some_and(|o| o.wedge.holds(pixel)) {
                held |= bit;
            }
        }
        held
    }
}

/// What the wedges of one light share ([`ShadowWedge::new`]): the eye,
/// the line's direction to the light, and the camera's pixel terms
/// (`origin`, `across/(2·width)`, `down/(2·height)`, scaled so that their
/// lengths sum to [`ShadowWedge::SCALE`]) as they are and crossed with the
/// line, with the sides' margin. Set up once a light.
#[derive(Debug, Clone, Copy)]
struct WedgeView {
    eye: Vec3<f64>,
    /// `None` for a light within rounding of the eye: no wedges then.
    axis: Option<Vec3<f64>>,
    terms: [Vec3<f64>; 3],
    crossed: [Vec3<f64>; 3],
    margin: f64,
}

impl WedgeView {
    /// The view of the light at `light` from `camera`'s eye.
    #[inline(never)]
    fn new<S: Real>(camera: &crate::Camera<S>, light: Vec3<f64>) -> Self {
        let eye = camera.eye().to_f64();
        let [tl, tr, _, bl] = camera.view_plane().map(Vec3::to_f64);
        let (origin, across, down) = (tl.minus(eye), tr.minus(tl), bl.minus(tl));
        let (width, height) = (f64::from(camera.width()), f64::from(camera.height()));
        // |n·v| ≤ |v| for a unit n: the terms sum to at most SCALE.
        let total = origin.length() + across.length() + down.length();
        let unit = ShadowWedge::SCALE / total;
        let terms = [
            origin.scale(unit),
            across.scale(unit / (2.0 * width)),
            down.scale(unit / (2.0 * height)),
        ];
        // Each coefficient rounds by ½ and the pixel's terms multiply it
        // by at most 2·width and 2·height: with the f64 slack, the margin.
        let margin = 0.5 * (1.0 + 2.0 * width + 2.0 * height)
            + ShadowWedge::SLACK * ShadowWedge::SCALE
            + 2.0;
        // The line's direction, to 2^−29 of it: the eye and the light apart
        // by more than 2^−24 of their size (their difference is rounded to
        // 2^−53 of that).
        let to_light = light.minus(eye);
        let distance = to_light.length();
        let size = eye.max_abs().max(light.max_abs());
        let axis = (distance > size / f64::from(1u32 << 24) && total > 0.0 && total.is_finite())
            .then(|| to_light.scale(1.0 / distance));
        let crossed = terms.map(|v| axis.map_or(v, |axis| v.cross(axis)));
        Self {
            eye,
            axis,
            terms,
            crossed,
            margin,
        }
    }
}

impl ShadowWedge {
    /// The scale of the sides' coefficients: their terms' magnitudes sum
    /// to at most `2^29`, and the margin to at most `2^21` more, so each
    /// side's value stays below `2^30` in magnitude.
    const SCALE: f64 = (1u32 << 29) as f64;

    /// The margin on the f64 rounding, relative to [`ShadowWedge::SCALE`]:
    /// the geometry below is kept to where its relative error is below
    /// `2^−29` (the guards on the distances), far inside this.
    const SLACK: f64 = 1.0 / (1u32 << 20) as f64;

    /// The wedge of `sphere`'s shadow from the light of `view`. The planes
    /// through the eye `e` and the light that touch the sphere bound
    /// half-spaces that hold the sphere and the light, and so every ray
    /// from the light through the sphere: a point `e + t·d` (`t > 0`) of
    /// the pixel's ray in the shadow cone has `n·d ≥ 0` for both planes'
    /// normals `n`. Where a segment from a hit point to the light meets the
    /// sphere, the hit point is in that cone, so a pixel outside the wedge
    /// needs no shadow test of the sphere.
    ///
    /// With `f` the centre off the line (`|f| > r`), the normals are
    /// `n = cos φ·f/|f| ± sin φ·(axis × f)/|f|`, `cos φ = r/|f|`: so
    /// `n·v = (r·(f·v) ± √(|f|² − r²)·(f·(v × axis)))/|f|²` for each of the
    /// view's vectors, one root and one division a sphere.
    #[inline(never)]
    fn new<S: Real>(view: &WedgeView, sphere: &crate::Sphere<S>) -> Self {
        let every = Self::default();
        let Some(axis) = view.axis else {
            return every;
        };
        let to_center = sphere.center().to_f64().minus(view.eye);
        let radius = sphere.radius().to_f64();
        // The centre off the line: beyond the radius, and by more than
        // 2^−20 of its distance from the eye and of the radius, so that
        // its direction and the planes' angle are good to 2^−29.
        let off = to_center.minus(axis.scale(to_center.dot(axis)));
        let apart2 = off.dot(off);
        let guard = f64::from(1u32 << 20);
        let least = radius * (1.0 + 1.0 / guard);
        if !(apart2 > least * least && apart2 * guard * guard > to_center.dot(to_center)) {
            return every;
        }
        let inverse = 1.0 / apart2;
        let (along, across) = (
            radius * inverse,
            libm::sqrt(apart2 - radius * radius) * inverse,
        );
        let coefficient = |x: f64| libm::round(x) as i32;
        let (toward, turned): ([f64; 3], [f64; 3]) = (
            view.terms.map(|v| along * off.dot(v)),
            view.crossed.map(|v| across * off.dot(v)),
        );
        // Finite for the scene's finite values; anything else holds every
        // pixel rather than round to a narrower wedge.
        if !toward.iter().chain(&turned).all(|x| x.is_finite()) {
            return every;
        }
        let side = |sign: f64| {
            // n·v for each of the view's vectors: each at most SCALE in
            // magnitude (|n·v| ≤ |v|), so each fits i32.
            let [base, per_col, per_row] = [0, 1, 2].map(|k| toward[k] + sign * turned[k]);
            PixelSide {
                base: coefficient(base + view.margin),
                per_col: coefficient(per_col),
                per_row: coefficient(per_row),
            }
        };
        Self {
            sides: [side(1.0), side(-1.0)],
        }
    }

    /// Whether the pixel whose centre is at `(u, v) = (2·col + 1, 2·row +
    /// 1)` is inside the wedge: on both sides' inner half.
    #[inline(always)]
    fn holds(&self, [u, v]: [u32; 2]) -> bool {
        self.sides.iter().all(|side| side.value(u, v) >= 0)
    }
}

impl PixelSide {
    /// The side's value at the pixel centre `(u, v)`, with `u` at most
    /// twice the width and `v` twice the height: each term is at most
    /// [`ShadowWedge::SCALE`] and the base a margin more, below `2^31`, so
    /// no sum wraps.
    #[inline(always)]
    fn value(&self, u: u32, v: u32) -> i32 {
        // u, v ≤ 2·MAX_RESOLUTION: the casts keep them.
        let (u, v) = (u as i32, v as i32);
        self.base
            .wrapping_add(self.per_col.wrapping_mul(u))
            .wrapping_add(self.per_row.wrapping_mul(v))
    }
}

impl<S: Real> Occluder<S> {
    /// Whether the sphere meets the segment `t·P`, `0 < t < 1`, with
    /// `a = |P|²/(2W)`. Inlined into the mask's loop: a call's register
    /// saves were a fifth of a test.
    #[inline(always)]
    fn blocks(&self, p: Vec3<S>, a: S) -> bool {
        let k = self.half_power;
        // b = P·g/(2W) and a, k are at most W/2 in magnitude.
        let b = p
            .saturating_dot(self.center)
            .saturating_scale_down(S::WORK_EXP + 1);
        // c₁/(2W) = a − 2b + k; a saturated sum keeps its sign.
        let end = a.saturating_add(k).saturating_sub(b).saturating_sub(b);
        let zero = S::ZERO;
        if k > zero && end > zero {
            // Both ends outside: blocked iff the vertex b/a lies in (0, 1)
            // and the discriminant b² − a·k is not negative.
            b > zero && b < a && !b.product_lt(b, a, k)
        } else if k > zero {
            end < zero || (b > zero && b < a)
        } else if k < zero {
            end > zero
        } else {
            // The light on the sphere: the root t = 0 is not in (0, 1),
            // the other, 2b/a, is iff the point is outside and b > 0.
            b > zero && end > zero
        }
    }
}

/// The reach of a light's frame: the farthest far side of any sphere
/// from the light, which [`fit_shift`] brings within `W`. The renderer
/// scales the frame by it; the analysis bounds the frame's rounding by it.
pub(crate) fn light_reach<T: Real>(spheres: &[crate::Sphere<T>], light: Vec3<f64>) -> f64 {
    spheres.iter().fold(0.0f64, |m, s| {
        m.max(s.center().to_f64().minus(light).length() + s.radius().to_f64())
    })
}

/// `round(255·256·x·y)` per channel, for `x, y ∈ [0, 1]`.
fn units(x: [f64; 3], y: [f64; 3]) -> [u32; 3] {
    // ≤ 65280.5: the cast keeps it.
    [0, 1, 2].map(|c| libm::floor(FULL_SCALE * x[c] * y[c] + 0.5) as u32)
}

/// The spheres that can block `light` somewhere on the part of sphere
/// `index` that faces it: those within their radius of the solid cone
/// from the light to the circle where its rays touch the sphere. That
/// part (`N·L > 0`) lies inside the cone and on the light's side of the
/// circle's plane, and so does every segment from it to the light. A
/// sphere within its radius of that cone has its centre within the radius
/// of each of three half-spaces that bound it (the distances to them are
/// 1-Lipschitz): between the planes through the light and through the
/// circle, and inside the cone's side. The test is those three, without a
/// root; the slack covers its f64 rounding. A point just behind the circle
/// that the format's rounding shades gets at most its cosine's error in
/// light, which the colour bound holds. A light on or inside the sphere
/// lights none of it (no [`LitTerm`]): every sphere, then.
fn blocker_mask<S: Real>(spheres: &[crate::Sphere<S>], index: usize, light: Vec3<f64>) -> u64 {
    let Some(own) = spheres.get(index) else {
        return 0;
    };
    let q = own.center().to_f64();
    let r = own.radius().to_f64();
    let axis = q.minus(light);
    let distance = axis.length();
    if distance.is_nan() || distance <= r {
        let every = (0..spheres.len().min(MASK_BITS)).fold(0u64, |m, j| m | 1 << j);
        return every & !(1u64.checked_shl(index as u32).unwrap_or(0));
    }
    // The cone's axis, the sine and cosine of its half-angle, and its
    // height: the circle's plane lies d·cos²α from the light.
    let toward = axis.scale(1.0 / distance);
    let sine = r / distance;
    let cosine2 = (1.0 - sine * sine).max(0.0);
    let height = distance * cosine2;
    let mut mask = 0u64;
    for (j, other) in spheres.iter().enumerate().take(MASK_BITS) {
        if j == index {
            continue;
        }
        // The centre along the axis (s) and its squared distance off it
        // (ρ²).
        let offset = other.center().to_f64().minus(light);
        let along = offset.dot(toward);
        let off2 = (offset.dot(offset) - along * along).max(0.0);
        let size = offset.x.abs() + offset.y.abs() + offset.z.abs();
        let reach = other.radius().to_f64() + 1e-9 * (other.radius().to_f64() + distance + size);
        // Between the planes s = 0 and s = h, and ρ·cos α − s·sin α ≤ reach
        // (inside the side, widened), each within `reach`.
        let side = reach + along * sine;
        let between = (-reach..=height + reach).contains(&along);
        if between && side >= 0.0 && off2 * cosine2 <= side * side {
            mask |= 1 << j;
        }
    }
    mask
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Sphere;

    /// Whether the segment from `p` to `light` meets the ball (`c`, `r`)
    /// at some `0 < t < 1`, plainly in f64.
    fn segment_meets(p: Vec3<f64>, light: Vec3<f64>, c: Vec3<f64>, r: f64) -> bool {
        let d = light.minus(p);
        let f = p.minus(c);
        let (a, b, k) = (d.dot(d), f.dot(d), f.dot(f) - r * r);
        let disc = b * b - a * k;
        if disc < 0.0 {
            return false;
        }
        let root = libm::sqrt(disc);
        let (t0, t1) = ((-b - root) / a, (-b + root) / a);
        (t0 > 0.0 && t0 < 1.0) || (t1 > 0.0 && t1 < 1.0) || (t0 <= 0.0 && t1 >= 1.0)
    }

    /// A random camera: the eye near the origin, looking along +z at a
    /// slanted view plane, of `width × height` pixels.
    fn random_camera(
        next: &mut impl FnMut() -> f64,
        width: u32,
        height: u32,
    ) -> crate::Camera<f64> {
        let eye = Vec3::new(next() - 0.5, next() - 0.5, -1.0 - next());
        let (tilt, lift) = (0.4 * (next() - 0.5), 0.4 * (next() - 0.5));
        let corner = |x: f64, y: f64| Vec3::new(x, y, x * tilt + y * lift);
        let plane = [
            corner(-1.0, 1.0),
            corner(1.0, 1.0),
            corner(1.0, -1.0),
            corner(-1.0, -1.0),
        ];
        crate::Camera::from_f64_values(eye, plane, width, height).unwrap()
    }

    /// The f64 ray direction through the centre of pixel (`row`, `col`).
    fn pixel_ray(camera: &crate::Camera<f64>, row: u32, col: u32) -> Vec3<f64> {
        let [tl, tr, _, bl] = camera.view_plane();
        let (u, v) = (
            f64::from(2 * col + 1) / f64::from(2 * camera.width()),
            f64::from(2 * row + 1) / f64::from(2 * camera.height()),
        );
        tl.minus(camera.eye())
            .plus(tr.minus(tl).scale(u))
            .plus(bl.minus(tl).scale(v))
    }

    /// Every point of a pixel's ray that a sphere shadows from a light lies
    /// in a pixel its wedge holds, at random (the wedge may hold more, never
    /// less); and the wedges hold few of the pixels, so they spare tests.
    #[test]
    fn a_shadow_wedge_holds_every_pixel_the_sphere_shadows() {
        let mut bits = crate::real::tests::xorshift(0x4f1b_bdcd_bed4_6d4d);
        let mut next = move || (bits() >> 11) as f64 / (1u64 << 53) as f64;
        let (width, height) = (40, 30);
        let (mut shadowed, mut held, mut pixels) = (0, 0, 0);
        for _ in 0..60 {
            let camera = random_camera(&mut next, width, height);
            let c = Vec3::new(3.0 * next() - 1.5, 3.0 * next() - 1.5, 4.0 * next() + 2.0);
            let sphere = Sphere::new(c, 0.2 + 0.8 * next(), [0.5; 3]).unwrap();
            let light = Vec3::new(
                10.0 * next() - 5.0,
                10.0 * next() - 5.0,
                10.0 * next() - 4.0,
            );
            let wedge = ShadowWedge::new(&WedgeView::new(&camera, light), &sphere);
            for row in 0..height {
                for col in 0..width {
                    let holds = wedge.holds([2 * col + 1, 2 * row + 1]);
                    pixels += 1;
                    held += usize::from(holds);
                    let d = pixel_ray(&camera, row, col);
                    for _ in 0..8 {
                        // A point of the ray, near or far.
                        let t = 10.0 * next() * next();
                        let p = camera.eye().plus(d.scale(t));
                        if segment_meets(p, light, c, sphere.radius()) {
                            shadowed += 1;
                            assert!(holds, "({row}, {col}) at t = {t} is shadowed");
                        }
                    }
                }
            }
        }
        assert!(shadowed > 2000, "{shadowed}");
        assert!(held < pixels / 2, "{held} of {pixels}");
    }

    /// Every point of a sphere's shadow volume from a light (on rays from
    /// the light through the sphere, past it; most on its rim, where the
    /// wedge is tight), where it is in view, is on the inner side of both
    /// of the wedge's sides, taken as linear functions of the continuous
    /// pixel coordinates: a wedge a hair too narrow fails here.
    #[test]
    fn a_shadow_wedge_holds_the_whole_shadow_volume() {
        let mut bits = crate::real::tests::xorshift(0x6a09_e667_f3bc_c909);
        let mut next = move || (bits() >> 11) as f64 / (1u64 << 53) as f64;
        let (width, height) = (40, 30);
        let mut seen = 0;
        for _ in 0..200 {
            let camera = random_camera(&mut next, width, height);
            let c = Vec3::new(3.0 * next() - 1.5, 3.0 * next() - 1.5, 4.0 * next() + 2.0);
            let r = 0.2 + 0.8 * next();
            let sphere = Sphere::new(c, r, [0.5; 3]).unwrap();
            let light = Vec3::new(
                10.0 * next() - 5.0,
                10.0 * next() - 5.0,
                10.0 * next() - 4.0,
            );
            let wedge = ShadowWedge::new(&WedgeView::new(&camera, light), &sphere);
            let eye = camera.eye();
            let [tl, tr, _, bl] = camera.view_plane();
            let (o, a, b) = (tl.minus(eye), tr.minus(tl), bl.minus(tl));
            // X − e = t·(o + α·a + β·b), by Cramer's rule.
            let det = o.dot(a.cross(b));
            for _ in 0..400 {
                let n = Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5);
                let depth = if next() < 0.8 { 1.0 } else { next() };
                let y = c.plus(n.scale(r * depth / n.length()));
                let x = light.plus(y.minus(light).scale(1.0 + 10.0 * next()));
                let d = x.minus(eye);
                let t = d.dot(a.cross(b)) / det;
                let (alpha, beta) = (o.dot(d.cross(b)) / det / t, o.dot(a.cross(d)) / det / t);
                if !(t > 0.0 && (0.0..=1.0).contains(&alpha) && (0.0..=1.0).contains(&beta)) {
                    continue;
                }
                seen += 1;
                let (u, v) = (
                    2.0 * f64::from(width) * alpha,
                    2.0 * f64::from(height) * beta,
                );
                for side in wedge.sides {
                    let value = f64::from(side.base)
                        + f64::from(side.per_col) * u
                        + f64::from(side.per_row) * v;
                    assert!(value >= 0.0, "{side:?} at ({u}, {v}): {value}");
                }
            }
        }
        assert!(seen > 5000, "{seen}");
    }

    /// Every sphere that shadows a point of another's lit side, at random,
    /// is in that sphere's mask: the mask may keep more, never less.
    #[test]
    fn a_blocker_mask_holds_every_sphere_that_blocks() {
        let mut bits = crate::real::tests::xorshift(0x853c_49e6_748f_ea9b);
        // Uniform in [0, 1), from the top 53 bits.
        let mut next = move || (bits() >> 11) as f64 / (1u64 << 53) as f64;
        let mut blocked = 0;
        for _ in 0..300 {
            let mut spheres = std::vec::Vec::new();
            for _ in 0..6 {
                let c = Vec3::new(4.0 * next() - 2.0, 4.0 * next() - 2.0, 4.0 * next() + 2.0);
                spheres.push(Sphere::new(c, 0.2 + 0.8 * next(), [0.5; 3]).unwrap());
            }
            let light = Vec3::new(
                10.0 * next() - 5.0,
                10.0 * next() - 5.0,
                10.0 * next() - 3.0,
            );
            for (i, own) in spheres.iter().enumerate() {
                let (q, r) = (own.center(), own.radius());
                if light.minus(q).length() <= r {
                    continue;
                }
                let mask = blocker_mask(&spheres, i, light);
                for _ in 0..200 {
                    // A point of the sphere that faces the light.
                    let n = Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5);
                    let n = n.scale(1.0 / n.length());
                    let p = q.plus(n.scale(r));
                    if n.dot(light.minus(p)) <= 0.0 {
                        continue;
                    }
                    for (j, other) in spheres.iter().enumerate() {
                        if j != i && segment_meets(p, light, other.center(), other.radius()) {
                            blocked += 1;
                            assert!(mask & (1 << j) != 0, "sphere {j} shadows {i}");
                        }
                    }
                }
            }
        }
        assert!(blocked > 1000, "{blocked}");
    }
}
