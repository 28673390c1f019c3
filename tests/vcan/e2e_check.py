#!/usr/bin/env python3
"""e2e_check.py: host-side checks of what e2e-guest.sh brought back from the VM.

Reads the VM's stdout (the marker sections written by e2e-guest.sh), then checks the candump -L log
of the two-process run (sim-rig and rigd on vcan0) against the DBC with cantools: every frame with a
DBC identifier decodes at its DBC length, every ActuatorStatus (sim-rig) and ActuatorCmd (rigd)
checksum is the CRC-8 SAE J1850 the DBC describes, alive counters step by one (mod 16), DAQ sample
counters step by one and DaqSampleA/B pairs agree, the noise identifier 0x5A5 was on the bus, and
sim-rig's summary agrees with the log (frames sent, rigd's commands all accepted, the noise ignored).
rigd's own recording is checked by two_process_check.py. Prints sim-rig's send-period jitter as candump timestamps it (informational).
Prints what it found; exits 1 with the reasons on any failure. With --verdict, also writes the
problems as JSON for e2e.sh's retry decision: "fatal" ones, and "timing" ones that only follow from
rigd's run ending on a VM stall (stall_explained: sim-rig's CommandWatchdog fault, the EStop it heard).

Usage: e2e_check.py VM_STDOUT DBC [--verdict VERDICT.json]
"""
import base64
import collections
import gzip
import json
import sys

import cantools

NOISE_ID = 0x5A5
# rigd's trips that a VM stall explains: something was not heard for longer than its timeout. Every
# other trip (a limit, a frozen or implausible sensor, a following error, sample loss...) is a failure.
TIMEOUT_TRIPS = {"sensor_timeout", "actuator_status_missing", "heartbeat_missing"}


def stall_explained(rigd_summary) -> str | None:
    """Why rigd's run ended early, if a VM stall explains it; None if it completed or failed otherwise.

    Explained: the actuator did not report Enabled within the enable window, or the run was stopped by
    a timeout-type trip (a sensor, the actuator's status or a heartbeat unheard for its timeout, or the
    actuator's own CommandWatchdog fault: it heard no command for command_watchdog_ms)."""
    if not isinstance(rigd_summary, dict):
        return None
    outcome = rigd_summary.get("outcome") or {}
    if outcome.get("outcome") == "enable-failed" and "did not report Enabled within" in outcome.get("detail", ""):
        return "enable timeout: " + outcome["detail"]
    if outcome.get("outcome") != "stopped":
        return None
    stopping = [t for t in rigd_summary.get("trips", []) if t.get("action") in ("stop-run", "e-stop")]
    if not stopping:
        return None
    first = min(stopping, key=lambda t: t.get("t_s", 0.0))
    watchdog = first.get("kind") == "actuator_fault" and "fault CommandWatchdog" in first.get("text", "")
    if first.get("kind") in TIMEOUT_TRIPS or watchdog:
        return f"timeout trip at {first.get('t_s', float('nan')):.3f} s: {first.get('kind')}: {first.get('text', '')}"
    return None


def write_verdict(path: str | None, fatal: list, timing: list, **facts) -> None:
    """The checks' findings for e2e.sh's retry decision: `fatal` problems fail the test at once,
    `timing` ones are what a VM stall explains (see stall_explained)."""
    if path:
        with open(path, "w") as f:
            json.dump({"fatal": fatal, "timing": timing, **facts}, f, indent=1)


def crc8_j1850(data: bytes) -> int:
    """CRC-8 SAE J1850: polynomial 0x1D, initial value 0xFF, final XOR 0xFF (check value 0x4B)."""
    crc = 0xFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


assert crc8_j1850(b"123456789") == 0x4B


def sections(text: str) -> dict:
    out, name, buf = {}, None, []
    for line in text.splitlines():
        if line.startswith("==== BEGIN "):
            name, buf = line[len("==== BEGIN ") :], []
        elif line.startswith("==== END ") and name:
            out[name] = "\n".join(buf)
            name = None
        elif name:
            buf.append(line)
    return out


def parse_candump_l(log: str):
    """Yields (line_no, t_s, iface, can_id, data) from candump -L lines '(t) vcan0 123#DEAD'."""
    for n, line in enumerate(log.splitlines(), 1):
        if not line.strip():
            continue
        t, iface, frame = line.split()
        ident, _, payload = frame.partition("#")
        yield n, float(t.strip("()")), iface, int(ident, 16), bytes.fromhex(payload)


def summary_vs_bus(summary: dict, counts: collections.Counter, by_id: dict, stall: str | None) -> tuple:
    """What sim-rig says it sent must be exactly what candump saw (vcan loses nothing), and the noise it
    received must be counted as ignored, not fatal. Returns (problems, timing problems): when rigd's run
    ended on a timeout (`stall`), sim-rig's CommandWatchdog fault and the EStop rigd sent are its
    consequences, not failures of their own."""
    problems, timing = [], []
    try:
        bench, frames = summary["bench"], summary["bench"]["frames"]
    except (KeyError, TypeError) as e:
        return [f"sim-rig summary has no bench.frames ({e})"], []
    seen = {by_id[i].name: c for i, c in counts.items() if i in by_id}
    expect = {
        "actuator_status": seen.get("ActuatorStatus", 0),
        "daq_samples": seen.get("DaqSampleA", 0) + seen.get("DaqSampleB", 0),
        "daq_status": seen.get("DaqStatus", 0),
        "heartbeats": seen.get("ActuatorHeartbeat", 0) + seen.get("DaqHeartbeat", 0),
    }
    for field, on_bus in expect.items():
        if frames.get(field) != on_bus:
            problems.append(f"sim-rig summary frames.{field} = {frames.get(field)}, candump saw {on_bus}")
    if frames.get("sent") != sum(expect.values()):
        problems.append(f"sim-rig summary frames.sent = {frames.get('sent')}, candump saw {sum(expect.values())}")
    if bench.get("samples") != seen.get("DaqSampleA", 0):
        problems.append(f"sim-rig summary samples = {bench.get('samples')}, DaqSampleA frames {seen.get('DaqSampleA', 0)}")
    # sim-rig ignores every frame that is neither a command nor an EStop: rigd's heartbeats (all of them:
    # sim-rig runs from before rigd starts to after it ends) and the noise. cangen runs from before
    # sim-rig starts to after it stops, so sim-rig hears some but at most all of the noise frames.
    ignored = frames.get("ignored_rx", 0)
    rigd_heartbeats = seen.get("RigdHeartbeat", 0)
    if not rigd_heartbeats < ignored <= rigd_heartbeats + counts[NOISE_ID]:
        problems.append(f"sim-rig ignored_rx = {ignored}, expected {rigd_heartbeats + 1}..{rigd_heartbeats + counts[NOISE_ID]} "
                        f"({rigd_heartbeats} RigdHeartbeat frames and some of the {counts[NOISE_ID]} 0x5A5 noise frames)")
    # Every command rigd put on the bus reached the emulated actuator and passed its checks (checksum,
    # alive counter, length): none refused.
    commands = bench.get("commands", {})
    if commands.get("accepted") != seen.get("ActuatorCmd", 0):
        problems.append(f"sim-rig accepted {commands.get('accepted')} commands, candump saw {seen.get('ActuatorCmd', 0)} ActuatorCmd frames")
    for field in ("refused_checksum", "refused_malformed", "refused_stale_alive", "unheard"):
        if commands.get(field):
            problems.append(f"sim-rig commands.{field} = {commands.get(field)}")
    if commands.get("estops"):
        (timing if stall else problems).append(f"sim-rig commands.estops = {commands.get('estops')}")
    for field in ("send_errors", "lost_by_fault"):
        if frames.get(field):
            problems.append(f"sim-rig summary frames.{field} = {frames.get(field)}")
    faults = bench.get("faults") or []
    watchdog_only = bool(faults) and all(f.get("code") == "CommandWatchdog" for f in faults)
    if faults and stall and watchdog_only:
        timing.append("sim-rig's actuator faulted CommandWatchdog: " + json.dumps(faults)[:300])
    elif faults or bench.get("bus_error") or bench.get("model_error"):
        problems.append("sim-rig reported faults/bus_error/model_error: " + json.dumps(
            {k: bench.get(k) for k in ("faults", "bus_error", "model_error")}))
    if problems == [] and timing == []:
        print(f"e2e_check: sim-rig's frame counts match the bus log; it accepted all {commands.get('accepted')} of "
              f"rigd's commands; {ignored - rigd_heartbeats} of the {counts[NOISE_ID]} noise frames heard and ignored, none fatal")
    return problems, timing


def print_period_jitter(log: str, by_id: dict) -> None:
    """sim-rig's 1 kHz send period as candump timestamps it (guest clock, under TCG emulation): the
    inter-arrival of ActuatorStatus frames, p50/p99/max. Informational: the VM is not a timing reference."""
    status_id = next((i for i, m in by_id.items() if m.name == "ActuatorStatus"), None)
    t_s = [t for _n, t, _i, can_id, _d in parse_candump_l(log) if can_id == status_id]
    gaps_ms = sorted((b - a) * 1e3 for a, b in zip(t_s, t_s[1:]))
    if not gaps_ms:
        return
    pct = lambda q: gaps_ms[min(len(gaps_ms) - 1, int(q * len(gaps_ms)))]
    print(f"e2e_check: sim-rig ActuatorStatus period over vcan0 (candump clock, {len(gaps_ms)} gaps): "
          f"p50 {pct(0.5):.3f} ms, p99 {pct(0.99):.3f} ms, max {gaps_ms[-1]:.3f} ms")


def main() -> int:
    args = sys.argv[1:]
    verdict = None
    if len(args) == 4 and args[2] == "--verdict":
        verdict = args[3]
    elif len(args) != 2:
        print(__doc__.split("Usage: ")[1].strip())
        return 2
    vm_out, dbc_path = args[0], args[1]
    problems, timing = [], []
    sec = sections(open(vm_out, encoding="utf-8", errors="replace").read())
    for need in ("summary.json", "bus.log.gz.b64"):
        if need not in sec:
            print(f"e2e_check: FAIL: no '{need}' section in the VM output {vm_out}")
            write_verdict(verdict, [f"no '{need}' section in the VM output"], [])
            return 1
    try:
        stall = stall_explained(json.loads(sec.get("rigd.json", "")))
    except json.JSONDecodeError:
        stall = None
    try:
        summary = json.loads(sec["summary.json"])
    except json.JSONDecodeError as e:
        problems.append(f"sim-rig summary is not JSON: {e}")
        summary = None
    log = gzip.decompress(base64.b64decode(sec["bus.log.gz.b64"])).decode()
    db = cantools.database.load_file(dbc_path)
    by_id = {m.frame_id: m for m in db.messages}

    counts = collections.Counter()
    last_alive, last_sample = {}, {}
    sample_a = {}
    bad_crc = bad_alive = bad_sample = undecodable = 0
    t_first = t_last = None
    for n, t_s, _iface, can_id, data in parse_candump_l(log):
        t_first = t_s if t_first is None else t_first
        t_last = t_s
        counts[can_id] += 1
        if can_id == NOISE_ID:
            continue
        msg = by_id.get(can_id)
        if msg is None:
            problems.append(f"bus.log line {n}: id 0x{can_id:X} is neither in the DBC nor the noise id")
            continue
        try:
            sig = msg.decode(data, decode_choices=False)
        except Exception as e:  # cantools raises several types; any of them means "does not decode"
            undecodable += 1
            if undecodable <= 5:
                problems.append(f"bus.log line {n}: {msg.name} {data.hex()} does not decode: {e}")
            continue
        if "Checksum" in sig:
            covered = 4 if msg.name == "ActuatorCmd" else 5
            want = crc8_j1850(bytes([can_id & 0xFF, can_id >> 8]) + data[:covered])
            if sig["Checksum"] != want:
                bad_crc += 1
                if bad_crc <= 5:
                    problems.append(f"bus.log line {n}: {msg.name} checksum {sig['Checksum']:#04x}, expected {want:#04x}")
        if "AliveCounter" in sig:
            prev = last_alive.get(can_id)
            if prev is not None and sig["AliveCounter"] != (prev + 1) % 16:
                bad_alive += 1
                if bad_alive <= 5:
                    problems.append(f"bus.log line {n}: {msg.name} alive counter {prev} -> {sig['AliveCounter']}")
            last_alive[can_id] = sig["AliveCounter"]
        if "SampleCounter" in sig:
            prev = last_sample.get(can_id)
            if prev is not None and sig["SampleCounter"] != (prev + 1) % (1 << 24):
                bad_sample += 1
                if bad_sample <= 5:
                    problems.append(f"bus.log line {n}: {msg.name} sample counter {prev} -> {sig['SampleCounter']}")
            last_sample[can_id] = sig["SampleCounter"]
            if msg.name == "DaqSampleA":
                sample_a[sig["SampleCounter"]] = True
            elif sig["SampleCounter"] not in sample_a:
                problems.append(f"bus.log line {n}: DaqSampleB counter {sig['SampleCounter']} has no DaqSampleA before it")

    print_period_jitter(log, by_id)
    names = {i: (by_id[i].name if i in by_id else f"0x{i:X}") for i in counts}
    span_s = (t_last - t_first) if t_first is not None else 0.0
    print(f"e2e_check: {sum(counts.values())} frames over {span_s:.2f} s: "
          + ", ".join(f"{names[i]}={c}" for i, c in sorted(counts.items())))
    for need in ("DaqSampleA", "DaqSampleB", "ActuatorHeartbeat", "DaqHeartbeat", "ActuatorCmd", "RigdHeartbeat"):
        if not any(names[i] == need for i in counts):
            problems.append(f"no {need} frame on the bus")
    if counts[NOISE_ID] == 0:
        problems.append("no cangen noise frame (0x5A5) on the bus: the noise part did not run")
    if summary is not None:
        print("e2e_check: sim-rig summary: " + json.dumps(summary)[:600])
        found, timing = summary_vs_bus(summary, counts, by_id, stall)
        problems += found
    print(f"e2e_check: checksum errors {bad_crc}, alive-counter steps wrong {bad_alive}, "
          f"sample-counter steps wrong {bad_sample}, undecodable {undecodable}")
    write_verdict(verdict, problems, timing)
    return conclude("e2e_check", problems, timing, "" if problems else f": {stall}")


def conclude(tool: str, problems: list, timing: list, stall_note: str = "") -> int:
    """Prints the verdict of `tool` (PASS, or FAIL with every problem); its exit status."""
    if problems or timing:
        print(f"{tool}: FAIL" + ("" if problems else f" (only what a VM stall explains{stall_note})"))
        for p in problems[:40]:
            print("    - " + p)
        for p in timing:
            print("    - (stall) " + p)
        return 1
    print(f"{tool}: PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
