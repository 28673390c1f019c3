//! `sim-rig run`: the emulated bench on a SocketCAN interface (`vcan0`, `can0`), in real time,
//! until Ctrl-C, SIGTERM or `--duration-s`, with faults injected from the command line; prints
//! what the bench did at the end.
//!
//! Fault flags take a time window `@START` (s since the bench started, to the end) or
//! `@START..END`:
//!
//! ```text
//! --frame-loss daq=0.05@2..8      --silent actuator@5          --watchdog-trip @3
//! --freeze body-acceleration@4    --nan tire-deflection@4..6   --out-of-range sprung-displacement=325@4
//! --actuator-fault HydraulicPressure@6
//! ```
//!
//! `--bus virtual` is a self-test: the virtual bus lives inside this process, so nothing else can
//! talk to the bench there; a passive observer node ([`observer`]) decodes what the bench sends
//! and its summary is printed with the bench's (the faults show in it). Still real time. To run
//! rigd against the emulated bench on a virtual bus, use `rigd run --sim`.

pub mod observer;

use std::path::PathBuf;
use std::sync::Arc;

use clap::Args;
use rig_core::can::{Bus, BusError, SocketCanOptions, VIRTUAL_BUS_NAME, VirtualBus};
use rig_core::config::{ConfigError, Rig, SensorRole};
use rig_core::protocol::{DbcEnum, FaultCode};
use tokio::sync::oneshot;

use super::simulate::FormArg;
use crate::bench::trace::{TRACE_FORMAT, TraceStart, TraceWriter};
use crate::bench::{
    self, BenchError, BenchOptions, BenchReport, Fault, FaultKind, FaultPlan, Node,
};
use crate::model::SuspensionParams;

/// Arguments of `sim-rig run`.
#[derive(Debug, Clone, Args)]
pub struct RunArgs {
    /// SocketCAN interface (vcan0, can0), or `virtual` for a self-test with an in-process
    /// observer; default: the rig config's can.interface.
    #[arg(long)]
    pub bus: Option<String>,
    /// Rig config, e.g. rig-configs/3wpg-3000.toml (its DBC is loaded with it).
    #[arg(long)]
    pub config: PathBuf,
    /// Suspension file, e.g. rig-configs/suspensions/original.toml.
    #[arg(long)]
    pub suspension: PathBuf,
    /// Model form.
    #[arg(long, value_enum, default_value = "physical")]
    pub form: FormArg,
    /// Seed of the sensor noise and of the frame-loss draws.
    #[arg(long, default_value_t = 0)]
    pub noise_seed: u64,
    /// Stop after this long of bench time, s: the bench runs every tick up to it, however
    /// loaded the machine (default: run until Ctrl-C or SIGTERM).
    #[arg(long, allow_negative_numbers = true)]
    pub duration_s: Option<f64>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write every frame the bench receives, with the tick that handled it, to this new file
    /// (JSON Lines), so that `sim-rig replay` can run the same bench on it offline.
    #[arg(long, value_name = "FILE")]
    pub trace: Option<PathBuf>,

    /// Lose a node's frames at random: NODE=PROBABILITY@START[..END] (node: actuator, daq).
    #[arg(long, value_name = "NODE=P@T", help_heading = "Faults")]
    pub frame_loss: Vec<String>,
    /// A sensor's reading stops changing: SENSOR@START[..END] (sensor: its role, e.g.
    /// body-acceleration).
    #[arg(long, value_name = "SENSOR@T", help_heading = "Faults")]
    pub freeze: Vec<String>,
    /// A sensor reads NaN (flagged invalid): SENSOR@START[..END].
    #[arg(long, value_name = "SENSOR@T", help_heading = "Faults")]
    pub nan: Vec<String>,
    /// A sensor reads a fixed value in its DBC unit: SENSOR=VALUE@START[..END].
    #[arg(long, value_name = "SENSOR=V@T", help_heading = "Faults")]
    pub out_of_range: Vec<String>,
    /// The drive faults with a DBC fault code: CODE@START[..END] (e.g. HydraulicPressure).
    #[arg(long, value_name = "CODE@T", help_heading = "Faults")]
    pub actuator_fault: Vec<String>,
    /// A node sends nothing: NODE@START[..END].
    #[arg(long, value_name = "NODE@T", help_heading = "Faults")]
    pub silent: Vec<String>,
    /// The actuator hears no command, so its watchdog trips: @START[..END].
    #[arg(long, value_name = "@T", help_heading = "Faults")]
    pub watchdog_trip: Vec<String>,
}

/// Why `sim-rig run` could not run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The rig config, DBC or suspension file could not be loaded.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A fault flag (`--freeze`, `--actuator-fault`, ...) does not parse, or the plan it makes is
    /// invalid.
    #[error("--{flag} {value:?}: {reason}")]
    FaultFlag {
        /// The flag, without `--`.
        flag: String,
        /// Its value, as given.
        value: String,
        /// Why it is refused.
        reason: String,
    },
    /// `--duration-s` is outside [`rig_core::limits::OPEN_ENDED_S`].
    #[error("--duration-s {}", rig_core::limits::OPEN_ENDED_S.refusal(*.0))]
    Duration(f64),
    /// The SocketCAN interface could not be opened.
    #[error(transparent)]
    Bus(#[from] BusError),
    /// The bench could not start.
    #[error(transparent)]
    Bench(#[from] BenchError),
    /// The self-test virtual bus refused a connection (the bench's or the observer's).
    #[error(transparent)]
    VirtualBus(#[from] rig_core::can::VirtualBusError),
    /// The self-test observer's task failed (panicked or was cancelled).
    #[error("the self-test observer failed: {0}")]
    Observer(String),
    /// The tokio runtime could not be built.
    #[error("cannot start the async runtime: {0}")]
    Runtime(std::io::Error),
    /// The `--trace` file could not be started: the rig config or suspension file could not be
    /// read for its sha256, or the trace file could not be created.
    #[error("--trace {path}: {source}")]
    Trace {
        /// The path given.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The summary could not be written.
    #[error("cannot write the summary: {0}")]
    Output(#[from] std::io::Error),
}

/// Runs `sim-rig run`, printing the summary to `out` at the end.
pub fn run(args: &RunArgs, out: &mut impl std::io::Write) -> Result<(), RunError> {
    let rig = Rig::load(&args.config)?;
    let suspension = SuspensionParams::load(&args.suspension)?;
    let faults = fault_plan(args)?;
    let bus_name = args
        .bus
        .clone()
        .unwrap_or_else(|| rig.config.can.interface.clone());
    if let Some(d) = args.duration_s
        && !rig_core::limits::OPEN_ENDED_S.contains(d)
    {
        return Err(RunError::Duration(d));
    }
    let options = BenchOptions {
        form: args.form.into(),
        noise_seed: args.noise_seed,
        faults,
        ..BenchOptions::default()
    };
    let trace = match &args.trace {
        Some(path) => {
            let start = trace_start(args, rig.config.timing.sample_rate_hz, &options)
                .and_then(|start| TraceWriter::create(path, start));
            Some(start.map_err(|source| RunError::Trace {
                path: path.clone(),
                source,
            })?)
        }
        None => None,
    };
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .map_err(RunError::Runtime)?;
    let protocol = Arc::new(rig.protocol.clone());
    let (report, observed) = runtime.block_on(async {
        let (bus, observer) = if bus_name == VIRTUAL_BUS_NAME {
            let vbus = VirtualBus::new(Default::default());
            let (_, rx) = vbus.connect("observer")?.split();
            let (stop, stopped) = oneshot::channel();
            let p = protocol.clone();
            let task = tokio::spawn(async move { observer::observe(rx, &p, stopped).await });
            (vbus.connect("bench")?, Some((stop, task)))
        } else {
            let socket = SocketCanOptions {
                bitrate_bps: rig.config.can.bitrate_bps,
                ..SocketCanOptions::default()
            };
            (Bus::open(&bus_name, &socket)?, None)
        };
        let session = bench::Session {
            trace,
            stop_after_s: args.duration_s,
        };
        let mut handle = bench::spawn_session(
            bus,
            &rig.config,
            protocol.clone(),
            suspension,
            options,
            session,
        )?;
        tracing::info!(bus = %bus_name, "emulated bench running");
        wait_for_stop(handle.ended()).await;
        let report = handle.shutdown().await;
        let observed = match observer {
            Some((stop, task)) => {
                let _ = stop.send(());
                Some(task.await.map_err(|e| RunError::Observer(e.to_string()))?)
            }
            None => None,
        };
        Ok::<_, RunError>((report, observed))
    })?;
    if args.json {
        let summary = Summary {
            bus: &bus_name,
            bench: &report,
            observed: observed.as_ref(),
        };
        serde_json::to_writer_pretty(&mut *out, &summary).map_err(std::io::Error::other)?;
        writeln!(out)?;
    } else {
        write_summary(out, &bus_name, &report)?;
        if let Some(o) = &observed {
            observer::write_observed(out, o)?;
        }
    }
    Ok(())
}

/// What `--json` prints.
#[derive(Debug, serde::Serialize)]
pub struct Summary<'a> {
    /// The bus the bench ran on: an interface name, or `virtual`.
    pub bus: &'a str,
    /// What the bench did.
    pub bench: &'a BenchReport,
    /// The self-test observer's account (`--bus virtual` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub observed: Option<&'a observer::Observed>,
}

/// Returns on Ctrl-C, SIGTERM or when the bench has ended by itself (`--duration-s`).
async fn wait_for_stop(ended: impl std::future::Future<Output = ()>) {
    #[cfg(unix)]
    let terminate = async {
        use tokio::signal::unix::{SignalKind, signal};
        match signal(SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending().await,
        }
    };
    #[cfg(not(unix))]
    let terminate = std::future::pending::<()>();
    tokio::select! {
        _ = ended => {}
        _ = tokio::signal::ctrl_c() => tracing::info!("Ctrl-C: stopping"),
        _ = terminate => tracing::info!("SIGTERM: stopping"),
    }
}

fn write_summary(out: &mut impl std::io::Write, bus: &str, r: &BenchReport) -> std::io::Result<()> {
    let c = &r.commands;
    let f = &r.frames;
    writeln!(
        out,
        "emulated bench on {bus}: {:.3} s, {} samples",
        r.elapsed_s, r.samples
    )?;
    writeln!(
        out,
        "commands: {} accepted, refused {} (checksum) {} (malformed) {} (stale alive counter), \
         {} unheard; {} EStop, {} resets ({} refused)",
        c.accepted,
        c.refused_checksum,
        c.refused_malformed,
        c.refused_stale_alive,
        c.unheard,
        c.estops,
        c.resets,
        c.resets_refused
    )?;
    writeln!(
        out,
        "frames sent: {} ({} samples, {} status, {} DAQ status, {} heartbeats); withheld: {} \
         lost, {} silenced; {} send errors; {} received and ignored",
        f.sent,
        f.daq_samples,
        f.actuator_status,
        f.daq_status,
        f.heartbeats,
        f.lost_by_fault,
        f.silenced,
        f.send_errors,
        f.ignored_rx
    )?;
    if r.faults.is_empty() {
        writeln!(out, "actuator faults: none")?;
    }
    for fault in &r.faults {
        writeln!(
            out,
            "actuator fault at {:.3} s: {}: {}",
            fault.t_s, fault.code, fault.detail
        )?;
    }
    if let Some(e) = &r.model_error {
        writeln!(out, "model failed: {e}")?;
    }
    if let Some(e) = &r.bus_error {
        writeln!(out, "bus failed: {e}")?;
    }
    Ok(())
}

/// The trace's `start` line for this run: what a replay needs to build the same bench.
fn trace_start(
    args: &RunArgs,
    sample_rate_hz: f64,
    options: &BenchOptions,
) -> std::io::Result<TraceStart> {
    let digest = |path: &PathBuf| {
        rig_core::input_file::read(path, rig_core::input_file::CONFIG_MAX_BYTES)
            .map(|bytes| rig_core::digest::sha256_hex(&bytes))
            .map_err(|e| std::io::Error::new(e.kind(), format!("{}: {e}", path.display())))
    };
    Ok(TraceStart {
        format: TRACE_FORMAT,
        sim_rig_version: env!("CARGO_PKG_VERSION").to_string(),
        rig_config: args.config.clone(),
        suspension: args.suspension.clone(),
        rig_config_sha256: digest(&args.config)?,
        suspension_sha256: digest(&args.suspension)?,
        sample_rate_hz,
        form: options.form,
        noise_seed: options.noise_seed,
        faults: fault_flags(args)
            .flat_map(|(flag, values)| values.iter().map(move |v| format!("--{flag}={v}")))
            .collect(),
    })
}

/// The fault flags and their values, in one fixed order.
fn fault_flags(args: &RunArgs) -> impl Iterator<Item = (&'static str, &[String])> {
    [
        ("frame-loss", args.frame_loss.as_slice()),
        ("freeze", &args.freeze),
        ("nan", &args.nan),
        ("out-of-range", &args.out_of_range),
        ("actuator-fault", &args.actuator_fault),
        ("silent", &args.silent),
        ("watchdog-trip", &args.watchdog_trip),
    ]
    .into_iter()
}

/// Every fault flag, as one plan.
pub fn fault_plan(args: &RunArgs) -> Result<FaultPlan, RunError> {
    fault_plan_of(fault_flags(args))
}

/// The plan of fault flags given as (flag without `--`, values).
pub fn fault_plan_of<'a, 'b>(
    flags: impl Iterator<Item = (&'a str, &'b [String])>,
) -> Result<FaultPlan, RunError> {
    let mut plan = FaultPlan::none();
    for (flag, values) in flags {
        for value in values {
            let fault = parse_fault(flag, value).map_err(|reason| RunError::FaultFlag {
                flag: flag.to_string(),
                value: value.clone(),
                reason,
            })?;
            plan = plan.with(fault);
        }
    }
    plan.validate().map_err(|e| RunError::FaultFlag {
        flag: "fault".to_string(),
        value: e.what.clone(),
        reason: e.reason,
    })?;
    Ok(plan)
}

/// One fault flag's value: `TARGET[=VALUE]@START[..END]`.
pub fn parse_fault(flag: &str, value: &str) -> Result<Fault, String> {
    let (target, window) = value
        .rsplit_once('@')
        .ok_or("needs a time: @START or @START..END (s since the bench started)")?;
    let (at_s, until_s) = parse_window(window)?;
    let (name, arg) = match target.split_once('=') {
        Some((n, a)) => (n, Some(a)),
        None => (target, None),
    };
    let number = |what: &str| -> Result<f64, String> {
        let a = arg.ok_or(format!("needs ={what}"))?;
        a.parse::<f64>()
            .map_err(|_| format!("{what} {a:?} is not a number"))
    };
    let no_arg = || match arg {
        Some(a) => Err(format!("takes no =value (got ={a})")),
        None => Ok(()),
    };
    let kind = match flag {
        "frame-loss" => FaultKind::FrameLoss {
            node: parse_node(name)?,
            probability: number("PROBABILITY")?,
        },
        "freeze" => {
            no_arg()?;
            FaultKind::FrozenSensor {
                sensor: parse_sensor(name)?,
            }
        }
        "nan" => {
            no_arg()?;
            FaultKind::NanSensor {
                sensor: parse_sensor(name)?,
            }
        }
        "out-of-range" => FaultKind::OutOfRange {
            sensor: parse_sensor(name)?,
            value: number("VALUE")?,
        },
        "actuator-fault" => {
            no_arg()?;
            FaultKind::ActuatorFault {
                code: parse_code(name)?,
            }
        }
        "silent" => {
            no_arg()?;
            FaultKind::SilentNode {
                node: parse_node(name)?,
            }
        }
        "watchdog-trip" => {
            if !target.is_empty() {
                return Err(format!("takes only a time (@START[..END]), not {target:?}"));
            }
            FaultKind::WatchdogTrip
        }
        other => return Err(format!("no fault flag --{other}")),
    };
    Ok(Fault {
        at_s,
        until_s,
        kind,
    })
}

fn parse_window(window: &str) -> Result<(f64, Option<f64>), String> {
    let time = |s: &str| {
        s.parse::<f64>()
            .map_err(|_| format!("time {s:?} is not a number of seconds"))
    };
    match window.split_once("..") {
        Some((a, b)) => Ok((time(a)?, Some(time(b)?))),
        None => Ok((time(window)?, None)),
    }
}

fn parse_node(name: &str) -> Result<Node, String> {
    Node::ALL
        .into_iter()
        .find(|n| n.as_str() == name)
        .ok_or(format!("node {name:?} is not one of: actuator, daq"))
}

fn parse_sensor(name: &str) -> Result<SensorRole, String> {
    SensorRole::ALL
        .into_iter()
        .find(|r| r.as_str() == name)
        .ok_or_else(|| {
            let all: Vec<&str> = SensorRole::ALL.iter().map(|r| r.as_str()).collect();
            format!("sensor {name:?} is not one of: {}", all.join(", "))
        })
}

fn parse_code(name: &str) -> Result<FaultCode, String> {
    FaultCode::NAMES
        .iter()
        .find(|(c, n)| *n == name && *c != FaultCode::None)
        .map(|(c, _)| *c)
        .ok_or_else(|| {
            let all: Vec<&str> = FaultCode::NAMES
                .iter()
                .filter(|(c, _)| *c != FaultCode::None)
                .map(|(_, n)| *n)
                .collect();
            format!(
                "fault code {name:?} is not one of the DBC's: {}",
                all.join(", ")
            )
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fault_flags_parse_into_the_plan() {
        let f = parse_fault("frame-loss", "daq=0.05@2..8").unwrap();
        assert_eq!(
            f,
            Fault::at(
                2.0,
                FaultKind::FrameLoss {
                    node: Node::Daq,
                    probability: 0.05
                }
            )
            .until(8.0)
        );
        assert_eq!(
            parse_fault("out-of-range", "sprung-displacement=325@4").unwrap(),
            Fault::at(
                4.0,
                FaultKind::OutOfRange {
                    sensor: SensorRole::SprungDisplacement,
                    value: 325.0
                }
            )
        );
        assert_eq!(
            parse_fault("actuator-fault", "HydraulicPressure@6")
                .unwrap()
                .kind,
            FaultKind::ActuatorFault {
                code: FaultCode::HydraulicPressure
            }
        );
        assert_eq!(
            parse_fault("watchdog-trip", "@3..3.1").unwrap(),
            Fault::at(3.0, FaultKind::WatchdogTrip).until(3.1)
        );
        assert_eq!(
            parse_fault("silent", "actuator@5").unwrap().kind,
            FaultKind::SilentNode {
                node: Node::Actuator
            }
        );
    }

    #[test]
    fn bad_fault_flags_say_what_is_wrong() {
        let e = parse_fault("freeze", "body-accel@4").unwrap_err();
        assert!(e.contains("body-acceleration"), "{e}");
        let e = parse_fault("frame-loss", "daq@4").unwrap_err();
        assert!(e.contains("=PROBABILITY"), "{e}");
        let e = parse_fault("nan", "tire-deflection").unwrap_err();
        assert!(e.contains("needs a time"), "{e}");
        let e = parse_fault("actuator-fault", "None@1").unwrap_err();
        assert!(e.contains("HydraulicPressure"), "{e}");
        let e = parse_fault("silent", "rigd@1").unwrap_err();
        assert!(e.contains("actuator, daq"), "{e}");
        let e = parse_fault("freeze", "tire-deflection@x").unwrap_err();
        assert!(e.contains("\"x\""), "{e}");
    }
}
