//! The motion schedule of one run, fixed before it starts, and the setpoint it gives at any
//! elapsed time: a pure function of time, so a late control tick sends the setpoint for the time
//! it actually runs at.
//!
//! ```text
//! preflight | enable | ramp to start | pre-roll | excitation | post-roll | ramp home | disable
//! ```
//!
//! The ramps are raised cosines, `x = a + (b - a) (1 - cos(pi s)) / 2`, `s = (t - t0) / T`, that
//! start and end at rest; their peak velocity `pi |b - a| / (2 T)` is the rig's ramp velocity,
//! so `T = pi |b - a| / (2 v_ramp)`. The excitation's displacement is relative to home.
//! Fixing every phase's time up front puts the excitation window in the recording's metadata
//! before the first sample, and makes every run of a campaign share one time base.

use std::sync::Arc;

use rig_core::excitation::Signal;

/// The phases of a run, in order, then the stop-run ramp.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum RunPhase {
    /// Listening to the bus before the preflight checks; the actuator is disabled, holding home.
    Preflight,
    /// Enabling the actuator at home, until it reports Enabled or the enable time is up.
    Enable,
    /// Raised-cosine ramp from home to the excitation's start position.
    RampToStart,
    /// Rest at the start position: the static level the metrics are taken against.
    PreRoll,
    /// The excitation signal itself.
    Excitation,
    /// Rest after the excitation, for the response to settle.
    PostRoll,
    /// Raised-cosine ramp from the excitation's end position back home.
    RampHome,
    /// Disable commands until the actuator reports it is no longer enabled, or the timeout passes.
    Disable,
    /// The session is over: no more commands are sent.
    Done,
    /// A stop-run: a ramp home from wherever the setpoint was.
    StopRamp,
}

impl RunPhase {
    /// The phase's kebab-case name (`ramp-to-start`), as serialised and in the recording's events.
    pub fn as_str(self) -> &'static str {
        match self {
            RunPhase::Preflight => "preflight",
            RunPhase::Enable => "enable",
            RunPhase::RampToStart => "ramp-to-start",
            RunPhase::PreRoll => "pre-roll",
            RunPhase::Excitation => "excitation",
            RunPhase::PostRoll => "post-roll",
            RunPhase::RampHome => "ramp-home",
            RunPhase::Disable => "disable",
            RunPhase::Done => "done",
            RunPhase::StopRamp => "stop-ramp",
        }
    }
}

/// When each phase starts, on the run time base (s since the run started).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlanTimes {
    /// Enable starts (preflight ends), s.
    pub enable_s: f64,
    /// The ramp to the start position starts (the enable time is over), s.
    pub ramp_to_start_s: f64,
    /// The pre-roll starts (the ramp to start has ended), s.
    pub pre_roll_s: f64,
    /// The excitation starts, s: the start of the excitation window in the metadata.
    pub excitation_s: f64,
    /// The post-roll starts (the excitation has ended), s.
    pub post_roll_s: f64,
    /// The ramp home starts, s.
    pub ramp_home_s: f64,
    /// Disable starts (the ramp home has ended), s.
    pub disable_s: f64,
}

/// The schedule and the setpoints of one run.
#[derive(Clone)]
pub struct MotionPlan {
    signal: Arc<dyn Signal>,
    home_mm: f64,
    start_mm: f64,
    end_mm: f64,
    ramp_velocity_mps: f64,
    /// A stop-run brakes the setpoint at this rate (the actuator's rated acceleration).
    stop_deceleration_mps2: f64,
    times: PlanTimes,
}

impl std::fmt::Debug for MotionPlan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MotionPlan")
            .field("home_mm", &self.home_mm)
            .field("start_mm", &self.start_mm)
            .field("end_mm", &self.end_mm)
            .field("times", &self.times)
            .finish()
    }
}

/// How long each fixed phase lasts, s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseDurations {
    /// Listening to the bus before the preflight checks (at least a heartbeat timeout).
    pub preflight_s: f64,
    /// Time the actuator has to report Enabled.
    pub enable_s: f64,
    /// Rest at the start position before the excitation: the static level for the metrics.
    pub pre_roll_s: f64,
    /// Rest after the excitation, for the response to settle.
    pub post_roll_s: f64,
}

/// Duration of a raised-cosine ramp over `distance_m` peaking at `velocity_mps`.
pub fn ramp_duration_s(distance_m: f64, velocity_mps: f64) -> f64 {
    if distance_m.abs() < 1e-9 || velocity_mps.is_nan() || velocity_mps <= 0.0 {
        0.0
    } else {
        std::f64::consts::PI * distance_m.abs() / (2.0 * velocity_mps)
    }
}

/// The raised-cosine ramp from `from` to `to` over `[t0_s, t0_s + duration_s]`, at `t_s`.
pub fn raised_cosine_ramp(from: f64, to: f64, t0_s: f64, duration_s: f64, t_s: f64) -> f64 {
    if duration_s <= 0.0 || t_s >= t0_s + duration_s {
        return to;
    }
    if t_s <= t0_s {
        return from;
    }
    let s = (t_s - t0_s) / duration_s;
    from + (to - from) * 0.5 * (1.0 - (std::f64::consts::PI * s).cos())
}

impl MotionPlan {
    /// The schedule for `signal` (displacement from home, m) on an actuator whose home is at
    /// `home_mm`, ramping at `ramp_velocity_mps`; a stop-run brakes at `stop_deceleration_mps2`.
    pub fn new(
        signal: Arc<dyn Signal>,
        home_mm: f64,
        ramp_velocity_mps: f64,
        stop_deceleration_mps2: f64,
        durations: PhaseDurations,
    ) -> Self {
        let start_mm = home_mm + 1000.0 * signal.displacement_m(0.0);
        let end_mm = home_mm + 1000.0 * signal.displacement_m(signal.duration_s());
        let ramp1 = ramp_duration_s((start_mm - home_mm) / 1000.0, ramp_velocity_mps);
        let ramp2 = ramp_duration_s((end_mm - home_mm) / 1000.0, ramp_velocity_mps);
        let enable_s = durations.preflight_s;
        let ramp_to_start_s = enable_s + durations.enable_s;
        let pre_roll_s = ramp_to_start_s + ramp1;
        let excitation_s = pre_roll_s + durations.pre_roll_s;
        let post_roll_s = excitation_s + signal.duration_s();
        let ramp_home_s = post_roll_s + durations.post_roll_s;
        let disable_s = ramp_home_s + ramp2;
        Self {
            signal,
            home_mm,
            start_mm,
            end_mm,
            ramp_velocity_mps,
            stop_deceleration_mps2,
            times: PlanTimes {
                enable_s,
                ramp_to_start_s,
                pre_roll_s,
                excitation_s,
                post_roll_s,
                ramp_home_s,
                disable_s,
            },
        }
    }

    /// When each phase starts, on the run time base.
    pub fn times(&self) -> &PlanTimes {
        &self.times
    }

    /// The actuator's home position, mm: where a run starts and ends.
    pub fn home_mm(&self) -> f64 {
        self.home_mm
    }

    /// The ramps' peak velocity, m/s (the rig's ramp velocity).
    pub fn ramp_velocity_mps(&self) -> f64 {
        self.ramp_velocity_mps
    }

    /// The deceleration a stop-run brakes the setpoint at, m/s^2 (the actuator's rated acceleration).
    pub fn stop_deceleration_mps2(&self) -> f64 {
        self.stop_deceleration_mps2
    }

    /// The excitation's length, s.
    pub fn excitation_duration_s(&self) -> f64 {
        self.signal.duration_s()
    }

    /// The phase the schedule is in at `t_s` (from preflight to done).
    pub fn phase_at(&self, t_s: f64) -> RunPhase {
        let t = &self.times;
        // Each phase with the time it ends, in schedule order; past the last, Disable.
        let ends = [
            (RunPhase::Preflight, t.enable_s),
            (RunPhase::Enable, t.ramp_to_start_s),
            (RunPhase::RampToStart, t.pre_roll_s),
            (RunPhase::PreRoll, t.excitation_s),
            (RunPhase::Excitation, t.post_roll_s),
            (RunPhase::PostRoll, t.ramp_home_s),
            (RunPhase::RampHome, t.disable_s),
        ];
        ends.into_iter()
            .find(|&(_, end_s)| t_s < end_s)
            .map_or(RunPhase::Disable, |(phase, _)| phase)
    }

    /// The raised-cosine ramp the schedule makes in `phase`, if it makes one there: home to the
    /// start position before the pre-roll, the end position home after the post-roll.
    fn ramp(&self, phase: RunPhase) -> Option<Ramp> {
        let t = &self.times;
        let (from_mm, to_mm, t0_s, end_s) = match phase {
            RunPhase::RampToStart => (self.home_mm, self.start_mm, t.ramp_to_start_s, t.pre_roll_s),
            RunPhase::RampHome => (self.end_mm, self.home_mm, t.ramp_home_s, t.disable_s),
            _ => return None,
        };
        Some(Ramp {
            from_mm,
            to_mm,
            t0_s,
            duration_s: end_s - t0_s,
        })
    }

    /// The scheduled setpoint at `t_s`, mm.
    pub fn setpoint_mm(&self, t_s: f64) -> f64 {
        let phase = self.phase_at(t_s);
        if let Some(ramp) = self.ramp(phase) {
            return ramp.position_mm(t_s);
        }
        let excitation_s = self.times.excitation_s;
        match phase {
            RunPhase::PreRoll => self.start_mm,
            RunPhase::Excitation => {
                self.home_mm + 1000.0 * self.signal.displacement_m(t_s - excitation_s)
            }
            RunPhase::PostRoll => self.end_mm,
            _ => self.home_mm,
        }
    }

    /// The scheduled setpoint's velocity at `t_s`, m/s.
    pub fn setpoint_velocity_mps(&self, t_s: f64) -> f64 {
        let phase = self.phase_at(t_s);
        if let Some(ramp) = self.ramp(phase) {
            return ramp.velocity_mps(t_s);
        }
        match phase {
            RunPhase::Excitation => self.signal.velocity_mps(t_s - self.times.excitation_s),
            _ => 0.0,
        }
    }
}

/// A raised-cosine ramp of the schedule: from `from_mm` to `to_mm` over
/// `[t0_s, t0_s + duration_s]`.
#[derive(Debug, Clone, Copy)]
struct Ramp {
    from_mm: f64,
    to_mm: f64,
    t0_s: f64,
    duration_s: f64,
}

impl Ramp {
    /// The position at `t_s`, mm.
    fn position_mm(&self, t_s: f64) -> f64 {
        raised_cosine_ramp(self.from_mm, self.to_mm, self.t0_s, self.duration_s, t_s)
    }

    /// The velocity at `t_s`, m/s: the raised cosine's derivative, 0 outside the ramp.
    fn velocity_mps(&self, t_s: f64) -> f64 {
        if self.duration_s <= 0.0 {
            return 0.0;
        }
        let s = ((t_s - self.t0_s) / self.duration_s).clamp(0.0, 1.0);
        let pi = std::f64::consts::PI;
        (self.to_mm - self.from_mm) / 1000.0 * 0.5 * pi / self.duration_s * (pi * s).sin()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Displacement `0.01 + 0.02 t` over 2 s: starts and ends off home.
    struct Line;
    impl Signal for Line {
        fn displacement_m(&self, t_s: f64) -> f64 {
            0.01 + 0.02 * t_s.clamp(0.0, 2.0)
        }
        fn velocity_mps(&self, _: f64) -> f64 {
            0.02
        }
        fn acceleration_mps2(&self, _: f64) -> f64 {
            0.0
        }
        fn duration_s(&self) -> f64 {
            2.0
        }
    }

    fn plan() -> MotionPlan {
        MotionPlan::new(
            Arc::new(Line),
            5.0,
            0.02,
            30.0,
            PhaseDurations {
                preflight_s: 0.4,
                enable_s: 0.2,
                pre_roll_s: 1.0,
                post_roll_s: 2.0,
            },
        )
    }

    #[test]
    fn schedule_follows_the_ramp_velocity_and_the_durations() {
        let p = plan();
        let t = p.times();
        // 10 mm at a 0.02 m/s raised-cosine peak: pi * 0.01 / 0.04 = 0.785 s.
        let ramp1 = std::f64::consts::PI * 0.01 / (2.0 * 0.02);
        assert!((t.pre_roll_s - t.ramp_to_start_s - ramp1).abs() < 1e-12);
        assert!((t.ramp_to_start_s - 0.6).abs() < 1e-12);
        assert!((t.excitation_s - t.pre_roll_s - 1.0).abs() < 1e-12);
        assert!((t.post_roll_s - t.excitation_s - 2.0).abs() < 1e-12);
        // 50 mm home: 3.93 s.
        let ramp2 = std::f64::consts::PI * 0.05 / (2.0 * 0.02);
        assert!((t.disable_s - t.ramp_home_s - ramp2).abs() < 1e-12);
    }

    #[test]
    fn setpoint_is_continuous_and_follows_the_signal() {
        let p = plan();
        let t = *p.times();
        assert_eq!(p.setpoint_mm(0.0), 5.0);
        assert_eq!(p.setpoint_mm(t.pre_roll_s), 15.0);
        assert!((p.setpoint_mm(t.excitation_s + 1.0) - (5.0 + 30.0)).abs() < 1e-9);
        assert!((p.setpoint_mm(t.post_roll_s + 0.5) - 55.0).abs() < 1e-9);
        assert_eq!(p.setpoint_mm(t.disable_s + 1.0), 5.0);
        // Half way through a ramp: half way between its ends.
        let mid = 0.5 * (t.ramp_to_start_s + t.pre_roll_s);
        assert!((p.setpoint_mm(mid) - 10.0).abs() < 1e-9);
        // No jumps at 1 kHz anywhere: the ramp peaks at 0.02 mm per ms, the signal at 0.02 too.
        let mut last = p.setpoint_mm(0.0);
        for i in 1..(t.disable_s * 1000.0) as usize + 100 {
            let x = p.setpoint_mm(i as f64 / 1000.0);
            assert!((x - last).abs() < 0.0201, "jump at {i} ms: {last} -> {x}");
            last = x;
        }
    }

    #[test]
    fn ramp_peak_velocity_is_the_ramp_velocity() {
        let d = ramp_duration_s(0.05, 0.02);
        let dt = 1e-6;
        let v = (raised_cosine_ramp(0.0, 0.05, 0.0, d, d / 2.0 + dt)
            - raised_cosine_ramp(0.0, 0.05, 0.0, d, d / 2.0 - dt))
            / (2.0 * dt);
        assert!((v - 0.02).abs() < 1e-6, "{v}");
    }
}
