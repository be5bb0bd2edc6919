//! Report lines over semihosting without `core::fmt`: the firmware prints
//! only integers and names, and this writer has no panic path, so the
//! panic-free link proof covers the whole firmware, printing included.

use cortex_m_semihosting::hio::{self, HostStream};

/// Longest line: longer text is cut, never a panic (the bench's
/// `format= shading= machine= scene= silhouette_bound= color_bound=` line
/// takes about 130).
const CAPACITY: usize = 192;

/// One line of output, built in a fixed buffer.
#[derive(Debug, Clone)]
pub struct Line {
    buf: [u8; CAPACITY],
    len: usize,
}

impl Default for Line {
    fn default() -> Self {
        Self::new()
    }
}

impl Line {
    /// An empty line.
    pub const fn new() -> Self {
        Self {
            buf: [0; CAPACITY],
            len: 0,
        }
    }

    fn byte(&mut self, b: u8) {
        if let Some(slot) = self.buf.get_mut(self.len) {
            *slot = b;
            self.len += 1;
        }
    }

    // The appenders are called from dozens of places in a report: one
    // copy each, not one per call, saves kilobytes of flash.

    /// Appends text.
    #[inline(never)]
    pub fn str(&mut self, s: &str) -> &mut Self {
        s.bytes().for_each(|b| self.byte(b));
        self
    }

    /// Appends `n` in decimal.
    #[inline(never)]
    pub fn dec(&mut self, n: u64) -> &mut Self {
        let mut digits = [0u8; 20]; // u64::MAX has 20 digits
        let mut count = 0;
        let mut rest = n;
        loop {
            if let Some(d) = digits.get_mut(count) {
                *d = b'0' + (rest % 10) as u8;
            }
            count += 1;
            rest /= 10;
            if rest == 0 {
                break;
            }
        }
        digits.iter().take(count).rev().for_each(|&d| self.byte(d));
        self
    }

    /// Appends `n / 10^decimals` with exactly `decimals` digits after the
    /// point (truncated).
    #[inline(never)]
    pub fn fixed_point(&mut self, n: u64, decimals: u32) -> &mut Self {
        let scale = 10u64.saturating_pow(decimals);
        self.dec(n / scale);
        if decimals > 0 {
            self.byte(b'.');
            let frac = n % scale;
            // Leading zeros of the fraction.
            let mut place = scale / 10;
            while place > 1 && frac < place {
                self.byte(b'0');
                place /= 10;
            }
            self.dec(frac);
        }
        self
    }

    /// Appends `0x` and `n` as eight lower-case hex digits.
    #[inline(never)]
    pub fn hex32(&mut self, n: u32) -> &mut Self {
        self.str("0x");
        for shift in (0..8).rev() {
            let nibble = ((n >> (4 * shift)) & 0xf) as u8;
            self.byte(if nibble < 10 {
                b'0' + nibble
            } else {
                b'a' + nibble - 10
            });
        }
        self
    }

    /// The text so far.
    pub fn as_bytes(&self) -> &[u8] {
        self.buf.get(..self.len).unwrap_or(&[])
    }

    /// Writes the line and a newline to the host's stdout, if there is one.
    pub fn print(&mut self) {
        // A full line keeps its newline: its last byte gives way, so the
        // next line never runs into a cut one.
        self.len = self.len.min(CAPACITY - 1);
        self.byte(b'\n');
        if let Some(mut out) = stdout() {
            let _ = out.write_all(self.as_bytes());
        }
        self.len = 0;
    }
}

impl core::fmt::Write for Line {
    /// Appends `s`, cut at the line's capacity.
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        self.str(s);
        Ok(())
    }
}

/// The host's stdout; `None` without a semihosting host.
fn stdout() -> Option<HostStream> {
    hio::hstdout().ok()
}
