//! Which ISO 8608 class a measured or generated profile is: fit `Gd(n0)` to its PSD with the
//! standard's `-2` slope fixed, and name the class whose bounds hold it.
//!
//! The PSD is Welch's (see [`super::spectrum`]), with segments of 4 wavelengths of the band's
//! longest wave or half the record if shorter. The fit uses the bins at least two bins inside
//! the band (the Hann window's main lobe is two bins wide; nearer the edges it straddles the
//! band's cut-off) and from the third bin up (detrending takes the first ones). It is the
//! least-squares fit of `P(n) = Gd(n0) (n / n0)^-2` weighted by the inverse variance of each
//! bin (a PSD estimate's standard deviation is proportional to its mean), which is the mean of
//! the slope-flattened PSD `P(n) (n / n0)^2` over the bins. It is done on the PSD itself, not its
//! logarithm: the logarithm of a periodogram is biased low (by Euler's gamma, -2.5 dB, for one
//! segment), which would shift the fitted level by a constant factor.

use super::iso8608::{Band, N0_CYCLES_PER_M, RoadClass};
use super::spectrum::{SpectrumError, welch_psd};

/// The fitted road level.
#[derive(Debug, Clone, PartialEq)]
pub struct RoadFit {
    /// Fitted `Gd(n0)`, m^3.
    pub gd_n0_m3: f64,
    /// The class whose bounds hold it; `None` outside A to H.
    pub class: Option<RoadClass>,
    /// PSD bins the fit used, and the spatial frequencies they span, cycles/m.
    pub bins: usize,
    /// Lowest spatial frequency of the bins used, cycles/m.
    pub fitted_from_cycles_per_m: f64,
    /// Highest spatial frequency of the bins used, cycles/m.
    pub fitted_to_cycles_per_m: f64,
}

/// Why a profile's road class could not be fitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// The profile's PSD could not be estimated.
    #[error("road fit: {0}")]
    Spectrum(#[from] SpectrumError),
    /// The PSD has no bin inside the band, away from its edges, to fit.
    #[error(
        "road fit: no PSD bins between {from_cycles_per_m:.4} and {to_cycles_per_m:.4} cycles/m: \
         the profile ({length_m:.1} m sampled every {spacing_m} m) is too short or too coarse \
         for the band"
    )]
    NoBins {
        /// Low end of the usable bins, cycles/m.
        from_cycles_per_m: f64,
        /// High end of the usable bins, cycles/m.
        to_cycles_per_m: f64,
        /// Length of the profile, m.
        length_m: f64,
        /// Spacing of its samples, m.
        spacing_m: f64,
    },
}

/// Fits `Gd(n0)` to a profile sampled every `spacing_m` metres, over `band`.
pub fn fit_road(profile_m: &[f64], spacing_m: f64, band: Band) -> Result<RoadFit, FitError> {
    let longest_wave_samples = (4.0 / (band.min_cycles_per_m * spacing_m)).ceil();
    let segment_len = (longest_wave_samples as usize)
        .min(profile_m.len() / 2)
        .max(8);
    let psd = welch_psd(profile_m, spacing_m, segment_len)?;
    let dn = psd.resolution;
    let nyquist = 0.5 / spacing_m;
    let from = (band.min_cycles_per_m + 2.0 * dn).max(3.0 * dn);
    let to = band.max_cycles_per_m.min(nyquist) - 2.0 * dn;
    let (mut sum, mut bins) = (0.0, 0usize);
    let (mut first, mut last) = (f64::NAN, f64::NAN);
    for (k, p) in psd.density.iter().enumerate() {
        let n = psd.frequency(k);
        if n < from || n > to {
            continue;
        }
        sum += p * (n / N0_CYCLES_PER_M).powi(2);
        bins += 1;
        if bins == 1 {
            first = n;
        }
        last = n;
    }
    if bins == 0 {
        return Err(FitError::NoBins {
            from_cycles_per_m: from,
            to_cycles_per_m: to,
            length_m: profile_m.len() as f64 * spacing_m,
            spacing_m,
        });
    }
    let gd_n0_m3 = sum / bins as f64;
    Ok(RoadFit {
        gd_n0_m3,
        class: RoadClass::containing(gd_n0_m3),
        bins,
        fitted_from_cycles_per_m: first,
        fitted_to_cycles_per_m: last,
    })
}
