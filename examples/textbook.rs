//! `textbook SCENE.toml --out FILE.ppm|FILE.png`
//!
//! The host anchor of the speed claims: the straightforward f64 loop of
//! [`fixray::baseline::textbook_f64`] as a whole process, doing what
//! `render` does (load and validate the scene, render every pixel, write
//! the image atomically) and nothing else. It makes none of the renderer's
//! guarantees. The trade-off report times both processes in the same run.
//!
//! Errors exit with status 2 and one line on stderr, as `render`'s do.

use std::path::PathBuf;
use std::process::ExitCode;

use fixray::baseline::textbook_f64;

#[path = "shared/image_file.rs"]
mod image_file;

use image_file::{RgbBuffer, image_kind, write_image};

const USAGE: &str = "usage: textbook SCENE.toml --out FILE.ppm|FILE.png";

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("textbook: {}", message.replace(['\n', '\r'], " "));
            ExitCode::from(2)
        }
    }
}

fn run() -> Result<(), String> {
    let args: Vec<_> = std::env::args_os().skip(1).collect();
    let [scene, flag, out] = args.as_slice() else {
        return Err(USAGE.to_owned());
    };
    if flag != "--out" {
        return Err(USAGE.to_owned());
    }
    let out = PathBuf::from(out);
    if image_kind(&out).is_none() {
        return Err(format!(
            "--out {}: the file name must end in .png or .ppm",
            out.display()
        ));
    }
    let scene = fixray::load_scene(&PathBuf::from(scene)).map_err(|e| e.to_string())?;
    let mut frame = RgbBuffer::new(scene.camera().size())?;
    let Ok(()) = textbook_f64(&scene, &mut frame);
    write_image(&out, &frame)
}
