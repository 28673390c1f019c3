#!/usr/bin/env python3
"""deploy/measure-resources.py: the peak memory, threads and descriptors of `rigd serve` running the paper
protocol (80 runs of 10 s, then the report) on the simulated bench in virtual time, from which the unit's
TasksMax=, MemoryMax= and the descriptor reserve are set (deploy/rigd.service, src/service/limits.rs).

Usage: python3 deploy/measure-resources.py [path/to/rigd]   (default target/release/rigd; run in the repo)

Peak RSS is the kernel's own high-water mark (VmHWM); threads and descriptors are sampled between status
requests (every 50 ms or so), so a shorter peak can be missed. Takes as long as the campaign does (minutes
with a release build).
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

rigd = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "target/release/rigd")
work = tempfile.mkdtemp(prefix="rigd-measure-")
sock = os.path.join(work, "rigd.sock")
daemon = subprocess.Popen(
    [rigd, "serve", "--sim", "--virtual-time", "--config", "rig-configs/3wpg-3000.toml",
     "--state-dir", os.path.join(work, "state"), "--socket", sock],
    stderr=open(os.path.join(work, "log"), "w"))


def cli(*args):
    return subprocess.run([rigd, *args, "--socket", sock], capture_output=True, text=True, timeout=120)


def sample():
    fields = dict(l.split(":", 1) for l in open(f"/proc/{daemon.pid}/status").read().splitlines())
    return (int(fields["VmHWM"].split()[0]), int(fields["Threads"]),
            len(os.listdir(f"/proc/{daemon.pid}/fd")))


try:
    while cli("status").returncode != 0:
        time.sleep(0.1)
    print("idle: peak RSS kB, threads, descriptors =", sample())
    print(cli("start", "rig-configs/campaigns/paper-protocol.toml").stdout.strip())
    peak, confirmed, t0 = list(sample()), set(), time.time()
    while True:
        campaign = json.loads(cli("status", "--json").stdout).get("campaign") or {}
        phase = (campaign.get("status") or {}).get("phase") or {}
        if phase.get("phase") == "awaiting_confirmation" and phase["variant"] not in confirmed:
            cli("confirm")
            confirmed.add(phase["variant"])
        peak = [max(p, s) for p, s in zip(peak, sample())]
        if campaign and not campaign.get("active"):
            print("outcome:", campaign["outcome"]["result"], "after", round(time.time() - t0), "s")
            break
        time.sleep(0.05)
    print("peak: RSS kB, threads, descriptors =", peak)
finally:
    daemon.terminate()
    daemon.wait()
    shutil.rmtree(work, ignore_errors=True)
