//! Minimal CLI of the `analysis` branch; the real main.rs (in main) wires `analyze` the same way.

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "symdyn", about = "Linearized multibody vibration models from energies")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Vibration analysis and report (stability, time responses, RMS/peak, FRF, claims).
    Analyze(symdyn::analysis::cli::AnalyzeArgs),
}

fn main() {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Analyze(args) => symdyn::analysis::cli::run(args),
    };
    if let Err(e) = result {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
