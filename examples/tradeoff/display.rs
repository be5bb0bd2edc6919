//! A frame on a real display controller (issue 14): `scenes/oled.toml`
//! (128×64) drawn by the `oled` firmware on QEMU's `lm3s6965evb`, a
//! Cortex-M3, through the SSD0323 driver (`firmware/src/ssd0323.rs`) and
//! the SSI0 registers: by fixray's `auto`, by the straightforward f32 loop,
//! and as a blank frame, the driver's share.
//!
//! Each figure is the whole run of a `frame-only` build, counted by QEMU's
//! TCG plugin: reset, the panel's init, the setup, the frame with every SPI
//! byte and its FIFO polling, and the report line. `firmware/oled-ci.sh`
//! boots the same builds, checks their pictures against the host's, and
//! checks that the committed figures (`oled.csv`) are this code's; the
//! README quotes the block `oled-frame` ([`crate::report::quotable`]).

use std::fmt::Write as _;

use crate::firmware::{self, Firmware, M3};
use crate::report::{quotable, short};

/// The line the firmware prints once its frame is on the panel.
const CUE: &str = "oled: frame drawn";

/// One counted build of the `oled` firmware.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Build {
    /// Short name, for the CSV: `auto`, `textbook_f32`, `blank`.
    pub key: &'static str,
    /// The firmware's cargo features.
    pub features: &'static str,
    /// The table's first column.
    pub label: &'static str,
}

const AUTO: Build = Build {
    key: "auto",
    features: "frame-only",
    label: "fixray `auto`",
};
const TEXTBOOK: Build = Build {
    key: "textbook_f32",
    features: "textbook_f32,frame-only",
    label: "*textbook_f32*: the straightforward f32 loop (soft-float)",
};
const BLANK: Build = Build {
    key: "blank",
    features: "blank-frame,frame-only",
    label: "blank frame (`clear(Gray4::BLACK)`): the driver and SPI alone",
};

/// The builds, in the table's order.
pub const BUILDS: [Build; 3] = [AUTO, TEXTBOOK, BLANK];

/// What one counted run printed.
#[derive(Debug, Clone, PartialEq)]
pub struct Count {
    /// `format=`: the format `auto` picked, or the baseline's name.
    pub format: String,
    /// Pixels of the frame.
    pub pixels: u64,
    /// SPI bytes of the frame: the window and the pixel data.
    pub bytes: u64,
    /// The plugin's count of the whole run.
    pub instructions: u64,
}

impl Count {
    fn per_pixel(&self) -> f64 {
        self.instructions as f64 / self.pixels.max(1) as f64
    }
}

/// The section's measurements, or why there are none.
#[derive(Debug)]
pub enum Frames {
    /// No firmware run at all, and the reason (`--quick`, `--no-firmware`,
    /// no QEMU, no C compiler for the plugin).
    Skipped(String),
    /// Each build's count, or why that build has none.
    Measured(Vec<(Build, Result<Count, String>)>),
}

/// Builds and counts every build of [`BUILDS`], unless `firmware` cannot
/// run at all.
pub fn measure(firmware: &Firmware, mut each: impl FnMut(&Build)) -> Frames {
    if let Some(reason) = firmware.unavailable() {
        return Frames::Skipped(reason.to_string());
    }
    if !firmware.has_feature("blank-frame") {
        return Frames::Skipped("the firmware has no `blank-frame` feature".into());
    }
    let runs = BUILDS
        .iter()
        .map(|build| {
            each(build);
            let counted = firmware
                .count_until(&M3, "oled", build.features, CUE)
                .and_then(|output| parse(&output));
            (*build, counted)
        })
        .collect();
    Frames::Measured(runs)
}

/// The `format=`, `pixels=`, `bytes=` and `insns=` of a counted run.
fn parse(output: &str) -> Result<Count, String> {
    let number = |key: &str| {
        firmware::value(output, key)
            .and_then(|v| v.parse::<u64>().ok())
            .ok_or_else(|| format!("no {key}= in the output: {:?}", output.trim()))
    };
    Ok(Count {
        format: firmware::value(output, "format")
            .ok_or_else(|| format!("no format= in the output: {:?}", output.trim()))?
            .to_string(),
        pixels: number("pixels")?,
        bytes: number("bytes")?,
        instructions: number("insns")?,
    })
}

/// `n` with a space between groups of three digits, as the README writes
/// counts.
fn grouped(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(c);
    }
    out
}

/// The count of `build`, if it ran.
fn count<'a>(runs: &'a [(Build, Result<Count, String>)], build: &Build) -> Option<&'a Count> {
    runs.iter()
        .find(|(b, _)| b == build)
        .and_then(|(_, r)| r.as_ref().ok())
}

/// The block between the markers: the table and what it says.
fn block(frames: &Frames) -> String {
    let runs = match frames {
        Frames::Skipped(reason) => return format!("Not measured: {reason}.\n"),
        Frames::Measured(runs) => runs,
    };
    let anchor = count(runs, &TEXTBOOK);
    let mut out = String::new();
    let _ = writeln!(
        out,
        "| whole run on the Cortex-M3, through the same driver | instructions | per pixel | ÷ textbook_f32 |"
    );
    let _ = writeln!(out, "|---|---:|---:|---:|");
    let mut reasons = Vec::new();
    for (build, counted) in runs {
        let label = if *build == AUTO {
            let format = counted.as_ref().map_or("?", |c| c.format.as_str());
            format!("{} (= {format})", build.label)
        } else {
            build.label.to_string()
        };
        match counted {
            Ok(c) => {
                let ratio = anchor.map_or("n/a".into(), |a| {
                    format!("{:.3}", c.instructions as f64 / a.instructions as f64)
                });
                let _ = writeln!(
                    out,
                    "| {label} | {} | {:.1} | {ratio} |",
                    grouped(c.instructions),
                    c.per_pixel()
                );
            }
            Err(reason) => {
                reasons.push(reason.clone());
                let n = reasons.len();
                let _ = writeln!(out, "| {label} | n/a [{n}] | n/a [{n}] | n/a |");
            }
        }
    }
    for (i, reason) in reasons.iter().enumerate() {
        let _ = writeln!(out, "\n[{}] {reason}", i + 1);
    }
    if let (Some(fast), Some(slow), Some(blank)) = (count(runs, &AUTO), anchor, count(runs, &BLANK))
    {
        let render = fast.instructions.saturating_sub(blank.instructions);
        let _ = writeln!(
            out,
            "\nThe straightforward f32 loop takes {}× fixray's instructions for the same frame \
             through the same driver. A blank frame, the same window and {} SPI bytes after the \
             same reset and init with no scene, takes {} of fixray's {} ({:.0} %); the rest, \
             {} ({:.1} per pixel), is what fixray adds: its setup, the tracing and the Gray4 \
             conversion.",
            short(slow.instructions as f64 / fast.instructions as f64),
            grouped(blank.bytes),
            grouped(blank.instructions),
            grouped(fast.instructions),
            100.0 * blank.instructions as f64 / fast.instructions as f64,
            grouped(render),
            render as f64 / fast.pixels.max(1) as f64,
        );
    }
    out
}

/// The report's section, the quoted block between its markers. `alone`:
/// made by `--display-only`, not by the run the rest of the report is from.
pub fn markdown(frames: &Frames, alone: bool) -> String {
    let made = if alone {
        " This section was rerun alone (`-- --display-only`); the rest of the report is the \
         full run's."
    } else {
        ""
    };
    format!(
        "{HEADING}\n\n\
         `scenes/oled.toml` (128×64) drawn by the `oled` firmware on QEMU's `lm3s6965evb`, a \
         Cortex-M3, through the SSD0323 driver (`firmware/src/ssd0323.rs`) and the SSI0 \
         registers. Each count is the whole run of a `frame-only` build under QEMU's TCG plugin \
         (`firmware/qemu-plugin/icount.c`): reset, the panel's init, setup, the frame with every \
         SPI byte and its FIFO polling, and the report line. `firmware/oled-ci.sh` checks that \
         these builds put the host's picture on the panel.{made}\n\n{}",
        quotable(QUOTED, &block(frames))
    )
}

/// The name of the block that the README quotes verbatim.
const QUOTED: &str = "oled-frame";

/// The section's heading, which [`replace_section`] looks for.
const HEADING: &str = "## A frame on a real display controller (issue 14)";

/// `report` with its display section replaced by `section`, or, in a
/// report that has none, with `section` before its `## Scaling` heading
/// (`None` without one).
pub fn replace_section(report: &str, section: &str) -> Option<String> {
    let (head, tail) = match report.find(HEADING) {
        Some(start) => {
            let after = start + HEADING.len();
            let end = report[after..]
                .find("\n## ")
                .map_or(report.len(), |i| after + i + 1);
            (&report[..start], &report[end..])
        }
        None => report.split_at(report.find("## Scaling")?),
    };
    Some(format!("{head}{section}\n{tail}"))
}

/// `oled.csv`: one line per build, empty fields where it did not run.
pub fn csv(frames: &Frames) -> String {
    let mut out = String::from(
        "build,features,format,instructions,pixels,instructions_per_pixel,spi_bytes,ratio_vs_textbook_f32,note\n",
    );
    let quote = |s: &str| format!("\"{}\"", s.replace('"', "\"\""));
    let runs = match frames {
        Frames::Skipped(reason) => {
            for build in BUILDS {
                let _ = writeln!(
                    out,
                    "{},{},,,,,,,{}",
                    build.key,
                    quote(build.features),
                    quote(reason)
                );
            }
            return out;
        }
        Frames::Measured(runs) => runs,
    };
    let anchor = count(runs, &TEXTBOOK);
    for (build, counted) in runs {
        match counted {
            Ok(c) => {
                let ratio = anchor.map_or(String::new(), |a| {
                    format!("{:.4}", c.instructions as f64 / a.instructions as f64)
                });
                let _ = writeln!(
                    out,
                    "{},{},{},{},{},{:.4},{},{ratio},",
                    build.key,
                    quote(build.features),
                    c.format,
                    c.instructions,
                    c.pixels,
                    c.per_pixel(),
                    c.bytes
                );
            }
            Err(reason) => {
                let _ = writeln!(
                    out,
                    "{},{},,,,,,,{}",
                    build.key,
                    quote(build.features),
                    quote(reason)
                );
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_digits_in_threes() {
        assert_eq!(grouped(0), "0");
        assert_eq!(grouped(999), "999");
        assert_eq!(grouped(1000), "1 000");
        assert_eq!(grouped(33_763_407), "33 763 407");
    }

    #[test]
    fn parses_a_counted_run() {
        let out = "QEMU 7.2 monitor\nformat=i6f10 machine=lm3s6965evb pixels=8192 bytes=4102\noled: frame drawn\ninsns=922995\n";
        let c = parse(out).unwrap();
        assert_eq!(
            (c.format.as_str(), c.pixels, c.bytes, c.instructions),
            ("i6f10", 8192, 4102, 922_995)
        );
        assert!(parse("oled: frame drawn\n").is_err());
    }

    #[test]
    fn a_skipped_section_says_why_between_its_markers() {
        let md = markdown(&Frames::Skipped("skipped by --quick".into()), false);
        assert!(md.contains(
            "<!-- report:oled-frame:begin -->\nNot measured: skipped by --quick.\n<!-- report:oled-frame:end -->\n"
        ));
        let csv = csv(&Frames::Skipped("no QEMU".into()));
        assert_eq!(csv.lines().count(), 1 + BUILDS.len());
    }

    #[test]
    fn the_section_goes_before_scaling_or_in_place_of_itself() {
        let report = "# R\n\n## Targets\n\nt\n\n## Scaling\n\ns\n";
        let once = replace_section(
            report,
            "## A frame on a real display controller (issue 14)\n\nA\n",
        )
        .unwrap();
        assert_eq!(
            once,
            "# R\n\n## Targets\n\nt\n\n## A frame on a real display controller (issue 14)\n\nA\n\n## Scaling\n\ns\n"
        );
        let twice = replace_section(
            &once,
            "## A frame on a real display controller (issue 14)\n\nA\n",
        )
        .unwrap();
        assert_eq!(twice, once);
        assert!(replace_section("# R\n", "x").is_none());
    }

    #[test]
    fn the_table_has_the_ratio_against_the_f32_loop() {
        let c = |format: &str, instructions| {
            Ok(Count {
                format: format.into(),
                pixels: 8192,
                bytes: 4102,
                instructions,
            })
        };
        let frames = Frames::Measured(vec![
            (AUTO, c("i6f10", 1_000_000)),
            (TEXTBOOK, c("textbook_f32", 40_000_000)),
            (BLANK, Err("build failed".into())),
        ]);
        let md = markdown(&frames, false);
        assert!(md.contains("| fixray `auto` (= i6f10) | 1 000 000 | 122.1 | 0.025 |"));
        assert!(md.contains("| 40 000 000 | 4882.8 | 1.000 |"));
        assert!(md.contains("n/a [1]") && md.contains("[1] build failed"));
    }
}
