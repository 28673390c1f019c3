#!/usr/bin/env python3
"""rigd import of can-utils' own candump -L capture of the VM run (issue 16 item 5, the stretch).

e2e.sh calls this on a passing attempt: the guest's `candump -L vcan0` log (section bus.log.gz.b64) is
imported with `rigd import` (the same rig config, excitation and suspension as the VM run) and reported
with `rigd report`, beside rigd's own recording of the run. Checked, independent of timing: both
import and report succeed and the report uses the run; every sample rigd recorded live is in the
import with the same counter and, for every sensor rigd recorded valid, the same value bit for bit (both come
from the same data bytes; candump's kernel receive times differ from rigd's, and the capture runs on
after rigd's run ends), with at most one sample at each end not in both. A sensor rigd recorded
invalid that the import has is a timing effect (rigd started listening after the sample's first frame,
or a frame came late), counted and printed, not judged. Printed, not judged:
each figure of both reports and their difference (the two time bases differ by the receive latency).

Usage: import_check.py --vm-out ATTEMPT.out --vm-mcap RUN.mcap --rigd RIGD --config RIG.toml
                       --excitation E.toml --suspension S.toml --work DIR [--verdict V.json]
"""

import argparse
import base64
import gzip
import json
import os
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from e2e_check import sections  # noqa: E402
from two_process_check import Recording  # noqa: E402


def run_dir(root: str) -> str:
    d = os.path.join(root, "runs", "original", "step-short")
    os.makedirs(d, exist_ok=True)
    return d


def numbers(value, path, out):
    if isinstance(value, bool):
        return
    if isinstance(value, (int, float)):
        out[path] = value
    elif isinstance(value, list):
        for i, v in enumerate(value):
            numbers(v, f"{path}[{i}]", out)
    elif isinstance(value, dict):
        for k, v in value.items():
            numbers(v, f"{path}.{k}", out)


# The four sensors as `/sensors` names them: `<sensor>_valid` and the value `<sensor>_<unit>`.
SENSORS = ("sprung_displacement", "body_acceleration", "suspension_deflection", "tire_deflection")


def sensor_value(message, sensor):
    """The key of `sensor`'s value in a `/sensors` message (`tire_deflection_m`, ...), or None."""
    return next((k for k in message if k.startswith(sensor + "_") and k != f"{sensor}_valid"), f"{sensor}_m")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for a in ("--vm-out", "--vm-mcap", "--rigd", "--config", "--excitation", "--suspension", "--work"):
        ap.add_argument(a, required=True)
    ap.add_argument("--verdict")
    args = ap.parse_args()
    problems = []
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    sec = sections(open(args.vm_out, encoding="utf-8", errors="replace").read())
    log = os.path.join(args.work, "bus.log")
    with open(log, "wb") as f:
        f.write(gzip.decompress(base64.b64decode(sec["bus.log.gz.b64"])))
    imported_root, live_root = os.path.join(args.work, "imported"), os.path.join(args.work, "live")
    imported = os.path.join(run_dir(imported_root), "run-01.mcap")
    shutil.copy(args.vm_mcap, os.path.join(run_dir(live_root), "run-01.mcap"))
    cmd = [args.rigd, "import", log, "--channel", "vcan0", "--config", args.config, "--excitation",
           args.excitation, "--suspension", args.suspension, "--out", imported, "--json"]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        problems.append(f"rigd import of candump's log exited {p.returncode}: {p.stderr.strip()[:500]}")
    else:
        s = json.loads(p.stdout)
        print(f"import_check: rigd import: {s['counts']}, t0 {s['t0_unix_ns']} ns")
        reports = {}
        for name, root in (("live", live_root), ("imported", imported_root)):
            r = subprocess.run([args.rigd, "report", root, "--json"], capture_output=True, text=True)
            if r.returncode != 0 or json.loads(r.stdout)["runs_used"] != 1:
                problems.append(f"rigd report of the {name} recording: exit {r.returncode}, {r.stdout[:300]} {r.stderr[:300]}")
                continue
            out = {}
            numbers(json.load(open(os.path.join(root, "report", "metrics.json"))), "", out)
            reports[name] = out
        if len(reports) == 2:
            for k, v in reports["live"].items():
                w = reports["imported"].get(k)
                if isinstance(w, (int, float)) and ("rms" in k or "peak" in k or k.endswith("_s")):
                    print(f"import_check: {k}: live {v}, imported {w}, difference {w - v:.3g}")
        live = {m["counter"]: m for m in Recording(args.vm_mcap).topic("/sensors")}
        imp = {m["counter"]: m for m in Recording(imported).topic("/sensors")}
        both = set(live) & set(imp)
        only_live = sorted(set(live) - both)
        if len(only_live) > 2:
            problems.append(f"{len(only_live)} live samples are not in the import (counters {only_live[:5]} ...)")
        # A sensor rigd recorded valid must be in the import, valid, with the same value. One rigd
        # recorded invalid while the import has it is a timing effect, not a decoding difference:
        # rigd's run started listening after that sample's first frame went by (the first sample),
        # or took the sample as partial when a frame came late; candump saw every frame. Counted.
        differ, completed = [], []
        for c in sorted(both):
            a, b = live[c], imp[c]
            if a.get("counter") != b.get("counter"):
                differ.append(c)
                continue
            for sensor in SENSORS:
                valid = f"{sensor}_valid"
                if a.get(valid):
                    if not b.get(valid) or a.get(sensor_value(a, sensor)) != b.get(sensor_value(a, sensor)):
                        differ.append(c)
                        break
                elif b.get(valid):
                    completed.append(c)
        if differ:
            problems.append(f"{len(differ)} samples differ between rigd's recording and the import, first "
                            f"counter {differ[0]}: {live[differ[0]]} vs {imp[differ[0]]}")
        if completed:
            print(f"import_check: {len(set(completed))} samples partial in rigd's recording are whole in the "
                  f"import (frames rigd did not get in time; candump did), counters {sorted(set(completed))[:5]}")
        dt = [abs(imp[c]["t_s"] - live[c]["t_s"]) for c in both if "t_s" in imp[c] and "t_s" in live[c]]
        print(f"import_check: {len(both)} samples in both ({len(only_live)} only live, "
              f"{len(set(imp) - both)} only imported), values equal; time bases differ by up to "
              f"{max(dt, default=0) * 1e6:.1f} us")
    for p_ in problems:
        print(f"import_check: FAIL: {p_}")
    if not problems:
        print("import_check: PASS: can-utils' candump -L log of the VM run imports and reports")
    if args.verdict:
        with open(args.verdict, "w") as f:
            json.dump({"fatal": problems, "timing": []}, f)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
