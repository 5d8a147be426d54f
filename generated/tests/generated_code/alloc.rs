//! The generated model allocates nothing: `Model::new`, `rhs`, `output`,
//! `accelerations`, the RK4 steps and `state_space` run under a counting global allocator.

use generated::shallot_planter::{Model, N_COORDINATES, N_INPUTS, N_STATES, Params, state_space};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    // Per thread: only this thread's allocations while measuring count (the harness runs
    // other tests on other threads at the same time).
    static MEASURING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    if MEASURING.with(Cell::get) {
        ALLOCATIONS.with(|a| a.set(a.get() + 1));
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn measured<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let before = ALLOCATIONS.with(Cell::get);
    MEASURING.with(|m| m.set(true));
    let out = f();
    MEASURING.with(|m| m.set(false));
    (out, ALLOCATIONS.with(Cell::get) - before)
}

#[test]
fn the_counter_counts() {
    let (v, n) = measured(|| vec![1u8; 16]);
    assert_eq!(v.len(), 16);
    assert_eq!(n, 1);
}

#[test]
fn no_allocation_in_new_rhs_and_steps() {
    let ((x, ss), n) = measured(|| {
        let p = std::hint::black_box(Params::default());
        let model = Model::new(&p);
        let checked = Model::try_new(&p).is_ok();
        let mut x = [0.0; N_STATES];
        let mut u = [0.0; N_INPUTS];
        for k in 0..1000 {
            u[8] = 0.01 * (k as f64 * 1e-3).sin();
            x = model.step_rk4(&x, &u, 1e-3);
            x = model.step_rk4_varying(&x, &u, &u, &u, 1e-3);
            let dx = model.rhs(&x, &u);
            let y = model.output(&x, &u);
            let q: [f64; N_COORDINATES] = core::array::from_fn(|i| y[i]);
            let qd: [f64; N_COORDINATES] = core::array::from_fn(|i| y[N_COORDINATES + i]);
            let a = model.accelerations(&q, &qd, &u, &u);
            x[0] += 1e-12 * (dx[0] + a[0]);
        }
        assert!(checked);
        (x, state_space(&p))
    });
    assert_eq!(n, 0, "allocations in the generated code");
    assert!(x.iter().all(|v| v.is_finite()));
    assert!(ss.a[0][8] == 1.0);
}
