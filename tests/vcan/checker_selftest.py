#!/usr/bin/env python3
"""checker_selftest.py: the e2e checks can fail. Takes one attempt's VM output that passed
two_process_check.py and makes broken copies of it, each what a broken rigd would have left, then
runs two_process_check.py on each and requires it to FAIL with a message that names the culprit:

- `sensor`: rigd recorded one sensor value wrong: one /sensors sample's body acceleration is 0.01
  m/s^2 (ten DBC quanta) off in rigd's recording. Must fail naming that sample's counter.
- `command`: rigd recorded a command it never sent: one ActuatorCmd frame is taken off the bus log
  and out of sim-rig's trace (so sim-rig never heard it either). Must fail naming rigd's frame.

Usage: checker_selftest.py ATTEMPT_OUT -- TWO_PROCESS_CHECK_ARGS...   (the arguments e2e.sh gave
       two_process_check.py, without --vm-out, --save-mcap and --verdict)
Exits 0 when every broken copy failed as it should, 1 otherwise.
"""
import base64
import gzip
import json
import os
import re
import subprocess
import sys
import tempfile

from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from e2e_check import sections

HERE = os.path.dirname(os.path.abspath(__file__))


def pack(data: bytes) -> str:
    return base64.encodebytes(gzip.compress(data)).decode()


def unpack(text: str) -> bytes:
    return gzip.decompress(base64.b64decode(text))


def replace_section(text: str, name: str, body: str) -> str:
    start = text.index(f"==== BEGIN {name}\n") + len(f"==== BEGIN {name}\n")
    end = text.index(f"==== END {name}\n", start)
    return text[:start] + body.rstrip("\n") + "\n" + text[end:]


def rewrite_mcap(data: bytes, change) -> bytes:
    """The recording, every record copied, each /sensors message's JSON passed through `change`
    (which returns it, altered or not)."""
    import io

    src, out = io.BytesIO(data), io.BytesIO()
    reader = make_reader(src)
    header = reader.get_header()
    summary = reader.get_summary()
    writer = Writer(out, compression=CompressionType.ZSTD)
    writer.start(header.profile, header.library)
    schema_ids = {sid: writer.register_schema(s.name, s.encoding, s.data) for sid, s in summary.schemas.items()}
    channel_ids = {cid: writer.register_channel(c.topic, c.message_encoding, schema_ids.get(c.schema_id, 0), dict(c.metadata))
                   for cid, c in summary.channels.items()}
    for _schema, channel, message in reader.iter_messages(log_time_order=False):
        payload = message.data
        if channel.topic == "/sensors":
            payload = json.dumps(change(json.loads(payload))).encode()
        writer.add_message(channel_ids[channel.id], message.log_time, payload, message.publish_time, message.sequence)
    for a in reader.iter_attachments():
        writer.add_attachment(a.create_time, a.log_time, a.name, a.media_type, a.data)
    for m in reader.iter_metadata():
        writer.add_metadata(m.name, dict(m.metadata))
    writer.finish()
    return out.getvalue()


def broken_sensor(text: str) -> tuple:
    sec = sections(text)
    seen = {"n": 0, "counter": None}

    def change(sample):
        seen["n"] += 1
        if seen["n"] == 400 and sample.get("body_acceleration_mps2") is not None:
            sample["body_acceleration_mps2"] += 0.01
            seen["counter"] = sample["counter"]
        return sample

    mcap = rewrite_mcap(unpack(sec["run.mcap.gz.b64"]), change)
    if seen["counter"] is None:
        raise SystemExit("checker_selftest: the recording has no 400th /sensors sample with a body acceleration")
    return replace_section(text, "run.mcap.gz.b64", pack(mcap)), rf"sample counter {seen['counter']}\b.*body_acceleration_mps2"


def broken_command(text: str) -> tuple:
    sec = sections(text)
    bus = unpack(sec["bus.log.gz.b64"]).decode().splitlines(keepends=True)
    # The middle command: its line on the bus, and the same command (by its place among the
    # commands, since equal frames repeat) in the trace.
    commands = [k for k, line in enumerate(bus) if " 100#" in line]
    middle = len(commands) // 2
    dropped = bus[commands[middle]].split()[-1]
    del bus[commands[middle]]
    trace = unpack(sec["trace.jsonl.gz.b64"]).decode().splitlines(keepends=True)
    in_trace = [i for i, line in enumerate(trace) if '"frame":"100#' in line]
    if '"frame":"' + dropped + '"' not in trace[in_trace[middle]]:
        raise SystemExit(f"checker_selftest: the trace's command #{middle} is not the bus's {dropped}: compare them first")
    del trace[in_trace[middle]]
    text = replace_section(text, "bus.log.gz.b64", pack("".join(bus).encode()))
    text = replace_section(text, "trace.jsonl.gz.b64", pack("".join(trace).encode()))
    return text, rf"rigd -> bus: .*rigd recorded ActuatorCmd {dropped.split('#')[1]}"


def main() -> int:
    argv = sys.argv[1:]
    if len(argv) < 2 or argv[1] != "--":
        print(__doc__.split("Usage: ")[1].strip())
        return 2
    original = open(argv[0], encoding="utf-8").read()
    failures = 0
    with tempfile.TemporaryDirectory() as tmp:
        for name, breaker in (("sensor", broken_sensor), ("command", broken_command)):
            broken, expect = breaker(original)
            path = os.path.join(tmp, f"{name}.out")
            open(path, "w").write(broken)
            done = subprocess.run([sys.executable, os.path.join(HERE, "two_process_check.py"), "--vm-out", path,
                                   "--save-mcap", path + ".mcap", *argv[2:]], capture_output=True, text=True)
            named = re.search(expect, done.stdout) is not None
            if done.returncode == 1 and named:
                line = next(l for l in done.stdout.splitlines() if re.search(expect, l))
                print(f"checker_selftest: broken {name}: FAILED as it must:{line.strip()[1:][:400]}")
            else:
                failures += 1
                print(f"checker_selftest: broken {name}: exit {done.returncode}, expected 1 with a message matching "
                      f"{expect!r}; its output:\n{done.stdout[-3000:]}")
    print(f"checker_selftest: {'PASS' if failures == 0 else 'FAIL'}: {2 - failures} of 2 broken copies failed the check")
    return 0 if failures == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
