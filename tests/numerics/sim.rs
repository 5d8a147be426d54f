//! The modal recurrence (`sim::modal`) against the dense Φ recurrence it replaces above
//! `sim::DENSE_UP_TO` states: the free response from each of the study's coordinates and
//! every excitation case, on chains of 5 to 50 masses and the quarter car, to 1e-10
//! relative to each output's largest value.

use nalgebra::DVector;
use symdyn::analysis::compute::excitation;
use symdyn::analysis::compute::sim::modal::ModalDiscretization;
use symdyn::analysis::compute::sim::{self, Discretization, Propagator};
use symdyn::analysis::study::CaseKind;
use symdyn::analysis::study::{self, StudyFile};
use symdyn::analysis::{cli, study::system::System};

/// Samples per run: several periods of every chain's slowest mode at 1 kHz.
const STEPS: usize = 4001;

fn load(path: &std::path::Path) -> (System, study::Plan) {
    let model = cli::load_model(path, None).expect("model").0;
    let study = match cli::sibling_study(path) {
        Some(p) => study::read_study(&p).expect("study"),
        None => StudyFile::default(),
    };
    let plan = study::resolve(&study, None, &model).expect("plan");
    (model, plan)
}

fn chain(n: usize) -> (System, study::Plan) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("chain.sdm");
    std::fs::write(&path, crate::support::chain::chain_text(n)).unwrap();
    load(&path)
}

/// Largest |y_modal − y_dense| of each output relative to that output's largest |y_dense|.
fn worst(modal: &[f64], dense: &[f64], p: usize) -> f64 {
    let mut scale = vec![0.0_f64; p];
    for row in dense.chunks_exact(p) {
        for (s, y) in scale.iter_mut().zip(row) {
            *s = s.max(y.abs());
        }
    }
    let mut worst = 0.0_f64;
    for (rm, rd) in modal.chunks_exact(p).zip(dense.chunks_exact(p)) {
        for j in 0..p {
            let err = (rm[j] - rd[j]).abs();
            worst = worst.max(if scale[j] > 0.0 { err / scale[j] } else { err });
        }
    }
    worst
}

fn check(model: &System, plan: &study::Plan) {
    let ss = &model.ss;
    let p = ss.c.nrows();
    let dense = Discretization::new(&ss.a, &ss.b, plan.dt());
    let modal = ModalDiscretization::new(ss, plan.dt()).expect("a well-conditioned basis");
    for &c in &plan.free_coordinates {
        let mut x0 = DVector::zeros(ss.a.nrows());
        x0[c] = plan.free_size;
        let d = sim::simulate(ss, &dense, &x0, None, STEPS);
        let m = modal.simulate(&x0, None, STEPS);
        let e = worst(&m, &d, p);
        assert!(e < 1e-10, "{}: free response from {c}: {e:e}", model.name);
    }
    let x0 = DVector::zeros(ss.a.nrows());
    for kind in CaseKind::ALL {
        let ex = excitation::generate_steps(plan, kind, STEPS);
        let d = sim::simulate(ss, &dense, &x0, Some(&ex.u), STEPS);
        let m = modal.simulate(&x0, Some(&ex.u), STEPS);
        assert!(d.iter().any(|&y| y != 0.0), "{kind:?} excites nothing");
        let e = worst(&m, &d, p);
        assert!(e < 1e-10, "{}: case {kind:?}: {e:e}", model.name);
    }
}

#[test]
fn chains_agree_with_the_dense_recurrence() {
    for n in [5, 10, 20, 50] {
        let (model, plan) = chain(n);
        check(&model, &plan);
    }
}

#[test]
fn quarter_car_agrees_with_the_dense_recurrence() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let (model, plan) = load(&root.join("models/quarter_car.sdm"));
    check(&model, &plan);
}

#[test]
fn the_propagator_is_dense_up_to_its_limit_and_modal_above() {
    let small = chain(sim::DENSE_UP_TO / 2).0;
    assert!(matches!(
        Propagator::new(&small.ss, 1e-3),
        Propagator::Dense(_)
    ));
    let large = chain(sim::DENSE_UP_TO / 2 + 1).0;
    assert!(matches!(
        Propagator::new(&large.ss, 1e-3),
        Propagator::Modal(_)
    ));
}

#[test]
fn a_defective_matrix_is_refused() {
    // ẍ = u: the double eigenvalue 0 has one eigenvector, so no modal basis exists.
    let ss = model_dsl::numeric::StateSpace {
        states: vec!["x".into(), "dot(x)".into()],
        inputs: vec!["u".into()],
        a: nalgebra::DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]),
        b: nalgebra::DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
        c: nalgebra::DMatrix::identity(2, 2),
        d: nalgebra::DMatrix::zeros(2, 1),
        d1: nalgebra::DMatrix::zeros(2, 1),
    };
    assert!(ModalDiscretization::new(&ss, 1e-3).is_err());
}
