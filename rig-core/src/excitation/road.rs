//! The ISO 8608 road profile driven at a constant speed: its spec (TOML `kind = "road"`), and its
//! synthesis, done once when the excitation is built.
//!
//! Synthesis: the profile is a sum of harmonics on the frequency grid `n_k = k / P` of a spatial
//! period `P` (at least the driven length, and at least 4 wavelengths of the band's longest wave so
//! the lowest octave holds several harmonics). Bin `k` carries the PSD's power over its own width,
//! `p_k = integral of Gd(n) dn` over `[n_k - dn/2, n_k + dn/2]` clipped to the band, so the
//! profile's mean square is the band integral of the PSD exactly, whatever the grid.
//! - `harmonic`: `sqrt(2 p_k) cos(2 pi n_k x + phi_k)`, seeded uniform phases (the classic
//!   random-phase harmonic superposition).
//! - `filtered-noise`: complex Gaussian coefficients of mean power `p_k`, i.e. white Gaussian
//!   noise through the ISO shaping filter `sqrt(Gd(n))` applied in the frequency domain (so the
//!   profile is exactly Gaussian and still band-limited, which a time-domain first-order filter
//!   would not be: its velocity would be white).
//!
//! The sum is evaluated with three inverse real FFTs (displacement, velocity, acceleration: the
//! spectrum times `i w_k` and `-w_k^2`, `w_k = 2 pi n_k v`) onto a spatial grid of 16 nodes per
//! shortest wavelength, and [`UniformHermite`] interpolates in time between nodes. Its error is at
//! most `(pi / 16)^6 / 720 = 8e-8` of the amplitude of the band's shortest wave (less for the
//! others), and velocity and acceleration are the derivatives of what displacement returns.
//! Measured against direct superposition for a 10 s class D road at 3 m/s (unit test below):
//! 9e-11 m in displacement, 4e-8 m/s in velocity, 4e-5 m/s^2 in acceleration (rms 30 mm,
//! 0.1 m/s, 3 m/s^2). It costs three FFTs of 17 280 points, 0.5 to 0.9 ms here
//! (`benches/excitation.rs`), against 200 ms for point-by-point superposition.
//!
//! The same seed gives the same profile bit for bit on one machine (ChaCha8, and uniform and
//! normal draws derived here from its raw output, not from a distribution crate whose algorithm
//! could change); the FFT's rounding can differ across CPUs with different SIMD support.

use super::hermite::UniformHermite;
use super::iso8608::{Band, RoadClass, band_power_m2};
use super::validation::{ExcitationError, check_positive, check_ranged, check_span};
use super::{At, Fade, Kinematics, Signal, at};
use crate::config::{Issue, Validate, join_path};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use realfft::RealFftPlanner;
use realfft::num_complex::Complex;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// How the harmonic coefficients are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RoadMethod {
    /// Deterministic amplitudes from the PSD, seeded uniform random phases.
    #[default]
    Harmonic,
    /// Complex Gaussian coefficients: band-limited white noise shaped by the PSD.
    FilteredNoise,
}

/// Nodes per wavelength of the band's shortest wave on the synthesis grid.
const NODES_PER_SHORTEST_WAVE: f64 = 16.0;
/// The synthesis period covers at least this many wavelengths of the band's longest wave.
const LONGEST_WAVES_PER_PERIOD: f64 = 4.0;
/// Largest synthesis grid accepted ([`crate::limits::ROAD_GRID_POINTS`]).
const MAX_GRID_POINTS: usize = crate::limits::ROAD_GRID_POINTS.max as usize;

/// `kind = "road"`: an ISO 8608 class driven at a speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoadSpec {
    /// ISO 8608 class, `"A"` to `"H"`; the profile has the class's mean `Gd(n0)`.
    pub class: RoadClass,
    /// Driving speed in m/s, positive: maps spatial frequency n (cycles/m) to `n * speed_mps` Hz.
    pub speed_mps: f64,
    /// Length of the excitation in s; default 10 s. The profile covers `speed_mps * duration_s` m.
    #[serde(default = "super::default_duration_s")]
    pub duration_s: f64,
    /// Fixes the profile; without it the run's seed (from the build context) is used.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Lowest spatial frequency synthesised, cycles/m; default 0.011 ([`Band::ISO_8608`]).
    #[serde(default = "default_band_min")]
    pub band_min_cycles_per_m: f64,
    /// Highest spatial frequency synthesised, cycles/m; default 2.83; above the minimum, and
    /// times `speed_mps` below half the control rate.
    #[serde(default = "default_band_max")]
    pub band_max_cycles_per_m: f64,
    /// How the harmonic coefficients are drawn; default `harmonic`.
    #[serde(default)]
    pub method: RoadMethod,
    /// Raised-cosine fade-in length in s; default 0.
    #[serde(default)]
    pub fade_in_s: f64,
    /// Raised-cosine fade-out length in s; default 0.
    #[serde(default)]
    pub fade_out_s: f64,
}

fn default_band_min() -> f64 {
    Band::ISO_8608.min_cycles_per_m
}
fn default_band_max() -> f64 {
    Band::ISO_8608.max_cycles_per_m
}

impl RoadSpec {
    /// A spec with the defaults for everything but class, speed and duration.
    pub fn new(class: RoadClass, speed_mps: f64, duration_s: f64) -> Self {
        Self {
            class,
            speed_mps,
            duration_s,
            seed: None,
            band_min_cycles_per_m: default_band_min(),
            band_max_cycles_per_m: default_band_max(),
            method: RoadMethod::Harmonic,
            fade_in_s: 0.0,
            fade_out_s: 0.0,
        }
    }

    /// The synthesised band, from `band_min_cycles_per_m` to `band_max_cycles_per_m`.
    pub fn band(&self) -> Band {
        Band {
            min_cycles_per_m: self.band_min_cycles_per_m,
            max_cycles_per_m: self.band_max_cycles_per_m,
        }
    }

    /// Highest temporal frequency in the profile, Hz.
    pub fn max_frequency_hz(&self) -> f64 {
        self.band_max_cycles_per_m * self.speed_mps
    }

    /// Synthesises the profile with `seed` (the spec's own seed if it has one, else the one
    /// given); validates first.
    pub fn build(&self, fallback_seed: u64) -> Result<Road, ExcitationError> {
        ExcitationError::from_issues(self)?;
        let seed = self.seed.unwrap_or(fallback_seed);
        let profile = synthesize(self, seed);
        Ok(Road {
            spec: self.clone(),
            seed,
            profile,
        })
    }

    /// The spec's fade-in and fade-out.
    pub fn fade(&self) -> Fade {
        Fade::new(self.fade_in_s, self.fade_out_s)
    }
}

impl Validate for RoadSpec {
    fn validate(&self, path: &str, issues: &mut Vec<Issue>) {
        check_positive(path, "speed_mps", self.speed_mps, issues);
        check_positive(
            path,
            "band_min_cycles_per_m",
            self.band_min_cycles_per_m,
            issues,
        );
        check_positive(
            path,
            "band_max_cycles_per_m",
            self.band_max_cycles_per_m,
            issues,
        );
        check_ranged(
            path,
            "band_max_cycles_per_m",
            self.band_max_cycles_per_m,
            self.band_min_cycles_per_m,
            "band_min_cycles_per_m",
            issues,
        );
        check_span(path, self.duration_s, self.fade(), issues);
        if issues.is_empty() {
            let grid = Grid::for_spec(self);
            if grid.points > MAX_GRID_POINTS {
                issues.push(Issue::new(
                    join_path(path, "duration_s"),
                    format!(
                        "the road needs a synthesis grid of {} points, more than the {} limit: \
                         shorten the duration, lower the speed or narrow the band",
                        grid.points, MAX_GRID_POINTS
                    ),
                ));
            }
        }
    }
}

/// A synthesised road profile as a function of time.
#[derive(Debug, Clone, PartialEq)]
pub struct Road {
    spec: RoadSpec,
    seed: u64,
    profile: UniformHermite,
}

impl Road {
    /// The parameters it was built from (fades are applied by the excitation, not here).
    pub fn spec(&self) -> &RoadSpec {
        &self.spec
    }

    /// The seed actually used.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The ISO 8608 class the profile was synthesised for.
    pub fn class(&self) -> RoadClass {
        self.spec.class
    }

    /// The driving speed in m/s.
    pub fn speed_mps(&self) -> f64 {
        self.spec.speed_mps
    }

    /// The synthesised spatial frequency band.
    pub fn band(&self) -> Band {
        self.spec.band()
    }

    /// Time step of the synthesis grid the interpolant runs on, s.
    pub fn grid_step_s(&self) -> f64 {
        self.profile.step_s()
    }
}

impl Signal for Road {
    fn displacement_m(&self, t_s: f64) -> f64 {
        let (At::Inside(t) | At::Held(t)) = at(t_s, self.spec.duration_s);
        self.profile.displacement_m(t)
    }

    fn velocity_mps(&self, t_s: f64) -> f64 {
        match at(t_s, self.spec.duration_s) {
            At::Inside(t) => self.profile.kinematics(t).velocity_mps,
            At::Held(_) => 0.0,
        }
    }

    fn acceleration_mps2(&self, t_s: f64) -> f64 {
        match at(t_s, self.spec.duration_s) {
            At::Inside(t) => self.profile.kinematics(t).acceleration_mps2,
            At::Held(_) => 0.0,
        }
    }

    fn duration_s(&self) -> f64 {
        self.spec.duration_s
    }

    fn kinematics(&self, t_s: f64) -> Kinematics {
        match at(t_s, self.spec.duration_s) {
            At::Inside(t) => self.profile.kinematics(t),
            At::Held(t) => Kinematics {
                displacement_m: self.profile.displacement_m(t),
                ..Kinematics::default()
            },
        }
    }
}

/// The synthesis grid: `points` nodes of `step_m` over one period.
#[derive(Debug, Clone, Copy)]
struct Grid {
    points: usize,
    step_m: f64,
    length_m: f64,
}

impl Grid {
    fn for_spec(spec: &RoadSpec) -> Grid {
        let length_m = spec.speed_mps * spec.duration_s;
        let period_m = length_m.max(LONGEST_WAVES_PER_PERIOD / spec.band_min_cycles_per_m);
        let max_step_m = 1.0 / (NODES_PER_SHORTEST_WAVE * spec.band_max_cycles_per_m);
        let wanted = (period_m / max_step_m).ceil();
        let points = if wanted >= MAX_GRID_POINTS as f64 {
            // Too big to synthesise: report the size, validation refuses it.
            wanted as usize
        } else {
            fast_len(wanted as usize)
        };
        Grid {
            points,
            step_m: period_m / points as f64,
            length_m,
        }
    }

    fn period_m(&self) -> f64 {
        self.step_m * self.points as f64
    }
}

/// Smallest even `2^a 3^b 5^c >= n`: lengths the FFT handles at full speed.
fn fast_len(n: usize) -> usize {
    fn smooth(mut m: usize) -> bool {
        for p in [2, 3, 5] {
            while m.is_multiple_of(p) {
                m /= p;
            }
        }
        m == 1
    }
    let mut m = n.max(2);
    while !(m.is_multiple_of(2) && smooth(m)) {
        m += 1;
    }
    m
}

/// One harmonic of the profile: complex coefficient `c` at bin `k` (spatial frequency `k / P`);
/// the profile is `sum 2 Re(c e^(2 pi i k x / P))`.
#[derive(Debug, Clone, Copy)]
struct Harmonic {
    k: usize,
    c: Complex<f64>,
}

/// The profile's harmonics, drawn from the seed in increasing frequency.
fn harmonics(spec: &RoadSpec, grid: &Grid, seed: u64) -> Vec<Harmonic> {
    let gd_n0 = spec.class.gd_n0_m3();
    let band = spec.band();
    let dn = 1.0 / grid.period_m();
    // Bins whose width overlaps the band. The period holds 4 longest waves, so bin 0 (the mean)
    // never does; 16 nodes per shortest wave keep the last bin (Nyquist) out too.
    let k_lo = ((band.min_cycles_per_m / dn - 0.5).ceil() as usize).max(1);
    let k_hi = ((band.max_cycles_per_m / dn + 0.5).floor() as usize).min(grid.points / 2 - 1);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(k_hi.saturating_sub(k_lo) + 1);
    for k in k_lo..=k_hi {
        let n = k as f64 * dn;
        let lo = (n - 0.5 * dn).max(band.min_cycles_per_m);
        let hi = (n + 0.5 * dn).min(band.max_cycles_per_m);
        let power_m2 = band_power_m2(gd_n0, lo, hi);
        let c = match spec.method {
            RoadMethod::Harmonic => {
                let phase = 2.0 * PI * unit(&mut rng);
                Complex::from_polar((0.5 * power_m2).sqrt(), phase)
            }
            RoadMethod::FilteredNoise => {
                let (g1, g2) = gaussian_pair(&mut rng);
                Complex::new(g1, g2) * (0.25 * power_m2).sqrt()
            }
        };
        out.push(Harmonic { k, c });
    }
    out
}

/// Uniform in `[0, 1)` from the top 53 bits of one raw draw.
fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Two independent standard normal draws (Box-Muller).
fn gaussian_pair(rng: &mut ChaCha8Rng) -> (f64, f64) {
    let r = (-2.0 * (1.0 - unit(rng)).ln()).sqrt();
    let (s, c) = (2.0 * PI * unit(rng)).sin_cos();
    (r * c, r * s)
}

fn synthesize(spec: &RoadSpec, seed: u64) -> UniformHermite {
    let grid = Grid::for_spec(spec);
    let harmonics = harmonics(spec, &grid, seed);
    let n = grid.points;
    let mut planner = RealFftPlanner::<f64>::new();
    let inverse = planner.plan_fft_inverse(n);
    let mut spectrum = inverse.make_input_vec();
    let mut scratch = inverse.make_scratch_vec();
    // Nodes to keep: the driven length, plus the node at or after its end.
    let keep = ((grid.length_m / grid.step_m).ceil() as usize + 1).max(2);
    let omega_per_bin = 2.0 * PI * spec.speed_mps / grid.period_m();
    // Spectra of displacement, velocity (times i w) and acceleration (times -w^2).
    let derivative: [fn(f64) -> Complex<f64>; 3] = [
        |_| Complex::new(1.0, 0.0),
        |w| Complex::new(0.0, w),
        |w| Complex::new(-w * w, 0.0),
    ];
    let series: Vec<Vec<f64>> = derivative
        .iter()
        .map(|factor| {
            spectrum.fill(Complex::new(0.0, 0.0));
            for h in &harmonics {
                spectrum[h.k] = h.c * factor(h.k as f64 * omega_per_bin);
            }
            let mut out = inverse.make_output_vec();
            inverse
                .process_with_scratch(&mut spectrum, &mut out, &mut scratch)
                .expect("buffers come from the plan, DC and Nyquist bins are zero");
            (0..keep).map(|j| out[j % n]).collect()
        })
        .collect();
    let [x, v, a]: [Vec<f64>; 3] = series.try_into().expect("three series");
    UniformHermite::new(grid.step_m / spec.speed_mps, x, v, a)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The profile by direct superposition of its harmonics, the slow way.
    fn direct(spec: &RoadSpec, seed: u64, t_s: f64) -> (f64, f64, f64) {
        let grid = Grid::for_spec(spec);
        let w_per_bin = 2.0 * PI * spec.speed_mps / grid.period_m();
        let mut sum = (0.0, 0.0, 0.0);
        for h in harmonics(spec, &grid, seed) {
            let w = h.k as f64 * w_per_bin;
            let e = h.c * Complex::from_polar(1.0, w * t_s);
            sum.0 += 2.0 * e.re;
            sum.1 += 2.0 * (e * Complex::new(0.0, w)).re;
            sum.2 += -2.0 * w * w * e.re;
        }
        sum
    }

    #[test]
    fn fft_and_interpolation_match_direct_superposition() {
        for method in [RoadMethod::Harmonic, RoadMethod::FilteredNoise] {
            let mut spec = RoadSpec::new(RoadClass::D, 3.0, 10.0);
            spec.method = method;
            let road = spec.build(7).unwrap();
            let (mut ex, mut ev, mut ea) = (0.0f64, 0.0f64, 0.0f64);
            for i in 0..400 {
                // Off-node times, to exercise the interpolant.
                let t = 10.0 * (i as f64 + 0.37) / 400.0;
                let (x, v, a) = direct(&spec, 7, t);
                ex = ex.max((road.displacement_m(t) - x).abs());
                ev = ev.max((road.velocity_mps(t) - v).abs());
                ea = ea.max((road.acceleration_mps2(t) - a).abs());
            }
            // Scales: ~30 mm, ~0.1 m/s, ~3 m/s^2 rms for class D at 3 m/s.
            assert!(ex < 1e-9, "{method:?}: displacement error {ex:e} m");
            assert!(ev < 1e-7, "{method:?}: velocity error {ev:e} m/s");
            assert!(ea < 1e-4, "{method:?}: acceleration error {ea:e} m/s^2");
        }
    }

    #[test]
    fn fast_len_is_even_and_smooth() {
        assert_eq!(fast_len(16_465), 17_280);
        assert_eq!(fast_len(7), 8);
        assert_eq!(fast_len(1), 2);
        assert_eq!(fast_len(1024), 1024);
    }
}
