//! Static equilibrium of the physical form: where the strut sits under the sprung weight, at what
//! gas pressure and volume, and whether that state exists in the accumulator at all.
//!
//! At rest the gas carries the sprung weight: p_s (A2 - A1) = m_s g. The polytropic law then gives
//! the gas volume V_s = V0 (P0 / p_s)^(1/r). When P0 exceeds p_s, V_s exceeds V0: the accumulator
//! would have to hold more gas than its charge volume, i.e. it is empty of oil and the strut rests
//! topped out on the accumulator's poppet. Eq. 7 extrapolated past V0 hides this; we refuse it
//! (`precharge_mode = "as_given"`) or choose the precharge so that the strut sits a chosen distance
//! into its gas travel (`precharge_mode = "derived"`).

use serde::Serialize;

use super::params::SuspensionParams;

/// The physical form's state at rest, with the actuator at home.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StaticEquilibrium {
    /// The precharge the physical form uses (the file's, or derived), Pa.
    pub precharge_pa: f64,
    /// Gas pressure at rest, m_s g / (A2 - A1), Pa.
    pub static_pressure_pa: f64,
    /// Gas volume at rest, m^3.
    pub gas_volume_m3: f64,
    /// Strut compression at rest, from the point where the gas volume is V0, m.
    pub compression_m: f64,
    /// Tire spring compression at rest, (m_s + m_u) g / k_t, m.
    pub tire_compression_m: f64,
    /// Tangent stiffness of the gas spring at rest (Eq. 11 there), N/m.
    pub stiffness_n_per_m: f64,
}

/// Why the physical form has no usable equilibrium.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EquilibriumError {
    /// With the precharge as given, the sprung weight cannot compress the gas below V0: at rest the
    /// accumulator would be empty of oil and the strut topped out.
    #[error(
        "variant {variant}: no static equilibrium inside the accumulator: the sprung weight needs {static_pressure_mpa:.2} MPa, \
         below the {precharge_mpa:.2} MPa precharge, so at rest the gas would expand to {gas_volume_l:.2} L in a \
         {charge_volume_l:.2} L accumulator (the strut would sit {extension_mm:.0} mm extended past the point where the \
         accumulator empties); set [gas] precharge_mode = \"derived\" with a static_compression_mm, or a precharge below \
         the static pressure"
    )]
    AccumulatorEmptyAtRest {
        /// The variant's name.
        variant: String,
        /// Gas pressure needed to carry the sprung weight, MPa.
        static_pressure_mpa: f64,
        /// The precharge P0, MPa (above the static pressure).
        precharge_mpa: f64,
        /// Gas volume the polytropic law gives at the static pressure, L (above V0).
        gas_volume_l: f64,
        /// The accumulator's charge volume V0, L.
        charge_volume_l: f64,
        /// How far past the empty-accumulator point the strut would sit, mm of extension.
        extension_mm: f64,
    },
}

/// Solves the physical form's static equilibrium for a validated parameter set (whose
/// validation has already refused a rest beyond the stroke).
pub fn static_equilibrium(p: &SuspensionParams) -> Result<StaticEquilibrium, EquilibriumError> {
    // Positive for every validated file: the rod is narrower than the piston.
    let area_m2 = p.areas().gas_m2();
    let v0_m3 = p.gas.charge_volume_l * 1e-3;
    let rest = p.rest_gas();
    if rest.gas_volume_m3 > v0_m3 {
        return Err(EquilibriumError::AccumulatorEmptyAtRest {
            variant: p.variant.name.clone(),
            static_pressure_mpa: rest.static_pressure_pa * 1e-6,
            precharge_mpa: rest.precharge_pa * 1e-6,
            gas_volume_l: rest.gas_volume_m3 * 1e3,
            charge_volume_l: v0_m3 * 1e3,
            extension_mm: -rest.compression_m * 1e3,
        });
    }
    Ok(StaticEquilibrium {
        precharge_pa: rest.precharge_pa,
        static_pressure_pa: rest.static_pressure_pa,
        gas_volume_m3: rest.gas_volume_m3,
        compression_m: rest.compression_m,
        tire_compression_m: p.static_tire_load_n() / p.tire.stiffness_n_per_m,
        stiffness_n_per_m: p.gas.polytropic_index * rest.static_pressure_pa * area_m2 * area_m2
            / rest.gas_volume_m3,
    })
}
