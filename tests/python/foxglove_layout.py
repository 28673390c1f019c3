"""Checks a Foxglove/Lichtblick layout (deploy/foxglove/rigd-run.json) against a recording's channels.

    check_layout(layout, channels) -> list of failures (empty when the layout loads every channel)

`channels` maps each topic to (schema name, datatypes), the datatypes as the viewer builds them from
the channel's JSON Schema (`foxglove_schema.parse_json_schema`). The checks are what a user would see
go wrong when opening a run with the layout:

- the mosaic tree names only panels that `configById` configures, and every configured panel is shown;
- a Plot path `/topic.field[.field...]` names a channel of the recording and a numeric field of its
  schema (a path to a missing or non-numeric field plots nothing, silently);
- the Log panel (`RosOut`, its legacy type name) renders a topic whose schema is one it supports
  (`foxglove.Log`);
- a Table or Raw Messages panel names a channel of the recording.

Run this file directly for its self-test (a broken layout is refused).
"""

import sys

# The Log panel's supported schema names (Lichtblick's `panels/Log/index.tsx`), those a JSON channel can have.
LOG_SCHEMAS = {"foxglove.Log", "foxglove::Log"}
NUMERIC = {"float64", "int32", "uint32", "int64", "uint64", "bool"}


def _leaves(node):
    """The panel ids of a mosaic tree (a panel id, or {first, second, direction, ...})."""
    if isinstance(node, str):
        return [node]
    if isinstance(node, dict) and "first" in node and "second" in node:
        return _leaves(node["first"]) + _leaves(node["second"])
    raise ValueError(f"not a mosaic node: {node!r}")


def _field_type(datatypes, type_name, fields):
    """The viewer's type of `fields` (a dotted path) in `type_name`, or None when there is no such field."""
    for i, name in enumerate(fields):
        definitions = datatypes.get(type_name, {}).get("definitions", [])
        field = next((f for f in definitions if f["name"] == name and not f.get("isConstant")), None)
        if field is None:
            return None
        if i == len(fields) - 1:
            return field["type"]
        type_name = field["type"]
    return None


def _split_path(path, topics):
    """(topic, [field, ...]) of a message path; the topic is the longest channel name it starts with."""
    for topic in sorted(topics, key=len, reverse=True):
        if path.startswith(topic + "."):
            return topic, path[len(topic) + 1 :].split(".")
    return None, []


def check_layout(layout, channels):
    failures = []
    config = layout.get("configById", {})
    try:
        shown = _leaves(layout.get("layout"))
    except ValueError as e:
        return [f"layout: {e}"]
    for panel in shown:
        if panel not in config:
            failures.append(f"{panel}: shown in the layout but not configured")
    for panel in config:
        if panel not in shown:
            failures.append(f"{panel}: configured but not shown in the layout")

    for panel, cfg in config.items():
        kind = panel.split("!", 1)[0]
        if kind == "Plot":
            paths = cfg.get("paths", [])
            if not paths:
                failures.append(f"{panel}: plots nothing")
            for p in paths:
                value = p.get("value", "")
                topic, fields = _split_path(value, channels)
                if topic is None:
                    failures.append(f"{panel}: {value!r} names no channel the viewer shows (missing, or dropped by its schema rules)")
                    continue
                schema_name, datatypes = channels[topic]
                kind_of = _field_type(datatypes, schema_name, fields)
                if kind_of is None:
                    failures.append(f"{panel}: {value!r}: {schema_name} has no field {'.'.join(fields)!r}")
                elif kind_of not in NUMERIC:
                    failures.append(f"{panel}: {value!r} is a {kind_of}, not a number a plot can show")
        elif kind == "RosOut":
            topic = cfg.get("topicToRender")
            if topic not in channels:
                failures.append(f"{panel}: topic {topic!r} is not a channel the viewer shows (missing, or dropped by its schema rules)")
            elif channels[topic][0] not in LOG_SCHEMAS:
                failures.append(f"{panel}: {topic} has schema {channels[topic][0]!r}, the Log panel shows {sorted(LOG_SCHEMAS)}")
        elif kind in ("Table", "RawMessages"):
            topic = cfg.get("topicPath")
            if topic not in channels:
                failures.append(f"{panel}: topic {topic!r} is not a channel the viewer shows (missing, or dropped by its schema rules)")
        else:
            failures.append(f"{panel}: panel type {kind!r} is not one this check knows")
    return failures


def _self_test():
    datatypes = {
        "rigd.SensorSample": {"definitions": [{"name": "t_s", "type": "float64"}, {"name": "kind", "type": "string"}]},
    }
    channels = {"/sensors": ("rigd.SensorSample", datatypes), "/events": ("foxglove.Log", {})}
    good = {
        "configById": {
            "Plot!a": {"paths": [{"value": "/sensors.t_s"}]},
            "RosOut!b": {"topicToRender": "/events"},
        },
        "layout": {"first": "Plot!a", "second": "RosOut!b", "direction": "row"},
    }
    assert check_layout(good, channels) == [], check_layout(good, channels)
    bad = {
        "configById": {
            "Plot!a": {"paths": [{"value": "/sensors.x"}, {"value": "/sensors.kind"}, {"value": "/nope.t_s"}]},
            "RosOut!b": {"topicToRender": "/sensors"},
            "Table!c": {"topicPath": "/gone"},
            "Plot!unshown": {"paths": [{"value": "/sensors.t_s"}]},
        },
        "layout": {"first": "Plot!a", "second": {"first": "RosOut!b", "second": "Table!c"}},
    }
    failures = check_layout(bad, channels)
    for want in ["has no field 'x'", "is a string", "'/nope.t_s' names no channel", "the Log panel shows", "'/gone'", "not shown"]:
        assert any(want in f for f in failures), (want, failures)
    print("foxglove_layout.py self-test: ok")


if __name__ == "__main__":
    _self_test()
    sys.exit(0)
