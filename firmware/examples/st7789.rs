//! The bench scene on a 240×240 ST7789 SPI TFT through the `mipidsi`
//! driver (embedded-hal 1.0), in I16F16. The SPI bus, pins and delay are
//! the shim of `fixray_firmware::hal_shim`: on a board, pass the HAL's.
//!
//! Under QEMU it prints how many bytes the driver sent and their hash:
//! `cargo run --release --target thumbv7em-none-eabihf --example st7789`.
#![no_std]
#![no_main]

use cortex_m_rt::entry;
use fixray::Renderer;
use fixray::fixed::types::I16F16;
use fixray_firmware::BENCH;
use fixray_firmware::hal_shim::{DelayShim, PinShim, SpiShim, Tally};
use fixray_firmware::report::Line;
use mipidsi::Builder;
use mipidsi::interface::SpiInterface;
use mipidsi::models::ST7789;
use mipidsi::options::ColorInversion;

#[entry]
fn main() -> ! {
    let tally = Tally::new();
    let ok = render(&tally).is_some();
    Line::new()
        .str("st7789 spi_bytes=")
        .dec(tally.bytes().into())
        .str(" spi_hash=")
        .hex32(tally.hash())
        .print();
    fixray_firmware::exit(ok)
}

/// Everything a board needs: the driver, the scene, one draw call.
fn render(tally: &Tally) -> Option<()> {
    let mut buffer = [0u8; 64]; // the driver's SPI batch buffer
    let interface = SpiInterface::new(SpiShim::new(tally), PinShim, &mut buffer);
    let mut display = Builder::new(ST7789, interface)
        .display_size(240, 240)
        .invert_colors(ColorInversion::Inverted)
        .reset_pin(PinShim)
        .init(&mut DelayShim)
        .ok()?;
    let scene = BENCH.to_scene::<I16F16, 8, 0>().ok()?;
    // Streams 128×128 Rgb565 pixels into the panel's window: no frame buffer.
    Renderer::try_spans(&scene).ok()?.draw(&mut display).ok()
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    fixray_firmware::exit(false)
}
