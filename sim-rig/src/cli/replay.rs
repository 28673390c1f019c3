//! `sim-rig replay`: runs the emulated bench offline on the input trace of a live run
//! (`sim-rig run --trace`) and writes the frames it sends as a candump `-L` log, so that they can
//! be compared with what candump logged on the bus during the live run. The bench is built from the
//! trace's `start` line (noise seed, model form, fault flags) and the same rig config and
//! suspension files, which must be the ones the trace names by their sha256.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use clap::Args;
use rig_core::config::{ConfigError, Rig};

use super::run::{RunError, fault_plan_of};
use crate::bench::BenchOptions;
use crate::bench::replay::{ReplayError, replay};
use crate::bench::trace::{Trace, TraceError};
use crate::model::SuspensionParams;

/// Arguments of `sim-rig replay`.
#[derive(Debug, Clone, Args)]
pub struct ReplayArgs {
    /// The trace `sim-rig run --trace` wrote.
    #[arg(long)]
    pub trace: PathBuf,
    /// The rig config the live run loaded (checked against the trace's sha256).
    #[arg(long)]
    pub config: PathBuf,
    /// The suspension file the live run loaded (checked against the trace's sha256).
    #[arg(long)]
    pub suspension: PathBuf,
    /// The interface name written in the log's lines.
    #[arg(long, default_value = "replay")]
    pub iface: String,
}

/// Why `sim-rig replay` could not replay.
#[derive(Debug, thiserror::Error)]
pub enum ReplayCliError {
    /// The trace could not be read.
    #[error(transparent)]
    Trace(#[from] TraceError),
    /// The rig config, DBC or suspension file named in the trace could not be loaded.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The rig config or suspension file could not be read to check its sha256.
    #[error("{path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A file's sha256 differs from the one the trace recorded: not the file the live run loaded.
    #[error(
        "{path}: its sha256 is {got}, the trace was written with a {what} whose sha256 is \
         {want}: replay it with the file the live run loaded"
    )]
    NotTheFile {
        /// The file.
        path: PathBuf,
        /// Which file: the rig config or the suspension file.
        what: &'static str,
        /// Its sha256, hex.
        got: String,
        /// The sha256 the trace recorded, hex.
        want: String,
    },
    /// The trace's fault flags do not parse.
    #[error("the trace's fault flags: {0}")]
    Faults(#[from] RunError),
    /// The bench could not replay the trace.
    #[error(transparent)]
    Replay(#[from] ReplayError),
    /// `--iface` is not an interface name a candump log can carry.
    #[error("--iface {0:?}: must be 1 to 15 characters without spaces (a candump interface name)")]
    Iface(String),
    /// The log could not be written.
    #[error("cannot write the log: {0}")]
    Output(#[from] std::io::Error),
}

/// Runs `sim-rig replay`, writing the candump log to `out`.
pub fn run(args: &ReplayArgs, out: &mut impl Write) -> Result<(), ReplayCliError> {
    if args.iface.is_empty() || args.iface.len() > 15 || args.iface.contains(char::is_whitespace) {
        return Err(ReplayCliError::Iface(args.iface.clone()));
    }
    let trace = Trace::read(&args.trace)?;
    let start = &trace.start;
    // Loaded first: the loaders refuse what is not a regular file of a sensible size.
    let rig = Rig::load(&args.config)?;
    let suspension = SuspensionParams::load(&args.suspension)?;
    same_file(&args.config, "rig config", &start.rig_config_sha256)?;
    same_file(&args.suspension, "suspension", &start.suspension_sha256)?;
    let flags: Vec<(String, Vec<String>)> = start
        .faults
        .iter()
        .map(|f| {
            let text = f.strip_prefix("--").unwrap_or(f);
            let (flag, value) = text.split_once('=').unwrap_or((text, ""));
            (flag.to_string(), vec![value.to_string()])
        })
        .collect();
    let faults = fault_plan_of(flags.iter().map(|(f, v)| (f.as_str(), v.as_slice())))?;
    let options = BenchOptions {
        form: start.form,
        noise_seed: start.noise_seed,
        faults,
        ..BenchOptions::default()
    };
    let replayed = replay(
        &rig.config,
        Arc::new(rig.protocol.clone()),
        &suspension,
        options,
        &trace,
    )?;
    let mut buf = std::io::BufWriter::new(out);
    for (t_s, frame) in &replayed.frames {
        let micros = (t_s * 1e6).round() as u64;
        writeln!(
            buf,
            "({:010}.{:06}) {} {frame}",
            micros / 1_000_000,
            micros % 1_000_000,
            args.iface
        )?;
    }
    buf.flush()?;
    Ok(())
}

/// `path` must be the file whose sha256 the trace holds.
fn same_file(path: &Path, what: &'static str, want: &str) -> Result<(), ReplayCliError> {
    let max_bytes = rig_core::input_file::CONFIG_MAX_BYTES;
    let bytes =
        rig_core::input_file::read(path, max_bytes).map_err(|source| ReplayCliError::Read {
            path: path.to_path_buf(),
            source,
        })?;
    let got = rig_core::digest::sha256_hex(&bytes);
    if got != want {
        return Err(ReplayCliError::NotTheFile {
            path: path.to_path_buf(),
            what,
            got,
            want: want.to_string(),
        });
    }
    Ok(())
}
