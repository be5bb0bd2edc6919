//! A minimal embedded-hal 1.0 shim for the display-driver examples: an SPI
//! device, an I²C bus, output pins and a delay that do no I/O.
//!
//! The buses feed every byte the driver sends into a [`Tally`] (a count and
//! a 32-bit FNV-1a hash), so that a run under QEMU shows that the driver
//! really streamed the frame, and how many bytes a real panel would get.
//! On a board, replace these with the HAL's types; the driver and the
//! rendering code stay the same.

use core::cell::Cell;
use core::convert::Infallible;

use embedded_hal::delay::DelayNs;
use embedded_hal::digital::{ErrorType as PinErrorType, OutputPin};
use embedded_hal::i2c::{self, I2c};
use embedded_hal::spi::{self, SpiDevice};

/// Bytes seen by a shim bus: a count and their FNV-1a hash. Shared by
/// reference, since drivers keep their bus and may not hand it back.
#[derive(Debug)]
pub struct Tally {
    bytes: Cell<u32>,
    hash: Cell<u32>,
}

impl Default for Tally {
    fn default() -> Self {
        Self::new()
    }
}

impl Tally {
    /// Nothing seen yet.
    pub const fn new() -> Self {
        Self {
            bytes: Cell::new(0),
            hash: Cell::new(0x811c_9dc5),
        }
    }

    /// Bytes written to the bus so far.
    pub fn bytes(&self) -> u32 {
        self.bytes.get()
    }

    /// FNV-1a of the bytes written so far.
    pub fn hash(&self) -> u32 {
        self.hash.get()
    }

    fn feed(&self, data: &[u8]) {
        let hash = data.iter().fold(self.hash.get(), |h, &b| {
            (h ^ u32::from(b)).wrapping_mul(0x0100_0193)
        });
        self.hash.set(hash);
        // A frame is far below 4 GiB; wrapping keeps the shim panic-free.
        self.bytes
            .set(self.bytes.get().wrapping_add(data.len() as u32));
    }
}

/// An SPI device (bus plus chip select) that records what it is sent;
/// reads return zeros.
#[derive(Debug, Clone, Copy)]
pub struct SpiShim<'a> {
    tally: &'a Tally,
}

impl<'a> SpiShim<'a> {
    /// A device recording into `tally`.
    pub const fn new(tally: &'a Tally) -> Self {
        Self { tally }
    }
}

impl spi::ErrorType for SpiShim<'_> {
    type Error = Infallible;
}

impl SpiDevice<u8> for SpiShim<'_> {
    fn transaction(&mut self, operations: &mut [spi::Operation<'_, u8>]) -> Result<(), Infallible> {
        for operation in operations {
            match operation {
                spi::Operation::Write(data) => self.tally.feed(data),
                spi::Operation::Transfer(read, write) => {
                    self.tally.feed(write);
                    read.fill(0);
                }
                spi::Operation::TransferInPlace(data) => {
                    self.tally.feed(data);
                    data.fill(0);
                }
                spi::Operation::Read(data) => data.fill(0),
                spi::Operation::DelayNs(_) => {}
            }
        }
        Ok(())
    }
}

/// An I²C bus that records what it is sent (any address); reads return
/// zeros.
#[derive(Debug, Clone, Copy)]
pub struct I2cShim<'a> {
    tally: &'a Tally,
}

impl<'a> I2cShim<'a> {
    /// A bus recording into `tally`.
    pub const fn new(tally: &'a Tally) -> Self {
        Self { tally }
    }
}

impl i2c::ErrorType for I2cShim<'_> {
    type Error = Infallible;
}

impl I2c for I2cShim<'_> {
    fn transaction(
        &mut self,
        _address: u8,
        operations: &mut [i2c::Operation<'_>],
    ) -> Result<(), Infallible> {
        for operation in operations {
            match operation {
                i2c::Operation::Write(data) => self.tally.feed(data),
                i2c::Operation::Read(data) => data.fill(0),
            }
        }
        Ok(())
    }
}

/// An output pin (data/command, reset, chip select) that does nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct PinShim;

impl PinErrorType for PinShim {
    type Error = Infallible;
}

impl OutputPin for PinShim {
    fn set_low(&mut self) -> Result<(), Infallible> {
        Ok(())
    }

    fn set_high(&mut self) -> Result<(), Infallible> {
        Ok(())
    }
}

/// A delay that returns at once: the drivers' reset and power-up waits
/// matter to a panel, not to an emulator.
#[derive(Debug, Clone, Copy, Default)]
pub struct DelayShim;

impl DelayNs for DelayShim {
    fn delay_ns(&mut self, _ns: u32) {}
}
