//! A simulator window on a scene file: switch the number format with the
//! keys and see where it differs from the f64 reference.
//!
//! ```text
//! cargo run --example window --features simulator -- [SCENE.toml] [--format FORMAT] [--overlay]
//!     [--size WxH] [--panel ideal|rgb565|oled]
//! ```
//!
//! - Left / Right cycle the format: f64, f32, i32f32, i16f16, i12f20, i8f8,
//!   auto (the default); 1–7 pick one directly.
//! - O toggles the overlay: magenta marks every pixel whose visible sphere
//!   differs from the f64 [`Reference`].
//! - R reloads the scene file (kept as it was if the new one is invalid).
//! - Q or Escape quits.
//!
//! `--panel` shows what a panel of the firmware shows: `rgb565` quantizes
//! every colour to an SPI TFT's 16 bits, and `oled` dithers to 1 bit
//! ([`Dithered`]) in the simulator's blue OLED theme with gaps between the
//! pixels, as on an SSD1306.
//!
//! Whether a window can open is SDL's decision: where it cannot, SDL's own
//! error is reported (exit status 1).
//!
//! The status line under the image names the format and counts the
//! differing pixels (and how many of them are interior, i.e. not on a
//! reference silhouette). With `EG_SIMULATOR_DUMP=FILE.png` the first frame
//! is written to FILE and the program exits, which is how CI runs it
//! headless.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, ValueEnum};
use embedded_graphics::mono_font::MonoTextStyle;
use embedded_graphics::mono_font::ascii::FONT_6X10;
use embedded_graphics::pixelcolor::{BinaryColor, Rgb565, Rgb888};
use embedded_graphics::prelude::*;
use embedded_graphics::primitives::{PrimitiveStyle, Rectangle};
use embedded_graphics::text::{Baseline, Text};
use embedded_graphics_simulator::sdl2::Keycode;
use embedded_graphics_simulator::{
    BinaryColorTheme, OutputSettings, OutputSettingsBuilder, SimulatorDisplay, SimulatorEvent,
    Window,
};
use fixray::fixed::types::{I8F8, I12F20, I16F16, I32F32};
use fixray::{
    Dithered, FileScene, Format, FormatVisitor, Real, Reference, Renderer, SCENE_FILE_CAPACITY,
    SCENE_FILE_LIGHTS, SceneError, auto_format, load_scene, with_format,
};

#[path = "shared/cli.rs"]
mod cli;

use cli::{Failure, Resolution};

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
    match cli::parse::<Args>("window") {
        Ok(args) => cli::finish("window", run(&args)),
        Err(code) => code,
    }
}

/// A format to render in, or `auto`, resolved per scene.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Choice {
    Fixed(Format),
    Auto,
}

impl Choice {
    fn resolve(self, scene: &FileScene) -> Format {
        match self {
            Choice::Fixed(format) => format,
            Choice::Auto => auto_format(scene),
        }
    }
}

/// `--format`'s value.
fn parse_choice(name: &str) -> Result<Choice, String> {
    match name {
        "auto" => Ok(Choice::Auto),
        _ => name
            .parse()
            .map(Choice::Fixed)
            .map_err(|e| format!("unknown format: {e}, or auto")),
    }
}

/// Which panel the window imitates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Panel {
    /// The renderer's own 24-bit colours.
    Ideal,
    /// An SPI TFT's 16-bit colours (ST7789, ILI9341).
    Rgb565,
    /// A 1-bit SSD1306 OLED: dithered, blue, with gaps between the pixels.
    Oled,
}

/// A simulator window on a fixray scene file: switch the number format
/// with Left/Right or 1-7, O toggles the overlay of pixels that differ
/// from the f64 reference, R reloads the scene, Q quits.
#[derive(Debug, Parser)]
#[command(name = "window", version)]
struct Args {
    /// The scene file (TOML, see the README's "Scene files").
    #[arg(value_name = "SCENE.toml", default_value = DEFAULT_SCENE)]
    scene: PathBuf,
    /// The first number format: f64, f32, iNfM (i16f16, i8f8, …) or auto.
    #[arg(long, value_name = "FORMAT", default_value = "auto", value_parser = parse_choice)]
    format: Choice,
    /// Start with the overlay of pixels that differ from the reference.
    #[arg(long)]
    overlay: bool,
    /// Show WIDTHxHEIGHT pixels instead of the scene's resolution, with the
    /// same camera (each at most 2048 here; the render tool takes more).
    #[arg(long, value_name = "WxH")]
    size: Option<Resolution>,
    /// The panel to imitate.
    #[arg(long, value_enum, default_value_t = Panel::Ideal)]
    panel: Panel,
}

/// The scene file, resized as `--size` asks; a usage error names the file.
fn read_scene(args: &Args) -> Result<FileScene, Failure> {
    let mut scene = load_scene(&args.scene).map_err(Failure::usage)?;
    if let Some(Resolution { width, height }) = args.size {
        scene = scene
            .with_size(width, height)
            .map_err(|e| Failure::usage(format_args!("--size {width}x{height}: {e}")))?;
    }
    let size = scene.camera().size();
    if size.width > MAX_SIDE || size.height > MAX_SIDE {
        return Err(Failure::usage(format_args!(
            "{}: {}×{} is too large for a window (at most {MAX_SIDE} a side); use the render tool",
            args.scene.display(),
            size.width,
            size.height
        )));
    }
    Ok(scene)
}

/// Asks SDL whether a window can open here, so that its own error is
/// reported on one line instead of the simulator's panic.
fn check_sdl() -> Result<(), Failure> {
    let context = sdl2::init().map_err(|e| Failure::runtime(format_args!("SDL: {e}")))?;
    context
        .video()
        .map_err(|e| Failure::runtime(format_args!("SDL cannot open a window: {e}")))?;
    // Dropped here: the simulator initializes SDL again itself.
    Ok(())
}

/// What the event loop asks of `run`.
enum Next {
    Quit,
    Reload,
}

fn run(args: &Args) -> Result<(), Failure> {
    let mut scene = read_scene(args)?;
    let size = scene.camera().size();
    let dumps: Vec<PathBuf> = ["EG_SIMULATOR_DUMP", "EG_SIMULATOR_DUMP_RAW"]
        .iter()
        .filter_map(|v| std::env::var_os(v).map(PathBuf::from))
        .collect();
    for dump in &dumps {
        // The simulator panics if it cannot write the PNG: check the folder.
        let folder = dump.parent().filter(|p| !p.as_os_str().is_empty());
        if folder.is_some_and(|f| !f.is_dir()) {
            return Err(Failure::usage(format_args!(
                "{}: no such folder to write the frame to",
                dump.display()
            )));
        }
    }
    // A dump writes the first frame and exits without opening a window.
    if dumps.is_empty() {
        check_sdl()?;
    }

    let display_size = Size::new(size.width.max(MIN_WIDTH), size.height + STATUS_HEIGHT);
    let mut display = SimulatorDisplay::<Rgb888>::new(display_size);
    let mut view = View::new(args.panel, display_size);
    let mut window = Window::new(
        &format!("fixray: {}", args.scene.display()),
        &view.settings(display_size),
    );
    let mut choice = args.format;
    let mut overlay = args.overlay;
    loop {
        let reference = Reference::new(&scene);
        let next = show(
            &scene,
            &reference,
            (&mut choice, &mut overlay),
            (&mut display, &mut view, &mut window),
        );
        match next {
            Next::Quit => return Ok(()),
            Next::Reload => match read_scene(args) {
                Ok(new) if new.camera().size() == size => scene = new,
                Ok(_) => eprintln!(
                    "window: {}: reload: the size changed; restart to see it",
                    args.scene.display()
                ),
                Err(Failure::Usage(e) | Failure::Runtime(e)) => {
                    eprintln!("window: reload: {}", e.replace(['\n', '\r'], " "));
                }
            },
        }
    }
}

/// Shows `scene` until the user quits or asks for a reload.
fn show(
    scene: &FileScene,
    reference: &Reference<'_, SCENE_FILE_CAPACITY, SCENE_FILE_LIGHTS>,
    (choice, overlay): (&mut Choice, &mut bool),
    (display, view, window): (&mut SimulatorDisplay<Rgb888>, &mut View, &mut Window),
) -> Next {
    let mut index = CHOICES.iter().position(|c| c == choice);
    let mut frame = Frame::render(scene, reference, *choice, display);
    frame.show(display, *overlay);
    view.refresh(display);

    loop {
        view.update(window, display);
        let mut next = None;
        let mut toggle = false;
        for event in window.events() {
            match event {
                SimulatorEvent::Quit => return Next::Quit,
                SimulatorEvent::KeyDown { keycode, .. } => match keycode {
                    Keycode::ESCAPE | Keycode::Q => return Next::Quit,
                    Keycode::R => return Next::Reload,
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
            *overlay = !*overlay;
        }
        if let Some(i) = next.filter(|&i| Some(i) != index) {
            index = Some(i);
            *choice = CHOICES.get(i).copied().unwrap_or(Choice::Auto);
            frame = Frame::render(scene, reference, *choice, display);
        }
        if toggle || next.is_some() {
            frame.show(display, *overlay);
            view.refresh(display);
        }
    }
}

/// What the window shows of the Rgb888 display: the display itself, or a
/// copy as the panel would show it.
enum View {
    Ideal,
    Rgb565(SimulatorDisplay<Rgb565>),
    Oled(SimulatorDisplay<BinaryColor>),
}

impl View {
    fn new(panel: Panel, size: Size) -> Self {
        match panel {
            Panel::Ideal => Self::Ideal,
            Panel::Rgb565 => Self::Rgb565(SimulatorDisplay::new(size)),
            Panel::Oled => Self::Oled(SimulatorDisplay::new(size)),
        }
    }

    /// The window's look: an OLED's blue theme and pixel gaps.
    fn settings(&self, size: Size) -> OutputSettings {
        let scale = (TARGET_WINDOW_WIDTH / size.width).clamp(1, 4);
        match self {
            Self::Oled(_) => OutputSettingsBuilder::new()
                .scale(scale.max(2))
                .pixel_spacing(1)
                .theme(BinaryColorTheme::OledBlue)
                .build(),
            _ => OutputSettingsBuilder::new().scale(scale).build(),
        }
    }

    /// Copies `source` as the panel shows it.
    fn refresh(&mut self, source: &SimulatorDisplay<Rgb888>) {
        let area = source.bounding_box();
        let colors = area.points().map(|p| source.get_pixel(p));
        match self {
            Self::Ideal => {}
            Self::Rgb565(panel) => {
                let Ok(()) = panel.fill_contiguous(&area, colors.map(Rgb565::from));
            }
            Self::Oled(panel) => {
                let Ok(()) = Dithered::new(panel).fill_contiguous(&area, colors);
            }
        }
    }

    fn update(&self, window: &mut Window, source: &SimulatorDisplay<Rgb888>) {
        match self {
            Self::Ideal => window.update(source),
            Self::Rgb565(panel) => window.update(panel),
            Self::Oled(panel) => window.update(panel),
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
        reference: &Reference<'_, SCENE_FILE_CAPACITY, SCENE_FILE_LIGHTS>,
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
    reference: &'a Reference<'a, SCENE_FILE_CAPACITY, SCENE_FILE_LIGHTS>,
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
