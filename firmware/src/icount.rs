//! Instruction counting under QEMU's `-icount shift=0`.
//!
//! With `shift=0` QEMU advances virtual time by exactly 1 ns per executed
//! instruction, and its SysTick counts the board's modelled core clock in
//! virtual time (QEMU's TCG has no cycle model). So `ticks` SysTick ticks
//! at `f` Hz are `ticks · 10⁹ / f` instructions: 40 per tick on mps2-an386
//! (25 MHz), 62.5 on the micro:bit (16 MHz). [`known_loop`] checks this
//! against a loop whose instruction count is known exactly; the firmware
//! prints both, and `ci.sh` fails if they disagree.
//!
//! SysTick is a 24-bit down-counter; its exception (see [`on_wrap`]) counts
//! wraps, so measurements of any length are exact to one tick.

use core::sync::atomic::{AtomicU32, Ordering};

use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;

/// SysTick's reload value: the full 24-bit range, one wrap every 2²⁴ ticks.
const RELOAD: u32 = 0x00ff_ffff;

/// Wraps of the counter since [`Counter::start`]. Only the SysTick handler
/// writes it (a load and a store: thumbv6m has no atomic read-modify-write).
static WRAPS: AtomicU32 = AtomicU32::new(0);

/// Call from the `SysTick` exception handler: counts one wrap.
pub fn on_wrap() {
    WRAPS.store(
        WRAPS.load(Ordering::Relaxed).wrapping_add(1),
        Ordering::Relaxed,
    );
}

/// A running SysTick in processor-clock mode, counting elapsed ticks.
#[allow(missing_debug_implementations)] // SYST has no Debug
pub struct Counter {
    syst: SYST,
    clock_hz: u32,
}

impl Counter {
    /// Starts SysTick from the processor clock, `clock_hz` Hz, with the
    /// wrap interrupt enabled.
    pub fn start(mut syst: SYST, clock_hz: u32) -> Self {
        syst.disable_counter();
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(RELOAD);
        syst.clear_current();
        syst.enable_counter();
        // Writing VAL clears it to 0; it reloads on the next tick without
        // an exception. Wait for that, so that every later change of VAL
        // is a genuine count-down.
        while SYST::get_current() == 0 {}
        WRAPS.store(0, Ordering::Relaxed);
        syst.enable_interrupt();
        Self { syst, clock_hz }
    }

    /// Ticks since the start, consistent across a wrap: the wrap count is
    /// read before and after the counter and the read repeated if a wrap
    /// came in between.
    pub fn now(&self) -> u64 {
        loop {
            let before = WRAPS.load(Ordering::Relaxed);
            let current = SYST::get_current();
            if WRAPS.load(Ordering::Relaxed) == before {
                return u64::from(before) * (u64::from(RELOAD) + 1)
                    + u64::from(RELOAD - current.min(RELOAD));
            }
        }
    }

    /// Runs `f` and returns its result with the instructions it took.
    pub fn measure<R>(&self, f: impl FnOnce() -> R) -> (R, u64) {
        let start = self.now();
        let result = f();
        let ticks = self.now().saturating_sub(start);
        (result, self.instructions(ticks))
    }

    /// Instructions in `ticks` ticks: 1 instruction = 1 ns of virtual time.
    pub fn instructions(&self, ticks: u64) -> u64 {
        // ticks < 2^40 for any run shorter than days of virtual time, so
        // the product stays far below 2^64.
        ticks.saturating_mul(1_000_000_000) / u64::from(self.clock_hz.max(1))
    }

    /// Stops the counter and hands SysTick back.
    pub fn stop(mut self) -> SYST {
        self.syst.disable_interrupt();
        self.syst.disable_counter();
        self.syst
    }
}

/// Runs a loop of exactly `2 · iterations` instructions (`subs`, `bne`),
/// for `iterations ≥ 1`: the reference the counting method is checked
/// against.
#[inline(never)]
pub fn known_loop(iterations: u32) {
    let iterations = iterations.max(1);
    // SAFETY: touches only r0 and the flags.
    unsafe {
        core::arch::asm!(
            "2:",
            "subs r0, r0, #1",
            "bne 2b",
            inout("r0") iterations => _,
            options(nomem, nostack),
        );
    }
}
