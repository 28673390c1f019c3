//! Control-tick timing: how late each tick ran against its schedule (jitter), how many were
//! late by a whole period or more (the next tick was already due: a command period was lost),
//! and the figures over a window for `/diagnostics`. tokio's timer has a 1 ms resolution, so in
//! real time at 1 kHz a jitter below one period is the normal case, not a late tick.

/// Jitter of the ticks since the window started.
#[derive(Debug, Clone, Default)]
pub struct TickWindow {
    jitter_us: Vec<f64>,
}

/// Figures of one window.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct TickFigures {
    /// Ticks in the window.
    pub ticks: u64,
    /// Mean jitter (lateness against schedule, never negative), µs.
    pub mean_us: f64,
    /// 99th-percentile jitter (nearest rank), µs.
    pub p99_us: f64,
    /// Largest jitter, µs.
    pub max_us: f64,
}

impl TickWindow {
    fn figures(&mut self) -> TickFigures {
        let n = self.jitter_us.len();
        if n == 0 {
            return TickFigures::default();
        }
        self.jitter_us.sort_by(f64::total_cmp);
        // Nearest-rank percentile.
        let rank = ((0.99 * n as f64).ceil() as usize).clamp(1, n);
        TickFigures {
            ticks: n as u64,
            mean_us: self.jitter_us.iter().sum::<f64>() / n as f64,
            p99_us: self.jitter_us[rank - 1],
            max_us: self.jitter_us[n - 1],
        }
    }
}

/// Tick timing over the whole run and the current window.
#[derive(Debug, Clone)]
pub struct TickStats {
    period_s: f64,
    window: TickWindow,
    /// Ticks since the run started.
    pub ticks: u64,
    /// Ticks that ran a whole period late or more.
    pub late_ticks: u64,
    /// Largest jitter since the run started, µs.
    pub max_jitter_us: f64,
}

impl TickStats {
    /// Stats for a control loop ticking at `rate_hz` (Hz): one period, `1 / rate_hz`, is the
    /// lateness that makes a tick late.
    pub fn new(rate_hz: f64) -> Self {
        Self {
            period_s: 1.0 / rate_hz,
            window: TickWindow::default(),
            ticks: 0,
            late_ticks: 0,
            max_jitter_us: 0.0,
        }
    }

    /// A tick scheduled at `scheduled_s` ran at `actual_s` (run time base).
    pub fn record(&mut self, scheduled_s: f64, actual_s: f64) {
        let jitter_us = ((actual_s - scheduled_s) * 1e6).max(0.0);
        self.ticks += 1;
        if actual_s - scheduled_s >= self.period_s {
            self.late_ticks += 1;
        }
        self.max_jitter_us = self.max_jitter_us.max(jitter_us);
        self.window.jitter_us.push(jitter_us);
    }

    /// The current window's figures; starts a new window.
    pub fn take_window(&mut self) -> TickFigures {
        let f = self.window.figures();
        self.window.jitter_us.clear();
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jitter_figures_and_late_ticks() {
        let mut s = TickStats::new(1000.0);
        for i in 0..100 {
            let t = i as f64 * 1e-3;
            // One tick in a hundred 1.2 ms late, one 0.8 ms, the rest 10 us late.
            let late = match i {
                50 => 1200e-6,
                60 => 800e-6,
                _ => 10e-6,
            };
            s.record(t, t + late);
        }
        assert_eq!(s.late_ticks, 1);
        let f = s.take_window();
        assert_eq!(f.ticks, 100);
        assert!((f.max_us - 1200.0).abs() < 1e-6);
        // Nearest rank 99 of 100 sorted: the 0.8 ms tick.
        assert!((f.p99_us - 800.0).abs() < 1e-6, "{}", f.p99_us);
        assert!((f.mean_us - (98.0 * 10.0 + 800.0 + 1200.0) / 100.0).abs() < 1e-6);
        assert_eq!(s.take_window().ticks, 0);
    }
}
