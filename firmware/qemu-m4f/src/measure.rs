//! Measurements on the target: stack use by painting, time by SysTick.

use cortex_m::peripheral::{SYST, syst::SystClkSource};

/// Bytes painted below the stack pointer; more than any step needs.
const PAINT: usize = 16 * 1024;
const PATTERN: u32 = 0xA5A5_5A5A;

/// Stack bytes `f` uses (its call included): the stack below the current stack
/// pointer is painted, `f` runs, and the lowest word that changed is found.
#[inline(never)]
pub fn stack_use<R>(f: impl FnOnce() -> R) -> usize {
    let sp = cortex_m::register::msp::read() as usize;
    // Leave a margin for this function's own calls below sp (none while painting).
    let top = (sp - 64) & !3;
    let bottom = top - PAINT;
    for a in (bottom..top).step_by(4) {
        // SAFETY: [bottom, top) is RAM below the stack pointer that nothing uses now
        // (no interrupts are enabled); `f` may use it as stack afterwards.
        unsafe { core::ptr::write_volatile(a as *mut u32, PATTERN) };
    }
    core::hint::black_box(call(f));
    let lowest = (bottom..top)
        .step_by(4)
        // SAFETY: the same painted RAM, read back.
        .find(|&a| unsafe { core::ptr::read_volatile(a as *const u32) } != PATTERN)
        .unwrap_or(top);
    sp - lowest
}

#[inline(never)]
fn call<R>(f: impl FnOnce() -> R) -> R {
    f()
}

/// SysTick counting core clock ticks (24 bits, down).
pub struct Ticks {
    /// Owned so nothing else reconfigures it.
    _syst: Option<SYST>,
}

impl Ticks {
    /// Starts SysTick free-running (no interrupt); inert if the peripherals are taken.
    pub fn start(p: Option<cortex_m::Peripherals>) -> Ticks {
        Ticks {
            _syst: p.map(|p| {
                let mut syst = p.SYST;
                syst.set_clock_source(SystClkSource::Core);
                syst.set_reload(0x00FF_FFFF);
                syst.clear_current();
                syst.enable_counter();
                syst
            }),
        }
    }

    /// Ticks `f` takes (modulo 2^24: callers keep runs shorter than that).
    pub fn time<R>(&mut self, f: impl FnOnce() -> R) -> u32 {
        let start = SYST::get_current();
        core::hint::black_box(f());
        let end = SYST::get_current();
        start.wrapping_sub(end) & 0x00FF_FFFF
    }
}
