#!/usr/bin/env python3
"""two_process_check.py: host-side checks of the two-process run (rigd + sim-rig over vcan0 in the VM).

Asserts only what does not depend on how fast the emulated CPU ran. Reads the VM's stdout (the
marker sections of e2e-guest.sh: rigd's JSON summary, the candump -L log, rigd's recording and
sim-rig's input trace, gzip+base64), replays the trace offline (`sim-rig replay`: the same bench,
fed the frames sim-rig received at the ticks it handled them) and checks the chain from rigd's
commands to rigd's recorded sensors:

1. the run: rigd completed it, no stop-run or e-stop trip, nothing dropped, no sample gap, the RMS
   preview present and equal to what the recording's /sensors give;
2. the recording: opens with the standard `mcap` reader, has rigd's six channels, its metadata
   records and its three attachments, byte-identical to the files used; every message count in
   it agrees with rigd's summary;
3. rigd -> bus: every frame rigd recorded as sent is on candump's log, in order, byte for byte, and
   nothing with rigd's identifiers is on the bus that rigd did not record;
4. bus -> sim-rig: the frames sim-rig's trace says it received are the bus's frames from rigd, in
   order, byte for byte (so sim-rig heard every command, and only those);
5. sim-rig -> bus: sim-rig's frames on the bus are, byte for byte and in order, the frames the
   model gives when replayed on those commands at the ticks sim-rig handled them (same seed, same
   code: the replay reproduces the sensor noise too, so the comparison is exact);
6. bus -> rigd: rigd's recorded received frames (/can/frames) are the bus's frames from each other
   sender (sim-rig's identifiers; cangen's 0x5A5), in order, byte for byte;
7. rigd's /sensors: every sample equals the replayed model's sample of the same counter, decoded
   independently with cantools, channel by channel, to a millionth of the DBC's quantum (one quantum
   is the smallest real difference), and the validity flags agree;
8. the noise: frames with the unknown id 0x5A5 reached rigd, were counted and recorded, none fatal.

Then it prints the timing figures (distortion.py): jitter, stalls, ticks served, and the distortion
against the ideal run on the virtual bus (`rigd run --sim`, same config and seeds).

Exits 1 with every reason on any failure. With --verdict it writes them as JSON for e2e.sh's retry
decision, split in two: "timing" holds only what a slow emulated CPU explains and is measured
(rigd's run ended on a timeout trip, e2e_check.stall_explained; the kernel dropped frames from rigd's
full receive queue), everything else is "fatal".

Usage: two_process_check.py --vm-out VM_STDOUT --sim-mcap SIM.mcap --sim-summary SIM.json
                            --config RIG.toml --suspension SUSP.toml --dbc RIG.dbc --sim-rig SIM_RIG
                            [--save-mcap OUT.mcap] [--verdict VERDICT.json]
"""
import argparse
import base64
import gzip
import json
import os
import subprocess
import sys
import tempfile
import tomllib

import cantools
from mcap.reader import make_reader

import distortion
from e2e_check import NOISE_ID, conclude, parse_candump_l, sections, stall_explained, write_verdict

# /oil_temperature is in every recording since the oil sensor (docs/recording.md), empty on the VM's
# bench: its config has no [oil_temperature].
CHANNELS = {"/can/frames", "/sensors", "/actuator/command", "/actuator/status", "/events", "/diagnostics",
            "/oil_temperature"}
METADATA = {"recording", "rig", "variant", "excitation", "run", "software", "recording_end"}
# rigd's /sensors fields per sensor role (rig-core/src/sample.rs, the flat JSON form): value (left out when
# the DAQ sent none), validity flag. Frame data in /can/frames is base64 (docs/recording.md).
SENSOR_FIELDS = {
    "sprung-displacement": ("sprung_displacement_m", "sprung_displacement_valid"),
    "body-acceleration": ("body_acceleration_mps2", "body_acceleration_valid"),
    "suspension-deflection": ("suspension_deflection_m", "suspension_deflection_valid"),
    "tire-deflection": ("tire_deflection_m", "tire_deflection_valid"),
}
# A DBC unit to the SI unit rigd records.
TO_SI = {"mm": 1e-3, "m/s^2": 1.0}
# Two decodings of one raw value agree far better than this fraction of the signal's quantum; a
# recorded value that is wrong is off by a whole quantum or more.
QUANTUM_FRACTION = 1e-6


class Recording:
    """One rigd recording, read with the standard mcap reader."""

    def __init__(self, path: str):
        self.path = path
        with open(path, "rb") as f:
            reader = make_reader(f)
            self.summary = reader.get_summary()
            if self.summary is None:
                raise ValueError(f"{path}: no summary section: the recording was not closed")
            self.metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
            self.attachments = {a.name: bytes(a.data) for a in reader.iter_attachments()}
            self.messages = {}
            for _schema, channel, message in reader.iter_messages(log_time_order=False):
                self.messages.setdefault(channel.topic, []).append(json.loads(message.data))
        self.topics = {c.topic for c in self.summary.channels.values()}

    def topic(self, name: str) -> list:
        return self.messages.get(name, [])


def frames_from(log: str, ids: set) -> list:
    """(line, id, data) of the candump -L lines with one of `ids`."""
    return [(n, i, d) for n, _t, _if, i, d in parse_candump_l(log) if i in ids]


def name_of(db, can_id: int) -> str:
    try:
        return db.get_message_by_frame_id(can_id).name
    except KeyError:
        return f"0x{can_id:X}"


def describe(db, can_id: int, data: bytes) -> str:
    """A frame as a reader wants it in a message: name, bytes, and its sample counter if it has one."""
    text = f"{name_of(db, can_id)} {data.hex().upper()}"
    try:
        signals = db.get_message_by_frame_id(can_id).decode(data, decode_choices=False)
        if "SampleCounter" in signals:
            text += f" (sample counter {signals['SampleCounter']})"
    except Exception:  # cantools raises several types; the raw bytes are named anyway
        pass
    return text


def on_bus_at(db, on_bus: list, k: int) -> str:
    """The bus's frame number `k` of `on_bus` (frames_from), for a message."""
    if 0 <= k < len(on_bus):
        return f"{describe(db, on_bus[k][1], on_bus[k][2])} (bus.log line {on_bus[k][0]})"
    return "nothing more"


def difference_from_bus(got: list, on_bus: list) -> int | None:
    """None if `got` (id, data) pairs are `on_bus` (frames_from) frame for frame; else the index of
    the first difference."""
    bus = [(i, d) for _n, i, d in on_bus]
    return None if got == bus else first_difference(got, bus)


def first_difference(a: list, b: list) -> int:
    return next((k for k, (x, y) in enumerate(zip(a, b)) if x != y), min(len(a), len(b)))


def contiguous_in(whole: list, part: list) -> tuple:
    """Where `part` lies in `whole` as one contiguous run: (start, None); else (the start that
    matches longest, the index in `part` of its first difference)."""
    if not part:
        return 0, None
    best_start, best_k = 0, 0
    for start in (k for k, x in enumerate(whole) if x == part[0]):
        k = first_difference(whole[start:start + len(part)], part)
        if k == len(part):
            return start, None
        if k > best_k:
            best_start, best_k = start, k
    return best_start, best_k


def check_run(summary: dict, what: str, problems: list, timing: list | None = None) -> None:
    """The run completed cleanly. With `timing`, a run that ended early on what a VM stall explains
    (stall_explained) goes there instead of `problems`, with the missing preview it causes; so do
    frames the kernel dropped from rigd's full receive queue (the emulated CPU did not read it)."""
    stall = stall_explained(summary) if timing is not None else None
    if stall:
        timing.append(f"{what}: ended early on what a VM stall explains: {stall}")
    elif summary.get("outcome", {}).get("outcome") != "completed":
        problems.append(f"{what}: outcome {summary.get('outcome')}, expected completed")
    stopping = [t for t in summary.get("trips", []) if t.get("action") in ("stop-run", "e-stop")]
    if stopping and not stall:
        problems.append(f"{what}: {len(stopping)} stop-run/e-stop trips: " + json.dumps(stopping)[:300])
    c, a = summary["counters"], summary["acquisition"]
    if c["rx_dropped"] and timing is not None:
        timing.append(f"{what}: the kernel dropped {c['rx_dropped']} frames from rigd's full receive queue")
    for field, value in (("counters.recorder_dropped", c["recorder_dropped"]), ("counters.rx_dropped", c["rx_dropped"]),
                         ("counters.decode_errors", c["decode_errors"]), ("counters.error_frames", c["error_frames"]),
                         ("acquisition.gap_samples", a["gap_samples"])):
        if value and not (field == "counters.rx_dropped" and timing is not None):
            problems.append(f"{what}: {field} = {value}, expected 0")
    # A partial sample is allowed: the one being assembled when the run ends is flushed without the
    # frames still on their way. The preview needs every sample from the pre-roll to the window's end.
    if summary.get("preview") is None and not stall:
        problems.append(f"{what}: no RMS preview: {summary.get('preview_unavailable')}")


def check_recording(rec: Recording, summary: dict, files: dict, what: str, problems: list) -> None:
    """Channels, metadata, attachments, and message counts against rigd's summary."""
    if rec.topics != CHANNELS:
        problems.append(f"{what}: channels {sorted(rec.topics)}, expected {sorted(CHANNELS)}")
    missing = METADATA - set(rec.metadata)
    if missing:
        problems.append(f"{what}: metadata records missing: {sorted(missing)}")
    for name, path in files.items():
        data = open(path, "rb").read()
        if rec.attachments.get(name) != data:
            got = "missing" if name not in rec.attachments else f"{len(rec.attachments[name])} bytes that differ"
            problems.append(f"{what}: attachment {name} is {got}, expected the {len(data)} bytes of {path}")
    c, a = summary["counters"], summary["acquisition"]
    frames = rec.topic("/can/frames")
    expect = {
        "/sensors": a["samples"],
        "/can/frames": c["frames_rx"] + c["frames_tx"] + c["error_frames"],
        "/can/frames rx": c["frames_rx"] + c["error_frames"],
    }
    got = {
        "/sensors": len(rec.topic("/sensors")),
        "/can/frames": len(frames),
        "/can/frames rx": sum(f["direction"] == "rx" for f in frames),
    }
    for key, want in expect.items():
        if got[key] != want:
            problems.append(f"{what}: {got[key]} {key} messages, rigd's summary implies {want}")
    end = rec.metadata.get("recording_end", {})
    for topic in CHANNELS:
        n = end.get(f"messages {topic}")
        if n is not None and int(n) != len(rec.topic(topic)):
            problems.append(f"{what}: recording_end says {n} {topic} messages, read {len(rec.topic(topic))}")


def check_preview(rec: Recording, summary: dict, what: str, problems: list) -> None:
    """The RMS figures rigd printed are what its recording's /sensors give (to 1e-9): the report is
    reproducible from the recording alone."""
    if summary.get("preview") is None:
        return
    meta = rec.metadata
    mine = distortion.window_metrics(
        sorted(rec.topic("/sensors"), key=lambda s: s["counter"]), tuple(summary["excitation_window_s"]),
        float(meta["excitation"]["pre_roll_s"]), float(meta["rig"]["sample_rate_hz"]),
        float(meta["rig"]["tire_stiffness_n_per_m"]))
    for metric in distortion.RMS_METRICS:
        theirs = summary["preview"][metric]
        if abs(mine[metric] - theirs) > 1e-9 * max(abs(theirs), 1e-12) + 1e-12:
            problems.append(f"{what}: {metric} from its recording is {mine[metric]!r}, rigd printed {theirs!r}")
    if mine["samples"] != summary["preview"]["samples"]:
        problems.append(f"{what}: {mine['samples']} samples in the window from its recording, "
                        f"rigd says {summary['preview']['samples']}")


def check_rigd_to_bus(rec: Recording, bus_log: str, db, rigd_ids: set, problems: list) -> None:
    """rigd's sent frames, as it recorded them, against candump's log of vcan0."""
    sent = [(f["id"], base64.b64decode(f["data"])) for f in rec.topic("/can/frames") if f["direction"] == "tx"]
    sent_t = [f["t_s"] for f in rec.topic("/can/frames") if f["direction"] == "tx"]
    on_bus = frames_from(bus_log, rigd_ids)
    k = difference_from_bus(sent, on_bus)
    if k is not None:
        recorded = f"{describe(db, *sent[k])} at t = {sent_t[k]:.4f} s" if k < len(sent) else "nothing more"
        bus = on_bus_at(db, on_bus, k)
        problems.append(f"rigd -> bus: rigd recorded {len(sent)} frames sent, candump saw {len(on_bus)} with rigd's ids; "
                        f"they differ first at rigd's frame #{k}: rigd recorded {recorded}, the bus has {bus}")
        return
    by_name = {}
    for i, _d in sent:
        by_name[name_of(db, i)] = by_name.get(name_of(db, i), 0) + 1
    n_cmd = sum(1 for i, _d in sent if name_of(db, i) == "ActuatorCmd")
    if len(rec.topic("/actuator/command")) != n_cmd:
        problems.append(f"/actuator/command has {len(rec.topic('/actuator/command'))} messages, "
                        f"rigd recorded {n_cmd} ActuatorCmd frames sent")
    print(f"two_process_check: rigd -> bus: every frame rigd recorded as sent is on vcan0, in order, byte for byte: {by_name}")


def check_bus_to_sim(trace: list, bus_log: str, db, rigd_ids: set, problems: list) -> None:
    """The frames sim-rig's trace says it received are the bus's frames, sender by sender."""
    already = len(problems)
    got = [(f.id, f.data) for f in trace if f.id in rigd_ids]
    on_bus = frames_from(bus_log, rigd_ids)
    k = difference_from_bus(got, on_bus)
    if k is not None:
        heard = f"{describe(db, *got[k])} in tick {trace_ticks(trace, rigd_ids)[k]}" if k < len(got) else "nothing more"
        bus = on_bus_at(db, on_bus, k)
        problems.append(f"bus -> sim-rig: sim-rig received {len(got)} of rigd's frames, the bus has {len(on_bus)}; they "
                        f"differ first at frame #{k}: sim-rig received {heard}, the bus has {bus}")
    noise_got = [f.data for f in trace if f.id == NOISE_ID]
    noise_bus = [d for _n, _i, d in frames_from(bus_log, {NOISE_ID})]
    start, k = contiguous_in(noise_bus, noise_got)
    if k is not None:
        problems.append(f"bus -> sim-rig: the 0x5A5 noise frames sim-rig received are not a run of the bus's: "
                        f"its #{k} {noise_got[k].hex().upper()} differs from the bus's #{start + k}")
    strangers = sorted({hex(f.id) for f in trace if f.id not in rigd_ids and f.id != NOISE_ID})
    if strangers:
        problems.append(f"bus -> sim-rig: sim-rig received frames no one should have sent: {strangers}")
    if len(problems) == already:
        print(f"two_process_check: bus -> sim-rig: sim-rig's trace holds every one of rigd's {len(got)} frames on the bus, "
              f"in order, byte for byte, and {len(noise_got)} of the noise frames")


def trace_ticks(trace: list, ids: set) -> list:
    return [f.tick for f in trace if f.id in ids]


def check_sim_to_bus(replay_log: str, bus_log: str, db, sim_ids: set, problems: list) -> list:
    """sim-rig's frames on the bus against the model replayed on what sim-rig received."""
    model = [(i, d) for _n, _t, _if, i, d in parse_candump_l(replay_log)]
    on_bus = frames_from(bus_log, sim_ids)
    k = difference_from_bus(model, on_bus)
    if k is not None:
        replayed = describe(db, *model[k]) if k < len(model) else "nothing more"
        bus = on_bus_at(db, on_bus, k)
        problems.append(f"sim-rig -> bus: sim-rig sent {len(on_bus)} frames, the replay of its trace gives {len(model)}; "
                        f"they differ first at frame #{k}: the model gives {replayed}, the bus has {bus}")
    else:
        print(f"two_process_check: sim-rig -> bus: all {len(on_bus)} of sim-rig's frames on the bus are the model's, "
              f"replayed offline on the frames it received, bit for bit")
    return model


def check_bus_to_rigd(rec: Recording, bus_log: str, db, sim_ids: set, rx_dropped: int, problems: list) -> None:
    """rigd's received frames, as recorded, against the bus: each sender's frames in order."""
    rx = [f for f in rec.topic("/can/frames") if f["direction"] == "rx" and not f["error"]]
    if rx_dropped:
        print(f"two_process_check: bus -> rigd: not compared: the kernel dropped {rx_dropped} frames rigd did not read in time")
        return
    for sender, ids in (("sim-rig", sim_ids), ("cangen", {NOISE_ID})):
        got = [(f["id"], base64.b64decode(f["data"])) for f in rx if f["id"] in ids]
        on_bus = frames_from(bus_log, ids)
        start, k = contiguous_in([(i, d) for _n, i, d in on_bus], got)
        if k is not None:
            t = [f["t_s"] for f in rx if f["id"] in ids][k] if k < len(got) else float("nan")
            bus = on_bus_at(db, on_bus, start + k)
            recorded = describe(db, *got[k]) if k < len(got) else "nothing more"
            problems.append(f"bus -> rigd: rigd's recorded {sender} frames are not the bus's: its #{k} (t = {t:.4f} s) "
                            f"is {recorded}, the bus has {bus}")
        else:
            print(f"two_process_check: bus -> rigd: rigd recorded {len(got)} of {sender}'s frames, a contiguous run of "
                  f"the bus's (lines {on_bus[start][0] if got else '-'}..{on_bus[start + len(got) - 1][0] if got else '-'}), "
                  f"byte for byte")


def check_sensors(rec: Recording, model_frames: list, db, rig_config: dict, problems: list) -> None:
    """rigd's /sensors against the replayed model's DAQ frames, decoded with cantools. A channel whose
    frame rigd never received must be recorded invalid and empty, and only the run's first sample
    (its first frame sent before rigd's socket was bound) and last (its second still on its way when
    the run ended) may be partial so."""
    wanted = {}
    for sensor in rig_config["sensors"]:
        value_field, valid_field = SENSOR_FIELDS[sensor["role"]]
        msg = db.get_message_by_name(sensor["message"])
        signal = next(s for s in msg.signals if s.name == sensor["signal"])
        wanted.setdefault(msg.frame_id, []).append(
            (sensor["signal"], value_field, valid_field, TO_SI[sensor["unit"]], signal.scale))
    counter_bits = {i: next(s.length for s in db.get_message_by_frame_id(i).signals if s.name == "SampleCounter")
                    for i in wanted}
    modulus = 1 << min(counter_bits.values())
    model = {}  # counter -> frame id -> [(value field, valid field, value, valid, quantum)]
    for can_id, data in model_frames:
        if can_id not in wanted:
            continue
        signals = db.get_message_by_frame_id(can_id).decode(data, decode_choices=False)
        model.setdefault(signals["SampleCounter"], {})[can_id] = [
            (value_field, valid_field, signals[signal] * to_si, bool(signals[signal + "Valid"]), quantum * to_si)
            for signal, value_field, valid_field, to_si, quantum in wanted[can_id]]
    heard = set()
    for f in rec.topic("/can/frames"):
        if f["direction"] == "rx" and not f["error"] and f["id"] in wanted:
            data = base64.b64decode(f["data"])
            heard.add((f["id"], db.get_message_by_frame_id(f["id"]).decode(data, decode_choices=False)["SampleCounter"]))
    samples = rec.topic("/sensors")
    bad, partial = [], []
    for s in samples:
        where = f"sample counter {s['counter']} (t = {s['t_s']:.4f} s)"
        raw = s["counter"] % modulus
        if raw not in model:
            bad.append(f"{where} is not among the model's")
            continue
        for can_id, channels in model[raw].items():
            if (can_id, raw) not in heard:
                partial.append(where)
                for value_field, valid_field, *_ in channels:
                    if s[valid_field] or s.get(value_field) is not None:
                        bad.append(f"{where}: rigd never received its {name_of(db, can_id)} frame, yet records "
                                   f"{value_field} = {s.get(value_field)!r}, {valid_field} = {s[valid_field]}")
                continue
            for value_field, valid_field, value, valid, quantum in channels:
                if s[valid_field] != valid:
                    bad.append(f"{where}: {valid_field} = {s[valid_field]}, the model's is {valid}")
                elif valid and (s.get(value_field) is None or abs(s.get(value_field) - value) > QUANTUM_FRACTION * quantum):
                    bad.append(f"{where}: {value_field} = {s.get(value_field)!r}, the model gives {value!r} "
                               f"(DBC quantum {quantum:g})")
    # The ends of the run: the first sample's first frame may have been sent before rigd's socket
    # was bound (seen: DaqSampleA 600 before, DaqSampleB 600 after), the last sample's second frame
    # after rigd stopped reading.
    ends = {f"sample counter {s['counter']} (t = {s['t_s']:.4f} s)" for s in (samples[0], samples[-1])} if samples else set()
    inner = sorted(set(partial) - ends)
    if inner:
        bad.append(f"{len(inner)} samples inside the run lack a frame rigd never received (only the first and the "
                   f"last may): {inner[:3]}")
    if bad:
        problems.append(f"rigd's /sensors: {len(bad)} differences from the model's samples: " + "; ".join(bad[:5]))
    else:
        print(f"two_process_check: rigd's /sensors: all {len(samples)} samples equal the model's replay (every "
              f"channel to {QUANTUM_FRACTION:g} of its DBC quantum, and every validity flag)"
              + (f"; {len(set(partial))} at the run's ends lack a frame sent outside it (recorded invalid, as they must be)"
                 if partial else ""))


def check_noise(rec: Recording, summary: dict, bus_log: str, db, problems: list) -> None:
    """The unknown id reached rigd, was counted (summary and last /diagnostics) and recorded, none fatal."""
    already = len(problems)
    known = {m.frame_id for m in db.messages}
    rx = [f for f in rec.topic("/can/frames") if f["direction"] == "rx" and not f["error"]]
    recorded_noise = sum(f["id"] == NOISE_ID for f in rx)
    strangers = sorted({hex(f["id"]) for f in rx if f["id"] not in known and f["id"] != NOISE_ID})
    on_bus = len(frames_from(bus_log, {NOISE_ID}))
    counted = summary["counters"]["unknown_ids"]
    diagnostics = rec.topic("/diagnostics")
    last_diag = diagnostics[-1]["unknown_ids"] if diagnostics else None
    if strangers:
        problems.append(f"rigd received unknown ids other than the noise: {strangers}")
    if not 0 < counted <= on_bus:
        problems.append(f"rigd counted {counted} frames with an unknown id, expected 1..{on_bus} (the 0x5A5 frames candump saw)")
    if recorded_noise != counted:
        problems.append(f"rigd counted {counted} unknown-id frames but /can/frames records {recorded_noise} with id 0x5A5")
    if last_diag != counted:
        problems.append(f"rigd's last /diagnostics says unknown_ids {last_diag}, its summary {counted}")
    if len(problems) == already:
        print(f"two_process_check: {counted} of the {on_bus} 0x5A5 noise frames on the bus reached rigd: counted "
              f"(summary, /diagnostics), each recorded in /can/frames, none fatal")


class Traced:
    """One `frame` line of sim-rig's trace (sim-rig/src/bench/trace.rs)."""

    def __init__(self, record: dict):
        self.tick, self.t_s = record["tick"], record["t_s"]
        ident, _, payload = record["frame"].partition("#")
        self.id, self.data = int(ident, 16), bytes.fromhex(payload)


def replay(sim_rig: str, trace_text: str, config: str, suspension: str) -> tuple:
    """Runs `sim-rig replay` on the trace; returns (the trace's frames, the replay's candump log)."""
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "trace.jsonl")
        with open(path, "w") as f:
            f.write(trace_text)
        done = subprocess.run([sim_rig, "replay", "--trace", path, "--config", config, "--suspension", suspension],
                              capture_output=True, text=True)
    if done.returncode != 0:
        raise ValueError(f"sim-rig replay failed ({done.returncode}): {done.stderr.strip()[:500]}")
    frames = [Traced(r) for r in map(json.loads, trace_text.splitlines()) if r["record"] == "frame"]
    return frames, done.stdout


def print_tick_assignment(trace: list, bus_log: str, db) -> None:
    """How the tick sim-rig handled each command compares with where the command sits on the bus:
    offset 0 when sim-rig read it in the tick after the last DAQ sample logged before it. Informational:
    the bus order cannot decide the tick (see sim-rig/src/bench/trace.rs), the trace does."""
    cmd_id, daq_id = db.get_message_by_name("ActuatorCmd").frame_id, db.get_message_by_name("DaqSampleA").frame_id
    sample = db.get_message_by_name("DaqSampleA")
    bus_tick, last = [], None
    for _n, _t, _if, i, d in parse_candump_l(bus_log):
        if i == daq_id:
            last = sample.decode(d, decode_choices=False)["SampleCounter"]
        elif i == cmd_id:
            bus_tick.append(None if last is None else last + 1)
    offsets = {}
    for f, b in zip([f for f in trace if f.id == cmd_id], bus_tick):
        if b is not None:
            offsets[f.tick - b] = offsets.get(f.tick - b, 0) + 1
    print("two_process_check: tick sim-rig handled each command minus the tick its bus position implies: "
          + ", ".join(f"{k:+d}: {v}" for k, v in sorted(offsets.items())))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vm-out", required=True)
    ap.add_argument("--sim-mcap", required=True)
    ap.add_argument("--sim-summary", required=True)
    ap.add_argument("--config", required=True, help="the rig config both runs used")
    ap.add_argument("--suspension", required=True)
    ap.add_argument("--dbc", required=True)
    ap.add_argument("--sim-rig", required=True, help="the sim-rig binary (for `sim-rig replay`)")
    ap.add_argument("--save-mcap", help="where to write the VM run's recording (default: next to --vm-out)")
    ap.add_argument("--verdict", help="also write the problems here as JSON: fatal ones, and the timing ones "
                                      "a slow emulated CPU explains (for e2e.sh's retry decision)")
    args = ap.parse_args()
    problems, timing = [], []

    sec = sections(open(args.vm_out, encoding="utf-8", errors="replace").read())
    for need in ("rigd.json", "bus.log.gz.b64", "run.mcap.gz.b64", "trace.jsonl.gz.b64"):
        if need not in sec:
            print(f"two_process_check: FAIL: no '{need}' section in the VM output {args.vm_out}")
            write_verdict(args.verdict, [f"no '{need}' section in the VM output"], [])
            return 1
    save = args.save_mcap or args.vm_out + ".run.mcap"
    with open(save, "wb") as f:
        f.write(gzip.decompress(base64.b64decode(sec["run.mcap.gz.b64"])))
    bus_log = gzip.decompress(base64.b64decode(sec["bus.log.gz.b64"])).decode()
    trace_text = gzip.decompress(base64.b64decode(sec["trace.jsonl.gz.b64"])).decode()
    try:
        vm_summary = json.loads(sec["rigd.json"])
        sim_summary = json.load(open(args.sim_summary))
        vm, sim = Recording(save), Recording(args.sim_mcap)
        trace, replay_log = replay(args.sim_rig, trace_text, args.config, args.suspension)
    except (ValueError, OSError) as e:
        print(f"two_process_check: FAIL: {e}")
        write_verdict(args.verdict, [str(e)], [])
        return 1
    db = cantools.database.load_file(args.dbc)
    with open(args.config, "rb") as f:
        rig_config = tomllib.load(f)
    rigd_ids = {m.frame_id for m in db.messages if "Rigd" in m.senders}
    sim_ids = {m.frame_id for m in db.messages if {"Actuator", "Daq"} & set(m.senders)}
    files = {"rig.toml": args.config, "rig.dbc": args.dbc, "suspension.toml": args.suspension}
    print(f"two_process_check: {save}: {len(vm.topics)} channels, "
          + ", ".join(f"{t} {len(vm.topic(t))}" for t in sorted(vm.topics)))

    check_run(vm_summary, "VM run", problems, timing)
    check_run(sim_summary, "virtual-bus run", problems)
    check_recording(vm, vm_summary, files, "VM recording", problems)
    check_recording(sim, sim_summary, files, "virtual-bus recording", problems)
    check_preview(vm, vm_summary, "VM run", problems)
    check_preview(sim, sim_summary, "virtual-bus run", problems)
    check_rigd_to_bus(vm, bus_log, db, rigd_ids, problems)
    check_bus_to_sim(trace, bus_log, db, rigd_ids, problems)
    model_frames = check_sim_to_bus(replay_log, bus_log, db, sim_ids, problems)
    check_bus_to_rigd(vm, bus_log, db, sim_ids, vm_summary["counters"]["rx_dropped"], problems)
    check_sensors(vm, model_frames, db, rig_config, problems)
    check_noise(vm, vm_summary, bus_log, db, problems)
    print_tick_assignment(trace, bus_log, db)

    facts = distortion.measure(vm, vm_summary, sim, sim_summary, db)
    write_verdict(args.verdict, problems, timing, **facts)
    return conclude("two_process_check", problems, timing)


if __name__ == "__main__":
    sys.exit(main())
