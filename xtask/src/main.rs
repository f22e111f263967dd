//! `cargo xtask`: project automation.
//!
//! * `cargo xtask reproduce` — regenerate every figure of the paper from real runs (needs the
//!   experiments of the project's experiments issue; until they exist it says so and fails).
//! * `cargo xtask bench` — run the benchmarks of every crate.

use std::process::{Command, ExitCode};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("bench") => {
            let status = Command::new(env!("CARGO")).args(["bench", "--workspace"]).status();
            match status {
                Ok(s) if s.success() => ExitCode::SUCCESS,
                _ => ExitCode::FAILURE,
            }
        }
        Some("reproduce") => {
            eprintln!(
                "error: the paper's experiments are not built yet (crates/experiments holds only `microbot simulate` so far); \
                 see the open experiments issue"
            );
            ExitCode::FAILURE
        }
        _ => {
            eprintln!("usage: cargo xtask <reproduce|bench>");
            ExitCode::from(2)
        }
    }
}
