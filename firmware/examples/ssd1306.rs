//! The bench scene on a 128×64 SSD1306 monochrome OLED over I²C through the
//! `ssd1306` driver (embedded-hal 1.0), with ordered dithering
//! (`Renderer::draw_dithered`) so that the spheres' ambient shades stay
//! apart on a 1-bit panel. The I²C bus is the shim of
//! `fixray_firmware::hal_shim`: on a board, pass the HAL's.
//!
//! Under QEMU it prints how many bytes the driver sent and their hash:
//! `cargo run --release --target thumbv6m-none-eabi --example ssd1306`.
#![no_std]
#![no_main]

use cortex_m_rt::entry;
use fixray::Renderer;
use fixray::fixed::types::I16F16;
use fixray_firmware::hal_shim::{I2cShim, Tally};
use fixray_firmware::report::Line;
use fixray_firmware::{BENCH, SceneData};
use ssd1306::prelude::*;
use ssd1306::{I2CDisplayInterface, Ssd1306};

/// The bench scene through a 2:1 view plane (the middle band of the bench
/// view), so that 128×64 pixels are square.
const OLED: SceneData = SceneData {
    width: 128,
    height: 64,
    view_plane: [
        [-1.0, 0.5, 0.0],
        [1.0, 0.5, 0.0],
        [1.0, -0.5, 0.0],
        [-1.0, -0.5, 0.0],
    ],
    ..BENCH
};

#[entry]
fn main() -> ! {
    let tally = Tally::new();
    let ok = render(&tally).is_some();
    Line::new()
        .str("ssd1306 i2c_bytes=")
        .dec(tally.bytes().into())
        .str(" i2c_hash=")
        .hex32(tally.hash())
        .print();
    fixray_firmware::exit(ok)
}

/// Everything a board needs: the driver, the scene, one draw call, flush.
fn render(tally: &Tally) -> Option<()> {
    let interface = I2CDisplayInterface::new(I2cShim::new(tally));
    // Buffered mode: the driver keeps the panel's 1 KiB frame buffer.
    let mut display = Ssd1306::new(interface, DisplaySize128x64, DisplayRotation::Rotate0)
        .into_buffered_graphics_mode();
    display.init().ok()?;
    let scene = OLED.to_scene::<I16F16, 8, 0>().ok()?;
    Renderer::try_spans(&scene)
        .ok()?
        .draw_dithered(&mut display)
        .ok()?;
    display.flush().ok()
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    fixray_firmware::exit(false)
}
