//! The actuator session's state machine: what to command on each control tick, from the first
//! (disabled) command to the last, including the two ways out of a run (a stop-run ramp home and
//! an emergency stop).
//!
//! ```text
//! Preflight --passed--> Enable --Enabled seen--> RampToStart .. RampHome --> Disable --> Done
//!     \--refused------------------------------------------------------------/^
//!  any phase --stop-run--> StopRamp (brake to rest, ramp home) --------------/|
//!  any phase --e-stop----> Disable at once, holding where it is --------------/
//! ```
//!
//! While disabled or disabling the setpoint is the position to hold, with enable off; the stream
//! of commands (alive counter and checksum on each, added by the run loop) never stops until
//! `Done`, so the actuator never sees a gap while it is enabled. `Disable` lasts until the
//! actuator reports it is no longer enabled (after at least [`DISABLE_MIN_S`]) or
//! [`DISABLE_TIMEOUT_S`] passes.

use rig_core::protocol::{ActuatorMode, ActuatorState, ActuatorStatus, DbcEnum};

use super::plan::{MotionPlan, RunPhase};
use super::stop::StopTrajectory;

/// Disable commands are sent at least this long, so that a lost frame cannot leave the
/// actuator enabled.
pub const DISABLE_MIN_S: f64 = 0.05;
/// The actuator has this long to report it is disabled before the session gives up on it.
pub const DISABLE_TIMEOUT_S: f64 = 0.5;

/// One control tick's command (the run loop adds the alive counter and checksum).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// Position setpoint, mm in the actuator's frame (home is [`MotionPlan::home_mm`]).
    pub setpoint_mm: f64,
    /// Enable bit: on from Enable through the ramp home (or the stop ramp), off while disabling.
    pub enable: bool,
    /// Control mode: `Position` for a run, `Hold` after an e-stop.
    pub mode: ActuatorMode,
}

/// How a run was cut short.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StopKind {
    /// Controlled ramp home, then disable.
    StopRun,
    /// EStop frame at once, the actuator holds where it is.
    EStop,
}

/// How the session ended.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case", tag = "outcome")]
pub enum SessionOutcome {
    /// The whole schedule ran.
    Completed,
    /// Preflight failed: the actuator was never enabled.
    Refused,
    /// The actuator did not report Enabled in time.
    EnableFailed {
        /// Why: the timeout and the state and fault the actuator last reported, or that it sent
        /// no status at all.
        detail: String,
    },
    /// Cut short by a stop.
    Stopped {
        /// Which stop.
        kind: StopKind,
        /// When the stop was taken, s on the run time base.
        at_s: f64,
    },
}

impl std::fmt::Display for SessionOutcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SessionOutcome::Completed => f.write_str("completed"),
            SessionOutcome::Refused => f.write_str("refused by preflight"),
            SessionOutcome::EnableFailed { detail } => write!(f, "enable failed: {detail}"),
            SessionOutcome::Stopped { kind, at_s } => {
                let how = match kind {
                    StopKind::StopRun => "stop-run",
                    StopKind::EStop => "e-stop",
                };
                write!(f, "{how} at {at_s:.3} s")
            }
        }
    }
}

/// The session of one run.
#[derive(Debug, Clone)]
pub struct ActuatorSession {
    plan: MotionPlan,
    phase: RunPhase,
    enabled_seen: bool,
    setpoint_mm: f64,
    mode: ActuatorMode,
    stop_ramp: Option<StopTrajectory>,
    disable_since_s: Option<f64>,
    /// The actuator confirmed it is no longer enabled.
    disable_confirmed: bool,
    outcome: Option<SessionOutcome>,
}

impl ActuatorSession {
    /// A session for `plan`, in preflight with the setpoint at home.
    pub fn new(plan: MotionPlan) -> Self {
        let home = plan.home_mm();
        Self {
            plan,
            phase: RunPhase::Preflight,
            enabled_seen: false,
            setpoint_mm: home,
            mode: ActuatorMode::Position,
            stop_ramp: None,
            disable_since_s: None,
            disable_confirmed: false,
            outcome: None,
        }
    }

    /// The motion schedule the session runs.
    pub fn plan(&self) -> &MotionPlan {
        &self.plan
    }

    /// The phase the session is in (as of the last tick).
    pub fn phase(&self) -> RunPhase {
        self.phase
    }

    /// The setpoint last commanded, mm.
    pub fn setpoint_mm(&self) -> f64 {
        self.setpoint_mm
    }

    /// True once preflight time is over and the run loop must run the preflight checks.
    pub fn preflight_due(&self, now_s: f64) -> bool {
        self.phase == RunPhase::Preflight && now_s >= self.plan.times().enable_s
    }

    /// Preflight passed: enable the actuator.
    pub fn preflight_passed(&mut self) {
        if self.phase == RunPhase::Preflight {
            self.phase = RunPhase::Enable;
        }
    }

    /// Preflight failed: the actuator is never enabled.
    pub fn preflight_refused(&mut self, now_s: f64) {
        if self.phase == RunPhase::Preflight {
            self.outcome = Some(SessionOutcome::Refused);
            self.begin_disable(now_s);
        }
    }

    /// Whether the actuator is meant to be enabled and following the setpoint (the following
    /// error is checked only then).
    pub fn following(&self) -> bool {
        matches!(
            self.phase,
            RunPhase::RampToStart
                | RunPhase::PreRoll
                | RunPhase::Excitation
                | RunPhase::PostRoll
                | RunPhase::RampHome
                | RunPhase::StopRamp
        )
    }

    /// True when the session is over: nothing more to send.
    pub fn is_done(&self) -> bool {
        self.phase == RunPhase::Done
    }

    /// How the session ended or is ending: set when the disable begins (the schedule completed,
    /// preflight refused, the enable failed or a stop was taken); `None` before.
    pub fn outcome(&self) -> Option<&SessionOutcome> {
        self.outcome.as_ref()
    }

    /// Whether the actuator confirmed it is disabled (or faulted, which holds it) at the end.
    pub fn disable_confirmed(&self) -> bool {
        self.disable_confirmed
    }

    /// Cut the run short at `now_s`. A stop-run ramps home from the setpoint if the actuator was
    /// enabled, an e-stop holds at `hold_mm` (the measured position, if known). A later stop can
    /// only escalate (stop-run to e-stop), never soften.
    pub fn stop(&mut self, kind: StopKind, now_s: f64, hold_mm: Option<f64>) {
        let e_stopped = matches!(
            self.outcome,
            Some(SessionOutcome::Stopped {
                kind: StopKind::EStop,
                ..
            })
        );
        if self.phase == RunPhase::Done || e_stopped {
            return;
        }
        let already = matches!(self.outcome, Some(SessionOutcome::Stopped { .. }));
        if kind == StopKind::EStop {
            self.outcome = Some(SessionOutcome::Stopped { kind, at_s: now_s });
            self.mode = ActuatorMode::Hold;
            if let Some(h) = hold_mm {
                self.setpoint_mm = h;
            }
            self.stop_ramp = None;
            self.begin_disable(now_s);
            return;
        }
        if already || self.phase == RunPhase::StopRamp || self.phase == RunPhase::Disable {
            return;
        }
        if self.outcome.is_none() {
            self.outcome = Some(SessionOutcome::Stopped { kind, at_s: now_s });
        }
        if self.following() {
            // Moving on the plan's setpoint: brake it to rest first (see `stop`).
            let velocity_mps = match self.phase {
                RunPhase::RampToStart | RunPhase::Excitation | RunPhase::RampHome => {
                    self.plan.setpoint_velocity_mps(now_s)
                }
                _ => 0.0,
            };
            self.stop_ramp = Some(StopTrajectory::new(
                now_s,
                self.setpoint_mm,
                velocity_mps,
                self.plan.stop_deceleration_mps2(),
                self.plan.home_mm(),
                self.plan.ramp_velocity_mps(),
            ));
            self.phase = RunPhase::StopRamp;
        } else {
            self.begin_disable(now_s);
        }
    }

    fn begin_disable(&mut self, now_s: f64) {
        self.phase = RunPhase::Disable;
        self.disable_since_s = Some(now_s);
    }

    /// The command for the control tick at `now_s`, given the latest valid actuator status
    /// (with its receive time). Returns `None` once the session is done.
    pub fn tick(&mut self, now_s: f64, status: Option<(f64, &ActuatorStatus)>) -> Option<Command> {
        let enabled = |s: Option<(f64, &ActuatorStatus)>| {
            s.is_some_and(|(_, s)| s.state == ActuatorState::Enabled)
        };
        match self.phase {
            RunPhase::Preflight => {}
            RunPhase::Enable => {
                self.enabled_seen |= enabled(status);
                if now_s >= self.plan.times().ramp_to_start_s {
                    if self.enabled_seen {
                        self.phase = self.plan.phase_at(now_s);
                    } else {
                        let detail = match status {
                            Some((_, s)) => format!(
                                "the actuator did not report Enabled within {:.0} ms (it reports \
                                 {}, fault {})",
                                1000.0
                                    * (self.plan.times().ramp_to_start_s
                                        - self.plan.times().enable_s),
                                s.state.dbc_name(),
                                s.fault.dbc_name()
                            ),
                            None => "the actuator sent no status while being enabled".into(),
                        };
                        self.outcome = Some(SessionOutcome::EnableFailed { detail });
                        self.begin_disable(now_s);
                    }
                }
            }
            RunPhase::RampToStart
            | RunPhase::PreRoll
            | RunPhase::Excitation
            | RunPhase::PostRoll
            | RunPhase::RampHome => {
                self.phase = self.plan.phase_at(now_s);
                if self.phase == RunPhase::Disable {
                    self.outcome.get_or_insert(SessionOutcome::Completed);
                    self.setpoint_mm = self.plan.home_mm();
                    self.begin_disable(now_s);
                } else {
                    self.setpoint_mm = self.plan.setpoint_mm(now_s);
                }
            }
            RunPhase::StopRamp => {
                if let Some(stop) = self.stop_ramp {
                    self.setpoint_mm = stop.setpoint_mm(now_s);
                    if now_s >= stop.end_s() {
                        self.setpoint_mm = self.plan.home_mm();
                        self.begin_disable(now_s);
                    }
                }
            }
            RunPhase::Disable => {
                let since = self.disable_since_s.get_or_insert(now_s);
                let elapsed = now_s - *since;
                let confirmed =
                    status.is_some_and(|(t, s)| t >= *since && s.state != ActuatorState::Enabled);
                if confirmed && elapsed >= DISABLE_MIN_S {
                    self.disable_confirmed = true;
                    self.phase = RunPhase::Done;
                } else if elapsed >= DISABLE_TIMEOUT_S {
                    self.phase = RunPhase::Done;
                }
            }
            RunPhase::Done => {}
        }
        if self.phase == RunPhase::Done {
            return None;
        }
        let enable = matches!(
            self.phase,
            RunPhase::Enable
                | RunPhase::RampToStart
                | RunPhase::PreRoll
                | RunPhase::Excitation
                | RunPhase::PostRoll
                | RunPhase::RampHome
                | RunPhase::StopRamp
        );
        Some(Command {
            setpoint_mm: self.setpoint_mm,
            enable,
            mode: self.mode,
        })
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use rig_core::excitation::Signal;
    use rig_core::protocol::FaultCode;

    use super::super::plan::PhaseDurations;
    use super::*;

    struct Hold(f64);
    impl Signal for Hold {
        fn displacement_m(&self, _: f64) -> f64 {
            self.0
        }
        fn velocity_mps(&self, _: f64) -> f64 {
            0.0
        }
        fn acceleration_mps2(&self, _: f64) -> f64 {
            0.0
        }
        fn duration_s(&self) -> f64 {
            1.0
        }
    }

    fn session(offset_m: f64) -> ActuatorSession {
        ActuatorSession::new(MotionPlan::new(
            Arc::new(Hold(offset_m)),
            0.0,
            0.02,
            30.0,
            PhaseDurations {
                preflight_s: 0.1,
                enable_s: 0.1,
                pre_roll_s: 0.5,
                post_roll_s: 0.5,
            },
        ))
    }

    fn status(state: ActuatorState) -> ActuatorStatus {
        ActuatorStatus {
            measured_position_mm: 0.0,
            state,
            fault: FaultCode::None,
            alive_counter: 0,
        }
    }

    /// Runs the session at 1 kHz with an actuator that does what it is told.
    fn run(
        s: &mut ActuatorSession,
        until_s: f64,
        stop_at: Option<(f64, StopKind)>,
    ) -> Vec<(f64, Command)> {
        let mut out = Vec::new();
        let mut state = ActuatorState::Disabled;
        for i in 0..(until_s * 1000.0) as u64 {
            let t = i as f64 / 1000.0;
            if s.preflight_due(t) {
                s.preflight_passed();
            }
            if let Some((at, kind)) = stop_at
                && (t - at).abs() < 1e-9
            {
                s.stop(kind, t, Some(3.0));
            }
            let st = status(state);
            match s.tick(t, Some((t, &st))) {
                Some(c) => {
                    state = if c.enable {
                        ActuatorState::Enabled
                    } else {
                        ActuatorState::Disabled
                    };
                    out.push((t, c));
                }
                None => break,
            }
        }
        out
    }

    #[test]
    fn a_whole_run_enables_moves_and_disables() {
        let mut s = session(0.01);
        let cmds = run(&mut s, 10.0, None);
        assert!(s.is_done());
        assert_eq!(s.outcome(), Some(&SessionOutcome::Completed));
        assert!(s.disable_confirmed());
        assert!(!cmds.first().unwrap().1.enable);
        assert!(!cmds.last().unwrap().1.enable);
        let max = cmds
            .iter()
            .map(|(_, c)| c.setpoint_mm)
            .fold(f64::MIN, f64::max);
        assert!((max - 10.0).abs() < 1e-9, "{max}");
        assert_eq!(cmds.last().unwrap().1.setpoint_mm, 0.0);
    }

    #[test]
    fn a_stop_run_ramps_home_from_where_it_was() {
        let mut s = session(0.01);
        let t_stop = s.plan().times().excitation_s + 0.2;
        let t_stop = (t_stop * 1000.0).round() / 1000.0;
        let cmds = run(&mut s, 10.0, Some((t_stop, StopKind::StopRun)));
        assert!(matches!(
            s.outcome(),
            Some(SessionOutcome::Stopped {
                kind: StopKind::StopRun,
                ..
            })
        ));
        let after: Vec<_> = cmds.iter().filter(|(t, _)| *t >= t_stop).collect();
        // Monotonic ramp down to home, enabled until home, then disabled.
        for w in after.windows(2) {
            assert!(w[1].1.setpoint_mm <= w[0].1.setpoint_mm + 1e-12);
        }
        assert_eq!(after.last().unwrap().1.setpoint_mm, 0.0);
        assert!(!after.last().unwrap().1.enable);
        // The ramp of 10 mm at 0.02 m/s takes 0.785 s.
        let home_at = after.iter().find(|(_, c)| c.setpoint_mm == 0.0).unwrap().0;
        assert!((home_at - t_stop - 0.785).abs() < 0.002, "{home_at}");
    }

    #[test]
    fn an_e_stop_holds_and_disables_at_once() {
        let mut s = session(0.01);
        let t_stop = 0.5;
        let cmds = run(&mut s, 10.0, Some((t_stop, StopKind::EStop)));
        let after: Vec<_> = cmds.iter().filter(|(t, _)| *t >= t_stop).collect();
        assert!(after.iter().all(|(_, c)| !c.enable && c.setpoint_mm == 3.0));
        assert!(after.iter().all(|(_, c)| c.mode == ActuatorMode::Hold));
        // Stops can escalate but not soften.
        s.stop(StopKind::StopRun, 1.0, None);
        assert!(matches!(
            s.outcome(),
            Some(SessionOutcome::Stopped {
                kind: StopKind::EStop,
                ..
            })
        ));
    }

    #[test]
    fn an_actuator_that_never_enables_fails_the_enable() {
        let mut s = session(0.01);
        let st = status(ActuatorState::Disabled);
        let mut last = None;
        for i in 0..2000 {
            let t = i as f64 / 1000.0;
            if s.preflight_due(t) {
                s.preflight_passed();
            }
            last = s.tick(t, Some((t, &st)));
            if last.is_none() {
                break;
            }
        }
        assert!(last.is_none());
        match s.outcome() {
            Some(SessionOutcome::EnableFailed { detail }) => {
                assert!(detail.contains("did not report Enabled"), "{detail}")
            }
            other => panic!("{other:?}"),
        }
    }
}
