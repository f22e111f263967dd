//! `microbot`: the command-line program of the micro-robot project (the subcommands are
//! `microbot_cli`'s modules).
//!
//! Errors are printed as one line on standard error with a non-zero exit status; `--help` and
//! `--version` exit 0, a usage error 2, any other error 1.

// mimalloc instead of the system allocator: burn allocates a tensor per operation, and with
// glibc's malloc a training step at minibatch 64 took 25 % longer (flex, ReLU: 201–224 µs
// against 157 µs, `cargo bench -p microbot-rl`); allocation changes no result.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

use std::process::ExitCode;

use clap::Parser;
use experiments::text::{SHOWN_CHARS, abbreviated};
use microbot_cli::{Cli, run};

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            // --help and --version.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("{}", bounded(&one_line_usage_error(&e.render().to_string())));
            return ExitCode::from(2);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", bounded(&one_line_error(&e)));
            ExitCode::FAILURE
        }
    }
}

/// Longest error line printed, in bytes; a longer one keeps its head and tail (what the message
/// says, and the value that ends it) around a note of how much was left out.
const MAX_MESSAGE: usize = 2000;

/// Every word longer than [`SHOWN_CHARS`]·4 characters (an echoed value; paths are shorter)
/// shortened with [`abbreviated`], then the whole line bounded by [`MAX_MESSAGE`]: the error of a
/// 50 MB argument or cell is a line of at most a few kB that still names the argument.
fn bounded(line: &str) -> String {
    let long = 4 * SHOWN_CHARS;
    let words: Vec<String> =
        line.split(' ').map(|w| if w.chars().count() > long { abbreviated(w) } else { w.to_string() }).collect();
    let line = words.join(" ");
    if line.len() <= MAX_MESSAGE {
        return line;
    }
    let head = line.floor_char_boundary(MAX_MESSAGE / 2);
    let tail = line.ceil_char_boundary(line.len() - MAX_MESSAGE / 4);
    format!("{} … ({} bytes left out) … {}", &line[..head], tail - head, &line[tail..])
}

/// clap's message up to its usage block, on one line: "the following required arguments were
/// not provided:" keeps the arguments' names that clap puts on the next lines.
fn one_line_usage_error(text: &str) -> String {
    let lines: Vec<&str> =
        text.lines().map(str::trim).take_while(|l| !l.starts_with("Usage:")).filter(|l| !l.is_empty()).collect();
    if lines.is_empty() { "error: invalid arguments".into() } else { lines.join(" ") }
}

/// The error and its causes on one line, each cause once: a cause whose text the message
/// already holds (an error that prints its source) is not repeated.
fn one_line_error(e: &anyhow::Error) -> String {
    let mut msg = e.to_string();
    for cause in e.chain().skip(1) {
        let c = cause.to_string();
        if !msg.contains(&c) {
            msg = format!("{msg}: {c}");
        }
    }
    msg
}
