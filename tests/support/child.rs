//! A test's child process for the kill tests: the same test binary run again with only one
//! `#[ignore]`d test selected (the child's side), an environment variable telling it what to
//! do, and a marker line on its stdout saying it has reached the point where it is to be killed.

use std::ffi::OsStr;
use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};

/// Starts the ignored test `name` of this binary with `env` set and returns once it has printed
/// a line containing `ready`. Panics (killing the child) if it ends before that, with `waiting_for`
/// in the message.
pub fn spawn_until_ready(name: &str, env: (&str, &OsStr), ready: &str, waiting_for: &str) -> Child {
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args([
            "--ignored",
            "--exact",
            name,
            "--nocapture",
            "--test-threads=1",
        ])
        .env(env.0, env.1)
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .unwrap();
    let stdout = child.stdout.take().unwrap();
    for line in BufReader::new(stdout).lines() {
        match line {
            Ok(line) if line.contains(ready) => return child,
            Ok(_) => continue,
            Err(e) => {
                let _ = child.kill();
                panic!("the child's stdout failed before {waiting_for}: {e}");
            }
        }
    }
    let _ = child.kill();
    panic!("the child stopped before {waiting_for}");
}
