//! The Markdown tables and the CSV.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::firmware::{FirmwareRun, MACHINES, Mcu};
use crate::measure::Baseline;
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

/// `body` between the markers of the block `name`, which the README
/// quotes verbatim: `python3 docs/tradeoff/quote.py --check README.md`
/// (in CI) fails when the README's copy is not the committed report's.
pub fn quotable(name: &str, body: &str) -> String {
    let body = body.trim_end_matches('\n');
    format!("<!-- report:{name}:begin -->\n{body}\n<!-- report:{name}:end -->\n")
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

/// An accepted format's verdict: its silhouette bound, and why nothing is
/// guaranteed where a bound is not under one (pixel, or colour level on
/// a lit scene; `color_bound` is 0 on an unlit one).
pub fn accepted_verdict(silhouette_bound: f64, color_bound: f64) -> String {
    let (sil, color) = (short(silhouette_bound), short(color_bound));
    match (silhouette_bound < 1.0, color_bound < 1.0) {
        (true, true) => format!("accepted (bound {sil} px)"),
        (false, true) => format!("accepted, bound {sil} px ≥ 1: not guaranteed"),
        (true, false) => {
            format!("accepted (bound {sil} px), colour bound {color} levels ≥ 1: not guaranteed")
        }
        (false, false) => {
            format!("accepted, bound {sil} px and colour bound {color} levels ≥ 1: not guaranteed")
        }
    }
}

/// `### name (path, W×H, N spheres)`.
/// A lit scene's heading also counts its lights.
pub fn scene_heading(report: &SceneReport) -> String {
    let camera = report.scene.camera();
    let lights = match report.scene.lights().len() {
        _ if !report.scene.is_lit() => String::new(),
        1 => ", 1 light".into(),
        n => format!(", {n} lights"),
    };
    format!(
        "### {} (`{}`, {}×{}, {} spheres{lights})",
        report.name,
        report.path,
        camera.width(),
        camera.height(),
        report.scene.spheres().len()
    )
}

const HEADER: &str = "| renderer | verdict | host ns/px | ÷ textbook_f64 | M0 instr/px | M4F instr/px | B/sphere | stack M0/M4F B | interior | silhouette | max ch err | PSNR dB | max sil dist px |";

/// The columns a lit scene's table adds after *max ch err*.
const LIT_COLUMNS: &str = " lit max ch err | lit excess lv | colour bound lv |";

/// The table's header: [`HEADER`] on an unlit scene; on a lit one the
/// ratio against `lit_f64` and [`LIT_COLUMNS`].
fn header(lit: bool) -> String {
    if !lit {
        return HEADER.into();
    }
    let anchor = Baseline::LIT[0].name();
    HEADER
        .replace("÷ textbook_f64", &format!("÷ {anchor}"))
        .replace(" max ch err |", &format!(" max ch err |{LIT_COLUMNS}"))
}

/// The lit columns of one row: the measured error where the colour bound
/// applies, and the bound (formats only).
fn lit_cells(row: &Row) -> [String; 3] {
    let lit = row.accuracy.as_ref().and_then(|a| a.lit);
    let dash = || "—".to_string();
    [
        lit.map_or_else(dash, |l| l.max_channel_error.to_string()),
        lit.map_or_else(dash, |l| short(l.max_excess)),
        row.color_bound.map_or_else(dash, short),
    ]
}

/// The number of footnote `text` in `notes`, added if new.
fn footnote(notes: &mut Vec<String>, text: &str) -> usize {
    match notes.iter().position(|n| n == text) {
        Some(i) => i + 1,
        None => {
            notes.push(text.to_owned());
            notes.len()
        }
    }
}

/// The table of one scene, with the n/a reasons as footnotes.
pub fn markdown_table(report: &SceneReport) -> String {
    let mut out = String::new();
    let lit = report.scene.is_lit();
    let header = header(lit);
    let _ = writeln!(out, "{header}");
    let _ = writeln!(out, "|{}", "---|".repeat(header.matches('|').count() - 1));
    let mut reasons: Vec<String> = Vec::new();
    for row in &report.rows {
        let mcu: Vec<String> = row
            .mcu
            .iter()
            .map(|m| match m {
                Mcu::Ran(run) => {
                    let agrees = row.checksum.is_some_and(|c| c == run.checksum);
                    // A build that shades otherwise than the row's name
                    // says gets a footnote that says how.
                    let note = run
                        .shading_note()
                        .map(|how| {
                            format!(
                                " [{}]",
                                footnote(&mut reasons, &format!("this core's build: {how}"))
                            )
                        })
                        .unwrap_or_default();
                    format!(
                        "{}{}{note}",
                        short(run.per_pixel),
                        if agrees { "" } else { " ≠" }
                    )
                }
                Mcu::NotAvailable(reason) => format!("n/a [{}]", footnote(&mut reasons, reason)),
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
        let mut cells = vec![
            name,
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
        ];
        if lit {
            cells.extend(lit_cells(row));
        }
        cells.push(cell(acc.map(|a| short(a.psnr))));
        cells.push(cell(acc.map(|a| a.max_silhouette_distance.to_string())));
        let _ = writeln!(out, "| {} |", cells.join(" | "));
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
    let mut whole = String::new();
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
        let _ = writeln!(whole, "### {title}\n");
        let mut table = String::new();
        let out = &mut table;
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
        let name = match axis {
            Axis::Spheres => "scaling-spheres",
            Axis::Pixels => "scaling-resolution",
        };
        let _ = writeln!(whole, "{}", quotable(name, &table));
    }
    whole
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
        "- *host ns/px*: the median over the runs of the thread CPU time of one frame (each run repeats the frame for at least {} ms after an untimed one, and divides) into a target that hashes every pixel (Rgb565 FNV-1a) and stores none, preparation included, divided by the pixels.",
        crate::measure::MIN_TIMING_NS / 1e6
    );
    let _ = writeln!(
        md,
        "- *÷ textbook_f64*: that time over `fixray::baseline::textbook_f64`'s on the same scene (the straightforward f64 loop): the median over the runs of each timing over one of the loop's taken right before it, so that the shared machine's drift over seconds cancels; below 1 is faster. On the lit scenes it is *÷ lit_f64*, over `fixray::baseline::lit_f64`'s (the straightforward f64 lit loop: shading and shadow rays), and the baselines are the lit loops."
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
        "- *B/sphere*: renderer state per sphere (baselines and reference: the f64 `Sphere` they trace from); *stack*: the firmware's measured peak (`stack=`: setup, that is validation and preparation, the bench's analysis having run at build time, or the render, whichever is deeper; the CSV also has the render's alone)."
    );
    let _ = writeln!(
        md,
        "- Accuracy against `fixray::Reference` (formats: `fixray::Comparison`; baselines: colour by colour, same definitions). *max sil dist*: the farthest a wrong pixel lies from a reference silhouette, capped at {}.",
        fixray::SEARCH_RADIUS + 1
    );
    let _ = writeln!(
        md,
        "- Lit scenes only: *lit max ch err* is the largest channel difference from the reference's colour, and *lit excess* the largest `|level − 255·v| − ½` (how far past its own rounding a level is, `v` the reference's unclamped colour clamped to [0, 1]), both on the lit pixels where the bound holds: showing a sphere, with no neighbour showing another sphere or seeing another set of lights (`tests/lights.rs` checks the same). *colour bound* is `Analysis::color_bound` in levels, the bound on *lit excess*. A baseline's pixel there counts as wrong when a channel is more than one level off, and on a silhouette or shadow edge as a silhouette one."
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
            quotable(&format!("scene-{}", report.name), &markdown_table(report))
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
        "scene,renderer,kind,verdict,host_ns_per_pixel,ratio_vs_baseline,ratio_baseline,m0_instructions_per_pixel,m4f_instructions_per_pixel,m0_checksum_agrees,m4f_checksum_agrees,bytes_per_sphere,m0_stack_bytes,m4f_stack_bytes,m0_render_stack_bytes,m4f_render_stack_bytes,interior_mismatches,silhouette_mismatches,max_channel_error,psnr_db,max_silhouette_distance,checksum,mcu_notes,lit_pixels,lit_max_channel_error,lit_max_excess_levels,color_bound_levels\n",
    );
    for report in reports {
        for row in &report.rows {
            csv_row(&mut csv, report, row);
        }
    }
    let csv_path = dir.join("report.csv");
    std::fs::write(&csv_path, csv).map_err(|e| format!("{}: {e}", csv_path.display()))?;
    let oled_path = dir.join("oled.csv");
    std::fs::write(&oled_path, &context.display_csv)
        .map_err(|e| format!("{}: {e}", oled_path.display()))?;
    Ok(())
}

fn csv_row(csv: &mut String, report: &SceneReport, row: &Row) {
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
    let anchor = Baseline::for_scene(&report.scene)
        .first()
        .map_or("", |b| b.name());
    let mut fields = vec![
        report.name.clone(),
        quote(&row.name),
        kind.into(),
        quote(&row.verdict),
        num(row.host_ns),
        num(row.ratio),
        anchor.into(),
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
    let lit = acc.and_then(|a| a.lit);
    fields.push(lit.map_or(String::new(), |l| l.pixels.to_string()));
    fields.push(lit.map_or(String::new(), |l| l.max_channel_error.to_string()));
    fields.push(num(lit.map(|l| l.max_excess)));
    fields.push(match row.color_bound {
        Some(b) if b.is_infinite() => "inf".into(),
        b => num(b),
    });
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accuracy::{Accuracy, LitError};

    fn row(lit: Option<LitError>, color_bound: Option<f64>) -> Row {
        Row {
            name: "i16f16".into(),
            kind: Kind::Format(fixray::Format::fixed(16, 16).unwrap()),
            verdict: String::new(),
            host_ns: None,
            ratio: None,
            mcu: Vec::new(),
            bytes_per_sphere: None,
            accuracy: Some(Accuracy {
                interior: 0,
                silhouette: 0,
                max_channel_error: 3,
                psnr: f64::INFINITY,
                max_silhouette_distance: 0,
                lit,
                marks: Vec::new(),
            }),
            checksum: None,
            color_bound,
        }
    }

    #[test]
    fn the_unlit_header_is_the_old_one() {
        assert_eq!(header(false), HEADER);
    }

    #[test]
    fn the_lit_header_names_its_anchor_and_adds_three_columns() {
        let lit = header(true);
        assert!(lit.contains("| ÷ lit_f64 |") && !lit.contains("textbook"));
        assert!(lit.contains(
            "| max ch err | lit max ch err | lit excess lv | colour bound lv | PSNR dB |"
        ));
        assert_eq!(lit.matches('|').count(), HEADER.matches('|').count() + 3);
    }

    #[test]
    fn lit_cells_show_the_error_and_the_bound() {
        let measured = LitError {
            pixels: 100,
            max_channel_error: 1,
            max_excess: 0.0312,
        };
        assert_eq!(
            lit_cells(&row(Some(measured), Some(0.25))),
            ["1", "0.03", "0.25"]
        );
        // A baseline has no bound; a refused format nothing at all.
        assert_eq!(lit_cells(&row(Some(measured), None))[2], "—");
        let mut refused = row(None, None);
        refused.accuracy = None;
        assert_eq!(lit_cells(&refused), ["—", "—", "—"]);
        assert_eq!(lit_cells(&row(None, Some(f64::INFINITY)))[2], "inf");
    }

    #[test]
    fn verdicts_name_the_bound_that_is_not_under_one() {
        assert_eq!(accepted_verdict(0.12, 0.0), "accepted (bound 0.12 px)");
        assert_eq!(
            accepted_verdict(2.78, 0.0),
            "accepted, bound 2.78 px ≥ 1: not guaranteed"
        );
        assert_eq!(
            accepted_verdict(0.85, 3.5),
            "accepted (bound 0.85 px), colour bound 3.50 levels ≥ 1: not guaranteed"
        );
        assert_eq!(
            accepted_verdict(1.5, f64::INFINITY),
            "accepted, bound 1.50 px and colour bound inf levels ≥ 1: not guaranteed"
        );
    }
}
