//! The process's standard output for a command's result, where a closed pipe is the end of the
//! output, not an error: `rigd report | head -1` or `sim-rig simulate ... | head` stop reading,
//! and the command then finishes its work quietly with its own exit code, as a Unix tool does
//! (ripgrep's rule). Rust ignores SIGPIPE, so a write to a closed pipe returns `EPIPE`, which
//! `println!` turns into a panic (exit 101); writing through [`stdout`] never sees it.

use std::io::{self, Write};
use std::sync::atomic::{AtomicBool, Ordering};

/// Set once a write found the pipe closed: later output is dropped at once.
static CLOSED: AtomicBool = AtomicBool::new(false);

/// The process's stdout, with a closed pipe taken as the end of the output.
pub fn stdout() -> PipeStdout {
    PipeStdout
}

/// Whether the output has ended because its reader closed the pipe.
pub fn closed() -> bool {
    CLOSED.load(Ordering::Relaxed)
}

/// See [`stdout`]. Every other write error is returned as it is.
#[derive(Debug, Clone, Copy)]
pub struct PipeStdout;

impl PipeStdout {
    fn guard(result: io::Result<usize>, len: usize) -> io::Result<usize> {
        match result {
            Err(e) if e.kind() == io::ErrorKind::BrokenPipe => {
                CLOSED.store(true, Ordering::Relaxed);
                Ok(len)
            }
            other => other,
        }
    }
}

impl Write for PipeStdout {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if closed() {
            return Ok(buf.len());
        }
        Self::guard(io::stdout().lock().write(buf), buf.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        if closed() {
            return Ok(());
        }
        Self::guard(io::stdout().lock().flush().map(|()| 0), 0).map(|_| ())
    }
}
