//! `rigd monitor --bus <iface> --config <config>`: prints every frame on a bus, decoded with the
//! DBC's message and signal names (like `cantools monitor` or `candump` with a database), one
//! line per frame: receive time, the raw frame in candump form, the message and its signals
//! (value-table names where the DBC has them, units otherwise). Error frames are described.
//!
//! `--bus virtual` would need something on the virtual bus to watch: the emulated bench running a
//! demo motion. That needs sim-rig's bench nodes; until they are in the build it says so.
//! Exit codes: 0 ok (Ctrl-C, `--count` or `--duration-s` reached), 2 bad input, 1 bus failure.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use rig_core::can::{Bus, BusEvent, CanFrame, Received, SocketCanOptions, VIRTUAL_BUS_NAME};
use rig_core::config::Rig;
use rig_core::protocol::{DecodeError, Protocol};

/// Arguments of `rigd monitor`.
#[derive(Debug, Clone, clap::Args)]
pub struct MonitorArgs {
    /// SocketCAN interface to watch (`virtual`: the in-process bus with the emulated bench).
    #[arg(long)]
    pub bus: String,
    /// The rig config; its DBC decodes the frames.
    #[arg(long)]
    pub config: PathBuf,
    /// Stop after this many frames.
    #[arg(long)]
    pub count: Option<u64>,
    /// Stop after this many seconds.
    #[arg(long)]
    pub duration_s: Option<f64>,
}

/// One line for a received frame or error frame; `t_s` is its time since the monitor started.
pub fn describe(protocol: &Protocol, t_s: f64, r: &Received) -> String {
    match &r.event {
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
        let _ = match s.value_name(raw) {
            Some(name) => write!(line, " {}={name}", s.name),
            None if s.unit.is_empty() => write!(line, " {}={v}", s.name),
            None => write!(line, " {}={v} {}", s.name, s.unit),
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

pub fn run(args: &MonitorArgs) -> ExitCode {
    let rig = match Rig::load(&args.config) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("rigd monitor: {e}");
            return ExitCode::from(2);
        }
    };
    if args.bus == VIRTUAL_BUS_NAME {
        eprintln!(
            "rigd monitor: --bus virtual needs sim-rig's emulated bench nodes (sim_rig::bench) to \
             have something to show, and they are not in this build yet; watch a SocketCAN bus \
             (vcan0 with `sim-rig run` on it, or can0)"
        );
        return ExitCode::from(2);
    }
    let runtime = match tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
    {
        Ok(r) => r,
        Err(e) => {
            eprintln!("rigd monitor: cannot start the async runtime: {e}");
            return ExitCode::from(1);
        }
    };
    runtime.block_on(async {
        let mut bus = match Bus::open(&args.bus, &SocketCanOptions::default()) {
            Ok(b) => b,
            Err(e) => {
                eprintln!("rigd monitor: {e}");
                return ExitCode::from(1);
            }
        };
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
                        println!("{}", describe(&rig.protocol, t, &r));
                    }
                    Err(e) => {
                        eprintln!("rigd monitor: {e}");
                        return ExitCode::from(1);
                    }
                },
            }
        }
    })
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
        assert!(line.contains("PositionSetpoint=12.5 mm"), "{line}");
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
