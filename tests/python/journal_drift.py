#!/usr/bin/env python3
"""The drift over a variant's repeats as a campaign's journal records it (issue 18 item 3's
measurement; the report's own drift section is item 4): for each variant and excitation, the RMS
body acceleration of repeat 1 and of the last repeat, its least-squares slope per repeat, its
spread (max - min) over the repeats, and the oil temperature (the journal's `oil_start_c` and
`oil_end_c`) at the first run's start and the last run's end; and the campaign's rests.

    python3 tests/python/journal_drift.py campaigns/<campaign folder> [...]

Standard library only.
"""

import json
import sys
from collections import defaultdict
from datetime import datetime


def t_s(text):
    # RFC 3339 with nanoseconds: keep microseconds for datetime, the rest is below the figures.
    head, frac = text.rstrip("Z").split(".")
    return datetime.fromisoformat(head + "+00:00").timestamp() + float("0." + frac)


def slope(ys):
    n = len(ys)
    if n < 2:
        return float("nan")
    xs = range(1, n + 1)
    mx, my = (n + 1) / 2, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx


def main(folders):
    for folder in folders:
        lines = [json.loads(line) for line in open(f"{folder}/journal.jsonl")]
        runs = defaultdict(list)
        rests, oil_rests = [], []
        rest_start = None
        for e in lines:
            if e["event"] == "run_done":
                variant, excitation, _ = e["run"].split("/")
                rms = (e.get("metrics") or {}).get("body_acceleration_rms_mps2")
                runs[(variant, excitation)].append(
                    (rms, e.get("oil_start_c"), e.get("oil_end_c"))
                )
            elif e["event"] == "rest_started":
                rest_start = t_s(e["t"])
                if "until_oil_c" not in e:
                    rests.append(t_s(e["until"]) - rest_start)
            elif e["event"] == "rest_ended":
                oil_rests.append(e["rested_s"])
        first, last = t_s(lines[0]["t"]), t_s(lines[-1]["t"])
        print(f"{folder}: {sum(len(v) for v in runs.values())} runs in {last - first:.0f} s of campaign clock")
        if rests:
            print(f"  {len(rests)} rests of {min(rests):.1f} to {max(rests):.1f} s")
        if oil_rests:
            print(
                f"  {len(oil_rests)} rests that waited for the oil: {min(oil_rests):.1f} to "
                f"{max(oil_rests):.1f} s, mean {sum(oil_rests) / len(oil_rests):.1f} s"
            )
        print("  variant/excitation: RMS body acc. run 1 -> last (change), slope per repeat, spread; oil first start -> last end")
        for (variant, excitation), rs in runs.items():
            a = [r[0] for r in rs]
            oil = f"{rs[0][1]:.2f} -> {rs[-1][2]:.2f} C" if rs[0][1] is not None else "no oil reading"
            print(
                f"  {variant}/{excitation} ({len(a)}): {a[0]:.5f} -> {a[-1]:.5f} m/s^2 "
                f"({100 * (a[-1] - a[0]) / a[0]:+.2f} %), {slope(a):+.2e} m/s^2 per repeat, "
                f"spread {max(a) - min(a):.2e}; {oil}"
            )
            starts = [r[1] for r in rs if r[1] is not None]
            if starts:
                print("    oil at each run's start, C: " + " ".join(f"{c:.2f}" for c in starts))


if __name__ == "__main__":
    main(sys.argv[1:])
