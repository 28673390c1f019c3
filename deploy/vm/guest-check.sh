#!/bin/bash
# guest-check.sh: the guest side of deploy/vm/vm-check.sh; runs as root under the VM's systemd, after
# rigd.service has started (rigd-vm-check.service orders it so).
#
# Owns: the assertions about the deployment as systemd really runs it: vcan0 created and up by networkd,
# rigd started only after systemd-networkd-wait-online@vcan0, running as rigd:rig with the directories and
# socket modes the README promises, the socket usable by group rig and by nobody else, the sandbox probes of
# the stub (rigd-stub.py) all as intended, the live exposure score, and a clean SIGTERM stop (exit 0,
# /run/rigd removed). Prints one line per check; the exit status (0 all passed, 1 any failed) also goes to
# ttyS2 for the host.
set -u
stty -F /dev/ttyS1 raw -echo 2>/dev/null
stty -F /dev/ttyS2 raw -echo 2>/dev/null
failures=0
ok() { echo "  ok    $*"; }
bad() {
    echo "  FAIL  $*"
    failures=$((failures + 1))
}
expect_eq() { # description got expected
    if [[ $2 == "$3" ]]; then ok "$1: $2"; else bad "$1: got '$2', expected '$3'"; fi
}
prop() { systemctl show -P "$2" "$1"; }
finish() {
    echo
    if ((failures)); then
        echo "--- journalctl -b (rigd, networkd) ---"
        journalctl -b --no-pager -o short-monotonic -u rigd -u systemd-networkd -u 'systemd-networkd-wait-online@*' |
            tail -n 60
    fi
    echo "guest-check: $failures failure(s)"
    printf '%d\n' $((failures ? 1 : 0)) >/dev/ttyS2
    sync
    exit $((failures ? 1 : 0))
}

echo "== the bus"
expect_eq "vcan module loaded" "$(grep -c '^vcan ' /proc/modules)" 1
link=$(ip -details link show vcan0 2>&1)
if [[ $link == *"vcan"* && $link == *"<"*"UP"*">"* ]]; then ok "vcan0 exists, is vcan and UP"; else bad "vcan0: $link"; fi
expect_eq "networkd state of vcan0" "$(networkctl status vcan0 --no-pager 2>&1 | sed -nE 's/^ *State: (.*)/\1/p')" \
    "carrier (configured)"
expect_eq "systemd-networkd-wait-online@vcan0" "$(prop systemd-networkd-wait-online@vcan0.service ActiveState)" active

echo "== the service"
expect_eq "rigd.service state" "$(prop rigd ActiveState)/$(prop rigd SubState)" active/running
if [[ $(prop rigd ActiveState) != active ]]; then
    systemctl status rigd --no-pager -l
    finish
fi
online_at=$(prop systemd-networkd-wait-online@vcan0.service ActiveEnterTimestampMonotonic)
started_at=$(prop rigd ExecMainStartTimestampMonotonic)
if ((started_at >= online_at && online_at > 0)); then
    ok "rigd started $(((started_at - online_at) / 1000)) ms after vcan0 was online"
else
    bad "rigd started at ${started_at} us, before wait-online@vcan0 finished at ${online_at} us"
fi
expect_eq "restarts" "$(prop rigd NRestarts)" 0
pid=$(prop rigd MainPID)
expect_eq "main process user:group" "$(ps -o user= -o group= -p "$pid" | tr -s ' ')" "rigd rig"
expect_eq "status text from sd_notify" "$(prop rigd StatusText)" "stub: idle, sandbox probes done"
if [[ $(prop rigd WatchdogTimestampMonotonic) -gt 0 ]]; then ok "watchdog pings received (NotifyAccess=main)"; else
    bad "no WATCHDOG=1 received"
fi
expect_eq "/run/rigd" "$(stat -c '%U:%G %a' /run/rigd)" "rigd:rig 750"
expect_eq "/run/rigd/rigd.sock" "$(stat -c '%U:%G %a %F' /run/rigd/rigd.sock)" "rigd:rig 660 socket"
expect_eq "/var/lib/rigd" "$(stat -c '%U:%G %a' /var/lib/rigd)" "rigd:rig 750"
expect_eq "/var/lib/rigd/campaigns" "$(stat -c '%U:%G %a' /var/lib/rigd/campaigns)" "rigd:rig 750"
expect_eq "/etc/rigd" "$(stat -c '%U:%G %a' /etc/rigd)" "root:rig 750"

echo "== the control socket"
status_json=$(setpriv --reuid=tech --regid=tech --init-groups \
    curl -sS --max-time 10 --unix-socket /run/rigd/rigd.sock http://rigd/status 2>&1)
rc=$?
if ((rc == 0)); then ok "technician in group rig: GET /status answered"; else bad "technician: curl exit $rc: $status_json"; fi
out=$(setpriv --reuid=other --regid=other --init-groups \
    curl -sS --max-time 10 --unix-socket /run/rigd/rigd.sock http://rigd/status 2>&1)
rc=$?
if ((rc != 0)) && [[ $out == *"ermission denied"* || $out == *"onnect"* ]]; then
    ok "user outside rig refused (curl exit $rc)"
else
    bad "user outside rig got through (curl exit $rc): $out"
fi

echo "== the sandbox, as seen from inside rigd (rigd-stub.py probes)"
if [[ $status_json == *'"stub": true'* ]]; then
    probe_report=$(python3 -c '
import json, sys
checks = json.loads(sys.argv[1])["checks"]
for name, c in checks.items():
    print(("ok   " if c["ok"] else "FAIL ") + name + ": " + c["detail"])
' "$status_json" 2>&1) || bad "could not parse /status: $status_json"
    while IFS= read -r line; do
        case $line in
        "ok   "*) ok "${line#ok   }" ;;
        *) bad "${line#FAIL }" ;;
        esac
    done <<<"$probe_report"
    # A probe that never ran is a failure too (e.g. no CAN round trip because the config was unreadable).
    for probe in af_can_round_trip af_netlink no_af_inet socket_bound_mode state_dir_writable; do
        grep -q " $probe: " <<<"$probe_report" || bad "probe $probe did not run"
    done
else
    echo "  (not the stub: no sandbox probes)"
fi

echo "== exposure of the running unit (systemd-analyze security, online)"
systemd-analyze security rigd.service --no-pager 2>&1 | tail -n 1 | sed 's/^/  /'

echo "== safe stop"
t0=$(date +%s%N)
systemctl stop rigd
t1=$(date +%s%N)
ok "systemctl stop took $(((t1 - t0) / 1000000)) ms"
expect_eq "stop result" "$(prop rigd Result) code=$(prop rigd ExecMainCode) status=$(prop rigd ExecMainStatus)" \
    "success code=1 status=0"
if [[ ! -e /run/rigd ]]; then ok "/run/rigd removed at stop"; else bad "/run/rigd left behind"; fi
if journalctl -b -u rigd --no-pager | grep -q 'stopped cleanly'; then ok "journal: rigd logged its clean stop"; else
    bad "journal: no 'stopped cleanly' from rigd"
fi

finish
