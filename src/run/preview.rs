//! The run's metrics computed at the end from the samples it acquired, with the same function
//! and parameters the report uses on the recording: a preview the operator sees at once, and the
//! campaign can cross-check against the report.

use rig_core::metrics::{
    RunMetrics, RunParams, RunSeries, StaticReference, TimeWindow, run_metrics,
};

use crate::acquire::Sample;

/// What the preview needs besides the samples.
#[derive(Debug, Clone, Copy)]
pub struct PreviewParams {
    pub sample_rate_hz: f64,
    pub window: TimeWindow,
    pub pre_roll_s: f64,
    pub tire_stiffness_n_per_m: f64,
    pub static_tire_load_n: f64,
}

/// The metrics over the window, or why there are none: the samples from the pre-roll to the
/// window's end must be contiguous (no gap, no partial or invalid sample).
pub fn preview(samples: &[Sample], p: &PreviewParams) -> Result<RunMetrics, String> {
    let from_s = p.window.start_s - p.pre_roll_s;
    // Sample times sit on the DAQ's grid, the window on the host's: take from the last sample
    // at or before the pre-roll's start to one sample past the window's end.
    let period = 1.0 / p.sample_rate_hz;
    let first = samples
        .iter()
        .rposition(|s| s.t_s <= from_s)
        .ok_or("no sample before the pre-roll")?;
    let mut series = RunSeries {
        sample_rate_hz: p.sample_rate_hz,
        t0_s: samples[first].t_s,
        sprung_displacement_m: Vec::new(),
        body_acceleration_mps2: Vec::new(),
        suspension_deflection_m: Vec::new(),
        tire_deflection_m: Vec::new(),
    };
    let mut last_counter = None;
    for s in &samples[first..] {
        if s.t_s >= p.window.end_s + period {
            break;
        }
        if let Some(c) = last_counter
            && s.counter != c + 1
        {
            return Err(format!(
                "samples {}..{} are missing (at {:.3} s)",
                c + 1,
                s.counter,
                s.t_s
            ));
        }
        last_counter = Some(s.counter);
        let v = |i: usize| {
            s.values[i]
                .filter(|v| s.valid[i] && v.is_finite())
                .ok_or_else(|| {
                    format!(
                        "sample {} (at {:.3} s) is incomplete or invalid",
                        s.counter, s.t_s
                    )
                })
        };
        series.sprung_displacement_m.push(v(0)?);
        series.body_acceleration_mps2.push(v(1)?);
        series.suspension_deflection_m.push(v(2)?);
        series.tire_deflection_m.push(v(3)?);
    }
    let params = RunParams {
        window: p.window,
        reference: StaticReference::PreRoll {
            duration_s: p.pre_roll_s,
        },
        tire_stiffness_n_per_m: p.tire_stiffness_n_per_m,
        static_tire_load_n: p.static_tire_load_n,
        step: None,
    };
    run_metrics(&series, &params).map_err(|e| e.to_string())
}
