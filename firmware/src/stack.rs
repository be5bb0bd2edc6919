//! Peak-stack measurement by painting: fill the free stack with a pattern
//! before the work, and afterwards find the lowest word that changed.

use core::ptr::{addr_of, read_volatile};

/// The paint: unlikely as data (not 0, not a small integer, not a flash or
/// RAM address of these machines).
const PAINT: u32 = 0xC0DE_5AFE;

/// At most this much below the stack pointer is painted: the stack of a
/// render is far smaller, and painting mps2's 4 MiB would take seconds.
const MAX_PAINT: usize = 32 * 1024;

unsafe extern "C" {
    /// Top of the stack (cortex-m-rt: the end of RAM).
    static _stack_start: u32;
    /// The lowest address the stack may grow to (cortex-m-rt: the end of
    /// .bss/.uninit).
    static _stack_end: u32;
}

/// The painted region: `[bottom, top)`.
#[derive(Debug, Clone, Copy)]
pub struct Painted {
    bottom: usize,
    top: usize,
}

/// Paints the free stack below the current stack pointer. Call it first
/// thing in `main`, before any interrupt is enabled: nothing else may use
/// the memory below the stack pointer meanwhile.
#[inline(never)]
pub fn paint() -> Painted {
    let end = addr_of!(_stack_end) as usize;
    let sp = cortex_m::register::msp::read() as usize;
    let bottom = end.max(sp.saturating_sub(MAX_PAINT)) & !3;
    let mut top = bottom;
    // SAFETY: writes only words in [bottom, sp), which lie between the end
    // of the statics and the stack pointer: memory that nothing owns.
    // Assembly, so that no compiler-generated stack access can interleave.
    unsafe {
        core::arch::asm!(
            "mov r1, sp",
            "2:",
            "cmp r0, r1",
            "bhs 3f",
            "str r2, [r0]",
            "adds r0, r0, #4",
            "b 2b",
            "3:",
            inout("r0") top,
            out("r1") _,
            in("r2") PAINT,
            options(nostack),
        );
    }
    Painted {
        bottom,
        top: top.max(bottom),
    }
}

impl Painted {
    /// Bytes of stack used at the deepest point since [`paint`]: from the
    /// top of the stack down to the lowest word that no longer holds the
    /// paint. A word that happens to be written with the paint value reads
    /// as unused, so this can under-count by the words below it that were
    /// left untouched: at most one word in practice.
    pub fn peak(&self) -> usize {
        (addr_of!(_stack_start) as usize).saturating_sub(self.lowest_used())
    }

    /// Bytes of stack used below the stack pointer of the [`paint`] call:
    /// the peak of the work done since, without its callers' frames.
    pub fn peak_below_paint(&self) -> usize {
        self.top.saturating_sub(self.lowest_used())
    }

    /// The lowest address that no longer holds the paint (`top` if all do).
    fn lowest_used(&self) -> usize {
        let mut addr = self.bottom;
        while addr < self.top {
            // SAFETY: an aligned word of RAM inside the painted region.
            if unsafe { read_volatile(addr as *const u32) } != PAINT {
                break;
            }
            addr += 4;
        }
        addr
    }

    /// Bytes painted; the peak is exact only while below this plus what
    /// was in use at painting time.
    pub const fn painted(&self) -> usize {
        self.top.saturating_sub(self.bottom)
    }
}
