//! The figures, drawn with `plotters` into PNG files: a Pareto chart of
//! cost against error per target, an error heat map per format and scene,
//! and the two scaling curves.
//!
//! Text needs a TrueType font. `plotters` is built without its system-font
//! backend (no freetype/fontconfig), so the font is read from a file:
//! `FIXRAY_FONT` if set, else DejaVu Sans where Debian's `fonts-dejavu-core`
//! puts it.

use std::error::Error;
use std::path::{Path, PathBuf};

use embedded_graphics::pixelcolor::{Rgb888, RgbColor as _};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

use crate::accuracy::Mark;
use crate::firmware::MACHINES;
use crate::scaling::{Axis, Curve};
use crate::{Kind, Row, SceneReport};

type Result<T> = std::result::Result<T, Box<dyn Error>>;

/// Where a TrueType font is looked for when `FIXRAY_FONT` is unset.
const FONT_PATHS: [&str; 3] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
];

const FONT: &str = "sans-serif";

/// Draws every figure into `dir`; returns the files written.
pub fn draw_all(
    dir: &Path,
    reports: &[SceneReport],
    curves: &[Curve],
) -> std::result::Result<Vec<PathBuf>, String> {
    load_font()?;
    let mut files = Vec::new();
    let mut draw = |path: PathBuf, result: Result<()>| match result {
        Ok(()) => {
            files.push(path);
            Ok(())
        }
        Err(e) => Err(format!("{}: {e}", path.display())),
    };
    for report in reports {
        let path = dir.join(format!("pareto-host-{}.png", report.name));
        let points = report
            .rows
            .iter()
            .filter_map(|row| Some((row, row.host_ns?)))
            .collect::<Vec<_>>();
        draw(
            path.clone(),
            pareto(
                &path,
                &format!("{}: host cost against error", report.name),
                "host ns per pixel",
                report,
                &points,
            ),
        )?;
        if report.firmware_scene {
            for (i, machine) in MACHINES.iter().enumerate() {
                let points: Vec<(&Row, f64)> = report
                    .rows
                    .iter()
                    .filter_map(|row| Some((row, row.mcu.get(i)?.run()?.per_pixel)))
                    .collect();
                if points.is_empty() {
                    continue;
                }
                let path = dir.join(format!("pareto-{}-{}.png", machine.key, report.name));
                let title = format!("{}: {} cost against error", report.name, machine.label);
                draw(
                    path.clone(),
                    pareto(
                        &path,
                        &title,
                        &format!("{} instructions per pixel", machine.label),
                        report,
                        &points,
                    ),
                )?;
            }
        }
        for row in &report.rows {
            if let Some(acc) = &row.accuracy {
                let stem = row.name.split_whitespace().next().unwrap_or("row");
                let path = dir.join(format!("heatmap-{}-{stem}.png", report.name));
                let title = format!(
                    "{} · {}: {} interior, {} silhouette wrong",
                    report.name, row.name, acc.interior, acc.silhouette
                );
                draw(path.clone(), heatmap(&path, &title, report, &acc.marks))?;
            }
        }
    }
    for axis in [Axis::Spheres, Axis::Pixels] {
        let of_axis: Vec<&Curve> = curves.iter().filter(|c| c.axis == axis).collect();
        if of_axis.is_empty() {
            continue;
        }
        let name = match axis {
            Axis::Spheres => "scaling-spheres.png",
            Axis::Pixels => "scaling-resolution.png",
        };
        let path = dir.join(name);
        draw(path.clone(), scaling(&path, axis, &of_axis))?;
    }
    Ok(files)
}

fn load_font() -> std::result::Result<(), String> {
    let candidates: Vec<PathBuf> = match std::env::var_os("FIXRAY_FONT") {
        Some(path) => vec![PathBuf::from(path)],
        None => FONT_PATHS.iter().map(PathBuf::from).collect(),
    };
    let bytes = candidates
        .iter()
        .find_map(|p| std::fs::read(p).ok())
        .ok_or_else(|| {
            format!(
                "no TrueType font at {candidates:?}: install fonts-dejavu-core or set FIXRAY_FONT"
            )
        })?;
    // plotters keeps fonts for the whole run; the report draws until exit.
    let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
    plotters::style::register_font(FONT, FontStyle::Normal, bytes)
        .map_err(|_| "the font file is not a valid TrueType font".to_string())
}

/// Colour of a row in the charts.
fn row_color(row: &Row) -> RGBColor {
    match row.kind {
        Kind::Baseline(_) => RGBColor(200, 30, 30),
        Kind::Reference => RGBColor(120, 120, 120),
        Kind::Format(_) if row.name.starts_with("auto") => RGBColor(20, 150, 40),
        Kind::Format(_) => RGBColor(30, 80, 200),
    }
}

/// Cost (x, log) against wrong pixels (y, log; 0 drawn at ½ and labelled 0),
/// with the Pareto front: the rows no other row beats on both.
fn pareto(
    path: &Path,
    title: &str,
    x_desc: &str,
    report: &SceneReport,
    points: &[(&Row, f64)],
) -> Result<()> {
    let pixels = report.image.pixels().max(1) as f64;
    let wrong = |row: &Row| row.accuracy.as_ref().map_or(0.0, |a| a.wrong() as f64);
    let y_of = |row: &Row| wrong(row).max(0.5);
    let (lo, hi) = points.iter().fold((f64::MAX, 0.0f64), |(lo, hi), &(_, x)| {
        (lo.min(x), hi.max(x))
    });
    let (lo, hi) = if lo <= hi && lo > 0.0 {
        (lo / 1.6, hi * 1.6)
    } else {
        (0.1, 10.0)
    };

    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FONT, 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d((lo..hi).log_scale(), (0.3..pixels * 2.0).log_scale())?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc("pixels wrong against the f64 reference")
        .x_label_formatter(&|x| crate::report::short(*x))
        .y_label_formatter(&|y| format!("{y:.0}"))
        .label_style((FONT, 13))
        .draw()?;

    // The front: by increasing cost, each row that is more accurate than
    // every cheaper one (rows without accuracy, the reference, excluded).
    let mut by_cost: Vec<(f64, f64)> = points
        .iter()
        .filter(|(row, _)| row.accuracy.is_some())
        .map(|&(row, x)| (x, y_of(row)))
        .collect();
    by_cost.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut front = Vec::new();
    let mut best = f64::MAX;
    for (x, y) in by_cost {
        if y < best {
            if let Some(&(_, prev)) = front.last() {
                front.push((x, prev)); // a step: cost rises before error falls
            }
            front.push((x, y));
            best = y;
        }
    }
    chart
        .draw_series(LineSeries::new(
            front,
            ShapeStyle::from(&BLACK.mix(0.5)).stroke_width(2),
        ))?
        .label("Pareto front")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.mix(0.5)));

    // The zero line: exact renders sit on it.
    chart.draw_series(LineSeries::new([(lo, 0.5), (hi, 0.5)], BLACK.mix(0.25)))?;
    chart.draw_series(std::iter::once(Text::new(
        "exact (0 wrong)",
        (lo, 0.5),
        (FONT, 12).into_font().color(&BLACK.mix(0.6)),
    )))?;
    // Labels of nearby points are staggered vertically so that they stay
    // readable: by increasing cost, each takes the next of four offsets.
    let mut ordered: Vec<(&Row, f64)> = points.to_vec();
    ordered.sort_by(|a, b| a.1.total_cmp(&b.1));
    for (i, &(row, x)) in ordered.iter().enumerate() {
        let color = row_color(row);
        let y = if row.accuracy.is_some() {
            y_of(row)
        } else {
            0.5
        };
        let dy = [-22, 8, -38, 24][i % 4];
        let marker = EmptyElement::at((x, y))
            + Circle::new((0, 0), 6, color.filled())
            + PathElement::new(vec![(0, 0), (6, dy + 6)], color.mix(0.5))
            + Text::new(
                row.name.clone(),
                (7, dy),
                (FONT, 14).into_font().color(&color),
            );
        chart.draw_series(std::iter::once(marker))?;
    }
    for (label, color) in [
        ("format", RGBColor(30, 80, 200)),
        ("auto", RGBColor(20, 150, 40)),
        ("baseline", RGBColor(200, 30, 30)),
    ] {
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
            .label(label)
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, color.filled()));
    }
    chart
        .configure_series_labels()
        .label_font((FONT, 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    let refused: Vec<&str> = report
        .rows
        .iter()
        .filter(|r| r.verdict.starts_with("refused"))
        .map(|r| r.name.as_str())
        .collect();
    if !refused.is_empty() {
        let note = format!("refused, not plotted: {}", refused.join(", "));
        root.draw(&Text::new(note, (80, 575), (FONT, 14)))?;
    }
    root.present()?;
    Ok(())
}

/// The reference render, dimmed, with each wrong pixel marked: red away
/// from silhouettes, yellow on them. Sparse interior errors also get a ring
/// so that a single wrong pixel in a large frame can be found.
fn heatmap(path: &Path, title: &str, report: &SceneReport, marks: &[Mark]) -> Result<()> {
    let (w, h) = (report.image.width, report.image.height);
    let scale = (512 / w.max(h)).max(1);
    let top = 36;
    let root = BitMapBackend::new(path, (w * scale + 20, h * scale + top + 10)).into_drawing_area();
    root.fill(&WHITE)?;
    root.draw(&Text::new(title.to_string(), (10, 8), (FONT, 16)))?;
    let image: DrawingArea<_, Shift> = root.margin(top, 10, 10, 10);
    let dim = |c: Rgb888| RGBColor(dim_channel(c.r()), dim_channel(c.g()), dim_channel(c.b()));
    let interior: Vec<(i32, i32)> = marks
        .iter()
        .enumerate()
        .filter(|&(_, m)| *m == Mark::Interior)
        .map(|(i, _)| ((i as u32 % w * scale) as i32, (i as u32 / w * scale) as i32))
        .collect();
    for (i, (&color, &mark)) in report.image.colors.iter().zip(marks).enumerate() {
        let (x, y) = ((i as u32 % w) * scale, (i as u32 / w) * scale);
        let c = match mark {
            Mark::Right => dim(color),
            Mark::Silhouette => RGBColor(255, 220, 0),
            Mark::Interior => RGBColor(255, 0, 0),
        };
        for dy in 0..scale {
            for dx in 0..scale {
                image.draw_pixel(((x + dx) as i32, (y + dy) as i32), &c)?;
            }
        }
    }
    if !interior.is_empty() && interior.len() < 200 {
        let half = (scale / 2) as i32;
        for (x, y) in interior {
            image.draw(&Circle::new(
                (x + half, y + half),
                6 + scale as i32,
                ShapeStyle::from(RGBColor(255, 0, 0)).stroke_width(1),
            ))?;
        }
    }
    root.present()?;
    Ok(())
}

/// 40 % of the colour, so that the marks stand out.
fn dim_channel(c: u8) -> u8 {
    (u16::from(c) * 2 / 5) as u8
}

/// ns/pixel against spheres (linear axes: a straight line is linear
/// growth) or against pixels (log x: a flat line is a constant cost).
fn scaling(path: &Path, axis: Axis, curves: &[&Curve]) -> Result<()> {
    let xs = curves.iter().flat_map(|c| c.points.iter().map(|p| p.x));
    let (x_lo, x_hi) = xs.fold((f64::MAX, 0.0f64), |(lo, hi), x| (lo.min(x), hi.max(x)));
    let y_hi = curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.ns_per_pixel))
        .fold(0.0f64, f64::max)
        * 1.1;
    let palette = [
        RGBColor(200, 30, 30),
        RGBColor(230, 120, 20),
        RGBColor(150, 60, 150),
        RGBColor(30, 80, 200),
        RGBColor(20, 160, 160),
        RGBColor(90, 90, 90),
        RGBColor(20, 150, 40),
    ];
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let (title, x_desc) = match axis {
        Axis::Spheres => ("Host cost against spheres in the scene", "spheres"),
        Axis::Pixels => ("Host cost against resolution (bench scene)", "pixels (log)"),
    };
    let caption = (FONT, 22);
    macro_rules! body {
        ($chart:expr) => {{
            let mut chart = $chart;
            chart
                .configure_mesh()
                .x_desc(x_desc)
                .y_desc("ns per pixel")
                .x_label_formatter(&|x| crate::report::short(*x))
                .y_label_formatter(&|y| crate::report::short(*y))
                .label_style((FONT, 13))
                .draw()?;
            for (curve, color) in curves.iter().zip(palette.iter().cycle()) {
                let color = *color;
                let pts: Vec<(f64, f64)> =
                    curve.points.iter().map(|p| (p.x, p.ns_per_pixel)).collect();
                chart
                    .draw_series(LineSeries::new(
                        pts.clone(),
                        ShapeStyle::from(color).stroke_width(2),
                    ))?
                    .label(format!(
                        "{} (k = {:.2})",
                        curve.series.name(),
                        curve.exponent
                    ))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
                chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled())))?;
                // Flagged steps get a hollow ring.
                let flagged = curve
                    .flags
                    .iter()
                    .zip(&pts)
                    .filter(|(f, _)| f.is_some())
                    .map(|(_, &p)| Circle::new(p, 9, color));
                chart.draw_series(flagged)?;
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .label_font((FONT, 14))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()?;
        }};
    }
    match axis {
        Axis::Spheres => body!(
            ChartBuilder::on(&root)
                .caption(title, caption)
                .margin(15)
                .x_label_area_size(45)
                .y_label_area_size(60)
                .build_cartesian_2d(0.0..x_hi * 1.05, 0.0..y_hi)?
        ),
        Axis::Pixels => body!(
            ChartBuilder::on(&root)
                .caption(title, caption)
                .margin(15)
                .x_label_area_size(45)
                .y_label_area_size(60)
                .build_cartesian_2d((x_lo / 1.5..x_hi * 1.5).log_scale(), 0.0..y_hi)?
        ),
    }
    root.draw(&Text::new(
        "k: fitted exponent of frame time; rings: steps flagged as not linear".to_string(),
        (80, 578),
        (FONT, 13),
    ))?;
    root.present()?;
    Ok(())
}
