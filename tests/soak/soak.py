#!/usr/bin/env python3
"""The daemon's soak test (issue 15): `rigd serve --sim --virtual-time` runs the paper protocol's
campaign back to back, for a day of the campaigns' own (virtual) time by default, while other
clients churn connections on its Unix socket; afterwards its resident memory, descriptors, threads
and each campaign's journal size must have stayed bounded.

Not part of CI (a day of virtual time is about 15 campaigns, 5-10 min of wall time on a quiet
2-core machine with a release build). Run it from the repository:

    cargo build --release -p rigd
    python3 tests/soak/soak.py                      # 24 h of virtual time
    python3 tests/soak/soak.py --virtual-hours 0.1  # one campaign: the figures the unit's
                                                    # TasksMax=, MemoryMax= and descriptor reserve
                                                    # are set from (deploy/rigd.service)

It prints one line per campaign and a summary, writes `samples.csv` (one row every 0.2 s of wall
time: RSS, descriptors, threads) into `--out`, and the peaks (the kernel's RSS high-water mark, VmHWM;
threads and descriptors as sampled, so a shorter peak can be missed), and exits 1 when a bound below is broken, 2 when the
daemon could not be run. Only this standard library is needed.

The bounds, and why they are what they are:
- RSS: the highest RSS seen during the second half of the campaigns is at most the highest of the
  first half plus RSS_GROWTH_MIB (allocator fragmentation moves a few MiB; a leak of one buffer per
  run or per connection over 80 runs and thousands of connections per campaign shows far more).
- Descriptors and threads: between campaigns (the daemon idle, no churn) they are back to what they
  were after the first campaign, within IDLE_SLACK (a connection closing as it is counted).
- Journal: every campaign's journal is within JOURNAL_SLACK of the first's size (the same plan
  makes the same lines; a journal that grows with the daemon's age is a leak into the file).
Finished campaign folders but the last KEEP are deleted as the soak goes (a paper-protocol
campaign records ~270 MB), which the daemon must also take in its stride.
"""

from __future__ import annotations

import argparse
import csv
import http.client
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PLAN = ROOT / "rig-configs" / "campaigns" / "paper-protocol.toml"
CONFIG = ROOT / "rig-configs" / "3wpg-3000.toml"

RSS_GROWTH_MIB = 16.0
IDLE_SLACK = 2
JOURNAL_SLACK = 0.02
KEEP = 2
# A liveness limit per campaign (wall time), generous for a loaded machine; no check depends on it.
CAMPAIGN_LIVENESS_S = 1800.0


class UnixHTTPConnection(http.client.HTTPConnection):
    """HTTP/1.1 over the daemon's Unix socket."""

    def __init__(self, path: Path, timeout: float = 60.0):
        super().__init__("rigd", timeout=timeout)
        self.socket_path = str(path)

    def connect(self) -> None:
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.sock.settimeout(self.timeout)
        self.sock.connect(self.socket_path)


def request(sock: Path, method: str, path: str, body: dict | None = None) -> tuple[int, dict]:
    conn = UnixHTTPConnection(sock)
    try:
        data = json.dumps(body).encode() if body is not None else None
        headers = {"Content-Type": "application/json"} if body is not None else {}
        conn.request(method, path, body=data, headers=headers)
        resp = conn.getresponse()
        text = resp.read().decode()
        return resp.status, (json.loads(text) if text else {})
    finally:
        conn.close()


def proc_status(pid: int, field: str) -> int:
    """A number field of /proc/<pid>/status (`VmRSS`, `VmHWM` in KiB, `Threads`)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1])
    raise OSError(f"no {field} in /proc/{pid}/status")


def proc_figures(pid: int) -> tuple[float, int, int]:
    """RSS (MiB), open descriptors and threads of `pid`."""
    fds = len(os.listdir(f"/proc/{pid}/fd"))
    return proc_status(pid, "VmRSS") / 1024.0, fds, proc_status(pid, "Threads")


class Churn(threading.Thread):
    """Clients coming and going on the socket: a full `GET /status`, a connection closed without a
    byte, one that sends half its headers and leaves, in turn, as fast as the daemon answers."""

    def __init__(self, sock: Path):
        super().__init__(daemon=True)
        self.sock = sock
        self.running = threading.Event()
        self.stop = threading.Event()
        self.connections = 0
        self.failures = 0

    def run(self) -> None:
        kinds = ("status", "silent", "half")
        i = 0
        while not self.stop.is_set():
            if not self.running.wait(0.2):
                continue
            kind = kinds[i % len(kinds)]
            i += 1
            try:
                if kind == "status":
                    code, _ = request(self.sock, "GET", "/status")
                    if code != 200:
                        self.failures += 1
                else:
                    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
                    s.settimeout(10)
                    s.connect(str(self.sock))
                    if kind == "half":
                        s.sendall(b"GET /status HTTP/1.1\r\nHost: rig")
                    s.close()
                self.connections += 1
            except OSError:
                self.failures += 1
            time.sleep(0.005)


def journal_span_s(journal: Path) -> float:
    """The campaign clock's span of a journal: its last line's time minus its first's."""
    from datetime import datetime

    lines = [json.loads(x) for x in journal.read_text().splitlines() if x.strip()]

    def t(entry: dict) -> float:
        return datetime.fromisoformat(entry["t"].replace("Z", "+00:00")).timestamp()

    return t(lines[-1]) - t(lines[0])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--virtual-hours", type=float, default=24.0,
                    help="campaigns' own time to run, hours (0.1 to 240; default 24)")
    ap.add_argument("--rigd", type=Path, default=ROOT / "target" / "release" / "rigd",
                    help="the rigd binary (default target/release/rigd)")
    ap.add_argument("--out", type=Path, default=Path("/tmp/rigd-soak"),
                    help="work folder: state dir, socket, samples.csv (emptied first)")
    args = ap.parse_args()
    if not 0.1 <= args.virtual_hours <= 240:
        print("soak: --virtual-hours must be 0.1 to 240", file=sys.stderr)
        return 2
    if not args.rigd.is_file():
        print(f"soak: no rigd binary at {args.rigd} (cargo build --release -p rigd)", file=sys.stderr)
        return 2
    shutil.rmtree(args.out, ignore_errors=True)
    args.out.mkdir(parents=True)
    state, sock = args.out / "state", args.out / "rigd.sock"
    plan_text = PLAN.read_text().replace("confirm = true", "confirm = false", 1)
    assert "confirm = false" in plan_text, "the paper protocol's plan no longer says confirm = true"

    daemon = subprocess.Popen(
        [str(args.rigd), "serve", "--sim", "--virtual-time", "--config", str(CONFIG),
         "--state-dir", str(state), "--socket", str(sock)],
        stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
        stderr=open(args.out / "daemon.log", "wb"),
        env={k: v for k, v in os.environ.items() if not k.startswith("RIGD_TEST_") and k != "NOTIFY_SOCKET"},
    )
    samples: list[tuple[float, float, int, int]] = []
    stop_sampling = threading.Event()

    def sample() -> None:
        t0 = time.monotonic()
        while not stop_sampling.wait(0.2):
            try:
                samples.append((time.monotonic() - t0, *proc_figures(daemon.pid)))
            except OSError:
                return

    churn = Churn(sock)
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                if request(sock, "GET", "/status")[0] == 200:
                    break
            except OSError:
                pass
            if daemon.poll() is not None or time.monotonic() > deadline:
                print(f"soak: the daemon did not answer (see {args.out / 'daemon.log'})", file=sys.stderr)
                return 2
            time.sleep(0.1)
        threading.Thread(target=sample, daemon=True).start()
        churn.start()

        virtual_s, n = 0.0, 0
        idle: list[tuple[float, int, int]] = []
        journals: list[int] = []
        rss_peaks: list[float] = []
        while virtual_s < args.virtual_hours * 3600.0:
            n += 1
            start_sample = len(samples)
            churn.running.set()
            code, started = request(sock, "POST", "/campaigns", {"plan": plan_text, "source": str(PLAN)})
            if code != 201:
                print(f"soak: campaign {n} not started: {code} {started}", file=sys.stderr)
                return 1
            end = time.monotonic() + CAMPAIGN_LIVENESS_S
            while True:
                _, status = request(sock, "GET", "/status")
                campaign = status.get("campaign") or {}
                if campaign.get("id") == started["id"] and not campaign.get("active", True):
                    break
                if time.monotonic() > end or daemon.poll() is not None:
                    print(f"soak: campaign {n} did not end: {status}", file=sys.stderr)
                    return 1
                time.sleep(0.5)
            churn.running.clear()
            time.sleep(1.5)  # the churn's last connections close
            outcome = campaign["outcome"]
            if outcome.get("result") != "completed" or "error" in (outcome.get("report") or {}):
                print(f"soak: campaign {n} ended so: {outcome}", file=sys.stderr)
                return 1
            folder = Path(started["dir"])
            journal = folder / "journal.jsonl"
            span = journal_span_s(journal)
            virtual_s += span
            journals.append(journal.stat().st_size)
            rss, fds, threads = proc_figures(daemon.pid)
            idle.append((rss, fds, threads))
            peak = max((s[1] for s in samples[start_sample:]), default=rss)
            rss_peaks.append(peak)
            print(f"campaign {n:3}: {span / 3600:.2f} h virtual ({virtual_s / 3600:.1f} h in all), "
                  f"journal {journals[-1]} B, RSS peak {peak:.1f} MiB, idle: RSS {rss:.1f} MiB, "
                  f"{fds} descriptors, {threads} threads; churn {churn.connections} connections "
                  f"({churn.failures} failed)", flush=True)
            finished = sorted(p for p in (state / "campaigns").iterdir() if p.is_dir())
            for old in finished[:-KEEP]:
                shutil.rmtree(old)
        hwm_mib = proc_status(daemon.pid, "VmHWM") / 1024.0
    finally:
        churn.stop.set()
        stop_sampling.set()
        if daemon.poll() is None:
            daemon.send_signal(signal.SIGTERM)
            try:
                daemon.wait(60)
            except subprocess.TimeoutExpired:
                daemon.kill()
        with open(args.out / "samples.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["wall_s", "rss_mib", "descriptors", "threads"])
            w.writerows(samples)

    problems = []
    half = len(rss_peaks) // 2
    if half:
        first, second = max(rss_peaks[:half]), max(rss_peaks[half:])
        if second > first + RSS_GROWTH_MIB:
            problems.append(f"RSS grew: peak {first:.1f} MiB in the first half, {second:.1f} MiB in the second")
    base = idle[0]
    for i, (rss, fds, threads) in enumerate(idle[1:], start=2):
        if abs(fds - base[1]) > IDLE_SLACK or abs(threads - base[2]) > IDLE_SLACK:
            problems.append(f"after campaign {i}: {fds} descriptors, {threads} threads "
                            f"(after the first: {base[1]}, {base[2]})")
    for i, size in enumerate(journals[1:], start=2):
        if abs(size - journals[0]) > JOURNAL_SLACK * journals[0]:
            problems.append(f"campaign {i}'s journal is {size} B, the first's {journals[0]} B")
    if churn.failures:
        problems.append(f"{churn.failures} of the churn's connections failed")
    print(f"soak: {n} campaigns, {virtual_s / 3600:.1f} h of virtual time, {churn.connections} churned "
          f"connections; peaks: RSS {hwm_mib:.1f} MiB (VmHWM), {max(s[3] for s in samples)} threads, "
          f"{max(s[2] for s in samples)} descriptors (sampled every 0.2 s); samples in {args.out / 'samples.csv'}")
    for p in problems:
        print(f"soak: FAILED: {p}", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
