//! A minimal register-level HAL for the TI Stellaris LM3S6965 (Cortex-M3):
//! the clock gates, GPIO output pins and SSI0 as an SPI master, enough to
//! drive the LM3S6965EVB's OLED panel. The `lm3s6965` crate has interrupt
//! bindings only, so each register used here is one documented constant,
//! and each access is one volatile read or write.
//!
//! How the EVB, and QEMU's `lm3s6965evb` model of it (`hw/arm/stellaris.c`),
//! wire the panel:
//!
//! - SSI0 (a PL022-compatible SSP at 0x4000_8000) is shared by the SSD0323
//!   OLED controller and the SD card slot. Its signals are PA2 (clock), PA3
//!   (Fss, the OLED's chip select on the board), PA4 (Rx) and PA5 (Tx).
//! - PC7 is the OLED's D/C line: low for a command byte, high for data.
//! - PD0 is the SD card's chip select, active low. QEMU splits this one line
//!   to both devices: the SD card is selected while it is low, the SSD0323
//!   (whose model selects on a high level) while it is high. Driving PD0
//!   high therefore deselects the card on the board and selects the panel
//!   in QEMU.
//!
//! QEMU ignores the clock gates, the alternate-function selection and the
//! bit rate; they are set anyway so that the same code runs on the board.

use core::convert::Infallible;
use core::ptr::{read_volatile, write_volatile};

use embedded_hal::digital::{ErrorType as PinErrorType, OutputPin};
use embedded_hal::spi::{self, Operation, SpiDevice};

/// System control: run-mode clock gating control register 1 (bit 4: SSI0).
const SYSCTL_RCGC1: *mut u32 = 0x400F_E104 as *mut u32;
/// System control: run-mode clock gating control register 2 (bit n: GPIO
/// port n, A = 0).
const SYSCTL_RCGC2: *mut u32 = 0x400F_E108 as *mut u32;
/// RCGC1's SSI0 bit.
const RCGC1_SSI0: u32 = 1 << 4;

/// Base addresses of GPIO ports A, C and D (APB aperture).
const GPIO_A: usize = 0x4000_4000;
const GPIO_C: usize = 0x4000_6000;
const GPIO_D: usize = 0x4000_7000;
/// GPIO register offsets. DATA is a 256-word window: address bits 9:2
/// mask the bits a write changes, so a pin is written without a
/// read-modify-write.
const GPIO_DATA: usize = 0x000;
const GPIO_DIR: usize = 0x400;
const GPIO_AFSEL: usize = 0x420;
const GPIO_DEN: usize = 0x51C;

/// SSI0's base address and register offsets (the PL022 layout).
const SSI0: usize = 0x4000_8000;
const SSI_CR0: usize = 0x00;
const SSI_CR1: usize = 0x04;
const SSI_DR: usize = 0x08;
const SSI_SR: usize = 0x0C;
const SSI_CPSR: usize = 0x10;
/// SR bits: transmit FIFO not full, receive FIFO not empty, busy.
const SR_TNF: u32 = 1 << 1;
const SR_RNE: u32 = 1 << 2;
const SR_BSY: u32 = 1 << 4;
/// CR1's port-enable bit (SSE); the rest 0 selects master, no loopback.
const CR1_SSE: u32 = 1 << 1;
/// CR0: 8-bit frames (DSS = 7), Motorola SPI (FRF = 0), mode 3 (SPO = 1,
/// SPH = 1: the SSD0323 samples on the rising edge with the clock idling
/// high, as TI's driver for this panel sets it), serial clock rate SCR = 2.
/// QEMU checks only DSS: the frame mask comes from it, and with CR0 never
/// written every byte would be sent as 0.
const CR0_MODE3_8BIT: u32 = (2 << 8) | (1 << 7) | (1 << 6) | 7;
/// Clock prescale: the bit rate is f_sys / (CPSR · (1 + SCR)), about 2 MHz
/// from the reset clock (the 12 MHz internal oscillator; QEMU models 12.5
/// MHz), under the SSD0323's 4 MHz (its minimum clock period is 250 ns).
/// CPSR must be even and at least 2.
const CPSR_DIV2: u32 = 2;

/// The register at `base + offset`, as a pointer.
fn reg(base: usize, offset: usize) -> *mut u32 {
    (base + offset) as *mut u32
}

/// Sets `bits` in a read-write register.
///
/// # Safety
/// `r` must be a valid, aligned peripheral register that no interrupt
/// handler writes at the same time.
unsafe fn set_bits(r: *mut u32, bits: u32) {
    // SAFETY: the caller's guarantee; one read and one write, both volatile.
    unsafe { write_volatile(r, read_volatile(r) | bits) }
}

/// The LM3S6965EVB's OLED wiring, once configured: SSI0 as the panel's SPI
/// device, PC7 as its D/C pin. PD0 is driven high (SD card deselected).
#[allow(missing_debug_implementations)] // plain register handles
pub struct OledPins {
    /// SSI0, an `SpiDevice` whose chip select is the SSI's own Fss.
    pub spi: Ssi0,
    /// PC7, the D/C line.
    pub dc: GpioPin,
}

impl OledPins {
    /// Turns on the clocks of SSI0 and GPIO ports A, C and D, routes PA2..PA5
    /// to SSI0, makes PC7 and PD0 outputs (PD0 high), and enables SSI0 as an
    /// 8-bit mode-3 master.
    ///
    /// # Safety
    /// Call once: the returned handles own SSI0, PC7 and PD0, and nothing
    /// else may use those registers.
    pub unsafe fn take() -> Self {
        // SAFETY (every access below): the addresses are the LM3S6965's
        // documented registers, word-aligned, and the caller gives this
        // function sole use of them; no interrupt handler touches them.
        unsafe {
            // Clock gates: SSI0, and GPIO A (bit 0), C (bit 2), D (bit 3).
            set_bits(SYSCTL_RCGC1, RCGC1_SSI0);
            set_bits(SYSCTL_RCGC2, (1 << 0) | (1 << 2) | (1 << 3));
            // A read back: the datasheet asks for a few clocks between
            // enabling a peripheral's clock and touching its registers.
            let _ = read_volatile(SYSCTL_RCGC2);

            // PA2 clock, PA3 Fss, PA4 Rx, PA5 Tx: SSI0 alternate function,
            // digital enable.
            let ssi_pins = 0b0011_1100;
            set_bits(reg(GPIO_A, GPIO_AFSEL), ssi_pins);
            set_bits(reg(GPIO_A, GPIO_DEN), ssi_pins);
        }
        let dc = GpioPin::output(GPIO_C, 7, false);
        // PD0 high: the SD card is deselected (and QEMU's SSD0323 selected).
        let _sd_cs = GpioPin::output(GPIO_D, 0, true);

        // SAFETY: as above, SSI0's registers, owned by this function.
        unsafe {
            // Disabled while it is configured, as the datasheet requires.
            write_volatile(reg(SSI0, SSI_CR1), 0);
            write_volatile(reg(SSI0, SSI_CPSR), CPSR_DIV2);
            write_volatile(reg(SSI0, SSI_CR0), CR0_MODE3_8BIT);
            write_volatile(reg(SSI0, SSI_CR1), CR1_SSE);
        }
        Self {
            spi: Ssi0 { _private: () },
            dc,
        }
    }
}

/// A GPIO pin configured as a digital output.
#[derive(Debug)]
pub struct GpioPin {
    /// DATA's address with only this pin's bit in the mask (bits 9:2).
    data: *mut u32,
    /// This pin's bit in the port.
    bit: u32,
}

impl GpioPin {
    /// Makes pin `pin` (0..=7) of the port at `base` a digital output at
    /// `high`: the level is written before the direction, so the pin never
    /// glitches to the other level.
    fn output(base: usize, pin: u8, high: bool) -> Self {
        let bit = 1u32 << (pin & 7);
        let data = reg(base, GPIO_DATA + ((bit as usize) << 2));
        let mut this = Self { data, bit };
        this.write(high);
        // SAFETY: the port's documented DIR and DEN registers; `OledPins::take`
        // owns these pins and is the only caller.
        unsafe {
            set_bits(reg(base, GPIO_DIR), bit);
            set_bits(reg(base, GPIO_DEN), bit);
        }
        this
    }

    /// Drives the pin. The masked DATA address changes only this pin.
    fn write(&mut self, high: bool) {
        // SAFETY: `data` is the port's DATA window masked to this pin, a
        // valid, aligned register; a masked write touches no other pin.
        unsafe { write_volatile(self.data, if high { self.bit } else { 0 }) }
    }
}

impl PinErrorType for GpioPin {
    type Error = Infallible;
}

impl OutputPin for GpioPin {
    fn set_low(&mut self) -> Result<(), Infallible> {
        self.write(false);
        Ok(())
    }

    fn set_high(&mut self) -> Result<(), Infallible> {
        self.write(true);
        Ok(())
    }
}

/// SSI0 as an embedded-hal `SpiDevice`: its chip select is the SSI's own
/// Fss pin, which the hardware asserts around every frame, so a transaction
/// needs no GPIO. Each transaction ends only once the last bit is out
/// (`BSY` clear), so the caller may change D/C right after it.
#[derive(Debug)]
pub struct Ssi0 {
    _private: (),
}

impl Ssi0 {
    /// Status register.
    fn status(&self) -> u32 {
        // SAFETY: SSI0's SR, a read-only status register; reading it has no
        // side effect.
        unsafe { read_volatile(reg(SSI0, SSI_SR)) }
    }

    /// Pops one received frame (the panel sends nothing useful back).
    fn pop(&mut self) -> u8 {
        // SAFETY: SSI0's DR; a read pops the receive FIFO, which this
        // handle owns. The frame is 8 bits, so the cast keeps it whole.
        unsafe { read_volatile(reg(SSI0, SSI_DR)) as u8 }
    }

    /// Sends one byte and returns the byte clocked in with it.
    fn transfer_byte(&mut self, byte: u8) -> u8 {
        while self.status() & SR_TNF == 0 {}
        // SAFETY: SSI0's DR; a write pushes the transmit FIFO, which is
        // not full (checked above).
        unsafe { write_volatile(reg(SSI0, SSI_DR), u32::from(byte)) }
        // Keep the receive FIFO drained: QEMU's PL022 stalls the transmit
        // side while its 8-entry receive FIFO is full, and the board would
        // overrun it.
        while self.status() & SR_RNE == 0 {}
        self.pop()
    }

    /// Waits until the last frame is out, and empties the receive FIFO.
    fn flush(&mut self) {
        while self.status() & SR_BSY != 0 {}
        while self.status() & SR_RNE != 0 {
            let _ = self.pop();
        }
    }
}

impl spi::ErrorType for Ssi0 {
    type Error = Infallible;
}

impl SpiDevice<u8> for Ssi0 {
    fn transaction(&mut self, operations: &mut [Operation<'_, u8>]) -> Result<(), Infallible> {
        for op in operations {
            match op {
                Operation::Write(bytes) => bytes.iter().for_each(|b| {
                    let _ = self.transfer_byte(*b);
                }),
                Operation::Read(bytes) => bytes.iter_mut().for_each(|b| *b = self.transfer_byte(0)),
                Operation::Transfer(read, write) => {
                    // Equal lengths are not required: pad the write with 0,
                    // drop the extra reads (embedded-hal's contract).
                    for i in 0..read.len().max(write.len()) {
                        let got = self.transfer_byte(write.get(i).copied().unwrap_or(0));
                        if let Some(r) = read.get_mut(i) {
                            *r = got;
                        }
                    }
                }
                Operation::TransferInPlace(bytes) => {
                    bytes.iter_mut().for_each(|b| *b = self.transfer_byte(*b))
                }
                Operation::DelayNs(ns) => {
                    // Out with what was sent before, then at least `ns`:
                    // one cycle is 50 ns or more up to a 20 MHz clock.
                    self.flush();
                    cortex_m::asm::delay(*ns / 50 + 1);
                }
            }
        }
        self.flush();
        Ok(())
    }
}
