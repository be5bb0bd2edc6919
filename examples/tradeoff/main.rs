//! The speed/accuracy trade-off report: for each scene of the benchmark set
//! and each number format, what a render costs (host time, Cortex-M
//! instructions, memory) against how far it is from the f64 reference.
//!
//! ```text
//! cargo run --release --features baselines --example tradeoff            # full report -> docs/tradeoff/
//! cargo run --release --features baselines --example tradeoff -- --quick # CI: small scenes, one run
//! ```
//!
//! Options: `--quick` (scenes shrunk to at most 48×48, one run each, no
//! firmware, output to `target/tradeoff-quick/`), `--runs N` (timings per
//! median, default 7), `--out DIR`, `--no-firmware`, `--display-only`
//! (only the Cortex-M3 display section: counted, printed, written to
//! `oled.csv` and put in place of that section of an existing `report.md`).
//!
//! Without QEMU (or gcc, for the counting plugin), with `--quick` or with
//! `--no-firmware`, every firmware figure is `n/a` and the report says why:
//! the MCU columns, and the Cortex-M3 display section (`display.rs`).
//!
//! Every host ratio is against the straightforward f64 loop a user would
//! write, timed in the same run on the same scene:
//! `fixray::baseline::textbook_f64` on an unlit scene, `lit_f64` on a lit
//! one (`scenes/lit-bench.toml`, `scenes/tradeoff/lit-many.toml`). The accuracy reference is
//! `fixray::Reference`; on a lit scene the rows also get the colour error
//! of lit pixels next to the analysis' `color_bound`.

#[path = "../shared/cli.rs"]
mod cli;

mod accuracy;
mod display;
mod firmware;
mod measure;
mod plots;
mod report;
mod scaling;
mod targets;

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use fixray::{
    Analysis, FileScene, Format, FormatVisitor, Real, Reference, SCENE_FILE_CAPACITY, SceneError,
};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use accuracy::{Accuracy, ReferenceImage};
use firmware::{Firmware, MACHINES, Mcu};
use measure::{Baseline, BufferTarget, HashTarget};

/// The benchmark set, relative to the package root.
const SCENES: [&str; 6] = [
    "scenes/bench.toml",
    "scenes/tradeoff/many.toml",
    "scenes/tradeoff/far.toml",
    "scenes/tradeoff/fine.toml",
    "scenes/lit-bench.toml",
    "scenes/tradeoff/lit-many.toml",
];

/// The formats of the report, besides `auto`.
const FORMATS: [&str; 6] = ["f64", "f32", "i8f8", "i16f16", "i12f20", "i32f32"];

/// The largest width or height of a scene in `--quick` mode.
const QUICK_SIZE: u32 = 48;

/// The speed/accuracy trade-off report: every number format against the
/// f64 reference and the straightforward baselines, on host and firmware.
#[derive(Debug, clap::Parser)]
#[command(name = "tradeoff", version)]
struct Options {
    /// CI mode: scenes shrunk to at most 48×48, one run each, no firmware,
    /// output to target/tradeoff-quick/.
    #[arg(long)]
    quick: bool,
    /// Timings per median (default 7, or 1 with --quick).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    runs: Option<u64>,
    /// The output directory (default docs/tradeoff/).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Skip the firmware builds and QEMU runs.
    #[arg(long)]
    no_firmware: bool,
    /// Only the Cortex-M3 display section: count it, write oled.csv and
    /// replace that section of the existing report.md in the output
    /// directory; the host and M0/M4F figures stay as they were.
    #[arg(long, conflicts_with = "quick")]
    display_only: bool,
}

/// The options with `--quick`'s defaults applied.
#[derive(Debug)]
struct Settings {
    quick: bool,
    runs: usize,
    out: PathBuf,
    firmware: bool,
    display_only: bool,
}

impl Settings {
    fn new(options: Options, root: &Path) -> Self {
        let (runs, out) = if options.quick {
            (1, root.join("target/tradeoff-quick"))
        } else {
            (7, root.join("docs/tradeoff"))
        };
        Self {
            quick: options.quick,
            runs: options
                .runs
                .map_or(runs, |n| usize::try_from(n).unwrap_or(usize::MAX)),
            out: options.out.unwrap_or(out),
            firmware: !options.quick && !options.no_firmware,
            display_only: options.display_only,
        }
    }
}

/// What was measured for one format or baseline on one scene.
#[derive(Debug)]
pub struct Row {
    /// As in the table: `i16f16`, `auto (i18f14)`, `textbook_q16`.
    pub name: String,
    /// What the row is.
    pub kind: Kind,
    /// Accepted (with the analysis' silhouette bound) or refused and why.
    pub verdict: String,
    /// Median host time per pixel, ns.
    pub host_ns: Option<f64>,
    /// `host_ns` over the scene's anchor's (textbook_f64, or lit_f64 on a
    /// lit scene).
    pub ratio: Option<f64>,
    /// Per machine of [`MACHINES`], in order.
    pub mcu: Vec<Mcu>,
    /// Renderer state per sphere, bytes.
    pub bytes_per_sphere: Option<usize>,
    /// Accuracy against the reference.
    pub accuracy: Option<Accuracy>,
    /// Host checksum of the frame (Rgb565 FNV-1a).
    pub checksum: Option<u32>,
    /// The analysis' colour bound of lit pixels, levels (accepted formats
    /// on a lit scene only).
    pub color_bound: Option<f64>,
}

/// What a row measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// The generic renderer in this format.
    Format(Format),
    /// A straightforward tracer.
    Baseline(Baseline),
    /// `fixray::Reference`, the accuracy anchor (timed for scale).
    Reference,
}

/// One scene's results.
#[derive(Debug)]
pub struct SceneReport {
    /// Short name: the file stem.
    pub name: String,
    /// The file, relative to the package root.
    pub path: String,
    /// The scene as measured (shrunk in `--quick` mode).
    pub scene: FileScene,
    /// The reference frame.
    pub image: ReferenceImage,
    /// Rows: baselines, reference, formats, auto.
    pub rows: Vec<Row>,
    /// Whether MCU columns apply (the firmware renders this scene).
    pub firmware_scene: bool,
}

fn main() -> ExitCode {
    match cli::parse::<Options>("tradeoff") {
        // Every failure past the command line is a run-time one: the
        // scenes are the repository's own.
        Ok(options) => cli::finish("tradeoff", run(options).map_err(cli::Failure::Runtime)),
        Err(code) => code,
    }
}

fn run(options: Options) -> Result<(), String> {
    let started = Instant::now();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let options = Settings::new(options, &root);
    std::fs::create_dir_all(&options.out).map_err(|e| format!("{}: {e}", options.out.display()))?;
    if options.display_only {
        return display_only(&root, &options);
    }

    let mut scenes = Vec::new();
    for path in SCENES {
        let scene = fixray::load_scene(&root.join(path)).map_err(|e| e.to_string())?;
        let scene = if options.quick {
            shrink(&scene, QUICK_SIZE).map_err(|e| format!("{path}: {e}"))?
        } else {
            scene
        };
        let name = Path::new(path)
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or(path)
            .to_string();
        scenes.push((name, path.to_string(), scene));
    }

    let disabled = if options.quick {
        Some("skipped by --quick".to_string())
    } else if !options.firmware {
        Some("skipped by --no-firmware".to_string())
    } else {
        None
    };
    let firmware = Firmware::new(
        &root.join("firmware"),
        &root.join("target/tradeoff-firmware"),
        disabled,
    );

    let rows: usize = scenes
        .iter()
        .map(|(_, _, scene)| Baseline::for_scene(scene).len() + 1 + FORMATS.len() + 1)
        .sum();
    let firmware_steps = if firmware.unavailable().is_none() {
        // The bench and the lit bench, each format, auto and baseline.
        2 * MACHINES.len() * (FORMATS.len() + 1 + Baseline::ALL.len())
    } else {
        0
    };
    let display_steps = if firmware.unavailable().is_none() {
        display::BUILDS.len()
    } else {
        0
    };
    let plan = scaling::Plan::new(options.quick);
    let total = rows + firmware_steps + display_steps + plan.steps();
    let progress = progress_bar(total as u64, options.quick);

    let mut reports = Vec::new();
    for (name, path, scene) in scenes {
        progress.set_message(format!("{name}: reference"));
        let image = ReferenceImage::new(&scene);
        // The firmware renders scenes/bench.toml, or with its `lit`
        // feature scenes/lit-bench.toml, at its own size: its numbers
        // belong to those scenes only, and only at full size.
        let lit_scene = path == "scenes/lit-bench.toml";
        let firmware_scene = (path == "scenes/bench.toml" || lit_scene) && !options.quick;
        let mut rows = measure_scene(&name, &scene, &image, options.runs, &progress);
        for row in &mut rows {
            row.mcu = MACHINES
                .iter()
                .map(|machine| {
                    if !firmware_scene {
                        let reason = if options.quick {
                            "skipped by --quick"
                        } else {
                            "the firmware renders scenes/bench.toml and scenes/lit-bench.toml only"
                        };
                        return Mcu::NotAvailable(reason.into());
                    }
                    let Some(feature) = firmware_feature(row) else {
                        return Mcu::NotAvailable("not a firmware build".into());
                    };
                    let feature = if !lit_scene || feature.starts_with("lit_") {
                        feature
                    } else if feature == "f64" {
                        // As firmware/ci.sh: soft-float f64 lit setup
                        // needs more stack than the micro:bit has.
                        return Mcu::NotAvailable("no lit f64 firmware build".into());
                    } else {
                        format!("lit,{feature}")
                    };
                    if firmware.unavailable().is_none() {
                        progress.set_message(format!("{}: {feature} on {}", name, machine.label));
                        progress.inc(1);
                    }
                    firmware.measure(machine, &feature)
                })
                .collect();
        }
        let report = SceneReport {
            name,
            path,
            scene,
            image,
            rows,
            firmware_scene,
        };
        let table = report::markdown_table(&report);
        progress.suspend(|| println!("{}\n{table}", report::scene_heading(&report)));
        reports.push(report);
    }

    // The frame on the SSD0323 (issue 14): the oled firmware's counted
    // builds, fixray's and the f32 loop's, in this run.
    let frames = display::measure(&firmware, |build| {
        progress.set_message(format!("oled: {} on Cortex-M3", build.key));
        progress.inc(1);
    });
    let display_md = display::markdown(&frames, false);
    progress.suspend(|| println!("{display_md}"));

    progress.set_message("scaling curves");
    let bench = reports.first().map(|r| r.scene.clone());
    let curves = match bench {
        Some(bench) => scaling::measure(&plan, &bench, options.runs.min(5), &progress)?,
        None => Vec::new(),
    };
    progress.set_message("scaling target: auto at the most spheres against the fewest");
    let sweep = scaling::sweep_target(&plan, options.runs);
    progress.set_message("whole processes at 2048²");
    // Processes are cheap (a round of five takes about half a second) and
    // noisier than frames (each writes and syncs 12.6 MB): more rounds.
    let rounds = 2 * options.runs.min(5) + 1;
    let process = targets::time_processes(&root, &targets::work_dir(&root), rounds);
    progress.finish_and_clear();
    println!("{}", report::scaling_markdown(&curves));
    let targets_md = targets::markdown(
        reports
            .iter()
            .find(|r| r.path == "scenes/bench.toml" && r.firmware_scene),
        reports.iter().find(|r| r.path == "scenes/lit-bench.toml"),
        &reports,
        &sweep,
        &process,
    );
    println!("{targets_md}");

    let figures = plots::draw_all(&options.out, &reports, &curves);
    let plot_note = match &figures {
        Ok(files) => format!("{} figures", files.len()),
        Err(e) => format!("no figures: {e}"),
    };
    let elapsed = started.elapsed().as_secs_f64();
    let context = report::Context {
        command: if options.quick {
            "cargo run --release --features baselines --example tradeoff -- --quick".into()
        } else {
            "cargo run --release --features baselines --example tradeoff".into()
        },
        runs: options.runs,
        seconds: elapsed,
        firmware: firmware.unavailable().map(str::to_string),
        figures: figures.unwrap_or_default(),
        targets: targets_md,
        display: display_md,
        display_csv: display::csv(&frames),
    };
    report::write(&options.out, &reports, &curves, &context)?;
    eprintln!(
        "tradeoff: wrote {} ({plot_note}) in {elapsed:.1} s",
        options.out.display()
    );
    Ok(())
}

/// `--display-only`: the display section alone, put in place in the
/// existing report.
fn display_only(root: &Path, options: &Settings) -> Result<(), String> {
    let disabled = (!options.firmware).then(|| "skipped by --no-firmware".to_string());
    let firmware = Firmware::new(
        &root.join("firmware"),
        &root.join("target/tradeoff-firmware"),
        disabled,
    );
    let frames = display::measure(&firmware, |build| {
        eprintln!("tradeoff: counting oled {} on Cortex-M3", build.key);
    });
    let section = display::markdown(&frames, true);
    println!("{section}");
    let md_path = options.out.join("report.md");
    let md = std::fs::read_to_string(&md_path).map_err(|e| {
        format!(
            "{}: {e} (--display-only updates an existing report)",
            md_path.display()
        )
    })?;
    let md = display::replace_section(&md, &section).ok_or_else(|| {
        format!(
            "{}: no `## Scaling` heading to put the section before",
            md_path.display()
        )
    })?;
    std::fs::write(&md_path, md).map_err(|e| format!("{}: {e}", md_path.display()))?;
    let csv_path = options.out.join("oled.csv");
    std::fs::write(&csv_path, display::csv(&frames))
        .map_err(|e| format!("{}: {e}", csv_path.display()))?;
    eprintln!(
        "tradeoff: wrote the display section of {} and {}",
        md_path.display(),
        csv_path.display()
    );
    Ok(())
}

/// A progress bar on stderr, hidden when stdout is not a terminal (CI,
/// redirection) or in `--quick` mode.
fn progress_bar(total: u64, quick: bool) -> ProgressBar {
    if quick || !std::io::stdout().is_terminal() {
        return ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden());
    }
    let bar = ProgressBar::new(total);
    if let Ok(style) =
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} {msg}")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}

/// The same scene with at most `max` columns and rows, aspect kept.
fn shrink(scene: &FileScene, max: u32) -> Result<FileScene, SceneError> {
    let camera = scene.camera();
    let (w, h) = (camera.width(), camera.height());
    let scale = f64::from(max) / f64::from(w.max(h));
    if scale >= 1.0 {
        return Ok(scene.clone());
    }
    let size = |n: u32| ((f64::from(n) * scale).round() as u32).max(1);
    scene.with_size(size(w), size(h))
}

/// The firmware feature that builds what `row` measures, if any.
fn firmware_feature(row: &Row) -> Option<String> {
    match row.kind {
        Kind::Format(_) if row.name.starts_with("auto") => Some("auto".into()),
        Kind::Format(format) => Some(format.to_string()),
        Kind::Baseline(b) => Some(b.name().to_string()),
        Kind::Reference => None,
    }
}

/// Every host row of one scene: baselines, the reference, each format
/// and `auto`.
fn measure_scene(
    name: &str,
    scene: &FileScene,
    image: &ReferenceImage,
    runs: usize,
    progress: &ProgressBar,
) -> Vec<Row> {
    let pixels = image.pixels().max(1) as f64;
    let mut rows = Vec::new();
    let baselines = Baseline::for_scene(scene);
    // The first baseline is the straightforward f64 loop of the scene's
    // model (the ambient one, or the lit one on a lit scene): every row's
    // ratio is against it, timed back to back with the row's own timings.
    let anchor = baselines.first().copied().unwrap_or(Baseline::TextbookF64);
    let mut anchor_frame = || anchor.frame(scene);
    for &baseline in baselines {
        progress.set_message(format!("{name}: {}", baseline.name()));
        let timed = measure::paired_frame_ns(runs, &mut anchor_frame, || baseline.frame(scene));
        let mut buffer = BufferTarget::new(scene.camera().size());
        let Ok(()) = baseline.draw(scene, &mut buffer);
        rows.push(Row {
            name: baseline.name().into(),
            kind: Kind::Baseline(baseline),
            verdict: "baseline (no checks)".into(),
            host_ns: Some(timed.frame_ns / pixels),
            // The anchor against itself is 1 by definition, not by a
            // measurement of two equal loops.
            ratio: Some(if baseline == anchor { 1.0 } else { timed.ratio }),
            mcu: Vec::new(),
            // It traces straight from the f64 scene it is given.
            bytes_per_sphere: Some(std::mem::size_of::<fixray::Sphere<f64>>()),
            accuracy: Some(accuracy::of_colors(image, &buffer.pixels)),
            checksum: Some(timed.checksum),
            color_bound: None,
        });
        progress.inc(1);
    }

    progress.set_message(format!("{name}: reference"));
    let timed = measure::paired_frame_ns(runs, &mut anchor_frame, || reference_frame(scene));
    rows.push(Row {
        name: "reference".into(),
        kind: Kind::Reference,
        verdict: "the accuracy anchor".into(),
        host_ns: Some(timed.frame_ns / pixels),
        ratio: Some(timed.ratio),
        mcu: Vec::new(),
        bytes_per_sphere: Some(std::mem::size_of::<fixray::Sphere<f64>>()),
        accuracy: None,
        checksum: Some(timed.checksum),
        color_bound: None,
    });
    progress.inc(1);

    let auto = fixray::auto_format(scene);
    let formats = FORMATS
        .iter()
        .filter_map(|f| f.parse::<Format>().ok())
        .map(|f| (f.to_string(), f));
    for (label, format) in formats.chain([(format!("auto ({auto})"), auto)]) {
        progress.set_message(format!("{name}: {label}"));
        rows.push(measure_format(
            scene,
            image,
            runs,
            &mut anchor_frame,
            label,
            format,
        ));
        progress.inc(1);
    }
    rows
}

/// One frame of the reference path, pixel by pixel into a hash target.
fn reference_frame(scene: &FileScene) -> (u32, u64) {
    use embedded_graphics::prelude::*;
    let reference = Reference::new(std::hint::black_box(scene));
    let camera = scene.camera();
    let mut target = HashTarget::new(camera.size());
    let area = embedded_graphics::primitives::Rectangle::new(Point::zero(), camera.size());
    let (w, h) = (camera.width(), camera.height());
    let colors = (0..h)
        .flat_map(|row| (0..w).map(move |col| (row, col)))
        .map(|(row, col)| reference.color(row, col).into());
    let Ok(()) = target.fill_contiguous(&area, colors);
    target.finish()
}

/// A format's row: refused with the analysis' reason, or measured.
fn measure_format(
    scene: &FileScene,
    image: &ReferenceImage,
    runs: usize,
    anchor: &mut dyn FnMut() -> (u32, u64),
    name: String,
    format: Format,
) -> Row {
    let analysis = Analysis::new(scene, format);
    let mut row = Row {
        name,
        kind: Kind::Format(format),
        verdict: String::new(),
        host_ns: None,
        ratio: None,
        mcu: Vec::new(),
        bytes_per_sphere: None,
        accuracy: None,
        checksum: None,
        color_bound: None,
    };
    if let Some(refusal) = analysis.refusal {
        row.verdict = format!("refused: {refusal}");
        return row;
    }
    let run = HostRun {
        scene,
        image,
        runs,
        anchor,
    };
    match fixray::with_format(format, run) {
        Err(e) => row.verdict = format!("refused: {e}"),
        Ok(m) => {
            row.verdict = report::accepted_verdict(analysis.silhouette_bound, analysis.color_bound);
            row.host_ns = Some(m.timed.frame_ns / image.pixels().max(1) as f64);
            row.ratio = Some(m.timed.ratio);
            row.bytes_per_sphere = Some(m.bytes_per_sphere);
            row.accuracy = Some(m.accuracy);
            row.checksum = Some(m.timed.checksum);
            row.color_bound = scene.is_lit().then_some(analysis.color_bound);
        }
    }
    row
}

/// The host measurements of one format.
struct Measured {
    timed: measure::Paired,
    bytes_per_sphere: usize,
    accuracy: Accuracy,
}

/// Converts the scene to the visited format, times it and compares it.
struct HostRun<'a> {
    scene: &'a FileScene,
    image: &'a ReferenceImage,
    runs: usize,
    /// The scene's anchor baseline, timed back to back with the format.
    anchor: &'a mut dyn FnMut() -> (u32, u64),
}

impl FormatVisitor for HostRun<'_> {
    type Output = Result<Measured, SceneError>;

    fn visit<S: Real>(self) -> Self::Output {
        let scene = self.scene.to_format::<S, SCENE_FILE_CAPACITY>()?;
        let timed =
            measure::paired_frame_ns(self.runs, self.anchor, || measure::render_frame(&scene));
        let renderer = fixray::Renderer::new(&scene);
        Ok(Measured {
            timed,
            bytes_per_sphere: measure::bytes_per_sphere::<S>(),
            accuracy: accuracy::of_renderer(self.scene, self.image, &renderer),
        })
    }
}
