//! The self-test observer of `sim-rig run --bus virtual`: a passive node on the in-process bus
//! that decodes every frame the emulated bench sends and sums up what a receiver sees: frames
//! per message, sample-counter and alive-counter gaps, each channel's validity and range, the
//! actuator's state changes and the heartbeats. It sends nothing.

use std::collections::BTreeMap;

use rig_core::can::{BusEvent, BusReceiver};
use rig_core::protocol::{
    ActuatorState, ActuatorStatus, AliveCheck, AliveMonitor, DbcEnum, Decoded, FaultCode,
    NodeState, Protocol,
};
use serde::Serialize;
use tokio::sync::oneshot;
use tokio::time::Instant;

/// One channel's readings.
#[derive(Debug, Clone, Default, Serialize)]
pub struct ChannelSeen {
    /// The channel's DBC unit.
    pub unit: String,
    /// Readings marked valid.
    pub valid: u64,
    /// Readings marked invalid (the frame's `XValid` bit 0).
    pub invalid: u64,
    /// Smallest valid reading, in `unit`; `None` before the first.
    pub min: Option<f64>,
    /// Largest valid reading, in `unit`; `None` before the first.
    pub max: Option<f64>,
}

impl ChannelSeen {
    /// Counts one reading, `None` when it was flagged invalid.
    fn add(&mut self, value: Option<f64>) {
        match value {
            Some(v) => {
                self.valid += 1;
                self.min = Some(self.min.map_or(v, |m| m.min(v)));
                self.max = Some(self.max.map_or(v, |m| m.max(v)));
            }
            None => self.invalid += 1,
        }
    }
}

/// One DAQ sample message's counters.
#[derive(Debug, Clone, Default, Serialize)]
pub struct SamplesSeen {
    /// Frames received.
    pub frames: u64,
    /// `SampleCounter` of the first frame.
    pub first_counter: Option<u32>,
    /// `SampleCounter` of the latest frame.
    pub last_counter: Option<u32>,
    /// Places where the counter skipped, and the samples skipped in all.
    pub gaps: u64,
    /// Samples skipped in all gaps.
    pub missing: u64,
}

/// A change of the actuator's reported state.
#[derive(Debug, Clone, Serialize)]
pub struct StateChange {
    /// When the observer saw the change, s since it started.
    pub t_s: f64,
    /// The DBC name of the new `ActuatorStatus.State`.
    pub state: String,
    /// The DBC name of the new `ActuatorStatus.FaultCode`.
    pub fault: String,
}

/// What the observer saw.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Observed {
    /// Per DAQ sample message, by its DBC name.
    pub samples: BTreeMap<String, SamplesSeen>,
    /// Per sensor channel, by its DBC signal name.
    pub channels: BTreeMap<String, ChannelSeen>,
    /// `ActuatorStatus` frames received.
    pub status_frames: u64,
    /// Status frames whose alive counter skipped values, and how many it skipped.
    pub status_gaps: u64,
    /// Status frames the alive-counter gaps skipped, in all.
    pub status_missing: u64,
    /// Every change of the actuator's (state, fault), in order.
    pub actuator_states: Vec<StateChange>,
    /// Heartbeats per node id, and the last state each reported.
    pub heartbeats: BTreeMap<u8, (u64, String)>,
    /// `DaqStatus` frames received.
    pub daq_status_frames: u64,
    /// `DroppedSamples` of the latest `DaqStatus`; `None` before the first.
    pub last_dropped_samples: Option<u16>,
    /// Frames of no other counter: undecodable ones, and decoded messages the observer does not
    /// count (`ActuatorCmd`, `EStop`).
    pub undecodable: u64,
}

/// Receives until `stop` fires, then returns what it saw.
pub async fn observe(
    mut rx: BusReceiver,
    protocol: &Protocol,
    mut stop: oneshot::Receiver<()>,
) -> Observed {
    let start = Instant::now();
    let mut seen = Observed::default();
    let mut status_alive: Option<AliveMonitor> = None;
    let mut last_state: Option<(ActuatorState, FaultCode)> = None;
    loop {
        let r = tokio::select! {
            biased;
            _ = &mut stop => break,
            r = rx.recv() => r,
        };
        let Ok(r) = r else { break };
        let BusEvent::Frame(frame) = r.event else {
            continue;
        };
        let t_s = r.rx.saturating_duration_since(start).as_secs_f64();
        match protocol.decode(&frame) {
            Ok(Decoded::DaqSample(s)) => {
                let name = &protocol.daq_frames()[s.frame].message;
                let e = seen.samples.entry(name.clone()).or_default();
                e.frames += 1;
                if let Some(last) = e.last_counter
                    && s.sample_counter > last + 1
                {
                    e.gaps += 1;
                    e.missing += u64::from(s.sample_counter - last - 1);
                }
                e.first_counter.get_or_insert(s.sample_counter);
                e.last_counter = Some(s.sample_counter);
                for reading in &s.readings {
                    let def = &protocol.daq_channels()[reading.channel];
                    let c = seen.channels.entry(def.signal.clone()).or_default();
                    c.unit.clone_from(&def.unit);
                    c.add(reading.value);
                }
            }
            Ok(Decoded::ActuatorStatus(s)) => {
                seen.status_frames += 1;
                // The counter's width is the DBC's, as rigd reads it.
                let monitor = status_alive.get_or_insert_with(|| {
                    AliveMonitor::new(ActuatorStatus::alive_counter(protocol).modulus())
                });
                if let AliveCheck::Fresh { lost } = monitor.check(s.alive_counter)
                    && lost > 0
                {
                    seen.status_gaps += 1;
                    seen.status_missing += u64::from(lost);
                }
                if last_state != Some((s.state, s.fault)) {
                    last_state = Some((s.state, s.fault));
                    seen.actuator_states.push(StateChange {
                        t_s,
                        state: s.state.dbc_name().to_string(),
                        fault: s.fault.dbc_name().to_string(),
                    });
                }
            }
            Ok(Decoded::Heartbeat(h)) => {
                let e = seen
                    .heartbeats
                    .entry(h.node)
                    .or_insert((0, NodeState::BootUp.dbc_name().to_string()));
                e.0 += 1;
                e.1 = h.state.dbc_name().to_string();
            }
            Ok(Decoded::DaqStatus(s)) => {
                seen.daq_status_frames += 1;
                seen.last_dropped_samples = Some(s.dropped_samples);
            }
            // The oil temperature is a channel of its own low-rate message.
            Ok(Decoded::OilTemperature(o)) => {
                let c = seen
                    .channels
                    .entry("OilTemperature".to_string())
                    .or_default();
                c.unit = "degC".to_string();
                c.add(o.temperature_c);
            }
            Ok(_) | Err(_) => seen.undecodable += 1,
        }
    }
    seen
}

/// The observer's summary, as text.
pub fn write_observed(out: &mut impl std::io::Write, o: &Observed) -> std::io::Result<()> {
    writeln!(out, "self-test observer on the virtual bus saw:")?;
    for (name, s) in &o.samples {
        writeln!(
            out,
            "  {name}: {} frames, counter {} to {}, {} gaps ({} samples missing)",
            s.frames,
            s.first_counter.map_or("-".into(), |c| c.to_string()),
            s.last_counter.map_or("-".into(), |c| c.to_string()),
            s.gaps,
            s.missing
        )?;
    }
    for (name, c) in &o.channels {
        let range = match (c.min, c.max) {
            (Some(lo), Some(hi)) => format!("{lo} to {hi} {}", c.unit),
            _ => "no valid reading".to_string(),
        };
        writeln!(
            out,
            "  {name}: {} valid, {} invalid, {range}",
            c.valid, c.invalid
        )?;
    }
    writeln!(
        out,
        "  ActuatorStatus: {} frames, {} alive-counter gaps ({} missing)",
        o.status_frames, o.status_gaps, o.status_missing
    )?;
    for s in &o.actuator_states {
        writeln!(
            out,
            "    from {:.3} s: {} (fault {})",
            s.t_s, s.state, s.fault
        )?;
    }
    for (node, (n, state)) in &o.heartbeats {
        writeln!(out, "  heartbeat of node {node}: {n}, last {state}")?;
    }
    writeln!(
        out,
        "  DaqStatus: {} frames, last DroppedSamples {}",
        o.daq_status_frames,
        o.last_dropped_samples.map_or("-".into(), |d| d.to_string())
    )?;
    if o.undecodable > 0 {
        writeln!(out, "  undecodable frames: {}", o.undecodable)?;
    }
    Ok(())
}
