//! Each channel's JSON Schema, generated from the type its messages are written as
//! ([`RecordMessage::Json`]) with `schemars`, so that what is written and what the schema says
//! cannot drift. Generated for what serde *writes* (a field serde may leave out is not
//! `required`), in draft-07 with every subschema inlined: Foxglove's schema parser resolves no
//! `$ref`, and takes exactly one type name per field, which the message types keep to (no
//! `Option` is written as `null`: see [`rig_core::json_float`]). The schema's `title` is the
//! channel's schema name ([`super::Topic::schema_name`]); doc comments become `description`s.
//! `tests/python/foxglove_schema.py` applies the parser's rules to the schemas of a real run.

use schemars::JsonSchema;
use schemars::generate::{Contract, SchemaSettings};

use super::messages::RecordMessage;

/// The JSON Schema of `M`'s channel, as the text written into a recording.
pub fn of<M: RecordMessage>() -> String {
    json_schema::<M::Json>(M::TOPIC.schema_name())
}

/// The JSON Schema of what serde writes for `T`, titled `title`.
pub fn json_schema<T: JsonSchema>(title: &str) -> String {
    let settings = SchemaSettings::draft07().with(|s| {
        s.inline_subschemas = true;
        s.contract = Contract::Serialize;
    });
    let mut schema = settings.into_generator().into_root_schema_for::<T>();
    schema.insert("title".into(), title.into());
    // A schema is a JSON value: serialising it cannot fail.
    serde_json::to_string_pretty(&schema).unwrap_or_default()
}

/// The schema of a unit enum serde writes as a string: `{"type": "string", "enum": [...]}`, the
/// values as serde writes `$t::ALL`. (schemars' derive writes a `oneOf` of string constants when
/// the variants have doc comments, which Foxglove's parser refuses.)
macro_rules! string_enum {
    ($t:ty, $description:expr) => {
        impl schemars::JsonSchema for $t {
            fn schema_name() -> std::borrow::Cow<'static, str> {
                stringify!($t).into()
            }

            fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
                let values: Vec<serde_json::Value> = <$t>::ALL
                    .iter()
                    .map(|v| serde_json::to_value(v).unwrap_or_default())
                    .collect();
                schemars::json_schema!({
                    "type": "string",
                    "enum": values,
                    "description": $description,
                })
            }
        }
    };
}
pub(crate) use string_enum;
