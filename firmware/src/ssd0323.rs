//! A streaming driver for the Solomon SSD0323 OLED controller with the
//! OSRAM Pictiva 128×64 panel of the LM3S6965EVB: an embedded-graphics
//! `DrawTarget<Color = Gray4>` over embedded-hal 1.0 (`SpiDevice` for the
//! bus, `OutputPin` for D/C), with no frame buffer.
//!
//! The controller's RAM holds 4 bits per pixel, two pixels per byte: the
//! left (even) pixel in bits 7:4, the right (odd) one in bits 3:0. A column
//! address counts bytes (0..=63), a row address counts rows. After a window
//! (`0x15` columns, `0x75` rows) the data bytes fill it row by row, which
//! is exactly the row-major order of `fill_contiguous`, so an area streams
//! straight from the pixel iterator to the bus.
//!
//! **Odd edges.** SPI cannot read the controller's RAM back, and the driver
//! keeps no copy, so the other half of a byte is not known. An area whose
//! left edge and width are even (every full-frame draw, every band, every
//! even tile) is written exactly. For an area with an odd left or right
//! edge, the edge byte's other pixel is written as level [`PAD`] (black):
//! that one pixel column just outside the area is overwritten. `draw_iter`
//! sends each pixel as such a one-pixel area, so single pixels also clear
//! their byte's neighbour. Draw areas on even columns to avoid this.

use embedded_graphics_core::pixelcolor::{Gray4, GrayColor};
use embedded_graphics_core::prelude::*;
use embedded_graphics_core::primitives::Rectangle;
use embedded_hal::digital::OutputPin;
use embedded_hal::spi::SpiDevice;

/// Panel width in pixels (64 bytes of two pixels each).
pub const WIDTH: u32 = 128;
/// Panel height in rows. The controller has RAM for 80 rows; this panel
/// shows 64 of them.
pub const HEIGHT: u32 = 64;
/// The grey level written to the unknown half of an odd edge byte (see the
/// module docs): black.
pub const PAD: u8 = 0;

/// Command: set the column address window, then start and end byte (0..=63).
const SET_COLUMNS: u8 = 0x15;
/// Command: set the row address window, then start and end row (0..=79).
const SET_ROWS: u8 = 0x75;
/// Bytes of pixel data sent per SPI write: a stack buffer, not a frame;
/// 32 bytes are 64 pixels, half a row.
const CHUNK: usize = 32;

/// The init sequence, sent in command mode (D/C low). Each command is the
/// command byte and its argument bytes; the values are those of TI's
/// StellarisWare driver for this EVB (`osram128x64x4.c`, after OSRAM's
/// application note AN018). QEMU's model accepts every one of them and
/// acts on the windows and the re-map's address-increment bit only.
#[rustfmt::skip]
const INIT: &[u8] = &[
    // Display off while it is configured, so no half-set state shows.
    0xAE,
    // Column window 0..=63 (bytes) and row window 0..=63: the whole panel.
    SET_COLUMNS, 0, 63,
    SET_ROWS, 0, 63,
    // Contrast current 50 of 127, with 0x85: half current range. AN018's
    // values for this glass, for lifetime rather than peak brightness.
    0x81, 50,
    0x85,
    // Re-map 0x52: bit 1 swaps the nibbles (left pixel in bits 7:4), bit 4
    // scans COM in reverse and bit 6 splits odd/even COM lines, as the
    // glass is wired; bit 2 is 0, so addresses increment horizontally
    // (row-major), which `fill_contiguous` relies on.
    0xA0, 0x52,
    // Display start line 0; display offset 76 (0x4C): with the reversed COM
    // scan, the panel's 64 rows sit at the top of the 80-row RAM.
    0xA1, 0,
    0xA2, 0x4C,
    // Normal display (not all-on, all-off or inverted).
    0xA4,
    // Multiplex ratio 64 (63 + 1): the panel has 64 rows.
    0xA8, 63,
    // Phase lengths (0x22), row period (70) and display clock (0xF1): the
    // drive timings AN018 gives for this glass.
    0xB1, 0x22,
    0xB2, 70,
    0xB3, 0xF1,
    // Segment low voltage (0x0D), VCOMH (0x02) and precharge voltage (0x10).
    0xBF, 0x0D,
    0xBE, 0x02,
    0xBC, 0x10,
    // Grey-scale table: the pulse widths of levels 1..=15, two per byte.
    0xB8, 0x01, 0x11, 0x22, 0x32, 0x43, 0x54, 0x65, 0x76,
    // DC-DC converter on (0x03): the EVB makes the panel voltage on board.
    0xAD, 0x03,
    // Display on.
    0xAF,
];

/// A bus or pin error.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Error<S, P> {
    /// The SPI device failed.
    Spi(S),
    /// The D/C pin failed.
    Pin(P),
}

/// The SSD0323 on an SPI device, with its D/C pin.
#[derive(Debug)]
pub struct Ssd0323<SPI, DC> {
    spi: SPI,
    dc: DC,
}

impl<SPI, DC> Ssd0323<SPI, DC>
where
    SPI: SpiDevice<u8>,
    DC: OutputPin,
{
    /// The driver over `spi` and `dc`; call [`init`](Self::init) before
    /// drawing.
    pub fn new(spi: SPI, dc: DC) -> Self {
        Self { spi, dc }
    }

    /// Sends the init sequence ([`INIT`]): afterwards the panel is on.
    /// Its RAM holds whatever it held; `clear(Gray4::BLACK)` blanks it.
    pub fn init(&mut self) -> Result<(), Error<SPI::Error, DC::Error>> {
        self.command(INIT)
    }

    /// The bus and the pin, back.
    pub fn release(self) -> (SPI, DC) {
        (self.spi, self.dc)
    }

    /// Sends `bytes` in command mode.
    fn command(&mut self, bytes: &[u8]) -> Result<(), Error<SPI::Error, DC::Error>> {
        self.dc.set_low().map_err(Error::Pin)?;
        self.spi.write(bytes).map_err(Error::Spi)
    }

    /// Sends `bytes` in data mode (D/C already high).
    fn data(&mut self, bytes: &[u8]) -> Result<(), Error<SPI::Error, DC::Error>> {
        self.spi.write(bytes).map_err(Error::Spi)
    }
}

impl<SPI, DC> OriginDimensions for Ssd0323<SPI, DC> {
    fn size(&self) -> Size {
        Size::new(WIDTH, HEIGHT)
    }
}

impl<SPI, DC> DrawTarget for Ssd0323<SPI, DC>
where
    SPI: SpiDevice<u8>,
    DC: OutputPin,
{
    type Color = Gray4;
    type Error = Error<SPI::Error, DC::Error>;

    /// Each pixel as a one-pixel area: correct for isolated pixels, but it
    /// clears the pixel's byte neighbour (see the module docs).
    fn draw_iter<I>(&mut self, pixels: I) -> Result<(), Self::Error>
    where
        I: IntoIterator<Item = Pixel<Gray4>>,
    {
        for Pixel(point, color) in pixels {
            self.fill_contiguous(&Rectangle::new(point, Size::new(1, 1)), [color])?;
        }
        Ok(())
    }

    /// One window for the area (clipped to the panel, widened to whole
    /// bytes), then its pixels two per byte, streamed in chunks.
    fn fill_contiguous<I>(&mut self, area: &Rectangle, colors: I) -> Result<(), Self::Error>
    where
        I: IntoIterator<Item = Gray4>,
    {
        let drawn = area.intersection(&self.bounding_box());
        // An area wholly off the panel draws nothing.
        let Some(bottom_right) = drawn.bottom_right() else {
            return Ok(());
        };
        let (left, top) = (drawn.top_left.x, drawn.top_left.y);
        let (right, bottom) = (bottom_right.x, bottom_right.y);
        // Inside the panel: 0 ≤ x < 128, so a byte column is 0..=63, and
        // 0 ≤ y < 64; the casts are exact.
        self.command(&[
            SET_COLUMNS,
            (left / 2) as u8,
            (right / 2) as u8,
            SET_ROWS,
            top as u8,
            bottom as u8,
        ])?;
        self.dc.set_high().map_err(Error::Pin)?;

        let mut chunk = Chunk::new();
        for (point, color) in area.points().zip(colors) {
            if !drawn.contains(point) {
                continue;
            }
            // An odd left edge starts its byte with the pad, an even right
            // edge ends its byte with it: every row is whole bytes.
            let pad_before = point.x == left && left % 2 == 1;
            let pad_after = point.x == right && right % 2 == 0;
            let levels = [
                pad_before.then_some(PAD),
                Some(color.luma()),
                pad_after.then_some(PAD),
            ];
            for level in levels.into_iter().flatten() {
                chunk.push(level);
                if chunk.is_full() {
                    self.data(chunk.bytes())?;
                    chunk.clear();
                }
            }
        }
        // Fewer colours than pixels: the partial byte goes out padded, and
        // the rest of the window keeps its old contents.
        chunk.finish();
        if !chunk.bytes().is_empty() {
            self.data(chunk.bytes())?;
        }
        Ok(())
    }
}

/// Pixels packed two per byte into a small buffer.
struct Chunk {
    bytes: [u8; CHUNK],
    /// Whole bytes in `bytes`.
    len: usize,
    /// A left pixel waiting for its right neighbour, in bits 7:4.
    half: Option<u8>,
}

impl Chunk {
    fn new() -> Self {
        Self {
            bytes: [0; CHUNK],
            len: 0,
            half: None,
        }
    }

    /// Adds a pixel of grey level `level` (0..=15).
    fn push(&mut self, level: u8) {
        let level = level & 0x0F;
        match self.half.take() {
            None => self.half = Some(level << 4),
            Some(high) => {
                // The caller empties a full chunk after every push, so
                // `len < CHUNK` here and no byte is dropped.
                if let Some(byte) = self.bytes.get_mut(self.len) {
                    *byte = high | level;
                    self.len += 1;
                }
            }
        }
    }

    /// Completes a half byte with [`PAD`].
    fn finish(&mut self) {
        if self.half.is_some() {
            self.push(PAD);
        }
    }

    fn is_full(&self) -> bool {
        self.len == CHUNK
    }

    fn bytes(&self) -> &[u8] {
        self.bytes.get(..self.len).unwrap_or(&[])
    }

    fn clear(&mut self) {
        self.len = 0;
    }
}

#[cfg(test)]
mod tests {
    //! Run on the host from the root crate (`tests/ssd0323_driver.rs`
    //! includes this file): the firmware crate itself builds for thumb only.
    use super::*;
    use core::cell::RefCell;
    use core::convert::Infallible;
    use embedded_hal::digital::ErrorType as PinErrorType;
    use embedded_hal::spi::{ErrorType, Operation};
    use std::rc::Rc;

    /// What the controller does with the bytes, as QEMU's `ssd0323.c`
    /// models it: commands with their argument counts, a column/row window
    /// and horizontal address increment, 64 × 80 bytes of RAM.
    struct Model {
        dc_high: bool,
        pending: Vec<u8>,
        ram: Vec<u8>,
        col: usize,
        row: usize,
        cols: (usize, usize),
        rows: (usize, usize),
    }

    impl Model {
        fn new() -> Self {
            Self {
                dc_high: false,
                pending: Vec::new(),
                ram: vec![0xAA; 64 * 80],
                col: 0,
                row: 0,
                cols: (0, 63),
                rows: (0, 79),
            }
        }

        fn byte(&mut self, b: u8) {
            if self.dc_high {
                self.ram[self.col + 64 * self.row] = b;
                self.col += 1;
                if self.col > self.cols.1 {
                    self.col = self.cols.0;
                    self.row += 1;
                }
                if self.row > self.rows.1 {
                    self.row = self.rows.0;
                }
                return;
            }
            self.pending.push(b);
            let args = match self.pending[0] {
                0x15 | 0x75 => 2,
                0x81 | 0xA0 | 0xA1 | 0xA2 | 0xA8 | 0xAD | 0xB1 | 0xB2 | 0xB3 | 0xBC | 0xBE
                | 0xBF => 1,
                0xB8 => 8,
                0x84..=0x86 | 0xA4..=0xA7 | 0xAE | 0xAF | 0xE3 => 0,
                other => panic!("unknown command 0x{other:02x}"),
            };
            if self.pending.len() == args + 1 {
                let p = core::mem::take(&mut self.pending);
                match p[0] {
                    0x15 => {
                        self.cols = (usize::from(p[1]) % 64, usize::from(p[2]) % 64);
                        self.col = self.cols.0;
                    }
                    0x75 => {
                        self.rows = (usize::from(p[1]) % 80, usize::from(p[2]) % 80);
                        self.row = self.rows.0;
                    }
                    _ => {}
                }
            }
        }

        /// The level of panel pixel (x, y).
        fn level(&self, x: usize, y: usize) -> u8 {
            let b = self.ram[x / 2 + 64 * y];
            if x.is_multiple_of(2) {
                b >> 4
            } else {
                b & 0x0F
            }
        }
    }

    #[derive(Clone)]
    struct Bus(Rc<RefCell<Model>>);
    struct Dc(Rc<RefCell<Model>>);

    impl ErrorType for Bus {
        type Error = Infallible;
    }
    impl SpiDevice<u8> for Bus {
        fn transaction(&mut self, ops: &mut [Operation<'_, u8>]) -> Result<(), Infallible> {
            for op in ops {
                if let Operation::Write(bytes) = op {
                    bytes.iter().for_each(|b| self.0.borrow_mut().byte(*b));
                }
            }
            Ok(())
        }
    }
    impl PinErrorType for Dc {
        type Error = Infallible;
    }
    impl OutputPin for Dc {
        fn set_low(&mut self) -> Result<(), Infallible> {
            self.0.borrow_mut().dc_high = false;
            Ok(())
        }
        fn set_high(&mut self) -> Result<(), Infallible> {
            self.0.borrow_mut().dc_high = true;
            Ok(())
        }
    }

    fn panel() -> (Ssd0323<Bus, Dc>, Rc<RefCell<Model>>) {
        let model = Rc::new(RefCell::new(Model::new()));
        let mut display = Ssd0323::new(Bus(model.clone()), Dc(model.clone()));
        display.init().unwrap();
        (display, model)
    }

    /// A level that differs per pixel: (x + 3y) mod 16.
    fn pattern(p: Point) -> Gray4 {
        Gray4::new(((p.x + 3 * p.y).rem_euclid(16)) as u8)
    }

    #[test]
    fn init_is_accepted_and_a_full_frame_is_exact() {
        let (mut display, model) = panel();
        let area = display.bounding_box();
        display
            .fill_contiguous(&area, area.points().map(pattern))
            .unwrap();
        let m = model.borrow();
        assert!(m.pending.is_empty(), "a command is left incomplete");
        for p in area.points() {
            assert_eq!(
                m.level(p.x as usize, p.y as usize),
                pattern(p).luma(),
                "at {p}"
            );
        }
    }

    #[test]
    fn an_even_area_touches_nothing_else() {
        let (mut display, model) = panel();
        let area = Rectangle::new(Point::new(10, 5), Size::new(6, 3));
        display
            .fill_contiguous(&area, area.points().map(pattern))
            .unwrap();
        let m = model.borrow();
        for p in display.bounding_box().points() {
            let want = if area.contains(p) {
                pattern(p).luma()
            } else {
                0xA
            };
            assert_eq!(m.level(p.x as usize, p.y as usize), want, "at {p}");
        }
    }

    #[test]
    fn odd_edges_pad_only_the_byte_neighbour() {
        let (mut display, model) = panel();
        // Columns 3..=8: column 2 and column 9 share bytes with the edges.
        let area = Rectangle::new(Point::new(3, 1), Size::new(6, 2));
        display
            .fill_contiguous(&area, area.points().map(pattern))
            .unwrap();
        let m = model.borrow();
        for p in display.bounding_box().points() {
            let want = if area.contains(p) {
                pattern(p).luma()
            } else if (p.x == 2 || p.x == 9) && (1..=2).contains(&p.y) {
                PAD
            } else {
                0xA
            };
            assert_eq!(m.level(p.x as usize, p.y as usize), want, "at {p}");
        }
    }

    #[test]
    fn clipped_areas_skip_the_pixels_off_the_panel() {
        let (mut display, model) = panel();
        // Starts left of and above the panel, ends past its right edge.
        let area = Rectangle::new(Point::new(-3, -2), Size::new(140, 4));
        display
            .fill_contiguous(&area, area.points().map(pattern))
            .unwrap();
        // Wholly off the panel: nothing changes.
        let off = Rectangle::new(Point::new(200, 0), Size::new(4, 4));
        display
            .fill_contiguous(&off, off.points().map(pattern))
            .unwrap();
        let m = model.borrow();
        for p in display.bounding_box().points() {
            let want = if p.y < 2 { pattern(p).luma() } else { 0xA };
            assert_eq!(m.level(p.x as usize, p.y as usize), want, "at {p}");
        }
    }

    #[test]
    fn single_pixels_land_and_clear_their_byte_neighbour() {
        let (mut display, model) = panel();
        display
            .draw_iter([
                Pixel(Point::new(5, 7), Gray4::new(9)),
                Pixel(Point::new(64, 0), Gray4::new(3)),
            ])
            .unwrap();
        let m = model.borrow();
        assert_eq!((m.level(4, 7), m.level(5, 7), m.level(6, 7)), (PAD, 9, 0xA));
        assert_eq!(
            (m.level(63, 0), m.level(64, 0), m.level(65, 0)),
            (0xA, 3, PAD)
        );
    }
}
