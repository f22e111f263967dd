//! `cargo xtask`: project automation.
//!
//! * `cargo xtask reproduce [--profile quick|paper|study-…] [--config FILE] [--out DIR] [--shard I/N]
//!   [--threads N]` — regenerate every figure of the paper from real training runs (default: the
//!   paper-scale profile `configs/paper.toml`, outputs in `results/`), or run one of the studies
//!   (`study-three-media`, `study-crossing`, `study-noise`, `study-noise-learn`, `study-similar`,
//!   `study-unseen-medium`, `study-constants`, `study-constants-noise`: docs/studies.md);
//! * `cargo xtask figures [--out DIR]` — redraw the SVGs and `REPORT.md` from saved CSV/JSON;
//! * `cargo xtask merge --out DIR SHARD_DIR…` — assemble the outputs of `--shard` runs;
//! * `cargo xtask bench` — run the benchmarks of every crate;
//! * `cargo xtask modules` — draw the module graph of every crate and check it: no circle, and
//!   `experiments`' imports going down the layers its `lib.rs` documents ([`modules`]);
//! * `cargo xtask unify` — check that `maturin develop` sees each shared dependency with the
//!   features `cargo test --workspace` gives it, so that it reuses the tests' build ([`unify`]);
//! * `cargo xtask docs [--check]` — refresh the docs' excerpts of the committed results
//!   (`<!-- excerpt: … -->` blocks, [`docs`]); with `--check`, only say which are stale.
//!
//! The experiment commands build the `microbot` program in release mode and pass the arguments
//! on (`microbot reproduce --help` documents them).

mod docs;
mod modules;
mod unify;

use std::process::{Command, ExitCode};

fn cargo() -> Command {
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
}

fn status(mut cmd: Command) -> ExitCode {
    match cmd.status() {
        Ok(s) if s.success() => ExitCode::SUCCESS,
        Ok(s) => ExitCode::from(s.code().map_or(1, |c| c.clamp(1, 255) as u8)),
        Err(e) => {
            eprintln!("error: cannot run cargo: {e}");
            ExitCode::FAILURE
        }
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("bench") => {
            let mut cmd = cargo();
            cmd.args(["bench", "--workspace"]).args(&args[1..]);
            status(cmd)
        }
        Some(sub @ ("reproduce" | "figures" | "merge")) => {
            let mut cmd = cargo();
            cmd.args(["run", "--quiet", "--release", "--package", "microbot-cli", "--bin", "microbot", "--", sub])
                .args(&args[1..]);
            status(cmd)
        }
        Some("modules") => {
            let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("the workspace");
            print!("{}", modules::render(&modules::workspace(root)));
            let v = modules::violations(root);
            for line in &v {
                eprintln!("error: {line}");
            }
            if v.is_empty() { ExitCode::SUCCESS } else { ExitCode::FAILURE }
        }
        Some("docs") => {
            let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("the workspace");
            let check = args.get(1).is_some_and(|a| a == "--check");
            let report = docs::run(root, !check);
            for line in &report {
                eprintln!("{}{line}", if check { "error: " } else { "refreshed: " });
            }
            if check && !report.is_empty() { ExitCode::FAILURE } else { ExitCode::SUCCESS }
        }
        Some("unify") => match unify::run("microbot-py") {
            Ok(lines) if lines.is_empty() => {
                println!("microbot-py alone resolves every shared dependency as the workspace does");
                ExitCode::SUCCESS
            }
            Ok(lines) => {
                for line in &lines {
                    eprintln!("error: {line}");
                }
                ExitCode::FAILURE
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::FAILURE
            }
        },
        _ => {
            eprintln!(
                "usage: cargo xtask <reproduce|figures|merge|bench|modules|unify|docs> [ARGS]  (see `cargo xtask reproduce --help`)"
            );
            ExitCode::from(2)
        }
    }
}
