#!/usr/bin/python3
"""rigd-stub.py: a stand-in for /usr/bin/rigd that probes the sandbox rigd.service gives it.

Owns: the daemon side of deploy/vm/vm-check.sh. It is not the daemon: it honours the daemon contract of
deploy/README.md (argv, sd_notify READY/WATCHDOG/STATUS/STOPPING, the control socket 0660, SIGTERM -> exit 0)
and, at start, tries what rigd must be able to do (an AF_CAN raw socket on the rig config's interface, a
frame round trip, an AF_NETLINK socket, writing its state directory) and what the unit must forbid (IP
sockets, real-time scheduling, setrlimit, writing /etc, seeing /home, /dev/ttyS0 or /proc/meminfo, any
capability). Each probe is recorded as {"ok": bool, "detail": str}, where ok means "the sandbox behaved as
rigd.service intends", and served as JSON at GET /status on the control socket. guest-check.sh asserts on it.

Uses only the Python standard library: it runs from the host's /usr inside the VM.
"""

import errno
import json
import os
import re
import resource
import signal
import socket
import struct
import sys
import time

CHECKS = {}


def check(name, ok, detail):
    CHECKS[name] = {"ok": bool(ok), "detail": str(detail)}
    print(f"rigd-stub: {name}: {'ok' if ok else 'NOT OK'}: {detail}", flush=True)


def expect_denied(name, action, errnos):
    """Runs action(); ok if it fails with one of errnos (the sandbox denied it)."""
    try:
        action()
    except OSError as e:
        check(name, e.errno in errnos, f"denied: {errno.errorcode.get(e.errno, e.errno)}")
        return
    check(name, False, "allowed")


def parse_args(argv):
    """rigd serve --config FILE --state-dir DIR --socket PATH -> dict; raises ValueError naming the problem."""
    if len(argv) < 2 or argv[1] != "serve":
        raise ValueError(f"expected 'serve' as the first argument, got {argv[1:]!r}")
    opts = {}
    rest = argv[2:]
    while rest:
        key = rest.pop(0)
        if key not in ("--config", "--state-dir", "--socket") or not rest:
            raise ValueError(f"unexpected argument {key!r} in {argv[1:]!r}")
        opts[key[2:]] = rest.pop(0)
    missing = {"config", "state-dir", "socket"} - opts.keys()
    if missing:
        raise ValueError(f"missing {sorted(missing)} in {argv[1:]!r}")
    return opts


def notify(msg):
    addr = os.environ.get("NOTIFY_SOCKET")
    if not addr:
        return
    if addr.startswith("@"):
        addr = "\0" + addr[1:]
    with socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM | socket.SOCK_CLOEXEC) as s:
        s.connect(addr)
        s.sendall(msg.encode())


def proc_status_field(name):
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(name + ":"):
                return line.split(":", 1)[1].strip()
    return None


def probe_can(interface):
    """Two raw sockets on the interface: one sends, the other must receive it (vcan loops frames back)."""
    frame_fmt = "=IB3x8s"
    try:
        tx = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
        rx = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
        rx.settimeout(2.0)
        tx.bind((interface,))
        rx.bind((interface,))
        tx.send(struct.pack(frame_fmt, 0x123, 4, b"\xde\xad\xbe\xef"))
        can_id, dlc, data = struct.unpack(frame_fmt, rx.recv(16))
        ok = can_id == 0x123 and data[:dlc] == b"\xde\xad\xbe\xef"
        check("af_can_round_trip", ok, f"{interface}: id {can_id:#x} data {data[:dlc].hex()}")
        tx.close()
        rx.close()
    except OSError as e:
        check("af_can_round_trip", False, f"{interface}: {e}")


def probe_sandbox(opts):
    check("user", os.getuid() != 0 and os.getgid() != 0, f"uid {os.getuid()} gid {os.getgid()}")
    old = os.umask(0o027)
    os.umask(old)
    check("umask", old == 0o027, f"{old:04o}")
    check("no_capabilities", proc_status_field("CapEff") == "0000000000000000"
          and proc_status_field("CapBnd") == "0000000000000000",
          f"CapEff {proc_status_field('CapEff')} CapBnd {proc_status_field('CapBnd')}")
    check("no_new_privs", proc_status_field("NoNewPrivs") == "1", proc_status_field("NoNewPrivs"))
    check("seccomp", proc_status_field("Seccomp") == "2", proc_status_field("Seccomp"))
    env = {k: os.environ.get(k) for k in ("STATE_DIRECTORY", "RUNTIME_DIRECTORY", "WATCHDOG_USEC",
                                          "NOTIFY_SOCKET", "RIGD_CONFIG")}
    check("environment", all(env.values()) and env["WATCHDOG_USEC"] == "10000000", env)
    check("argv", opts["state-dir"] == env["STATE_DIRECTORY"]
          and opts["socket"] == f"{env['RUNTIME_DIRECTORY']}/rigd.sock"
          and opts["config"] == env["RIGD_CONFIG"], sys.argv[1:])

    try:
        with open(opts["config"]) as f:
            m = re.search(r'interface\s*=\s*"([^"]+)"', f.read())
        interface = m.group(1) if m else None
        check("config_readable", interface is not None, f"{opts['config']}: interface {interface}")
    except OSError as e:
        interface = None
        check("config_readable", False, f"{opts['config']}: {e}")
    if interface:
        probe_can(interface)

    try:
        nl = socket.socket(socket.AF_NETLINK, socket.SOCK_RAW, socket.NETLINK_ROUTE)
        nl.bind((0, 0))
        nl.close()
        check("af_netlink", True, "NETLINK_ROUTE socket opened")
    except OSError as e:
        check("af_netlink", False, e)

    try:
        path = os.path.join(opts["state-dir"], "campaigns", "probe")
        with open(path, "w") as f:
            f.write("probe\n")
        mode = os.stat(path).st_mode & 0o777
        os.unlink(path)
        check("state_dir_writable", mode == 0o640, f"{path} created with mode {mode:04o}")
    except OSError as e:
        check("state_dir_writable", False, e)

    expect_denied("no_af_inet", lambda: socket.socket(socket.AF_INET, socket.SOCK_STREAM),
                  {errno.EAFNOSUPPORT, errno.EPERM})
    expect_denied("no_af_inet6", lambda: socket.socket(socket.AF_INET6, socket.SOCK_DGRAM),
                  {errno.EAFNOSUPPORT, errno.EPERM})
    expect_denied("no_af_packet", lambda: socket.socket(socket.AF_PACKET, socket.SOCK_RAW),
                  {errno.EAFNOSUPPORT, errno.EPERM})
    expect_denied("no_realtime", lambda: os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(10)),
                  {errno.EPERM})
    check("nice", os.getpriority(os.PRIO_PROCESS, 0) == -5, f"nice {os.getpriority(os.PRIO_PROCESS, 0)}")
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    check("nofile_limit", soft == 4096, f"RLIMIT_NOFILE soft {soft} hard {hard}")
    # Both are always allowed by the kernel (same CPU mask; a higher nice value): only the seccomp filter
    # (~@resources) refuses them. (glibc's setrlimit() is prlimit64, which @system-service allows.)
    expect_denied("no_sched_setaffinity", lambda: os.sched_setaffinity(0, os.sched_getaffinity(0)), {errno.EPERM})
    expect_denied("no_setpriority", lambda: os.setpriority(os.PRIO_PROCESS, 0, -4), {errno.EPERM})
    expect_denied("etc_read_only", lambda: open("/etc/rigd/probe", "w"), {errno.EROFS, errno.EACCES})
    expect_denied("usr_read_only", lambda: open("/usr/rigd-probe", "w"), {errno.EROFS, errno.EACCES})
    expect_denied("no_home", lambda: os.listdir("/home/tech"), {errno.ENOENT, errno.EACCES})
    expect_denied("no_root_home", lambda: os.listdir("/root/.cache"), {errno.ENOENT, errno.EACCES})
    expect_denied("no_serial_device", lambda: open("/dev/ttyS0", "rb"), {errno.ENOENT, errno.EACCES})
    expect_denied("no_proc_meminfo", lambda: open("/proc/meminfo"), {errno.ENOENT, errno.EACCES})
    check("proc_self_visible", os.path.exists("/proc/self/status"), "/proc/self/status")
    check("private_tmp", not os.path.exists("/tmp/rigd-vm-check-host-marker"),
          "/tmp marker from outside the unit not visible")


def serve(opts):
    sock_path = opts["socket"]
    srv = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM | socket.SOCK_CLOEXEC)
    srv.bind(sock_path)
    bound_mode = os.stat(sock_path).st_mode & 0o777
    # The daemon contract: chmod after bind (umask 0027 leaves it 0750, too tight for group rig).
    os.chmod(sock_path, 0o660)
    check("socket_bound_mode", bound_mode == 0o750, f"{sock_path} was {bound_mode:04o} after bind")
    srv.listen(8)
    srv.settimeout(1.0)

    stopping = False

    def on_term(signum, frame):
        nonlocal stopping
        stopping = True

    signal.signal(signal.SIGTERM, on_term)
    notify("READY=1\nSTATUS=stub: idle, sandbox probes done")
    last_ping = 0.0
    while not stopping:
        now = time.monotonic()
        if now - last_ping >= 2.0:
            notify("WATCHDOG=1")
            last_ping = now
        try:
            conn, _ = srv.accept()
        except (socket.timeout, InterruptedError):
            continue
        with conn:
            conn.settimeout(2.0)
            try:
                request = conn.recv(4096).decode(errors="replace")
            except OSError:
                continue
            first = request.split("\r\n", 1)[0]
            if first.startswith("GET /status "):
                body = json.dumps({"stub": True, "checks": CHECKS}).encode()
                head = "HTTP/1.1 200 OK\r\nContent-Type: application/json\r\n"
            else:
                body = b'{"error": "not found"}'
                head = "HTTP/1.1 404 Not Found\r\nContent-Type: application/json\r\n"
            head += f"Content-Length: {len(body)}\r\nConnection: close\r\n\r\n"
            conn.sendall(head.encode() + body)

    notify("STOPPING=1\nSTATUS=stub: safe stop (ramping home)")
    print("rigd-stub: SIGTERM: safe stop, ramping home", flush=True)
    time.sleep(1.0)
    srv.close()
    print("rigd-stub: stopped cleanly", flush=True)
    return 0


def main():
    try:
        opts = parse_args(sys.argv)
    except ValueError as e:
        print(f"rigd-stub: {e}", file=sys.stderr)
        return 2
    probe_sandbox(opts)
    return serve(opts)


if __name__ == "__main__":
    sys.exit(main())
