//! `rigd check <config>`: validates a rig config and its DBC (the validation every command that
//! loads a config makes: bounds, the DBC, a worst-case bus load within the 70 % limit), then prints
//! the message map, the bus load the config implies, and where the DBC's cycle times differ from
//! the config's rates; with `--json`, the same as one JSON object ([`CheckReport`]).
//! Exit codes: 0 ok, 2 bad input (config, DBC or bus load), 1 runtime failure (output failed).

pub use super::exit::{EXIT_BAD_INPUT, EXIT_OK, EXIT_RUNTIME};
use std::fmt::Write as _;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use rig_core::config::{BusLoad, MAX_BUS_LOAD, Rig, bus_load, cycle_time_mismatches};
use rig_core::protocol::{ByteOrder, SignalDef};
use serde::{Deserialize, Serialize};

/// Arguments of `rigd check`.
#[derive(Debug, Clone, clap::Args)]
pub struct CheckArgs {
    /// The rig config file (TOML); the DBC path inside it is relative to this file.
    pub config: PathBuf,
    /// Print the check as one JSON object on stdout (schema: docs/cli-json.md, `CheckReport`)
    /// instead of the text report; errors still go to stderr.
    #[arg(long)]
    pub json: bool,
}

/// `rigd check --json`: what the text report says, as data. Read and written by this type
/// (docs/cli-json.md); fields are only ever added.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CheckReport {
    /// The rig's name (`name` in the config).
    pub rig: String,
    /// The config file checked, as given.
    pub config: PathBuf,
    /// The DBC it names, resolved.
    pub dbc: PathBuf,
    /// The CAN interface the config names (`can.interface`).
    pub interface: String,
    /// The bus's bit rate, bit/s.
    pub bitrate_bps: u32,
    /// The node ids of rigd, the actuator and the DAQ.
    pub nodes: CheckNodes,
    /// The control loop's rate, Hz.
    pub control_rate_hz: f64,
    /// The sensor sample rate, Hz.
    pub sample_rate_hz: f64,
    /// Every message of the DBC, in its order, with its share of the bus.
    pub messages: Vec<CheckMessage>,
    /// The worst-case bus load, bit/s (every periodic message at its rate).
    pub bus_load_bits_per_s: f64,
    /// That load as a fraction of the bit rate (0.5 is 50 %).
    pub bus_load_fraction: f64,
    /// The largest fraction accepted.
    pub bus_load_limit_fraction: f64,
    /// Where the DBC's `GenMsgCycleTime` differs from the config's rates (not an error).
    pub cycle_time_mismatches: Vec<String>,
}

/// The node ids in [`CheckReport`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CheckNodes {
    /// rigd's own node id.
    pub rigd: u8,
    /// The actuator's.
    pub actuator: u8,
    /// The DAQ's.
    pub daq: u8,
}

/// One message in [`CheckReport`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CheckMessage {
    /// The CAN id.
    pub id: u32,
    /// A 29-bit id.
    pub extended: bool,
    /// The DBC's name.
    pub name: String,
    /// Data length, bytes.
    pub dlc: usize,
    /// The sending node, if the DBC names one.
    pub sender: Option<String>,
    /// The rate the config sends it at, Hz; `None` for an event message.
    pub rate_hz: Option<f64>,
    /// Bits on the wire per frame, worst-case stuffing included.
    pub frame_bits: u32,
    /// Its load, bit/s.
    pub bits_per_s: f64,
    /// Its signals.
    pub signals: Vec<CheckSignal>,
}

/// One signal in [`CheckMessage`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CheckSignal {
    /// The DBC's name.
    pub name: String,
    /// Its unit (empty: none).
    pub unit: String,
    /// Start bit, in the DBC's numbering.
    pub start_bit: u32,
    /// Length, bits.
    pub size_bits: u32,
    /// `intel` (little endian) or `motorola` (big endian).
    pub byte_order: String,
    /// A two's-complement raw value.
    pub signed: bool,
    /// Physical = raw * factor + offset.
    pub factor: f64,
    /// See `factor`.
    pub offset: f64,
    /// The physical range the raw bits can carry.
    pub physical_min: f64,
    /// See `physical_min`.
    pub physical_max: f64,
    /// The value table: raw value and its name.
    pub value_names: Vec<(i64, String)>,
}

impl CheckReport {
    /// The report of a loaded rig and its bus load.
    pub fn of(rig: &Rig, load: &BusLoad) -> Self {
        let c = &rig.config;
        let messages = load
            .messages
            .iter()
            .map(|ml| {
                let m = &rig.protocol.messages()[ml.message];
                CheckMessage {
                    id: m.id,
                    extended: m.extended,
                    name: m.name.clone(),
                    dlc: m.dlc,
                    sender: m.sender.clone(),
                    rate_hz: ml.rate_hz,
                    frame_bits: ml.frame_bits,
                    bits_per_s: ml.bits_per_s,
                    signals: m.signals.iter().map(CheckSignal::of).collect(),
                }
            })
            .collect();
        Self {
            rig: c.name.clone(),
            config: rig.config_path.clone(),
            dbc: rig.dbc_path.clone(),
            interface: c.can.interface.clone(),
            bitrate_bps: c.can.bitrate_bps,
            nodes: CheckNodes {
                rigd: c.nodes.rigd,
                actuator: c.nodes.actuator,
                daq: c.nodes.daq,
            },
            control_rate_hz: c.timing.control_rate_hz,
            sample_rate_hz: c.timing.sample_rate_hz,
            messages,
            bus_load_bits_per_s: load.total_bits_per_s,
            bus_load_fraction: load.fraction(),
            bus_load_limit_fraction: MAX_BUS_LOAD,
            cycle_time_mismatches: cycle_time_mismatches(c, &rig.protocol),
        }
    }
}

impl CheckSignal {
    fn of(s: &SignalDef) -> Self {
        let (lo, hi) = s.physical_range();
        Self {
            name: s.name.clone(),
            unit: s.unit.clone(),
            start_bit: s.start_bit,
            size_bits: s.size_bits,
            byte_order: match s.byte_order {
                ByteOrder::Intel => "intel",
                ByteOrder::Motorola => "motorola",
            }
            .to_string(),
            signed: s.signed,
            factor: s.factor,
            offset: s.offset,
            physical_min: lo,
            physical_max: hi,
            value_names: s.value_names.clone(),
        }
    }
}

/// Runs the check on the process's stdout and stderr.
pub fn run(args: &CheckArgs) -> ExitCode {
    ExitCode::from(check(
        args,
        &mut rig_core::stdout::stdout(),
        &mut std::io::stderr().lock(),
    ))
}

/// The check itself, writing the report to `out` and problems to `err`; returns the exit code.
/// Loading the config is the check (the same one every command makes, bus load included): what
/// is left is printing what it found.
pub fn check(args: &CheckArgs, out: &mut dyn Write, err: &mut dyn Write) -> u8 {
    let rig = match Rig::load(&args.config) {
        Ok(rig) => rig,
        Err(e) => {
            return match writeln!(err, "{e}") {
                Ok(()) => EXIT_BAD_INPUT,
                Err(_) => EXIT_RUNTIME,
            };
        }
    };
    let load = bus_load(&rig.config, &rig.protocol);
    let text = if args.json {
        crate::cli::json::document(&CheckReport::of(&rig, &load))
    } else {
        render_report(&rig, &load)
    };
    if write!(out, "{text}").is_err() {
        return EXIT_RUNTIME;
    }
    EXIT_OK
}

fn describe_signal(s: &SignalDef) -> String {
    let order = match s.byte_order {
        ByteOrder::Intel => "Intel",
        ByteOrder::Motorola => "Motorola",
    };
    let sign = if s.signed { "signed" } else { "unsigned" };
    let (lo, hi) = s.physical_range();
    let unit = if s.unit.is_empty() {
        "-"
    } else {
        s.unit.as_str()
    };
    let mut text = format!(
        "      {:<26} {:<6} {:>2}|{:<2} {:<8} {:<8} x{} {:+}  {} to {}",
        s.name, unit, s.start_bit, s.size_bits, order, sign, s.factor, s.offset, lo, hi
    );
    if !s.value_names.is_empty() {
        let names: Vec<String> = s
            .value_names
            .iter()
            .map(|(v, n)| format!("{v}={n}"))
            .collect();
        let _ = write!(text, "  [{}]", names.join(" "));
    }
    text
}

/// The report `rigd check` prints: rig, bus, message map with signals, and the bus load.
pub fn render_report(rig: &Rig, load: &BusLoad) -> String {
    let c = &rig.config;
    let mut s = String::new();
    let _ = writeln!(s, "rig {}: {}", c.name, rig.config_path.display());
    let _ = writeln!(s, "DBC {}", rig.dbc_path.display());
    let _ = writeln!(
        s,
        "CAN {} at {} bit/s; nodes rigd {}, actuator {}, daq {}; control {} Hz, samples {} Hz",
        c.can.interface,
        c.can.bitrate_bps,
        c.nodes.rigd,
        c.nodes.actuator,
        c.nodes.daq,
        c.timing.control_rate_hz,
        c.timing.sample_rate_hz
    );
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "{:>10}  {:<18} {:>3}  {:<9} {:>8} {:>9} {:>8}",
        "id", "message", "dlc", "sender", "rate Hz", "bits/frm", "kbit/s"
    );
    for ml in &load.messages {
        let m = &rig.protocol.messages()[ml.message];
        let id = if m.extended {
            format!("{:#010x}", m.id)
        } else {
            format!("{:#05x}", m.id)
        };
        let rate = ml.rate_hz.map_or("event".to_string(), |r| format!("{r}"));
        let _ = writeln!(
            s,
            "{:>10}  {:<18} {:>3}  {:<9} {:>8} {:>9} {:>8.2}",
            id,
            m.name,
            m.dlc,
            m.sender.as_deref().unwrap_or("-"),
            rate,
            ml.frame_bits,
            ml.bits_per_s / 1000.0
        );
        for sig in &m.signals {
            let _ = writeln!(s, "{}", describe_signal(sig));
        }
    }
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "worst-case bus load: {:.2} kbit/s = {:.1} % of {} kbit/s (limit {:.0} %): {}",
        load.total_bits_per_s / 1000.0,
        100.0 * load.fraction(),
        f64::from(load.bitrate_bps) / 1000.0,
        100.0 * MAX_BUS_LOAD,
        if load.is_acceptable() {
            "ok"
        } else {
            "too high"
        }
    );
    // Not an error: a config may run the bench's DBC at other rates (the VM test does), but the
    // DBC's cycle times are what cantools and SavvyCAN show an engineer.
    let mismatches = cycle_time_mismatches(c, &rig.protocol);
    if mismatches.is_empty() {
        let _ = writeln!(s, "DBC cycle times (GenMsgCycleTime): the config's rates");
    } else {
        let _ = writeln!(
            s,
            "DBC cycle times (GenMsgCycleTime) differ from the config's rates; tools reading the \
             DBC show the DBC's:"
        );
        for m in mismatches {
            let _ = writeln!(s, "  {m}");
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    const BENCH: &str = "rig-configs/3wpg-3000.toml";

    fn run_check(path: PathBuf) -> (u8, String, String) {
        let (mut out, mut err) = (Vec::new(), Vec::new());
        let code = check(
            &CheckArgs {
                config: path,
                json: false,
            },
            &mut out,
            &mut err,
        );
        (
            code,
            String::from_utf8(out).unwrap(),
            String::from_utf8(err).unwrap(),
        )
    }

    /// A copy of the bench config, changed by `edit`, next to the bench DBC.
    fn bench_variant(name: &str, edit: impl Fn(&str) -> String) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("rigd-check-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let dbc = std::fs::canonicalize("rig-configs/3wpg-3000.dbc").unwrap();
        let text = std::fs::read_to_string(BENCH).unwrap().replace(
            "dbc = \"3wpg-3000.dbc\"",
            &format!("dbc = {:?}", dbc.display().to_string()),
        );
        let path = dir.join("rig.toml");
        std::fs::write(&path, edit(&text)).unwrap();
        path
    }

    #[test]
    fn the_bench_config_passes_and_prints_its_message_map() {
        let (code, out, err) = run_check(PathBuf::from(BENCH));
        assert_eq!(code, EXIT_OK, "{err}");
        assert!(
            out.contains("rig 3wpg-3000: rig-configs/3wpg-3000.toml"),
            "{out}"
        );
        assert!(
            out.contains("0x100  ActuatorCmd          5  Rigd          1000       105   105.00"),
            "{out}"
        );
        assert!(
            out.contains("0x001  EStop                2  Rigd         event        75     0.00"),
            "{out}"
        );
        assert!(
            out.contains(
                "PositionSetpoint           mm      7|24 Motorola signed   x0.001 +0  -300 to 300"
            ),
            "{out}"
        );
        assert!(out.contains("[0=Position 1=Hold 2=Home]"), "{out}");
        assert!(
            out.contains(
                "worst-case bus load: 493.65 kbit/s = 49.4 % of 1000 kbit/s (limit 70 %): ok"
            ),
            "{out}"
        );
        assert!(
            out.contains("DBC cycle times (GenMsgCycleTime): the config's rates"),
            "{out}"
        );
        assert!(err.is_empty());
    }

    #[test]
    fn rates_other_than_the_dbc_s_cycle_times_are_listed() {
        let path = bench_variant("cycle", |t| {
            t.replace("control_rate_hz = 1000.0", "control_rate_hz = 500.0")
        });
        let (code, out, err) = run_check(path);
        assert_eq!(code, EXIT_OK, "{err}");
        assert!(
            out.contains(
                "DBC cycle times (GenMsgCycleTime) differ from the config's rates; tools reading \
                 the DBC show the DBC's:\n  ActuatorCmd: GenMsgCycleTime is 1 ms but \
                 timing.control_rate_hz = 500 gives 2 ms\n"
            ),
            "{out}"
        );
    }

    #[test]
    fn an_overloaded_bus_is_refused_as_bad_input() {
        let path = bench_variant("overload", |t| {
            t.replace("control_rate_hz = 1000.0", "control_rate_hz = 2000.0")
        });
        let (code, out, err) = run_check(path.clone());
        assert_eq!(code, EXIT_BAD_INPUT);
        assert!(out.is_empty(), "{out}");
        // 2 kHz command and status: 1000 * (2 * 105 + 2 * 115 + 2 * 135) + 850 + 850 + 1950 =
        // 713.65 kbit/s (DaqStatus, DaqOilTemperature, the heartbeats).
        assert_eq!(
            err.trim(),
            format!(
                "{}:19:2: timing: the rates load the bus to 71.4 % in the worst case \
                 (713.65 kbit/s of 1000 kbit/s), above the 70 % limit: lower the rates or raise \
                 can.bitrate_bps",
                path.display()
            )
        );
    }

    #[test]
    fn a_rate_no_bus_carries_is_refused_by_its_bound_and_the_load() {
        // Refused by `rigd check` and, through the same Rig::load, by run, campaign and serve.
        let path = bench_variant("huge-rate", |t| {
            t.replace(
                "sample_rate_hz = 1000.0",
                "sample_rate_hz = 9223372036854775807",
            )
        });
        let (code, out, err) = run_check(path.clone());
        assert_eq!(code, EXIT_BAD_INPUT);
        assert!(out.is_empty(), "{out}");
        assert!(
            err.contains(&format!(
                "{}:21:1: timing.sample_rate_hz: 9223372036854776000 Hz: must be 10 to 10000 Hz",
                path.display()
            )),
            "{err}"
        );
    }

    #[test]
    fn an_invalid_config_is_bad_input_with_located_problems() {
        let path = bench_variant("invalid", |t| t.replace("daq = 3", "daq = 2"));
        let (code, out, err) = run_check(path.clone());
        assert_eq!(code, EXIT_BAD_INPUT);
        assert!(out.is_empty());
        assert_eq!(
            err.trim(),
            format!(
                "{}:17:1: nodes.daq: node id 2 is also used by nodes.actuator",
                path.display()
            )
        );
        let (code, _, err) = run_check(PathBuf::from("no/such/rig.toml"));
        assert_eq!(code, EXIT_BAD_INPUT);
        assert!(err.starts_with("no/such/rig.toml: cannot read: "), "{err}");
    }
}
