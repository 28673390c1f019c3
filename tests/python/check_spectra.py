#!/usr/bin/env python3
"""Check the report's spectra against scipy on a recording (`pip install mcap numpy scipy`).

    check_spectra.py METRICS.json EXCITATION VARIANT RUN.mcap...

Reads each recording's /sensors with the reference `mcap` reader, takes the excitation window
from its metadata, and computes with scipy.signal what the report says it computes:

the transmissibilities |H1| = |csd(w, y) / welch(w)| of body (sensor 1) and tire deflection
(sensor 4) over the input w = sensor 1 - sensor 3 - sensor 4, and their coherence
|csd|^2 / (welch(w) welch(y)), Hann, nperseg = half the window, noverlap = nperseg // 2,
each run's spectra averaged over the runs given (they must be all the variant's repeats: its
curves average them, and every run of a variant has as many segments), compared bin by bin with
metrics.json's `responses` of that excitation and variant.

Prints one line per quantity with the largest difference (relative for |H1|, absolute for the
coherence), and exits 1 when one exceeds 1e-9 (both are double-precision FFTs of the same
samples), 2 when a module is missing.
"""

import json
import sys

try:
    import numpy as np
    from scipy import signal
    from mcap.reader import make_reader
except ImportError as e:
    print(f"check_spectra.py: {e} (pip install mcap numpy scipy)", file=sys.stderr)
    sys.exit(2)

TOLERANCE = 1e-9


def read(path):
    with open(path, "rb") as f:
        reader = make_reader(f)
        meta = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    rows = []
    with open(path, "rb") as f:
        for _, _, msg in make_reader(f).iter_messages(topics=["/sensors"]):
            rows.append(json.loads(msg.data))
    return meta, rows


def spectra(path):
    """(f, P_ww, {name: (P_wy, P_yy)}) of one run, as the report computes them."""
    meta, rows = read(path)
    fs = float(meta["rig"]["sample_rate_hz"])
    start = float(meta["excitation"]["start_s"])
    n = int(round(float(meta["excitation"]["duration_s"]) * fs))
    t = np.array([r["t_s"] for r in rows])
    i0 = int(np.argmax(t >= start - 1e-6))
    col = lambda key: np.array([r[key] for r in rows])[i0 : i0 + n]
    xs, susp, tire = col("sprung_displacement_m"), col("suspension_deflection_m"), col("tire_deflection_m")
    w = xs - susp - tire
    nperseg = n // 2
    opts = dict(fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2)
    f, pww = signal.welch(w, **opts)
    outputs = {}
    for name, y in (("body", xs), ("tire", tire)):
        outputs[name] = (signal.csd(w, y, **opts)[1], signal.welch(y, **opts)[1])
    return f, pww, outputs


def main():
    metrics_path, excitation, variant = sys.argv[1:4]
    runs = [spectra(path) for path in sys.argv[4:]]
    f = runs[0][0]
    pww = np.mean([r[1] for r in runs], axis=0)
    with open(metrics_path) as fh:
        report = json.load(fh)
    response = next(
        r for r in report["responses"] if r["excitation"] == excitation and r["variant"] == variant
    )
    ours_f = np.array(response["frequencies_hz"])
    idx = np.searchsorted(f, ours_f - 1e-9)
    if np.max(np.abs(f[idx] - ours_f)) > 1e-9 * np.max(f):
        print("the frequency grids differ", file=sys.stderr)
        return 1
    worst = 0.0
    for name in ("body", "tire"):
        pwy = np.mean([r[2][name][0] for r in runs], axis=0)
        pyy = np.mean([r[2][name][1] for r in runs], axis=0)
        h1 = np.abs(pwy / pww)[idx]
        coherence = (np.abs(pwy) ** 2 / (pww * pyy))[idx]
        ours = np.array(response[name]["magnitude"])
        rel = float(np.max(np.abs(ours - h1) / np.abs(h1)))
        dc = float(np.max(np.abs(np.array(response[name]["coherence"]) - coherence)))
        worst = max(worst, rel, dc)
        print(f"|H1| {name} over input, {len(runs)} runs, {len(ours)} bins: largest relative difference {rel:.3e}")
        print(f"coherence {name}: largest absolute difference {dc:.3e}")
    return 0 if worst <= TOLERANCE else 1


if __name__ == "__main__":
    sys.exit(main())
