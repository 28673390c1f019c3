#!/usr/bin/env python3
"""Check a rigd run recording with the reference Python MCAP reader (`pip install mcap`).

    check_mcap.py RUN.mcap --expect /sensors=1000 --expect /can/frames=4000 [--validate] [--foxglove] [--layout L.json]

Checks that the file reads with mcap.reader.make_reader, that every channel carries JSON
messages with a `jsonschema` schema, that the message counts in the summary match the messages
actually read, that the expected topics are exactly the channels in the file with the expected
counts, and that the metadata records rigd writes are present. With --validate, also validates
every message against its channel's schema (`pip install jsonschema`). With --foxglove, also
applies the open-source Foxglove viewer's schema rules to every channel's schema and decodes every
message as the viewer would (`foxglove_schema.py` beside this file): a channel the viewer would
drop is a failure. With --layout, also checks that the Foxglove layout (deploy/foxglove/rigd-run.json)
loads the file's channels: its plots name numeric fields of the schemas, its Log panel a foxglove.Log
channel (`foxglove_layout.py` beside this file).

Exit status: 0 when every check passes, 1 when one fails, 2 when a module is missing.
"""

import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from foxglove_layout import check_layout  # noqa: E402
from foxglove_schema import FoxgloveSchemaError, parse_json_schema  # noqa: E402

try:
    from mcap.reader import make_reader
except ImportError:
    print("check_mcap.py: the Python `mcap` package is missing (pip install mcap)", file=sys.stderr)
    sys.exit(2)

METADATA_RECORDS = ["recording", "rig", "variant", "excitation", "run", "software"]


def parse_expect(items):
    expected = {}
    for item in items:
        topic, sep, count = item.rpartition("=")
        if not sep or not topic or not count.isdigit():
            raise SystemExit(f"check_mcap.py: --expect {item!r} is not TOPIC=COUNT")
        expected[topic] = int(count)
    return expected


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("file")
    parser.add_argument("--expect", action="append", default=[], metavar="TOPIC=COUNT")
    parser.add_argument("--validate", action="store_true", help="validate messages against their schemas")
    parser.add_argument("--foxglove", action="store_true", help="apply the Foxglove viewer's schema rules")
    parser.add_argument("--layout", metavar="LAYOUT.json", help="check that a Foxglove layout loads these channels (implies --foxglove)")
    args = parser.parse_args()
    if args.layout:
        args.foxglove = True
    expected = parse_expect(args.expect)

    validators = {}
    viewer = {}  # topic -> the viewer's postprocess for its messages
    viewer_types = {}  # topic -> (schema name, the viewer's datatypes)
    if args.validate:
        try:
            import jsonschema
        except ImportError:
            print("check_mcap.py: --validate needs the `jsonschema` package (pip install jsonschema)", file=sys.stderr)
            return 2

    failures = []
    with open(args.file, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        if summary is None:
            print(f"{args.file}: no summary section (an unfinished recording?)", file=sys.stderr)
            return 1

        topics = {}
        for channel_id, channel in summary.channels.items():
            schema = summary.schemas.get(channel.schema_id)
            topics[channel.topic] = channel_id
            if channel.message_encoding != "json":
                failures.append(f"{channel.topic}: message encoding {channel.message_encoding!r}, want 'json'")
            if schema is None or schema.encoding != "jsonschema":
                got = None if schema is None else schema.encoding
                failures.append(f"{channel.topic}: schema encoding {got!r}, want 'jsonschema'")
                continue
            if args.foxglove:
                try:
                    datatypes, viewer[channel.topic] = parse_json_schema(json.loads(schema.data), schema.name)
                    viewer_types[channel.topic] = (schema.name, datatypes)
                except (FoxgloveSchemaError, ValueError) as e:
                    failures.append(f"{channel.topic}: the Foxglove viewer would drop the channel: {e}")
            if args.validate:
                try:
                    schema_doc = json.loads(schema.data)
                    cls = jsonschema.validators.validator_for(schema_doc)
                    cls.check_schema(schema_doc)
                    validators[channel.topic] = cls(schema_doc)
                except Exception as e:  # a bad schema is a failure to report, not a crash
                    failures.append(f"{channel.topic}: schema {schema.name!r} is not a valid JSON Schema: {e}")

        counts = {topic: 0 for topic in topics}
        invalid = {}
        for _schema, channel, message in reader.iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            validator = validators.get(channel.topic)
            postprocess = viewer.get(channel.topic)
            if (validator is not None or postprocess is not None) and channel.topic not in invalid:
                try:
                    value = json.loads(message.data)
                    if validator is not None:
                        validator.validate(value)
                    if postprocess is not None:
                        postprocess(value)
                except Exception as e:
                    invalid[channel.topic] = f"message {counts[channel.topic] - 1}: {e}".splitlines()[0]
        for topic, reason in invalid.items():
            failures.append(f"{topic}: does not match its schema: {reason}")

        stats = summary.statistics
        if stats is not None:
            for topic, channel_id in topics.items():
                in_summary = stats.channel_message_counts.get(channel_id, 0)
                if in_summary != counts[topic]:
                    failures.append(f"{topic}: summary says {in_summary} messages, read {counts[topic]}")

        if expected:
            missing = sorted(set(expected) - set(topics))
            extra = sorted(set(topics) - set(expected))
            if missing:
                failures.append(f"channels missing: {', '.join(missing)}")
            if extra:
                failures.append(f"unexpected channels: {', '.join(extra)}")
            for topic, want in sorted(expected.items()):
                if topic in counts and counts[topic] != want:
                    failures.append(f"{topic}: {counts[topic]} messages, expected {want}")

        if args.layout:
            with open(args.layout, encoding="utf-8") as layout_file:
                layout = json.load(layout_file)
            failures.extend(f"layout {args.layout}: {f}" for f in check_layout(layout, viewer_types))

        names = {m.name for m in reader.iter_metadata()}
        for name in METADATA_RECORDS:
            if name not in names:
                failures.append(f"metadata record {name!r} missing")

    for topic in sorted(counts):
        print(f"{topic}: {counts[topic]} messages")
    for failure in failures:
        print(f"{args.file}: {failure}", file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
