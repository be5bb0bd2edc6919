//! The frame checksum that the host tools and the firmware both print, so
//! that a render on a microcontroller can be compared with the host's by
//! one number.

use embedded_graphics_core::pixelcolor::Rgb565;
use embedded_graphics_core::pixelcolor::raw::{RawData, RawU16};

/// FNV-1a's 32-bit offset basis.
const FNV_OFFSET: u32 = 0x811c_9dc5;
/// FNV-1a's 32-bit prime.
const FNV_PRIME: u32 = 0x0100_0193;

/// 32-bit FNV-1a over a frame's Rgb565 raw values, each as two
/// little-endian bytes, in the order they are pushed (row-major for
/// `render --checksum` and the firmware).
///
/// ```
/// use embedded_graphics_core::pixelcolor::{Rgb565, RgbColor};
/// use fixray::FrameChecksum;
/// let mut sum = FrameChecksum::new();
/// assert_eq!(sum.value(), 0x811c_9dc5); // nothing hashed yet
/// sum.push(Rgb565::BLACK);
/// sum.push(Rgb565::WHITE);
/// assert_eq!(sum.pixels(), 2);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameChecksum {
    hash: u32,
    pixels: u64,
}

impl FrameChecksum {
    /// An empty checksum.
    pub const fn new() -> Self {
        Self {
            hash: FNV_OFFSET,
            pixels: 0,
        }
    }

    /// Hashes one more pixel.
    pub fn push(&mut self, color: Rgb565) {
        for byte in RawU16::from(color).into_inner().to_le_bytes() {
            self.hash = (self.hash ^ u32::from(byte)).wrapping_mul(FNV_PRIME);
        }
        self.pixels += 1;
    }

    /// The hash of the pixels pushed so far.
    pub const fn value(&self) -> u32 {
        self.hash
    }

    /// How many pixels were pushed.
    pub const fn pixels(&self) -> u64 {
        self.pixels
    }
}

impl Default for FrameChecksum {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_fnv1a_test_vectors() {
        // FNV-1a of the bytes 0x00 0x00 (Rgb565 black) and of 0xff 0xff.
        let mut black = FrameChecksum::new();
        black.push(Rgb565::new(0, 0, 0));
        let mut white = FrameChecksum::new();
        white.push(Rgb565::new(31, 63, 31));
        let byte_by_byte = |bytes: &[u8]| {
            bytes.iter().fold(FNV_OFFSET, |h, &b| {
                (h ^ u32::from(b)).wrapping_mul(FNV_PRIME)
            })
        };
        assert_eq!(black.value(), 0x1176_97cd); // FNV-1a("\0\0")
        assert_eq!(black.value(), byte_by_byte(&[0, 0]));
        assert_eq!(white.value(), byte_by_byte(&[0xff, 0xff]));
        // Little-endian: red (0xf800) hashes 0x00 then 0xf8.
        let mut red = FrameChecksum::new();
        red.push(Rgb565::new(31, 0, 0));
        assert_eq!(red.value(), byte_by_byte(&[0x00, 0xf8]));
    }
}
