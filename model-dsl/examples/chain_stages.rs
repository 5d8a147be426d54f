use std::time::Instant;
fn main() {
    for n in [64usize, 512] {
        let reps = if n == 64 { 50 } else { 10 };
        let mut t = [0f64; 4];
        for _ in 0..reps {
            let s = Instant::now();
            let m = model_dsl::canned::mass_spring_damper(n);
            t[0] += s.elapsed().as_secs_f64();
            let s = Instant::now();
            model_dsl::validate::validate(&m).unwrap();
            t[1] += s.elapsed().as_secs_f64();
            let s = Instant::now();
            let lin = model_dsl::derive::linearize(&m);
            t[2] += s.elapsed().as_secs_f64();
            let s = Instant::now();
            for mm in [&lin.mass, &lin.damping, &lin.stiffness] {
                for (_, _, e) in mm.nonzeros() {
                    std::hint::black_box(e.factor());
                }
            }
            t[3] += s.elapsed().as_secs_f64();
        }
        for (name, x) in ["build", "validate", "linearize", "factor"].iter().zip(t) {
            println!("N={n} {name:10} {:10.1} us", x / reps as f64 * 1e6);
        }
    }
}
