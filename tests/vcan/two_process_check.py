#!/usr/bin/env python3
"""two_process_check.py: host-side checks of the two-process run (rigd + sim-rig over vcan0 in the VM).

Reads the VM's stdout (the marker sections of e2e-guest.sh: rigd's JSON summary, the candump -L log,
rigd's recording gzip+base64) and the reference run on the virtual bus (`rigd run --sim`, same rig
config, excitation, suspension and seeds), then checks:

1. the run: rigd completed it, no stop-run or e-stop trip, nothing dropped by the recorder, no sample gap;
2. the recording: opens with the standard `mcap` reader, has rigd's six channels, its metadata records
   and its three attachments, byte-identical to the rig config, DBC and suspension file used;
   every message count in it agrees with rigd's summary;
3. the bus: every frame rigd recorded as sent is on candump's log of vcan0, in order and byte for
   byte, and candump saw no frame with one of rigd's identifiers that rigd did not record;
4. the noise: frames with the unknown id 0x5A5 reached rigd, were counted (summary and /diagnostics),
   each one is recorded in /can/frames, and none was fatal;
5. control-tick jitter p50/p99/max over the whole run (printed; see tick_jitter_us for how);
6. the comparison with the virtual-bus run: the same number of samples in the excitation window, and
   each RMS metric within a tolerance derived from the sensor noise and the VM run's measured timing
   disturbance (see rms_tolerance). The metrics are recomputed here from each recording's /sensors
   and must equal what rigd printed (so the report is reproducible from the recording alone).

Prints what it found; exits 1 with every reason on any failure. With --verdict it writes them as JSON
for e2e.sh's retry decision, split in two: "timing" holds only a run that ended on what a VM stall
explains (e2e_check.stall_explained), an input distortion over MAX_INPUT_DISTORTION while two control
commands in the excitation window are STALL_S or more apart, and an RMS metric out of tolerance in a run
that served less than MIN_SERVED_TICKS of its control ticks; everything else is "fatal".

Usage: two_process_check.py --vm-out VM_STDOUT --sim-mcap SIM.mcap --sim-summary SIM.json
                            --config RIG.toml --suspension SUSP.toml --dbc RIG.dbc [--save-mcap OUT.mcap]
                            [--verdict VERDICT.json]
"""
import argparse
import base64
import bisect
import gzip
import json
import math
import sys

import cantools
from mcap.reader import make_reader

from e2e_check import NOISE_ID, conclude, parse_candump_l, sections, stall_explained, write_verdict

CHANNELS = {"/can/frames", "/sensors", "/actuator/command", "/actuator/status", "/events", "/diagnostics"}
METADATA = {"recording", "rig", "variant", "excitation", "run", "software", "recording_end"}
# The four RMS metrics rigd prints and stores, and the /sensors field each comes from.
RMS_METRICS = {
    "body_acceleration_rms_mps2": "body_accel_m_s2",
    "suspension_deflection_rms_m": "suspension_deflection_m",
    "tire_deflection_rms_m": "tire_deflection_m",
    "tire_dynamic_load_rms_n": "tire_deflection_m",
}
# The RMS tolerance's noise term, in standard deviations of the difference of two independent runs.
NOISE_SIGMAS = 4.0
# The RMS tolerance's distortion term: output change per relative input error (see rms_tolerance).
DISTORTION_GAIN = 4.0
# Beyond this input distortion the comparison would need a tolerance so wide it could not fail: the
# check fails instead (a stall of several hundred ms in the step's 0.1 s rise, seen under host load).
MAX_INPUT_DISTORTION = 0.05
# A run over MAX_INPUT_DISTORTION may be retried only when two consecutive control commands in the
# excitation window are at least this far apart: a VM stall then explains the distortion (e2e.sh's
# retry policy). The gap, not the lateness: the ticker's Skip rule drops the ticks a stall covers, so
# the tick after a stall is measured against a later deadline and can look almost on time.
STALL_S = 0.1
# An RMS mismatch may be retried only when the VM run served less than this share of its control
# ticks in the excitation window (the host starving the emulated CPU: e2e.sh's retry policy). With
# 30 % or more of the ticks skipped the setpoint is a staircase the tolerance does not model.
MIN_SERVED_TICKS = 0.7


class Recording:
    """One rigd recording, read with the standard mcap reader."""

    def __init__(self, path: str):
        self.path = path
        self.problems = []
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


def percentile(sorted_values: list, q: float) -> float:
    """Nearest-rank percentile, as rigd's TickWindow computes it."""
    rank = min(max(math.ceil(q * len(sorted_values)), 1), len(sorted_values))
    return sorted_values[rank - 1]


def tick_jitter_us(command_t_s: list, period_s: float) -> list:
    """Per-tick lateness of rigd's control ticks, us, from the times of the commands they sent.

    rigd sends one ActuatorCmd per control tick (from the first, preflight included) and records it
    with the tick's actual time t (the time TickStats takes too). Deadlines sit on multiples of the
    period from the run's start; which multiple a tick was due at follows rigd's real-time ticker
    (src/run/ticker.rs, a timerfd with tokio's Skip rule): the kernel counts the deadlines passed
    by the time rigd reads the timer, a little before t; the tick served is the first of them and
    the next one due is the first deadline after the read. The first command is taken as due on
    the period it falls in. Checked against rigd's own /diagnostics (per window max, to within one
    period: see check_jitter) and summary (max) by the caller, so a wrong reconstruction fails the
    check, not just skews it.
    """
    out, deadline = [], None
    for i, t in enumerate(command_t_s):
        if deadline is None or deadline > t + 1e-9:
            deadline = math.floor(t / period_s + 1e-9) * period_s
        out.append((t - deadline) * 1e6)
        due = deadline + (math.floor((t - deadline) / period_s + 1e-9) + 1) * period_s
        nxt = command_t_s[i + 1] if i + 1 < len(command_t_s) else math.inf
        if nxt < due - 1e-9 and due - period_s > deadline + 1e-9:
            # The read came just before a deadline that t is past: that deadline is the next one.
            due -= period_s
        deadline = due
    return out


def series_from(rec: Recording) -> dict:
    """/sensors by counter: (t_s, field values)."""
    return sorted(rec.topic("/sensors"), key=lambda s: s["counter"])


def window_metrics(samples: list, window: tuple, pre_roll_s: float, rate_hz: float, k_t: float, shift: int = 0):
    """rigd's RMS metrics (rig_core::metrics::run_metrics via src/run/preview.rs), recomputed: the
    series starts at the last sample at or before the pre-roll's start; the static level of each
    channel is its mean over the pre-roll; RMS about it over the window; the tire load is k_t times
    the tire deflection. `shift` moves both ranges by that many samples (for the timing tolerance)."""
    start_s, end_s = window
    first = max(i for i, s in enumerate(samples) if s["t_s"] <= start_s - pre_roll_s)
    t0 = samples[first]["t_s"]
    index = lambda t: first + max(math.ceil((t - t0) * rate_hz - 1e-6), 0)
    pre = range(index(start_s - pre_roll_s) + shift, index(start_s) + shift)
    win = range(index(start_s) + shift, index(end_s) + shift)
    if pre.start < 0 or win.stop > len(samples):
        raise ValueError(f"window {window} moved by {shift} samples is outside the recorded samples")
    series = samples
    out = {}
    for metric, field in RMS_METRICS.items():
        level = sum(series[i][field] for i in pre) / len(pre)
        scale = k_t if metric == "tire_dynamic_load_rms_n" else 1.0
        out[metric] = scale * math.sqrt(sum((series[i][field] - level) ** 2 for i in win) / len(win))
    out["samples"] = len(win)
    return out, [series[i] for i in pre]


def noise_sigma(pre_roll: list, field: str) -> float:
    """The channel's noise, sample standard deviation over the pre-roll (bench at rest): sim-rig's DAQ
    noise (0.02 mm, 0.01 m/s^2 RMS, sim-rig/src/bench/daq.rs) with the DBC's quantisation in it."""
    values = [s[field] for s in pre_roll]
    mean = sum(values) / len(values)
    return math.sqrt(sum((v - mean) ** 2 for v in values) / (len(values) - 1))


def actuator_position(rec: Recording, db) -> list:
    """The emulated actuator's measured position, m, on the DAQ time base: sim-rig sends a tick's
    DaqSampleA, DaqSampleB and ActuatorStatus in that order, so each ActuatorStatus frame in
    /can/frames belongs to the sample of the DaqSampleA before it. (The status's own receive time
    would carry the bus latency, tens of ms in the VM.) Returns sorted (t_s, position_m)."""
    daq, status = db.get_message_by_name("DaqSampleA"), db.get_message_by_name("ActuatorStatus")
    modulus = 1 << next(s.length for s in daq.signals if s.name == "SampleCounter")
    t_of = {s["counter"] % modulus: s["t_s"] for s in rec.topic("/sensors")}
    out, counter = [], None
    for f in rec.topic("/can/frames"):
        if f["direction"] != "rx" or f["error"]:
            continue
        if f["id"] == daq.frame_id:
            counter = daq.decode(bytes.fromhex(f["data"]), decode_choices=False)["SampleCounter"]
        elif f["id"] == status.frame_id and counter in t_of:
            mm = status.decode(bytes.fromhex(f["data"]), decode_choices=False)["MeasuredPosition"]
            out.append((t_of[counter], mm * 1e-3))
    return sorted(out)


def interpolate(points: list, t: float) -> float:
    """Linear interpolation in sorted (t, x) points, held at the ends."""
    i = bisect.bisect_right(points, (t, math.inf))
    if i == 0:
        return points[0][1]
    if i == len(points):
        return points[-1][1]
    (t0, x0), (t1, x1) = points[i - 1], points[i]
    return x0 + (x1 - x0) * (t - t0) / (t1 - t0)


def input_difference(vm_x: list, sim_x: list, window: tuple, pre_roll_s: float, rate_hz: float) -> tuple:
    """How differently the bench was driven in the two runs: the time shift that best aligns the VM
    run's actuator position with the reference run's over the window (least squares, 1 ms steps up to
    +-0.2 s), and the RMS of what remains, relative to the reference motion's RMS about its pre-roll
    level. Returns (shift_s, residual_ratio)."""
    inside = [(t, x) for t, x in vm_x if window[0] <= t < window[1]]
    pre = [x for t, x in sim_x if window[0] - pre_roll_s <= t < window[0]]
    level = sum(pre) / len(pre)
    ref = [x - level for t, x in sim_x if window[0] <= t < window[1]]
    ref_rms = math.sqrt(sum(x * x for x in ref) / len(ref))
    best = None
    for k in range(-200, 201):
        shift_s = k * 1e-3
        ss = sum((x - interpolate(sim_x, t - shift_s)) ** 2 for t, x in inside)
        if best is None or ss < best[1]:
            best = (shift_s, ss)
    return best[0], math.sqrt(best[1] / len(inside)) / ref_rms


def rms_tolerance(sim_samples: list, window: tuple, pre_roll_s: float, rate_hz: float, k_t: float,
                  shift_s: float, residual: float) -> dict:
    """Per metric, how far the VM run's RMS may lie from the virtual-bus run's, and its three parts.

    Noise: the two runs draw independent noise (sim-rig's noise stream is indexed by its sample
    counter, which has run on in the VM since sim-rig started). An RMS over N samples about a level
    taken over N_pre samples varies by about sigma * sqrt(1/N + 1/N_pre) between realisations (sigma
    measured over the pre-roll, bench at rest); the difference of two runs by sqrt(2) times that;
    NOISE_SIGMAS of it.
    Shift: rigd anchors the DAQ time base at one frame's receive time, and in the VM that frame can
    be tens of ms late, so the whole response sits shifted against the window. The bench is
    time-invariant, so that is the window moved over the reference response: this part is the
    largest change of the reference's metric over windows moved by the measured shift +-1 sample.
    Distortion: what is left of the input difference once aligned (late and skipped control ticks
    hold a setpoint, then jump; the servo follows that). For a linear bench whose input error has
    the spectrum of its input, the output's RMS changes by at most the same fraction; the error's
    steps carry more high-frequency content than the 0.1 s rise, which the wheel-hop mode and the
    accelerometer weight up, so DISTORTION_GAIN times that fraction: the ratio |metric change| /
    (metric x fraction) measured over passing VM runs was 0.4-2.2 (tests/vcan/README.md), and 4 keeps
    that margin while a wrong scale, unit, window or static level (tens of % or more) still fails.
    """
    base, pre = window_metrics(sim_samples, window, pre_roll_s, rate_hz, k_t)
    n, n_pre = base["samples"], len(pre)
    k = round(shift_s * rate_hz)
    moved = [window_metrics(sim_samples, window, pre_roll_s, rate_hz, k_t, -s)[0]
             for s in (k - 1, k, k + 1) if s != 0]
    out = {}
    for metric, field in RMS_METRICS.items():
        scale = k_t if metric == "tire_dynamic_load_rms_n" else 1.0
        sigma = scale * noise_sigma(pre, field)
        noise = NOISE_SIGMAS * math.sqrt(2.0) * sigma * math.sqrt(1.0 / n + 1.0 / n_pre)
        shift = max((abs(m[metric] - base[metric]) for m in moved), default=0.0)
        distortion = DISTORTION_GAIN * residual * base[metric]
        out[metric] = (noise + shift + distortion, noise, shift, distortion, sigma / scale)
    return out


def check_run(summary: dict, what: str, problems: list, timing: list | None = None) -> None:
    """The run completed cleanly. With `timing`, a run that ended early for a reason a VM stall
    explains (stall_explained) goes there instead of `problems`, with the missing preview it causes."""
    stall = stall_explained(summary) if timing is not None else None
    if stall:
        timing.append(f"{what}: ended early on what a VM stall explains: {stall}")
    elif summary.get("outcome", {}).get("outcome") != "completed":
        problems.append(f"{what}: outcome {summary.get('outcome')}, expected completed")
    stopping = [t for t in summary.get("trips", []) if t.get("action") in ("stop-run", "e-stop")]
    if stopping and not stall:
        problems.append(f"{what}: {len(stopping)} stop-run/e-stop trips: " + json.dumps(stopping)[:300])
    c, a = summary["counters"], summary["acquisition"]
    for field, value in (("counters.recorder_dropped", c["recorder_dropped"]), ("counters.rx_dropped", c["rx_dropped"]),
                         ("counters.decode_errors", c["decode_errors"]), ("counters.error_frames", c["error_frames"]),
                         ("acquisition.gap_samples", a["gap_samples"])):
        if value:
            problems.append(f"{what}: {field} = {value}, expected 0")
    # A partial sample is allowed: the one being assembled when the run ends is flushed without the
    # frames still on their way. The preview needs every sample from the pre-roll to the window's end
    # complete, so one missing in there shows as no preview.
    if summary.get("preview") is None and not stall:
        problems.append(f"{what}: no RMS preview: {summary.get('preview_unavailable')}")


def check_recording(rec: Recording, summary: dict, files: dict, what: str, problems: list) -> None:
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


def check_bus(rec: Recording, bus_log: str, db, problems: list) -> None:
    """rigd's sent frames, as it recorded them, against candump's log of vcan0."""
    rigd_ids = {m.frame_id for m in db.messages if "Rigd" in m.senders}
    sent = [(f["id"], f["data"].upper()) for f in rec.topic("/can/frames") if f["direction"] == "tx"]
    on_bus = [(i, d.hex().upper()) for _n, _t, _if, i, d in parse_candump_l(bus_log) if i in rigd_ids]
    if sent != on_bus:
        first = next((k for k, (a, b) in enumerate(zip(sent, on_bus)) if a != b), min(len(sent), len(on_bus)))
        problems.append(f"rigd recorded {len(sent)} frames sent, candump saw {len(on_bus)} frames with rigd's ids "
                        f"({sorted(hex(i) for i in rigd_ids)}); first difference at frame {first}: "
                        f"recorded {sent[first] if first < len(sent) else None}, on the bus "
                        f"{on_bus[first] if first < len(on_bus) else None}")
    else:
        by_name = {}
        for i, _d in sent:
            by_name[db.get_message_by_frame_id(i).name] = by_name.get(db.get_message_by_frame_id(i).name, 0) + 1
        print(f"two_process_check: every frame rigd sent is on vcan0 as recorded, in order: {by_name}")
    commands = rec.topic("/actuator/command")
    n_cmd = sum(i == db.get_message_by_name("ActuatorCmd").frame_id for i, _d in on_bus)
    if len(commands) != n_cmd:
        problems.append(f"/actuator/command has {len(commands)} messages, candump saw {n_cmd} ActuatorCmd frames")


def check_noise(rec: Recording, summary: dict, bus_log: str, db, problems: list) -> None:
    already = len(problems)
    known = {m.frame_id for m in db.messages}
    rx = [f for f in rec.topic("/can/frames") if f["direction"] == "rx" and not f["error"]]
    recorded_noise = sum(f["id"] == NOISE_ID for f in rx)
    strangers = sorted({hex(f["id"]) for f in rx if f["id"] not in known and f["id"] != NOISE_ID})
    on_bus = sum(i == NOISE_ID for _n, _t, _if, i, _d in parse_candump_l(bus_log))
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


def check_jitter(rec: Recording, summary: dict, period_s: float, problems: list) -> list:
    commands = [c["t_s"] for c in rec.topic("/actuator/command")]
    jitter = tick_jitter_us(commands, period_s)
    if not jitter:
        problems.append("no /actuator/command messages: no control tick to measure")
        return []
    # Cross-check against rigd's own figures: the max of every /diagnostics window, and the run's max
    # (summary).
    # Exact but for one case: a VM stall between the timer read (which counts the deadlines passed)
    # and rigd's clock read (the recorded t) can put a deadline between the two, and when the loop is
    # then busy with queued frames the next tick cannot tell: that tick's deadline is one period off.
    slack_us = period_s * 1e6 + 1.0
    diags = rec.topic("/diagnostics")
    first_cmd = commands[0]
    mismatches = []
    for k, (prev, d) in enumerate(zip([{"t_s": 0.0}] + diags, diags)):
        if prev["t_s"] < first_cmd or d["tick_jitter_max_us"] == 0.0:
            continue
        inside = [j for t, j in zip(commands, jitter) if prev["t_s"] < t <= d["t_s"] + 1e-9]
        # A window that ends after the last command may hold the final tick, which sends no command (the
        # loop's last window; a record written just after it, with no tick in it, is skipped above).
        last = k == len(diags) - 1 or d["t_s"] >= commands[-1]
        if inside and (max(inside) > d["tick_jitter_max_us"] + slack_us
                       or (not last and abs(max(inside) - d["tick_jitter_max_us"]) > slack_us)):
            mismatches.append(f"window to {d['t_s']:.3f} s: rigd {d['tick_jitter_max_us']:.0f} us, here {max(inside):.0f} us")
    if mismatches:
        problems.append("tick jitter reconstructed from /actuator/command disagrees with rigd's /diagnostics: "
                        + "; ".join(mismatches[:5]))
    run_max = summary["counters"]["max_tick_jitter_us"]
    if max(jitter) > run_max + 1.0:
        problems.append(f"reconstructed max tick jitter {max(jitter):.0f} us exceeds rigd's summary max {run_max:.0f} us")
    s = sorted(jitter)
    # rigd's own figures, for the record: the largest per-window p99 bounds the run's p99 from above.
    p99_windows = max((d["tick_jitter_p99_us"] for d in diags), default=float("nan"))
    print(f"two_process_check: rigd's /diagnostics: largest 1 s window p99 {p99_windows:.0f} us, "
          f"largest window max {max((d['tick_jitter_max_us'] for d in diags), default=float('nan')):.0f} us")
    print(f"two_process_check: control-tick jitter over vcan0 ({len(s)} ticks with a command, "
          f"{1 / period_s:.0f} Hz): p50 {percentile(s, 0.5):.0f} us, p99 {percentile(s, 0.99):.0f} us, "
          f"max {s[-1]:.0f} us; rigd's summary: max {run_max:.0f} us, "
          f"{summary['counters']['late_ticks']} ticks a period or more late of {summary['counters']['control_ticks']}")
    return jitter


def compare(vm: Recording, vm_summary: dict, sim: Recording, sim_summary: dict, db, problems: list,
            timing: list) -> None:
    meta = sim.metadata
    rate_hz = float(meta["rig"]["sample_rate_hz"])
    k_t = float(meta["rig"]["tire_stiffness_n_per_m"])
    pre_roll_s = float(meta["excitation"]["pre_roll_s"])
    window = tuple(sim_summary["excitation_window_s"])
    if tuple(vm_summary["excitation_window_s"]) != window:
        problems.append(f"excitation windows differ: VM {vm_summary['excitation_window_s']}, virtual bus {window}")
        return
    recomputed = {}
    for what, rec, summary in (("VM", vm, vm_summary), ("virtual bus", sim, sim_summary)):
        mine, _pre = window_metrics(series_from(rec), window, pre_roll_s, rate_hz, k_t)
        recomputed[what] = mine
        for metric in RMS_METRICS:
            theirs = summary["preview"][metric]
            if abs(mine[metric] - theirs) > 1e-9 * max(abs(theirs), 1e-12) + 1e-12:
                problems.append(f"{what} run: {metric} from its recording is {mine[metric]!r}, rigd printed {theirs!r}")
        if mine["samples"] != summary["preview"]["samples"]:
            problems.append(f"{what} run: {mine['samples']} samples in the window from its recording, rigd says {summary['preview']['samples']}")
    n_vm, n_sim = vm_summary["preview"]["samples"], sim_summary["preview"]["samples"]
    if n_vm != n_sim:
        problems.append(f"samples in the excitation window: VM {n_vm}, virtual bus {n_sim}")

    shift_s, residual = input_difference(actuator_position(vm, db), actuator_position(sim, db), window,
                                         pre_roll_s, rate_hz)
    print(f"two_process_check: the bench's input (actuator position on the DAQ time base): the VM run's is "
          f"{1e3 * shift_s:+.0f} ms off the reference's; aligned, the rest differs by {100 * residual:.2f} % RMS")
    if residual > MAX_INPUT_DISTORTION:
        # The stall that explains it: the longest gap between two control commands in the window.
        commands = [c["t_s"] for c in vm.topic("/actuator/command")]
        stall_s = max((b - a for a, b in zip(commands, commands[1:]) if window[0] <= b and a <= window[1]),
                      default=0.0)
        text = (f"the VM run's actuator motion differs from the reference's by {100 * residual:.1f} % RMS once "
                f"aligned (more than {100 * MAX_INPUT_DISTORTION:.0f} %); the longest gap between two control "
                f"commands in the excitation window is {1e3 * stall_s:.0f} ms")
        if stall_s >= STALL_S:
            timing.append(text + f" (a VM stall of {1e3 * STALL_S:.0f} ms or more explains it)")
        else:
            problems.append(text + f": no stall of {1e3 * STALL_S:.0f} ms explains it")
        return
    tolerance = rms_tolerance(series_from(sim), window, pre_roll_s, rate_hz, k_t, shift_s, residual)
    # The share of the window's control ticks the VM run served: an emulated CPU starved by the host
    # runs a debug rigd's loop at a fraction of its rate for seconds, moving the setpoint in steps.
    control_period_s = 1.0 / float(meta["rig"]["control_rate_hz"])
    commands = [c["t_s"] for c in vm.topic("/actuator/command") if window[0] <= c["t_s"] < window[1]]
    served = len(commands) * control_period_s / (window[1] - window[0])
    print(f"two_process_check: the VM run served {100 * served:.0f} % of the control ticks in the window")
    print(f"two_process_check: samples in the excitation window {window[0]:.2f}-{window[1]:.2f} s: VM {n_vm}, virtual bus {n_sim}")
    for metric in RMS_METRICS:
        v, s = vm_summary["preview"][metric], sim_summary["preview"][metric]
        tol, noise, shift, distortion, sigma = tolerance[metric]
        ok = abs(v - s) <= tol
        print(f"    {metric:28s} VM {v:10.6g}  virtual bus {s:10.6g}  diff {100 * (v - s) / s:+6.2f} %  "
              f"tolerance {100 * tol / s:5.2f} % (noise {100 * noise / s:.2f} % [sigma {sigma:.3g}], "
              f"shift {100 * shift / s:.2f} %, distortion {100 * distortion / s:.2f} %)  {'ok' if ok else 'MISMATCH'}")
        if not ok:
            text = f"{metric}: VM {v:.6g}, virtual bus {s:.6g}: differ by {abs(v - s):.3g}, more than the tolerance {tol:.3g}"
            if served < MIN_SERVED_TICKS:
                timing.append(text + f" (the VM served only {100 * served:.0f} % of the control ticks)")
            else:
                problems.append(text)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vm-out", required=True)
    ap.add_argument("--sim-mcap", required=True)
    ap.add_argument("--sim-summary", required=True)
    ap.add_argument("--config", required=True, help="the rig config both runs used")
    ap.add_argument("--suspension", required=True)
    ap.add_argument("--dbc", required=True)
    ap.add_argument("--save-mcap", help="where to write the VM run's recording (default: next to --vm-out)")
    ap.add_argument("--verdict", help="also write the problems here as JSON: fatal ones, and the timing ones "
                                      "a VM stall explains (for e2e.sh's retry decision)")
    args = ap.parse_args()
    problems, timing = [], []

    sec = sections(open(args.vm_out, encoding="utf-8", errors="replace").read())
    for need in ("rigd.json", "bus.log.gz.b64", "run.mcap.gz.b64"):
        if need not in sec:
            print(f"two_process_check: FAIL: no '{need}' section in the VM output {args.vm_out}")
            write_verdict(args.verdict, [f"no '{need}' section in the VM output"], [])
            return 1
    save = args.save_mcap or args.vm_out + ".run.mcap"
    with open(save, "wb") as f:
        f.write(gzip.decompress(base64.b64decode(sec["run.mcap.gz.b64"])))
    bus_log = gzip.decompress(base64.b64decode(sec["bus.log.gz.b64"])).decode()
    try:
        vm_summary = json.loads(sec["rigd.json"])
        sim_summary = json.load(open(args.sim_summary))
        vm, sim = Recording(save), Recording(args.sim_mcap)
    except (ValueError, OSError) as e:
        print(f"two_process_check: FAIL: {e}")
        write_verdict(args.verdict, [str(e)], [])
        return 1
    db = cantools.database.load_file(args.dbc)
    files = {"rig.toml": args.config, "rig.dbc": args.dbc, "suspension.toml": args.suspension}
    print(f"two_process_check: {save}: {len(vm.topics)} channels, "
          + ", ".join(f"{t} {len(vm.topic(t))}" for t in sorted(vm.topics)))

    check_run(vm_summary, "VM run", problems, timing)
    check_run(sim_summary, "virtual-bus run", problems)
    check_recording(vm, vm_summary, files, "VM recording", problems)
    check_recording(sim, sim_summary, files, "virtual-bus recording", problems)
    check_bus(vm, bus_log, db, problems)
    check_noise(vm, vm_summary, bus_log, db, problems)
    period_s = 1.0 / float(vm.metadata["rig"]["control_rate_hz"])
    jitter = check_jitter(vm, vm_summary, period_s, problems)
    if not problems and not timing:
        compare(vm, vm_summary, sim, sim_summary, db, problems, timing)
    write_verdict(args.verdict, problems, timing, max_tick_jitter_us=max(jitter, default=None))
    return conclude("two_process_check", problems, timing)


if __name__ == "__main__":
    sys.exit(main())
