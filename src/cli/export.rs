//! `rigd export --candump <run.mcap>`: the raw bus of a recording as a candump `-L` log, the text
//! format can-utils (`canplayer`, `log2asc`), python-can and SavvyCAN read:
//! `(1700000000.123456) can0 123#DEADBEEF`. Error frames are written with the SocketCAN
//! `CAN_ERR_FLAG` in the id (`20000080#...`), as candump writes them.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::PathBuf;

use crate::record::{CanFrameMsg, Direction, ReadEnd, ReadError, Recording, Stamped};

/// SocketCAN's flag for an error frame, as candump prints it in the id.
const CAN_ERR_FLAG: u32 = 0x2000_0000;
const CAN_EFF_MASK: u32 = 0x1FFF_FFFF;
const CAN_SFF_MASK: u32 = 0x7FF;

/// Arguments of `rigd export`.
#[derive(Debug, Clone, clap::Args)]
pub struct ExportArgs {
    /// The recording (`.mcap`, or a `.mcap.partial` a crash left) whose raw bus to write as a
    /// candump `-L` log.
    #[arg(long, value_name = "RUN.mcap")]
    pub candump: PathBuf,
    /// Where to write the log; standard output if not given.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Interface name written on each line.
    #[arg(long, default_value = "can0")]
    pub iface: String,
    /// Append ` R` or ` T` to each line (received or sent by rigd), as newer can-utils do.
    #[arg(long)]
    pub direction: bool,
}

/// What an export wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportSummary {
    /// Frames written (one candump line each).
    pub frames: u64,
    /// `Some` when the recording was cut short (where and why): the log holds the frames up to
    /// there.
    pub truncated: Option<String>,
}

/// Why `rigd export` failed.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The recording cannot be opened or read.
    #[error(transparent)]
    Read(#[from] ReadError),
    /// The `--iface` name cannot go into a candump line.
    #[error("interface name `{0}` is not usable in a candump log (empty, or has white space)")]
    BadIface(String),
    /// A recorded frame cannot be written as a candump line.
    #[error("{path}: frame {index} cannot be written: {reason}")]
    BadFrame {
        /// The recording.
        path: PathBuf,
        /// The frame's index among the recording's `/can/frames` messages, 0-based.
        index: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// The log could not be written.
    #[error("{path}: cannot write the log: {source}")]
    Write {
        /// The output file (`<stdout>` when writing to stdout).
        path: PathBuf,
        /// The operating system's error.
        source: io::Error,
    },
    /// A write to the output failed; `run` turns it into `Write` with the output's name.
    #[error("cannot write the log: {0}")]
    Output(io::Error),
}

/// `rigd export` as a command: [`run`], what was written on stderr, the exit code.
pub fn main(args: &ExportArgs) -> std::process::ExitCode {
    match run(args) {
        Ok(summary) => {
            eprintln!("rigd export: {} frames written", summary.frames);
            if let Some(end) = &summary.truncated {
                eprintln!("rigd export: the recording is {end}; the log ends there");
            }
            std::process::ExitCode::from(crate::cli::exit::of_export(&summary))
        }
        Err(e) => {
            eprintln!("rigd export: {e}");
            std::process::ExitCode::from(crate::cli::exit::of_export_error(&e))
        }
    }
}

/// Runs `rigd export` with its arguments.
pub fn run(args: &ExportArgs) -> Result<ExportSummary, ExportError> {
    check_iface(&args.iface)?;
    let recording = Recording::open(&args.candump)?;
    let out_name = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("<stdout>"));
    let write_err = |source| ExportError::Write {
        path: out_name.clone(),
        source,
    };
    let name_output = |e| match e {
        ExportError::Output(source) => write_err(source),
        other => other,
    };
    let frames = match &args.out {
        Some(path) => {
            let file = File::create(path).map_err(write_err)?;
            let mut out = BufWriter::new(file);
            let n = write_candump(&recording, &args.iface, args.direction, &mut out)
                .map_err(name_output)?;
            let file = out.into_inner().map_err(|e| write_err(e.into_error()))?;
            // Only a regular file can be made durable: `--out /dev/stdout` or a FIFO cannot be
            // fsync'd (EINVAL), and need not be.
            if file.metadata().map_err(write_err)?.is_file() {
                file.sync_all().map_err(write_err)?;
            }
            n
        }
        None => {
            let mut out = BufWriter::new(rig_core::stdout::stdout());
            let n = write_candump(&recording, &args.iface, args.direction, &mut out)
                .map_err(name_output)?;
            out.flush().map_err(write_err)?;
            n
        }
    };
    let truncated = match &recording.end {
        ReadEnd::Complete => None,
        end @ ReadEnd::Truncated { .. } => Some(end.to_string()),
    };
    Ok(ExportSummary { frames, truncated })
}

/// Writes every `/can/frames` message of `recording` as one candump line; returns the count.
pub fn write_candump(
    recording: &Recording,
    iface: &str,
    with_direction: bool,
    out: &mut impl Write,
) -> Result<u64, ExportError> {
    check_iface(iface)?;
    let mut line = String::with_capacity(64);
    for (index, frame) in recording.frames.iter().enumerate() {
        line.clear();
        candump_line(frame, iface, with_direction, &mut line).map_err(|reason| {
            ExportError::BadFrame {
                path: recording.path.clone(),
                index,
                reason,
            }
        })?;
        out.write_all(line.as_bytes())
            .map_err(ExportError::Output)?;
    }
    Ok(recording.frames.len() as u64)
}

/// One candump `-L` line, newline included: `(seconds.microseconds) iface id#data`. The time is
/// the frame's `log_time`, truncated to microseconds as the kernel's timeval is.
pub fn candump_line(
    frame: &Stamped<CanFrameMsg>,
    iface: &str,
    with_direction: bool,
    line: &mut String,
) -> Result<(), String> {
    use std::fmt::Write as _;
    let msg = &frame.msg;
    let secs = frame.log_time_ns / 1_000_000_000;
    let micros = (frame.log_time_ns % 1_000_000_000) / 1_000;
    // Writing to a String cannot fail.
    let _ = write!(line, "({secs:010}.{micros:06}) {iface} ");
    if msg.error {
        if msg.id > CAN_EFF_MASK {
            return Err(format!("error class {:#x} is over 29 bits", msg.id));
        }
        let _ = write!(line, "{:08X}#", msg.id | CAN_ERR_FLAG);
    } else if msg.extended {
        if msg.id > CAN_EFF_MASK {
            return Err(format!("extended id {:#x} is over 29 bits", msg.id));
        }
        let _ = write!(line, "{:08X}#", msg.id);
    } else {
        if msg.id > CAN_SFF_MASK {
            return Err(format!("standard id {:#x} is over 11 bits", msg.id));
        }
        let _ = write!(line, "{:03X}#", msg.id);
    }
    for b in msg.data.as_slice() {
        let _ = write!(line, "{b:02X}");
    }
    if with_direction {
        line.push_str(match msg.direction {
            Direction::Rx => " R",
            Direction::Tx => " T",
        });
    }
    line.push('\n');
    Ok(())
}

fn check_iface(iface: &str) -> Result<(), ExportError> {
    if iface.is_empty() || iface.chars().any(char::is_whitespace) {
        return Err(ExportError::BadIface(iface.to_string()));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::CanData;

    fn stamped(
        log_time_ns: u64,
        id: u32,
        extended: bool,
        error: bool,
        data: &[u8],
    ) -> Stamped<CanFrameMsg> {
        Stamped {
            log_time_ns,
            msg: CanFrameMsg {
                t_s: 0.0,
                id,
                extended,
                error,
                dlc: data.len() as u8,
                data: CanData::from_slice(data).unwrap(),
                direction: Direction::Rx,
            },
        }
    }

    fn line(frame: &Stamped<CanFrameMsg>, dir: bool) -> String {
        let mut s = String::new();
        candump_line(frame, "can0", dir, &mut s).unwrap();
        s
    }

    #[test]
    fn lines_are_in_candump_form() {
        let f = stamped(
            1_700_000_000_123_456_789,
            0x123,
            false,
            false,
            &[0xDE, 0xAD, 0xBE, 0xEF],
        );
        assert_eq!(line(&f, false), "(1700000000.123456) can0 123#DEADBEEF\n");
        assert_eq!(line(&f, true), "(1700000000.123456) can0 123#DEADBEEF R\n");
        let f = stamped(5_000_001_000, 0x0012_3456, true, false, &[1, 2]);
        assert_eq!(line(&f, false), "(0000000005.000001) can0 00123456#0102\n");
        let f = stamped(0, 0x7, false, false, &[]);
        assert_eq!(line(&f, false), "(0000000000.000000) can0 007#\n");
        // Bus-off (CAN_ERR_BUSOFF = 0x40) with the controller-problem class (0x04).
        let f = stamped(1_700_000_000_000_000_000, 0x44, false, true, &[0; 8]);
        assert_eq!(
            line(&f, false),
            "(1700000000.000000) can0 20000044#0000000000000000\n"
        );
    }

    #[test]
    fn ids_out_of_range_are_refused() {
        let mut s = String::new();
        let err =
            candump_line(&stamped(0, 0x800, false, false, &[]), "can0", false, &mut s).unwrap_err();
        assert_eq!(err, "standard id 0x800 is over 11 bits");
        assert!(check_iface("can 0").is_err());
        assert!(check_iface("").is_err());
        assert!(check_iface("vcan0").is_ok());
    }
}
