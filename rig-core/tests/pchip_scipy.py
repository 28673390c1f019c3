"""Evaluates scipy's PchipInterpolator for pchip_scipy.rs.

Reads the JSON request on stdin: a list of {"t": [...], "x": [...], "at": [...]}; writes, per
file, the interpolant's value and first and second derivatives at "at", as JSON on stdout.
"""

import json
import sys

import numpy as np
from scipy.interpolate import PchipInterpolator

out = []
for case in json.load(sys.stdin):
    p = PchipInterpolator(np.array(case["t"]), np.array(case["x"]), extrapolate=False)
    at = np.array(case["at"])
    out.append({"x": p(at).tolist(), "v": p(at, 1).tolist(), "a": p(at, 2).tolist()})
json.dump(out, sys.stdout)
