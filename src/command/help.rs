//! The help texts that clap's derive does not write from the doc comments.

/// What `symdyn fmu --help` says after the options: the variables and how each
/// interface advances the state.
pub const FMU_HELP: &str = "\
Variables: every parameter (causality parameter, variability tunable, with its unit and
description), the inputs, the outputs y = [q ; dot(q)], the states x[...] and their
derivatives der(x[...]).

Stepping: Co-Simulation uses the exact zero-order-hold discretization of the state
space, x+ = Phi x + Gamma u with [Phi Gamma; 0 I] = exp([A B; 0 0] h), the inputs held
at their values at the start of each communication step (Phi and Gamma recomputed when
h or a parameter changes). Model Exchange gives dx/dt = A x + B u to the importer's
integrator. The state is symdyn's, x = [q ; dot(q) - inv(M) E1 u], so the inputs' rates
(a terrain input's u') are never needed and the outputs equal symdyn's state space.

Derivatives and state: directional derivatives (and FMI 3.0's adjoint derivatives) are
A, B, C, D at the current parameter values; the FMU state can be got, set and
serialized. --fmi-version 2 (default) or 3.

Binary: binaries/linux64/<model>.so for FMI 2.0, binaries/x86_64-linux/<model>.so for
FMI 3.0 (the platform's folder on macOS and Windows), compiled with rustc --crate-type
cdylib -C opt-level=2; no crate is downloaded. Without a rustc the command fails with
exit code 1.";

/// The exit codes, shown by `--help`.
pub const EXIT_CODES: &str = "\
Exit codes:
  0  success
  1  an error in an input (model, parameter, study or derive JSON file, output directory);
     the message starts with `error:` and names the file, line and column where there is one
  2  a usage error (unknown option, missing argument)
`symdyn diff` follows the `diff` tool instead: 0 equal, 1 different, 2 any error.

Input files must be regular files of at most 16 MiB, in UTF-8.";
