//! Frequency-domain estimates from a run's series, for the transmissibility plots: Welch-averaged
//! auto and cross spectra, the H1 estimate of a frequency response and its coherence, and the
//! resonances (frequency, damping ratio) read from a magnitude curve by the half-power method.
//! Pure functions, no I/O.
//!
//! Spectra ([`welch_spectra`]): segments of `segment_len` samples overlapping by half, each with
//! its mean removed and a periodic Hann window applied; one-sided densities
//! P_xy = c conj(X) Y / (f_s sum w^2), c = 2 except at DC and Nyquist, averaged over the segments:
//! the conventions of `scipy.signal.csd` and `scipy.signal.welch` with `window="hann"`,
//! `noverlap = segment_len // 2`, `detrend="constant"`, `scaling="density"`, and of
//! `rig_core::metrics::welch_psd` (the unit tests check the auto spectrum against it to 1e-12;
//! `tests/report_python.rs` checks both against scipy on a recording).
//!
//! H1 = P_xy / P_xx (input x, output y): unbiased by noise on the output, the usual estimator for
//! a bench whose input is measured well. Coherence gamma^2 = |P_xy|^2 / (P_xx P_yy) says where it
//! can be trusted (1 for a noise-free linear path; it is 1 by construction for a single segment,
//! which is why spectra are averaged over several).
//!
//! Half-power ([`resonances`]): each local maximum of |H| that falls below |H|max / sqrt 2 on at
//! least one side, and on the other side either does too or stays below the maximum up to the
//! band's end, is a resonance (a bump on a higher peak's flank is not). Its frequency is the
//! vertex of the parabola through the peak bin and its neighbours; the half-power frequencies
//! f1 < fn < f2 are where |H| crosses |H|max / sqrt 2, linearly interpolated between bins, and
//! zeta = (f2 - f1) / (2 fn). That is the damping ratio to first order in zeta (error about
//! zeta^2 for a single mode); a peak whose half-power band spans fewer than [`MIN_BINS_ACROSS`]
//! bins is not reported (unresolved, or a ripple of the estimate's noise). Where |H| does not fall to |H|max / sqrt 2 on the low side (a
//! transmissibility starts at 1, so a heavily damped body mode has no lower half-power point),
//! the one-sided estimate zeta = (f2 - fn) / fn is given and flagged as such.

use realfft::RealFftPlanner;
use realfft::num_complex::Complex;
use serde::Serialize;

/// Auto and cross spectra of one input and several outputs over the same segments.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectra {
    /// Bin frequencies, 0 to f_s / 2, Hz.
    pub frequencies_hz: Vec<f64>,
    /// Bin spacing, Hz.
    pub resolution_hz: f64,
    /// Segments averaged.
    pub segments: usize,
    /// P_xx of the input, unit^2 / Hz.
    pub input: Vec<f64>,
    /// Per output: its P_yy and its P_xy with the input.
    pub outputs: Vec<OutputSpectra>,
}

/// One output's spectra.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputSpectra {
    /// P_yy, unit^2 / Hz.
    pub auto: Vec<f64>,
    /// P_xy = conj(X) Y, (input unit)(output unit) / Hz.
    pub cross: Vec<Complex<f64>>,
}

/// Why spectra cannot be estimated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpectraError {
    /// Fewer samples than one segment, or a segment of fewer than 4 samples.
    #[error("{samples} samples cannot hold a segment of {segment_len} (at least 4)")]
    TooShort {
        /// Samples given.
        samples: usize,
        /// Segment length asked for.
        segment_len: usize,
    },
    /// An output does not have the input's length.
    #[error("output {index} has {got} samples, the input {expected}")]
    LengthMismatch {
        /// Which output.
        index: usize,
        /// Its length.
        got: usize,
        /// The input's length.
        expected: usize,
    },
    /// A sample is NaN or infinite.
    #[error("a sample is not a finite number")]
    NotFinite,
    /// The sample rate is not a positive number.
    #[error("sample rate {0} Hz is not a positive number")]
    SampleRate(f64),
    /// Two spectra on different grids cannot be averaged.
    #[error("spectra on different frequency grids cannot be averaged")]
    GridMismatch,
}

/// The Welch spectra of `input` and each of `outputs` (all the same length) at `sample_rate_hz`
/// with segments of `segment_len` samples (see the module doc). Samples after the last whole
/// segment are not used.
pub fn welch_spectra(
    input: &[f64],
    outputs: &[&[f64]],
    sample_rate_hz: f64,
    segment_len: usize,
) -> Result<Spectra, SpectraError> {
    if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
        return Err(SpectraError::SampleRate(sample_rate_hz));
    }
    let n = segment_len;
    if n < 4 || input.len() < n {
        return Err(SpectraError::TooShort {
            samples: input.len(),
            segment_len: n,
        });
    }
    for (index, y) in outputs.iter().enumerate() {
        if y.len() != input.len() {
            return Err(SpectraError::LengthMismatch {
                index,
                got: y.len(),
                expected: input.len(),
            });
        }
    }
    if !input
        .iter()
        .chain(outputs.iter().flat_map(|y| y.iter()))
        .all(|v| v.is_finite())
    {
        return Err(SpectraError::NotFinite);
    }

    let window: Vec<f64> = (0..n)
        .map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / n as f64).cos())
        .collect();
    let window_power: f64 = window.iter().map(|w| w * w).sum();
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
    let mut buffer = fft.make_input_vec();
    let bins = n / 2 + 1;
    let transform = |segment: &[f64], buffer: &mut Vec<f64>| -> Vec<Complex<f64>> {
        let m = segment.iter().sum::<f64>() / n as f64;
        for ((b, &v), &w) in buffer.iter_mut().zip(segment).zip(&window) {
            *b = (v - m) * w;
        }
        let mut spectrum = fft.make_output_vec();
        fft.process(buffer, &mut spectrum)
            .expect("buffers come from the plan, so their lengths match");
        spectrum
    };

    let hop = n - n / 2;
    let segments = (input.len() - n) / hop + 1;
    let mut input_psd = vec![0.0; bins];
    let mut outs: Vec<OutputSpectra> = outputs
        .iter()
        .map(|_| OutputSpectra {
            auto: vec![0.0; bins],
            cross: vec![Complex::new(0.0, 0.0); bins],
        })
        .collect();
    for s in 0..segments {
        let range = s * hop..s * hop + n;
        let x = transform(&input[range.clone()], &mut buffer);
        for (p, c) in input_psd.iter_mut().zip(&x) {
            *p += c.norm_sqr();
        }
        for (out, y) in outs.iter_mut().zip(outputs) {
            let y = transform(&y[range.clone()], &mut buffer);
            for k in 0..bins {
                out.auto[k] += y[k].norm_sqr();
                out.cross[k] += x[k].conj() * y[k];
            }
        }
    }
    let scale = 1.0 / (sample_rate_hz * window_power * segments as f64);
    let factor = |k: usize| {
        // One-sided: the negative frequencies folded onto the positive ones; DC and (for even n)
        // Nyquist have no mirror image.
        if k == 0 || (n.is_multiple_of(2) && k == bins - 1) {
            scale
        } else {
            2.0 * scale
        }
    };
    for (k, p) in input_psd.iter_mut().enumerate() {
        *p *= factor(k);
    }
    for out in &mut outs {
        for (k, (a, c)) in out.auto.iter_mut().zip(&mut out.cross).enumerate() {
            *a *= factor(k);
            *c *= factor(k);
        }
    }
    let resolution_hz = sample_rate_hz / n as f64;
    Ok(Spectra {
        frequencies_hz: (0..bins).map(|k| k as f64 * resolution_hz).collect(),
        resolution_hz,
        segments,
        input: input_psd,
        outputs: outs,
    })
}

impl Spectra {
    /// The average of several runs' spectra on the same grid, weighted by their segments (as if
    /// all segments had been averaged at once). `None` for no spectra.
    pub fn average(all: &[Spectra]) -> Result<Option<Spectra>, SpectraError> {
        let Some(first) = all.first() else {
            return Ok(None);
        };
        let mut sum = first.clone();
        let weigh = |s: &mut Spectra, w: f64| {
            s.input.iter_mut().for_each(|p| *p *= w);
            for o in &mut s.outputs {
                o.auto.iter_mut().for_each(|p| *p *= w);
                o.cross.iter_mut().for_each(|p| *p *= w);
            }
        };
        weigh(&mut sum, first.segments as f64);
        for other in &all[1..] {
            if other.frequencies_hz != first.frequencies_hz
                || other.outputs.len() != first.outputs.len()
            {
                return Err(SpectraError::GridMismatch);
            }
            let w = other.segments as f64;
            for (p, q) in sum.input.iter_mut().zip(&other.input) {
                *p += w * q;
            }
            for (o, q) in sum.outputs.iter_mut().zip(&other.outputs) {
                for (p, r) in o.auto.iter_mut().zip(&q.auto) {
                    *p += w * r;
                }
                for (p, r) in o.cross.iter_mut().zip(&q.cross) {
                    *p += w * r;
                }
            }
            sum.segments += other.segments;
        }
        let total = sum.segments as f64;
        weigh(&mut sum, 1.0 / total);
        Ok(Some(sum))
    }

    /// H1 = P_xy / P_xx of output `index` (NaN where the input has no power).
    pub fn h1(&self, index: usize) -> Vec<Complex<f64>> {
        self.outputs[index]
            .cross
            .iter()
            .zip(&self.input)
            .map(|(pxy, &pxx)| {
                if pxx > 0.0 {
                    pxy / pxx
                } else {
                    Complex::new(f64::NAN, f64::NAN)
                }
            })
            .collect()
    }

    /// Coherence |P_xy|^2 / (P_xx P_yy) of output `index`, 0 to 1 (NaN where either has no power).
    pub fn coherence(&self, index: usize) -> Vec<f64> {
        let out = &self.outputs[index];
        out.cross
            .iter()
            .zip(&self.input)
            .zip(&out.auto)
            .map(|((pxy, &pxx), &pyy)| {
                if pxx > 0.0 && pyy > 0.0 {
                    (pxy.norm_sqr() / (pxx * pyy)).min(1.0)
                } else {
                    f64::NAN
                }
            })
            .collect()
    }
}

/// How a resonance's damping ratio was read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum HalfPower {
    /// Both half-power frequencies found: zeta = (f2 - f1) / (2 fn).
    TwoSided,
    /// Only the upper one: zeta = (f2 - fn) / fn, approximate.
    UpperOnly,
    /// Only the lower one: zeta = (fn - f1) / fn, approximate.
    LowerOnly,
}

/// A resonance read from a magnitude curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Resonance {
    /// The peak's frequency, Hz (parabolic interpolation about the largest bin).
    pub frequency_hz: f64,
    /// |H| at the largest bin.
    pub peak: f64,
    /// The lower half-power frequency f1, Hz, if |H| falls to peak / sqrt 2 below the peak.
    pub lower_hz: Option<f64>,
    /// The upper half-power frequency f2, Hz, if |H| falls to peak / sqrt 2 above the peak.
    pub upper_hz: Option<f64>,
    /// The damping ratio the half-power frequencies give.
    pub damping_ratio: f64,
    /// Which of them it used.
    pub method: HalfPower,
    /// Bins between the half-power frequencies used: below about 3 the estimate is coarse.
    pub bins_across: f64,
}

/// A resonance's half-power band must span at least this many bins: a narrower peak is either
/// not resolved by the spectra (its damping ratio would be a guess) or a ripple of the estimate's
/// noise, which goes up and down from one bin to the next.
pub const MIN_BINS_ACROSS: f64 = 3.0;

/// The resonances of `magnitude` (|H| on `frequencies_hz`, ascending and evenly spaced) between
/// `lo_hz` and `hi_hz`, in frequency order (see the module doc), each spanning at least
/// [`MIN_BINS_ACROSS`] bins between its half-power frequencies (twice its one side's distance
/// for a one-sided one). A non-finite value (a bin the
/// caller does not trust, e.g. of low coherence) is a gap: no peak next to it, and a peak whose
/// search for a half-power frequency reaches one is not reported.
pub fn resonances(
    frequencies_hz: &[f64],
    magnitude: &[f64],
    lo_hz: f64,
    hi_hz: f64,
) -> Vec<Resonance> {
    let idx: Vec<usize> = (0..frequencies_hz.len().min(magnitude.len()))
        .filter(|&k| frequencies_hz[k] >= lo_hz && frequencies_hz[k] <= hi_hz)
        .collect();
    if idx.len() < 3 {
        return Vec::new();
    }
    let f: Vec<f64> = idx.iter().map(|&k| frequencies_hz[k]).collect();
    let h: Vec<f64> = idx.iter().map(|&k| magnitude[k]).collect();
    let df = f[1] - f[0];
    let mut found = Vec::new();
    for i in 1..h.len() - 1 {
        let finite = h[i - 1].is_finite() && h[i].is_finite() && h[i + 1].is_finite();
        if !(finite && h[i] > h[i - 1] && h[i] >= h[i + 1]) {
            continue;
        }
        let half = h[i] / std::f64::consts::SQRT_2;
        // Walk down each side until |H| crosses the half-power level, rises above the peak (a
        // higher peak: this one is a shoulder on its flank), reaches a gap (unknown) or the
        // band's end (open: a one-sided reading is possible).
        let walk = |mut js: Box<dyn Iterator<Item = usize>>, below: bool| -> Side {
            js.find_map(|j| {
                if !h[j].is_finite() {
                    Some(Side::Gap)
                } else if h[j] > h[i] {
                    Some(Side::Higher)
                } else if h[j] <= half {
                    let k = if below { j + 1 } else { j - 1 };
                    Some(Side::Crossed(cross(f[j], h[j], f[k], h[k], half)))
                } else {
                    None
                }
            })
            .unwrap_or(Side::Open)
        };
        let lower = walk(Box::new((0..i).rev()), true);
        let upper = walk(Box::new(i + 1..h.len()), false);
        let (lower, upper) = match (lower, upper) {
            (Side::Crossed(a), Side::Crossed(b)) => (Some(a), Some(b)),
            (Side::Crossed(a), Side::Open) => (Some(a), None),
            (Side::Open, Side::Crossed(b)) => (None, Some(b)),
            _ => continue,
        };
        let fn_hz = vertex(f[i], df, h[i - 1], h[i], h[i + 1]);
        let (damping_ratio, method, width) = match (lower, upper) {
            (Some(a), Some(b)) => ((b - a) / (2.0 * fn_hz), HalfPower::TwoSided, b - a),
            (None, Some(b)) => ((b - fn_hz) / fn_hz, HalfPower::UpperOnly, 2.0 * (b - fn_hz)),
            (Some(a), None) => ((fn_hz - a) / fn_hz, HalfPower::LowerOnly, 2.0 * (fn_hz - a)),
            (None, None) => continue,
        };
        if width < MIN_BINS_ACROSS * df {
            continue;
        }
        found.push(Resonance {
            frequency_hz: fn_hz,
            peak: h[i],
            lower_hz: lower,
            upper_hz: upper,
            damping_ratio,
            method,
            bins_across: width / df,
        });
    }
    found
}

/// Where the walk down one side of a peak ended.
enum Side {
    /// |H| crossed the half-power level, at this frequency.
    Crossed(f64),
    /// |H| rose above the peak first: the peak is a shoulder of a higher one.
    Higher,
    /// The band's end came first: no half-power point on this side.
    Open,
    /// A bin not to be trusted came first: what lies beyond it is not known.
    Gap,
}

/// Where the line through (f0, h0) and (f1, h1) takes the value `level`.
fn cross(f0: f64, h0: f64, f1: f64, h1: f64, level: f64) -> f64 {
    if h1 == h0 {
        return 0.5 * (f0 + f1);
    }
    f0 + (level - h0) * (f1 - f0) / (h1 - h0)
}

/// The vertex of the parabola through three equally spaced points centred on `f_hz`.
fn vertex(f_hz: f64, df: f64, left: f64, centre: f64, right: f64) -> f64 {
    let curvature = left - 2.0 * centre + right;
    if curvature >= 0.0 {
        return f_hz;
    }
    f_hz + 0.5 * df * (left - right) / curvature
}

#[cfg(test)]
mod tests {
    use super::*;
    use rig_core::metrics::welch_psd;
    use std::f64::consts::PI;

    /// Deterministic white-ish noise in [-1, 1).
    fn noise(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..n)
            .map(|_| {
                s = s
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
                2.0 * ((s >> 11) as f64 / (1u64 << 53) as f64) - 1.0
            })
            .collect()
    }

    #[test]
    fn the_auto_spectrum_is_the_metrics_welch_psd() {
        let x = noise(10_000, 3);
        let s = welch_spectra(&x, &[&x], 1000.0, 1024).unwrap();
        let psd = welch_psd(&x, 1000.0, 1024).unwrap();
        assert_eq!(s.frequencies_hz, psd.frequencies_hz);
        assert_eq!(s.segments, psd.segments);
        for k in 0..psd.density.len() {
            let scale = psd.density[k].abs().max(1e-300);
            assert!(
                (s.input[k] - psd.density[k]).abs() <= 1e-12 * scale,
                "bin {k}"
            );
            // The cross spectrum of a signal with itself is its (real) auto spectrum.
            assert!((s.outputs[0].cross[k].re - psd.density[k]).abs() <= 1e-12 * scale);
            assert!(s.outputs[0].cross[k].im.abs() <= 1e-12 * scale);
        }
    }

    /// y = x + 0.5 x[n - 1] - 0.25 x[n - 2], an FIR filter: H(f) = 1 + 0.5 z^-1 - 0.25 z^-2 with
    /// z = exp(i 2 pi f / fs), exactly. H1 from noise through it must give H to the segment
    /// edges' error (a 2-sample memory in 1024-sample segments), and coherence 1.
    #[test]
    fn h1_of_a_known_filter_is_its_response() {
        let fs = 1000.0;
        let x = noise(20_000, 11);
        let y: Vec<f64> = (0..x.len())
            .map(|n| {
                let at = |d: usize| if n >= d { x[n - d] } else { 0.0 };
                at(0) + 0.5 * at(1) - 0.25 * at(2)
            })
            .collect();
        let s = welch_spectra(&x, &[&y], fs, 1024).unwrap();
        let h1 = s.h1(0);
        let coherence = s.coherence(0);
        let mut worst = 0.0_f64;
        for (k, &f) in s.frequencies_hz.iter().enumerate().skip(1) {
            let z = Complex::from_polar(1.0, -2.0 * PI * f / fs);
            let exact = 1.0 + 0.5 * z - 0.25 * z * z;
            worst = worst.max((h1[k] - exact).norm() / exact.norm());
            assert!(coherence[k] > 0.98, "coherence {} at {f} Hz", coherence[k]);
        }
        assert!(worst < 0.01, "worst relative error {worst}");
    }

    #[test]
    fn averaging_runs_weights_by_segments() {
        let (a, b) = (noise(4096, 1), noise(8192, 2));
        let sa = welch_spectra(&a, &[&a], 100.0, 1024).unwrap();
        let sb = welch_spectra(&b, &[&b], 100.0, 1024).unwrap();
        let avg = Spectra::average(&[sa.clone(), sb.clone()])
            .unwrap()
            .unwrap();
        assert_eq!(avg.segments, sa.segments + sb.segments);
        let k = 17;
        let want = (sa.input[k] * sa.segments as f64 + sb.input[k] * sb.segments as f64)
            / avg.segments as f64;
        assert!((avg.input[k] - want).abs() < 1e-15 * want);
        let other = welch_spectra(&a, &[&a], 100.0, 512).unwrap();
        assert_eq!(
            Spectra::average(&[sa, other]),
            Err(SpectraError::GridMismatch)
        );
        assert_eq!(Spectra::average(&[]), Ok(None));
    }

    #[test]
    fn bad_input_is_refused() {
        let x = [0.0; 10];
        assert!(matches!(
            welch_spectra(&x, &[], 1.0, 16),
            Err(SpectraError::TooShort { .. })
        ));
        assert!(matches!(
            welch_spectra(&x, &[&x[..9]], 1.0, 8),
            Err(SpectraError::LengthMismatch { index: 0, .. })
        ));
        let mut y = x;
        y[3] = f64::NAN;
        assert_eq!(welch_spectra(&y, &[], 1.0, 8), Err(SpectraError::NotFinite));
        assert_eq!(
            welch_spectra(&x, &[], 0.0, 8),
            Err(SpectraError::SampleRate(0.0))
        );
    }

    /// |H| of a single-degree-of-freedom receptance, 1 / |1 - r^2 + 2 i zeta r|, r = f / fn: its
    /// half-power points are r^2 = 1 - 2 zeta^2 -+ 2 zeta sqrt(1 - zeta^2) (closed form), and
    /// (f2 - f1) / (2 fn) is zeta to O(zeta^2).
    #[test]
    fn half_power_reads_a_single_mode() {
        let fn_hz = 2.0;
        for zeta in [0.02, 0.05, 0.1] {
            let df = 0.0005;
            let f: Vec<f64> = (0..20_000).map(|k| k as f64 * df).collect();
            let h: Vec<f64> = f
                .iter()
                .map(|&fk| {
                    let r = fk / fn_hz;
                    1.0 / Complex::new(1.0 - r * r, 2.0 * zeta * r).norm()
                })
                .collect();
            let found = resonances(&f, &h, 0.1, 9.0);
            assert_eq!(found.len(), 1, "{found:?}");
            let r = found[0];
            assert_eq!(r.method, HalfPower::TwoSided);
            let root = 2.0 * zeta * (1.0 - zeta * zeta).sqrt();
            let (f1, f2) = (
                fn_hz * (1.0 - 2.0 * zeta * zeta - root).sqrt(),
                fn_hz * (1.0 - 2.0 * zeta * zeta + root).sqrt(),
            );
            assert!((r.lower_hz.unwrap() - f1).abs() < 1e-5, "{r:?} vs {f1}");
            assert!((r.upper_hz.unwrap() - f2).abs() < 1e-5, "{r:?} vs {f2}");
            // The peak of a receptance is at fn sqrt(1 - 2 zeta^2).
            let peak_hz = fn_hz * (1.0 - 2.0 * zeta * zeta).sqrt();
            assert!((r.frequency_hz - peak_hz).abs() < 1e-5, "{r:?}");
            assert!(
                (r.damping_ratio - zeta).abs() < 1.5 * zeta * zeta,
                "zeta {zeta}: {}",
                r.damping_ratio
            );
        }
    }

    #[test]
    fn an_untrusted_bin_is_a_gap() {
        // 1 / |1 - r^2 + 0.1 i r| at 0.01 Hz bins, fn = 1 Hz: half-power points near 0.95 and
        // 1.05 Hz. A gap at 0.97 Hz hides the lower one: not reported; a gap at the peak neither.
        let f: Vec<f64> = (0..300).map(|k| k as f64 * 0.01).collect();
        let h: Vec<f64> = f
            .iter()
            .map(|&r| 1.0 / Complex::new(1.0 - r * r, 0.1 * r).norm())
            .collect();
        assert_eq!(resonances(&f, &h, 0.0, 3.0)[0].method, HalfPower::TwoSided);
        let mut gapped = h.clone();
        gapped[97] = f64::NAN;
        assert!(resonances(&f, &gapped, 0.0, 3.0).is_empty());
        gapped[100] = f64::NAN;
        gapped[99] = f64::NAN;
        assert!(
            resonances(&f, &gapped, 0.0, 3.0)
                .iter()
                .all(|r| r.frequency_hz < 0.9)
        );
    }

    #[test]
    fn a_peak_without_a_lower_half_power_point_is_one_sided_and_ripples_are_not_peaks() {
        // A transmissibility-like curve: 1 at low frequency, a low peak, then a roll-off.
        let f: Vec<f64> = (0..2000).map(|k| k as f64 * 0.01).collect();
        let h: Vec<f64> = f
            .iter()
            .map(|&fk| {
                let r: f64 = fk / 1.0;
                // Heavily damped: the peak (1.28) over sqrt 2 is below the low-frequency 1.
                let zeta = 0.7;
                let num = Complex::new(1.0, 2.0 * zeta * r);
                (num / Complex::new(1.0 - r * r, 2.0 * zeta * r)).norm()
            })
            .collect();
        let found = resonances(&f, &h, 0.05, 19.0);
        assert_eq!(found.len(), 1);
        assert_eq!(found[0].method, HalfPower::UpperOnly);
        assert!(found[0].lower_hz.is_none());
        // A bump on the flank of the peak is no resonance of its own.
        let mut flank = h.clone();
        for (k, v) in flank.iter_mut().enumerate().take(305).skip(300) {
            *v *= 1.0 + 0.08 * (1.0 - ((k as f64 - 302.0) / 2.0).powi(2));
        }
        assert_eq!(resonances(&f, &flank, 0.05, 19.0).len(), 1);
        // A one-bin spike of noise falls to half power at once: no resonance either.
        let mut spiky = h.clone();
        spiky[1500] *= 3.0;
        assert_eq!(resonances(&f, &spiky, 0.05, 19.0).len(), 1);
        // A small ripple that never falls to the half-power level is no resonance.
        let ripple: Vec<f64> = f.iter().map(|&fk| 1.0 + 0.01 * (7.0 * fk).sin()).collect();
        assert!(resonances(&f, &ripple, 0.0, 19.0).is_empty());
    }
}
