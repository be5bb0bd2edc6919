//! Host measurements: render into a target that hashes every pixel and
//! stores none, so that the timing is the tracer's and not a buffer's.

use std::convert::Infallible;
use std::hint::black_box;
use std::mem::size_of;

use embedded_graphics::pixelcolor::{Rgb565, Rgb888};
use embedded_graphics::prelude::*;
use embedded_graphics::primitives::Rectangle;
use fixray::baseline::{lit_f32, lit_f64, textbook_f32, textbook_f64, textbook_q16};
use fixray::{FileScene, FrameChecksum, Real, Renderer, SCENE_FILE_CAPACITY, SCENE_FILE_LIGHTS};

/// 32-bit FNV-1a over Rgb565 raw values, two little-endian bytes each, in
/// the order the pixels arrive: the firmware's and `render --checksum`'s
/// checksum, so that host and MCU renders can be compared by one number.
#[derive(Debug)]
pub struct HashTarget {
    size: Size,
    sum: FrameChecksum,
}

impl HashTarget {
    /// A target of `size` with an empty hash.
    pub fn new(size: Size) -> Self {
        Self {
            size,
            sum: FrameChecksum::new(),
        }
    }

    /// The checksum and the number of pixels hashed.
    pub fn finish(&self) -> (u32, u64) {
        (self.sum.value(), self.sum.pixels())
    }
}

impl OriginDimensions for HashTarget {
    fn size(&self) -> Size {
        self.size
    }
}

impl DrawTarget for HashTarget {
    type Color = Rgb565;
    type Error = Infallible;

    fn draw_iter<I>(&mut self, pixels: I) -> Result<(), Self::Error>
    where
        I: IntoIterator<Item = Pixel<Self::Color>>,
    {
        for Pixel(_, color) in pixels {
            self.sum.push(color);
        }
        Ok(())
    }

    /// Every caller here fills the whole frame row-major, so the colours
    /// arrive in checksum order; skipping the per-pixel `Point` keeps the
    /// target's share of the timing small.
    fn fill_contiguous<I>(&mut self, _area: &Rectangle, colors: I) -> Result<(), Self::Error>
    where
        I: IntoIterator<Item = Self::Color>,
    {
        for color in colors {
            self.sum.push(color);
        }
        Ok(())
    }
}

/// A target that keeps the frame as Rgb888, row-major: for the accuracy of
/// the baselines, which report colours, not sphere indices.
#[derive(Debug)]
pub struct BufferTarget {
    size: Size,
    /// The pixels, row-major.
    pub pixels: Vec<Rgb888>,
}

impl BufferTarget {
    /// A black frame of `size`.
    pub fn new(size: Size) -> Self {
        let count = size.width as usize * size.height as usize;
        Self {
            size,
            pixels: vec![Rgb888::BLACK; count],
        }
    }
}

impl OriginDimensions for BufferTarget {
    fn size(&self) -> Size {
        self.size
    }
}

impl DrawTarget for BufferTarget {
    type Color = Rgb888;
    type Error = Infallible;

    fn draw_iter<I>(&mut self, pixels: I) -> Result<(), Self::Error>
    where
        I: IntoIterator<Item = Pixel<Self::Color>>,
    {
        let (w, h) = (self.size.width as i32, self.size.height as i32);
        for Pixel(p, color) in pixels {
            if (0..w).contains(&p.x) && (0..h).contains(&p.y) {
                let index = p.y as usize * w as usize + p.x as usize;
                if let Some(slot) = self.pixels.get_mut(index) {
                    *slot = color;
                }
            }
        }
        Ok(())
    }
}

/// The shortest timing: each timing repeats the frame for at least this
/// much CPU time. A 128² frame takes well under a millisecond, where the
/// timer's own cost and a cold cache are a part of the figure.
pub const MIN_TIMING_NS: f64 = 20e6;

/// The median of `runs` (at least one) timings of `frame`, in nanoseconds
/// per frame, and the checksum of the last frame (see [`paired_frame_ns`]
/// for a time against another's).
///
/// A first, untimed frame warms the caches and gives the batch: each
/// timing runs the frame enough times to last [`MIN_TIMING_NS`] and
/// divides by them.
///
/// The time is the thread's CPU time, not wall time: the machine is shared
/// (two cores, other builds running), and time spent descheduled would
/// otherwise land in whichever measurement it interrupted.
pub fn median_frame_ns(runs: usize, frame: impl FnMut() -> (u32, u64)) -> (f64, u32) {
    let mut timer = Batched::new(frame);
    let mut times: Vec<f64> = (0..runs.max(1)).map(|_| timer.time()).collect();
    (median(&mut times), timer.checksum)
}

/// A frame timed against an anchor's on the same scene.
pub struct Paired {
    /// The frame's median time, nanoseconds.
    pub frame_ns: f64,
    /// The anchor's median time, nanoseconds.
    pub anchor_ns: f64,
    /// The median over the runs of the frame's time over the anchor's,
    /// each pair timed back to back.
    pub ratio: f64,
    /// The checksum of the frame's last run.
    pub checksum: u32,
}

/// `frame` timed against `anchor` in `runs` (at least one) pairs of
/// timings, one right after the other, as [`median_frame_ns`] times each.
/// The machine is shared and its speed drifts over seconds: four report
/// runs of one day timed `textbook_f64` on the bench at 25.3, 42.8, 48.3
/// and 40.4 ns/px (the last with batches), each a median over seconds
/// apart from the formats'. A ratio of two such medians carries the drift;
/// the median of ratios of timings taken back to back cancels the part of
/// it slower than a pair (two runs after this change: `i16f16` on `fine`
/// 0.15 and 0.15, but `i32f32` on `far` 5.41 and 7.81).
pub fn paired_frame_ns(
    runs: usize,
    anchor: &mut dyn FnMut() -> (u32, u64),
    frame: impl FnMut() -> (u32, u64),
) -> Paired {
    let mut anchor = Batched::new(anchor);
    let mut timer = Batched::new(frame);
    let (mut times, mut bases, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..runs.max(1) {
        let base = anchor.time();
        let t = timer.time();
        times.push(t);
        bases.push(base);
        ratios.push(t / base);
    }
    Paired {
        frame_ns: median(&mut times),
        anchor_ns: median(&mut bases),
        ratio: median(&mut ratios),
        checksum: timer.checksum,
    }
}

/// A frame, repeated in batches of at least [`MIN_TIMING_NS`].
struct Batched<F> {
    frame: F,
    batch: u32,
    checksum: u32,
}

impl<F: FnMut() -> (u32, u64)> Batched<F> {
    /// Runs `frame` once, untimed but for the batch size.
    fn new(mut frame: F) -> Self {
        let start = cpu_time::ThreadTime::now();
        let (checksum, _) = black_box(frame());
        let once_ns = start.elapsed().as_secs_f64() * 1e9;
        // At least one frame; at most a million (a frame of 20 ns).
        let batch = (MIN_TIMING_NS / once_ns.max(1.0)).ceil().clamp(1.0, 1e6) as u32;
        Self {
            frame,
            batch,
            checksum,
        }
    }

    /// One timing: the batch's CPU time over its frames, nanoseconds.
    fn time(&mut self) -> f64 {
        let start = cpu_time::ThreadTime::now();
        for _ in 0..self.batch {
            self.checksum = black_box((self.frame)()).0;
        }
        start.elapsed().as_secs_f64() * 1e9 / f64::from(self.batch)
    }
}

/// The median of `values` (NaN if empty), sorting them.
pub fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    values.get(values.len() / 2).copied().unwrap_or(f64::NAN)
}

/// One frame of `scene` in format `S`: prepare the renderer and stream
/// every pixel into a [`HashTarget`]. Preparation is `O(N)` and included,
/// as it is in the baselines, which set up their values per call.
pub fn render_frame<S: Real>(
    scene: &fixray::Scene<S, SCENE_FILE_CAPACITY, SCENE_FILE_LIGHTS>,
) -> (u32, u64) {
    let renderer = Renderer::new(black_box(scene));
    let mut target = HashTarget::new(renderer.size());
    let Ok(()) = renderer.draw(&mut target);
    target.finish()
}

/// The straightforward tracers a user would write instead.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Baseline {
    /// `fixray::baseline::textbook_f64`: the anchor of every host ratio on
    /// an unlit scene.
    TextbookF64,
    /// `fixray::baseline::textbook_f32`.
    TextbookF32,
    /// `fixray::baseline::textbook_q16`: hand-rolled Q16.16.
    TextbookQ16,
    /// `fixray::baseline::lit_f64`: the straightforward f64 lit loop, the
    /// anchor of every host ratio on a lit scene.
    LitF64,
    /// `fixray::baseline::lit_f32`.
    LitF32,
}

impl Baseline {
    /// Every ambient-only baseline, the ratio's anchor first.
    pub const ALL: [Baseline; 3] = [
        Baseline::TextbookF64,
        Baseline::TextbookF32,
        Baseline::TextbookQ16,
    ];

    /// Every lit baseline, the ratio's anchor first. There is no lit
    /// Q16.16 loop: the ambient one renders a lit scene unlit, so it would
    /// time less work than the scene asks for.
    pub const LIT: [Baseline; 2] = [Baseline::LitF64, Baseline::LitF32];

    /// The baselines that draw `scene` as its model says, the anchor
    /// first: the lit loops for a lit scene, the ambient ones otherwise.
    pub fn for_scene(scene: &FileScene) -> &'static [Baseline] {
        if scene.is_lit() {
            &Self::LIT
        } else {
            &Self::ALL
        }
    }

    /// The function's name, as in the report.
    pub const fn name(self) -> &'static str {
        match self {
            Baseline::TextbookF64 => "textbook_f64",
            Baseline::TextbookF32 => "textbook_f32",
            Baseline::TextbookQ16 => "textbook_q16",
            Baseline::LitF64 => "lit_f64",
            Baseline::LitF32 => "lit_f32",
        }
    }

    /// Draws one frame of `scene` into `target`.
    pub fn draw<D>(self, scene: &FileScene, target: &mut D) -> Result<(), D::Error>
    where
        D: DrawTarget,
        D::Color: From<Rgb888>,
    {
        match self {
            Baseline::TextbookF64 => textbook_f64(scene, target),
            Baseline::TextbookF32 => textbook_f32(scene, target),
            Baseline::TextbookQ16 => textbook_q16(scene, target),
            Baseline::LitF64 => lit_f64(scene, target),
            Baseline::LitF32 => lit_f32(scene, target),
        }
    }

    /// One frame into a [`HashTarget`].
    pub fn frame(self, scene: &FileScene) -> (u32, u64) {
        let mut target = HashTarget::new(scene.camera().size());
        let Ok(()) = self.draw(black_box(scene), &mut target);
        target.finish()
    }
}

/// Bytes of renderer state per sphere in format `S`: the stride of the
/// renderer's sphere list, measured as the growth of the renderer between
/// capacities 1 and 65 (the list is inline, so that difference is exactly
/// 64 elements, padding included).
pub fn bytes_per_sphere<S: Real>() -> usize {
    (size_of::<Renderer<S, 65>>() - size_of::<Renderer<S, 1>>()) / 64
}
