//! `render SCENE.toml [--format FORMAT] [--out FILE] [--compare] [--explain] [--checksum]`
//!
//! Renders a scene file in a number format, writes the image (`.png` or
//! binary `.ppm`) atomically, and prints one summary line: the format, the
//! size and the render time (with `--compare`, also the distance from the
//! f64 reference).
//!
//! - `--format f64|f32|iNfM|auto` (default `auto`: the cheapest format whose
//!   silhouette error bound is under one pixel).
//! - `--out FILE` (default `render.png`).
//! - `--compare` traces the f64 reference too, adds its distance to the
//!   summary line and prints the full metrics. Without it the run does only
//!   the render and the file: the reference costs more than the render.
//! - `--explain` prints why the format was chosen, or its expected error.
//! - `--checksum` prints `checksum=0xXXXXXXXX pixels=N`: 32-bit FNV-1a over
//!   the frame in Rgb565, each raw value as two little-endian bytes, row-major
//!   (the firmware prints the same line for the same scene and format).
//!
//! Any bad input exits with status 2 and one line on stderr, `render: ...`,
//! and leaves no output file (an existing one is untouched).

use std::ffi::OsString;
use std::io::{self, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use embedded_graphics::pixelcolor::{Rgb565, Rgb888};
use fixray::{
    Analysis, CANDIDATE_FORMATS, Comparison, FileScene, Format, FormatVisitor, FrameChecksum, Real,
    Reference, RenderPath, Renderer, SCENE_FILE_CAPACITY, auto_format, smallest_accepting_format,
    with_format,
};

#[path = "shared/image_file.rs"]
mod image_file;

use image_file::{RgbBuffer, image_kind, write_image};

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
    let frame = with_format(
        format,
        RenderIn {
            scene: &scene,
            compare: options.compare,
        },
    )?;
    write_image(&options.out, &frame.image)?;
    let summary = format!(
        "{format} {}x{} rendered in {:.1} ms to {}",
        frame.image.size.width,
        frame.image.size.height,
        frame.elapsed.as_secs_f64() * 1e3,
        options.out.display(),
    );
    match &frame.comparison {
        Some(comparison) => {
            report.push(format!("{summary}: {comparison}"));
            report.extend(metrics(comparison, &Analysis::new(&scene, format)));
        }
        None => report.push(summary),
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
            "format {format} (explicit, {}): silhouette error bound {} px",
            path_name(analysis.path),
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
        "format auto -> {format}: the cheapest format whose silhouette error bound is under 1 px ({} px), on the {}",
        bound(analysis.silhouette_bound),
        path_name(analysis.path)
    )];
    for candidate in CANDIDATE_FORMATS
        .iter()
        .copied()
        .take_while(|&f| f != format)
    {
        let verdict = Analysis::new(scene, candidate);
        lines.push(match verdict.refusal {
            Some(refusal) => format!("  {candidate}: refused: {refusal}"),
            // Correct, but auto prefers the exact span path.
            None if verdict.correct() => format!(
                "  {candidate}: bound {} px, but on the per-pixel path",
                bound(verdict.silhouette_bound)
            ),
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

/// How `--explain` names a render path, with why the span path does not
/// apply.
fn path_name(path: RenderPath) -> String {
    match path {
        RenderPath::Spans => "exact span path".into(),
        RenderPath::PerPixel { reason } => format!("per-pixel path, as {reason}"),
    }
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
    image: RgbBuffer,
    elapsed: Duration,
    /// Against the f64 reference (`--compare`).
    comparison: Option<Comparison>,
}

impl Frame {
    fn pixels(&self) -> u64 {
        u64::from(self.image.size.width) * u64::from(self.image.size.height)
    }

    /// The frame checksum the firmware prints too ([`FrameChecksum`]).
    fn checksum(&self) -> u32 {
        let mut sum = FrameChecksum::new();
        for p in self.image.rgb.chunks_exact(3) {
            sum.push(Rgb565::from(Rgb888::new(p[0], p[1], p[2])));
        }
        sum.value()
    }
}

/// Renders the scene in the visited format, timed, and (`compare`)
/// compares it with the f64 reference.
struct RenderIn<'a> {
    scene: &'a FileScene,
    compare: bool,
}

impl FormatVisitor for RenderIn<'_> {
    type Output = Result<Frame, String>;

    fn visit<S: Real>(self) -> Self::Output {
        let scene = self.scene;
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
        let comparison = self
            .compare
            .then(|| Comparison::new(&Reference::new(scene), &renderer));
        Ok(Frame {
            image: target,
            elapsed,
            comparison,
        })
    }
}
