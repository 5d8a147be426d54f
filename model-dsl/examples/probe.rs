fn main() {
    let path = std::env::args().nth(1).unwrap();
    match model_dsl::derive_file(std::path::Path::new(&path)) {
        Ok(d) => {
            for w in &d.model.warnings {
                eprintln!("{}", w.render(None));
            }
            let l = &d.lin;
            let c = &d.model.coords;
            let u = &d.model.inputs;
            for (name, m, inp) in [
                ("M", &l.mass, false),
                ("C", &l.damping, false),
                ("K", &l.stiffness, false),
                ("E0", &l.input_stiffness, true),
                ("E1", &l.input_damping, true),
            ] {
                for (i, j, e) in m.nonzeros() {
                    let cj = if inp { &u[j].name } else { &c[j].name };
                    println!("{name}[{}, {}] = {}", c[i].name, cj, e.factor());
                }
            }
            for (i, g) in l.static_load.iter().enumerate() {
                println!("G[{}] = {}", c[i].name, g.factor());
            }
            let sys = d.linear_system(&Default::default()).unwrap();
            let ss = sys.state_space().unwrap();
            for e in ss.eigenvalues() {
                println!("{:.6} {:+.6}i", e.re, e.im);
            }
        }
        Err(e) => eprintln!("{e}"),
    }
}
