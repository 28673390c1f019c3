//! `rigd import LOG --config RIG --suspension S --excitation E --out RUN.mcap`: a bus log of one
//! run (candump `-L`, or Vector ASC as can-utils' `log2asc`, python-can and CANoe write it) to a
//! recording in the format `rigd run` writes, so that `rigd report` reads it as any run's.
//!
//! The run's parameters are what `rigd run` takes (the rig config, the suspension file, the
//! excitation, and the variant, seed, repeat and campaign names): the same `RunRequest` is
//! prepared the same way (`run::prepare`), so the metadata (window, pre-roll, step time, k_t,
//! static tire load), the attachments and the channel map are a run's. The run's time base is
//! found from the actuator commands in the log (`rigd::import`). The recording carries an
//! `import` metadata record: the log's path, sha256 and format, and how the time base was found.
//! This file is the I/O shell: it reads the log (a regular file within
//! `rig_core::input_file::LOG_MAX_BYTES`), calls the pure parts and writes the recording.
//! Exit codes: 0 ok, 2 bad input (arguments, configs, a log that does not parse or holds no run),
//! 1 the recording could not be written.

use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use rig_core::can::log::{self, LogFormat};
use rig_core::digest::sha256_hex;

use super::exit::{EXIT_BAD_INPUT, EXIT_OK, EXIT_RUNTIME};
use crate::import::{self, ImportCounts};
use crate::record::{ImportInfo, RecorderOptions, RunRecorder, metadata};

/// A log's format on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FormatArg {
    /// can-utils' candump `-L` log: `(1700000000.123456) can0 123#DEADBEEF`.
    Candump,
    /// Vector ASC (`log2asc`, python-can's `ASCWriter`, CANoe).
    Asc,
}

impl From<FormatArg> for LogFormat {
    fn from(f: FormatArg) -> Self {
        match f {
            FormatArg::Candump => LogFormat::Candump,
            FormatArg::Asc => LogFormat::Asc,
        }
    }
}

/// Arguments of `rigd import`.
#[derive(Debug, Clone, clap::Args)]
pub struct ImportArgs {
    /// The bus log of one run: candump `-L` or Vector ASC.
    #[arg(value_name = "LOG")]
    pub log: PathBuf,
    /// The log's format; by default found from its first line (`(` starts a candump line).
    #[arg(long, value_enum)]
    pub format: Option<FormatArg>,
    /// The interface (candump) or channel number (ASC) whose frames to import; needed only when
    /// the log has several.
    #[arg(long)]
    pub channel: Option<String>,
    /// The rig config the run used (TOML); its DBC decodes the log.
    #[arg(long)]
    pub config: PathBuf,
    /// The run's excitation: a built-in (`step`, `road`) or a TOML file with one excitation spec,
    /// as given to `rigd run`.
    #[arg(long)]
    pub excitation: String,
    /// The suspension variant's file the run used (rig-configs/suspensions/*.toml).
    #[arg(long)]
    pub suspension: PathBuf,
    /// The recording to write (refused if it exists).
    #[arg(long)]
    pub out: PathBuf,
    /// Seed of a random excitation (road) whose spec fixes none, as given to `rigd run`.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Repeat index recorded in the metadata.
    #[arg(long, default_value_t = 1)]
    pub repeat: u32,
    /// Campaign name recorded in the metadata.
    #[arg(long, default_value = "")]
    pub campaign: String,
    /// Variant name (default: the suspension file's).
    #[arg(long)]
    pub variant: Option<String>,
    /// Print the import's summary as one JSON object on stdout (schema: docs/cli-json.md,
    /// `ImportSummary`) instead of the text.
    #[arg(long)]
    pub json: bool,
}

/// What `rigd import` did; `--json` prints it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ImportSummary {
    /// The recording written.
    pub out_path: PathBuf,
    /// The log read.
    pub log: PathBuf,
    /// Its format.
    pub format: LogFormat,
    /// Its sha256, lowercase hex (also in the recording's `import` record).
    pub log_sha256: String,
    /// The interface or channel imported.
    pub channel: String,
    /// The run time base's origin found, ns since the Unix epoch (ASC: the `date` line's time,
    /// or the epoch when it does not parse, plus the offset).
    pub t0_unix_ns: u64,
    /// What the import counted.
    pub counts: ImportCounts,
    /// Samples missing from the DAQ's counter sequence.
    pub sample_gaps: u64,
    /// Remote frames in the log, skipped.
    pub skipped_remote: u64,
    /// CAN FD frames in the log, skipped (the bench's bus is classic CAN).
    pub skipped_fd: u64,
    /// ASC events that are not frames, skipped.
    pub skipped_other: u64,
}

/// Why `rigd import` failed, and its exit code.
#[derive(Debug)]
pub struct ImportFailure {
    /// One line for the operator.
    pub reason: String,
    /// 2 bad input, 1 runtime.
    pub code: u8,
}

fn bad(reason: impl Into<String>) -> ImportFailure {
    ImportFailure {
        reason: reason.into(),
        code: EXIT_BAD_INPUT,
    }
}

/// `rigd import` as a command: [`run`], the summary on stdout, the exit code.
pub fn main(args: &ImportArgs) -> ExitCode {
    match run(args) {
        Ok(summary) => {
            let text = if args.json {
                crate::cli::json::document(&summary)
            } else {
                describe(&summary)
            };
            let _ = rig_core::stdout::stdout().write_all(text.as_bytes());
            ExitCode::from(EXIT_OK)
        }
        Err(f) => {
            eprintln!("rigd import: {}", f.reason);
            ExitCode::from(f.code)
        }
    }
}

/// The text `rigd import` prints.
pub fn describe(s: &ImportSummary) -> String {
    let c = &s.counts;
    let mut out = format!(
        "imported {} ({}, sha256 {}) to {}\n",
        s.log.display(),
        s.format.name(),
        s.log_sha256,
        s.out_path.display()
    );
    out.push_str(&format!(
        "channel {}: {} frames ({} error frames), {} samples, {} commands, {} statuses, {} oil \
         temperatures\n",
        s.channel, c.frames, c.error_frames, c.samples, c.commands, c.statuses, c.oil_temperatures
    ));
    out.push_str(&format!(
        "not recorded: {} frames before the run's start, {} of other channels, {} stale \
         statuses; skipped: {} remote, {} CAN FD, {} other events; {} unknown ids, {} frames \
         that do not decode, {} sample gaps\n",
        c.before_t0,
        c.other_channels,
        c.stale_statuses,
        s.skipped_remote,
        s.skipped_fd,
        s.skipped_other,
        c.unknown_ids,
        c.decode_errors,
        s.sample_gaps
    ));
    out
}

/// Runs `rigd import`.
pub fn run(args: &ImportArgs) -> Result<ImportSummary, ImportFailure> {
    let run_args = crate::cli::run::RunArgs {
        config: args.config.clone(),
        excitation: args.excitation.clone(),
        suspension: args.suspension.clone(),
        out: args.out.clone(),
        bus: None,
        sim: false,
        realtime: false,
        seed: args.seed,
        repeat: args.repeat,
        campaign: args.campaign.clone(),
        variant: args.variant.clone(),
        json: false,
    };
    let request = crate::cli::run::request(&run_args).map_err(|e| bad(e.to_string()))?;
    let mut prepared = crate::run::prepare::prepare(&request).map_err(|f| ImportFailure {
        code: if f.kind == crate::run::FailureKind::PreflightRefused {
            EXIT_RUNTIME
        } else {
            EXIT_BAD_INPUT
        },
        reason: f.reason,
    })?;

    let path = &args.log;
    let bytes = rig_core::input_file::read(path, rig_core::input_file::LOG_MAX_BYTES)
        .map_err(|e| bad(format!("{}: {e}", path.display())))?;
    let log_sha256 = sha256_hex(&bytes);
    let text = String::from_utf8(bytes).map_err(|e| {
        bad(format!(
            "{}: not text (byte {} is not UTF-8)",
            path.display(),
            e.utf8_error().valid_up_to()
        ))
    })?;
    let (format, log) = log::read_log(&text, args.format.map(LogFormat::from))
        .map_err(|e| bad(format!("{}: {e}", path.display())))?;
    drop(text);
    let in_log = |e: import::ImportError| bad(format!("{}: {e}", path.display()));
    let channel = import::choose_channel(&log.records, args.channel.as_deref()).map_err(in_log)?;
    let enable_s = prepared.plan.times().enable_s;
    let rate_hz = request.rig.timing.control_rate_hz;
    let t0 = import::time_base(&log.records, &channel, &request.protocol, enable_s, rate_hz)
        .map_err(in_log)?;
    prepared.metadata.run.t0_unix_ns = t0;
    let info = ImportInfo {
        source: path.display().to_string(),
        source_sha256: log_sha256.clone(),
        source_format: format.name().to_string(),
        time_base: format!(
            "the ActuatorCmd frames: the least of each one's time less its index times the control \
             period (1/{rate_hz} Hz), and of the first with Enable set less the plan's enable time \
             ({enable_s} s)"
        ),
    };
    let note = format!(
        "imported from the {} log {} (sha256 {log_sha256}), channel {channel}; the run time \
         base is {}",
        format.name(),
        path.display(),
        info.time_base
    );
    let imported = import::replay(
        &log.records,
        &channel,
        &request.protocol,
        &request.rig,
        prepared.map.clone(),
        t0,
        note,
    );

    let write_err = |e: crate::record::WriteError| ImportFailure {
        reason: e.to_string(),
        code: EXIT_RUNTIME,
    };
    let options = RecorderOptions {
        // Nothing is lost if the import is killed: it can be run again.
        fsync_chunks: false,
        ..RecorderOptions::default()
    };
    let mut recorder =
        RunRecorder::create_with(&args.out, &prepared.metadata, &options).map_err(|e| match e {
            crate::record::WriteError::FinalExists { .. } => bad(e.to_string()),
            other => write_err(other),
        })?;
    let written = (|| {
        recorder.write_metadata(metadata::IMPORT, info.to_record())?;
        for a in &prepared.attachments {
            recorder.attach(a)?;
        }
        for item in &imported.items {
            item.write_to(&mut recorder)?;
        }
        Ok(())
    })();
    if let Err(e) = written {
        let partial = recorder.partial_path().to_path_buf();
        drop(recorder);
        let _ = std::fs::remove_file(partial);
        return Err(write_err(e));
    }
    let out_path = recorder.finish().map_err(write_err)?;
    Ok(ImportSummary {
        out_path,
        log: path.clone(),
        format,
        log_sha256,
        channel,
        t0_unix_ns: t0,
        counts: imported.counts,
        sample_gaps: imported.acquisition.gap_samples,
        skipped_remote: log.skipped_remote,
        skipped_fd: log.skipped_fd,
        skipped_other: log.skipped_other,
    })
}
