//! `gray4 SCENE.toml OUT.pgm`: the host's Gray4 render of a scene, for
//! comparison with a 16-level panel (`firmware/oled-ci.sh`, issue 14).
//!
//! Renders in the format `fixray::auto_format` picks (as the oled firmware
//! does at build time) through `Renderer::draw` into a `DrawTarget<Color =
//! Gray4>`: the colour conversion is embedded-graphics' own `Gray4::from(Rgb888)`,
//! the one the firmware's SSD0323 driver gets too. Writes a binary PGM
//! (P5) whose maxval is 15, so each byte is the panel's grey level 0..=15,
//! and prints the format and size.

use std::convert::Infallible;
use std::process::ExitCode;

use embedded_graphics::pixelcolor::{Gray4, GrayColor};
use embedded_graphics::prelude::*;
use fixray::{
    FileScene, FormatVisitor, Real, Renderer, SCENE_FILE_CAPACITY, auto_format, with_format,
};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [scene, out] = args.as_slice() else {
        eprintln!("usage: gray4 SCENE.toml OUT.pgm");
        return ExitCode::from(2);
    };
    match run(scene, out) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("gray4: {message}");
            ExitCode::from(2)
        }
    }
}

fn run(scene: &str, out: &str) -> Result<(), String> {
    let scene = fixray::load_scene(std::path::Path::new(scene)).map_err(|e| e.to_string())?;
    let format = auto_format(&scene);
    let frame = with_format(format, RenderIn { scene: &scene })?;
    let mut pgm = format!("P5\n{} {}\n15\n", frame.size.width, frame.size.height).into_bytes();
    pgm.extend_from_slice(&frame.levels);
    std::fs::write(out, pgm).map_err(|e| format!("{out}: {e}"))?;
    println!(
        "{format} {}x{} gray4 levels to {out}",
        frame.size.width, frame.size.height
    );
    Ok(())
}

/// Renders the scene in the visited format into a [`Levels`] target.
struct RenderIn<'a> {
    scene: &'a FileScene,
}

impl FormatVisitor for RenderIn<'_> {
    type Output = Result<Levels, String>;

    fn visit<S: Real>(self) -> Self::Output {
        let scene = self
            .scene
            .to_format::<S, SCENE_FILE_CAPACITY>()
            .map_err(|e| e.to_string())?;
        let renderer = Renderer::new(&scene);
        let size = renderer.size();
        let pixels = usize::try_from(size.width * size.height).map_err(|e| e.to_string())?;
        let mut frame = Levels {
            size,
            levels: vec![0; pixels],
        };
        let Ok(()) = renderer.draw(&mut frame);
        Ok(frame)
    }
}

/// A Gray4 frame: one grey level (0..=15) per pixel, row-major.
struct Levels {
    size: Size,
    levels: Vec<u8>,
}

impl OriginDimensions for Levels {
    fn size(&self) -> Size {
        self.size
    }
}

impl DrawTarget for Levels {
    type Color = Gray4;
    type Error = Infallible;

    fn draw_iter<I: IntoIterator<Item = Pixel<Gray4>>>(
        &mut self,
        pixels: I,
    ) -> Result<(), Infallible> {
        for Pixel(p, color) in pixels {
            // Pixels outside the frame are dropped, as a display would.
            if let (Ok(x), Ok(y)) = (u32::try_from(p.x), u32::try_from(p.y))
                && x < self.size.width
                && y < self.size.height
            {
                self.levels[(y * self.size.width + x) as usize] = color.luma();
            }
        }
        Ok(())
    }
}
