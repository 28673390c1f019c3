//! The suspension file: one variant's parameters as written in `rig-configs/suspensions/*.toml`
//! (units in every key, `deny_unknown_fields`), its validation, and loading from disk.
//!
//! Every constant the model uses is a field here, including the ones the paper leaves out (gas
//! polytropic index, oil density and viscosity, slender-orifice length, tire damping) and the
//! interpretation choices its equations force on an implementer ([`ModelChoices`]). Nothing has a
//! serde default: a file states every value, so a result can always be traced to its inputs.

use std::f64::consts::PI;
use std::path::Path;

use super::{ConfigError, Issue, Validate, join_path};
use serde::{Deserialize, Serialize};

/// One suspension variant, as read from its TOML file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuspensionParams {
    /// The variant's name and where its numbers come from.
    pub variant: Variant,
    /// The sprung and unsprung masses.
    pub masses: Masses,
    /// The hydraulic cylinder's diameters, stroke and static position.
    pub strut: StrutGeometry,
    /// The accumulator's nitrogen charge.
    pub gas: Gas,
    /// The damping holes between cylinder and accumulator.
    pub orifices: Orifices,
    /// The hydraulic oil's density and viscosity.
    pub oil: Oil,
    /// The tire's stiffness and damping (on the bench, a coil spring).
    pub tire: Tire,
    /// How the paper's ambiguous equations are read (see `docs/model.md`).
    pub model: ModelChoices,
    /// The oil's and the gas's temperatures (`docs/model.md`, "Thermal model"). Absent, or
    /// present with `enabled = false`, the model is the isothermal one of the paper: the only
    /// optional section, so that files written before it still mean what they meant.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thermal: Option<Thermal>,
}

/// `[variant]`: which suspension this file describes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variant {
    /// Short identifier used in reports and recordings (`original`, `optimized`).
    pub name: String,
    /// Where the numbers come from.
    pub description: String,
}

/// `[masses]`: the quarter car's two masses (paper Table 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Masses {
    /// m_s, the bench's mass block (Table 1: sprung mass of a single wheel).
    pub sprung_mass_kg: f64,
    /// m_u, the unsprung plate between tire spring and cylinder (Table 1).
    pub unsprung_mass_kg: f64,
}

/// `[strut]`: the hydraulic cylinder's geometry (paper Table 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StrutGeometry {
    /// d2, hydraulic cylinder inner diameter.
    pub piston_diameter_mm: f64,
    /// d1, piston rod diameter.
    pub rod_diameter_mm: f64,
    /// S, cylinder stroke (Table 1); the model refuses to travel past either end.
    pub stroke_mm: f64,
    /// Piston position within the stroke at static equilibrium, measured from full extension.
    pub static_position_mm: f64,
}

/// `[gas]`: the accumulator's nitrogen charge (paper Table 2), and how the model derives its
/// precharge.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gas {
    /// P0, accumulator precharge (Table 2). The paper form uses it as the pressure at rest.
    pub precharge_pressure_mpa: f64,
    /// V0, accumulator charging volume: the gas volume at P0, and the most gas the accumulator holds.
    pub charge_volume_l: f64,
    /// r, polytropic index of the nitrogen charge (1 isothermal, 1.4 adiabatic).
    pub polytropic_index: f64,
    /// How the physical form gets its precharge: from `precharge_pressure_mpa`, or derived from the
    /// static load and `static_compression_mm`.
    pub precharge_mode: PrechargeMode,
    /// Strut compression at rest, measured from the point where the accumulator holds no oil (gas
    /// volume = V0), at most `stroke_mm`. Used by `precharge_mode = "derived"`.
    pub static_compression_mm: f64,
}

/// Where the physical form's precharge P0 comes from ([`Gas::precharge_mode`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PrechargeMode {
    /// Use `precharge_pressure_mpa` as given; an equilibrium that needs more gas than V0 is an error.
    AsGiven,
    /// P0 = p_static (1 - A x_static / V0)^r, so the strut sits `static_compression_mm` compressed.
    Derived,
}

/// `[orifices]`: the damping holes between cylinder and accumulator (paper Table 2, Eq. 10).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Orifices {
    /// d_z, damping hole 4 (thick-walled orifice, turbulent).
    pub thick_diameter_mm: f64,
    /// d_j, damping holes 5 and 7 (slender orifices, laminar).
    pub slender_diameter_mm: f64,
    /// L, the slender orifices' length (the paper's "overflow length").
    pub slender_length_mm: f64,
    /// C_q, flow coefficient of the thick orifice (the paper gives 0.82).
    pub discharge_coefficient: f64,
}

/// `[oil]`: the hydraulic oil, whose values the paper does not give.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Oil {
    /// rho.
    pub density_kg_per_m3: f64,
    /// mu.
    pub dynamic_viscosity_pa_s: f64,
}

/// `[thermal]`: the strut's heat balance, the oil's viscosity and density against temperature, and
/// the accumulator gas's temperature. The `[oil]` values are the oil's at 40 C, the first anchor of
/// the viscosity law.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Thermal {
    /// Whether the model integrates the temperatures; `false` is the isothermal model exactly.
    pub enabled: bool,
    /// The air around the strut, which the oil cools to.
    pub ambient_temperature_c: f64,
    /// Oil and gas temperature at the start of a run; the rest state the sensors are zeroed on.
    pub initial_temperature_c: f64,
    /// The oil in the cylinder, the accumulator and the pipes, at 40 C.
    pub oil_volume_l: f64,
    /// The oil's specific heat capacity.
    pub oil_specific_heat_j_per_kg_k: f64,
    /// The heat capacity of the steel (cylinder, rod, accumulator shell) that is at the oil's
    /// temperature.
    pub wall_heat_capacity_j_per_k: f64,
    /// Convection plus radiation from the strut's outer surface to the ambient.
    pub heat_transfer_coefficient_w_per_m2_k: f64,
    /// The strut's outer surface that exchanges heat with the ambient.
    pub surface_area_m2: f64,
    /// The oil's volumetric thermal expansion coefficient: density `rho_40 / (1 + beta (T - 40))`.
    pub oil_expansion_per_k: f64,
    /// The oil's kinematic viscosity at 100 C, the viscosity law's second anchor (ASTM D341).
    pub oil_viscosity_100c_mm2_s: f64,
    /// The time constant of the heat exchange between the accumulator's gas and the oil.
    pub gas_time_constant_s: f64,
}

/// The oil's temperature at which `[oil]` gives its density and viscosity (ISO 3448's reference).
pub const OIL_REFERENCE_TEMPERATURE_C: f64 = 40.0;

impl Thermal {
    /// Total heat capacity at the oil's temperature: oil mass times specific heat, plus the
    /// walls, J/K.
    pub fn heat_capacity_j_per_k(&self, oil: &Oil) -> f64 {
        self.oil_volume_l * 1e-3 * oil.density_kg_per_m3 * self.oil_specific_heat_j_per_kg_k
            + self.wall_heat_capacity_j_per_k
    }

    /// Heat conductance to the ambient, h A, W/K.
    pub fn conductance_w_per_k(&self) -> f64 {
        self.heat_transfer_coefficient_w_per_m2_k * self.surface_area_m2
    }

    /// The oil's cooling time constant C / (h A), s (infinite for an insulated strut).
    pub fn cooling_time_constant_s(&self, oil: &Oil) -> f64 {
        self.heat_capacity_j_per_k(oil) / self.conductance_w_per_k()
    }
}

/// `[tire]`: the tire, between the road (the actuator) and the unsprung mass.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tire {
    /// k_t; on the bench a coil spring (section 3.2).
    pub stiffness_n_per_m: f64,
    /// c_t.
    pub damping_n_s_per_m: f64,
}

/// The decisions the printed equations leave to the implementer; see `docs/model.md`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelChoices {
    /// Which areas A1 and A2 denote.
    pub area_reading: AreaReading,
    /// Which relative displacement the paper form's k_s(x) and c_s(x') are evaluated at.
    pub paper_compression_sign: CompressionSign,
    /// How Eq. 10's denominator `C_q A_z + pi d_j^4 / (128 mu L)` is evaluated.
    pub orifice_sum: OrificeSum,
    /// Multiplies the whole damping force (Eq. 10) and coefficient (Eq. 12); 1 is the paper.
    pub damping_scale: f64,
    /// g, for the physical form.
    pub gravity_mps2: f64,
}

/// Which cross-section areas the paper's A1 and A2 denote ([`ModelChoices::area_reading`]); the
/// paper's text allows both readings.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AreaReading {
    /// A2 = pi d2^2 / 4 (piston), A1 = pi d1^2 / 4 (rod): the gas acts on the annulus A2 - A1.
    Annulus,
    /// A2 = pi d2^2 / 4 (piston), A1 = pi (d2^2 - d1^2) / 4 (annulus): the gas acts on the rod area.
    Rod,
}

/// Which relative displacement the paper form's stiffness and damping are evaluated at
/// ([`ModelChoices::paper_compression_sign`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CompressionSign {
    /// x = x_u - x_s: the gas stiffens as the strut is compressed.
    Physical,
    /// x = x_s - x_u, literally the argument Eq. 13 multiplies: the gas stiffens in rebound.
    AsPrinted,
}

/// How Eq. 10's denominator is evaluated ([`ModelChoices::orifice_sum`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OrificeSum {
    /// Add the laminar conductance (m^3/(Pa s)) to the orifice area (m^2) numerically in SI units,
    /// as printed. Dimensionally wrong; numerically it changes the sum by well under 1 %.
    AsPrinted,
    /// Drop the conductance: the denominator is `C_q A_z` alone (dimensionally consistent).
    OrificeOnly,
}

/// Cross-section areas of the strut in m^2, under an [`AreaReading`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrutAreas {
    /// A1.
    pub a1_m2: f64,
    /// A2.
    pub a2_m2: f64,
}

impl StrutAreas {
    /// A2 - A1, the area the gas pressure acts on (Eq. 7).
    pub fn gas_m2(&self) -> f64 {
        self.a2_m2 - self.a1_m2
    }
}

/// Area of a circle of diameter `d_mm`, in m^2.
pub fn circle_area_m2(d_mm: f64) -> f64 {
    let d_m = d_mm * 1e-3;
    PI * d_m * d_m / 4.0
}

impl SuspensionParams {
    /// A1 and A2 under the file's area reading.
    pub fn areas(&self) -> StrutAreas {
        let piston = circle_area_m2(self.strut.piston_diameter_mm);
        let rod = circle_area_m2(self.strut.rod_diameter_mm);
        match self.model.area_reading {
            AreaReading::Annulus => StrutAreas {
                a1_m2: rod,
                a2_m2: piston,
            },
            AreaReading::Rod => StrutAreas {
                a1_m2: piston - rod,
                a2_m2: piston,
            },
        }
    }

    /// m_s g, the static load on the strut in the physical form.
    pub fn sprung_weight_n(&self) -> f64 {
        self.masses.sprung_mass_kg * self.model.gravity_mps2
    }

    /// (m_s + m_u) g, the static load on the tire: the tire leaves the ground when its dynamic
    /// load unloads more than this.
    pub fn static_tire_load_n(&self) -> f64 {
        (self.masses.sprung_mass_kg + self.masses.unsprung_mass_kg) * self.model.gravity_mps2
    }

    /// Where the gas rests under the sprung weight (the physical form's static equilibrium, as
    /// the precharge mode gives it): p_s (A2 - A1) = m_s g, and the polytropic law from P0 and
    /// V0 (`as_given`) or from the chosen compression (`derived`).
    pub fn rest_gas(&self) -> RestGas {
        let area_m2 = self.areas().gas_m2();
        let r = self.gas.polytropic_index;
        let v0_m3 = self.gas.charge_volume_l * 1e-3;
        let static_pressure_pa = self.sprung_weight_n() / area_m2;
        let (precharge_pa, gas_volume_m3) = match self.gas.precharge_mode {
            PrechargeMode::AsGiven => {
                let p0 = self.gas.precharge_pressure_mpa * 1e6;
                (p0, v0_m3 * (p0 / static_pressure_pa).powf(1.0 / r))
            }
            PrechargeMode::Derived => {
                let v_s = v0_m3 - area_m2 * self.gas.static_compression_mm * 1e-3;
                (static_pressure_pa * (v_s / v0_m3).powf(r), v_s)
            }
        };
        RestGas {
            precharge_pa,
            static_pressure_pa,
            gas_volume_m3,
            compression_m: (v0_m3 - gas_volume_m3) / area_m2,
        }
    }

    /// Parses and validates a suspension file's text; `file` names it in the problems.
    pub fn from_toml_str(file: &str, text: &str) -> Result<Self, ConfigError> {
        super::from_toml_str(file, text)
    }

    /// Reads, parses and validates a suspension file; every problem is reported as
    /// `file:line:column: field: message`.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        super::load_toml(path)
    }
}

/// The gas at rest under the sprung weight ([`SuspensionParams::rest_gas`]), SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RestGas {
    /// The precharge P0 the physical form uses (the file's, or derived), Pa.
    pub precharge_pa: f64,
    /// m_s g / (A2 - A1), Pa.
    pub static_pressure_pa: f64,
    /// Gas volume at rest, m^3 (above V0 when the precharge alone carries more than the weight).
    pub gas_volume_m3: f64,
    /// Strut compression at rest from the point where the gas volume is V0, m (negative when
    /// the accumulator would be empty of oil at rest).
    pub compression_m: f64,
}

/// Pushes an issue unless `value` is finite and strictly positive.
fn require_positive(issues: &mut Vec<Issue>, field: String, value: f64) {
    if !(value.is_finite() && value > 0.0) {
        issues.push(Issue::new(field, format!("must be > 0, got {value}")));
    }
}

/// Pushes an issue unless `value` is finite and not negative.
fn require_non_negative(issues: &mut Vec<Issue>, field: String, value: f64) {
    if !(value.is_finite() && value >= 0.0) {
        issues.push(Issue::new(field, format!("must be >= 0, got {value}")));
    }
}

impl Validate for SuspensionParams {
    fn validate(&self, path: &str, issues: &mut Vec<Issue>) {
        let at = |section: &str, key: &str| join_path(&join_path(path, section), key);
        let issues_before = issues.len();

        if self.variant.name.trim().is_empty() {
            issues.push(Issue::new(at("variant", "name"), "must not be empty"));
        }

        require_positive(
            issues,
            at("masses", "sprung_mass_kg"),
            self.masses.sprung_mass_kg,
        );
        require_positive(
            issues,
            at("masses", "unsprung_mass_kg"),
            self.masses.unsprung_mass_kg,
        );

        let s = &self.strut;
        require_positive(
            issues,
            at("strut", "piston_diameter_mm"),
            s.piston_diameter_mm,
        );
        require_positive(issues, at("strut", "rod_diameter_mm"), s.rod_diameter_mm);
        if s.rod_diameter_mm >= s.piston_diameter_mm {
            issues.push(Issue::new(
                at("strut", "rod_diameter_mm"),
                format!(
                    "rod diameter {} mm must be smaller than the piston diameter {} mm",
                    s.rod_diameter_mm, s.piston_diameter_mm
                ),
            ));
        }
        require_positive(issues, at("strut", "stroke_mm"), s.stroke_mm);
        if !(s.static_position_mm.is_finite()
            && s.static_position_mm > 0.0
            && s.static_position_mm < s.stroke_mm)
        {
            issues.push(Issue::new(
                at("strut", "static_position_mm"),
                format!(
                    "must lie strictly inside the stroke (0, {}) mm, got {}",
                    s.stroke_mm, s.static_position_mm
                ),
            ));
        }

        let g = &self.gas;
        require_positive(
            issues,
            at("gas", "precharge_pressure_mpa"),
            g.precharge_pressure_mpa,
        );
        require_positive(issues, at("gas", "charge_volume_l"), g.charge_volume_l);
        // Between isothermal (1) and a monatomic gas's adiabatic index (5/3).
        if !(g.polytropic_index.is_finite() && (1.0..=5.0 / 3.0).contains(&g.polytropic_index)) {
            issues.push(Issue::new(
                at("gas", "polytropic_index"),
                format!(
                    "must be between 1 (isothermal) and 1.67, got {}",
                    g.polytropic_index
                ),
            ));
        }
        require_non_negative(
            issues,
            at("gas", "static_compression_mm"),
            g.static_compression_mm,
        );
        let gas_area_m2 = self.areas().gas_m2();
        let stroke_gas_m3 = gas_area_m2 * g.static_compression_mm * 1e-3;
        if g.precharge_mode == PrechargeMode::Derived
            && gas_area_m2 > 0.0
            && stroke_gas_m3 >= g.charge_volume_l * 1e-3
        {
            issues.push(Issue::new(
                at("gas", "static_compression_mm"),
                format!(
                    "{} mm of compression displaces {:.3} L, all of the {} L charge volume: no gas would be left at rest",
                    g.static_compression_mm,
                    stroke_gas_m3 * 1e3,
                    g.charge_volume_l
                ),
            ));
        }

        let o = &self.orifices;
        require_positive(
            issues,
            at("orifices", "thick_diameter_mm"),
            o.thick_diameter_mm,
        );
        require_positive(
            issues,
            at("orifices", "slender_diameter_mm"),
            o.slender_diameter_mm,
        );
        require_positive(
            issues,
            at("orifices", "slender_length_mm"),
            o.slender_length_mm,
        );
        if !(o.discharge_coefficient.is_finite()
            && o.discharge_coefficient > 0.0
            && o.discharge_coefficient <= 1.0)
        {
            issues.push(Issue::new(
                at("orifices", "discharge_coefficient"),
                format!("must be in (0, 1], got {}", o.discharge_coefficient),
            ));
        }
        if o.thick_diameter_mm >= s.piston_diameter_mm {
            issues.push(Issue::new(
                at("orifices", "thick_diameter_mm"),
                format!(
                    "orifice {} mm must be smaller than the piston {} mm",
                    o.thick_diameter_mm, s.piston_diameter_mm
                ),
            ));
        }

        require_positive(
            issues,
            at("oil", "density_kg_per_m3"),
            self.oil.density_kg_per_m3,
        );
        require_positive(
            issues,
            at("oil", "dynamic_viscosity_pa_s"),
            self.oil.dynamic_viscosity_pa_s,
        );

        require_positive(
            issues,
            at("tire", "stiffness_n_per_m"),
            self.tire.stiffness_n_per_m,
        );
        require_non_negative(
            issues,
            at("tire", "damping_n_s_per_m"),
            self.tire.damping_n_s_per_m,
        );

        require_non_negative(
            issues,
            at("model", "damping_scale"),
            self.model.damping_scale,
        );
        require_positive(issues, at("model", "gravity_mps2"), self.model.gravity_mps2);

        if let Some(t) = &self.thermal {
            validate_thermal(t, &self.oil, &join_path(path, "thermal"), issues);
        }

        // Only on values that are each valid, so that the numbers in the message mean something.
        if issues.len() == issues_before {
            check_rest_within_stroke(self, path, issues);
        }
    }
}

/// The `[thermal]` section's bounds (`rig_core::limits`, documented in `docs/limits.md`).
fn validate_thermal(t: &Thermal, oil: &Oil, path: &str, issues: &mut Vec<Issue>) {
    use crate::limits;
    let at = |key: &str| join_path(path, key);
    let before = issues.len();
    let bounded = [
        (
            &limits::AMBIENT_TEMPERATURE_C,
            "ambient_temperature_c",
            t.ambient_temperature_c,
        ),
        (
            &limits::OIL_TEMPERATURE_C,
            "initial_temperature_c",
            t.initial_temperature_c,
        ),
        (&limits::OIL_VOLUME_L, "oil_volume_l", t.oil_volume_l),
        (
            &limits::OIL_SPECIFIC_HEAT_J_PER_KG_K,
            "oil_specific_heat_j_per_kg_k",
            t.oil_specific_heat_j_per_kg_k,
        ),
        (
            &limits::WALL_HEAT_CAPACITY_J_PER_K,
            "wall_heat_capacity_j_per_k",
            t.wall_heat_capacity_j_per_k,
        ),
        (
            &limits::HEAT_TRANSFER_COEFFICIENT_W_PER_M2_K,
            "heat_transfer_coefficient_w_per_m2_k",
            t.heat_transfer_coefficient_w_per_m2_k,
        ),
        (
            &limits::SURFACE_AREA_M2,
            "surface_area_m2",
            t.surface_area_m2,
        ),
        (
            &limits::OIL_EXPANSION_PER_K,
            "oil_expansion_per_k",
            t.oil_expansion_per_k,
        ),
        (
            &limits::OIL_VISCOSITY_100C_MM2_S,
            "oil_viscosity_100c_mm2_s",
            t.oil_viscosity_100c_mm2_s,
        ),
        (
            &limits::GAS_TIME_CONSTANT_S,
            "gas_time_constant_s",
            t.gas_time_constant_s,
        ),
    ];
    for (bound, key, value) in bounded {
        bound.check(issues, at(key), value);
    }
    let viscosity_100c_ok = limits::OIL_VISCOSITY_100C_MM2_S.contains(t.oil_viscosity_100c_mm2_s);
    let viscosity_40c_mm2_s = oil.dynamic_viscosity_pa_s / oil.density_kg_per_m3 * 1e6;
    // Only below a finite 40 C value (an `[oil]` value its own checks refuse may make it NaN).
    let thins = viscosity_40c_mm2_s.is_finite() && t.oil_viscosity_100c_mm2_s < viscosity_40c_mm2_s;
    if viscosity_100c_ok && !thins {
        issues.push(Issue::new(
            at("oil_viscosity_100c_mm2_s"),
            format!(
                "{} mm^2/s must be below the oil's 40 C viscosity, {viscosity_40c_mm2_s:.2} mm^2/s \
                 ([oil] dynamic_viscosity_pa_s / density_kg_per_m3): an oil thins as it warms",
                t.oil_viscosity_100c_mm2_s
            ),
        ));
    }
    // The derived time constant only means something when its inputs are each valid.
    if issues.len() == before && oil.density_kg_per_m3 > 0.0 {
        let tau_s = t.cooling_time_constant_s(oil);
        if !limits::COOLING_TIME_CONSTANT_S.contains(tau_s) {
            issues.push(Issue::new(
                at("heat_transfer_coefficient_w_per_m2_k"),
                format!(
                    "with {:.1} J/K of heat capacity and h A = {:.3} W/K the oil's cooling time \
                     constant is {}",
                    t.heat_capacity_j_per_k(oil),
                    t.conductance_w_per_k(),
                    limits::COOLING_TIME_CONSTANT_S.refusal(tau_s)
                ),
            ));
        }
    }
}

/// The strut must carry the sprung weight inside its stroke: the oil the accumulator holds at
/// rest, (A2 - A1) x_rest, is what the cylinder displaced from the point where it was empty, so
/// the rest compression cannot exceed the stroke (whatever the form integrated: a strut that
/// cannot carry its load is no strut). A rest below 0 (the accumulator empty) is the physical
/// form's equilibrium error, with its own explanation.
fn check_rest_within_stroke(p: &SuspensionParams, path: &str, issues: &mut Vec<Issue>) {
    let rest = p.rest_gas();
    let stroke_mm = p.strut.stroke_mm;
    let compression_mm = rest.compression_m * 1e3;
    // NaN (from values the other checks refuse) is not beyond the stroke.
    if compression_mm.is_nan() || compression_mm <= stroke_mm {
        return;
    }
    let field = |key: &str| join_path(&join_path(path, "gas"), key);
    let g = &p.gas;
    let issue = match g.precharge_mode {
        PrechargeMode::Derived => Issue::new(
            field("static_compression_mm"),
            format!(
                "{} mm of compression at rest is beyond the {stroke_mm} mm stroke \
                 ([strut] stroke_mm): the cylinder cannot travel that far into its gas spring",
                g.static_compression_mm
            ),
        ),
        PrechargeMode::AsGiven => {
            // The precharge that would put the rest exactly at full compression.
            let v0_m3 = g.charge_volume_l * 1e-3;
            let v_end_m3 = v0_m3 - p.areas().gas_m2() * stroke_mm * 1e-3;
            let minimum_mpa =
                rest.static_pressure_pa * (v_end_m3 / v0_m3).powf(g.polytropic_index) * 1e-6;
            Issue::new(
                field("precharge_pressure_mpa"),
                format!(
                    "{} MPa carries the {:.0} N sprung weight ({:.2} MPa on A2 - A1) only \
                     with the gas compressed to {:.3} L of its {} L, {compression_mm:.0} mm of \
                     compression at rest, beyond the {stroke_mm} mm stroke ([strut] stroke_mm); \
                     a precharge of at least {minimum_mpa:.2} MPa rests inside it",
                    g.precharge_pressure_mpa,
                    p.sprung_weight_n(),
                    rest.static_pressure_pa * 1e-6,
                    rest.gas_volume_m3 * 1e3,
                    g.charge_volume_l
                ),
            )
        }
    };
    issues.push(issue);
}
