#!/bin/sh
# e2e-guest.sh: the guest half of e2e.sh (busybox sh, inside the VM started by run-in-vm.sh).
#
# Runs the emulated bench (`sim-rig run --bus vcan0`) in real time while `candump -L vcan0` records the
# bus and `cangen vcan0 -I 5A5 -g 5` puts frames with an identifier unknown to the DBC on it. python3 is
# not in the guest, so nothing is decoded here: the summary and the candump log (gzip + base64) are
# printed between marker lines on stdout, which run-in-vm.sh streams back; e2e.sh checks them on the host.
# Environment: SIM_RIG (path of the sim-rig binary), E2E_DURATION_S (default 3).
set -e
: "${SIM_RIG:?SIM_RIG is not set}"
DURATION_S=${E2E_DURATION_S:-3}
OUT=/tmp/e2e
mkdir -p "$OUT"

candump -L vcan0 >"$OUT/bus.log" &
CANDUMP=$!
# Wait until candump's raw socket is bound, so no frame of the run is missed.
n=0
until grep -qE '^ +vcan0 ' /proc/net/can/rcvlist_all; do
	n=$((n + 1)); [ $n -lt 200 ] || { echo "e2e-guest: candump never bound to vcan0"; exit 9; }
	sleep 0.05
done

cangen vcan0 -I 5A5 -L 8 -g 5 &
CANGEN=$!

t0=$(cut -d' ' -f1 /proc/uptime)
set +e
"$SIM_RIG" run --bus vcan0 --config rig-configs/3wpg-3000.toml \
	--suspension rig-configs/suspensions/original.toml --duration-s "$DURATION_S" --json \
	>"$OUT/summary.json" 2>"$OUT/sim-rig.stderr"
SIM_RC=$?
set -e
t1=$(cut -d' ' -f1 /proc/uptime)
kill "$CANGEN" 2>/dev/null || true
sleep 0.2
kill "$CANDUMP" 2>/dev/null || true
wait 2>/dev/null || true

echo "e2e-guest: sim-rig exit $SIM_RC, guest uptime $t0 .. $t1 s, bus.log $(wc -l <"$OUT/bus.log") lines"
echo "==== BEGIN sim-rig.stderr"
tail -n 40 "$OUT/sim-rig.stderr"
echo "==== END sim-rig.stderr"
echo "==== BEGIN summary.json"
cat "$OUT/summary.json"
echo
echo "==== END summary.json"
echo "==== BEGIN bus.log.gz.b64"
gzip -c "$OUT/bus.log" | base64
echo "==== END bus.log.gz.b64"
exit "$SIM_RC"
