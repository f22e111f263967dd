//! Helpers shared by the command-line tests.

#![allow(dead_code)] // each test binary uses its own part

use std::io::{Read, Write};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A command of these tests returns within seconds; one still running after this long has
/// hung (or was accepted and started real work where it should have been refused) and is
/// killed, so that the failure is reported instead of stalling the suite.
pub const HANG: Duration = Duration::from_secs(120);

/// Run `microbot` with `args` and raw `stdin`; returns (exit code, stdout, stderr), both
/// decoded lossily. A run that outlives [`HANG`] is killed and reported as a failure.
pub fn microbot_bytes(args: &[&str], stdin: &[u8]) -> (i32, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_microbot"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (mut so, mut se) = (child.stdout.take().unwrap(), child.stderr.take().unwrap());
    let out = std::thread::spawn(move || {
        let mut b = vec![];
        let _ = so.read_to_end(&mut b);
        b
    });
    let err = std::thread::spawn(move || {
        let mut b = vec![];
        let _ = se.read_to_end(&mut b);
        b
    });
    // The program may exit before reading its input (bad options): a broken pipe is fine.
    let _ = child.stdin.take().unwrap().write_all(stdin);
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > HANG {
            let _ = child.kill();
            panic!("{:?} was still running after {HANG:?}", &args[..args.len().min(4)]);
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let (out, err) = (out.join().unwrap(), err.join().unwrap());
    (
        status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out).into_owned(),
        String::from_utf8_lossy(&err).into_owned(),
    )
}

/// Run `microbot` with `args` and `stdin`; returns (exit code, stdout, stderr).
pub fn microbot(args: &[&str], stdin: &str) -> (i32, String, String) {
    microbot_bytes(args, stdin.as_bytes())
}
