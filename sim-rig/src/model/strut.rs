//! The hydro-pneumatic strut's force laws, as printed in section 2.1.2 of the paper, in SI units:
//! the elastic force (Eq. 7), the damping force (Eq. 10), and their derivatives, the stiffness and
//! damping coefficients (Eqs. 11 and 12). Pure functions of the strut compression `x_m` (positive
//! when the strut shortens, measured from the point where the gas is at P0 and V0) and its rate
//! `x_dot_mps`; also the potential energies the energy checks need.
//!
//! The interpretation choices (which areas A1 and A2 are, how Eq. 10's mixed-unit denominator is
//! summed, the damping scale) are fixed when a [`Strut`] is built from the parameters.

use std::f64::consts::PI;

use super::params::{OrificeSum, SuspensionParams};

/// The strut's constants in SI units, derived once from a [`SuspensionParams`].
#[derive(Debug, Clone, PartialEq)]
pub struct Strut {
    /// A1, m^2.
    a1_m2: f64,
    /// A2, m^2.
    a2_m2: f64,
    /// A2 - A1, the area the gas pressure acts on, m^2.
    gas_area_m2: f64,
    /// P0, Pa.
    precharge_pa: f64,
    /// V0, m^3.
    charge_volume_m3: f64,
    /// r.
    polytropic_index: f64,
    /// Eq. 10's quadratic coefficient `s rho A2^3 / (2 [..]^2)` in rebound, at rest and in
    /// compression (sign x' = -1, 0, 1), N s^2/m^2: the bracket depends on x' only through its sign,
    /// so it is evaluated once here, not at every call.
    quadratic_n_s2_per_m2: [f64; 3],
    /// Eq. 10's linear coefficient `s 128 mu L A1 (A2 + A1) / (pi d_j^4)`, N s/m.
    laminar_n_s_per_m: f64,
    /// What Eq. 10's coefficients are made of besides the oil, to evaluate them at another
    /// oil state ([`Self::with_oil`]).
    holes: Holes,
}

/// The damping holes and the choices that make Eq. 10's coefficients with the oil's density and
/// viscosity.
#[derive(Debug, Clone, PartialEq)]
struct Holes {
    /// C_q A_z, m^2.
    orifice_m2: f64,
    /// d_j, m.
    slender_diameter_m: f64,
    /// L, m.
    slender_length_m: f64,
    /// The damping scale s.
    scale: f64,
    orifice_sum: OrificeSum,
}

impl Holes {
    /// Eq. 10's quadratic coefficients (rebound, rest, compression) and its laminar coefficient
    /// for an oil of `density_kg_per_m3` and `viscosity_pa_s`.
    fn coefficients(
        &self,
        a1_m2: f64,
        a2_m2: f64,
        density_kg_per_m3: f64,
        viscosity_pa_s: f64,
    ) -> ([f64; 3], f64) {
        let d_j_m = self.slender_diameter_m;
        let orifice_m2 = self.orifice_m2;
        // pi d_j^4 / (128 mu L) (m^3/(Pa s)).
        let conductance = PI * d_j_m.powi(4) / (128.0 * viscosity_pa_s * self.slender_length_m);
        // Eq. 10's bracket `C_q A_z + G (1/2 + 1/2 sign x')`: the check valve adds the slender
        // path in compression (x' > 0). Under `OrificeSum::OrificeOnly`, `C_q A_z` alone.
        let quadratic = |sign: f64| {
            let bracket = match self.orifice_sum {
                OrificeSum::AsPrinted => orifice_m2 + conductance * (0.5 + 0.5 * sign),
                OrificeSum::OrificeOnly => orifice_m2,
            };
            self.scale * density_kg_per_m3 * a2_m2.powi(3) / (2.0 * bracket * bracket)
        };
        (
            [quadratic(-1.0), quadratic(0.0), quadratic(1.0)],
            self.scale * a1_m2 * (a2_m2 + a1_m2) / conductance,
        )
    }
}

impl Strut {
    /// The strut of a suspension file, with the file's precharge and oil.
    pub fn from_params(p: &SuspensionParams) -> Self {
        let areas = p.areas();
        let (a1_m2, a2_m2) = (areas.a1_m2, areas.a2_m2);
        let d_z_m = p.orifices.thick_diameter_mm * 1e-3;
        let holes = Holes {
            // C_q A_z (m^2).
            orifice_m2: p.orifices.discharge_coefficient * PI * d_z_m * d_z_m / 4.0,
            slender_diameter_m: p.orifices.slender_diameter_mm * 1e-3,
            slender_length_m: p.orifices.slender_length_mm * 1e-3,
            scale: p.model.damping_scale,
            orifice_sum: p.model.orifice_sum,
        };
        let (quadratic_n_s2_per_m2, laminar_n_s_per_m) = holes.coefficients(
            a1_m2,
            a2_m2,
            p.oil.density_kg_per_m3,
            p.oil.dynamic_viscosity_pa_s,
        );
        Self {
            a1_m2,
            a2_m2,
            gas_area_m2: areas.gas_m2(),
            precharge_pa: p.gas.precharge_pressure_mpa * 1e6,
            charge_volume_m3: p.gas.charge_volume_l * 1e-3,
            polytropic_index: p.gas.polytropic_index,
            quadratic_n_s2_per_m2,
            laminar_n_s_per_m,
            holes,
        }
    }

    /// The same strut with its damping (Eqs. 10 and 12) for an oil of `density_kg_per_m3` and
    /// `viscosity_pa_s` (the thermal model's oil at its temperature).
    pub fn with_oil(&self, density_kg_per_m3: f64, viscosity_pa_s: f64) -> Self {
        let (quadratic_n_s2_per_m2, laminar_n_s_per_m) =
            self.holes
                .coefficients(self.a1_m2, self.a2_m2, density_kg_per_m3, viscosity_pa_s);
        Self {
            quadratic_n_s2_per_m2,
            laminar_n_s_per_m,
            ..self.clone()
        }
    }

    /// The same strut with another precharge (the physical form may derive its own).
    pub fn with_precharge(mut self, precharge_pa: f64) -> Self {
        self.precharge_pa = precharge_pa;
        self
    }

    /// A1, m^2.
    pub fn a1_m2(&self) -> f64 {
        self.a1_m2
    }

    /// A2, m^2.
    pub fn a2_m2(&self) -> f64 {
        self.a2_m2
    }

    /// A2 - A1, m^2.
    pub fn gas_area_m2(&self) -> f64 {
        self.gas_area_m2
    }

    /// P0, Pa.
    pub fn precharge_pa(&self) -> f64 {
        self.precharge_pa
    }

    /// V0, m^3.
    pub fn charge_volume_m3(&self) -> f64 {
        self.charge_volume_m3
    }

    /// Gas volume V = V0 - (A2 - A1) x, m^3.
    pub fn gas_volume_m3(&self, x_m: f64) -> f64 {
        self.charge_volume_m3 - self.gas_area_m2 * x_m
    }

    /// Gas volume (m^3) and pressure p = P0 (V0 / V)^r (Pa) at compression `x_m`.
    pub fn gas_state(&self, x_m: f64) -> (f64, f64) {
        let v = self.gas_volume_m3(x_m);
        // exp(r ln(V0 / V)) rather than powf: the hot path of every derivative evaluation, a
        // third cheaper here and within 5e-16 of powf over the whole stroke.
        let ratio = self.charge_volume_m3 / v;
        (
            v,
            self.precharge_pa * (self.polytropic_index * ratio.ln()).exp(),
        )
    }

    /// Gas pressure, Pa.
    pub fn gas_pressure_pa(&self, x_m: f64) -> f64 {
        self.gas_state(x_m).1
    }

    /// Eq. 7: F_k = P0 V0^r (A2 - A1) / [V0 - (A2 - A1) x]^r, N.
    pub fn elastic_force_n(&self, x_m: f64) -> f64 {
        self.gas_pressure_pa(x_m) * self.gas_area_m2
    }

    /// Eq. 11: k_s = r P0 V0^r (A2 - A1)^2 / [V0 - (A2 - A1) x]^(r+1) = dF_k/dx, N/m.
    pub fn stiffness_n_per_m(&self, x_m: f64) -> f64 {
        let (v, p) = self.gas_state(x_m);
        self.stiffness_from_gas_n_per_m(v, p)
    }

    /// Eq. 11 from a gas state already computed: r p (A2 - A1)^2 / V.
    pub fn stiffness_from_gas_n_per_m(&self, volume_m3: f64, pressure_pa: f64) -> f64 {
        self.polytropic_index * pressure_pa * self.gas_area_m2 * self.gas_area_m2 / volume_m3
    }

    /// Eq. 10's quadratic coefficient for the sign of `x_dot_mps`.
    fn quadratic(&self, x_dot_mps: f64) -> f64 {
        let i = if x_dot_mps > 0.0 {
            2
        } else if x_dot_mps < 0.0 {
            0
        } else {
            1
        };
        self.quadratic_n_s2_per_m2[i]
    }

    /// Eq. 10's linear (laminar) coefficient, times the damping scale, N s/m.
    pub fn laminar_coefficient_n_s_per_m(&self) -> f64 {
        self.laminar_n_s_per_m
    }

    /// Eq. 10 (times the damping scale), N; positive when it resists compression (x' > 0).
    pub fn damping_force_n(&self, x_dot_mps: f64) -> f64 {
        (self.quadratic(x_dot_mps) * x_dot_mps.abs() + self.laminar_n_s_per_m) * x_dot_mps
    }

    /// Eq. 12 (times the damping scale) = dF_c/dx', N s/m.
    pub fn damping_coefficient_n_s_per_m(&self, x_dot_mps: f64) -> f64 {
        2.0 * self.quadratic(x_dot_mps) * x_dot_mps.abs() + self.laminar_n_s_per_m
    }

    /// The gas law's constants: precharge P0 (Pa), charge volume V0 (m^3), polytropic index r.
    fn gas_law(&self) -> (f64, f64, f64) {
        (
            self.precharge_pa,
            self.charge_volume_m3,
            self.polytropic_index,
        )
    }

    /// Integral of Eq. 7 from 0 to x: the gas energy stored by compressing the strut by x, J.
    pub fn elastic_energy_j(&self, x_m: f64) -> f64 {
        let (p0, v0, r) = self.gas_law();
        let v = self.gas_volume_m3(x_m);
        if is_isothermal(r) {
            p0 * v0 * (v0 / v).ln()
        } else {
            p0 * v0.powf(r) * (v.powf(1.0 - r) - v0.powf(1.0 - r)) / (r - 1.0)
        }
    }

    /// Integral of k_s(xi) xi from 0 to x: the potential of the paper form's spring force
    /// k_s(x) x, J. (The paper form multiplies Eq. 11 by the deflection, which is not Eq. 7.)
    pub fn paper_spring_energy_j(&self, x_m: f64) -> f64 {
        let (p0, v0, r) = self.gas_law();
        let v = self.gas_volume_m3(x_m);
        // With u = V0 - A xi: k_s xi dxi = -r P0 V0^r (V0 u^(-r-1) - u^(-r)) du.
        let antiderivative = |u: f64| {
            if is_isothermal(r) {
                p0 * v0 * (v0 / u + u.ln())
            } else {
                r * p0 * v0.powf(r) * (v0 * u.powf(-r) / r - u.powf(1.0 - r) / (r - 1.0))
            }
        };
        antiderivative(v) - antiderivative(v0)
    }
}

/// r = 1 needs the logarithmic antiderivatives; below 1e-9 the power forms lose all precision.
fn is_isothermal(r: f64) -> bool {
    (r - 1.0).abs() < 1e-9
}

#[cfg(test)]
mod tests {
    use super::*;

    fn strut(r: f64) -> Strut {
        let text = include_str!("../../../rig-configs/suspensions/original.toml");
        let mut p = SuspensionParams::from_toml_str("original.toml", text).unwrap();
        p.gas.polytropic_index = r;
        Strut::from_params(&p)
    }

    fn circle(d_m: f64) -> f64 {
        PI * d_m * d_m / 4.0
    }

    /// Composite Simpson over [0, x] with n (even) panels.
    fn simpson(f: impl Fn(f64) -> f64, x: f64, n: usize) -> f64 {
        let h = x / n as f64;
        let inner: f64 = (1..n)
            .map(|i| f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 })
            .sum();
        (f(0.0) + inner + f(x)) * h / 3.0
    }

    #[test]
    fn the_gas_law_agrees_with_powf() {
        let s = strut(1.4);
        for x in [-0.3, -0.01, 0.0, 0.2, 0.9] {
            let v = s.gas_volume_m3(x);
            let exact = 12e6 * (2.5e-3 / v).powf(1.4);
            assert!(
                (s.gas_pressure_pa(x) - exact).abs() <= 1e-15 * exact,
                "x {x}"
            );
        }
    }

    #[test]
    fn eq7_at_rest_is_precharge_times_area() {
        let s = strut(1.4);
        let annulus = circle(0.063) - circle(0.035);
        assert!((s.gas_area_m2() - annulus).abs() < 1e-15);
        assert!((s.elastic_force_n(0.0) - 12e6 * annulus).abs() < 1e-9);
    }

    #[test]
    fn eq11_is_the_derivative_of_eq7() {
        for r in [1.0, 1.4] {
            let s = strut(r);
            for x in [-0.1, 0.0, 0.05, 0.2] {
                let h = 1e-6;
                let numeric = (s.elastic_force_n(x + h) - s.elastic_force_n(x - h)) / (2.0 * h);
                let k = s.stiffness_n_per_m(x);
                assert!(
                    (numeric - k).abs() / k < 1e-7,
                    "r {r} x {x}: {numeric} vs {k}"
                );
            }
        }
    }

    #[test]
    fn eq12_is_the_derivative_of_eq10_away_from_zero() {
        let s = strut(1.4);
        for v in [-1.0, -0.1, 0.05, 0.7] {
            let h = 1e-7;
            let numeric = (s.damping_force_n(v + h) - s.damping_force_n(v - h)) / (2.0 * h);
            let c = s.damping_coefficient_n_s_per_m(v);
            assert!((numeric - c).abs() / c < 1e-6, "v {v}: {numeric} vs {c}");
        }
    }

    #[test]
    fn eq10_matches_a_hand_evaluation_at_one_metre_per_second() {
        // rho A2^3 / (2 (C_q A_z + G)^2) + 128 mu L A1 (A2 + A1) / (pi d_j^4), evaluated term by term.
        let s = strut(1.4);
        let a2 = circle(0.063);
        let a1 = circle(0.035);
        let g = PI * 0.004f64.powi(4) / (128.0 * 0.04 * 0.02);
        let d = 0.82 * circle(0.004) + g;
        let expected = 870.0 * a2.powi(3) / (2.0 * d * d) + a1 * (a2 + a1) / g;
        assert!((s.damping_force_n(1.0) - expected).abs() < 1e-6);
        // About 124 kN, the figure an independent implementation of the printed equation gives.
        assert!(
            (s.damping_force_n(1.0) - 124.4e3).abs() < 1.0e3,
            "{}",
            s.damping_force_n(1.0)
        );
        // Rebound: the check valve closes, so the bracket loses G and the force is (slightly) larger.
        assert!(-s.damping_force_n(-1.0) > s.damping_force_n(1.0));
    }

    #[test]
    fn energies_integrate_their_forces() {
        for r in [1.0, 1.4] {
            let s = strut(r);
            for x in [-0.15, 0.08, 0.3] {
                let gas = simpson(|xi| s.elastic_force_n(xi), x, 2000);
                assert!((s.elastic_energy_j(x) - gas).abs() < 1e-9 * gas.abs().max(1.0));
                let paper = simpson(|xi| s.stiffness_n_per_m(xi) * xi, x, 2000);
                assert!(
                    (s.paper_spring_energy_j(x) - paper).abs() < 1e-8 * paper.abs().max(1.0),
                    "r {r} x {x}: {} vs {paper}",
                    s.paper_spring_energy_j(x)
                );
            }
        }
    }
}
