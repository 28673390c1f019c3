#!/usr/bin/env python3
"""distortion.py: how much the emulated CPU distorted the two-process run, measured, never asserted.

A real-time run in a TCG VM on a shared host is late now and then: control ticks run late or are
skipped, the setpoint then holds and jumps, and the bench's response differs from the ideal run's.
That is a property of the machine, not of rigd, so two_process_check.py asserts correctness only
(every frame, every sample, against the bus and the model's replay) and prints these figures:

- control-tick jitter per tick, from /actuator/command's recorded tick and time (tick_jitter_us), beside
  rigd's own /diagnostics and summary figures;
- stalls: the longest gap between two control commands, in the whole run and in the excitation
  window, and the share of the window's control ticks that were served;
- the distortion against the ideal run (rigd run --sim on the virtual bus, same config and seeds):
  the time shift that best aligns the two runs' actuator positions, what differs once aligned (%
  RMS of the reference motion), and each RMS metric of both runs with their difference.

Nothing here is a pass/fail criterion. A run the host starved (a quarter of its ticks served was
seen at host load 6) is still a correct run when every check of two_process_check.py passes: rigd
sent the right commands for the times it ran at, the bench followed them, and rigd recorded what the
bench sent. Whether a control loop that late is acceptable is rigd's own call, by its timeouts (a
run that trips on one fails or is retried, two_process_check.py).
"""
import base64
import bisect
import math

# The four RMS metrics rigd prints and stores, and the /sensors field each comes from.
RMS_METRICS = {
    "body_acceleration_rms_mps2": "body_acceleration_mps2",
    "suspension_deflection_rms_m": "suspension_deflection_m",
    "tire_deflection_rms_m": "tire_deflection_m",
    "tire_dynamic_load_rms_n": "tire_deflection_m",
}


def percentile(sorted_values: list, q: float) -> float:
    """Nearest-rank percentile, as rigd's TickWindow computes it."""
    rank = min(max(math.ceil(q * len(sorted_values)), 1), len(sorted_values))
    return sorted_values[rank - 1]


def tick_jitter_us(commands: list, period_s: float) -> list:
    """Per-tick lateness of rigd's control ticks, us: each /actuator/command records the time it was
    sent (t_s) and the tick it was sent on, whose deadline is tick x period after the run's start."""
    return [(c["t_s"] - c["tick"] * period_s) * 1e6 for c in commands]


def window_metrics(samples: list, window: tuple, pre_roll_s: float, rate_hz: float, k_t: float) -> dict:
    """rigd's RMS metrics (rig_core::metrics::run_metrics), recomputed from /sensors: the series
    starts at the last sample at or before the pre-roll's start; the static level of each channel is
    its mean over the pre-roll; RMS about it over the window; the tire load is k_t times the tire
    deflection."""
    start_s, end_s = window
    first = max(i for i, s in enumerate(samples) if s["t_s"] <= start_s - pre_roll_s)
    t0 = samples[first]["t_s"]
    index = lambda t: first + max(math.ceil((t - t0) * rate_hz - 1e-6), 0)
    pre = range(index(start_s - pre_roll_s), index(start_s))
    win = range(index(start_s), index(end_s))
    out = {}
    for metric, field in RMS_METRICS.items():
        level = sum(samples[i][field] for i in pre) / len(pre)
        scale = k_t if metric == "tire_dynamic_load_rms_n" else 1.0
        out[metric] = scale * math.sqrt(sum((samples[i][field] - level) ** 2 for i in win) / len(win))
    out["samples"] = len(win)
    return out


def actuator_position(rec, db) -> list:
    """The emulated actuator's measured position, m, on the DAQ time base: sim-rig sends a tick's
    DaqSampleA, DaqSampleB and ActuatorStatus in that order, so each ActuatorStatus frame in
    /can/frames belongs to the sample of the DaqSampleA before it. Returns sorted (t_s, position_m)."""
    daq, status = db.get_message_by_name("DaqSampleA"), db.get_message_by_name("ActuatorStatus")
    modulus = 1 << next(s.length for s in daq.signals if s.name == "SampleCounter")
    t_of = {s["counter"] % modulus: s["t_s"] for s in rec.topic("/sensors")}
    out, counter = [], None
    for f in rec.topic("/can/frames"):
        if f["direction"] != "rx" or f["error"]:
            continue
        if f["id"] == daq.frame_id:
            counter = daq.decode(base64.b64decode(f["data"]), decode_choices=False)["SampleCounter"]
        elif f["id"] == status.frame_id and counter in t_of:
            mm = status.decode(base64.b64decode(f["data"]), decode_choices=False)["MeasuredPosition"]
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


def input_difference(vm_x: list, sim_x: list, window: tuple, pre_roll_s: float) -> tuple:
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


def measure(vm, vm_summary: dict, sim, sim_summary: dict, db) -> dict:
    """Prints the figures above; returns them (for the verdict file): max_tick_jitter_us,
    longest_gap_s, window_gap_s, served, shift_s, distortion and metric differences."""
    meta = vm.metadata
    period_s = 1.0 / float(meta["rig"]["control_rate_hz"])
    window = tuple(vm_summary["excitation_window_s"])
    command_msgs = vm.topic("/actuator/command")
    commands = [c["t_s"] for c in command_msgs]
    facts = {}
    if not commands:
        print("distortion: no /actuator/command messages: nothing to measure")
        return facts

    jitter = sorted(tick_jitter_us(command_msgs, period_s))
    c = vm_summary["counters"]
    diags = vm.topic("/diagnostics")
    print(f"distortion: control-tick jitter over vcan0 ({len(jitter)} ticks with a command, "
          f"{1 / period_s:.0f} Hz), from the recorded ticks: p50 {percentile(jitter, 0.5):.0f} us, "
          f"p99 {percentile(jitter, 0.99):.0f} us, max {jitter[-1]:.0f} us; rigd's own: max "
          f"{c['max_tick_jitter_us']:.0f} us, largest 1 s window p99 "
          f"{max((d['tick_jitter_p99_us'] for d in diags), default=float('nan')):.0f} us, "
          f"{c['late_ticks']} of {c['control_ticks']} ticks a period or more late")
    facts["max_tick_jitter_us"] = jitter[-1]

    gaps = list(zip(commands, commands[1:]))
    longest = max((b - a for a, b in gaps), default=0.0)
    in_window = max((b - a for a, b in gaps if window[0] <= b and a <= window[1]), default=0.0)
    served_cmds = [t for t in commands if window[0] <= t < window[1]]
    served = len(served_cmds) * period_s / (window[1] - window[0])
    print(f"distortion: stalls: longest gap between two control commands {1e3 * longest:.0f} ms in the run, "
          f"{1e3 * in_window:.0f} ms in the excitation window; {100 * served:.0f} % of the window's control "
          f"ticks served")
    facts.update(longest_gap_s=longest, window_gap_s=in_window, served=served)

    if vm_summary.get("preview") is None or sim_summary.get("preview") is None:
        print("distortion: no RMS preview in one of the runs: no comparison with the ideal run")
        return facts
    if tuple(sim_summary["excitation_window_s"]) != window:
        print(f"distortion: the excitation windows differ (VM {window}, virtual bus "
              f"{sim_summary['excitation_window_s']}): no comparison with the ideal run")
        return facts
    pre_roll_s = float(meta["excitation"]["pre_roll_s"])
    shift_s, residual = input_difference(actuator_position(vm, db), actuator_position(sim, db), window, pre_roll_s)
    print(f"distortion: against the ideal run (rigd run --sim, virtual bus): the VM run's actuator motion is "
          f"{1e3 * shift_s:+.0f} ms off; aligned, it differs by {100 * residual:.2f} % RMS of the reference motion")
    facts.update(shift_s=shift_s, distortion=residual)
    for metric in RMS_METRICS:
        v, s = vm_summary["preview"][metric], sim_summary["preview"][metric]
        facts[f"diff {metric}"] = (v - s) / s
        print(f"    {metric:28s} VM {v:10.6g}  ideal {s:10.6g}  diff {100 * (v - s) / s:+6.2f} %")
    return facts
