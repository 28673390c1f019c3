//! ISO 8608 road roughness: the classes A to H and the displacement PSD they stand for.
//!
//! `Gd(n) = Gd(n0) (n / n0)^-2`, spatial frequency `n` in cycles/m, `n0 = 0.1` cycles/m.
//! `Gd(n0)` is the class's geometric mean, 16e-6 m^3 for A and four times more per class
//! (64, 256, 1024 for D, ... 262144e-6 for H); the class spans half to double its mean. A
//! generator must use the mean: using the class's upper bound (a common mistake) makes a
//! "class D" road one class rougher, twice the PSD.

use serde::{Deserialize, Serialize};
use std::fmt;

/// The reference spatial frequency of ISO 8608, cycles/m.
pub const N0_CYCLES_PER_M: f64 = 0.1;

/// An ISO 8608 road class.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum RoadClass {
    /// Class A, `Gd(n0)` = 16e-6 m^3: very good road.
    A,
    /// Class B, 64e-6 m^3: good.
    B,
    /// Class C, 256e-6 m^3: average.
    C,
    /// Class D, 1024e-6 m^3: poor.
    D,
    /// Class E, 4096e-6 m^3: very poor.
    E,
    /// Class F, 16 384e-6 m^3.
    F,
    /// Class G, 65 536e-6 m^3.
    G,
    /// Class H, 262 144e-6 m^3: the roughest.
    H,
}

impl RoadClass {
    /// Every class, smoothest first.
    pub const ALL: [RoadClass; 8] = [
        RoadClass::A,
        RoadClass::B,
        RoadClass::C,
        RoadClass::D,
        RoadClass::E,
        RoadClass::F,
        RoadClass::G,
        RoadClass::H,
    ];

    fn index(self) -> i32 {
        self as i32
    }

    /// The class's geometric mean `Gd(n0)` in m^3: 16e-6 * 4^index.
    pub fn gd_n0_m3(self) -> f64 {
        16e-6 * 4f64.powi(self.index())
    }

    /// The class's bounds on `Gd(n0)`, half and double its mean, m^3.
    pub fn bounds_m3(self) -> (f64, f64) {
        let mean = self.gd_n0_m3();
        (0.5 * mean, 2.0 * mean)
    }

    /// The class whose bounds hold `gd_n0_m3`: the lower bound belongs to the class, the upper
    /// to the next one, as in ISO 8608's table. `None` below A's lower bound (8e-6, smoother than
    /// any class) or from H's upper bound on, or for a value that is not a positive number.
    pub fn containing(gd_n0_m3: f64) -> Option<RoadClass> {
        RoadClass::ALL.into_iter().find(|c| {
            let (lo, hi) = c.bounds_m3();
            (lo..hi).contains(&gd_n0_m3)
        })
    }
}

impl fmt::Display for RoadClass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{self:?}")
    }
}

/// A spatial frequency band, cycles/m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Band {
    /// Lowest spatial frequency, cycles/m; positive.
    pub min_cycles_per_m: f64,
    /// Highest spatial frequency, cycles/m; above `min_cycles_per_m`.
    pub max_cycles_per_m: f64,
}

impl Band {
    /// The band ISO 8608 classifies over: 0.011 to 2.83 cycles/m (wavelengths 91 m to 0.35 m).
    pub const ISO_8608: Band = Band {
        min_cycles_per_m: 0.011,
        max_cycles_per_m: 2.83,
    };
}

/// `Gd(n)` in m^3 for the road level `gd_n0_m3`, at `n` cycles/m.
pub fn gd_m3(gd_n0_m3: f64, n_cycles_per_m: f64) -> f64 {
    gd_n0_m3 * (n_cycles_per_m / N0_CYCLES_PER_M).powi(-2)
}

/// `integral of Gd(n) dn` from `a` to `b` cycles/m (0 if `b <= a`), m^2: the mean square
/// displacement the band contributes. Closed form `Gd(n0) n0^2 (1/a - 1/b)`.
pub fn band_power_m2(gd_n0_m3: f64, a_cycles_per_m: f64, b_cycles_per_m: f64) -> f64 {
    if b_cycles_per_m <= a_cycles_per_m {
        return 0.0;
    }
    gd_n0_m3 * N0_CYCLES_PER_M * N0_CYCLES_PER_M * (1.0 / a_cycles_per_m - 1.0 / b_cycles_per_m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn class_means_are_the_standard_values() {
        let means_e6: Vec<f64> = RoadClass::ALL.iter().map(|c| c.gd_n0_m3() * 1e6).collect();
        let iso = [
            16.0, 64.0, 256.0, 1024.0, 4096.0, 16384.0, 65536.0, 262144.0,
        ];
        for (m, e) in means_e6.iter().zip(iso) {
            assert!((m - e).abs() < 1e-9 * e, "{m} vs {e}");
        }
        assert_eq!(RoadClass::D.bounds_m3(), (512e-6, 2048e-6));
    }

    #[test]
    fn classification_uses_half_open_bounds() {
        assert_eq!(RoadClass::containing(1024e-6), Some(RoadClass::D));
        assert_eq!(RoadClass::containing(512e-6), Some(RoadClass::D));
        assert_eq!(RoadClass::containing(2048e-6), Some(RoadClass::E));
        assert_eq!(RoadClass::containing(511e-6), Some(RoadClass::C));
        assert_eq!(RoadClass::containing(7e-6), None);
        assert_eq!(RoadClass::containing(600_000e-6), None);
        assert_eq!(RoadClass::containing(f64::NAN), None);
    }

    #[test]
    fn band_power_matches_the_closed_form_for_class_d() {
        // 1024e-6 * 0.01 * (1/0.011 - 1/2.83) = 9.2728e-4 m^2, i.e. 30.45 mm rms.
        let p = band_power_m2(RoadClass::D.gd_n0_m3(), 0.011, 2.83);
        assert!((p - 9.2728e-4).abs() < 1e-7, "{p}");
    }
}
