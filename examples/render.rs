//! `render SCENE.toml [--format FORMAT] [--out FILE] [--compare] [--explain] [--checksum]`
//!
//! Renders a scene file in a number format, writes the image (`.png` or
//! binary `.ppm`) atomically, and prints one summary line: the format, the
//! size, the render time and the distance from the f64 reference.
//!
//! - `--format f64|f32|iNfM|auto` (default `auto`: the cheapest format whose
//!   silhouette error bound is under one pixel).
//! - `--out FILE` (default `render.png`).
//! - `--compare` prints the full metrics against the f64 reference.
//! - `--explain` prints why the format was chosen, or its expected error.
//! - `--checksum` prints `checksum=0xXXXXXXXX pixels=N`: 32-bit FNV-1a over
//!   the frame in Rgb565, each raw value as two little-endian bytes, row-major
//!   (the firmware prints the same line for the same scene and format).
//!
//! Any bad input exits with status 2 and one line on stderr, `render: ...`,
//! and leaves no output file (an existing one is untouched).

use std::convert::Infallible;
use std::ffi::OsString;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use embedded_graphics::pixelcolor::{Rgb565, Rgb888, RgbColor};
use embedded_graphics::prelude::*;
use fixray::{
    Analysis, CANDIDATE_FORMATS, Comparison, FileScene, Format, FormatVisitor, FrameChecksum, Real,
    Reference, Renderer, SCENE_FILE_CAPACITY, auto_format, smallest_accepting_format, with_format,
};

const USAGE: &str = "usage: render SCENE.toml [--format f64|f32|iNfM|auto] [--out FILE.png|FILE.ppm] [--compare] [--explain] [--checksum]";

fn main() -> ExitCode {
    match run(std::env::args_os().skip(1).collect()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            // One line, whatever the message holds (a file name may contain a newline).
            eprintln!("render: {}", message.replace(['\n', '\r'], " "));
            ExitCode::from(2)
        }
    }
}

/// The whole job, top to bottom: options, scene, format, render, file, report.
fn run(args: Vec<OsString>) -> Result<(), String> {
    let Some(options) = Options::parse(args)? else {
        return print(&[USAGE.to_owned()]);
    };
    let scene = fixray::load_scene(&options.scene).map_err(|e| e.to_string())?;
    let format = match options.format {
        Some(format) => check_accepts(&scene, format)?,
        None => auto_format(&scene),
    };
    let mut report = Vec::new();
    if options.explain {
        report.extend(explain(&scene, format, options.format.is_none()));
    }
    let frame = with_format(format, RenderIn(&scene))?;
    write_atomically(&options.out, |file| encode(file, &options.out, &frame))?;
    report.push(format!(
        "{format} {}x{} rendered in {:.1} ms to {}: {}",
        frame.width,
        frame.height,
        frame.elapsed.as_secs_f64() * 1e3,
        options.out.display(),
        frame.comparison
    ));
    if options.compare {
        report.extend(metrics(&frame.comparison, &Analysis::new(&scene, format)));
    }
    if options.checksum {
        report.push(format!(
            "checksum=0x{:08x} pixels={}",
            frame.checksum(),
            frame.pixels()
        ));
    }
    print(&report)
}

/// The command line.
#[derive(Debug)]
struct Options {
    scene: PathBuf,
    /// `None` is `auto`.
    format: Option<Format>,
    out: PathBuf,
    compare: bool,
    explain: bool,
    checksum: bool,
}

impl Options {
    /// Parses the arguments; `Ok(None)` asks for the usage text (`--help`).
    fn parse(args: Vec<OsString>) -> Result<Option<Self>, String> {
        let mut scene = None;
        let mut format = None;
        let mut out = None;
        let (mut compare, mut explain, mut checksum) = (false, false, false);
        let mut args = args.into_iter();
        while let Some(arg) = args.next() {
            let text = arg.to_str().unwrap_or("");
            // `--format=X` is accepted as well as `--format X`.
            let (flag, inline) = match text.split_once('=') {
                Some((flag, value)) if flag.starts_with("--") => {
                    (flag, Some(OsString::from(value)))
                }
                _ => (text, None),
            };
            let mut value = |name: &str| {
                inline
                    .clone()
                    .or_else(|| args.next())
                    .ok_or_else(|| format!("{name} needs a value; {USAGE}"))
            };
            match flag {
                "-h" | "--help" => return Ok(None),
                "--format" => {
                    set_once(&mut format, "--format", parse_format(&value("--format")?)?)?
                }
                "--out" => set_once(&mut out, "--out", output_path(value("--out")?)?)?,
                "--compare" | "--explain" | "--checksum" if inline.is_some() => {
                    return Err(format!("{flag} takes no value"));
                }
                "--compare" => compare = true,
                "--explain" => explain = true,
                "--checksum" => checksum = true,
                _ if text.starts_with('-') && text != "-" => {
                    return Err(format!("unknown option {text:?}; {USAGE}"));
                }
                _ => set_once(&mut scene, "SCENE.toml", PathBuf::from(arg))?,
            }
        }
        let scene = scene.ok_or_else(|| format!("missing SCENE.toml; {USAGE}"))?;
        let out = match out {
            Some(out) => out,
            None => output_path("render.png".into())?,
        };
        Ok(Some(Self {
            scene,
            format: format.flatten(),
            out,
            compare,
            explain,
            checksum,
        }))
    }
}

/// Stores an option's value, refusing a second one.
fn set_once<T>(slot: &mut Option<T>, name: &str, value: T) -> Result<(), String> {
    match slot.replace(value) {
        None => Ok(()),
        Some(_) => Err(format!("{name} given twice; {USAGE}")),
    }
}

/// `Some(format)`, or `None` for `auto`.
fn parse_format(value: &OsString) -> Result<Option<Format>, String> {
    let text = value.to_string_lossy();
    if text == "auto" {
        return Ok(None);
    }
    text.parse()
        .map(Some)
        .map_err(|e| format!("--format {text:?}: unknown format: {e}, or auto"))
}

/// The output file: it must end in `.png` or `.ppm`.
fn output_path(value: OsString) -> Result<PathBuf, String> {
    let path = PathBuf::from(value);
    match image_kind(&path) {
        Some(_) => Ok(path),
        None => Err(format!(
            "--out {}: the file name must end in .png or .ppm",
            path.display()
        )),
    }
}

/// The image encodings `render` writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ImageKind {
    Png,
    Ppm,
}

fn image_kind(path: &Path) -> Option<ImageKind> {
    let extension = path.extension()?.to_str()?.to_ascii_lowercase();
    let has_stem = path.file_stem().is_some_and(|s| !s.is_empty());
    match extension.as_str() {
        "png" if has_stem => Some(ImageKind::Png),
        "ppm" if has_stem => Some(ImageKind::Ppm),
        _ => None,
    }
}

/// Refuses an explicitly chosen format that cannot represent the scene,
/// naming the value and the smallest format that can.
fn check_accepts(scene: &FileScene, format: Format) -> Result<Format, String> {
    match Analysis::new(scene, format).refusal {
        None => Ok(format),
        Some(refusal) => Err(format!(
            "{refusal}; the smallest format that accepts this scene is {}",
            smallest_accepting_format(scene)
        )),
    }
}

/// Why `format` is used: for `auto`, every cheaper candidate's verdict; for
/// an explicit format, its expected silhouette error.
fn explain(scene: &FileScene, format: Format, auto: bool) -> Vec<String> {
    let analysis = Analysis::new(scene, format);
    if !auto {
        let mut lines = vec![format!(
            "format {format} (explicit): silhouette error bound {} px",
            bound(analysis.silhouette_bound)
        )];
        if !analysis.correct() {
            lines.push(format!(
                "  the bound is not under one pixel: expect wrong pixels up to that far from silhouettes; auto would pick {}",
                auto_format(scene)
            ));
        }
        return lines;
    }
    let mut lines = vec![format!(
        "format auto -> {format}: the cheapest format whose silhouette error bound is under 1 px ({} px)",
        bound(analysis.silhouette_bound)
    )];
    for candidate in CANDIDATE_FORMATS
        .iter()
        .copied()
        .take_while(|&f| f != format)
    {
        let verdict = Analysis::new(scene, candidate);
        lines.push(match verdict.refusal {
            Some(refusal) => format!("  {candidate}: refused: {refusal}"),
            None => format!(
                "  {candidate}: bound {} px, not under 1 px",
                bound(verdict.silhouette_bound)
            ),
        });
    }
    lines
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
        format!("largest channel error       {}", c.max_channel_error),
        if psnr.is_finite() {
            format!("PSNR                        {psnr:.2} dB")
        } else {
            "PSNR                        inf dB".to_owned()
        },
    ]
}

/// Prints report lines to stdout; a closed pipe is an error, not a panic.
fn print(lines: &[String]) -> Result<(), String> {
    let mut out = io::stdout().lock();
    lines
        .iter()
        .try_for_each(|line| writeln!(out, "{line}"))
        .and_then(|()| out.flush())
        .map_err(|e| format!("stdout: {e}"))
}

/// A rendered frame and how it compares with the reference.
struct Frame {
    width: u32,
    height: u32,
    /// RGB, 3 bytes per pixel, row-major.
    rgb: Vec<u8>,
    elapsed: Duration,
    comparison: Comparison,
}

impl Frame {
    fn pixels(&self) -> u64 {
        u64::from(self.width) * u64::from(self.height)
    }

    /// The frame checksum the firmware prints too ([`FrameChecksum`]).
    fn checksum(&self) -> u32 {
        let mut sum = FrameChecksum::new();
        for p in self.rgb.chunks_exact(3) {
            sum.push(Rgb565::from(Rgb888::new(p[0], p[1], p[2])));
        }
        sum.value()
    }
}

/// Renders the scene in the visited format, timed, and compares it with
/// the f64 reference.
struct RenderIn<'a>(&'a FileScene);

impl FormatVisitor for RenderIn<'_> {
    type Output = Result<Frame, String>;

    fn visit<S: Real>(self) -> Self::Output {
        let scene = self.0;
        // Rounding into the format can still refuse a value (a tiny radius
        // that rounds to 0): name it, and a format that holds it.
        let converted = scene.to_format::<S, SCENE_FILE_CAPACITY>().map_err(|e| {
            format!(
                "{e} (in {}); the smallest format that accepts this scene is {}",
                S::FORMAT,
                smallest_accepting_format(scene)
            )
        })?;
        let renderer = Renderer::new(&converted);
        let mut target = RgbBuffer::new(renderer.size())?;
        let start = Instant::now();
        let Ok(()) = renderer.draw(&mut target);
        let elapsed = start.elapsed();
        let comparison = Comparison::new(&Reference::new(scene), &renderer);
        let Size { width, height } = target.size;
        Ok(Frame {
            width,
            height,
            rgb: target.rgb,
            elapsed,
            comparison,
        })
    }
}

/// A DrawTarget that stores Rgb888 pixels in an RGB byte buffer, for the
/// encoders (the library itself streams and needs no frame buffer).
struct RgbBuffer {
    size: Size,
    rgb: Vec<u8>,
}

impl RgbBuffer {
    /// A black buffer; refuses (rather than aborts on) a size the machine
    /// cannot allocate.
    fn new(size: Size) -> Result<Self, String> {
        let bytes = 3 * usize::try_from(u64::from(size.width) * u64::from(size.height))
            .map_err(|e| e.to_string())?;
        let mut rgb = Vec::new();
        rgb.try_reserve_exact(bytes)
            .map_err(|e| format!("{}x{} image: {e}", size.width, size.height))?;
        rgb.resize(bytes, 0);
        Ok(Self { size, rgb })
    }
}

impl OriginDimensions for RgbBuffer {
    fn size(&self) -> Size {
        self.size
    }
}

impl DrawTarget for RgbBuffer {
    type Color = Rgb888;
    type Error = Infallible;

    fn draw_iter<I: IntoIterator<Item = Pixel<Rgb888>>>(
        &mut self,
        pixels: I,
    ) -> Result<(), Infallible> {
        for Pixel(point, color) in pixels {
            // Points outside the buffer are dropped, as a display would.
            let (Ok(x), Ok(y)) = (u32::try_from(point.x), u32::try_from(point.y)) else {
                continue;
            };
            if x >= self.size.width || y >= self.size.height {
                continue;
            }
            let at = 3 * (y as usize * self.size.width as usize + x as usize);
            if let Some(slot) = self.rgb.get_mut(at..at + 3) {
                slot.copy_from_slice(&[color.r(), color.g(), color.b()]);
            }
        }
        Ok(())
    }
}

/// Encodes the frame as the output file's kind asks.
fn encode(file: &mut BufWriter<File>, path: &Path, frame: &Frame) -> Result<(), String> {
    match image_kind(path) {
        Some(ImageKind::Ppm) => {
            // Binary P6, maxval 255: a header, then RGB bytes row-major.
            write!(file, "P6\n{} {}\n255\n", frame.width, frame.height)
                .and_then(|()| file.write_all(&frame.rgb))
                .map_err(|e| e.to_string())
        }
        Some(ImageKind::Png) => {
            let mut encoder = png::Encoder::new(file, frame.width, frame.height);
            encoder.set_color(png::ColorType::Rgb);
            encoder.set_depth(png::BitDepth::Eight);
            let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
            writer
                .write_image_data(&frame.rgb)
                .map_err(|e| e.to_string())?;
            writer.finish().map_err(|e| e.to_string())
        }
        None => Err(format!(
            "{}: the file name must end in .png or .ppm",
            path.display()
        )),
    }
}

/// Writes `path` through a temporary file in the same directory, renamed
/// over it only once complete: a failure leaves no file, and any existing
/// `path` untouched.
fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> Result<(), String>,
) -> Result<(), String> {
    let name = path
        .file_name()
        .ok_or_else(|| format!("--out {}: not a file name", path.display()))?;
    let mut temp_name = OsString::from(".");
    temp_name.push(name);
    temp_name.push(format!(".{}.tmp", std::process::id()));
    let temp = path.with_file_name(temp_name);
    let fail = |e: String| {
        // Best effort: the temporary file may not exist yet.
        let _ = std::fs::remove_file(&temp);
        format!("{}: cannot write the image: {e}", path.display())
    };
    // `create_new`: never truncate a file this run did not create (and so
    // never remove one either: the error returns before `fail` can).
    let file = File::create_new(&temp)
        .map_err(|e| format!("{}: cannot write the image: {e}", path.display()))?;
    let mut out = BufWriter::new(file);
    write(&mut out).map_err(&fail)?;
    let file = out.into_inner().map_err(|e| fail(e.error().to_string()))?;
    file.sync_all().map_err(|e| fail(e.to_string()))?;
    std::fs::rename(&temp, path).map_err(|e| fail(e.to_string()))
}
