//! `rigd monitor --bus <iface> --config <config>`: prints every frame on a bus, decoded with the
//! DBC's message and signal names (like `cantools monitor` or `candump` with a database), one
//! line per frame: receive time, the raw frame in candump form, the message and its signals
//! (value-table names where the DBC has them, units otherwise). Error frames are described.
//!
//! `--bus virtual` watches an in-process virtual bus with something on it: sim-rig's emulated
//! bench (original suspension unless `--suspension`) and, unless `--no-demo`, rigd running a demo
//! run of the built-in `step` excitation on it in real time (recorded to a scratch file that is
//! deleted at the end). A demo refused by preflight (too little disk, say) leaves the idle
//! bench's traffic to watch; the refusal is printed.
//!
//! `--file <log>` replays a bus log (candump `-L` or Vector ASC, read by `rig_core::can::log`)
//! through the same decoder and prints the same lines, timed from the log's first frame; remote
//! and CAN FD frames are skipped and counted on stderr; `--count` and `--duration-s` (of log
//! time) apply.
//! Exit codes: 0 ok (Ctrl-C, `--count` or `--duration-s` reached, the log's end), 2 bad input
//! (a log that does not parse), 1 bus failure.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Duration;

use rig_core::can::{
    Bus, BusEvent, CanFrame, Received, SocketCanOptions, VIRTUAL_BUS_NAME, VirtualBus,
    VirtualBusConfig,
};
use rig_core::config::Rig;
use rig_core::protocol::{DecodeError, Protocol};

use super::exit::{EXIT_BAD_INPUT, EXIT_RUNTIME};
use crate::run::{RunCancel, RunRequest};

/// Arguments of `rigd monitor`.
#[derive(Debug, Clone, clap::Args)]
pub struct MonitorArgs {
    /// SocketCAN interface to watch (`virtual`: the in-process bus with the emulated bench).
    #[arg(long, required_unless_present = "file", conflicts_with = "file")]
    pub bus: Option<String>,
    /// A bus log to replay instead of a bus: candump `-L` or Vector ASC (`rigd import`'s formats).
    #[arg(long, value_name = "LOG")]
    pub file: Option<PathBuf>,
    /// With `--file`: the log's format; by default found from its first line.
    #[arg(long, value_enum, requires = "file")]
    pub format: Option<crate::cli::import::FormatArg>,
    /// The rig config; its DBC decodes the frames.
    #[arg(long)]
    pub config: PathBuf,
    /// Stop after this many frames.
    #[arg(long)]
    pub count: Option<u64>,
    /// Stop after this many seconds.
    #[arg(long)]
    pub duration_s: Option<f64>,
    /// With `--bus virtual`: the emulated bench's suspension file.
    #[arg(long, default_value = "rig-configs/suspensions/original.toml")]
    pub suspension: PathBuf,
    /// With `--bus virtual`: only the idle bench, no demo run.
    #[arg(long)]
    pub no_demo: bool,
}

/// One line for a received frame or error frame; `t_s` is its time since the monitor started.
pub fn describe(protocol: &Protocol, t_s: f64, r: &Received) -> String {
    describe_event(protocol, t_s, &r.event)
}

/// One line for a frame or error frame at `t_s`.
pub fn describe_event(protocol: &Protocol, t_s: f64, event: &BusEvent) -> String {
    match event {
        BusEvent::Frame(f) => format!(
            "{t_s:>12.6}  {:<22} {}",
            f.to_string(),
            decode_line(protocol, f)
        ),
        BusEvent::Error(e) => format!("{t_s:>12.6}  {:<22} {e}", "ERROR"),
    }
}

/// `Message Signal=value unit ...` for a frame, or why it does not decode.
pub fn decode_line(protocol: &Protocol, frame: &CanFrame) -> String {
    let decoded = match protocol.decode_signals(frame) {
        Ok(d) => d,
        Err(DecodeError::UnknownId { .. }) => return "(not in the DBC)".to_string(),
        Err(e) => return format!("({e})"),
    };
    let mut line = decoded.message.name.clone();
    for (s, v) in decoded.iter() {
        let raw = ((v - s.offset) / s.factor).round() as i64;
        // As many decimals as the signal's resolution has: 0.001 prints 3.
        let decimals = (-s.factor.abs().log10().floor()).clamp(0.0, 9.0) as usize;
        let _ = match s.value_name(raw) {
            Some(name) => write!(line, " {}={name}", s.name),
            None if s.unit.is_empty() => write!(line, " {}={v:.decimals$}", s.name),
            None => write!(line, " {}={v:.decimals$} {}", s.name, s.unit),
        };
    }
    // A typed message that fails its own checks (checksum, value table) says so.
    if let Err(e) = protocol.decode(frame)
        && !matches!(e, DecodeError::Untyped { .. })
    {
        let _ = write!(line, "  !! {e}");
    }
    line
}

/// Runs `rigd monitor`: prints the frames on the bus, decoded, until Ctrl-C, `--count` frames
/// or `--duration-s`; exit code 2 for a bad rig config, 1 when the bus cannot be opened.
pub fn run(args: &MonitorArgs) -> ExitCode {
    let bound = rig_core::limits::OPEN_ENDED_S;
    if let Some(s) = args.duration_s.filter(|&s| !bound.contains(s)) {
        eprintln!("rigd monitor: --duration-s {}", bound.refusal(s));
        return ExitCode::from(EXIT_BAD_INPUT);
    }
    let rig = match Rig::load(&args.config) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("rigd monitor: {e}");
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    };
    let Some(bus_name) = args.bus.as_deref() else {
        return match &args.file {
            Some(file) => replay_file(file, args, &rig.protocol),
            None => ExitCode::from(EXIT_BAD_INPUT),
        };
    };
    if std::path::Path::new(bus_name).is_file() {
        eprintln!(
            "rigd monitor: --bus {bus_name}: that is a file, not a CAN interface; replay a log \
             with --file {bus_name}"
        );
        return ExitCode::from(EXIT_BAD_INPUT);
    }
    let runtime = match tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
    {
        Ok(r) => r,
        Err(e) => {
            eprintln!("rigd monitor: cannot start the async runtime: {e}");
            return ExitCode::from(EXIT_RUNTIME);
        }
    };
    runtime.block_on(async {
        if bus_name == VIRTUAL_BUS_NAME {
            return watch_virtual(args, &rig).await;
        }
        match Bus::open(bus_name, &SocketCanOptions::default()) {
            Ok(bus) => watch(bus, &rig.protocol, args).await,
            Err(e) => {
                eprintln!("rigd monitor: {e}");
                ExitCode::from(EXIT_RUNTIME)
            }
        }
    })
}

/// Prints what `bus` receives until Ctrl-C, `--count` or `--duration-s`.
async fn watch(mut bus: Bus, protocol: &Protocol, args: &MonitorArgs) -> ExitCode {
    let start = tokio::time::Instant::now();
    let deadline = args
        .duration_s
        .map(|s| start + Duration::from_secs_f64(s.max(0.0)));
    let mut seen = 0u64;
    loop {
        if args.count.is_some_and(|n| seen >= n) {
            return ExitCode::SUCCESS;
        }
        let until = async {
            match deadline {
                Some(d) => tokio::time::sleep_until(d).await,
                None => std::future::pending().await,
            }
        };
        tokio::select! {
            _ = tokio::signal::ctrl_c() => return ExitCode::SUCCESS,
            _ = until => return ExitCode::SUCCESS,
            r = bus.recv() => match r {
                Ok(r) => {
                    seen += 1;
                    let t = r.rx.saturating_duration_since(start).as_secs_f64();
                    let line = describe(protocol, t, &r);
                    let _ = writeln!(rig_core::stdout::stdout(), "{line}");
                    // `rigd monitor | head`: the reader has seen enough.
                    if rig_core::stdout::closed() {
                        return ExitCode::SUCCESS;
                    }
                }
                Err(e) => {
                    eprintln!("rigd monitor: {e}");
                    return ExitCode::from(EXIT_RUNTIME);
                }
            },
        }
    }
}

/// The lines `rigd monitor --file` prints for a log, at most `count` and up to `duration_s` of
/// log time after its first frame.
pub fn replay_lines(
    protocol: &Protocol,
    log: &rig_core::can::log::Log,
    count: Option<u64>,
    duration_s: Option<f64>,
) -> impl Iterator<Item = String> {
    let first_ns = log.records.first().map_or(0, |r| r.time_ns);
    log.records
        .iter()
        .map(move |r| {
            let t = Duration::from_nanos(r.time_ns.saturating_sub(first_ns)).as_secs_f64();
            (t, r)
        })
        .take_while(move |(t, _)| duration_s.is_none_or(|d| *t <= d))
        .take(count.map_or(usize::MAX, |n| usize::try_from(n).unwrap_or(usize::MAX)))
        .map(move |(t, r)| describe_event(protocol, t, &r.event))
}

/// `--file`: the log's frames, decoded, on stdout.
fn replay_file(path: &std::path::Path, args: &MonitorArgs, protocol: &Protocol) -> ExitCode {
    let text = match rig_core::input_file::read_to_string(path, rig_core::input_file::LOG_MAX_BYTES)
    {
        Ok(t) => t,
        Err(e) => {
            eprintln!("rigd monitor: {}: {e}", path.display());
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    };
    let format = args.format.map(rig_core::can::log::LogFormat::from);
    let log = match rig_core::can::log::read_log(&text, format) {
        Ok((_, log)) => log,
        Err(e) => {
            eprintln!("rigd monitor: {}: {e}", path.display());
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    };
    if log.skipped_remote + log.skipped_fd + log.skipped_other > 0 {
        eprintln!(
            "rigd monitor: {}: skipped {} remote frames, {} CAN FD frames, {} other events",
            path.display(),
            log.skipped_remote,
            log.skipped_fd,
            log.skipped_other
        );
    }
    let mut out = std::io::BufWriter::new(rig_core::stdout::stdout());
    for line in replay_lines(protocol, &log, args.count, args.duration_s) {
        let _ = writeln!(out, "{line}");
        if rig_core::stdout::closed() {
            break;
        }
    }
    let _ = out.flush();
    ExitCode::SUCCESS
}

/// The virtual bus with the emulated bench and a demo run on it.
async fn watch_virtual(args: &MonitorArgs, rig: &Rig) -> ExitCode {
    let suspension = match rig_core::config::SuspensionParams::load(&args.suspension) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("rigd monitor: {e}");
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    };
    let vbus = VirtualBus::new(VirtualBusConfig {
        bitrate_bps: rig.config.can.bitrate_bps,
        ..VirtualBusConfig::default()
    });
    let ports = (|| {
        Ok::<_, rig_core::can::VirtualBusError>((
            vbus.connect("monitor")?,
            vbus.connect("bench")?,
            vbus.connect("rigd")?,
        ))
    })();
    let (monitor, bench_port, rigd_port) = match ports {
        Ok(p) => p,
        Err(e) => {
            eprintln!("rigd monitor: virtual bus: {e}");
            return ExitCode::from(EXIT_RUNTIME);
        }
    };
    let protocol = Arc::new(rig.protocol.clone());
    let bench = match sim_rig::bench::spawn(
        bench_port,
        &rig.config,
        protocol,
        suspension,
        sim_rig::bench::BenchOptions::default(),
    ) {
        Ok(b) => b,
        Err(e) => {
            eprintln!("rigd monitor: the emulated bench did not start: {e}");
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    };
    let scratch =
        std::env::temp_dir().join(format!("rigd-monitor-demo-{}.mcap", std::process::id()));
    let demo = (!args.no_demo).then(|| {
        let spec = crate::cli::run::builtin_excitation("step");
        let request =
            spec.map(|spec| RunRequest::new(rig, &args.suspension, "demo", "step", spec, &scratch));
        tokio::spawn(async move {
            let Some(request) = request else { return };
            match crate::run::execute(request, rigd_port, RunCancel::never()).await {
                Ok(_) => eprintln!("rigd monitor: the demo run completed"),
                Err(e) => eprintln!("rigd monitor: the demo run ended: {}", e.reason),
            }
        })
    });
    let code = watch(monitor, &rig.protocol, args).await;
    if let Some(d) = demo {
        d.abort();
    }
    let _ = bench.shutdown().await;
    for p in [scratch.clone(), crate::record::partial_path(&scratch)] {
        let _ = std::fs::remove_file(p);
    }
    code
}

#[cfg(test)]
mod tests {
    use super::*;
    use rig_core::protocol::{ActuatorCmd, ActuatorMode};

    #[test]
    fn frames_decode_with_signal_and_value_names() {
        let rig = Rig::load(std::path::Path::new("rig-configs/3wpg-3000.toml")).unwrap();
        let p = &rig.protocol;
        let cmd = ActuatorCmd {
            position_setpoint_mm: 12.5,
            enable: true,
            fault_reset: false,
            mode: ActuatorMode::Hold,
            alive_counter: 3,
        }
        .encode(p)
        .unwrap();
        let line = decode_line(p, &cmd);
        assert!(line.starts_with("ActuatorCmd "), "{line}");
        assert!(line.contains("PositionSetpoint=12.500 mm"), "{line}");
        assert!(line.contains("Mode=Hold"), "{line}");
        assert!(!line.contains("!!"), "{line}");
        let mut bad = cmd.data().to_vec();
        bad[4] ^= 0xFF;
        let bad = CanFrame::new_standard(cmd.id(), &bad).unwrap();
        assert!(decode_line(p, &bad).contains("!! message ActuatorCmd: checksum"));
        let unknown = CanFrame::new_standard(0x7FF, &[]).unwrap();
        assert_eq!(decode_line(p, &unknown), "(not in the DBC)");
    }
}
