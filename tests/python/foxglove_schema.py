"""The JSON Schema rules of the open-source Foxglove Studio / Lichtblick viewer, in Python.

A line-by-line port of `parseJsonSchema` in `packages/mcap-support/src/parseJsonSchema.ts`
(Lichtblick; the same file is in the last open-source Foxglove Studio), which the viewer runs on
every `jsonschema` channel of an MCAP file. Where it throws, the viewer drops the whole channel
("Error in topic ..."); `parse_json_schema` raises `FoxgloveSchemaError` with the same message.

It returns what the viewer would build: the message definitions by type name, and a
`postprocess(value)` that does what the viewer does to each decoded message (base64 strings of a
`"contentEncoding": "base64"` field become bytes), raising where the viewer would fail to decode.

Rules (see shared docs `foxglove-json-schema.md`): the root and every nested object say
`"type": "object"`; every property has exactly one type name (`boolean`, `string`, `number`,
`integer`, `object`, `array`), or is a `oneOf` whose alternatives all have a numeric `const`;
`string` may carry `"contentEncoding": "base64"` and nothing else; `array` items are `boolean`,
`string` (no contentEncoding), `number`, `integer` or `object`. `$ref`, type lists and `null` are
errors. Other keywords are ignored.
"""

import base64
import binascii


class FoxgloveSchemaError(Exception):
    """The viewer would refuse the schema, or fail to decode a message with it."""


def parse_json_schema(root_schema, root_type_name):
    """(datatypes, postprocess) as the viewer builds them; raises FoxgloveSchemaError."""
    datatypes = {}

    def add_fields_recursive(schema, type_name, key_path):
        steps = []  # each step post-processes one field of a decoded value, in place
        fields = []
        if schema.get("type") != "object":
            raise FoxgloveSchemaError(
                f'Expected "type": "object" for schema {type_name}, got {schema.get("type")!r}'
            )
        properties = schema.get("properties")
        if not isinstance(properties, dict):
            # The viewer calls Object.entries(schema.properties), which throws on undefined.
            raise FoxgloveSchemaError(f"schema {type_name} has no properties")
        for field_name, field_schema in properties.items():
            path = ".".join(key_path + [field_name])
            one_of = field_schema.get("oneOf")
            if isinstance(one_of, list):
                if all(isinstance(alt.get("const"), (int, float)) and not isinstance(alt.get("const"), bool) for alt in one_of):
                    for alt in one_of:
                        fields.append({"name": alt.get("title"), "type": "uint32", "isConstant": True, "value": alt["const"]})
                    fields.append({"name": field_name, "type": "uint32"})
                    continue
                raise FoxgloveSchemaError(f"Unsupported type for {path}: oneOf alternatives must have number values")
            kind = field_schema.get("type")
            if kind == "boolean":
                fields.append({"name": field_name, "type": "bool"})
            elif kind == "string":
                encoding = field_schema.get("contentEncoding")
                if encoding is None:
                    fields.append({"name": field_name, "type": "string"})
                elif encoding == "base64":
                    fields.append({"name": field_name, "type": "uint8", "isArray": True})
                    steps.append(_base64_step(field_name, path))
                else:
                    raise FoxgloveSchemaError(f"Unsupported contentEncoding {encoding!r} in {path}")
            elif kind in ("number", "integer"):
                fields.append({"name": field_name, "type": "float64"})
            elif kind == "object":
                nested_name = f"{type_name}.{field_name}"
                nested = add_fields_recursive(field_schema, nested_name, key_path + [field_name])
                steps.append(_nested_step(field_name, nested))
                fields.append({"name": field_name, "type": nested_name, "isComplex": True})
            elif kind == "array":
                item_schema = field_schema.get("items")
                if not isinstance(item_schema, dict):
                    raise FoxgloveSchemaError(f"Unsupported type None for array item {path}")
                item_kind = item_schema.get("type")
                if item_kind == "boolean":
                    fields.append({"name": field_name, "type": "bool", "isArray": True})
                elif item_kind == "string":
                    if item_schema.get("contentEncoding") is not None:
                        raise FoxgloveSchemaError(
                            f"Unsupported contentEncoding {item_schema['contentEncoding']!r} for array item {path}"
                        )
                    fields.append({"name": field_name, "type": "string", "isArray": True})
                elif item_kind in ("number", "integer"):
                    fields.append({"name": field_name, "type": "float64", "isArray": True})
                elif item_kind == "object":
                    nested_name = f"{type_name}.{field_name}"
                    nested = add_fields_recursive(item_schema, nested_name, key_path + [field_name])
                    steps.append(_array_step(field_name, nested))
                    fields.append({"name": field_name, "type": nested_name, "isComplex": True, "isArray": True})
                else:
                    raise FoxgloveSchemaError(f"Unsupported type {item_kind!r} for array item {path}")
            else:
                # "null", a list of types, a missing type ($ref, anyOf, allOf ...).
                raise FoxgloveSchemaError(f"Unsupported type {kind!r} for {path}")
        datatypes[type_name] = {"definitions": fields}

        def postprocess(value):
            for step in steps:
                step(value)
            return value

        return postprocess

    postprocess = add_fields_recursive(root_schema, root_type_name, [])
    return datatypes, postprocess


def _base64_step(field_name, path):
    def step(value):
        text = value.get(field_name)
        if isinstance(text, str):
            try:
                value[field_name] = base64.b64decode(text, validate=True)
            except (binascii.Error, ValueError) as e:
                raise FoxgloveSchemaError(f"Failed to decode base64 data for {path}: {e}") from e

    return step


def _nested_step(field_name, nested):
    def step(value):
        inner = value.get(field_name)
        if isinstance(inner, dict):
            value[field_name] = nested(inner)

    return step


def _array_step(field_name, nested):
    def step(value):
        items = value.get(field_name)
        if isinstance(items, list):
            value[field_name] = [nested(item) for item in items]

    return step


def _self_test():
    """The rules refuse what the viewer refuses: a check that cannot fail proves nothing."""
    ok = {"type": "object", "properties": {
        "t": {"type": "number"},
        "data": {"type": "string", "contentEncoding": "base64"},
        "level": {"oneOf": [{"title": "INFO", "const": 2}, {"title": "ERROR", "const": 4}]},
        "stamp": {"type": "object", "properties": {"sec": {"type": "integer"}}},
        "tags": {"type": "array", "items": {"type": "string"}},
    }}
    datatypes, post = parse_json_schema(ok, "x")
    assert set(datatypes) == {"x", "x.stamp"}, datatypes
    assert post({"data": "3q2+7w==", "stamp": {"sec": 1}})["data"] == b"\xde\xad\xbe\xef"
    refused = [
        ({"type": "object", "properties": {"t": {"type": ["number", "null"]}}}, "Unsupported type ['number', 'null'] for t"),
        ({"type": "object", "properties": {"t": {"type": "null"}}}, "Unsupported type 'null' for t"),
        ({"type": "object", "properties": {"t": {"$ref": "#/$defs/T"}}}, "Unsupported type None for t"),
        ({"type": "object", "properties": {"t": {"anyOf": [{"type": "number"}]}}}, "Unsupported type None for t"),
        ({"type": "object", "properties": {"t": {"oneOf": [{"const": "a"}]}}}, "oneOf alternatives must have number values"),
        ({"type": "object", "properties": {"d": {"type": "string", "contentEncoding": "hex"}}}, "Unsupported contentEncoding 'hex' in d"),
        ({"type": "object", "properties": {"o": {"type": "object", "properties": {"t": {"type": ["integer", "null"]}}}}}, "for o.t"),
        ({"type": ["object", "null"], "properties": {}}, 'Expected "type": "object"'),
    ]
    for schema, message in refused:
        try:
            parse_json_schema(schema, "x")
        except FoxgloveSchemaError as e:
            assert message in str(e), (message, str(e))
        else:
            raise AssertionError(f"accepted {schema}")
    try:
        post({"data": "not base64!"})
    except FoxgloveSchemaError as e:
        assert "Failed to decode base64 data for data" in str(e)
    else:
        raise AssertionError("accepted bad base64")


if __name__ == "__main__":
    _self_test()
    print("foxglove_schema.py: self-test passed")
