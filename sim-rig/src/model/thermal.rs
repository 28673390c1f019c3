//! The strut's thermal model, as pure laws: the oil's viscosity and density against its
//! temperature, the heat balance of the oil, and the temperature and pressure of the
//! accumulator's gas. State in, derivatives out: [`QuarterCar`](super::QuarterCar) integrates
//! them with the masses when the suspension file's `[thermal]` section is enabled.
//!
//! - Oil heat balance (lumped: the oil and the steel at its temperature):
//!   `C dT_oil/dt = P_damp - h A (T_oil - T_amb)`, with `P_damp = F_c x'` the power the damping
//!   holes dissipate and `C = rho_40 V_oil c_p + C_wall`.
//! - Viscosity, ASTM D341 (Walther): `log10 log10 (nu + 0.7) = a - b log10 T` (nu in mm^2/s, T
//!   in K), through the oil's 40 C viscosity (`[oil]`) and its 100 C viscosity.
//! - Density by thermal expansion: `rho = rho_40 / (1 + beta (T - 40 C))`, so the oil's mass
//!   `rho_40 V_oil` is kept and its volume grows by `V_oil beta (T - T_0)` from the initial
//!   temperature `T_0`, oil the accumulator takes from the gas.
//! - Gas: an ideal gas, `p V = K T_g`, `K` set by the model's rest state at `T_0`; its energy
//!   balance with a thermal time constant (Pourmovahed and Otis's accumulator model):
//!   `dT_g/dt = (T_oil - T_g) / tau_g - (r - 1) T_g V' / V`. With `tau_g` infinite this is the
//!   polytropic law `p V^r = const` of the isothermal model; at rest the gas settles at the oil's
//!   temperature and the gas law decides its volume.
//!
//! `docs/model.md` ("Thermal model") gives the constants and what the model leaves out.

use super::params::{OIL_REFERENCE_TEMPERATURE_C, SuspensionParams, Thermal};

/// 0 C in kelvin.
pub const ZERO_CELSIUS_K: f64 = 273.15;

/// The oil's second viscosity anchor, C (ISO 3448 and ASTM D2270 give viscosities at 40 and
/// 100 C).
pub const OIL_SECOND_ANCHOR_C: f64 = 100.0;

/// ASTM D341's offset in `log10 log10 (nu + 0.7)`, mm^2/s (its simple form, for nu above 2).
const WALTHER_OFFSET_MM2_S: f64 = 0.7;

/// The Walther law `log10 log10 (nu + 0.7) = a - b log10 T` through two points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Walther {
    /// a.
    pub a: f64,
    /// b.
    pub b: f64,
}

impl Walther {
    /// The law through kinematic viscosities `nu1_mm2_s` at `t1_c` and `nu2_mm2_s` at `t2_c`.
    pub fn through(t1_c: f64, nu1_mm2_s: f64, t2_c: f64, nu2_mm2_s: f64) -> Self {
        let z = |nu: f64| (nu + WALTHER_OFFSET_MM2_S).log10().log10();
        let l = |t_c: f64| (t_c + ZERO_CELSIUS_K).log10();
        let b = (z(nu1_mm2_s) - z(nu2_mm2_s)) / (l(t2_c) - l(t1_c));
        Self {
            a: z(nu1_mm2_s) + b * l(t1_c),
            b,
        }
    }

    /// Kinematic viscosity at `t_k`, mm^2/s.
    pub fn viscosity_mm2_s(&self, t_k: f64) -> f64 {
        10f64.powf(10f64.powf(self.a - self.b * t_k.log10())) - WALTHER_OFFSET_MM2_S
    }
}

/// The oil's density and dynamic viscosity at one temperature.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OilState {
    /// rho, kg/m^3.
    pub density_kg_per_m3: f64,
    /// mu, Pa s.
    pub dynamic_viscosity_pa_s: f64,
}

/// The oil's and the gas's temperatures, K.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Temperatures {
    /// T_oil, K.
    pub oil_k: f64,
    /// T_g, K.
    pub gas_k: f64,
}

impl Temperatures {
    /// T_oil, C.
    pub fn oil_c(&self) -> f64 {
        self.oil_k - ZERO_CELSIUS_K
    }

    /// T_g, C.
    pub fn gas_c(&self) -> f64 {
        self.gas_k - ZERO_CELSIUS_K
    }
}

/// The thermal model's constants in SI units, from an enabled `[thermal]` section.
#[derive(Debug, Clone, PartialEq)]
pub struct ThermalModel {
    viscosity: Walther,
    /// rho at 40 C, kg/m^3.
    density_40c_kg_per_m3: f64,
    /// beta, 1/K.
    expansion_per_k: f64,
    /// V_oil at 40 C, m^3.
    oil_volume_m3: f64,
    /// C, J/K.
    heat_capacity_j_per_k: f64,
    /// h A, W/K.
    conductance_w_per_k: f64,
    /// T_amb, K.
    ambient_k: f64,
    /// T_0, K.
    initial_k: f64,
    /// tau_g, s.
    gas_time_constant_s: f64,
    /// r, the polytropic index of fast compressions.
    polytropic_index: f64,
}

impl ThermalModel {
    /// The model of a suspension file whose `[thermal]` section is present and enabled;
    /// `None` otherwise (the isothermal model). `params` must be validated.
    pub fn from_params(params: &SuspensionParams) -> Option<Self> {
        let t: &Thermal = params.thermal.as_ref().filter(|t| t.enabled)?;
        let oil = &params.oil;
        let viscosity_40c_mm2_s = oil.dynamic_viscosity_pa_s / oil.density_kg_per_m3 * 1e6;
        Some(Self {
            viscosity: Walther::through(
                OIL_REFERENCE_TEMPERATURE_C,
                viscosity_40c_mm2_s,
                OIL_SECOND_ANCHOR_C,
                t.oil_viscosity_100c_mm2_s,
            ),
            density_40c_kg_per_m3: oil.density_kg_per_m3,
            expansion_per_k: t.oil_expansion_per_k,
            oil_volume_m3: t.oil_volume_l * 1e-3,
            heat_capacity_j_per_k: t.heat_capacity_j_per_k(oil),
            conductance_w_per_k: t.conductance_w_per_k(),
            ambient_k: t.ambient_temperature_c + ZERO_CELSIUS_K,
            initial_k: t.initial_temperature_c + ZERO_CELSIUS_K,
            gas_time_constant_s: t.gas_time_constant_s,
            polytropic_index: params.gas.polytropic_index,
        })
    }

    /// The temperatures a run starts from: oil and gas at the initial temperature.
    pub fn initial(&self) -> Temperatures {
        Temperatures {
            oil_k: self.initial_k,
            gas_k: self.initial_k,
        }
    }

    /// The viscosity law.
    pub fn viscosity_law(&self) -> Walther {
        self.viscosity
    }

    /// C, J/K.
    pub fn heat_capacity_j_per_k(&self) -> f64 {
        self.heat_capacity_j_per_k
    }

    /// h A, W/K.
    pub fn conductance_w_per_k(&self) -> f64 {
        self.conductance_w_per_k
    }

    /// T_amb, K.
    pub fn ambient_k(&self) -> f64 {
        self.ambient_k
    }

    /// The oil's density and viscosity at `oil_k`.
    pub fn oil_at(&self, oil_k: f64) -> OilState {
        let density_kg_per_m3 = self.density_40c_kg_per_m3
            / (1.0 + self.expansion_per_k * (oil_k - ZERO_CELSIUS_K - OIL_REFERENCE_TEMPERATURE_C));
        OilState {
            density_kg_per_m3,
            dynamic_viscosity_pa_s: self.viscosity.viscosity_mm2_s(oil_k)
                * 1e-6
                * density_kg_per_m3,
        }
    }

    /// The oil's growth in volume from the initial temperature, m^3: the oil the accumulator
    /// takes from the gas.
    pub fn oil_expansion_m3(&self, oil_k: f64) -> f64 {
        self.oil_volume_m3 * self.expansion_per_k * (oil_k - self.initial_k)
    }

    /// The gas constant `K = p V / T_g` of a charge at `pressure_pa` and `volume_m3` at the
    /// initial temperature, J/K.
    pub fn gas_charge_j_per_k(&self, pressure_pa: f64, volume_m3: f64) -> f64 {
        pressure_pa * volume_m3 / self.initial_k
    }

    /// The temperatures' rates, K/s, given the damper's power `damper_power_w` (F_c x', W), the
    /// gas volume `gas_volume_m3` and its rate from the strut's motion alone,
    /// `gas_volume_rate_mps3` (m^3/s; the oil's expansion is added here).
    pub fn rates(
        &self,
        t: Temperatures,
        damper_power_w: f64,
        gas_volume_m3: f64,
        gas_volume_rate_m3_per_s: f64,
    ) -> Temperatures {
        let oil_k_per_s = (damper_power_w - self.conductance_w_per_k * (t.oil_k - self.ambient_k))
            / self.heat_capacity_j_per_k;
        let volume_rate =
            gas_volume_rate_m3_per_s - self.oil_volume_m3 * self.expansion_per_k * oil_k_per_s;
        let gas_k_per_s = (t.oil_k - t.gas_k) / self.gas_time_constant_s
            - (self.polytropic_index - 1.0) * t.gas_k * volume_rate / gas_volume_m3;
        Temperatures {
            oil_k: oil_k_per_s,
            gas_k: gas_k_per_s,
        }
    }
}

/// The longest step of [`ThermalModel::at_rest`]'s integration, s; shorter still when a time
/// constant of the model is under ten of them (a tenth of the shortest), so that the RK4 error
/// stays far below the oil sensor's 0.01 C.
pub const REST_STEP_S: f64 = 1.0;

impl ThermalModel {
    /// The temperatures after `duration_s` with the strut standing still (no damper power, no
    /// motion) at gas volume `gas_volume_m3`: the same law as a run's, [`Self::rates`], integrated
    /// by RK4 in steps of at most [`REST_STEP_S`] (less for a fast gas). What a strut does off the bench clock (between
    /// two sessions of the emulated bench: a campaign's rest).
    pub fn at_rest(&self, t: Temperatures, gas_volume_m3: f64, duration_s: f64) -> Temperatures {
        if !(duration_s.is_finite() && duration_s > 0.0) {
            return t;
        }
        let cooling_s = self.heat_capacity_j_per_k / self.conductance_w_per_k;
        let max_step_s = REST_STEP_S.min(0.1 * self.gas_time_constant_s.min(cooling_s));
        let steps = (duration_s / max_step_s).ceil().max(1.0);
        let h = duration_s / steps;
        let f = |t: Temperatures| self.rates(t, 0.0, gas_volume_m3, 0.0);
        let add = |t: Temperatures, d: Temperatures, k: f64| Temperatures {
            oil_k: t.oil_k + k * d.oil_k,
            gas_k: t.gas_k + k * d.gas_k,
        };
        let mut y = t;
        for _ in 0..steps as u64 {
            let k1 = f(y);
            let k2 = f(add(y, k1, h / 2.0));
            let k3 = f(add(y, k2, h / 2.0));
            let k4 = f(add(y, k3, h));
            y = Temperatures {
                oil_k: y.oil_k + h / 6.0 * (k1.oil_k + 2.0 * k2.oil_k + 2.0 * k3.oil_k + k4.oil_k),
                gas_k: y.gas_k + h / 6.0 * (k1.gas_k + 2.0 * k2.gas_k + 2.0 * k3.gas_k + k4.gas_k),
            };
        }
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> ThermalModel {
        let text = include_str!("../../../rig-configs/suspensions/original.toml");
        let mut p = SuspensionParams::from_toml_str("original.toml", text).unwrap();
        p.thermal.as_mut().unwrap().enabled = true;
        ThermalModel::from_params(&p).unwrap()
    }

    #[test]
    fn the_viscosity_law_passes_through_its_two_anchors() {
        let m = model();
        let law = m.viscosity_law();
        let nu40 = 0.040 / 870.0 * 1e6;
        let at_40 = law.viscosity_mm2_s(40.0 + ZERO_CELSIUS_K);
        let at_100 = law.viscosity_mm2_s(100.0 + ZERO_CELSIUS_K);
        assert!((at_40 - nu40).abs() < 1e-10 * nu40, "{at_40} vs {nu40}");
        assert!((at_100 - 6.8).abs() < 1e-10 * 6.8, "{at_100}");
        // At 40 C the dynamic viscosity and density are the [oil] section's.
        let oil = m.oil_at(40.0 + ZERO_CELSIUS_K);
        assert_eq!(oil.density_kg_per_m3, 870.0);
        assert!((oil.dynamic_viscosity_pa_s - 0.040).abs() < 1e-13);
    }

    #[test]
    fn the_viscosity_law_is_the_walther_form_between_and_beyond_its_anchors() {
        // Independently: log10 log10 (nu + 0.7) is linear in log10 T, so three points on the
        // law are collinear in those coordinates, and the oil thins monotonically.
        let law = model().viscosity_law();
        let z = |t_c: f64| {
            (law.viscosity_mm2_s(t_c + ZERO_CELSIUS_K) + 0.7)
                .log10()
                .log10()
        };
        let l = |t_c: f64| (t_c + ZERO_CELSIUS_K).log10();
        let slope = |t1: f64, t2: f64| (z(t2) - z(t1)) / (l(t2) - l(t1));
        assert!((slope(0.0, 40.0) - slope(40.0, 130.0)).abs() < 1e-9);
        let mut last = f64::INFINITY;
        for t_c in (-20..=150).step_by(10) {
            let nu = law.viscosity_mm2_s(t_c as f64 + ZERO_CELSIUS_K);
            assert!(nu < last && nu > 2.0, "{t_c} C: {nu}");
            last = nu;
        }
    }

    #[test]
    fn density_follows_the_expansion_coefficient() {
        let m = model();
        let beta = 7.0e-4;
        let at_80 = m.oil_at(80.0 + ZERO_CELSIUS_K).density_kg_per_m3;
        assert!((at_80 - 870.0 / (1.0 + beta * 40.0)).abs() < 1e-12);
        // Mass kept: rho(T) V(T) is rho_40 V_40 where V grows linearly in T.
        let v_40 = 2.5e-3;
        let v_80 = v_40 * (1.0 + beta * 40.0);
        assert!((at_80 * v_80 - 870.0 * v_40).abs() < 1e-12);
    }

    #[test]
    fn standing_cools_the_oil_exponentially_and_the_gas_follows() {
        let m = model();
        let hot = Temperatures {
            oil_k: 60.0 + ZERO_CELSIUS_K,
            gas_k: 60.0 + ZERO_CELSIUS_K,
        };
        let tau_s = m.heat_capacity_j_per_k() / m.conductance_w_per_k();
        let after = m.at_rest(hot, 1.85e-3, 600.0);
        // Oil: T_amb + 40 e^(-t/tau), the closed form of the same heat balance.
        let expected = 20.0 + 40.0 * (-600.0 / tau_s).exp();
        assert!(
            (after.oil_c() - expected).abs() < 1e-6,
            "{} vs {expected}",
            after.oil_c()
        );
        // The gas, 10 s behind the oil, is within a fraction of a kelvin of it.
        assert!((after.gas_c() - after.oil_c()).abs() < 0.2, "{after:?}");
        assert!(after.gas_c() > after.oil_c());
        // No time, no change.
        assert_eq!(m.at_rest(hot, 1.85e-3, 0.0), hot);
    }
}
