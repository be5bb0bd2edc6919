//! The oled firmware (issue 14): renders scenes/oled.toml on the
//! LM3S6965EVB's 128×64 SSD0323 OLED, through SSI0 and the streaming
//! driver, in the format `fixray::auto_format` picks for the scene (chosen
//! at build time). Then it reports over semihosting and idles, so that the
//! panel can be captured (`firmware/oled-ci.sh` takes QEMU's `screendump`
//! and compares it with the host's Gray4 render):
//!
//! ```text
//! format=F machine=lm3s6965evb instructions=N per_pixel=X.Y bytes=N clear_instructions=N
//! calibration_expected=N calibration_measured=N
//! oled: frame drawn
//! ```
//!
//! `instructions` counts the draw call: tracing, the Gray4 conversion, the
//! packing and every SPI byte with its FIFO polling; `clear_instructions`
//! counts `clear(Gray4::BLACK)` before it, the same bytes without the
//! tracing: the driver's share of a frame. With the
//! `textbook_f32` feature the straightforward f32 loop draws instead,
//! through the same driver. A failure prints `oled: error ...` and exits
//! through semihosting with status 1.
//!
//! With the feature `frame-only` it does only the reset, the panel's init,
//! the setup and the frame, then prints
//!
//! ```text
//! format=F machine=lm3s6965evb pixels=8192 bytes=4102
//! oled: frame drawn
//! ```
//!
//! and halts with no interrupt enabled, so that the core stops for good:
//! an instruction counter over the whole run (QEMU's TCG plugin, read when
//! QEMU quits) measures what a frame on this panel costs, SPI traffic
//! included, and the panel still holds the frame for the screenshot.
//! `frame-only` with `blank-frame` draws `clear(Gray4::BLACK)` as the
//! frame instead: the same window and bytes without tracing, the driver's
//! and SPI's share. The trade-off report and `oled-ci.sh` count these.
#![no_std]
#![no_main]

#[cfg(all(feature = "blank-frame", not(feature = "frame-only")))]
compile_error!("`blank-frame` is a variant of the `frame-only` build");

use cortex_m_rt::entry;
#[cfg(not(feature = "frame-only"))]
use cortex_m_rt::exception;
use cortex_m_semihosting::debug;
#[cfg(any(feature = "blank-frame", not(feature = "frame-only")))]
use embedded_graphics_core::{
    draw_target::DrawTarget,
    pixelcolor::{Gray4, GrayColor},
};
#[cfg(not(any(feature = "textbook_f32", feature = "blank-frame")))]
use fixray::Renderer;
#[cfg(not(feature = "blank-frame"))]
use fixray_firmware::CAPACITY;
#[cfg(not(feature = "frame-only"))]
use fixray_firmware::CORE_CLOCK_HZ;
#[cfg(not(any(feature = "textbook_f32", feature = "blank-frame")))]
use fixray_firmware::OledNum;
#[cfg(not(feature = "frame-only"))]
use fixray_firmware::icount::{self, Counter};
use fixray_firmware::lm3s6965::OledPins;
use fixray_firmware::report::Line;
use fixray_firmware::ssd0323::{self, Ssd0323};
use fixray_firmware::{MACHINE, OLED, OLED_FORMAT_NAME};

/// A calibration loop of 2·N instructions: long against one tick.
#[cfg(not(feature = "frame-only"))]
const CALIBRATION_ITERATIONS: u32 = 1_000_000;
/// Bytes a full frame sends: the 6-byte window, then 64 × 64 data bytes.
const FRAME_BYTES: u64 = 6 + (ssd0323::WIDTH as u64 / 2) * ssd0323::HEIGHT as u64;

#[cfg(not(feature = "frame-only"))]
#[exception]
fn SysTick() {
    icount::on_wrap();
}

#[cfg(not(feature = "frame-only"))]
#[entry]
fn main() -> ! {
    // SAFETY: the only uses of the core peripherals and of SSI0, PC7 and
    // PD0 in this program.
    let (core, pins) = unsafe { (cortex_m::Peripherals::steal(), OledPins::take()) };
    let counter = Counter::start(core.SYST, CORE_CLOCK_HZ);
    let calibration = counter
        .measure(|| icount::known_loop(CALIBRATION_ITERATIONS))
        .1;

    let mut display = Ssd0323::new(pins.spi, pins.dc);
    // The driver's SPI and pin errors are `Infallible` on this board.
    let Ok(()) = display.init();
    // A blank panel first: a frame that is not drawn then shows as blank,
    // and the clear's count is the driver and SPI cost of a frame alone.
    let (cleared, clear) = counter.measure(|| display.clear(Gray4::BLACK));
    let Ok(()) = cleared;
    match draw(&counter, &mut display) {
        Ok(instructions) => report(instructions, clear, calibration),
        Err(e) => fail(e),
    }
    // Idle with the frame on the panel, for the screenshot.
    loop {
        cortex_m::asm::wfi();
    }
}

/// The counted build (feature `frame-only`): reset, init, setup and the
/// frame, then the report line; no calibration loop, no clear, no SysTick.
#[cfg(feature = "frame-only")]
#[entry]
fn main() -> ! {
    // SAFETY: the only use of SSI0, PC7 and PD0 in this program.
    let pins = unsafe { OledPins::take() };
    let mut display = Ssd0323::new(pins.spi, pins.dc);
    let Ok(()) = display.init();
    if let Err(e) = frame(&mut display) {
        fail(e);
    }
    let pixels = u64::from(OLED.width) * u64::from(OLED.height);
    let mut line = Line::new();
    line.str("format=")
        .str(build_name())
        .str(" machine=")
        .str(MACHINE);
    line.str(" pixels=")
        .dec(pixels)
        .str(" bytes=")
        .dec(FRAME_BYTES)
        .print();
    line.str("oled: frame drawn").print();
    // Nothing can interrupt: no exception or interrupt is enabled (SSI0's
    // and the GPIOs' masks stay at their reset value, 0), so `wfi` stops
    // the core for good and the count ends here, whenever QEMU quits.
    loop {
        cortex_m::asm::wfi();
    }
}

/// Setup and the frame of the counted build: the renderer's, from the
/// scene validated in [`OledNum`].
#[cfg(all(
    feature = "frame-only",
    not(any(feature = "textbook_f32", feature = "blank-frame"))
))]
#[inline(never)]
fn frame(display: &mut Display) -> Result<(), &'static str> {
    let Ok(()) = renderer()?.draw(display);
    Ok(())
}

/// Setup and the frame of the counted build: the straightforward f32 loop
/// from the f64 scene (a baseline's setup is that conversion).
#[cfg(all(feature = "frame-only", feature = "textbook_f32"))]
#[inline(never)]
fn frame(display: &mut Display) -> Result<(), &'static str> {
    let scene = OLED.to_scene::<f64, CAPACITY, 0>().map_err(scene_error)?;
    let Ok(()) = fixray::baseline::textbook_f32(&scene, display);
    Ok(())
}

/// The frame of the `blank-frame` build: the full-panel window and its
/// 4 102 bytes, with no scene and no tracing.
#[cfg(all(
    feature = "frame-only",
    feature = "blank-frame",
    not(feature = "textbook_f32")
))]
#[inline(never)]
fn frame(display: &mut Display) -> Result<(), &'static str> {
    let Ok(()) = display.clear(Gray4::BLACK);
    Ok(())
}

/// Reports `e` and exits through semihosting with status 1.
fn fail(e: &str) -> ! {
    let mut line = Line::new();
    line.str("oled: error: ").str(e).print();
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}

/// What draws the frame, for the report line.
fn build_name() -> &'static str {
    if cfg!(feature = "textbook_f32") {
        "textbook_f32"
    } else if cfg!(feature = "blank-frame") {
        "blank"
    } else {
        OLED_FORMAT_NAME
    }
}

/// The display type on this board.
type Display = Ssd0323<fixray_firmware::lm3s6965::Ssi0, fixray_firmware::lm3s6965::GpioPin>;

/// Validates and prepares the scene, then draws the frame: returns the
/// draw's instructions.
#[cfg(not(any(feature = "textbook_f32", feature = "frame-only")))]
#[inline(never)]
fn draw(counter: &Counter, display: &mut Display) -> Result<u64, &'static str> {
    let renderer = renderer()?;
    let (drawn, instructions) = counter.measure(|| renderer.draw(display));
    let Ok(()) = drawn;
    Ok(instructions)
}

/// The straightforward f32 loop through the same driver: the anchor of the
/// frame-time comparison.
#[cfg(all(feature = "textbook_f32", not(feature = "frame-only")))]
#[inline(never)]
fn draw(counter: &Counter, display: &mut Display) -> Result<u64, &'static str> {
    let scene = OLED.to_scene::<f64, CAPACITY, 0>().map_err(scene_error)?;
    let (drawn, instructions) = counter.measure(|| fixray::baseline::textbook_f32(&scene, display));
    let Ok(()) = drawn;
    Ok(instructions)
}

/// The setup: scenes/oled.toml validated in [`OledNum`] and prepared on
/// the span path, the only one this firmware links.
#[cfg(not(any(feature = "textbook_f32", feature = "blank-frame")))]
fn renderer() -> Result<Renderer<OledNum, CAPACITY, 0>, &'static str> {
    let scene = OLED
        .to_scene::<OledNum, CAPACITY, 0>()
        .map_err(scene_error)?;
    Renderer::try_spans(&scene).map_err(|_| "the span path refuses scenes/oled.toml in the format")
}

/// The kind of scene error, without `core::fmt`'s float code.
#[cfg(not(feature = "blank-frame"))]
fn scene_error(e: fixray::SceneError) -> &'static str {
    match e {
        fixray::SceneError::DoesNotFit { .. } => "a scene value does not fit the format",
        _ => "scenes/oled.toml does not validate in the format",
    }
}

/// The report lines, the last one the screenshot's cue.
#[cfg(not(feature = "frame-only"))]
fn report(instructions: u64, clear: u64, calibration: u64) {
    let name = build_name();
    let pixels = u64::from(OLED.width) * u64::from(OLED.height);
    let mut line = Line::new();
    line.str("format=").str(name).str(" machine=").str(MACHINE);
    line.str(" instructions=").dec(instructions);
    line.str(" per_pixel=")
        .fixed_point(instructions.saturating_mul(10) / pixels.max(1), 1);
    line.str(" bytes=").dec(FRAME_BYTES);
    line.str(" clear_instructions=").dec(clear).print();
    line.str("calibration_expected=")
        .dec(2 * u64::from(CALIBRATION_ITERATIONS))
        .str(" calibration_measured=")
        .dec(calibration)
        .print();
    line.str("oled: frame drawn").print();
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    let mut line = Line::new();
    line.str("oled: panic").print();
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}
