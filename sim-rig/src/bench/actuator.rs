//! The emulated servo actuator controller: what it does with each command frame and on each tick
//! of its clock, as a pure state machine (no bus, no clock of its own; times are s since the
//! bench started).
//!
//! ```text
//!   Disabled --valid enable, setpoint in travel and within the enable window--> Enabled
//!   Enabled  --Enable = 0--> Disabled (rod locked where it is)
//!   any      --watchdog, stroke, following error, refused frames, EStop, drive fault--> Fault
//!   Fault    --FaultReset rising edge with Enable = 0--> Disabled
//! ```
//!
//! - A command frame with a bad checksum (or any other decode failure on the command identifier)
//!   is refused; so is one whose alive counter did not advance. Refusals are counted by reason;
//!   [`ServoParams::refused_frames_to_fault`] of them in a row fault an enabled actuator
//!   (`BadChecksum`, `StaleAliveCounter`).
//! - Enabled, it faults `CommandWatchdog` when no valid command arrived for the watchdog time.
//!   After such a silence the alive-counter reference is forgotten, as a sender that stopped
//!   may restart its counter.
//! - The setpoint must stay inside the rig's travel (`StrokeLimit`), and so must the rod; the
//!   rod must stay within the following-error limit of its reference (`FollowingError`).
//! - Faults latch (the first cause stays shown) and stop the rod with the hydraulic lock.
//! - Modes: `Position` follows the setpoint, `Hold` holds where the rod was when it was asked,
//!   `Home` ramps the reference home at the rig's ramp speed.

use rig_core::config::ActuatorLimits;
use rig_core::protocol::{
    ActuatorCmd, ActuatorMode, ActuatorState, AliveCheck, AliveMonitor, DbcEnum, DecodeError,
    FaultCode,
};

use super::report::{CommandCounts, FaultRecord};
use super::servo::{ServoLoop, ServoParams};

/// The actuator controller.
#[derive(Debug, Clone)]
pub struct ActuatorController {
    limits: ActuatorLimits,
    params: ServoParams,
    watchdog_s: f64,
    servo: ServoLoop,
    state: ActuatorState,
    fault: FaultCode,
    mode: ActuatorMode,
    /// What the loop follows while enabled, mm.
    reference_mm: f64,
    alive: AliveMonitor,
    last_valid_s: Option<f64>,
    last_fault_reset: bool,
    refused_streak: u32,
    counts: CommandCounts,
    faults: Vec<FaultRecord>,
}

/// What the status frame reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorView {
    /// Measured rod position, mm, 0 at mid-stroke, as the status frame reports it.
    pub position_mm: f64,
    /// Rod velocity, m/s.
    pub velocity_mps: f64,
    /// The controller's state.
    pub state: ActuatorState,
    /// The latched fault, [`FaultCode::None`] when none.
    pub fault: FaultCode,
}

impl ActuatorController {
    /// A disabled actuator at home. `params` must be checked, `limits` validated (as
    /// `RigConfig` loading does); `alive_modulus` is the command alive counter's modulus.
    pub fn new(limits: &ActuatorLimits, params: ServoParams, alive_modulus: u16) -> Self {
        let home = limits.home_position_mm;
        Self {
            limits: limits.clone(),
            params,
            watchdog_s: f64::from(limits.command_watchdog_ms) * 1e-3,
            servo: ServoLoop::new(
                &params,
                limits.max_velocity_mps,
                limits.max_acceleration_mps2,
                home,
            ),
            state: ActuatorState::Disabled,
            fault: FaultCode::None,
            mode: ActuatorMode::Position,
            reference_mm: home,
            alive: AliveMonitor::new(alive_modulus),
            last_valid_s: None,
            last_fault_reset: false,
            refused_streak: 0,
            counts: CommandCounts::default(),
            faults: Vec::new(),
        }
    }

    /// What the next status frame reports.
    pub fn view(&self) -> ActuatorView {
        ActuatorView {
            position_mm: self.servo.position_mm(),
            velocity_mps: self.servo.velocity_mps(),
            state: self.state,
            fault: self.fault,
        }
    }

    /// The command frames counted so far.
    pub fn counts(&self) -> &CommandCounts {
        &self.counts
    }

    /// Every fault latched so far, in order.
    pub fn faults(&self) -> &[FaultRecord] {
        &self.faults
    }

    /// Latches `code` unless a fault is latched already; the rod stops.
    pub fn raise(&mut self, t_s: f64, code: FaultCode, detail: String) {
        if self.state == ActuatorState::Fault {
            return;
        }
        tracing::warn!(t_s, code = code.dbc_name(), %detail, "emulated actuator faults");
        self.state = ActuatorState::Fault;
        self.fault = code;
        self.servo.lock();
        self.faults.push(FaultRecord {
            t_s,
            code: code.dbc_name().to_string(),
            detail,
        });
    }

    /// A command frame the receive path did not hear (an injected watchdog trip).
    pub fn count_unheard(&mut self) {
        self.counts.unheard += 1;
    }

    /// An `EStop` frame: fault at once, without any check.
    pub fn estop(&mut self, t_s: f64) {
        self.counts.estops += 1;
        self.raise(t_s, FaultCode::EStop, "EStop frame received".to_string());
    }

    /// A frame on the command identifier arrived at `t_s`, decoded (or not) by the protocol.
    pub fn receive(&mut self, t_s: f64, decoded: Result<ActuatorCmd, DecodeError>) {
        let cmd = match decoded {
            Ok(cmd) => cmd,
            Err(e) => {
                let checksum = matches!(e, DecodeError::Checksum { .. });
                if checksum {
                    self.counts.refused_checksum += 1;
                } else {
                    self.counts.refused_malformed += 1;
                }
                self.refused(t_s, FaultCode::BadChecksum, e.to_string());
                return;
            }
        };
        // After a silence longer than the watchdog the sender may have restarted its counter.
        if self.last_valid_s.is_some_and(|l| t_s - l > self.watchdog_s) {
            self.alive.reset();
        }
        if self.alive.check(cmd.alive_counter) == AliveCheck::Stale {
            self.counts.refused_stale_alive += 1;
            self.refused(
                t_s,
                FaultCode::StaleAliveCounter,
                format!("alive counter {} did not advance", cmd.alive_counter),
            );
            return;
        }
        self.refused_streak = 0;
        self.counts.accepted += 1;
        self.last_valid_s = Some(t_s);
        let reset_edge = cmd.fault_reset && !self.last_fault_reset;
        self.last_fault_reset = cmd.fault_reset;
        match self.state {
            ActuatorState::Fault => {
                if reset_edge && !cmd.enable {
                    tracing::info!(
                        t_s,
                        fault = self.fault.dbc_name(),
                        "emulated actuator reset"
                    );
                    self.state = ActuatorState::Disabled;
                    self.fault = FaultCode::None;
                    self.counts.resets += 1;
                } else if reset_edge {
                    self.counts.resets_refused += 1;
                }
            }
            ActuatorState::Disabled if cmd.enable => self.try_enable(t_s, &cmd),
            ActuatorState::Disabled => {}
            ActuatorState::Enabled if !cmd.enable => {
                self.state = ActuatorState::Disabled;
                self.servo.lock();
            }
            ActuatorState::Enabled => self.apply(t_s, &cmd),
        }
    }

    fn refused(&mut self, t_s: f64, code: FaultCode, detail: String) {
        self.refused_streak += 1;
        if self.state == ActuatorState::Enabled
            && self.refused_streak >= self.params.refused_frames_to_fault
        {
            let detail = format!(
                "{} command frames refused in a row, the last: {detail}",
                self.refused_streak
            );
            self.raise(t_s, code, detail);
        }
    }

    fn in_travel(&self, mm: f64) -> bool {
        self.limits.travel_mm.contains(mm)
    }

    fn overtravel(&mut self, t_s: f64, what: &str, mm: f64) {
        let t = self.limits.travel_mm;
        self.raise(
            t_s,
            FaultCode::StrokeLimit,
            format!(
                "{what} {mm:.3} mm is outside the travel {} to {} mm",
                t.min, t.max
            ),
        );
    }

    fn try_enable(&mut self, t_s: f64, cmd: &ActuatorCmd) {
        let position = self.servo.position_mm();
        if cmd.mode == ActuatorMode::Position {
            let sp = cmd.position_setpoint_mm;
            if !self.in_travel(sp) {
                return self.overtravel(t_s, "enable refused: setpoint", sp);
            }
            if (sp - position).abs() > self.params.enable_window_mm {
                return self.raise(
                    t_s,
                    FaultCode::FollowingError,
                    format!(
                        "enable refused: setpoint {sp:.3} mm is {:.3} mm from the rod at \
                         {position:.3} mm (window {} mm)",
                        (sp - position).abs(),
                        self.params.enable_window_mm
                    ),
                );
            }
        }
        tracing::info!(t_s, position_mm = position, "emulated actuator enabled");
        self.state = ActuatorState::Enabled;
        self.mode = cmd.mode;
        self.reference_mm = position;
        self.apply(t_s, cmd);
    }

    fn apply(&mut self, t_s: f64, cmd: &ActuatorCmd) {
        let entering = cmd.mode != self.mode;
        self.mode = cmd.mode;
        match cmd.mode {
            ActuatorMode::Position => {
                let sp = cmd.position_setpoint_mm;
                if !self.in_travel(sp) {
                    return self.overtravel(t_s, "setpoint", sp);
                }
                self.reference_mm = sp;
            }
            ActuatorMode::Hold if entering => self.reference_mm = self.servo.position_mm(),
            ActuatorMode::Hold => {}
            // The reference ramps home in `advance`, from wherever the rod is.
            ActuatorMode::Home if entering => self.reference_mm = self.servo.position_mm(),
            ActuatorMode::Home => {}
        }
    }

    /// The clock ticked at `t_s`, `dt_s` after the previous tick: watchdog, then the rod moves
    /// over the interval, then the limits are checked.
    pub fn advance(&mut self, t_s: f64, dt_s: f64) {
        if self.state == ActuatorState::Enabled {
            let silent_s = self.last_valid_s.map_or(f64::INFINITY, |l| t_s - l);
            if silent_s > self.watchdog_s {
                self.raise(
                    t_s,
                    FaultCode::CommandWatchdog,
                    format!(
                        "no valid command for {:.1} ms (watchdog {} ms)",
                        silent_s * 1e3,
                        self.limits.command_watchdog_ms
                    ),
                );
            }
        }
        if self.state != ActuatorState::Enabled {
            self.servo.lock();
            return;
        }
        if self.mode == ActuatorMode::Home {
            let step_mm = self.limits.ramp_velocity_mps * 1e3 * dt_s;
            let to_go = self.limits.home_position_mm - self.reference_mm;
            self.reference_mm += to_go.clamp(-step_mm, step_mm);
        }
        self.servo.follow(dt_s, self.reference_mm);
        let position = self.servo.position_mm();
        if !self.in_travel(position) {
            return self.overtravel(t_s, "rod position", position);
        }
        let error = (self.reference_mm - position).abs();
        if error > self.limits.following_error_limit_mm {
            self.raise(
                t_s,
                FaultCode::FollowingError,
                format!(
                    "following error {error:.3} mm above the {} mm limit (reference {:.3} mm, rod {position:.3} mm)",
                    self.limits.following_error_limit_mm, self.reference_mm
                ),
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rig_core::config::Range;

    fn limits() -> ActuatorLimits {
        ActuatorLimits {
            stroke_mm: 600.0,
            travel_mm: Range {
                min: -290.0,
                max: 290.0,
            },
            home_position_mm: 0.0,
            max_velocity_mps: 1.0,
            max_acceleration_mps2: 30.0,
            ramp_velocity_mps: 0.02,
            following_error_limit_mm: 10.0,
            command_watchdog_ms: 20,
            enable_timeout_ms: 200,
        }
    }

    fn cmd(setpoint_mm: f64, enable: bool, alive_counter: u8) -> ActuatorCmd {
        ActuatorCmd {
            position_setpoint_mm: setpoint_mm,
            enable,
            fault_reset: false,
            mode: ActuatorMode::Position,
            alive_counter,
        }
    }

    fn enabled() -> ActuatorController {
        let mut a = ActuatorController::new(&limits(), ServoParams::default(), 16);
        a.receive(0.0, Ok(cmd(0.0, true, 0)));
        assert_eq!(a.view().state, ActuatorState::Enabled);
        a
    }

    #[test]
    fn a_sender_that_restarts_its_counter_after_a_silence_is_heard() {
        let mut a = ActuatorController::new(&limits(), ServoParams::default(), 16);
        for k in 0..5u8 {
            a.receive(f64::from(k) * 1e-3, Ok(cmd(0.0, false, k)));
        }
        // Counter 4 again, but after a second of silence: a restarted sender, accepted.
        a.receive(1.0, Ok(cmd(0.0, false, 4)));
        assert_eq!(a.counts().refused_stale_alive, 0);
        assert_eq!(a.counts().accepted, 6);
        // Within the watchdog time it would be stale.
        a.receive(1.001, Ok(cmd(0.0, false, 4)));
        assert_eq!(a.counts().refused_stale_alive, 1);
    }

    #[test]
    fn refusals_while_disabled_are_counted_but_do_not_fault() {
        let mut a = ActuatorController::new(&limits(), ServoParams::default(), 16);
        for k in 0..10 {
            a.receive(
                f64::from(k) * 1e-3,
                Err(DecodeError::Checksum {
                    message: "ActuatorCmd".into(),
                    expected: 1,
                    found: 2,
                }),
            );
        }
        assert_eq!(a.view().state, ActuatorState::Disabled);
        assert_eq!(a.counts().refused_checksum, 10);
    }

    #[test]
    fn a_setpoint_jump_beyond_the_following_limit_faults() {
        let mut a = enabled();
        a.receive(1e-3, Ok(cmd(12.0, true, 1)));
        a.advance(1e-3, 1e-3);
        let v = a.view();
        assert_eq!(
            (v.state, v.fault),
            (ActuatorState::Fault, FaultCode::FollowingError)
        );
        assert!(
            a.faults()[0].detail.contains("following error"),
            "{:?}",
            a.faults()
        );
        // A jump within the limit is followed.
        let mut a = enabled();
        a.receive(1e-3, Ok(cmd(8.0, true, 1)));
        for k in 1..100u8 {
            a.receive(f64::from(k) * 1e-3, Ok(cmd(8.0, true, k % 16)));
            a.advance(f64::from(k) * 1e-3, 1e-3);
        }
        assert_eq!(a.view().state, ActuatorState::Enabled);
        assert!((a.view().position_mm - 8.0).abs() < 0.05);
    }

    #[test]
    fn the_first_fault_stays_shown() {
        let mut a = enabled();
        a.raise(0.1, FaultCode::HydraulicPressure, "first".into());
        a.estop(0.2);
        assert_eq!(a.view().fault, FaultCode::HydraulicPressure);
        assert_eq!(a.faults().len(), 1);
        assert_eq!(a.counts().estops, 1);
    }

    #[test]
    fn disabling_locks_the_rod_and_stops_the_watchdog() {
        let mut a = enabled();
        a.receive(1e-3, Ok(cmd(5.0, true, 1)));
        a.advance(2e-3, 1e-3);
        a.receive(2e-3, Ok(cmd(5.0, false, 2)));
        let at = a.view().position_mm;
        assert_eq!(a.view().state, ActuatorState::Disabled);
        a.advance(1.0, 1e-3);
        assert_eq!(a.view().state, ActuatorState::Disabled);
        assert_eq!(a.view().position_mm, at);
        assert_eq!(a.view().velocity_mps, 0.0);
    }
}
