//! The actuator's tracking error over a run's excitation window: the position setpoint rigd sent
//! minus the position the servo controller measured, from the recording's `/actuator/command` and
//! `/actuator/status`. Pure functions, no I/O.
//!
//! At each status report (time t_k, measured m_k), the setpoint is the last command sent at or
//! before t_k: the controller holds the setpoint it last received, so this is the error it saw
//! (lag included, which is what an engineer reads as the servo's tracking). Reports before the
//! first command, and values that are not finite, are left out.

use rig_core::metrics::TimeWindow;
use serde::Serialize;

/// The tracking error of one run over its window.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Tracking {
    /// The status reports' times, s on the run time base.
    pub t_s: Vec<f64>,
    /// Setpoint - measured, m, at those times.
    pub error_m: Vec<f64>,
    /// RMS of the error over the window, m.
    pub rms_m: f64,
    /// Largest absolute error over the window, m.
    pub peak_m: f64,
}

/// The tracking error over `window` from the commands `(t_s, setpoint_m)` and the status reports
/// `(t_s, measured_m)`, each in time order; `None` when no status report in the window has a
/// setpoint before it.
pub fn tracking_error(
    commands: &[(f64, f64)],
    statuses: &[(f64, f64)],
    window: TimeWindow,
) -> Option<Tracking> {
    let mut next = 0;
    let mut setpoint = None;
    let (mut t_s, mut error_m) = (Vec::new(), Vec::new());
    for &(t, measured) in statuses {
        while next < commands.len() && commands[next].0 <= t {
            if commands[next].1.is_finite() {
                setpoint = Some(commands[next].1);
            }
            next += 1;
        }
        if t < window.start_s || t >= window.end_s || !measured.is_finite() {
            continue;
        }
        if let Some(sp) = setpoint {
            t_s.push(t);
            error_m.push(sp - measured);
        }
    }
    if error_m.is_empty() {
        return None;
    }
    let rms_m = rig_core::metrics::rms(&error_m);
    let peak_m = rig_core::metrics::peak_abs(&error_m);
    Some(Tracking {
        t_s,
        error_m,
        rms_m,
        peak_m,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_error_is_against_the_last_setpoint_sent_and_only_in_the_window() {
        // Setpoints 0, 1, 2, ... mm at t = 0, 1, 2, ... ms; the servo reports 0.3 ms after each
        // command a position that lags by one command (1 mm behind).
        let commands: Vec<(f64, f64)> = (0..100)
            .map(|i| (i as f64 * 1e-3, i as f64 * 1e-3))
            .collect();
        let statuses: Vec<(f64, f64)> = (0..100)
            .map(|i| (i as f64 * 1e-3 + 3e-4, (i as f64 - 1.0) * 1e-3))
            .collect();
        let window = TimeWindow {
            start_s: 0.010,
            end_s: 0.050,
        };
        let t = tracking_error(&commands, &statuses, window).unwrap();
        assert_eq!(t.t_s.len(), 40);
        assert!((t.t_s[0] - 0.0103).abs() < 1e-12);
        for e in &t.error_m {
            assert!((e - 1e-3).abs() < 1e-15, "{e}");
        }
        assert!((t.rms_m - 1e-3).abs() < 1e-15 && (t.peak_m - 1e-3).abs() < 1e-15);
    }

    #[test]
    fn reports_before_any_command_or_not_finite_are_left_out() {
        let commands = [(0.5, 0.002)];
        let statuses = [(0.2, 0.0), (0.6, f64::NAN), (0.7, 0.001)];
        let window = TimeWindow {
            start_s: 0.0,
            end_s: 1.0,
        };
        let t = tracking_error(&commands, &statuses, window).unwrap();
        assert_eq!(t.t_s, [0.7]);
        assert!((t.error_m[0] - 0.001).abs() < 1e-15);
        assert_eq!(tracking_error(&commands, &statuses[..1], window), None);
    }
}
