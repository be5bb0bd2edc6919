//! A simulator window on a scene file: switch the number format with the
//! keys and see where it differs from the f64 reference.
//!
//! ```text
//! cargo run --example window --features simulator -- [SCENE.toml] [--format FORMAT] [--overlay]
//! ```
//!
//! - Left / Right cycle the format: f64, f32, i32f32, i16f16, i12f20, i8f8,
//!   auto (the default); 1–7 pick one directly.
//! - O toggles the overlay: magenta marks every pixel whose visible sphere
//!   differs from the f64 [`Reference`].
//! - Q or Escape quits.
//!
//! The status line under the image names the format and counts the
//! differing pixels (and how many of them are interior, i.e. not on a
//! reference silhouette). With `EG_SIMULATOR_DUMP=FILE.png` the first frame
//! is written to FILE and the program exits, which is how CI runs it
//! headless.

use std::path::PathBuf;
use std::process::ExitCode;

use embedded_graphics::mono_font::MonoTextStyle;
use embedded_graphics::mono_font::ascii::FONT_6X10;
use embedded_graphics::pixelcolor::Rgb888;
use embedded_graphics::prelude::*;
use embedded_graphics::primitives::{PrimitiveStyle, Rectangle};
use embedded_graphics::text::{Baseline, Text};
use embedded_graphics_simulator::sdl2::Keycode;
use embedded_graphics_simulator::{
    OutputSettingsBuilder, SimulatorDisplay, SimulatorEvent, Window,
};
use fixray::fixed::types::{I8F8, I12F20, I16F16, I32F32};
use fixray::{
    FileScene, Format, FormatVisitor, Real, Reference, Renderer, SCENE_FILE_CAPACITY, SceneError,
    auto_format, load_scene, with_format,
};

/// The scene shown when no file is named.
const DEFAULT_SCENE: &str = "scenes/demo.toml";

/// The formats the keys step through: the floats, fixed point from 64 bits
/// down to 16, then `auto`.
const CHOICES: [Choice; 7] = [
    Choice::Fixed(Format::F64),
    Choice::Fixed(Format::F32),
    Choice::Fixed(Format::of::<I32F32>()),
    Choice::Fixed(Format::of::<I16F16>()),
    Choice::Fixed(Format::of::<I12F20>()),
    Choice::Fixed(Format::of::<I8F8>()),
    Choice::Auto,
];

/// The number keys that pick `CHOICES[i]` directly.
const DIGITS: [Keycode; 7] = [
    Keycode::NUM_1,
    Keycode::NUM_2,
    Keycode::NUM_3,
    Keycode::NUM_4,
    Keycode::NUM_5,
    Keycode::NUM_6,
    Keycode::NUM_7,
];

/// Marks a pixel that differs from the reference, on the dimmed render.
const MARK: Rgb888 = Rgb888::MAGENTA;

/// Lines of status text under the image: the format, then the counts (or
/// a refusal, wrapped).
const STATUS_LINES: u32 = 4;
/// The 6×10 font's height plus a pixel of spacing.
const LINE_HEIGHT: u32 = 11;
/// The status lines with a pixel of padding above.
const STATUS_HEIGHT: u32 = STATUS_LINES * LINE_HEIGHT + 1;
/// Wide enough for a 40-character status line, whatever the image width.
const MIN_WIDTH: u32 = 242;
/// Larger frames would make a window (and a frame buffer) of gigabytes;
/// the `render` tool handles them.
const MAX_SIDE: u32 = 2048;
/// The window aims at about this many screen pixels across.
const TARGET_WINDOW_WIDTH: u32 = 800;

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("window: {message}");
            ExitCode::from(2)
        }
    }
}

/// A format to render in, or `auto`, resolved per scene.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Choice {
    Fixed(Format),
    Auto,
}

impl Choice {
    fn parse(name: &str) -> Option<Self> {
        match name {
            "auto" => Some(Choice::Auto),
            _ => name.parse().ok().map(Choice::Fixed),
        }
    }

    fn resolve(self, scene: &FileScene) -> Format {
        match self {
            Choice::Fixed(format) => format,
            Choice::Auto => auto_format(scene),
        }
    }
}

/// The command line.
#[derive(Debug)]
struct Args {
    scene: PathBuf,
    choice: Choice,
    overlay: bool,
}

impl Args {
    fn parse(mut args: impl Iterator<Item = String>) -> Result<Self, String> {
        let mut scene = None;
        let mut choice = Choice::Auto;
        let mut overlay = false;
        while let Some(arg) = args.next() {
            match arg.as_str() {
                "--format" => {
                    let name = args
                        .next()
                        .ok_or("--format needs a value (f64, f32, iNfM or auto)")?;
                    choice =
                        Choice::parse(&name).ok_or_else(|| format!("unknown format {name:?}"))?;
                }
                "--overlay" => overlay = true,
                _ if arg.starts_with('-') => return Err(format!("unknown option {arg:?}")),
                _ if scene.is_none() => scene = Some(PathBuf::from(arg)),
                _ => {
                    return Err(format!(
                        "unexpected argument {arg:?}: only one scene file is shown"
                    ));
                }
            }
        }
        Ok(Self {
            scene: scene.unwrap_or_else(|| PathBuf::from(DEFAULT_SCENE)),
            choice,
            overlay,
        })
    }
}

fn run() -> Result<(), String> {
    let args = Args::parse(std::env::args().skip(1))?;
    let scene = load_scene(&args.scene).map_err(|e| e.to_string())?;
    let size = scene.camera().size();
    if size.width > MAX_SIDE || size.height > MAX_SIDE {
        return Err(format!(
            "{}: {}×{} is too large for a window (at most {MAX_SIDE} a side); use the render tool",
            args.scene.display(),
            size.width,
            size.height
        ));
    }
    let dumps: Vec<PathBuf> = ["EG_SIMULATOR_DUMP", "EG_SIMULATOR_DUMP_RAW"]
        .iter()
        .filter_map(|v| std::env::var_os(v).map(PathBuf::from))
        .collect();
    for dump in &dumps {
        // The simulator panics if it cannot write the PNG: check the folder.
        let folder = dump.parent().filter(|p| !p.as_os_str().is_empty());
        if folder.is_some_and(|f| !f.is_dir()) {
            return Err(format!(
                "{}: no such folder to write the frame to",
                dump.display()
            ));
        }
    }
    let headless = !dumps.is_empty();
    let has_screen = ["DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER"]
        .iter()
        .any(|v| std::env::var_os(v).is_some());
    if !headless && !has_screen {
        // SDL would panic opening the window; say what to do instead.
        return Err("no display to open a window on (set DISPLAY, or EG_SIMULATOR_DUMP=FILE.png to write one frame)".into());
    }

    let reference = Reference::new(&scene);
    let display_size = Size::new(size.width.max(MIN_WIDTH), size.height + STATUS_HEIGHT);
    let mut display = SimulatorDisplay::<Rgb888>::new(display_size);
    let scale = (TARGET_WINDOW_WIDTH / display_size.width).clamp(1, 4);
    let settings = OutputSettingsBuilder::new().scale(scale).build();
    let mut window = Window::new(&format!("fixray: {}", args.scene.display()), &settings);

    let mut index = CHOICES.iter().position(|&c| c == args.choice);
    let mut choice = args.choice;
    let mut overlay = args.overlay;
    let mut frame = Frame::render(&scene, &reference, choice, &mut display);
    frame.show(&mut display, overlay);

    loop {
        window.update(&display);
        let mut next = None;
        let mut toggle = false;
        for event in window.events() {
            match event {
                SimulatorEvent::Quit => return Ok(()),
                SimulatorEvent::KeyDown { keycode, .. } => match keycode {
                    Keycode::ESCAPE | Keycode::Q => return Ok(()),
                    Keycode::O => toggle = !toggle,
                    // Several presses in one batch of events add up.
                    Keycode::RIGHT => next = Some(cycle(next.or(index), true)),
                    Keycode::LEFT => next = Some(cycle(next.or(index), false)),
                    key => {
                        if let Some(i) = DIGITS.iter().position(|&d| d == key) {
                            next = Some(i);
                        }
                    }
                },
                _ => {}
            }
        }
        // Both can arrive in one batch of events: apply both.
        if toggle {
            overlay = !overlay;
        }
        if let Some(i) = next.filter(|&i| Some(i) != index) {
            index = Some(i);
            choice = CHOICES.get(i).copied().unwrap_or(Choice::Auto);
            frame = Frame::render(&scene, &reference, choice, &mut display);
        }
        if toggle || next.is_some() {
            frame.show(&mut display, overlay);
        }
    }
}

/// The choice after (or before) `from`, wrapping around; a format given on
/// the command line that is not in the list steps to the list's ends.
fn cycle(from: Option<usize>, forward: bool) -> usize {
    let n = CHOICES.len();
    match (from, forward) {
        (Some(i), true) => (i + 1) % n,
        (Some(i), false) => (i + n - 1) % n,
        (None, true) => 0,
        (None, false) => n - 1,
    }
}

/// One render, and where it differs from the reference.
struct Frame {
    choice: Choice,
    format: Format,
    /// Where the image is drawn: the top-left of the display.
    image: Rectangle,
    /// The rendered colours, row-major, to redraw under the overlay.
    colors: Vec<Rgb888>,
    /// The pixels whose visible sphere differs from the reference, or the
    /// reason the format refuses the scene.
    outcome: Result<Vec<Point>, SceneError>,
    /// How many differing pixels have no reference silhouette next to them.
    interior: usize,
}

impl Frame {
    /// Renders `scene` in `choice` into the top-left of `display`.
    fn render(
        scene: &FileScene,
        reference: &Reference<'_, SCENE_FILE_CAPACITY>,
        choice: Choice,
        display: &mut SimulatorDisplay<Rgb888>,
    ) -> Self {
        let format = choice.resolve(scene);
        let image = Rectangle::new(Point::zero(), scene.camera().size());
        let outcome = with_format(
            format,
            Draw {
                scene,
                reference,
                display,
            },
        );
        let colors = match outcome {
            Ok(_) => image.points().map(|p| display.get_pixel(p)).collect(),
            // Nothing to show: grey, so that it is not taken for a black
            // background.
            Err(_) => vec![Rgb888::CSS_DIM_GRAY; image.points().count()],
        };
        let interior = outcome.as_ref().map_or(0, |differs| {
            differs
                .iter()
                .filter(|p| !reference.is_silhouette(p.y.unsigned_abs(), p.x.unsigned_abs()))
                .count()
        });
        let frame = Self {
            choice,
            format,
            image,
            colors,
            outcome,
            interior,
        };
        println!("{}", frame.summary());
        frame
    }

    /// The format's name, with `auto` shown as what it chose.
    fn name(&self) -> String {
        match self.choice {
            Choice::Auto => format!("auto = {}", self.format),
            Choice::Fixed(_) => self.format.to_string(),
        }
    }

    /// One line for stdout.
    fn summary(&self) -> String {
        match &self.outcome {
            Ok(differs) => format!(
                "format={} differs={} interior={}",
                self.name(),
                differs.len(),
                self.interior
            ),
            Err(error) => format!("format={} refused: {error}", self.name()),
        }
    }

    /// Draws the render, with the overlay if asked, and the status lines.
    fn show(&self, display: &mut SimulatorDisplay<Rgb888>, overlay: bool) {
        // Under the overlay the render is dimmed to a quarter, so that the
        // marks stand out even on a magenta sphere.
        let dim = |c: Rgb888| Rgb888::new(c.r() / 4, c.g() / 4, c.b() / 4);
        let colors = self
            .colors
            .iter()
            .map(|&c| if overlay { dim(c) } else { c });
        let Ok(()) = display.fill_contiguous(&self.image, colors);
        if let (true, Ok(differs)) = (overlay, &self.outcome) {
            let Ok(()) = display.draw_iter(differs.iter().map(|&p| Pixel(p, MARK)));
        }
        let status_top = display.size().height.saturating_sub(STATUS_HEIGHT);
        let status = Rectangle::new(
            Point::new(0, status_top as i32),
            Size::new(display.size().width, STATUS_HEIGHT),
        );
        let _ = status
            .into_styled(PrimitiveStyle::with_fill(Rgb888::BLACK))
            .draw(display);
        let first = format!("{}  [<- -> 1-7]", self.name());
        let rest = match &self.outcome {
            Ok(differs) => format!(
                "{} px differ ({} interior) [O]{}",
                differs.len(),
                self.interior,
                if overlay { " magenta" } else { "" }
            ),
            Err(error) => format!("refused: {error}"),
        };
        // A refusal names field, value and range: wrap it rather than cut it.
        let columns = (display.size().width.saturating_sub(2) / FONT_6X10.character_size.width)
            .max(1) as usize;
        let chars: Vec<char> = rest.chars().collect();
        let lines = std::iter::once(first).chain(chars.chunks(columns).map(String::from_iter));
        let style = MonoTextStyle::new(&FONT_6X10, Rgb888::WHITE);
        for (line, text) in lines.take(STATUS_LINES as usize).enumerate() {
            let y = status_top as i32 + 1 + LINE_HEIGHT as i32 * line as i32;
            let _ =
                Text::with_baseline(&text, Point::new(2, y), style, Baseline::Top).draw(display);
        }
    }
}

/// Renders in the format `with_format` picks and lists the pixels whose
/// visible sphere differs from the reference.
struct Draw<'a> {
    scene: &'a FileScene,
    reference: &'a Reference<'a, SCENE_FILE_CAPACITY>,
    display: &'a mut SimulatorDisplay<Rgb888>,
}

impl FormatVisitor for Draw<'_> {
    type Output = Result<Vec<Point>, SceneError>;

    fn visit<S: Real>(self) -> Self::Output {
        let scene = self.scene.to_format::<S, SCENE_FILE_CAPACITY>()?;
        let renderer = Renderer::new(&scene);
        // The simulator display cannot fail to draw.
        let Ok(()) = renderer.draw(self.display);
        let size = renderer.size();
        let mut differs = Vec::new();
        for row in 0..size.height {
            for col in 0..size.width {
                if renderer.trace(row, col) != self.reference.trace(row, col) {
                    // Both are at most MAX_SIDE, far inside i32.
                    differs.push(Point::new(col as i32, row as i32));
                }
            }
        }
        Ok(differs)
    }
}
