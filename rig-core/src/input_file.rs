//! Reading a file a user named (a rig config, a plan, a suspension file, a DBC, a drive file, a
//! recording, a journal): only a regular file, only up to a size limit, and never blocking on the
//! way.
//!
//! Why: a path in a plan can name a FIFO (opening it for reading blocks until a writer comes), a
//! device such as `/dev/zero` (reading it never ends) or a huge file (reading it exhausts memory).
//! The file is opened with `O_NONBLOCK` (no effect on a regular file; a FIFO's open returns at
//! once), its type and size are taken from the open descriptor (so a path swapped after a check
//! cannot slip through), and at most `max_bytes + 1` bytes are read (a file that grows while it is
//! read is still refused).
//!
//! The errors are `std::io::Error`s (kind `InvalidInput` for the type and size refusals), so every
//! loader keeps its own error type, which names the file. They say what the file is and how large,
//! never anything of its content.
//!
//! [`noting_opened`] tells a caller which files a load asked for (the daemon loads a plan for a
//! client, and must know which files its answer describes before it shows the client their
//! problems).

use std::cell::RefCell;
use std::fs::{File, OpenOptions};
use std::io::{self, Read};
use std::os::unix::fs::{FileTypeExt, OpenOptionsExt};
use std::path::{Path, PathBuf};

use nix::fcntl::OFlag;

/// The largest text config a loader reads (rig config, campaign plan, suspension file, DBC): far
/// above any real one (the bench's rig config is 6 KB, its DBC 7 KB).
pub const CONFIG_MAX_BYTES: u64 = 4 << 20;

/// The largest drive file (`t_s,displacement_m` CSV) read: about 2.5 million samples, an hour at
/// 1 kHz with room to spare.
pub const DRIVE_FILE_MAX_BYTES: u64 = 64 << 20;

/// The largest run recording read: a 10 s run is about 3.4 MB; this allows runs of hours.
pub const RECORDING_MAX_BYTES: u64 = 4 << 30;

/// The largest campaign journal read: a line is under 2 KB and a campaign of thousands of runs
/// writes a few MB.
pub const JOURNAL_MAX_BYTES: u64 = 256 << 20;

/// The largest bus log (candump `-L`, Vector ASC) `rigd import` and `rigd monitor --file` read: a
/// candump line of the bench's bus is about 43 bytes at about 4,050 frames/s (175 kB/s, 1.75 MB for
/// a 10 s run), so this holds about 50 minutes of bus, within the longest run (3600 s) of the
/// `run` bound's order, and its recording stays well within the recording's bound.
pub const LOG_MAX_BYTES: u64 = 512 << 20;

/// Reads the whole regular file at `path`, refusing anything else and anything larger than
/// `max_bytes`.
pub fn read(path: &Path, max_bytes: u64) -> io::Result<Vec<u8>> {
    let file = open(path, max_bytes)?;
    let mut bytes = Vec::new();
    file.take(max_bytes.saturating_add(1))
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > max_bytes {
        return Err(too_large(bytes.len() as u64, max_bytes));
    }
    Ok(bytes)
}

/// [`read`], as UTF-8 text.
pub fn read_to_string(path: &Path, max_bytes: u64) -> io::Result<String> {
    String::from_utf8(read(path, max_bytes)?).map_err(|e| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!(
                "not UTF-8 text (byte {} is not valid UTF-8)",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

thread_local! {
    /// The paths [`open`] was asked for on this thread while a [`noting_opened`] runs.
    static NOTED: RefCell<Option<Vec<PathBuf>>> = const { RefCell::new(None) };
}

/// Runs `f` and returns, with its result, every path this module was asked to open on this thread
/// meanwhile (opened or refused, in order). A load is synchronous, so these are the files it read
/// or tried to.
pub fn noting_opened<T>(f: impl FnOnce() -> T) -> (T, Vec<PathBuf>) {
    let outer = NOTED.with(|n| n.replace(Some(Vec::new())));
    let value = f();
    let noted = NOTED.with(|n| n.replace(outer)).unwrap_or_default();
    // A `noting_opened` around this one sees these files too.
    NOTED.with(|n| {
        if let Some(v) = n.borrow_mut().as_mut() {
            v.extend(noted.iter().cloned());
        }
    });
    (value, noted)
}

/// Opens `path` without blocking and checks, on the open descriptor, that it is a regular file of
/// at most `max_bytes`, for a reader that streams it (read it through `take(max_bytes + 1)`, so a
/// file that grows after the check is still bounded).
pub fn open(path: &Path, max_bytes: u64) -> io::Result<File> {
    NOTED.with(|n| {
        if let Some(v) = n.borrow_mut().as_mut() {
            v.push(path.to_path_buf());
        }
    });
    let file = OpenOptions::new()
        .read(true)
        .custom_flags((OFlag::O_NONBLOCK | OFlag::O_NOCTTY).bits())
        .open(path)?;
    let meta = file.metadata()?;
    let kind = meta.file_type();
    if !kind.is_file() {
        let what = if kind.is_dir() {
            "a directory"
        } else if kind.is_fifo() {
            "a FIFO"
        } else if kind.is_char_device() {
            "a character device"
        } else if kind.is_block_device() {
            "a block device"
        } else if kind.is_socket() {
            "a socket"
        } else {
            "not a file"
        };
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("not a regular file ({what}): only regular files are read"),
        ));
    }
    if meta.len() > max_bytes {
        return Err(too_large(meta.len(), max_bytes));
    }
    Ok(file)
}

fn too_large(len: u64, max_bytes: u64) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidInput,
        format!("{len} bytes, more than the {max_bytes} bytes such a file may have"),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> std::path::PathBuf {
        let dir =
            std::env::temp_dir().join(format!("rig-core-input-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_regular_file_within_the_limit_is_read_whole() {
        let dir = scratch("ok");
        let path = dir.join("a.toml");
        std::fs::write(&path, "x = 1\n").unwrap();
        assert_eq!(read_to_string(&path, 6).unwrap(), "x = 1\n");
        let err = read(&path, 5).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::InvalidInput);
        assert_eq!(
            err.to_string(),
            "6 bytes, more than the 5 bytes such a file may have"
        );
    }

    #[test]
    fn a_fifo_a_device_and_a_directory_are_refused_at_once() {
        let dir = scratch("special");
        let fifo = dir.join("fifo");
        nix::unistd::mkfifo(&fifo, nix::sys::stat::Mode::S_IRWXU).unwrap();
        // With no writer, a blocking open would never return: this one must, refused.
        let err = read(&fifo, CONFIG_MAX_BYTES).unwrap_err();
        assert!(err.to_string().contains("(a FIFO)"), "{err}");
        let err = read(Path::new("/dev/zero"), CONFIG_MAX_BYTES).unwrap_err();
        assert!(err.to_string().contains("(a character device)"), "{err}");
        let err = read(&dir, CONFIG_MAX_BYTES).unwrap_err();
        assert!(err.to_string().contains("(a directory)"), "{err}");
    }

    #[test]
    fn the_files_a_load_asked_for_are_noted() {
        let dir = scratch("noted");
        let a = dir.join("a.toml");
        std::fs::write(&a, "x").unwrap();
        let missing = dir.join("missing.toml");
        let ((), noted) = noting_opened(|| {
            read(&a, 10).unwrap();
            let ((), inner) = noting_opened(|| assert!(read(&missing, 10).is_err()));
            assert_eq!(inner, std::slice::from_ref(&missing));
        });
        assert_eq!(noted, [a.clone(), missing]);
        // Nothing is noted outside.
        read(&a, 10).unwrap();
        assert!(NOTED.with(|n| n.borrow().is_none()));
    }

    #[test]
    fn text_that_is_not_utf8_says_where() {
        let dir = scratch("utf8");
        let path = dir.join("bad.toml");
        std::fs::write(&path, b"ab\xffcd").unwrap();
        let err = read_to_string(&path, CONFIG_MAX_BYTES).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::InvalidData);
        assert!(err.to_string().contains("byte 2"), "{err}");
    }
}
