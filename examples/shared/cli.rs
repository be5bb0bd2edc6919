//! The command-line conventions every tool shares (issue 12): `clap` parses,
//! every failure is one line on stderr that names the problem, and the exit
//! status says whose fault it was.
//!
//! - 0: done (also `--help` and `--version`).
//! - 1: a run-time failure: the inputs were fine, but producing the output
//!   failed (the image cannot be written, stdout is closed, a child
//!   process failed).
//! - 2: a usage error: a bad option or value, or an input the user must
//!   fix (a scene file that cannot be read or is invalid, a format that
//!   cannot hold the scene, a size out of range).
#![allow(
    dead_code,
    reason = "every tool includes this file and uses a part of it"
)]

use std::fmt::Display;
use std::process::ExitCode;
use std::str::FromStr;

use clap::Parser;
use clap::error::ErrorKind;

/// Why a tool stopped: the message, and whether it is a usage error.
#[derive(Debug)]
pub enum Failure {
    /// Exit status 2: the command line or an input is wrong.
    Usage(String),
    /// Exit status 1: the job failed while producing its output.
    Runtime(String),
}

impl Failure {
    /// A usage error with `message`.
    pub fn usage(message: impl Display) -> Self {
        Self::Usage(message.to_string())
    }

    /// A run-time failure with `message`.
    pub fn runtime(message: impl Display) -> Self {
        Self::Runtime(message.to_string())
    }
}

/// Parses the process's arguments into `T`, or prints help or version
/// (exit 0) or one line naming the usage error (exit 2).
pub fn parse<T: Parser>(tool: &str) -> Result<T, ExitCode> {
    T::try_parse_from(std::env::args_os()).map_err(|error| match error.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
            // Help and version go to stdout; a closed pipe is not worth
            // more than a non-zero status.
            match error.print() {
                Ok(()) => ExitCode::SUCCESS,
                Err(_) => ExitCode::FAILURE,
            }
        }
        _ => exit(tool, Failure::Usage(one_line(&error))),
    })
}

/// Turns a tool's outcome into the exit status, printing a
/// failure as `tool: message` on one line.
pub fn finish(tool: &str, outcome: Result<(), Failure>) -> ExitCode {
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => exit(tool, failure),
    }
}

fn exit(tool: &str, failure: Failure) -> ExitCode {
    let (message, code) = match failure {
        Failure::Usage(message) => (message, 2),
        Failure::Runtime(message) => (message, 1),
    };
    // One line, whatever the message holds (a file name may contain a newline).
    eprintln!("{tool}: {}", message.replace(['\n', '\r'], " "));
    ExitCode::from(code)
}

/// clap's error without its usage block and tips, on one line, with a
/// pointer to `--help`: "unexpected argument '--colour' found; see --help".
fn one_line(error: &clap::Error) -> String {
    let text = error.render().to_string();
    let mut parts = Vec::new();
    for line in text.lines() {
        let line = line.trim();
        if line.starts_with("Usage:") || line.starts_with("For more information") {
            break;
        }
        if line.is_empty() || line.starts_with("tip:") {
            continue;
        }
        parts.push(line.strip_prefix("error: ").unwrap_or(line));
    }
    format!("{}; see --help", parts.join(" "))
}

/// A resolution given as `WxH` (`--size 640x480`), columns × rows. Its
/// range is checked by the scene (`Scene::with_size`), not here, so that
/// the limit lives in one place.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Resolution {
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
}

impl FromStr for Resolution {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        let (width, height) = text
            .split_once(['x', 'X'])
            .ok_or_else(|| format!("{text:?} is not WIDTHxHEIGHT, such as 640x480"))?;
        let number = |part: &str| {
            part.parse::<u32>()
                .map_err(|e| format!("{text:?}: {part:?} is not a pixel count: {e}"))
        };
        Ok(Self {
            width: number(width)?,
            height: number(height)?,
        })
    }
}
