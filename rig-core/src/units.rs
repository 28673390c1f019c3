//! The units a sensor may report in and their factors to and from SI: one table for the rig
//! config's validation, rigd's acquisition (a DBC value to SI), the emulated DAQ (SI to the DBC
//! value) and the optimizer's sensor bands (`sim-rig optimize --rig`).
//!
//! Displacement sensors (every role but the accelerometer) report in `m`, `mm` or `um`; the
//! accelerometer in `m/s^2`, `mm/s^2` (also written `m/s2`, `mm/s2`) or `g` (standard gravity).

use crate::config::SensorRole;

/// Standard gravity (CGPM 1901), for accelerometers that report in g, m/s^2.
pub const STANDARD_GRAVITY_MPS2: f64 = 9.80665;

/// A unit's two factors: `si = value * to_si` and `value = si * from_si`. Both are written out, not
/// one computed as the other's reciprocal, so each is the double nearest its exact decimal value
/// (`1.0 / 1e-6` is not `1e6`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitFactors {
    /// From the unit to SI.
    pub to_si: f64,
    /// From SI to the unit.
    pub from_si: f64,
}

const fn factors(to_si: f64, from_si: f64) -> UnitFactors {
    UnitFactors { to_si, from_si }
}

const DISPLACEMENT: &[(&str, UnitFactors)] = &[
    ("m", factors(1.0, 1.0)),
    ("mm", factors(1e-3, 1e3)),
    ("um", factors(1e-6, 1e6)),
];

const ACCELERATION: &[(&str, UnitFactors)] = &[
    ("m/s^2", factors(1.0, 1.0)),
    ("m/s2", factors(1.0, 1.0)),
    ("mm/s^2", factors(1e-3, 1e3)),
    ("mm/s2", factors(1e-3, 1e3)),
    (
        "g",
        factors(STANDARD_GRAVITY_MPS2, 1.0 / STANDARD_GRAVITY_MPS2),
    ),
];

fn table(role: SensorRole) -> &'static [(&'static str, UnitFactors)] {
    match role {
        SensorRole::BodyAcceleration => ACCELERATION,
        SensorRole::SprungDisplacement
        | SensorRole::SuspensionDeflection
        | SensorRole::TireDeflection => DISPLACEMENT,
    }
}

/// The factors of `unit` for a sensor of `role`, or `None` when a sensor of that role cannot
/// report in it (a displacement in `g`, say).
pub fn sensor_unit(role: SensorRole, unit: &str) -> Option<UnitFactors> {
    table(role)
        .iter()
        .find(|(name, _)| *name == unit)
        .map(|(_, f)| *f)
}

/// The units a sensor of `role` may report in, for error messages: `m, mm, um`.
pub fn known_units(role: SensorRole) -> String {
    let names: Vec<&str> = table(role).iter().map(|(name, _)| *name).collect();
    names.join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factors_are_exact_reciprocals_where_the_decimals_are() {
        for role in SensorRole::ALL {
            for (name, f) in table(role) {
                let product = f.to_si * f.from_si;
                assert!(
                    (product - 1.0).abs() <= 2.0 * f64::EPSILON,
                    "{name}: {product}"
                );
            }
        }
        assert_eq!(
            sensor_unit(SensorRole::TireDeflection, "mm").unwrap().to_si,
            1e-3
        );
        assert_eq!(
            sensor_unit(SensorRole::TireDeflection, "um")
                .unwrap()
                .from_si,
            1e6
        );
        assert_eq!(
            sensor_unit(SensorRole::BodyAcceleration, "g")
                .unwrap()
                .to_si,
            9.80665
        );
    }

    #[test]
    fn a_unit_of_the_other_quantity_is_refused() {
        assert_eq!(sensor_unit(SensorRole::SprungDisplacement, "g"), None);
        assert_eq!(sensor_unit(SensorRole::BodyAcceleration, "mm"), None);
        assert_eq!(sensor_unit(SensorRole::TireDeflection, "furlong"), None);
        assert_eq!(known_units(SensorRole::SuspensionDeflection), "m, mm, um");
    }
}
