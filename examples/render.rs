//! `render SCENE.toml [--format FORMAT] [--out FILE] [--size WxH] [--compare] [--explain] [--checksum]`
//!
//! Renders a scene file in a number format, writes the image (`.png` or
//! binary `.ppm`) atomically, and prints one summary line: the format, the
//! size and the render time (with `--compare`, also the distance from the
//! f64 reference). `render --help` lists the options.
//!
//! The frame is never held: each band of rows (as many as fit 1 MiB) is
//! rendered ([`Renderer::draw_area`] into a one-band target) and handed to the
//! encoder, so that memory is one band whatever the resolution. The reported
//! time is the sum of the bands' render times, without the encoding and the
//! I/O.
//!
//! Exit status (see `shared/cli.rs`): 2 for a usage error, which includes a
//! scene file that cannot be read or is invalid and a format that cannot
//! hold the scene; 1 for a run-time failure (the image or stdout cannot be
//! written). Either way stderr gets one line, `render: ...`, and no output
//! file is left behind: the image goes to a temporary file that is renamed
//! over `--out` only once complete, so an existing file is untouched.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use clap::Parser;
use embedded_graphics::pixelcolor::{Rgb565, Rgb888, RgbColor};
use embedded_graphics::prelude::*;
use embedded_graphics::primitives::Rectangle;
use fixray::{
    Analysis, Comparison, FileScene, Format, FormatVisitor, FrameChecksum, Prepared, Real,
    Reference, RenderPath, SCENE_FILE_CAPACITY, SCENE_FILE_LIGHTS, auto_format,
    auto_format_shaded_with, smallest_accepting_format, with_format,
};

#[path = "shared/cli.rs"]
mod cli;
// The frame buffer in there is the textbook baseline's; render streams.
#[allow(dead_code)]
#[path = "shared/image_file.rs"]
mod image_file;

use cli::{Failure, Resolution};
use image_file::{Band, image_kind, write_bands};

/// Renders a fixray scene file to a PNG or PPM image and prints the format,
/// the size and the render time.
#[derive(Debug, Parser)]
#[command(name = "render", version)]
struct Options {
    /// The scene file (TOML, see the README's "Scene files").
    #[arg(value_name = "SCENE.toml")]
    scene: PathBuf,
    /// The number format: f64, f32, iNfM for a signed fixed type of 16, 32
    /// or 64 bits (i8f8, i16f16, i12f20, i32f32, …), or auto, the cheapest
    /// whose silhouette error bound is under one pixel.
    #[arg(long, value_name = "FORMAT", default_value = "auto", value_parser = parse_format)]
    format: FormatChoice,
    /// The format lit pixels are shaded in: f32 or f64 (hardware floats on
    /// a host), or same, the render format itself. Default: same for an
    /// explicit --format; f64 for auto, which then picks the cheapest
    /// format whose colours shaded in f64 are within one level.
    #[arg(long, value_name = "f32|f64|same", value_parser = parse_shading)]
    shading: Option<ShadingChoice>,
    /// The output image; its name must end in .png or .ppm (binary P6).
    #[arg(long, value_name = "FILE", default_value = "render.png")]
    out: PathBuf,
    /// Render WIDTHxHEIGHT pixels instead of the scene's resolution, with
    /// the same camera (each in 1..=16384).
    #[arg(long, value_name = "WxH")]
    size: Option<Resolution>,
    /// Also trace the f64 reference; print its distance and full metrics.
    #[arg(long)]
    compare: bool,
    /// Print why the format was chosen, or the error to expect from it.
    #[arg(long)]
    explain: bool,
    /// Print checksum=0xXXXXXXXX pixels=N: FNV-1a over the frame in Rgb565,
    /// the value the firmware prints for the same scene and format.
    #[arg(long)]
    checksum: bool,
}

/// What `auto` shades lit pixels in: the host's hardware `f64`, whose
/// arithmetic error is negligible, so that only the inputs' rounding into
/// the format limits the colour.
const AUTO_SHADING: Format = Format::F64;

/// `--format`: a format, or `None` for `auto`.
#[derive(Debug, Clone, Copy)]
struct FormatChoice(Option<Format>);

fn main() -> ExitCode {
    match cli::parse::<Options>("render") {
        Ok(options) => cli::finish("render", run(&options)),
        Err(code) => code,
    }
}

/// The whole job, top to bottom: scene, format, render and file, report.
fn run(options: &Options) -> Result<(), Failure> {
    check_output(&options.out)?;
    let mut scene = fixray::load_scene(&options.scene).map_err(Failure::usage)?;
    if let Some(Resolution { width, height }) = options.size {
        scene = scene
            .with_size(width, height)
            .map_err(|e| Failure::usage(format_args!("--size {width}x{height}: {e}")))?;
    }
    // `auto` checks each candidate once and keeps the verdicts for
    // `--explain`; the chosen format is then analysed and prepared once,
    // in the render, whose analysis the report reuses.
    let mut candidates = Vec::new();
    // `None`: in the render format itself.
    let shading = match (options.format.0, options.shading) {
        (_, Some(ShadingChoice(shading))) => shading,
        (None, None) => Some(AUTO_SHADING),
        (Some(_), None) => None,
    };
    let format = match options.format.0 {
        Some(format) => check_accepts(&scene, format).map_err(Failure::Usage)?,
        None => auto_format_shaded_with(&scene, shading, |verdict| candidates.push(*verdict)),
    };
    let shading = shading.unwrap_or(format);
    let frame = with_format(
        format,
        RenderIn {
            scene: &scene,
            shading,
            out: &options.out,
            compare: options.compare,
            checksum: options.checksum,
        },
    )?;
    let mut report = Vec::new();
    if options.explain {
        report.extend(explain(
            &scene,
            &frame.analysis,
            options.format.0.is_none().then_some(&candidates[..]),
        ));
    }
    let size = scene.camera().size();
    let summary = format!(
        "{format}{} {}x{} rendered in {:.1} ms to {}",
        shaded_in(&frame.analysis, scene.is_lit()),
        size.width,
        size.height,
        frame.elapsed.as_secs_f64() * 1e3,
        options.out.display(),
    );
    match &frame.comparison {
        Some(comparison) => {
            report.push(format!("{summary}: {comparison}"));
            report.extend(metrics(comparison, &frame.analysis));
        }
        None => report.push(summary),
    }
    if let Some(checksum) = frame.checksum {
        let pixels = u64::from(size.width) * u64::from(size.height);
        report.push(format!("checksum=0x{checksum:08x} pixels={pixels}"));
    }
    print(&report)
}

/// `--shading`: `f32` or `f64`, or `None` for `same`.
#[derive(Debug, Clone, Copy)]
struct ShadingChoice(Option<Format>);

/// `--shading`'s value.
fn parse_shading(text: &str) -> Result<ShadingChoice, String> {
    match text {
        "same" => Ok(ShadingChoice(None)),
        "f32" => Ok(ShadingChoice(Some(Format::F32))),
        "f64" => Ok(ShadingChoice(Some(Format::F64))),
        _ => Err("lit pixels are shaded in f32, f64 or same (the render format)".into()),
    }
}

/// `--format`'s value.
fn parse_format(text: &str) -> Result<FormatChoice, String> {
    if text == "auto" {
        return Ok(FormatChoice(None));
    }
    text.parse()
        .map(|format| FormatChoice(Some(format)))
        .map_err(|e| format!("unknown format: {e}, or auto"))
}

/// Refuses an `--out` whose name does not end in `.png` or `.ppm` (a path
/// need not be UTF-8, so clap leaves this check to us).
fn check_output(path: &Path) -> Result<(), Failure> {
    match image_kind(path) {
        Some(_) => Ok(()),
        None => Err(Failure::usage(format_args!(
            "--out {}: the file name must end in .png or .ppm",
            path.display()
        ))),
    }
}

/// Refuses an explicitly chosen format that cannot represent the scene,
/// naming the value and the smallest format that can.
fn check_accepts(scene: &FileScene, format: Format) -> Result<Format, String> {
    match scene.check_format(format) {
        Ok(()) => Ok(format),
        Err(refusal) => Err(format!(
            "{refusal}; the smallest format that accepts this scene is {}",
            smallest_accepting_format(scene)
        )),
    }
}

/// Why the analysed format is used: for `auto` (`candidates`, the
/// verdicts `auto` made), every cheaper candidate's verdict; for an
/// explicit format (`None`), its expected silhouette (and, for a lit scene,
/// colour) error.
fn explain(scene: &FileScene, analysis: &Analysis, candidates: Option<&[Analysis]>) -> Vec<String> {
    let format = analysis.format;
    let lit = scene.is_lit();
    let shaded = shaded_in(analysis, lit);
    let Some(candidates) = candidates else {
        let mut lines = vec![format!(
            "format {format}{shaded} (explicit, {}): silhouette error {}",
            path_name(analysis.path),
            bounds(analysis, lit)
        )];
        if analysis.accepted() && !analysis.correct() {
            let what = if analysis.silhouette_bound < 1.0 {
                "the colour bound is not under one level: expect lit pixels off by up to that much"
            } else {
                "the bound is not under one pixel: expect wrong pixels up to that far from silhouettes"
            };
            lines.push(format!("  {what}; auto would pick {}", auto_format(scene)));
        }
        return lines;
    };
    let criterion = if lit {
        "silhouette error bound is under 1 px and lit colour error bound under 1 level"
    } else {
        "silhouette error bound is under 1 px"
    };
    let mut lines = vec![format!(
        "format auto -> {format}{shaded}: the cheapest format whose {criterion} ({}), on the {}",
        bounds(analysis, lit),
        path_name(analysis.path)
    )];
    for verdict in candidates.iter().take_while(|v| v.format != format) {
        let candidate = verdict.format;
        lines.push(match verdict.refusal {
            Some(refusal) => format!("  {candidate}: refused: {refusal}"),
            // Correct, but auto prefers the exact span path.
            None if verdict.correct() => format!(
                "  {candidate}: {}, but on the per-pixel path",
                bounds(verdict, lit)
            ),
            None if verdict.silhouette_bound < 1.0 => format!(
                "  {candidate}: {}, colour not under 1 level",
                bounds(verdict, lit)
            ),
            None => format!("  {candidate}: {}, not under 1 px", bounds(verdict, lit)),
        });
    }
    lines
}

/// `" shaded in F"` where a lit scene's pixels are shaded in another
/// format `F` than the analysed one, for the summary and `--explain`.
fn shaded_in(analysis: &Analysis, lit: bool) -> String {
    if lit && analysis.shading != analysis.format {
        format!(" shaded in {}", analysis.shading)
    } else {
        String::new()
    }
}

/// The bounds of an analysis: the silhouette's, and the lit colour's for
/// a lit scene.
fn bounds(analysis: &Analysis, lit: bool) -> String {
    let silhouette = format!("bound {} px", bound(analysis.silhouette_bound));
    if lit {
        format!(
            "{silhouette}, colour bound {} levels",
            bound(analysis.color_bound)
        )
    } else {
        silhouette
    }
}

/// A bound in pixels, readable at every magnitude.
fn bound(px: f64) -> String {
    if px >= f64::MAX {
        "unbounded".to_owned()
    } else {
        format!("{px:.3e}")
    }
}

/// The full metrics of `--compare`.
fn metrics(c: &Comparison, analysis: &Analysis) -> Vec<String> {
    let psnr = c.psnr();
    vec![
        format!("pixels                      {}", c.pixels),
        format!("wrong sphere, interior      {}", c.interior_mismatches),
        format!("wrong sphere, silhouette    {}", c.silhouette_mismatches),
        format!(
            "farthest from a silhouette  {} px",
            c.max_silhouette_distance
        ),
        format!(
            "silhouette error bound      {} px",
            bound(analysis.silhouette_bound)
        ),
        format!(
            "lit colour error bound      {} levels",
            bound(analysis.color_bound)
        ),
        format!("largest channel error       {}", c.max_channel_error),
        if psnr.is_finite() {
            format!("PSNR                        {psnr:.2} dB")
        } else {
            "PSNR                        inf dB".to_owned()
        },
    ]
}

/// How `--explain` names a render path, with why the span path does not
/// apply.
fn path_name(path: RenderPath) -> String {
    match path {
        RenderPath::Spans => "exact span path".into(),
        RenderPath::PerPixel { reason } => format!("per-pixel path, as {reason}"),
    }
}

/// Prints report lines to stdout; a closed pipe is a run-time failure, not
/// a panic (the image is complete by then).
fn print(lines: &[String]) -> Result<(), Failure> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    lines
        .iter()
        .try_for_each(|line| writeln!(out, "{line}"))
        .and_then(|()| out.flush())
        .map_err(|e| Failure::runtime(format_args!("stdout: {e}")))
}

/// A band of the frame's rows as a draw target over its RGB bytes: what
/// `draw_area` draws of the band lands in it, and anything else is dropped.
struct BandTarget<'a> {
    bytes: &'a mut [u8],
    area: Rectangle,
}

impl<'a> BandTarget<'a> {
    fn new(bytes: &'a mut [u8], band: Band) -> Self {
        // 3 bytes a pixel; the frame is at most 16384 wide.
        let width = u32::try_from(bytes.len() / 3 / band.rows.max(1) as usize).unwrap_or(u32::MAX);
        let area = Rectangle::new(
            Point::zero() + Size::new(0, band.top),
            Size::new(width, band.rows),
        );
        Self { bytes, area }
    }
}

impl Dimensions for BandTarget<'_> {
    fn bounding_box(&self) -> Rectangle {
        self.area
    }
}

impl DrawTarget for BandTarget<'_> {
    type Color = Rgb888;
    type Error = std::convert::Infallible;

    fn draw_iter<I: IntoIterator<Item = Pixel<Rgb888>>>(
        &mut self,
        pixels: I,
    ) -> Result<(), Self::Error> {
        let width = self.area.size.width as usize;
        for Pixel(point, color) in pixels {
            if !self.area.contains(point) {
                continue;
            }
            // Inside the band: both offsets are non-negative.
            let (x, y) = (point.x as usize, (point.y - self.area.top_left.y) as usize);
            let at = 3 * (y * width + x);
            if let Some(slot) = self.bytes.get_mut(at..at + 3) {
                slot.copy_from_slice(&[color.r(), color.g(), color.b()]);
            }
        }
        Ok(())
    }

    /// The whole band, as `draw_area` sends it, is copied straight in.
    fn fill_contiguous<I>(&mut self, area: &Rectangle, colors: I) -> Result<(), Self::Error>
    where
        I: IntoIterator<Item = Rgb888>,
    {
        if *area != self.area {
            return self.draw_iter(area.points().zip(colors).map(|(p, c)| Pixel(p, c)));
        }
        // `for_each`, not a zip: the renderer's `fold` copies a run's pixels
        // in a loop of their own.
        let mut slots = self.bytes.chunks_exact_mut(3);
        colors.into_iter().for_each(|color| {
            if let Some(slot) = slots.next() {
                slot.copy_from_slice(&[color.r(), color.g(), color.b()]);
            }
        });
        Ok(())
    }
}

/// What rendering a frame to its file measured.
struct Frame {
    /// The analysis of the scene in the format, on the renderer's path.
    analysis: Analysis,
    /// The rows' render time, without encoding and I/O.
    elapsed: Duration,
    /// Against the f64 reference (`--compare`).
    comparison: Option<Comparison>,
    /// The frame checksum the firmware prints too (`--checksum`).
    checksum: Option<u32>,
}

/// Renders the scene in the visited format band by band into the output
/// file, timed, and (`compare`) compares it with the f64 reference.
struct RenderIn<'a> {
    scene: &'a FileScene,
    /// The format lit pixels are shaded in: the visited format, `f32` or
    /// `f64` (the only ones `--shading` names).
    shading: Format,
    out: &'a Path,
    compare: bool,
    checksum: bool,
}

impl FormatVisitor for RenderIn<'_> {
    type Output = Result<Frame, Failure>;

    fn visit<S: Real>(self) -> Self::Output {
        match self.shading {
            shading if shading == S::FORMAT => self.render::<S, S>(),
            Format::F32 => self.render::<S, f32>(),
            _ => self.render::<S, f64>(),
        }
    }
}

impl RenderIn<'_> {
    /// The render in `S`, its lit pixels shaded in `H`.
    fn render<S: Real, H: Real>(self) -> Result<Frame, Failure> {
        let scene = self.scene;
        // Rounding into the format can still refuse a value (a tiny radius
        // that rounds to 0): name it, and a format that holds it.
        let prepared = Prepared::<S, SCENE_FILE_CAPACITY, SCENE_FILE_LIGHTS, H>::shaded(scene)
            .map_err(|e| {
                Failure::usage(format_args!(
                    "{e} (in {}); the smallest format that accepts this scene is {}",
                    S::FORMAT,
                    smallest_accepting_format(scene)
                ))
            })?;
        let renderer = prepared.renderer();
        let size = renderer.size();
        let mut elapsed = Duration::ZERO;
        let mut checksum = self.checksum.then(FrameChecksum::new);
        write_bands(self.out, size, |band, bytes| {
            let start = Instant::now();
            let mut target = BandTarget::new(bytes, band);
            let area = target.bounding_box();
            // `draw_area` streams the path's own iterator into the band.
            let Ok(()) = renderer.draw_area(&mut target, &area);
            elapsed += start.elapsed();
            if let Some(sum) = &mut checksum {
                // Row-major, as the firmware streams it.
                for pixel in bytes.chunks_exact(3) {
                    sum.push(Rgb565::from(Rgb888::new(pixel[0], pixel[1], pixel[2])));
                }
            }
        })
        .map_err(Failure::Runtime)?;
        let comparison = self
            .compare
            .then(|| Comparison::new(&Reference::new(scene), renderer));
        Ok(Frame {
            analysis: *prepared.analysis(),
            elapsed,
            comparison,
            checksum: checksum.map(|sum| sum.value()),
        })
    }
}
