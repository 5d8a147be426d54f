//! The exports checked by their real consumers: the Python module (NumPy,
//! python-control), the MATLAB script in GNU Octave, the FMU in FMPy, the sweep's NumPy
//! file, the LaTeX compiled by pdflatex, and hostile model text through every printer
//! into its consumer (`hostile_text`). Under `CI` a missing consumer fails its test;
//! elsewhere it is skipped, loudly.

#[path = "../support/mod.rs"]
mod support;

mod fmu;
mod hostile_names;
mod hostile_text;
mod latex;
mod octave;
mod python;
mod sweep_numpy;
