//! A float in the JSON of a recording, which has no NaN or infinity: a non-finite value is left
//! out of the message (recording format 3; Foxglove's schema parser takes one type per field, so
//! `null` cannot be written), and a field that is absent, or `null` as formats 1 and 2 wrote it,
//! reads back as NaN. Used as
//! `#[serde(skip_serializing_if = "json_float::is_not_finite", default = "json_float::nan",
//! deserialize_with = "json_float::or_nan")]`; an `Option<f64>` with
//! `skip_serializing_if = "json_float::is_none_or_not_finite"` and `default`.

use serde::{Deserialize, Deserializer};

/// The value cannot be written as a JSON number: leave the field out.
pub fn is_not_finite(value: &f64) -> bool {
    !value.is_finite()
}

/// What an absent field reads back as.
pub fn nan() -> f64 {
    f64::NAN
}

/// A number, or `null` (formats 1 and 2) read back as NaN.
pub fn or_nan<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(deserializer)?.unwrap_or(f64::NAN))
}

/// An optional value to leave out: absent, or not a JSON number.
pub fn is_none_or_not_finite(value: &Option<f64>) -> bool {
    value.is_none_or(|v| !v.is_finite())
}
