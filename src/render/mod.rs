//! The renderer: primary rays through the grid, the nearest sphere hit,
//! streamed to any [`DrawTarget`], on one of two paths.
//!
//! - [`spans`]: the exact span path, for fixed-point formats of at most 32
//!   bits (see [`crate::span`] for the integer scene and its tests);
//! - [`per_pixel`]: a ray per pixel in the format's own arithmetic, for
//!   every other scene and format.
//!
//! One test decides the path, for the renderer and the analysis alike:
//! [`Spans::for_scene`] builds on it, and the analysis of a candidate
//! format asks it without building ([`crate::Prepared`] takes the
//! renderer's path instead of asking again). Each path implements
//! [`Tracer`], the one seam between the renderer and a path: adding a path
//! means a file, an impl and one match arm in [`Renderer::new`]'s `Path`.

use embedded_graphics_core::draw_target::DrawTarget;
use embedded_graphics_core::geometry::{Point, Size};
use embedded_graphics_core::pixelcolor::{BinaryColor, Rgb888};
use embedded_graphics_core::primitives::Rectangle;
use heapless::Vec;

use crate::color::{quantize_rgb, shade};
use crate::real::Real;
use crate::scene::Scene;
use crate::span::{SpanRefusal, Spans};

// Without the feature `per-pixel`, lit scenes still use its rays for the
// normal at a hit (`shade`), but nothing traces or culls with it.
#[cfg_attr(not(feature = "per-pixel"), allow(dead_code))]
mod per_pixel;
mod shade;
mod spans;

pub(crate) use per_pixel::fit_shift;
use per_pixel::{PerPixel, Traced};
use shade::Lighting;
pub(crate) use shade::light_reach;

/// What every render path implements.
trait Tracer<const N: usize> {
    /// The colours of a clipped area, row-major, in the target's type.
    type Pixels<'a, C: Copy + From<Rgb888> + 'a, Sh: Shader + 'a>: Iterator<Item = C>
    where
        Self: 'a;

    /// The colours of `area` (inside the grid), lazily: the
    /// palette's, or `shader`'s where it lights the visible sphere.
    fn pixels<'a, C: Copy + From<Rgb888> + 'a, Sh: Shader + 'a>(
        &'a self,
        palette: Palette<C, N>,
        shader: &'a Sh,
        area: &Rectangle,
    ) -> Self::Pixels<'a, C, Sh>;

    /// The sphere visible at (`row`, `col`) inside the grid.
    fn trace(&self, row: u32, col: u32) -> Option<usize>;
}

/// The colour of a pixel whose visible sphere a light can reach: the one
/// seam between the paths and the lights ([`mod@shade`]).
trait Shader {
    /// What a row's pixels share (the row's part of the ray direction),
    /// as a draw keeps it: empty at first.
    type Row: Default;

    /// Whether any pixel can be shaded at all: `false` for a scene type
    /// without lights, whose draws then compile no lit code.
    const MAY_SHADE: bool;

    /// Whether a pixel showing sphere `index` can differ from its ambient
    /// colour. `false` for every sphere of an unlit scene, at no cost.
    fn lights_sphere(&self, index: usize) -> bool;

    /// Makes `cached` the state shared by the pixels of row `row`, unless
    /// it is already.
    fn row(&self, row: u32, cached: &mut Self::Row);

    /// The colour at column `col` of `row`, showing sphere `index`; `None`
    /// for its ambient colour.
    fn shade(&self, row: &mut Self::Row, col: u32, index: usize) -> Option<Rgb888>;

    /// [`Shader::shade`] of a pixel whose ray the tracer has formed and
    /// followed to the visible sphere: `traced`, in the tracer's format
    /// `T` (the per-pixel path's). A shading in that format takes the ray
    /// and its foot on the sphere, the very values it would form from the
    /// same geometry, instead of a root, three quotients and six products
    /// of its own; one in another format forms its own.
    fn shade_along<T: Real>(
        &self,
        row: &mut Self::Row,
        col: u32,
        index: usize,
        traced: Traced<T>,
    ) -> Option<Rgb888>;

    /// The colour of column `col` of `row` showing `visible`, in the
    /// target's type.
    #[inline]
    fn color<C: Copy + From<Rgb888>, const N: usize>(
        &self,
        palette: &Palette<C, N>,
        row: &mut Self::Row,
        col: u32,
        visible: Option<usize>,
    ) -> C {
        match visible {
            Some(index) if self.lights_sphere(index) => self.lit_color(palette, row, col, index),
            _ => palette.color(visible),
        }
    }

    /// [`Shader::color`] of a pixel showing sphere `index`, which
    /// [`Shader::lights_sphere`] has said a light can reach (a lit run's
    /// pixels, asked once a run).
    #[inline]
    fn lit_color<C: Copy + From<Rgb888>, const N: usize>(
        &self,
        palette: &Palette<C, N>,
        row: &mut Self::Row,
        col: u32,
        index: usize,
    ) -> C {
        self.shade(row, col, index)
            .map_or_else(|| palette.color(Some(index)), C::from)
    }

    /// [`Shader::lit_color`] from the tracer's hit ([`Shader::shade_along`]).
    #[inline]
    fn lit_color_along<T: Real, C: Copy + From<Rgb888>, const N: usize>(
        &self,
        palette: &Palette<C, N>,
        row: &mut Self::Row,
        col: u32,
        index: usize,
        traced: Traced<T>,
    ) -> C {
        self.shade_along(row, col, index, traced)
            .map_or_else(|| palette.color(Some(index)), C::from)
    }
}

impl<S: Real, const N: usize, const L: usize> Shader for Lighting<S, N, L> {
    type Row = shade::Row<S, L>;

    const MAY_SHADE: bool = L > 0;

    #[inline]
    fn lights_sphere(&self, index: usize) -> bool {
        Lighting::lights_sphere(self, index)
    }

    fn row(&self, row: u32, cached: &mut Self::Row) {
        Lighting::row(self, row, cached);
    }

    fn shade(&self, row: &mut Self::Row, col: u32, index: usize) -> Option<Rgb888> {
        Lighting::shade(self, row, col, index, None)
    }

    #[inline]
    fn shade_along<T: Real>(
        &self,
        row: &mut Self::Row,
        col: u32,
        index: usize,
        traced: Traced<T>,
    ) -> Option<Rgb888> {
        Lighting::shade(self, row, col, index, traced.in_format())
    }
}

/// The renderer's colours in a target's colour type, converted once per
/// draw: a pixel then costs a copy, however the target converts colours.
#[derive(Debug, Clone)]
struct Palette<C, const N: usize> {
    spheres: Vec<C, N>,
    background: C,
}

impl<C: Copy, const N: usize> Palette<C, N> {
    /// The colour of what a path's `trace` returns: the background for
    /// none (or for no such sphere).
    fn color(&self, visible: Option<usize>) -> C {
        visible
            .and_then(|index| self.spheres.get(index).copied())
            .unwrap_or(self.background)
    }

    /// The same colours in the target's colour type `T`.
    fn converted<T: From<C> + Copy>(&self) -> Palette<T, N> {
        let mut spheres = Vec::new();
        for &color in &self.spheres {
            // Same capacity: the push cannot fail.
            let _ = spheres.push(T::from(color));
        }
        Palette {
            spheres,
            background: T::from(self.background),
        }
    }
}

/// A scene prepared for rendering: eye-relative, rescaled geometry and
/// quantized colours, ready to trace any pixel.
///
/// Preparing costs `O(N)` (and, on the per-pixel path, the analysis that
/// bounds each sphere's footprint); tracing a pixel costs `O(N)` at most
/// and no memory: frames stream straight to the display.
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
pub struct Renderer<S, const N: usize, const L: usize = 0, H = S> {
    size: Size,
    /// `Ia·ρa` of each sphere and the background, quantized.
    palette: Palette<Rgb888, N>,
    path: Path<S, N>,
    /// The lights, prepared in the shading format `H` (nothing for a
    /// scene that is not lit).
    lighting: Lighting<H, N, L>,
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

/// Why [`Renderer::try_spans_shaded`] makes no renderer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ShadedRefusal {
    /// The span path refuses the scene in its format.
    Spans(SpanRefusal),
    /// The shading format cannot hold a value of the scene: the error
    /// [`Scene::to_format`] gives.
    Shading(crate::SceneError),
}

impl core::fmt::Display for ShadedRefusal {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Spans(reason) => write!(f, "the span path refuses the scene: {reason}"),
            Self::Shading(error) => write!(f, "the shading format refuses the scene: {error}"),
        }
    }
}

impl core::error::Error for ShadedRefusal {}

#[derive(Debug, Clone)]
enum Path<S, const N: usize> {
    Spans(Spans<N>),
    // Without the feature `per-pixel`, never made (see `PerPixelBuilt`).
    #[cfg_attr(not(feature = "per-pixel"), allow(dead_code))]
    PerPixel(PerPixel<S, N>, SpanRefusal, PerPixelBuilt),
}

/// What the per-pixel variants ([`Path`], [`Colors`]) hold besides their
/// state: nothing with the feature `per-pixel`, and without it a field
/// with no values, so that no such variant can exist. Each arm on one
/// starts with [`PerPixelBuilt::reached`], which tells the compiler so: it
/// drops the arm, and links none of the path's code, with no `cfg` at
/// each match.
#[derive(Debug, Clone, Copy)]
struct PerPixelBuilt(#[cfg(not(feature = "per-pixel"))] core::convert::Infallible);

impl PerPixelBuilt {
    /// Nothing with the feature `per-pixel`. Without it there is no value
    /// to call it on, so a call is unreachable, and so is the code after
    /// it (the compiler does not infer that from the variant alone).
    #[inline(always)]
    fn reached(&self) {
        #[cfg(not(feature = "per-pixel"))]
        match self.0 {}
    }
}

impl<S: Real, const N: usize, const L: usize> Renderer<S, N, L> {
    /// Prepares `scene` for rendering, on the span path where it applies
    /// ([`RenderPath`]), else on the per-pixel path, with its lights where
    /// it is lit (shaded in `S`, as everything else). Needs the feature
    /// `per-pixel` (a default one); without it, [`Renderer::try_spans`] is
    /// the constructor.
    #[cfg(feature = "per-pixel")]
    pub fn new(scene: &Scene<S, N, L>) -> Self {
        let mut renderer = Self::on_path(scene, Self::path_of(scene));
        renderer.lighting.light(scene);
        renderer
    }

    /// Prepares `scene` on the span path, or returns why that path refuses
    /// it: the constructor of a build without the feature `per-pixel`,
    /// which then links none of the per-pixel path (a firmware whose scene
    /// and format are fixed at build time knows that the span path takes
    /// them). Where it succeeds, the renderer is the one
    /// [`Renderer::new`] makes.
    ///
    /// ```
    /// use fixed::types::{I16F16, I32F32};
    /// use fixray::{Camera, RenderPath, Renderer, Scene, SpanRefusal, Sphere, Vec3};
    ///
    /// let mut scene = Scene::<f64, 2>::new(Camera::lecture(4, 4)?, [1.0; 3], [0.0; 3])?;
    /// scene.push(Sphere::new(Vec3::new(0.0, 0.0, 3.0), 2.0, [1.0, 0.0, 0.0])?)?;
    /// let narrow = scene.to_format::<I16F16, 2>()?;
    /// assert_eq!(Renderer::try_spans(&narrow)?.path(), RenderPath::Spans);
    /// // 64-bit fixed point is beyond the span path's integers.
    /// let wide = scene.to_format::<I32F32, 2>()?;
    /// assert_eq!(Renderer::try_spans(&wide).err(), Some(SpanRefusal::NotNarrowFixedPoint));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn try_spans(scene: &Scene<S, N, L>) -> Result<Self, SpanRefusal> {
        let spans = Spans::for_scene(scene, S::FORMAT)?;
        // Lit inside the `Ok` rather than in a local moved into one: on a
        // Cortex-M0 that was 128 B more of the lit bench's setup stack.
        let mut prepared = Ok(Self::on_path(scene, Path::Spans(spans)));
        if let Ok(renderer) = &mut prepared {
            renderer.lighting.light(scene);
        }
        prepared
    }
}

impl<S: Real, const N: usize, const L: usize, H: Real> Renderer<S, N, L, H> {
    /// [`Renderer::new`], with the lit pixels shaded in the format `H`
    /// instead of `S`: the visible sphere is `S`'s (exactly, on the span
    /// path), its colour the shading of `scene`'s values, converted from
    /// `S` into `H`, in `H`'s arithmetic. On a core with a floating-point
    /// unit, `f32` (or on a host `f64`) shading costs a fraction of
    /// fixed-point shading. [`crate::Analysis::shaded`] bounds its colour
    /// error, the rounding of the inputs into `S` and then `H` included.
    /// Returns the conversion's error if `H` cannot hold a value of
    /// `scene` (never for `f32` or `f64` from a fixed-point format).
    ///
    /// ```
    /// use fixed::types::I16F16;
    /// use fixray::{Camera, Light, RenderPath, Renderer, Scene, Sphere, Vec3};
    ///
    /// let mut scene = Scene::<f64, 2, 1>::new(Camera::lecture(8, 8)?, [0.2; 3], [0.0; 3])?;
    /// scene.push(Sphere::new(Vec3::new(0.0, 0.0, 3.0), 2.0, [0.5; 3])?.with_diffuse([0.5; 3])?)?;
    /// scene.push_light(Light::new(Vec3::new(2.0, -3.0, 0.0), [1.0; 3])?)?;
    /// let narrow = scene.to_format::<I16F16, 2>()?;
    /// let renderer = Renderer::<I16F16, 2, 1, f32>::shaded(&narrow)?;
    /// assert_eq!(renderer.path(), RenderPath::Spans);
    /// assert!(renderer.is_lit());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    #[cfg(feature = "per-pixel")]
    pub fn shaded(scene: &Scene<S, N, L>) -> Result<Self, crate::SceneError> {
        let mut renderer = Self::on_path(scene, Self::path_of(scene));
        renderer.lighting.light_converted(scene)?;
        Ok(renderer)
    }

    /// [`Renderer::try_spans`], with the lit pixels shaded in `H`, as
    /// [`Renderer::shaded`]: the constructor of a build without the
    /// feature `per-pixel` that shades in another format.
    pub fn try_spans_shaded(scene: &Scene<S, N, L>) -> Result<Self, ShadedRefusal> {
        let spans = Spans::for_scene(scene, S::FORMAT).map_err(ShadedRefusal::Spans)?;
        let mut renderer = Self::on_path(scene, Path::Spans(spans));
        renderer
            .lighting
            .light_converted(scene)
            .map_err(ShadedRefusal::Shading)?;
        Ok(renderer)
    }

    /// The path [`Renderer::new`] takes for `scene`.
    #[cfg(feature = "per-pixel")]
    fn path_of(scene: &Scene<S, N, L>) -> Path<S, N> {
        match Spans::for_scene(scene, S::FORMAT) {
            Ok(spans) => Path::Spans(spans),
            Err(reason) => Self::per_pixel(scene, reason),
        }
    }

    /// The renderer of `scene` on `path`, its palette, and no lights yet:
    /// each constructor then prepares them in place
    /// ([`Lighting::light`]).
    fn on_path(scene: &Scene<S, N, L>, path: Path<S, N>) -> Self {
        let mut colors = Vec::new();
        for sphere in scene.spheres() {
            // Same capacity as the scene: this push cannot fail.
            let _ = colors.push(shade(scene.ambient(), sphere.ambient()));
        }
        Self {
            size: scene.camera().size(),
            palette: Palette {
                spheres: colors,
                background: quantize_rgb(scene.background()),
            },
            path,
            lighting: Lighting::none(),
        }
    }

    /// The per-pixel path of `scene`, which the span path refuses for
    /// `reason`. The format's hit test errs only within the analysis'
    /// silhouette bound of a silhouette: beyond it, a sphere's footprint
    /// skips the test ([`per_pixel::Footprint`]). Out of line, so that the
    /// analysis' stack is not part of a span-path renderer's setup.
    #[cfg(feature = "per-pixel")]
    #[inline(never)]
    fn per_pixel(scene: &Scene<S, N, L>, reason: SpanRefusal) -> Path<S, N> {
        let path = RenderPath::PerPixel { reason };
        let bound = crate::Analysis::silhouette_bound(scene, S::FORMAT, path);
        let mut per_pixel = PerPixel::new(scene);
        per_pixel.cull(scene, bound);
        Path::PerPixel(per_pixel, reason, PerPixelBuilt())
    }

    /// Which path renders the pixels.
    pub const fn path(&self) -> RenderPath {
        match self.path {
            Path::Spans(_) => RenderPath::Spans,
            Path::PerPixel(_, reason, _) => RenderPath::PerPixel { reason },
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
            Path::Spans(spans) => Tracer::trace(spans, row, col),
            Path::PerPixel(per_pixel, _, built) => {
                built.reached();
                Tracer::trace(per_pixel, row, col)
            }
        }
    }

    /// The colour at (`row`, `col`): the visible sphere's ambient colour,
    /// or its shaded colour where the scene is lit ([`Scene`]'s model).
    pub fn color(&self, row: u32, col: u32) -> Rgb888 {
        let visible = self.trace(row, col);
        let mut rays = Default::default();
        self.lighting.row(row, &mut rays);
        self.lighting.color(&self.palette, &mut rays, col, visible)
    }

    /// Whether any pixel can be shaded ([`Scene::is_lit`]).
    pub fn is_lit(&self) -> bool {
        (0..self.palette.spheres.len()).any(|index| self.lighting.lights_sphere(index))
    }

    /// The quantized ambient colour of sphere `index` (the background if
    /// there is no such sphere).
    pub fn sphere_color(&self, index: usize) -> Rgb888 {
        self.palette.color(Some(index))
    }

    /// The quantized background colour.
    pub const fn background(&self) -> Rgb888 {
        self.palette.background
    }

    /// The colours of `area` (clipped to the image), row-major, computed
    /// lazily: iterating holds one row's state at most, whatever the
    /// resolution.
    pub fn colors(&self, area: &Rectangle) -> impl Iterator<Item = Rgb888> + '_ {
        let clipped = self.clip(area);
        let palette = self.palette.clone();
        let lighting = &self.lighting;
        match &self.path {
            Path::Spans(spans) => Colors::Spans(spans.pixels(palette, lighting, &clipped)),
            Path::PerPixel(per_pixel, _, built) => {
                built.reached();
                Colors::PerPixel(per_pixel.pixels(palette, lighting, &clipped), *built)
            }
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
    ///
    /// On the span path each call first finds every sphere's row range (a
    /// few exact tests a sphere), so a frame split into thin bands costs
    /// more than one drawn whole: `cargo bench --features baselines --
    /// spans/bands` draws the bench frame whole, in 8-row bands and row by
    /// row (on our host about 1.3× and 3.7× the whole frame's time). Draw
    /// bands as tall as the buffer allows.
    pub fn draw_area<D>(&self, target: &mut D, area: &Rectangle) -> Result<(), D::Error>
    where
        D: DrawTarget,
        D::Color: From<Rgb888>,
    {
        let clipped = self.clip(area);
        match &self.path {
            Path::Spans(spans) => self.fill(target, &clipped, spans),
            Path::PerPixel(per_pixel, _, built) => {
                built.reached();
                self.fill(target, &clipped, per_pixel)
            }
        }
    }

    /// Streams one path's pixels of the clipped `area`. One instance per
    /// path, out of line, so that a frame's stack holds only its own
    /// path's state (a row's spans are the larger).
    #[inline(never)]
    fn fill<D, P>(&self, target: &mut D, area: &Rectangle, path: &P) -> Result<(), D::Error>
    where
        D: DrawTarget,
        D::Color: From<Rgb888>,
        P: Tracer<N>,
    {
        let palette = self.palette.converted::<D::Color>();
        // Built in the call's argument, not in a `let` first: on thumbv6m
        // the local was a second copy of the span path's pixels (their row
        // ranges and walk), 272 B more draw stack for auto.
        target.fill_contiguous(area, path.pixels(palette, &self.lighting, area))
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

/// The colours of an area on either path ([`Renderer::colors`]).
// No heap to box the span state in; the draw functions, which run on
// microcontrollers, use each path's iterator directly instead.
#[allow(clippy::large_enum_variant)]
enum Colors<'a, S: Real + 'a, const N: usize, const L: usize, H: Real + 'a> {
    Spans(<Spans<N> as Tracer<N>>::Pixels<'a, Rgb888, Lighting<H, N, L>>),
    PerPixel(
        <PerPixel<S, N> as Tracer<N>>::Pixels<'a, Rgb888, Lighting<H, N, L>>,
        PerPixelBuilt,
    ),
}

impl<S: Real, const N: usize, const L: usize, H: Real> Iterator for Colors<'_, S, N, L, H> {
    type Item = Rgb888;

    fn next(&mut self) -> Option<Rgb888> {
        match self {
            Self::Spans(colors) => colors.next(),
            Self::PerPixel(colors, built) => {
                built.reached();
                colors.next()
            }
        }
    }

    /// The path's own `fold`, chosen once (the span path copies its runs
    /// in a loop).
    fn fold<B, F: FnMut(B, Rgb888) -> B>(self, init: B, f: F) -> B {
        match self {
            Self::Spans(colors) => colors.fold(init, f),
            Self::PerPixel(colors, built) => {
                built.reached();
                colors.fold(init, f)
            }
        }
    }
}

/// The renderer that tests of path-agnostic parts draw with:
/// [`Renderer::new`], or in a build without the feature `per-pixel` the
/// span path's, which the test's scene must then take (a refusal fails the
/// test, naming it).
#[cfg(test)]
pub(crate) fn test_renderer<S: Real, const N: usize, const L: usize>(
    scene: &Scene<S, N, L>,
) -> Renderer<S, N, L> {
    #[cfg(feature = "per-pixel")]
    return Renderer::new(scene);
    #[cfg(not(feature = "per-pixel"))]
    Renderer::try_spans(scene)
        .unwrap_or_else(|refusal| panic!("a span-only build, and the span path refuses: {refusal}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Camera, Sphere, Vec3};
    use embedded_graphics::mock_display::MockDisplay;
    use embedded_graphics::pixelcolor::{Gray8, Rgb565, RgbColor};
    #[cfg(feature = "per-pixel")]
    use fixed::types::I32F32;
    use fixed::types::{I8F8, I16F16};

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
        test_renderer(s).draw(&mut display).unwrap();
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
        pattern(&scene::<I16F16>(6, 6, &spheres)).assert_pattern(&expected);
        pattern(&scene::<I8F8>(6, 6, &spheres)).assert_pattern(&expected);
        // The per-pixel path's formats.
        #[cfg(feature = "per-pixel")]
        {
            pattern(&scene::<f64>(6, 6, &spheres)).assert_pattern(&expected);
            pattern(&scene::<f32>(6, 6, &spheres)).assert_pattern(&expected);
            pattern(&scene::<I32F32>(6, 6, &spheres)).assert_pattern(&expected);
        }
    }

    /// `try_spans` is `new` where the span path takes the scene (the same
    /// frame, pixel for pixel), and where it refuses, the reason `new`'s
    /// per-pixel renderer reports: one decision, `Spans::for_scene`.
    #[cfg(feature = "per-pixel")]
    #[test]
    fn try_spans_is_new_on_the_span_path_and_names_its_refusal() {
        let spheres = [([0.5, 0.0, 3.0], 1.0, RED), ([-0.5, 0.0, 2.0], 1.0, GREEN)];
        let narrow = scene::<I16F16>(9, 7, &spheres);
        let spans = Renderer::try_spans(&narrow).unwrap();
        assert_eq!(spans.path(), RenderPath::Spans);
        let all = Rectangle::new(Point::zero(), Size::new(9, 7));
        assert!(spans.colors(&all).eq(Renderer::new(&narrow).colors(&all)));
        assert!(spans.colors(&all).any(|c| c != Rgb888::BLACK));
        let inside = scene::<I16F16>(4, 4, &[([0.0, 0.0, -1.0], 0.5, RED)]);
        for refused in [
            (
                Renderer::try_spans(&inside).err(),
                Renderer::new(&inside).path(),
            ),
            (
                Renderer::try_spans(&scene::<f32>(4, 4, &spheres)).err(),
                Renderer::new(&scene::<f32>(4, 4, &spheres)).path(),
            ),
        ] {
            let (Some(reason), RenderPath::PerPixel { reason: expected }) = refused else {
                panic!("expected a refusal and a per-pixel renderer, got {refused:?}");
            };
            assert_eq!(reason, expected);
        }
    }

    #[test]
    fn identical_spheres_first_wins() {
        let spheres = [([0.0, 0.0, 3.0], 1.0, RED), ([0.0, 0.0, 3.0], 1.0, GREEN)];
        let r = test_renderer(&scene::<I16F16>(5, 5, &spheres));
        assert_eq!(r.trace(2, 2), Some(0));
    }

    #[test]
    fn sphere_behind_the_eye_is_invisible_and_inside_shows_everywhere() {
        let behind = test_renderer(&scene::<I16F16>(4, 4, &[([0.0, 0.0, -5.0], 1.0, RED)]));
        assert!((0..4).all(|y| (0..4).all(|x| behind.trace(y, x).is_none())));
        // The eye inside a sphere: the per-pixel path's (the span path
        // refuses it).
        #[cfg(feature = "per-pixel")]
        {
            let inside = Renderer::new(&scene::<I16F16>(4, 4, &[([0.0, 0.0, -1.0], 0.5, RED)]));
            assert!((0..4).all(|y| (0..4).all(|x| inside.trace(y, x) == Some(0))));
        }
    }

    #[test]
    fn folded_colours_are_the_iterated_ones() {
        let spheres = [
            ([0.0, 0.0, 3.0], 1.0, RED),
            ([0.6, 0.3, 4.0], 1.2, GREEN),
            ([-0.8, -0.5, 2.5], 0.4, [0.2, 0.4, 0.9]),
        ];
        let unlit = scene::<I16F16>(23, 17, &spheres);
        let mut lit =
            Scene::<f64, 8, 2>::new(Camera::lecture(23, 17).unwrap(), [0.2; 3], [0.0; 3]).unwrap();
        for &(c, r, rho) in &spheres {
            let sphere = Sphere::new(Vec3::new(c[0], c[1], c[2]), r, rho).unwrap();
            lit.push(sphere.with_diffuse(rho).unwrap()).unwrap();
        }
        lit.push_light(crate::Light::new(Vec3::new(3.0, -2.0, 0.5), [0.8; 3]).unwrap())
            .unwrap();
        let lit = lit.to_format::<I16F16, 8>().unwrap();
        let areas = [
            Rectangle::new(Point::zero(), Size::new(23, 17)),
            Rectangle::new(Point::new(0, 5), Size::new(23, 3)),
            Rectangle::new(Point::new(4, 2), Size::new(9, 11)),
            Rectangle::new(Point::new(20, 15), Size::new(10, 10)),
            Rectangle::new(Point::new(3, 3), Size::zero()),
        ];
        fn folds_as_it_iterates<S: Real, const N: usize, const L: usize>(
            renderer: &Renderer<S, N, L>,
            areas: &[Rectangle],
        ) {
            for area in areas {
                // A `for` loop calls `next`.
                let mut iterated = std::vec::Vec::new();
                for color in renderer.colors(area) {
                    iterated.push(color);
                }
                let folded = renderer
                    .colors(area)
                    .fold(std::vec::Vec::new(), |mut v, c| {
                        v.push(c);
                        v
                    });
                assert_eq!(iterated, folded, "{area:?}");
            }
        }
        folds_as_it_iterates(&test_renderer(&unlit), &areas);
        folds_as_it_iterates(&test_renderer(&lit), &areas);
        // The lit scene's runs include shaded ones, which fold one by one.
        assert!(test_renderer(&lit).is_lit());
    }

    #[test]
    fn bands_tile_the_frame_without_overdraw() {
        let spheres = [([0.5, 0.0, 3.0], 1.0, RED), ([-0.5, 0.0, 2.0], 1.0, GREEN)];
        let s = scene::<I16F16>(6, 6, &spheres);
        let r = test_renderer(&s);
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
        test_renderer(&s).draw(&mut rgb565).unwrap();
        rgb565.assert_pattern(&["KKK", "KRK", "KKK"]);
        let mut gray = MockDisplay::<Gray8>::new();
        test_renderer(&s).draw(&mut gray).unwrap();
        assert_eq!(
            gray.get_pixel(Point::new(1, 1)),
            Some(Gray8::from(Rgb888::RED))
        );
        let mut mono = MockDisplay::<BinaryColor>::new();
        test_renderer(&scene::<I16F16>(4, 4, &[([0.0, 0.0, 3.0], 3.0, [1.0; 3])]))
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
