//! The performance targets of issue 10, as ratios against the
//! straightforward loops measured in the same run:
//!
//! - Cortex-M0 and Cortex-M4F, whole-run instructions per pixel of the
//!   bench scene: `auto` at most 1/33 (M0) and 1/1.5 (M4F) of the f32
//!   loop's; `f32` at most 1.5× the f32 loop's; 16- and 32-bit fixed point
//!   at most the Q16.16 loop's; 64-bit fixed point at most twice it;
//! - host, per pixel on every report scene: `f32` and 16/32-bit fixed point
//!   at most 1.5× the f64 loop's time, 64-bit fixed point at most 2×;
//! - host, whole process: `render --format auto` of the bench scene at
//!   2048×2048 writing a PPM, at least 4× faster than the `textbook`
//!   example (the straightforward f64 loop) doing the same, with the I/O
//!   floor (the same process writing an empty scene's frame) beside it;
//! - host, the report's sphere sweep: `auto` at its most spheres (64) at
//!   most twice its cost at one sphere.
//!
//! And those of issue 13, on the lit bench (`scenes/lit-bench.toml`):
//!
//! - Cortex-M0 and Cortex-M4F, whole-run instructions per pixel: `auto`
//!   at most 1/10 (M0) and 1× (M4F) of the straightforward f32 lit loop's
//!   (reported as not measured while the firmware renders the unlit bench
//!   only);
//! - host, whole process: `render --format auto` of the lit bench at
//!   2048×2048 writing a PPM faster than the `textbook` example, which
//!   renders a lit scene with the straightforward f64 lit loop
//!   (`fixray::baseline::lit_f64`).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use crate::SceneReport;
use crate::measure::median;
use crate::scaling::SweepTarget;

/// Issue 10's scaling target: `auto` at the sweep's most spheres costs at
/// most this many times what it costs at the fewest.
const SWEEP_LIMIT: f64 = 2.0;

/// The host target's frame size.
pub const PROCESS_SIZE: u32 = 2048;

/// Whole-process wall times, medians over alternating runs, and the
/// medians of the ratios and differences within each round (the processes
/// of a round run back to back, so a noisy neighbour hits them alike).
#[derive(Debug, Clone, Copy)]
pub struct ProcessTiming {
    /// `render SCENE --format auto --out F.ppm`, ms.
    pub auto_ms: f64,
    /// `textbook SCENE --out F.ppm`, ms.
    pub textbook_ms: f64,
    /// `render EMPTY --format auto --out F.ppm` with the spheres removed:
    /// parsing, setup and writing the file, the floor of any renderer, ms.
    pub floor_ms: f64,
    /// `render LIT --format auto --out F.ppm` of the lit bench, ms.
    pub lit_auto_ms: f64,
    /// `textbook LIT --out F.ppm`: the f64 lit loop, ms.
    pub lit_textbook_ms: f64,
    /// The median of each round's `textbook` ÷ `auto` on the bench.
    pub speedup: f64,
    /// The same on the lit bench.
    pub lit_speedup: f64,
    /// The median of each round's `auto` − floor on the bench, ms.
    pub auto_above_floor_ms: f64,
    /// The median of each round's `textbook` − floor on the bench, ms.
    pub textbook_above_floor_ms: f64,
    /// The median of each round's `auto` − floor on the lit bench, ms.
    pub lit_auto_above_floor_ms: f64,
    /// The median of each round's `textbook` − floor on the lit bench, ms.
    pub lit_textbook_above_floor_ms: f64,
    /// Timed rounds.
    pub runs: usize,
}

/// Builds `render` and `textbook`, has both render the bench scene and
/// the lit bench at [`PROCESS_SIZE`]² (`--size`) and times the processes
/// `runs` times, alternating so that a noisy neighbour hits all alike.
pub fn time_processes(root: &Path, work: &Path, runs: usize) -> Result<ProcessTiming, String> {
    // `render` with the package's default features, as the README builds
    // it (and CI before this), so that this build finds it fresh: with
    // `baselines`, which it does not use, it would be compiled anew in
    // every one of the 117 formats. `textbook` needs `baselines`.
    for (features, example) in [(None, "render"), (Some("baselines"), "textbook")] {
        let mut build = Command::new(env!("CARGO"));
        build
            .current_dir(root)
            .args(["build", "--quiet", "--release", "--example", example]);
        if let Some(features) = features {
            build.args(["--features", features]);
        }
        let status = build
            .status()
            .map_err(|e| format!("cargo build --example {example}: {e}"))?;
        if !status.success() {
            return Err(format!("cargo build --example {example}: {status}"));
        }
    }
    std::fs::create_dir_all(work).map_err(|e| format!("{}: {e}", work.display()))?;
    // Both tools resize the scenes themselves (`--size`), so that the
    // bench file they read is the repository's.
    let scene = root.join("scenes/bench.toml");
    let lit = root.join("scenes/lit-bench.toml");
    let size = format!("{PROCESS_SIZE}x{PROCESS_SIZE}");
    // The same scene without its spheres: what parsing, setup and writing
    // the frame cost, the floor of any renderer.
    let bench = std::fs::read_to_string(&scene).map_err(|e| format!("scenes/bench.toml: {e}"))?;
    let empty = work.join("bench-empty.toml");
    let empty_text = bench.split("[[sphere]]").next().unwrap_or_default();
    std::fs::write(&empty, empty_text).map_err(|e| format!("{}: {e}", empty.display()))?;
    let examples = root.join("target/release/examples");
    let out = work.join("frame.ppm");
    let time_scene = |scene: &Path, program: &str, extra: &[&str]| -> Result<f64, String> {
        let start = Instant::now();
        let output = Command::new(examples.join(program))
            .arg(scene)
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
    let time = |program: &str, extra: &[&str]| time_scene(&scene, program, extra);
    let (mut auto, mut textbook, mut floor) = (Vec::new(), Vec::new(), Vec::new());
    let (mut lit_auto, mut lit_textbook) = (Vec::new(), Vec::new());
    // One untimed run of each warms the page cache.
    time("render", &["--format", "auto"])?;
    time("textbook", &[])?;
    time_scene(&lit, "render", &["--format", "auto"])?;
    time_scene(&lit, "textbook", &[])?;
    for _ in 0..runs.max(1) {
        auto.push(time("render", &["--format", "auto"])?);
        textbook.push(time("textbook", &[])?);
        floor.push(time_scene(&empty, "render", &["--format", "auto"])?);
        lit_auto.push(time_scene(&lit, "render", &["--format", "auto"])?);
        lit_textbook.push(time_scene(&lit, "textbook", &[])?);
    }
    let _ = std::fs::remove_file(&out);
    // Within each round, paired as the host's frame timings are.
    fn paired(a: &[f64], b: &[f64], f: impl Fn(f64, f64) -> f64) -> f64 {
        let mut v: Vec<f64> = a.iter().zip(b).map(|(&x, &y)| f(x, y)).collect();
        median(&mut v)
    }
    let (ratio, minus) = (|x: f64, y: f64| x / y, |x: f64, y: f64| x - y);
    Ok(ProcessTiming {
        speedup: paired(&textbook, &auto, ratio),
        lit_speedup: paired(&lit_textbook, &lit_auto, ratio),
        auto_above_floor_ms: paired(&auto, &floor, minus),
        textbook_above_floor_ms: paired(&textbook, &floor, minus),
        lit_auto_above_floor_ms: paired(&lit_auto, &floor, minus),
        lit_textbook_above_floor_ms: paired(&lit_textbook, &floor, minus),
        auto_ms: median(&mut auto),
        textbook_ms: median(&mut textbook),
        floor_ms: median(&mut floor),
        lit_auto_ms: median(&mut lit_auto),
        lit_textbook_ms: median(&mut lit_textbook),
        runs: runs.max(1),
    })
}

/// A per-pixel target: rows whose name starts with `build`, against the
/// baseline row `baseline`, within `limit` (build ÷ baseline).
struct Target {
    build: &'static str,
    baseline: &'static str,
    limit: f64,
}

const fn target(build: &'static str, baseline: &'static str, limit: f64) -> Target {
    Target {
        build,
        baseline,
        limit,
    }
}

/// The bench scene's targets on machine `m` of [`crate::firmware::MACHINES`]:
/// `auto` at most 1/33 of the f32 loop on the Cortex-M0 and 1/1.5 on the
/// Cortex-M4F; the others alike on both.
fn mcu_targets(m: usize) -> [Target; 6] {
    let auto = if m == 0 { 1.0 / 33.0 } else { 1.0 / 1.5 };
    [
        target("auto", "textbook_f32", auto),
        target("f32", "textbook_f32", 1.5),
        target("i8f8", "textbook_q16", 1.0),
        target("i16f16", "textbook_q16", 1.0),
        target("i12f20", "textbook_q16", 1.0),
        target("i32f32", "textbook_q16", 2.0),
    ]
}

/// The lit bench's targets on machine `m` (issue 13): `auto` at most 1/10
/// of the f32 lit loop on the Cortex-M0 (soft float) and at most it on
/// the Cortex-M4F (hard float).
fn lit_mcu_targets(m: usize) -> [Target; 1] {
    let auto = if m == 0 { 1.0 / 10.0 } else { 1.0 };
    [target("auto", "lit_f32", auto)]
}

/// The host's per-pixel targets, on every unlit scene, against
/// textbook_f64.
const HOST_TARGETS: [Target; 5] = [
    target("f32", "textbook_f64", 1.5),
    target("i8f8", "textbook_f64", 1.5),
    target("i16f16", "textbook_f64", 1.5),
    target("i12f20", "textbook_f64", 1.5),
    target("i32f32", "textbook_f64", 2.0),
];

fn row<'a>(report: &'a SceneReport, name: &str) -> Option<&'a crate::Row> {
    report
        .rows
        .iter()
        .find(|r| r.name == name || r.name.starts_with(&format!("{name} (")))
}

fn verdict(ok: bool) -> &'static str {
    if ok { "met" } else { "**not met**" }
}

/// One target row of the MCU columns: `report`'s rows `t.build` and
/// `t.baseline` on machine `m`, labelled `where_` (`Cortex-M0 instr/px`).
fn mcu_row(where_: &str, report: Option<&SceneReport>, m: usize, t: &Target) -> String {
    // The row's name, and how this core's build shades if that differs.
    let per_pixel = |name: &str| {
        let r = row(report?, name)?;
        let run = r.mcu.get(m)?.run()?;
        let label = match run.shading_note() {
            Some(how) => format!("{}, {how}", r.name),
            None => r.name.clone(),
        };
        Some((label, run.per_pixel))
    };
    match (per_pixel(t.build), per_pixel(t.baseline)) {
        (Some((name, x)), Some((_, base))) => format!(
            "| {where_} | {name}: {x:.1} | {}: {base:.1} | {:.3}× | ≤ {:.3}× | {} |\n",
            t.baseline,
            x / base,
            t.limit,
            verdict(x / base <= t.limit)
        ),
        _ => format!(
            "| {where_} | {}: not measured ({}) | | | ≤ {:.3}× | |\n",
            t.build,
            missing(report, m, t.build),
            t.limit
        ),
    }
}

/// Why row `build` of `report` has no count on machine `m`: the reason
/// a firmware-less scene gives, or that there was no firmware run.
fn missing(report: Option<&SceneReport>, m: usize, build: &str) -> String {
    let reason = report
        .and_then(|r| row(r, build))
        .and_then(|r| r.mcu.get(m))
        .and_then(|mcu| match mcu {
            crate::firmware::Mcu::NotAvailable(reason) if !report?.firmware_scene => {
                Some(reason.clone())
            }
            _ => None,
        });
    reason.unwrap_or_else(|| "no firmware run".into())
}

/// The whole-process row of one scene: `render --format auto` against
/// `textbook`, faster by at least `needed`.
fn process_row(
    what: &str,
    runs: usize,
    (auto_ms, textbook_ms): (f64, f64),
    ratio: f64,
    needed: f64,
) -> String {
    let (need, ok) = if needed > 1.0 {
        (format!("≥ {needed}×"), ratio >= needed)
    } else {
        ("> 1×".to_string(), ratio > 1.0)
    };
    let how = if ratio >= 1.0 {
        format!("{ratio:.2}× faster")
    } else {
        format!("{:.2}× slower", 1.0 / ratio)
    };
    format!(
        "| host, whole process, {what} at {PROCESS_SIZE}² to PPM (median of {runs} rounds) | `render --format auto`: {auto_ms:.1} ms | `textbook`: {textbook_ms:.1} ms | {how} | {need} | {} |\n",
        verdict(ok)
    )
}

/// How far a process took above the I/O floor, as "spends 9.8 ms above
/// it"; at or below it (within the floor's own noise), says so.
fn above_floor(ms: f64) -> String {
    if ms > 0.0 {
        format!("spends {ms:.1} ms above it")
    } else {
        format!("takes no longer than it ({ms:.1} ms: the floor's noise)")
    }
}

/// The targets section of the report: issue 10's on the bench scene and
/// every unlit scene, issue 13's on the lit bench (`lit`).
pub fn markdown(
    bench: Option<&SceneReport>,
    lit: Option<&SceneReport>,
    reports: &[SceneReport],
    sweep: &Result<SweepTarget, String>,
    process: &Result<ProcessTiming, String>,
) -> String {
    let mut md = String::from(
        "| where | fixray | baseline | ratio | needed | verdict |\n|---|---|---|---|---|---|\n",
    );
    for (m, machine) in crate::firmware::MACHINES.iter().enumerate() {
        for t in &mcu_targets(m) {
            md.push_str(&mcu_row(
                &format!("{} instr/px", machine.label),
                bench,
                m,
                t,
            ));
        }
    }
    for report in reports {
        for t in &HOST_TARGETS {
            // Each row's ratio is against the scene's anchor, timed back
            // to back with it (`measure::paired_frame_ns`); the anchor's
            // own is 1.
            let ns = |name: &str| {
                row(report, name).and_then(|r| Some((r.name.clone(), r.host_ns?, r.ratio?)))
            };
            if let (Some((name, x, rx)), Some((_, base, rb))) = (ns(t.build), ns(t.baseline)) {
                let ratio = rx / rb;
                md.push_str(&format!(
                    "| host ns/px, {} | {name}: {x:.1} | {}: {base:.1} | {ratio:.2}× | ≤ {}× | {} |\n",
                    report.name,
                    t.baseline,
                    t.limit,
                    verdict(ratio <= t.limit)
                ));
            }
        }
    }
    md.push_str(&sweep_row(sweep));
    match process {
        Ok(t) => md.push_str(&process_row(
            "bench",
            t.runs,
            (t.auto_ms, t.textbook_ms),
            t.speedup,
            4.0,
        )),
        Err(e) => md.push_str(&format!(
            "| host, whole process | not measured: {e} | | | ≥ 4× | |\n"
        )),
    }
    for (m, machine) in crate::firmware::MACHINES.iter().enumerate() {
        for t in &lit_mcu_targets(m) {
            let where_ = format!("{} instr/px, lit-bench", machine.label);
            md.push_str(&mcu_row(&where_, lit, m, t));
        }
    }
    match process {
        Ok(t) => md.push_str(&process_row(
            "lit-bench (`textbook` runs `lit_f64`)",
            t.runs,
            (t.lit_auto_ms, t.lit_textbook_ms),
            t.lit_speedup,
            1.0,
        )),
        Err(e) => md.push_str(&format!(
            "| host, whole process, lit-bench | not measured: {e} | | | > 1× | |\n"
        )),
    }
    if let Ok(t) = process {
        md.push_str(&format!(
            "\nThe I/O floor, the same `render` process on the scene without its spheres (parse, set up, write and sync the {PROCESS_SIZE}² PPM), took {:.1} ms. Round by round (medians), `auto` {}, and the f64 loop {}. No renderer can beat the f64 loop by more than {:.1}× as a whole process here.\n",
            t.floor_ms,
            above_floor(t.auto_above_floor_ms),
            above_floor(t.textbook_above_floor_ms),
            t.textbook_ms / t.floor_ms
        ));
        md.push_str(&format!(
            "\nOn the lit bench, against the same floor, `auto` {} and the f64 lit loop {}; no renderer can beat that loop by more than {:.1}× as a whole process here.\n",
            above_floor(t.lit_auto_above_floor_ms),
            above_floor(t.lit_textbook_above_floor_ms),
            t.lit_textbook_ms / t.floor_ms
        ));
    }
    format!(
        "## Performance targets (issues 10 and 13)\n\nEach figure is a ratio against a straightforward loop measured in this run: on the MCUs, whole-run instructions per pixel of the frame-only firmware (setup included, counted by QEMU's TCG plugin); on the host, the median of the ratios of timings taken back to back with the baseline's (the times shown are each one's median), and whole processes. Issue 13's rows are the lit bench's (`lit-bench`), against the straightforward lit loops.\n\n{}\n",
        crate::report::quotable("targets", &md)
    )
}

/// The sphere sweep's row: `auto`'s ns/px at the most spheres against the
/// fewest, timed back to back ([`crate::scaling::sweep_target`]).
fn sweep_row(sweep: &Result<SweepTarget, String>) -> String {
    match sweep {
        Ok(SweepTarget { few, most, ratio }) => format!(
            "| host ns/px, sphere sweep (Scaling) | auto at {} spheres: {:.2} | auto at {}: {:.2} | {ratio:.2}× | ≤ {SWEEP_LIMIT}× | {} |\n",
            most.0,
            most.1,
            few.0,
            few.1,
            verdict(*ratio <= SWEEP_LIMIT)
        ),
        Err(e) => format!(
            "| host ns/px, sphere sweep (Scaling) | auto: not measured ({e}) | | | ≤ {SWEEP_LIMIT}× | |\n"
        ),
    }
}

/// Where the process timing writes its scene and frame.
pub fn work_dir(root: &Path) -> PathBuf {
    root.join("target/tradeoff-process")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn process_rows_say_how_much_faster_and_whether_it_is_enough() {
        // The verdict is the rounds' paired ratio (1.9), not the medians'.
        let row = process_row("bench", 5, (50.0, 100.0), 1.9, 4.0);
        assert_eq!(
            row,
            "| host, whole process, bench at 2048² to PPM (median of 5 rounds) | `render --format auto`: 50.0 ms | `textbook`: 100.0 ms | 1.90× faster | ≥ 4× | **not met** |\n"
        );
        let lit = process_row("lit-bench", 3, (80.0, 120.0), 1.5, 1.0);
        assert!(lit.ends_with("| 1.50× faster | > 1× | met |\n"), "{lit}");
        // Equal times are not faster; a slower one says by how much.
        let same = process_row("x", 1, (10.0, 10.0), 1.0, 1.0);
        assert!(
            same.ends_with("| 1.00× faster | > 1× | **not met** |\n"),
            "{same}"
        );
        let slower = process_row("x", 1, (550.0, 220.0), 0.4, 1.0);
        assert!(
            slower.contains("| 2.50× slower | > 1× | **not met** |"),
            "{slower}"
        );
    }

    #[test]
    fn a_process_at_or_below_the_floor_is_within_its_noise() {
        assert_eq!(above_floor(9.84), "spends 9.8 ms above it");
        assert_eq!(
            above_floor(-10.2),
            "takes no longer than it (-10.2 ms: the floor's noise)"
        );
        assert!(above_floor(0.0).starts_with("takes no longer"));
    }

    #[test]
    fn the_sweep_row_is_the_paired_ratio() {
        let sweep = |ratio| {
            Ok(SweepTarget {
                few: (1, 4.0),
                most: (64, 7.5),
                ratio,
            })
        };
        // The verdict is the paired ratio's, not the two medians' (7.5/4).
        let met = sweep_row(&sweep(1.9));
        assert_eq!(
            met,
            "| host ns/px, sphere sweep (Scaling) | auto at 64 spheres: 7.50 | auto at 1: 4.00 | 1.90× | ≤ 2× | met |\n"
        );
        let not_met = sweep_row(&sweep(2.25));
        assert!(
            not_met.ends_with("| 2.25× | ≤ 2× | **not met** |\n"),
            "{not_met}"
        );
        let failed = sweep_row(&Err("the sweep has no points".into()));
        assert!(
            failed.contains("not measured (the sweep has no points)"),
            "{failed}"
        );
    }

    #[test]
    fn unmeasured_mcu_rows_keep_the_needed_ratio() {
        let t = target("auto", "lit_f32", 0.1);
        assert_eq!(
            mcu_row("Cortex-M0 instr/px, lit-bench", None, 0, &t),
            "| Cortex-M0 instr/px, lit-bench | auto: not measured (no firmware run) | | | ≤ 0.100× | |\n"
        );
        assert_eq!(lit_mcu_targets(0)[0].limit, 0.1);
        assert_eq!(lit_mcu_targets(1)[0].limit, 1.0);
    }
}
