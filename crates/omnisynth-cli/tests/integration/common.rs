//! What every module of the CLI's tests needs: the binary, and running it.

use std::io::Write;
use std::process::{Command, Output, Stdio};

/// The `omnisynth` binary under test.
pub const BIN: &str = env!("CARGO_BIN_EXE_omnisynth");

/// Run the binary with `args`, its stdin closed.
pub fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("run omnisynth")
}

/// Run the binary with `args`, `input` on its stdin.
pub fn run_stdin(args: &[&str], input: impl AsRef<[u8]>) -> Output {
    let mut child = Command::new(BIN)
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn omnisynth");
    child.stdin.take().unwrap().write_all(input.as_ref()).unwrap();
    child.wait_with_output().unwrap()
}

/// A run's stdout, which must be UTF-8.
pub fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).expect("stdout is UTF-8")
}

/// A run's stderr (lossily decoded).
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
