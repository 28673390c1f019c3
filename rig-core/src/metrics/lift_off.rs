//! Tire lift-off: when the tire's dynamic load unloads more than its static load, the tire (on
//! the bench, the coil spring between actuator and plate) would leave the ground. One criterion
//! for rigd's run monitor (a warning event at the first sample lifted off) and sim-rig's offline
//! run (how often, when first, how far), so both flag the same instants.
//!
//! Sign: the tire deflection is sensor 4, `x_u - w` from rest, positive when the spring is longer
//! than at rest; its dynamic load `k_t (x_u - w)` is positive when it unloads the tire. The tire
//! is lifted off where that load exceeds the static load `(m_s + m_u) g`, i.e. where the spring
//! has extended by more than its static compression. (The spring's own damping is not seen by the
//! sensor and is left out, as in the report's dynamic load.)

use serde::Serialize;

/// What lift-off is judged against: the tire's static load and stiffness.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TireLoad {
    /// (m_s + m_u) g, N.
    pub static_load_n: f64,
    /// k_t, N/m.
    pub stiffness_n_per_m: f64,
}

impl TireLoad {
    /// The spring's compression at rest, static load / k_t, m: the tire deflection beyond which
    /// it is unloaded.
    pub fn static_compression_m(&self) -> f64 {
        self.static_load_n / self.stiffness_n_per_m
    }

    /// The dynamic load of a tire deflection, k_t times it, N (positive unloading).
    pub fn dynamic_load_n(&self, tire_deflection_m: f64) -> f64 {
        self.stiffness_n_per_m * tire_deflection_m
    }

    /// Whether the tire is off the ground at this tire deflection (NaN: no).
    pub fn lifted_off(&self, tire_deflection_m: f64) -> bool {
        self.dynamic_load_n(tire_deflection_m) > self.static_load_n
    }
}

/// Lift-off over a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LiftOff {
    /// (m_s + m_u) g, N.
    pub static_load_n: f64,
    /// Largest |dynamic load| over the run, N.
    pub peak_dynamic_load_n: f64,
    /// That peak over the static load: above 1 the tire loses contact (or, in compression, is
    /// loaded to more than twice its weight).
    pub peak_over_static: f64,
    /// Share of the samples with the tire off the ground, 0..1.
    pub lifted_off_fraction: f64,
    /// Time of the first sample off the ground, s; `None` if it never leaves it.
    pub first_lift_off_s: Option<f64>,
}

/// Lift-off over the samples `(t_s[k], tire_deflection_m[k])` (same length; empty gives no
/// lift-off and a zero peak).
pub fn lift_off(tire: &TireLoad, t_s: &[f64], tire_deflection_m: &[f64]) -> LiftOff {
    let mut peak_n = 0.0f64;
    let mut lifted = 0usize;
    let mut first = None;
    for (&t, &x) in t_s.iter().zip(tire_deflection_m) {
        peak_n = peak_n.max(tire.dynamic_load_n(x).abs());
        if tire.lifted_off(x) {
            lifted += 1;
            first.get_or_insert(t);
        }
    }
    let n = t_s.len().min(tire_deflection_m.len());
    LiftOff {
        static_load_n: tire.static_load_n,
        peak_dynamic_load_n: peak_n,
        peak_over_static: peak_n / tire.static_load_n,
        lifted_off_fraction: if n == 0 {
            0.0
        } else {
            lifted as f64 / n as f64
        },
        first_lift_off_s: first,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TIRE: TireLoad = TireLoad {
        static_load_n: 1000.0,
        stiffness_n_per_m: 1e5,
    };

    #[test]
    fn a_sine_twice_the_static_compression_is_off_the_ground_a_third_of_the_time() {
        // x = 2 x_static sin(w t) exceeds x_static where sin > 1/2: 1/3 of each period, within
        // a sample of the 1000 per period.
        let n = 60_000;
        let t: Vec<f64> = (0..n).map(|k| k as f64 / 1000.0).collect();
        let x: Vec<f64> = t
            .iter()
            .map(|t| 2.0 * TIRE.static_compression_m() * (2.0 * std::f64::consts::PI * t).sin())
            .collect();
        let l = lift_off(&TIRE, &t, &x);
        assert!((l.lifted_off_fraction - 1.0 / 3.0).abs() <= 1e-3, "{l:?}");
        // sin(2 pi t) = 1/2 first at t = 1/12 s.
        assert!(
            (l.first_lift_off_s.unwrap() - 1.0 / 12.0).abs() < 1e-3,
            "{l:?}"
        );
        assert!((l.peak_over_static - 2.0).abs() < 1e-6);
    }

    #[test]
    fn compression_alone_never_lifts_off() {
        let t = [0.0, 0.1, 0.2];
        let x = [-0.5, -0.02, 0.0099];
        let l = lift_off(&TIRE, &t, &x);
        assert_eq!(l.first_lift_off_s, None);
        assert_eq!(l.lifted_off_fraction, 0.0);
        assert_eq!(l.peak_dynamic_load_n, 50_000.0);
        assert!(!TIRE.lifted_off(f64::NAN) && TIRE.lifted_off(0.0101));
    }
}
