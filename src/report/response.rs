//! What a suspension engineer reads from sweeps and roads, from the recordings: per variant the
//! transmissibility (body over input, tire deflection over input) and the resonances read from
//! it, and for a road the input's spatial PSD and the ISO 8608 class it fits. Pure: from the
//! runs' series to plain data ([`Response`], [`RoadInput`]).
//!
//! The input is the actuator's displacement w as the sensors give it on the DAQ's time base:
//! w = x_s - (x_s - x_u) - (x_u - w), sensor 1 minus sensors 3 and 4 (docs/model.md's sensor
//! table), about its static level over the window. Body: sensor 1 (x_s); tire deflection: sensor 4
//! (x_u - w). Each run's spectra are Welch's over the window with segments of half the window
//! overlapping by half (three segments), so the resolution is 2 / window length; a variant's
//! transmissibility is H1 of the spectra averaged over all its repeats, and each repeat's own H1
//! is kept for the overlay. Resonances are read (`spectra::resonances`) only from bins whose
//! coherence is at least [`MIN_COHERENCE`]. Only the band the excitation drives is used: a road's
//! `[band_min, band_max] x speed`, a sweep's start to end frequency; outside it the input has no
//! power and H1 is noise over noise.

use rig_core::excitation::spectrum::welch_psd as spatial_psd;
use rig_core::excitation::{Band, RoadClass, fit_road};
use serde::Serialize;

use super::model::UsedRun;
use super::spectra::{Resonance, Spectra, resonances, welch_spectra};

/// Fewest samples a window must have for spectra (two segments of 32).
const MIN_WINDOW_SAMPLES: usize = 64;

/// Resonances are read only where the coherence is at least this: below it the output is mostly
/// what the input does not explain (sensor noise where the response is small, nonlinearity),
/// and the noise's ripples would pass for peaks.
pub const MIN_COHERENCE: f64 = 0.8;

/// |H| where the coherence is at least [`MIN_COHERENCE`], NaN elsewhere: what resonances are
/// read from.
fn trusted(magnitude: &[f64], coherence: &[f64]) -> Vec<f64> {
    magnitude
        .iter()
        .zip(coherence)
        .map(|(&m, &c)| if c >= MIN_COHERENCE { m } else { f64::NAN })
        .collect()
}

/// A magnitude curve on the response's frequencies.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Curve {
    /// |H1| at each frequency.
    pub magnitude: Vec<f64>,
    /// Coherence at each frequency (of the repeat-averaged spectra), 0 to 1.
    pub coherence: Vec<f64>,
    /// The resonances read from `magnitude` by the half-power method.
    pub resonances: Vec<Resonance>,
}

/// One repeat's transmissibility.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunResponse {
    /// Index into `Report::runs`.
    pub run: usize,
    /// |H1| of body over input (the curve's coherence is 1 for a single run's few segments and
    /// not kept).
    #[serde(skip)]
    pub body: Vec<f64>,
    /// |H1| of tire deflection over input.
    #[serde(skip)]
    pub tire: Vec<f64>,
    /// Resonances of `body`.
    pub body_resonances: Vec<Resonance>,
    /// Resonances of `tire`.
    pub tire_resonances: Vec<Resonance>,
}

/// One variant's transmissibility under one excitation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Response {
    /// The excitation's name.
    pub excitation: String,
    /// The variant's name.
    pub variant: String,
    /// The band the excitation drives, Hz (where the curves are).
    pub band_hz: (f64, f64),
    /// Frequency resolution, Hz.
    pub resolution_hz: f64,
    /// Segments averaged over all repeats.
    pub segments: usize,
    /// The curves' frequencies, Hz.
    pub frequencies_hz: Vec<f64>,
    /// Body (sensor 1) over input.
    pub body: Curve,
    /// Tire deflection (sensor 4) over input.
    pub tire: Curve,
    /// Each repeat's curves and resonances, in repeat order.
    pub runs: Vec<RunResponse>,
}

/// A road's input as driven: its spatial PSD and the ISO 8608 level it fits.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RoadInput {
    /// The excitation's name.
    pub excitation: String,
    /// The variant's name.
    pub variant: String,
    /// The class the excitation claims (its `class` parameter).
    pub claimed: Option<RoadClass>,
    /// The driving speed, m/s.
    pub speed_mps: f64,
    /// Per repeat (index into `Report::runs`): the fitted Gd(n0), m^3, and the class it is in.
    pub fits: Vec<(usize, f64, Option<RoadClass>)>,
    /// The best run's spatial PSD, for the plot: `(n cycles/m, Gd m^3)` inside the band.
    pub psd: Vec<(f64, f64)>,
    /// The fitted band, cycles/m.
    pub band: (f64, f64),
}

/// The band of input frequencies, Hz, that the run's excitation drives: a road's spatial band
/// times its speed, a sweep's start to end frequency; `None` for other kinds (a step, a sine).
pub fn input_band_hz(run: &UsedRun) -> Option<(f64, f64)> {
    let p = &run.metadata.excitation.parameters;
    let number = |key: &str| p.get(key).and_then(|v| v.parse::<f64>().ok());
    match run.excitation_kind.as_str() {
        "road" => {
            let v = number("spec.speed_mps")?;
            let lo =
                number("spec.band_min_cycles_per_m").unwrap_or(Band::ISO_8608.min_cycles_per_m);
            let hi =
                number("spec.band_max_cycles_per_m").unwrap_or(Band::ISO_8608.max_cycles_per_m);
            Some((lo * v, hi * v))
        }
        "sweep" => {
            let (a, b) = (
                number("spec.start_frequency_hz")?,
                number("spec.end_frequency_hz")?,
            );
            Some((a.min(b), a.max(b)))
        }
        _ => None,
    }
}

/// Input, body and tire deflection about their static levels over the window.
fn channels(run: &UsedRun) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let range = run.window_range();
    let s = &run.series;
    let l = &run.metrics.static_levels;
    let mut input = Vec::with_capacity(range.len());
    let mut body = Vec::with_capacity(range.len());
    let mut tire = Vec::with_capacity(range.len());
    for i in range {
        let xs = s.sprung_displacement_m[i] - l.sprung_displacement_m;
        let susp = s.suspension_deflection_m[i] - l.suspension_deflection_m;
        let t = s.tire_deflection_m[i] - l.tire_deflection_m;
        input.push(xs - susp - t);
        body.push(xs);
        tire.push(t);
    }
    (input, body, tire)
}

/// The transmissibility of one variant's runs (`indices` into `runs`) under an excitation with
/// input band `band_hz`; `None` when no run has a window long enough.
pub fn response(
    excitation: &str,
    variant: &str,
    runs: &[UsedRun],
    indices: &[usize],
    band_hz: (f64, f64),
) -> Option<Response> {
    let mut spectra = Vec::new();
    let mut kept = Vec::new();
    for &i in indices {
        let run = &runs[i];
        let (input, body, tire) = channels(run);
        if input.len() < MIN_WINDOW_SAMPLES {
            continue;
        }
        if let Ok(s) = welch_spectra(
            &input,
            &[&body, &tire],
            run.series.sample_rate_hz,
            input.len() / 2,
        ) {
            spectra.push(s);
            kept.push(i);
        }
    }
    // Runs of one variant share a window length and rate; one that does not is left out of the
    // average (and of the overlay) rather than stopping the plot.
    let grid = spectra.first()?.frequencies_hz.clone();
    let (spectra, kept): (Vec<Spectra>, Vec<usize>) = spectra
        .into_iter()
        .zip(kept)
        .filter(|(s, _)| s.frequencies_hz == grid)
        .unzip();
    let average = Spectra::average(&spectra).ok().flatten()?;
    let (lo, hi) = band_hz;
    let bins: Vec<usize> = (0..grid.len())
        .filter(|&k| grid[k] >= lo && grid[k] <= hi && grid[k] > 0.0)
        .collect();
    if bins.len() < 3 {
        return None;
    }
    let pick = |v: &[f64]| -> Vec<f64> { bins.iter().map(|&k| v[k]).collect() };
    let magnitude = |s: &Spectra, out: usize| -> Vec<f64> {
        pick(&s.h1(out).iter().map(|h| h.norm()).collect::<Vec<_>>())
    };
    let frequencies_hz = pick(&grid);
    let read = |s: &Spectra, out: usize| -> (Vec<f64>, Vec<f64>, Vec<Resonance>) {
        let m = magnitude(s, out);
        let c = pick(&s.coherence(out));
        let r = resonances(&frequencies_hz, &trusted(&m, &c), lo, hi);
        (m, c, r)
    };
    let curve = |out: usize| {
        let (magnitude, coherence, resonances) = read(&average, out);
        Curve {
            magnitude,
            coherence,
            resonances,
        }
    };
    let per_run = spectra
        .iter()
        .zip(&kept)
        .map(|(s, &run)| {
            let ((body, _, body_resonances), (tire, _, tire_resonances)) = (read(s, 0), read(s, 1));
            RunResponse {
                run,
                body_resonances,
                tire_resonances,
                body,
                tire,
            }
        })
        .collect();
    Some(Response {
        excitation: excitation.to_string(),
        variant: variant.to_string(),
        band_hz,
        resolution_hz: average.resolution_hz,
        segments: average.segments,
        body: curve(0),
        tire: curve(1),
        frequencies_hz,
        runs: per_run,
    })
}

/// The road input of one variant's runs: each repeat's fitted ISO 8608 level and the `best`
/// run's spatial PSD. `None` when the runs do not say their speed or none can be fitted.
pub fn road_input(
    excitation: &str,
    variant: &str,
    runs: &[UsedRun],
    indices: &[usize],
    best: usize,
) -> Option<RoadInput> {
    let first = &runs[*indices.first()?];
    let p = &first.metadata.excitation.parameters;
    let number = |key: &str| p.get(key).and_then(|v| v.parse::<f64>().ok());
    let speed_mps = number("spec.speed_mps").filter(|v| *v > 0.0)?;
    let band = Band {
        min_cycles_per_m: number("spec.band_min_cycles_per_m")
            .unwrap_or(Band::ISO_8608.min_cycles_per_m),
        max_cycles_per_m: number("spec.band_max_cycles_per_m")
            .unwrap_or(Band::ISO_8608.max_cycles_per_m),
    };
    let claimed = p
        .get("spec.class")
        .and_then(|c| RoadClass::ALL.into_iter().find(|k| k.to_string() == *c));
    let profile = |run: &UsedRun| {
        // w(t) is the profile under the wheel at x = v t: sampled every v / f_s metres.
        (channels(run).0, speed_mps / run.series.sample_rate_hz)
    };
    let fits: Vec<(usize, f64, Option<RoadClass>)> = indices
        .iter()
        .filter_map(|&i| {
            let (w, spacing_m) = profile(&runs[i]);
            fit_road(&w, spacing_m, band)
                .ok()
                .map(|f| (i, f.gd_n0_m3, f.class))
        })
        .collect();
    if fits.is_empty() {
        return None;
    }
    let (w, spacing_m) = profile(&runs[best]);
    let psd = spatial_psd(&w, spacing_m, (w.len() / 2).max(8))
        .map(|psd| {
            (0..psd.density.len())
                .map(|k| (psd.frequency(k), psd.density[k]))
                .filter(|&(n, _)| n >= band.min_cycles_per_m && n <= band.max_cycles_per_m)
                .collect()
        })
        .unwrap_or_default();
    Some(RoadInput {
        excitation: excitation.to_string(),
        variant: variant.to_string(),
        claimed,
        speed_mps,
        fits,
        psd,
        band: (band.min_cycles_per_m, band.max_cycles_per_m),
    })
}
