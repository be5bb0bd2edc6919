//! Cortex-M numbers from the QEMU firmware in `firmware/`.
//!
//! The firmware renders `scenes/bench.toml` once in the format named by a
//! cargo feature and prints `checksum=0x… pixels=N` and `stack=N` through
//! semihosting. Instructions per pixel are those of the whole run of the
//! `frame-only` build (setup, the frame and the checksum line, nothing
//! else), counted exactly by QEMU's TCG plugin
//! (`firmware/qemu-plugin/icount.c`), as `firmware/ci.sh` counts them:
//! the counts are exact and repeatable, so one run per build suffices.
//!
//! The `oled` firmware (issue 14) runs on [`M3`] and idles with its frame
//! on the panel instead of exiting: [`Firmware::count_until`] quits QEMU
//! through its monitor once the firmware's last line is out, and the
//! plugin's count is read at QEMU's exit (see `crate::display`).
//!
//! Builds go to a target directory of this tool's own, so that they never
//! overwrite an ELF someone else is testing in `firmware/target`.

use std::fmt;
use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// A QEMU machine and the Rust target that runs on it.
#[derive(Debug, Clone, Copy)]
pub struct Machine {
    /// Short name for files and columns: `m0`, `m4f`.
    pub key: &'static str,
    /// The core, as in the report.
    pub label: &'static str,
    /// The Rust target triple.
    pub target: &'static str,
    /// `qemu-system-arm -machine` value.
    pub qemu: &'static str,
}

/// The two machines of the embedded issue.
pub const MACHINES: [Machine; 2] = [
    Machine {
        key: "m0",
        label: "Cortex-M0",
        target: "thumbv6m-none-eabi",
        qemu: "microbit",
    },
    Machine {
        key: "m4f",
        label: "Cortex-M4F",
        target: "thumbv7em-none-eabihf",
        qemu: "mps2-an386",
    },
];

/// The display firmware's machine (issue 14): the LM3S6965EVB with its
/// SSD0323 OLED on SSI0.
pub const M3: Machine = Machine {
    key: "m3",
    label: "Cortex-M3",
    target: "thumbv7m-none-eabi",
    qemu: "lm3s6965evb",
};

/// What one firmware run printed.
#[derive(Debug, Clone, PartialEq)]
pub struct FirmwareRun {
    /// FNV-1a over the Rgb565 frame.
    pub checksum: u32,
    /// Pixels rendered.
    pub pixels: u64,
    /// Instructions of the whole frame-only run: setup and the frame.
    pub instructions: u64,
    /// `instructions` over `pixels`.
    pub per_pixel: f64,
    /// Peak stack in bytes (`stack=`: setup or render, whichever is
    /// deeper), if the firmware reports it.
    pub stack: Option<u64>,
    /// Peak stack of the render alone (`render_stack=`), if reported.
    pub render_stack: Option<u64>,
    /// The format the build renders in (`format=`), if reported.
    pub format: Option<String>,
    /// The format it shades lit pixels in (`shading=`), if reported: a
    /// core's build can shade in another format than the host's render of
    /// the same row (the Cortex-M4F's lit `auto`, in hard-float f32).
    pub shading: Option<String>,
}

impl FirmwareRun {
    /// How this build shades, where that is not in its own format:
    /// `shaded in f32` (a baseline, `shading=none`, shades in its own).
    pub fn shading_note(&self) -> Option<String> {
        match (&self.format, &self.shading) {
            (Some(format), Some(shading)) if format != shading && shading != "none" => {
                Some(format!("shaded in {shading}"))
            }
            _ => None,
        }
    }
}

/// A firmware number, or why there is none.
#[derive(Debug, Clone, PartialEq)]
pub enum Mcu {
    /// The firmware ran and reported.
    Ran(FirmwareRun),
    /// No number, and the reason.
    NotAvailable(String),
}

impl Mcu {
    /// The run, if there is one.
    pub fn run(&self) -> Option<&FirmwareRun> {
        match self {
            Mcu::Ran(run) => Some(run),
            Mcu::NotAvailable(_) => None,
        }
    }
}

impl fmt::Display for Mcu {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Mcu::Ran(run) => write!(f, "{:.1}", run.per_pixel),
            Mcu::NotAvailable(_) => f.write_str("n/a"),
        }
    }
}

/// Builds and runs the firmware, or says why it cannot.
#[derive(Debug)]
pub struct Firmware {
    dir: PathBuf,
    target_dir: PathBuf,
    features: Vec<String>,
    /// Why nothing can run at all (no firmware crate, no QEMU, no C
    /// compiler for the counting plugin), if so.
    unavailable: Option<String>,
    /// The counting plugin, built in `target_dir`.
    plugin: PathBuf,
}

/// The longest a QEMU run may take: the slowest build (f64 soft-float on
/// the M0) renders the bench scene in a few seconds.
const RUN_TIMEOUT: Duration = Duration::from_secs(300);

impl Firmware {
    /// Looks for the firmware crate in `dir` and for `qemu-system-arm`.
    /// `disabled` carries the reason when the caller skips the MCU columns.
    pub fn new(dir: &Path, target_dir: &Path, disabled: Option<String>) -> Self {
        let mut firmware = Self {
            dir: dir.to_path_buf(),
            target_dir: target_dir.to_path_buf(),
            features: Vec::new(),
            unavailable: disabled,
            plugin: target_dir.join("icount.so"),
        };
        if firmware.unavailable.is_some() {
            return firmware;
        }
        match std::fs::read_to_string(dir.join("Cargo.toml")) {
            Err(e) => {
                firmware.unavailable = Some(format!(
                    "no firmware crate ({}: {e})",
                    dir.join("Cargo.toml").display()
                ))
            }
            Ok(text) => match text.parse::<toml::Table>() {
                Err(e) => firmware.unavailable = Some(format!("firmware/Cargo.toml: {e}")),
                Ok(table) => {
                    if let Some(features) = table.get("features").and_then(toml::Value::as_table) {
                        firmware.features = features.keys().cloned().collect();
                    }
                }
            },
        }
        if firmware.unavailable.is_none() {
            let qemu = Command::new("qemu-system-arm")
                .arg("--version")
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .status();
            if !qemu.is_ok_and(|s| s.success()) {
                firmware.unavailable =
                    Some("qemu-system-arm not found (apt-get install qemu-system-arm)".into());
            }
        }
        if firmware.unavailable.is_none() {
            add_targets();
            firmware.unavailable = firmware.build_plugin().err();
        }
        firmware
    }

    /// Compiles the counting plugin (`gcc -shared`).
    fn build_plugin(&self) -> Result<(), String> {
        std::fs::create_dir_all(&self.target_dir)
            .map_err(|e| format!("{}: {e}", self.target_dir.display()))?;
        let status = Command::new("gcc")
            .args(["-O2", "-shared", "-fPIC", "-o"])
            .arg(&self.plugin)
            .arg(self.dir.join("qemu-plugin/icount.c"))
            .stdin(Stdio::null())
            .status()
            .map_err(|e| format!("gcc, for the counting plugin: {e}"))?;
        if status.success() {
            Ok(())
        } else {
            Err(format!("gcc could not build the counting plugin: {status}"))
        }
    }

    /// Why no firmware number can be had at all, if so.
    pub fn unavailable(&self) -> Option<&str> {
        self.unavailable.as_deref()
    }

    /// Whether the firmware has a cargo feature named `feature`.
    pub fn has_feature(&self, feature: &str) -> bool {
        self.features.iter().any(|f| f == feature)
    }

    /// Builds the firmware with `feature` for `machine` and runs it once.
    pub fn measure(&self, machine: &Machine, feature: &str) -> Mcu {
        if let Some(reason) = &self.unavailable {
            return Mcu::NotAvailable(reason.clone());
        }
        // `feature` may name several, comma-separated (`lit,auto`).
        if let Some(missing) = feature.split(',').find(|f| !self.has_feature(f)) {
            return Mcu::NotAvailable(format!("firmware has no `{missing}` feature"));
        }
        let measured = self
            .build(machine, "bench", feature)
            .and_then(|elf| run_qemu(machine, &elf, None))
            .and_then(|mut run| {
                // The whole run of the frame-only build, counted exactly.
                let elf = self.build(machine, "bench", &format!("{feature},frame-only"))?;
                let counted = run_qemu(machine, &elf, Some(&self.plugin))?;
                if counted.checksum != run.checksum {
                    return Err(format!(
                        "the frame-only build of {feature} draws another frame on {}",
                        machine.qemu
                    ));
                }
                run.instructions = counted.instructions;
                run.per_pixel = counted.instructions as f64 / counted.pixels.max(1) as f64;
                Ok(run)
            });
        match measured {
            Ok(run) => Mcu::Ran(run),
            Err(reason) => Mcu::NotAvailable(reason),
        }
    }

    /// Counts the whole run of `bin` built with `features` for `machine`,
    /// which prints `cue` when it is done and then idles with no interrupt
    /// enabled (the core halts, so the count has ended). Returns what the
    /// firmware printed, with the plugin's `insns=N` line.
    pub fn count_until(
        &self,
        machine: &Machine,
        bin: &str,
        features: &str,
        cue: &str,
    ) -> Result<String, String> {
        if let Some(reason) = &self.unavailable {
            return Err(reason.clone());
        }
        let elf = self.build(machine, bin, features)?;
        count_until(machine, &elf, &self.plugin, cue)
    }

    fn build(&self, machine: &Machine, bin: &str, feature: &str) -> Result<PathBuf, String> {
        let output = Command::new("cargo")
            .current_dir(&self.dir)
            .args([
                "build",
                "--release",
                "--quiet",
                "--target",
                machine.target,
                "--bin",
                bin,
                "--features",
                feature,
                "--target-dir",
            ])
            .arg(&self.target_dir)
            .stdin(Stdio::null())
            .output()
            .map_err(|e| format!("cargo: {e}"))?;
        if !output.status.success() {
            let stderr = String::from_utf8_lossy(&output.stderr);
            let first = stderr
                .lines()
                .find(|l| l.contains("error"))
                .unwrap_or("no message");
            return Err(format!(
                "firmware build failed ({feature}, {}): {first}",
                machine.target
            ));
        }
        let elf = self
            .target_dir
            .join(machine.target)
            .join("release")
            .join(bin);
        if elf.is_file() {
            Ok(elf)
        } else {
            Err(format!("no ELF at {}", elf.display()))
        }
    }
}

/// Runs `elf` on `machine` under QEMU, with the counting `plugin` if
/// given (its `insns=N` becomes the run's instructions).
fn run_qemu(machine: &Machine, elf: &Path, plugin: Option<&Path>) -> Result<FirmwareRun, String> {
    let mut command = Command::new("qemu-system-arm");
    command
        .args([
            "-machine",
            machine.qemu,
            "-nographic",
            "-semihosting-config",
            "enable=on,target=native",
        ])
        .args(["-icount", "shift=0", "-kernel"])
        .arg(elf);
    if let Some(plugin) = plugin {
        command.arg("-plugin").arg(plugin).args(["-d", "plugin"]);
    }
    let mut child = command
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("qemu-system-arm: {e}"))?;
    let start = Instant::now();
    let status = loop {
        match child.try_wait() {
            Ok(Some(status)) => break status,
            Ok(None) if start.elapsed() > RUN_TIMEOUT => {
                // Our own child: end it by its handle, nothing broader.
                let _ = child.kill();
                let _ = child.wait();
                return Err(format!(
                    "QEMU ({}) did not finish in {} s",
                    machine.qemu,
                    RUN_TIMEOUT.as_secs()
                ));
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(20)),
            Err(e) => return Err(format!("waiting for QEMU: {e}")),
        }
    };
    let mut stdout = String::new();
    if let Some(mut out) = child.stdout.take() {
        let _ = out.read_to_string(&mut stdout);
    }
    // The plugin's `insns=` line goes to QEMU's log, on stderr.
    if let Some(mut err) = child.stderr.take() {
        let _ = err.read_to_string(&mut stdout);
    }
    if !status.success() {
        return Err(format!("firmware exited with {status} on {}", machine.qemu));
    }
    parse(&stdout).ok_or_else(|| {
        format!(
            "firmware output lacks checksum= or instructions= lines: {:?}",
            stdout.trim()
        )
    })
}

/// How long [`count_until`] lets the core run on after the cue.
const SETTLE: Duration = Duration::from_millis(500);

/// Runs `elf` on `machine` under the counting `plugin` with QEMU's monitor
/// on stdin, waits for the line `cue`, then sends `quit`: the plugin prints
/// `insns=N` at QEMU's exit. Returns stdout and stderr together.
fn count_until(machine: &Machine, elf: &Path, plugin: &Path, cue: &str) -> Result<String, String> {
    let mut child = Command::new("qemu-system-arm")
        .args([
            "-machine",
            machine.qemu,
            "-display",
            "none",
            "-serial",
            "null",
        ])
        .args([
            "-monitor",
            "stdio",
            "-semihosting-config",
            "enable=on,target=native",
        ])
        .arg("-kernel")
        .arg(elf)
        .arg("-plugin")
        .arg(plugin)
        .args(["-d", "plugin"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("qemu-system-arm: {e}"))?;
    // Both streams line by line into one channel: the firmware's lines come
    // on stdout, the plugin's count on stderr.
    let (lines, received) = mpsc::channel();
    let readers: Vec<_> = [
        child
            .stdout
            .take()
            .map(|s| Box::new(s) as Box<dyn Read + Send>),
        child
            .stderr
            .take()
            .map(|s| Box::new(s) as Box<dyn Read + Send>),
    ]
    .into_iter()
    .flatten()
    .map(|stream| {
        let lines = lines.clone();
        std::thread::spawn(move || {
            for line in BufReader::new(stream).lines().map_while(Result::ok) {
                // The monitor echoes its prompt before the firmware's text.
                let _ = lines.send(line.replace("(qemu) ", ""));
            }
        })
    })
    .collect();
    drop(lines);
    let mut output = String::new();
    let deadline = Instant::now() + RUN_TIMEOUT;
    let mut cued = false;
    while !cued {
        let left = deadline.saturating_duration_since(Instant::now());
        match received.recv_timeout(left) {
            Ok(line) => {
                cued = line.trim() == cue;
                output.push_str(&line);
                output.push('\n');
            }
            // Timed out, or QEMU closed both streams (it exited).
            Err(_) => break,
        }
    }
    if cued && let Some(stdin) = child.stdin.as_mut() {
        // The core reaches its `wfi` a few instructions after the cue and
        // then halts for good; quitting before it gets there would cut the
        // count short. Half a second is ample even on a loaded machine.
        std::thread::sleep(SETTLE);
        let _ = stdin.write_all(b"quit\n");
    }
    // QEMU quits at once on `quit`; past the deadline it is ended.
    let status = loop {
        match child.try_wait() {
            Ok(Some(status)) => break Some(status),
            Ok(None) if !cued || Instant::now() > deadline => {
                // Our own child: end it by its handle, nothing broader.
                let _ = child.kill();
                let _ = child.wait();
                break None;
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(20)),
            Err(e) => return Err(format!("waiting for QEMU: {e}")),
        }
    };
    for reader in readers {
        let _ = reader.join();
    }
    output.extend(received.try_iter().map(|line| line + "\n"));
    if !cued {
        return Err(format!(
            "no `{cue}` from {} on {} within {} s: {:?}",
            elf.display(),
            machine.qemu,
            RUN_TIMEOUT.as_secs(),
            output.trim()
        ));
    }
    match status {
        Some(status) if status.success() => Ok(output),
        Some(status) => Err(format!("QEMU exited with {status} on {}", machine.qemu)),
        None => Err(format!("QEMU did not quit on {}", machine.qemu)),
    }
}

/// The first `key=value` word of a firmware's output: its value.
pub fn value<'a>(output: &'a str, key: &str) -> Option<&'a str> {
    output.split_whitespace().find_map(|word| {
        word.strip_prefix(key)
            .and_then(|rest| rest.strip_prefix('='))
    })
}

/// Reads the `key=value` lines the firmware prints.
fn parse(output: &str) -> Option<FirmwareRun> {
    let value = |key: &str| value(output, key);
    let checksum = u32::from_str_radix(value("checksum")?.trim_start_matches("0x"), 16).ok()?;
    let pixels: u64 = value("pixels")?.parse().ok()?;
    // The counter's whole-run count, else the firmware's own frame count.
    let instructions: u64 = value("insns")
        .or_else(|| value("instructions"))?
        .parse()
        .ok()?;
    Some(FirmwareRun {
        checksum,
        pixels,
        instructions,
        per_pixel: instructions as f64 / pixels.max(1) as f64,
        stack: value("stack").and_then(|s| s.parse().ok()),
        render_stack: value("render_stack").and_then(|s| s.parse().ok()),
        format: value("format").map(str::to_owned),
        shading: value("shading").map(str::to_owned),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_contract_lines() {
        let out =
            "checksum=0x1234abcd pixels=16384\ninstructions=4915200 per_pixel=300.0\nstack=612\n";
        let run = parse(out).unwrap();
        assert_eq!(run.checksum, 0x1234_abcd);
        assert_eq!(
            (run.pixels, run.instructions, run.stack),
            (16384, 4_915_200, Some(612))
        );
        assert_eq!(run.per_pixel, 300.0);
        assert_eq!(run.shading_note(), None);
        let shaded = parse(&format!(
            "{out}format=i11f21 shading=f32 machine=mps2-an386\n"
        ))
        .unwrap();
        assert_eq!(shaded.shading_note().as_deref(), Some("shaded in f32"));
        let same = parse(&format!("{out}format=i11f21 shading=i11f21\n")).unwrap();
        assert_eq!(same.shading_note(), None);
        let baseline = parse(&format!("{out}format=lit_f32 shading=none\n")).unwrap();
        assert_eq!(baseline.shading_note(), None);
        // A counted frame-only run: the plugin's count wins.
        let counted = parse("checksum=0x1234abcd pixels=16384\ninsns=1638400\n").unwrap();
        assert_eq!(
            (counted.instructions, counted.per_pixel),
            (1_638_400, 100.0)
        );
        assert!(parse("checksum=0x12 pixels=1").is_none());
    }
}

/// Installs every core's Rust target, as `firmware/ci.sh` and
/// `firmware/oled-ci.sh` do: without one, each count of that core would be
/// a "build failed" row for want of `core`. Best effort: a toolchain
/// without rustup may have the targets already, and a missing one still
/// names itself in the build's error.
fn add_targets() {
    let targets = MACHINES.iter().chain([&M3]).map(|machine| machine.target);
    let _ = Command::new("rustup")
        .args(["target", "add"])
        .args(targets)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status();
}
