//! The generated shallot planter on an emulated Cortex-M4F (QEMU `mps2-an386`): runs the
//! [`scenario`] in f64 and f32 and prints, over semihosting, the final states as bit
//! patterns (so the host can compare f64 bit for bit), `size_of::<Model>()`, the stack
//! one RK4 step uses (measured by painting the stack), and SysTick ticks for the runs
//! (instructions, under `-icount shift=0`). Then it exits QEMU. Run and compared with
//! the host by `generated/tests/generated_code/firmware.rs`; the line format is stated there.

#![no_std]
#![no_main]

mod measure;
mod scenario;

use core::hint::black_box;
use core::mem::size_of;
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use generated::{shallot_planter as m64, shallot_planter_f32 as m32};

#[entry]
fn main() -> ! {
    let mut ticks = measure::Ticks::start(cortex_m::Peripherals::take());
    let model64 = m64::Model::new(&m64::Params::default());
    let model32 = m32::Model::new(&m32::Params::default());
    hprintln!("size_of Model f64 {}", size_of::<m64::Model>());
    hprintln!("size_of Model f32 {}", size_of::<m32::Model>());

    let (x, u) = (scenario::initial_state(), scenario::input());
    let used = measure::stack_use(|| black_box(model64.step_rk4(&x, &u, scenario::DT)));
    hprintln!("stack step_rk4 f64 {}", used);
    let (x, u) = (x.map(|v| v as f32), u.map(|v| v as f32));
    let used = measure::stack_use(|| black_box(model32.step_rk4(&x, &u, scenario::DT as f32)));
    hprintln!("stack step_rk4 f32 {}", used);

    // Instructions: ticks for `delay` (about one instruction per cycle asked), then for
    // the runs; 0 and STEPS steps, so the difference is the steps alone.
    hprintln!(
        "ticks delay 1000000 {}",
        ticks.time(|| cortex_m::asm::delay(1_000_000))
    );
    for (name, steps) in [("0", 0), ("steps", scenario::STEPS)] {
        let t = ticks.time(|| black_box(scenario::run_f64(&model64, black_box(steps))));
        hprintln!("ticks f64 {} {}", name, t);
        let t = ticks.time(|| black_box(scenario::run_f32(&model32, black_box(steps))));
        hprintln!("ticks f32 {} {}", name, t);
    }

    let x = scenario::run_f64(&model64, scenario::STEPS);
    for (i, v) in x.iter().enumerate() {
        hprintln!("f64 {} {:016x}", i, v.to_bits());
    }
    let x = scenario::run_f32(&model32, scenario::STEPS);
    for (i, v) in x.iter().enumerate() {
        hprintln!("f32 {} {:08x}", i, v.to_bits());
    }
    hprintln!("done");
    debug::exit(debug::EXIT_SUCCESS);
    halt()
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    hprintln!("panic: {}", info);
    debug::exit(debug::EXIT_FAILURE);
    halt()
}

/// After a semihosting exit (QEMU has stopped): never reached on QEMU.
fn halt() -> ! {
    loop {
        cortex_m::asm::wfi();
    }
}
