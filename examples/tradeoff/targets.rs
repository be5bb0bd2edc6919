//! The performance targets of issue 6, as ratios against the baselines
//! measured in the same run:
//!
//! - Cortex-M0: `auto` in at most 1/20 of textbook_f32's instructions per
//!   pixel (soft float);
//! - Cortex-M4F: `auto` in at most 1/2 of textbook_f32's (hard float);
//! - host: `render --format auto` of the bench scene at 2048×2048, as a
//!   whole process writing a PPM, at least 2× faster than the `textbook`
//!   example (the straightforward f64 loop) doing the same.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use crate::measure::Baseline;
use crate::{Kind, SceneReport};

/// The host target's frame size.
pub const PROCESS_SIZE: u32 = 2048;

/// Whole-process wall times, medians over alternating runs.
#[derive(Debug, Clone, Copy)]
pub struct ProcessTiming {
    /// `render SCENE --format auto --out F.ppm`, ms.
    pub auto_ms: f64,
    /// `textbook SCENE --out F.ppm`, ms.
    pub textbook_ms: f64,
    /// Timed runs of each.
    pub runs: usize,
}

/// Builds `render` and `textbook`, has both render the bench scene at
/// [`PROCESS_SIZE`]² (`--size`) and times both processes `runs` times, alternating so
/// that a noisy neighbour hits both alike.
pub fn time_processes(root: &Path, work: &Path, runs: usize) -> Result<ProcessTiming, String> {
    let status = Command::new(env!("CARGO"))
        .current_dir(root)
        .args(["build", "--quiet", "--release", "--features", "baselines"])
        .args(["--example", "render", "--example", "textbook"])
        .status()
        .map_err(|e| format!("cargo build: {e}"))?;
    if !status.success() {
        return Err(format!("cargo build of render and textbook: {status}"));
    }
    std::fs::create_dir_all(work).map_err(|e| format!("{}: {e}", work.display()))?;
    // Both tools resize the bench scene themselves (`--size`), so that the
    // file they read is the repository's.
    let scene = root.join("scenes/bench.toml");
    let size = format!("{PROCESS_SIZE}x{PROCESS_SIZE}");
    let examples = root.join("target/release/examples");
    let out = work.join("frame.ppm");
    let time = |program: &str, extra: &[&str]| -> Result<f64, String> {
        let start = Instant::now();
        let output = Command::new(examples.join(program))
            .arg(&scene)
            .args(["--size", &size])
            .args(extra)
            .arg("--out")
            .arg(&out)
            .output()
            .map_err(|e| format!("{program}: {e}"))?;
        let ms = start.elapsed().as_secs_f64() * 1e3;
        if !output.status.success() {
            return Err(format!(
                "{program}: {}",
                String::from_utf8_lossy(&output.stderr).trim()
            ));
        }
        Ok(ms)
    };
    let (mut auto, mut textbook) = (Vec::new(), Vec::new());
    // One untimed run of each warms the page cache.
    time("render", &["--format", "auto"])?;
    time("textbook", &[])?;
    for _ in 0..runs.max(1) {
        auto.push(time("render", &["--format", "auto"])?);
        textbook.push(time("textbook", &[])?);
    }
    let _ = std::fs::remove_file(&out);
    Ok(ProcessTiming {
        auto_ms: median(&mut auto),
        textbook_ms: median(&mut textbook),
        runs: runs.max(1),
    })
}

fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    values.get(values.len() / 2).copied().unwrap_or(f64::NAN)
}

/// The instructions per pixel of `auto` and of textbook_f32 on machine
/// `m` (index into `MACHINES`), from the bench scene's rows.
fn mcu_pair(bench: &SceneReport, m: usize) -> Option<(String, f64, f64)> {
    let per_pixel = |row: &crate::Row| row.mcu.get(m)?.run().map(|r| r.per_pixel);
    let auto = bench.rows.iter().find(|r| r.name.starts_with("auto"))?;
    let textbook = bench
        .rows
        .iter()
        .find(|r| r.kind == Kind::Baseline(Baseline::TextbookF32))?;
    Some((auto.name.clone(), per_pixel(auto)?, per_pixel(textbook)?))
}

/// The targets section of the report.
pub fn markdown(bench: Option<&SceneReport>, process: &Result<ProcessTiming, String>) -> String {
    let mut md = String::from(
        "## Performance targets (issue 6)\n\nEach ratio is fixray's `auto` against a baseline measured in this run.\n\n| target | fixray | baseline | ratio | needed | met |\n|---|---|---|---|---|---|\n",
    );
    let verdict = |ok: bool| if ok { "yes" } else { "**no**" };
    for (m, label, needed) in [
        (0, "Cortex-M0 instr/px", 20.0),
        (1, "Cortex-M4F instr/px", 2.0),
    ] {
        match bench.and_then(|b| mcu_pair(b, m)) {
            Some((name, auto, textbook)) => {
                let ratio = textbook / auto;
                md.push_str(&format!(
                    "| {label} | {name}: {auto:.1} | textbook_f32: {textbook:.1} | {ratio:.1}× fewer | ≥ {needed}× | {} |\n",
                    verdict(ratio >= needed)
                ));
            }
            None => md.push_str(&format!(
                "| {label} | not measured (no firmware run) | | | ≥ {needed}× | |\n"
            )),
        }
    }
    match process {
        Ok(t) => {
            let ratio = t.textbook_ms / t.auto_ms;
            md.push_str(&format!(
                "| host, whole process, bench at {PROCESS_SIZE}² to PPM (median of {}) | `render --format auto`: {:.1} ms | `textbook`: {:.1} ms | {ratio:.2}× faster | ≥ 2× | {} |\n",
                t.runs,
                t.auto_ms,
                t.textbook_ms,
                verdict(ratio >= 2.0)
            ));
        }
        Err(e) => md.push_str(&format!(
            "| host, whole process | not measured: {e} | | | ≥ 2× | |\n"
        )),
    }
    md.push('\n');
    md
}

/// Where the process timing writes its scene and frame.
pub fn work_dir(root: &Path) -> PathBuf {
    root.join("target/tradeoff-process")
}
