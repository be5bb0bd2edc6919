//! The generic renderer: primary rays through the grid, the nearest sphere
//! hit, streamed to any [`DrawTarget`].
//!
//! # How the arithmetic stays in range
//!
//! Nothing is computed in absolute coordinates. Each sphere is moved to the
//! eye (`f = q − e`) and scaled by its own power of two `2^−k` so that
//! `|f| + r ≤ W`, the format's working magnitude (see [`Real`]). The ray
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
//! ([`Real::scaled_lt`]).
//!
//! # The hit test
//!
//! With unit direction `u` (stored as `W·u`), `b = f·u` is the distance
//! along the ray to the point nearest the centre, and `p = f − b·u` the
//! vector from there to the centre. The ray hits iff `Δ = r² − |p|² ≥ 0`,
//! at `τ = b ∓ √Δ`. This is the geometric discriminant of *Ray Tracing
//! Gems* ch. 7: `|p|²` is small near a silhouette, so it is not the
//! difference of two large numbers as `B² − AC` is. `Δ` itself is formed
//! exactly in a double-width type ([`Real::checked_root_of_squares_diff`]):
//! rounding `r²` to the format would cost a small, far sphere (small `r`
//! after scaling) its precision.

use embedded_graphics_core::draw_target::DrawTarget;
use embedded_graphics_core::geometry::{Point, Size};
use embedded_graphics_core::pixelcolor::{BinaryColor, Rgb888};
use embedded_graphics_core::primitives::Rectangle;
use heapless::Vec;

use crate::color::{quantize_rgb, shade};
use crate::real::Real;
use crate::scene::Scene;
use crate::span::{RowRanges, RowWalk, SpanRefusal, Spans};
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

/// A scene prepared for rendering: eye-relative, rescaled geometry and
/// quantized colours, ready to trace any pixel.
///
/// Preparing costs `O(N)`; tracing a pixel costs `O(N)` and no memory:
/// frames stream straight to the display.
///
/// ```
/// use embedded_graphics::mock_display::MockDisplay;
/// use embedded_graphics::pixelcolor::Rgb888;
/// use fixed::types::I16F16;
/// use fixray::{Camera, Renderer, Scene, Sphere, Vec3};
///
/// let n = |x: f64| I16F16::from_num(x);
/// // Geometry in the format; colours are not values of it.
/// let mut scene = Scene::<I16F16, 4>::new(Camera::lecture(6, 6)?, [1.0; 3], [0.0; 3])?;
/// scene.push(Sphere::new(Vec3::new(n(0.0), n(0.0), n(3.0)), n(2.5), [1.0, 0.0, 0.0])?)?;
///
/// let mut display = MockDisplay::<Rgb888>::new();
/// Renderer::new(&scene).draw(&mut display)?;
/// display.assert_pattern(&[
///     "KKKKKK",
///     "KRRRRK",
///     "KRRRRK",
///     "KRRRRK",
///     "KRRRRK",
///     "KKKKKK",
/// ]);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct Renderer<S, const N: usize> {
    size: Size,
    /// `Ia·ρa` of each sphere, quantized.
    colors: Vec<Rgb888, N>,
    background: Rgb888,
    path: Path<S, N>,
}

/// How a [`Renderer`] computes its pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RenderPath {
    /// Exact integer row spans (fixed-point formats of at most 32 bits,
    /// the eye outside every sphere, magnitudes within `i128`): the exact
    /// image of the scene's values in the format, at a cost per pixel that
    /// depends only on the spheres covering it.
    Spans,
    /// A ray per pixel in the format's own arithmetic, rescaled per sphere
    /// (every other scene and format), and why the span path does not
    /// apply.
    PerPixel {
        /// Why the span path refuses the scene in this format.
        reason: SpanRefusal,
    },
}

#[derive(Debug, Clone)]
enum Path<S, const N: usize> {
    Spans(Spans<N>),
    PerPixel(PerPixel<S, N>, SpanRefusal),
}

/// The per-pixel path's prepared geometry.
#[derive(Debug, Clone)]
struct PerPixel<S, const N: usize> {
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

impl<S: Real, const N: usize> Renderer<S, N> {
    /// Prepares `scene` for rendering, on the span path where it applies
    /// ([`RenderPath`]).
    pub fn new(scene: &Scene<S, N>) -> Self {
        let mut colors = Vec::new();
        for sphere in scene.spheres() {
            // Same capacity as the scene: this push cannot fail.
            let _ = colors.push(shade(scene.ambient(), sphere.ambient()));
        }
        let path = match Spans::for_scene(scene, S::FORMAT) {
            Ok(spans) => Path::Spans(spans),
            Err(reason) => Path::PerPixel(PerPixel::new(scene), reason),
        };
        Self {
            size: scene.camera().size(),
            colors,
            background: quantize_rgb(scene.background()),
            path,
        }
    }

    /// Which path renders the pixels.
    pub const fn path(&self) -> RenderPath {
        match self.path {
            Path::Spans(_) => RenderPath::Spans,
            Path::PerPixel(_, reason) => RenderPath::PerPixel { reason },
        }
    }

    /// The image size: columns × rows.
    pub const fn size(&self) -> Size {
        self.size
    }

    /// The index of the sphere visible at (`row`, `col`): the smallest
    /// positive ray parameter, the first-listed sphere on an exact tie.
    /// `None` shows the background, as does a position outside the image.
    pub fn trace(&self, row: u32, col: u32) -> Option<usize> {
        if row >= self.size.height || col >= self.size.width {
            return None;
        }
        match &self.path {
            Path::Spans(spans) => spans.trace(row, col),
            Path::PerPixel(per_pixel, _) => per_pixel.trace(self.size, row, col),
        }
    }

    /// The colour of what [`Renderer::trace`] returns.
    fn color_of(&self, visible: Option<usize>) -> Rgb888 {
        visible.map_or(self.background, |index| self.sphere_color(index))
    }

    /// The colour at (`row`, `col`).
    pub fn color(&self, row: u32, col: u32) -> Rgb888 {
        self.color_of(self.trace(row, col))
    }

    /// The quantized colour of sphere `index` (the background if there is
    /// no such sphere).
    pub fn sphere_color(&self, index: usize) -> Rgb888 {
        self.colors.get(index).copied().unwrap_or(self.background)
    }

    /// The quantized background colour.
    pub const fn background(&self) -> Rgb888 {
        self.background
    }

    /// The colours of `area` (clipped to the image), row-major, computed
    /// lazily: iterating holds one pixel's state, whatever the resolution.
    pub fn colors(&self, area: &Rectangle) -> impl Iterator<Item = Rgb888> + '_ {
        let clipped = self.clip(area);
        let cursor = Cursor::new(&clipped);
        match &self.path {
            Path::Spans(spans) => Colors::Spans(SpanPixels::new(self, spans, &clipped)),
            Path::PerPixel(per_pixel, _) => Colors::PerPixel(PerPixelColors {
                renderer: self,
                per_pixel,
                cursor,
            }),
        }
    }

    /// `area` clipped to the image.
    fn clip(&self, area: &Rectangle) -> Rectangle {
        area.intersection(&Rectangle::new(Point::zero(), self.size))
    }

    /// Renders the whole frame with its top-left pixel at the target's
    /// origin, converting colours with embedded-graphics' own conversions
    /// (Rgb565, Rgb888, Gray8, BinaryColor, …). Returns the target's error.
    pub fn draw<D>(&self, target: &mut D) -> Result<(), D::Error>
    where
        D: DrawTarget,
        D::Color: From<Rgb888>,
    {
        self.draw_area(target, &Rectangle::new(Point::zero(), self.size))
    }

    /// Renders the part of the frame inside `area` (in frame coordinates,
    /// clipped to the image) at the same coordinates of the target: a band
    /// or a tile, so that a frame can be split across calls, DMA buffers or
    /// cores. Each pixel is drawn exactly once.
    pub fn draw_area<D>(&self, target: &mut D, area: &Rectangle) -> Result<(), D::Error>
    where
        D: DrawTarget,
        D::Color: From<Rgb888>,
    {
        let clipped = self.clip(area);
        // One function per path, each building its own iterator, so that
        // a frame's stack holds only its own path's state (a row's spans
        // are the larger).
        match &self.path {
            Path::Spans(spans) => self.fill_spans(target, &clipped, spans),
            Path::PerPixel(per_pixel, _) => self.fill_per_pixel(target, &clipped, per_pixel),
        }
    }

    #[inline(never)]
    fn fill_spans<D>(
        &self,
        target: &mut D,
        area: &Rectangle,
        spans: &Spans<N>,
    ) -> Result<(), D::Error>
    where
        D: DrawTarget,
        D::Color: From<Rgb888>,
    {
        let colors = SpanPixels::<D::Color, N>::new(self, spans, area);
        target.fill_contiguous(area, colors)
    }

    #[inline(never)]
    fn fill_per_pixel<D>(
        &self,
        target: &mut D,
        area: &Rectangle,
        per_pixel: &PerPixel<S, N>,
    ) -> Result<(), D::Error>
    where
        D: DrawTarget,
        D::Color: From<Rgb888>,
    {
        let colors = PerPixelColors {
            renderer: self,
            per_pixel,
            cursor: Cursor::new(area),
        };
        target.fill_contiguous(area, colors.map(D::Color::from))
    }

    /// Renders the frame to a 1-bit panel (SSD1306-class OLED) with 4×4
    /// ordered dithering of each pixel's luma, so that ambient shades stay
    /// visible: the part inside the target, through the [`crate::Dithered`]
    /// adapter (which works for any area and any drawable).
    pub fn draw_dithered<D>(&self, target: &mut D) -> Result<(), D::Error>
    where
        D: DrawTarget<Color = BinaryColor>,
    {
        let area = target.bounding_box();
        self.draw_area(&mut crate::dither::Dithered::new(target), &area)
    }
}

impl<S: Real, const N: usize> PerPixel<S, N> {
    fn new(scene: &Scene<S, N>) -> Self {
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
    fn direction(&self, size: Size, row: u32, col: u32) -> Option<Vec3<S>> {
        let (cols, rows) = (size.width, size.height);
        // (2j + 1)/(2·cols) ≤ 1, so neither term can exceed its edge vector.
        let d = self
            .origin
            .saturating_add(
                self.across
                    .map(|c| c.saturating_mul_ratio(2 * col + 1, 2 * cols)),
            )
            .saturating_add(
                self.down
                    .map(|c| c.saturating_mul_ratio(2 * row + 1, 2 * rows)),
            );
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
    fn hit(sphere: &PreparedSphere<S>, u: Vec3<S>) -> Option<S> {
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
        if near > S::ZERO {
            return Some(near);
        }
        let far = b.saturating_add(root);
        if far > S::ZERO { Some(far) } else { None }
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

/// A row-major walk over a clipped area.
#[derive(Debug, Clone, Copy)]
struct Cursor {
    left: u32,
    right: u32,
    bottom: u32,
    row: u32,
    col: u32,
}

impl Cursor {
    /// `area` must lie in the first quadrant (a clipped area does).
    fn new(area: &Rectangle) -> Self {
        let (left, top) = (area.top_left.x.max(0) as u32, area.top_left.y.max(0) as u32);
        Self {
            left,
            right: left + area.size.width,
            bottom: top + area.size.height,
            row: top,
            col: left,
        }
    }

    /// The next (row, column, first of its row).
    fn next(&mut self) -> Option<(u32, u32, bool)> {
        if self.col >= self.right {
            self.row += 1;
            self.col = self.left;
        }
        if self.row >= self.bottom || self.left >= self.right {
            return None;
        }
        let at = (self.row, self.col, self.col == self.left);
        self.col += 1;
        Some(at)
    }
}

/// The colours of an area on the span path, in the target's colour type:
/// one row's spans at a time, and a run of one colour answered once.
///
/// The palette is converted to `C` once per draw, so a pixel inside a run
/// costs a decrement and a copy, however the target converts colours.
struct SpanPixels<'a, C, const N: usize> {
    spans: &'a Spans<N>,
    /// The rows each sphere can cover, computed once per draw.
    ranges: RowRanges<N>,
    /// Each sphere's colour in `C`, then the background's.
    palette: Vec<C, N>,
    background: C,
    left: u32,
    right: u32,
    bottom: u32,
    /// The next pixel to answer, after the `repeat` pending copies.
    row: u32,
    col: u32,
    /// The current row's walk, once `row_started`.
    walk: RowWalk<N>,
    row_started: bool,
    /// Copies of `color` still owed before (`row`, `col`).
    repeat: u32,
    color: C,
}

impl<'a, C: Copy, const N: usize> SpanPixels<'a, C, N> {
    fn new<S>(renderer: &Renderer<S, N>, spans: &'a Spans<N>, area: &Rectangle) -> Self
    where
        C: From<Rgb888>,
    {
        let mut palette = Vec::new();
        for &color in &renderer.colors {
            // Same capacity as the renderer's colours: the push cannot fail.
            let _ = palette.push(C::from(color));
        }
        let background = C::from(renderer.background);
        let cursor = Cursor::new(area);
        let ranges = spans.row_ranges();
        Self {
            spans,
            // A placeholder until the first row starts (`next_run`).
            walk: RowWalk::new(spans, &RowRanges::none(), cursor.row, 0, 0),
            row_started: false,
            ranges,
            palette,
            background,
            left: cursor.left,
            right: cursor.right,
            bottom: cursor.bottom,
            row: cursor.row,
            col: cursor.col,
            repeat: 0,
            color: background,
        }
    }
}

impl<C: Copy, const N: usize> SpanPixels<'_, C, N> {
    /// The first pixel of the next run, and the run's length set up.
    // Once per run: out of line, so that the per-pixel path (a decrement
    // and a copy) stays small where it is inlined.
    #[inline(never)]
    fn next_run(&mut self) -> Option<C> {
        if self.col >= self.right {
            self.row += 1;
            self.col = self.left;
            self.row_started = false;
        }
        if self.row >= self.bottom || self.left >= self.right {
            return None;
        }
        let (spans, row, left, right) = (self.spans, self.row, self.left, self.right);
        let walk = &mut self.walk;
        if !self.row_started {
            walk.next_row(spans, &self.ranges, row, left, right);
            self.row_started = true;
        }
        // 1 ≤ length ≤ right − col: the run ends inside the area.
        let (visible, length) = walk.visible_run(spans, self.col);
        self.color = visible
            .and_then(|index| self.palette.get(index).copied())
            .unwrap_or(self.background);
        self.col += length;
        self.repeat = length - 1;
        Some(self.color)
    }
}

impl<C: Copy, const N: usize> Iterator for SpanPixels<'_, C, N> {
    type Item = C;

    #[inline]
    fn next(&mut self) -> Option<C> {
        if self.repeat > 0 {
            self.repeat -= 1;
            return Some(self.color);
        }
        self.next_run()
    }
}

/// The colours of an area on the per-pixel path: one pixel's state.
struct PerPixelColors<'a, S, const N: usize> {
    renderer: &'a Renderer<S, N>,
    per_pixel: &'a PerPixel<S, N>,
    cursor: Cursor,
}

impl<S: Real, const N: usize> Iterator for PerPixelColors<'_, S, N> {
    type Item = Rgb888;

    fn next(&mut self) -> Option<Rgb888> {
        let (row, col, _) = self.cursor.next()?;
        let visible = self.per_pixel.trace(self.renderer.size, row, col);
        Some(self.renderer.color_of(visible))
    }
}

/// The colours of an area on either path ([`Renderer::colors`]).
// No heap to box the span state in; the draw functions, which run on
// microcontrollers, use each path's iterator directly instead.
#[allow(clippy::large_enum_variant)]
enum Colors<'a, S, const N: usize> {
    Spans(SpanPixels<'a, Rgb888, N>),
    PerPixel(PerPixelColors<'a, S, N>),
}

impl<S: Real, const N: usize> Iterator for Colors<'_, S, N> {
    type Item = Rgb888;

    fn next(&mut self) -> Option<Rgb888> {
        match self {
            Self::Spans(colors) => colors.next(),
            Self::PerPixel(colors) => colors.next(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Camera, Sphere};
    use embedded_graphics::mock_display::MockDisplay;
    use embedded_graphics::pixelcolor::{Gray8, Rgb565, RgbColor};
    use fixed::types::{I8F8, I16F16, I32F32};

    fn scene<S: Real>(
        width: u32,
        height: u32,
        spheres: &[([f64; 3], f64, [f64; 3])],
    ) -> Scene<S, 8> {
        let mut scene =
            Scene::<f64, 8>::new(Camera::lecture(width, height).unwrap(), [1.0; 3], [0.0; 3])
                .unwrap();
        for &(c, r, rho) in spheres {
            scene
                .push(Sphere::new(Vec3::new(c[0], c[1], c[2]), r, rho).unwrap())
                .unwrap();
        }
        scene.to_format().unwrap()
    }

    const RED: [f64; 3] = [1.0, 0.0, 0.0];
    const GREEN: [f64; 3] = [0.0, 1.0, 0.0];

    fn pattern<S: Real>(s: &Scene<S, 8>) -> MockDisplay<Rgb888> {
        let mut display = MockDisplay::new();
        Renderer::new(s).draw(&mut display).unwrap();
        display
    }

    /// The reference's image as a MockDisplay pattern.
    fn reference_pattern(s: &Scene<f64, 8>) -> MockDisplay<Rgb888> {
        let reference = crate::Reference::new(s);
        let size = s.camera().size();
        let mut display = MockDisplay::new();
        for row in 0..size.height {
            for col in 0..size.width {
                display.set_pixel(
                    Point::new(col as i32, row as i32),
                    Some(reference.color(row, col)),
                );
            }
        }
        display
    }

    #[test]
    fn nearer_sphere_wins_in_every_format() {
        let spheres = [([0.5, 0.0, 3.0], 1.0, RED), ([-0.5, 0.0, 2.0], 1.0, GREEN)];
        // Checked by hand against the reference: green is nearer and covers
        // the left, red shows right of it.
        let expected = ["KKKKKK", "KKKKKK", "KGGRKK", "KGGRKK", "KKKKKK", "KKKKKK"];
        reference_pattern(&scene::<f64>(6, 6, &spheres)).assert_pattern(&expected);
        pattern(&scene::<f64>(6, 6, &spheres)).assert_pattern(&expected);
        pattern(&scene::<f32>(6, 6, &spheres)).assert_pattern(&expected);
        pattern(&scene::<I16F16>(6, 6, &spheres)).assert_pattern(&expected);
        pattern(&scene::<I32F32>(6, 6, &spheres)).assert_pattern(&expected);
        pattern(&scene::<I8F8>(6, 6, &spheres)).assert_pattern(&expected);
    }

    #[test]
    fn identical_spheres_first_wins() {
        let spheres = [([0.0, 0.0, 3.0], 1.0, RED), ([0.0, 0.0, 3.0], 1.0, GREEN)];
        let r = Renderer::new(&scene::<I16F16>(5, 5, &spheres));
        assert_eq!(r.trace(2, 2), Some(0));
    }

    #[test]
    fn sphere_behind_the_eye_is_invisible_and_inside_shows_everywhere() {
        let behind = Renderer::new(&scene::<I16F16>(4, 4, &[([0.0, 0.0, -5.0], 1.0, RED)]));
        assert!((0..4).all(|y| (0..4).all(|x| behind.trace(y, x).is_none())));
        let inside = Renderer::new(&scene::<I16F16>(4, 4, &[([0.0, 0.0, -1.0], 0.5, RED)]));
        assert!((0..4).all(|y| (0..4).all(|x| inside.trace(y, x) == Some(0))));
    }

    #[test]
    fn bands_tile_the_frame_without_overdraw() {
        let spheres = [([0.5, 0.0, 3.0], 1.0, RED), ([-0.5, 0.0, 2.0], 1.0, GREEN)];
        let s = scene::<I16F16>(6, 6, &spheres);
        let r = Renderer::new(&s);
        let mut display = MockDisplay::<Rgb888>::new();
        for band in 0..3 {
            r.draw_area(
                &mut display,
                &Rectangle::new(Point::new(0, 2 * band), Size::new(6, 2)),
            )
            .unwrap();
        }
        // Out-of-frame parts are clipped, not drawn.
        r.draw_area(
            &mut display,
            &Rectangle::new(Point::new(-3, 6), Size::new(20, 5)),
        )
        .unwrap();
        display.assert_eq(&pattern(&s));
    }

    #[test]
    fn other_colour_types() {
        let s = scene::<I16F16>(3, 3, &[([0.0, 0.0, 3.0], 0.5, RED)]);
        let mut rgb565 = MockDisplay::<Rgb565>::new();
        Renderer::new(&s).draw(&mut rgb565).unwrap();
        rgb565.assert_pattern(&["KKK", "KRK", "KKK"]);
        let mut gray = MockDisplay::<Gray8>::new();
        Renderer::new(&s).draw(&mut gray).unwrap();
        assert_eq!(
            gray.get_pixel(Point::new(1, 1)),
            Some(Gray8::from(Rgb888::RED))
        );
        let mut mono = MockDisplay::<BinaryColor>::new();
        Renderer::new(&scene::<I16F16>(4, 4, &[([0.0, 0.0, 3.0], 3.0, [1.0; 3])]))
            .draw_dithered(&mut mono)
            .unwrap();
        mono.assert_pattern(&["####", "####", "####", "####"]);
    }

    #[test]
    fn far_sphere_past_the_naive_range_of_i16f16() {
        // C = |e − q|² − r² ≈ 3.4e8 overflows I16F16 by four orders of
        // magnitude; the rescaled test does not care.
        let far = [([0.0, 0.0, 20000.0], 8000.0, RED)];
        let expected = [
            "KKKKKKK", "KKKKKKK", "KKRRRKK", "KKRRRKK", "KKRRRKK", "KKKKKKK", "KKKKKKK",
        ];
        reference_pattern(&scene::<f64>(7, 7, &far)).assert_pattern(&expected);
        pattern(&scene::<I16F16>(7, 7, &far)).assert_pattern(&expected);
    }

    #[test]
    fn fit_shift_brackets_the_magnitude() {
        for m in [1e-30, 0.3, 1.0, 4.0, 4.0001, 20000.0, 1e30] {
            let k = fit_shift(m, 6);
            let scaled = m * crate::real::pow2_f64(-k);
            assert!((32.0..=64.0).contains(&scaled), "{m} → {scaled}");
        }
        assert_eq!(fit_shift(0.0, 3), 0);
        assert_eq!(fit_shift(f64::NAN, 3), 0);
    }
}
