//! `textbook SCENE.toml --out FILE.ppm|FILE.png [--size WxH]`
//!
//! The host anchor of the speed claims: the straightforward f64 loop as a
//! whole process, doing what `render` does (load and validate the scene,
//! render every pixel, write the image atomically) and nothing else. It
//! makes none of the renderer's guarantees. The trade-off report times
//! both processes in the same run.
//!
//! The loop is the one the scene's model needs, so that no timing compares
//! an unlit loop with a lit render: the lecture's ambient-only
//! [`fixray::baseline::textbook_f64`] for an unlit scene, and for a lit one
//! (lights and a sphere with `diffuse` above 0) the straightforward f64
//! lit loop [`fixray::baseline::lit_f64`], shading and shadow rays
//! included. The output is the same either way: the whole frame, then the
//! image file.
//!
//! Exit status as `render`'s (see `shared/cli.rs`): 2 for a usage or input
//! error, 1 for a run-time failure, each with one line on stderr.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use fixray::baseline::{lit_f64, textbook_f64};

#[path = "shared/cli.rs"]
mod cli;
#[path = "shared/image_file.rs"]
mod image_file;

use cli::{Failure, Resolution};
use image_file::{RgbBuffer, image_kind, write_image};

/// The straightforward f64 loop as a whole process: renders a scene file
/// to a PNG or PPM image, for timing against `render`.
#[derive(Debug, Parser)]
#[command(name = "textbook", version)]
struct Options {
    /// The scene file (TOML, see the README's "Scene files").
    #[arg(value_name = "SCENE.toml")]
    scene: PathBuf,
    /// The output image; its name must end in .png or .ppm (binary P6).
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Render WIDTHxHEIGHT pixels instead of the scene's resolution, with
    /// the same camera (each in 1..=16384).
    #[arg(long, value_name = "WxH")]
    size: Option<Resolution>,
}

fn main() -> ExitCode {
    match cli::parse::<Options>("textbook") {
        Ok(options) => cli::finish("textbook", run(&options)),
        Err(code) => code,
    }
}

fn run(options: &Options) -> Result<(), Failure> {
    if image_kind(&options.out).is_none() {
        return Err(Failure::usage(format_args!(
            "--out {}: the file name must end in .png or .ppm",
            options.out.display()
        )));
    }
    let mut scene = fixray::load_scene(&options.scene).map_err(Failure::usage)?;
    if let Some(Resolution { width, height }) = options.size {
        scene = scene
            .with_size(width, height)
            .map_err(|e| Failure::usage(format_args!("--size {width}x{height}: {e}")))?;
    }
    // The baseline draws whole frames, as the loop a user would write does;
    // a frame too large to allocate is a run-time failure.
    let mut frame = RgbBuffer::new(scene.camera().size()).map_err(Failure::Runtime)?;
    // The ambient loop ignores lights, so a lit scene takes the lit loop.
    let Ok(()) = if scene.is_lit() {
        lit_f64(&scene, &mut frame)
    } else {
        textbook_f64(&scene, &mut frame)
    };
    write_image(&options.out, &frame).map_err(Failure::Runtime)
}
