//! The Markdown tables and the CSV.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::firmware::{FirmwareRun, MACHINES, Mcu};
use crate::scaling::{Axis, Curve};
use crate::{Kind, Row, SceneReport};

/// How the run was made, for the report's header.
#[derive(Debug)]
pub struct Context {
    /// The command that made the report.
    pub command: String,
    /// Timings per median.
    pub runs: usize,
    /// Wall time of the whole run, s.
    pub seconds: f64,
    /// Why there are no firmware numbers at all, if so.
    pub firmware: Option<String>,
    /// The figures written.
    pub figures: Vec<PathBuf>,
    /// The performance targets section ([`crate::targets::markdown`]).
    pub targets: String,
    /// The display section ([`crate::display::markdown`]).
    pub display: String,
    /// Its figures, for `oled.csv` ([`crate::display::csv`]).
    pub display_csv: String,
}

/// A number in at most three significant figures.
pub fn short(x: f64) -> String {
    if !x.is_finite() {
        return if x > 0.0 { "inf".into() } else { "n/a".into() };
    }
    let a = x.abs();
    if a >= 100.0 || a == 0.0 {
        format!("{x:.0}")
    } else if a >= 10.0 {
        format!("{x:.1}")
    } else if a >= 0.01 {
        format!("{x:.2}")
    } else {
        format!("{x:.1e}")
    }
}

/// `### name (path, W×H, N spheres)`.
pub fn scene_heading(report: &SceneReport) -> String {
    let camera = report.scene.camera();
    format!(
        "### {} (`{}`, {}×{}, {} spheres)",
        report.name,
        report.path,
        camera.width(),
        camera.height(),
        report.scene.spheres().len()
    )
}

const HEADER: &str = "| renderer | verdict | host ns/px | ÷ textbook_f64 | M0 instr/px | M4F instr/px | B/sphere | stack M0/M4F B | interior | silhouette | max ch err | PSNR dB | max sil dist px |";

/// The table of one scene, with the n/a reasons as footnotes.
pub fn markdown_table(report: &SceneReport) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "{HEADER}");
    let _ = writeln!(out, "|{}", "---|".repeat(HEADER.matches('|').count() - 1));
    let mut reasons: Vec<String> = Vec::new();
    for row in &report.rows {
        let mcu: Vec<String> = row
            .mcu
            .iter()
            .map(|m| match m {
                Mcu::Ran(run) => {
                    let agrees = row.checksum.is_some_and(|c| c == run.checksum);
                    format!("{}{}", short(run.per_pixel), if agrees { "" } else { " ≠" })
                }
                Mcu::NotAvailable(reason) => {
                    let n = match reasons.iter().position(|r| r == reason) {
                        Some(i) => i + 1,
                        None => {
                            reasons.push(reason.clone());
                            reasons.len()
                        }
                    };
                    format!("n/a [{n}]")
                }
            })
            .collect();
        let stack: Vec<String> = row
            .mcu
            .iter()
            .map(|m| {
                m.run()
                    .and_then(|r| r.stack)
                    .map_or("—".into(), |s| s.to_string())
            })
            .collect();
        let cell = |x: Option<String>| x.unwrap_or_else(|| "—".into());
        let acc = row.accuracy.as_ref();
        let name = if matches!(row.kind, Kind::Format(_)) {
            format!("`{}`", row.name)
        } else {
            format!("*{}*", row.name)
        };
        let _ = writeln!(
            out,
            "| {name} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            row.verdict.replace('|', "\\|"),
            cell(row.host_ns.map(short)),
            cell(row.ratio.map(|r| format!("{r:.2}"))),
            mcu.first().cloned().unwrap_or_default(),
            mcu.get(1).cloned().unwrap_or_default(),
            cell(row.bytes_per_sphere.map(|b| b.to_string())),
            stack.join(" / "),
            cell(acc.map(|a| a.interior.to_string())),
            cell(acc.map(|a| a.silhouette.to_string())),
            cell(acc.map(|a| a.max_channel_error.to_string())),
            cell(acc.map(|a| short(a.psnr))),
            cell(acc.map(|a| a.max_silhouette_distance.to_string())),
        );
    }
    for (i, reason) in reasons.iter().enumerate() {
        let _ = writeln!(out, "\n[{}] {reason}", i + 1);
    }
    if report.rows.iter().any(|r| {
        r.mcu
            .iter()
            .filter_map(Mcu::run)
            .any(|run| r.checksum != Some(run.checksum))
    }) {
        let _ = writeln!(
            out,
            "\n≠: the firmware's checksum differs from the host's for the same format."
        );
    }
    out
}

/// The scaling tables: per curve, the points, the fit and the flags.
pub fn scaling_markdown(curves: &[Curve]) -> String {
    let mut out = String::new();
    for axis in [Axis::Spheres, Axis::Pixels] {
        let of_axis: Vec<&Curve> = curves.iter().filter(|c| c.axis == axis).collect();
        let Some(first) = of_axis.first() else {
            continue;
        };
        let (title, unit) = match axis {
            Axis::Spheres => ("Host ns/pixel against the number of spheres", "spheres"),
            Axis::Pixels => (
                "Host ns/pixel against resolution (bench scene's spheres)",
                "pixels",
            ),
        };
        let _ = writeln!(out, "### {title}\n");
        let xs: Vec<String> = first
            .points
            .iter()
            .map(|p| match axis {
                Axis::Spheres => format!("{}", p.x),
                Axis::Pixels => format!("{}²", p.x.sqrt().round()),
            })
            .collect();
        let growth = match axis {
            Axis::Spheres => "fit a + b·n (ns/px)",
            Axis::Pixels => "frame time ∝ pixels^k",
        };
        let _ = writeln!(
            out,
            "| renderer | {} | {growth} | exponent k | steps not linear |",
            xs.join(" | ")
        );
        let _ = writeln!(out, "|{}", "---|".repeat(xs.len() + 4));
        if axis == Axis::Spheres {
            // What a pixel costs should follow: the spheres covering it.
            let cells: Vec<String> = first
                .points
                .iter()
                .map(|p| format!("{:.2}", p.coverage))
                .collect();
            let _ = writeln!(
                out,
                "| *spheres covering a pixel (mean)* | {} | | | |",
                cells.join(" | ")
            );
        }
        for curve in of_axis {
            let cells: Vec<String> = curve.points.iter().map(|p| short(p.ns_per_pixel)).collect();
            let fit = match curve.affine {
                Some((a, b)) => format!("{} + {}·n", short(a), short(b)),
                None => format!("k = {:.2}", curve.exponent),
            };
            let flagged: Vec<String> = curve
                .flags
                .iter()
                .zip(&curve.points)
                .filter_map(|(flag, p)| flag.as_ref().map(|f| format!("{} {unit}: {f}", p.x)))
                .collect();
            let auto = match curve.series {
                crate::scaling::Series::Auto => {
                    let mut formats: Vec<String> = curve
                        .points
                        .iter()
                        .filter_map(|p| p.format.map(|f| f.to_string()))
                        .collect();
                    formats.dedup();
                    format!(" ({})", formats.join(", "))
                }
                _ => String::new(),
            };
            let _ = writeln!(
                out,
                "| {}{auto} | {} | {fit} | {:.2} | {} |",
                curve.series.name(),
                cells.join(" | "),
                curve.exponent,
                if flagged.is_empty() {
                    "none".into()
                } else {
                    flagged.join("; ")
                }
            );
        }
        let _ = writeln!(out);
    }
    out
}

/// Writes `report.md` and `report.csv` into `dir`.
pub fn write(
    dir: &Path,
    reports: &[SceneReport],
    curves: &[Curve],
    context: &Context,
) -> Result<(), String> {
    let mut md = String::new();
    let _ = writeln!(md, "# Speed/accuracy trade-off\n");
    let _ = writeln!(
        md,
        "Made by `{}` in {:.0} s ({} timing run(s) per median).\n",
        context.command, context.seconds, context.runs
    );
    let _ = writeln!(md, "- Host: {}, one core.", cpu_name());
    let _ = writeln!(
        md,
        "- *host ns/px*: the median over the runs of the thread CPU time of one frame into a target that hashes every pixel (Rgb565 FNV-1a) and stores none, preparation included, divided by the pixels."
    );
    let _ = writeln!(
        md,
        "- *÷ textbook_f64*: that time over `fixray::baseline::textbook_f64`'s on the same scene in the same run (the straightforward f64 loop); below 1 is faster."
    );
    let _ = writeln!(
        md,
        "- *M0/M4F instr/px*: the firmware (`firmware/`, bench scene) under `qemu-system-arm -icount shift=0` (microbit, mps2-an386); ≠ marks a checksum that differs from the host's."
    );
    let _ = writeln!(
        md,
        "- *Cortex-M3*: the `oled` firmware's frame on the SSD0323 panel of `lm3s6965evb`, SPI traffic included (`oled.csv`, the section before Scaling)."
    );
    let _ = writeln!(
        md,
        "- *B/sphere*: renderer state per sphere (baselines and reference: the f64 `Sphere` they trace from); *stack*: the firmware's measured peak (`stack=`: setup with validation and analysis, or the render, whichever is deeper; the CSV also has the render's alone)."
    );
    let _ = writeln!(
        md,
        "- Accuracy against `fixray::Reference` (formats: `fixray::Comparison`; baselines: colour by colour, same definitions). *max sil dist*: the farthest a wrong pixel lies from a reference silhouette, capped at {}.",
        fixray::SEARCH_RADIUS + 1
    );
    if let Some(reason) = &context.firmware {
        let _ = writeln!(md, "- No firmware numbers: {reason}.");
    }
    let _ = writeln!(md);
    md.push_str(&context.targets);
    for report in reports {
        let _ = writeln!(
            md,
            "{}\n\n{}",
            scene_heading(report),
            markdown_table(report)
        );
    }
    let _ = writeln!(md, "{}", context.display);
    let _ = writeln!(
        md,
        "## Scaling\n\nThe MCU columns are not measured here: the firmware renders the bench scene only, at 128×128.\n"
    );
    md.push_str(&scaling_markdown(curves));
    if !context.figures.is_empty() {
        let _ = writeln!(md, "## Figures\n");
        for figure in &context.figures {
            if let Some(name) = figure.file_name().and_then(|n| n.to_str())
                && !name.starts_with("heatmap-")
            {
                let _ = writeln!(md, "![{name}]({name})\n");
            }
        }
        let heatmaps: Vec<&str> = context
            .figures
            .iter()
            .filter_map(|f| f.file_name().and_then(|n| n.to_str()))
            .filter(|n| n.starts_with("heatmap-"))
            .collect();
        let _ = writeln!(
            md,
            "Error heat maps (wrong pixels over the dimmed reference; red: interior, yellow: silhouette):\n"
        );
        for name in heatmaps {
            let _ = writeln!(md, "- [{name}]({name})");
        }
    }
    let md_path = dir.join("report.md");
    std::fs::write(&md_path, md).map_err(|e| format!("{}: {e}", md_path.display()))?;

    let mut csv = String::from(
        "scene,renderer,kind,verdict,host_ns_per_pixel,ratio_vs_textbook_f64,m0_instructions_per_pixel,m4f_instructions_per_pixel,m0_checksum_agrees,m4f_checksum_agrees,bytes_per_sphere,m0_stack_bytes,m4f_stack_bytes,m0_render_stack_bytes,m4f_render_stack_bytes,interior_mismatches,silhouette_mismatches,max_channel_error,psnr_db,max_silhouette_distance,checksum,mcu_notes\n",
    );
    for report in reports {
        for row in &report.rows {
            csv_row(&mut csv, &report.name, row);
        }
    }
    let csv_path = dir.join("report.csv");
    std::fs::write(&csv_path, csv).map_err(|e| format!("{}: {e}", csv_path.display()))?;
    let oled_path = dir.join("oled.csv");
    std::fs::write(&oled_path, &context.display_csv)
        .map_err(|e| format!("{}: {e}", oled_path.display()))?;
    Ok(())
}

fn csv_row(csv: &mut String, scene: &str, row: &Row) {
    let quote = |s: &str| format!("\"{}\"", s.replace('"', "\"\""));
    let num = |x: Option<f64>| {
        x.filter(|v| v.is_finite())
            .map_or(String::new(), |v| format!("{v:.4}"))
    };
    let kind = match row.kind {
        Kind::Format(_) => "format",
        Kind::Baseline(_) => "baseline",
        Kind::Reference => "reference",
    };
    let acc = row.accuracy.as_ref();
    let mut fields = vec![
        scene.to_string(),
        quote(&row.name),
        kind.into(),
        quote(&row.verdict),
        num(row.host_ns),
        num(row.ratio),
    ];
    // One column per machine, empty where the firmware did not run.
    let per_machine = |cell: &dyn Fn(&FirmwareRun) -> String| -> Vec<String> {
        (0..MACHINES.len())
            .map(|i| {
                row.mcu
                    .get(i)
                    .and_then(Mcu::run)
                    .map_or(String::new(), cell)
            })
            .collect()
    };
    let optional = |x: Option<u64>| x.map_or(String::new(), |v| v.to_string());
    fields.extend(per_machine(&|r| num(Some(r.per_pixel))));
    fields.extend(per_machine(&|r| {
        (row.checksum == Some(r.checksum)).to_string()
    }));
    fields.push(
        row.bytes_per_sphere
            .map_or(String::new(), |b| b.to_string()),
    );
    fields.extend(per_machine(&|r| optional(r.stack)));
    fields.extend(per_machine(&|r| optional(r.render_stack)));
    fields.push(acc.map_or(String::new(), |a| a.interior.to_string()));
    fields.push(acc.map_or(String::new(), |a| a.silhouette.to_string()));
    fields.push(acc.map_or(String::new(), |a| a.max_channel_error.to_string()));
    fields.push(acc.map_or(String::new(), |a| {
        if a.psnr.is_finite() {
            format!("{:.2}", a.psnr)
        } else {
            "inf".into()
        }
    }));
    fields.push(acc.map_or(String::new(), |a| a.max_silhouette_distance.to_string()));
    fields.push(row.checksum.map_or(String::new(), |c| format!("0x{c:08x}")));
    let notes: Vec<String> = MACHINES
        .iter()
        .zip(&row.mcu)
        .filter_map(|(m, mcu)| match mcu {
            Mcu::NotAvailable(reason) => Some(format!("{}: {reason}", m.label)),
            Mcu::Ran(_) => None,
        })
        .collect();
    fields.push(quote(&notes.join("; ")));
    csv.push_str(&fields.join(","));
    csv.push('\n');
}

/// The host CPU's model name, from /proc/cpuinfo where there is one.
fn cpu_name() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|text| {
            text.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|s| s.trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string())
}
