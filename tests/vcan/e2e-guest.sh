#!/bin/sh
# e2e-guest.sh: the guest half of e2e.sh (busybox sh, inside the VM started by run-in-vm.sh).
#
# Two processes over the kernel's vcan0, in real time: the emulated bench (`sim-rig run --bus vcan0`)
# in the background, and one `rigd run --bus vcan0` against it, while `candump -L vcan0` records the
# bus and `cangen vcan0 -I 5A5 -g 20` puts frames with an identifier unknown to the DBC on it. Both
# processes take the same rig config (E2E_RIG_CONFIG). python3 is not in the guest, so nothing is
# decoded here: rigd's and sim-rig's summaries, the candump log and rigd's recording (both gzip +
# base64) are printed between `==== BEGIN name` / `==== END name` lines on stdout, which run-in-vm.sh
# streams back; e2e.sh checks them on the host.
#
# Environment: SIM_RIG, RIGD (binary paths), E2E_RIG_CONFIG, E2E_EXCITATION, E2E_SUSPENSION.
# Exit status: rigd's (0 when its run completed), or 9/10 when the setup here failed.
set -e
: "${SIM_RIG:?SIM_RIG is not set}"
: "${RIGD:?RIGD is not set}"
CONFIG=${E2E_RIG_CONFIG:?E2E_RIG_CONFIG is not set}
EXCITATION=${E2E_EXCITATION:?E2E_EXCITATION is not set}
SUSPENSION=${E2E_SUSPENSION:-rig-configs/suspensions/original.toml}
OUT=/tmp/e2e
# Fresh each time (rigd refuses to overwrite a recording; on a host the directory may be left over).
rm -rf "$OUT"
mkdir -p "$OUT"
uptime_s() { cut -d' ' -f1 /proc/uptime; }

# Warm-up: the same run on rigd's in-process virtual bus, in virtual time (no timing to miss). QEMU's TCG
# translates guest code the first time it runs and keeps the translation for the page, so this takes the
# one-off translation stalls (measured up to ~1 s at the first enable) out of the real-time run below.
t_warm=$(uptime_s)
"$RIGD" run --sim --config "$CONFIG" --excitation "$EXCITATION" --suspension "$SUSPENSION" \
	--out "$OUT/warm-up.mcap" >/dev/null 2>"$OUT/warm-up.stderr" ||
	{ echo "e2e-guest: the warm-up run (rigd run --sim) failed"; cat "$OUT/warm-up.stderr"; exit 10; }
rm -f "$OUT/warm-up.mcap"

candump -L vcan0 >"$OUT/bus.log" &
CANDUMP=$!
# Wait until candump's raw socket is bound, so no frame of the run is missed.
n=0
until grep -qE '^ +vcan0 ' /proc/net/can/rcvlist_all; do
	n=$((n + 1)); [ $n -lt 200 ] || { echo "e2e-guest: candump never bound to vcan0"; exit 9; }
	sleep 0.05
done

# 50 noise frames/s: enough to be heard and counted, little enough not to load the emulated CPU.
cangen vcan0 -I 5A5 -L 8 -g 20 &
CANGEN=$!

t_sim=$(uptime_s)
"$SIM_RIG" run --bus vcan0 --config "$CONFIG" --suspension "$SUSPENSION" --json \
	>"$OUT/sim-rig.json" 2>"$OUT/sim-rig.stderr" &
SIM=$!
# rigd's preflight listens for one heartbeat timeout and refuses a bench it has not heard: start it
# once sim-rig's actuator heartbeat (0x702, 10 Hz) is on the bus.
n=0
until grep -q ' 702#' "$OUT/bus.log"; do
	n=$((n + 1)); [ $n -lt 300 ] || { echo "e2e-guest: sim-rig sent no heartbeat in 15 s"; exit 10; }
	kill -0 "$SIM" 2>/dev/null || { echo "e2e-guest: sim-rig exited early"; cat "$OUT/sim-rig.stderr"; exit 10; }
	sleep 0.05
done

# Second warm-up, of rigd's SocketCAN receive path (not run by the virtual-bus warm-up): one second of
# `rigd monitor` on the live bus. Without it a 750 ms translation stall at rigd's start was seen to
# outlast the 200 ms the actuator has to report Enabled.
"$RIGD" monitor --bus vcan0 --config "$CONFIG" --duration-s 1 >/dev/null 2>&1 ||
	{ echo "e2e-guest: rigd monitor --bus vcan0 (the receive-path warm-up) failed"; exit 10; }

t_rigd=$(uptime_s)
set +e
"$RIGD" run --bus vcan0 --config "$CONFIG" --excitation "$EXCITATION" --suspension "$SUSPENSION" \
	--out "$OUT/run.mcap" --json >"$OUT/rigd.json" 2>"$OUT/rigd.stderr"
RIGD_RC=$?
set -e
t_end=$(uptime_s)
# SIGTERM: sim-rig stops and prints its summary.
kill -TERM "$SIM" 2>/dev/null || true
wait "$SIM" 2>/dev/null
SIM_RC=$?
kill "$CANGEN" 2>/dev/null || true
sleep 0.2
kill "$CANDUMP" 2>/dev/null || true
wait 2>/dev/null || true

echo "e2e-guest: guest uptime: warm-up from $t_warm s, sim-rig started $t_sim s, rigd $t_rigd .. $t_end s"
echo "e2e-guest: rigd run exit $RIGD_RC, sim-rig exit $SIM_RC, bus.log $(wc -l <"$OUT/bus.log") lines," \
	"run.mcap $(wc -c <"$OUT/run.mcap" 2>/dev/null || echo none) bytes"
echo "==== BEGIN rigd.stderr"
tail -n 40 "$OUT/rigd.stderr"
echo "==== END rigd.stderr"
echo "==== BEGIN sim-rig.stderr"
tail -n 40 "$OUT/sim-rig.stderr"
echo "==== END sim-rig.stderr"
echo "==== BEGIN rigd.json"
cat "$OUT/rigd.json"
echo
echo "==== END rigd.json"
echo "==== BEGIN summary.json"
cat "$OUT/sim-rig.json"
echo
echo "==== END summary.json"
echo "==== BEGIN bus.log.gz.b64"
gzip -c "$OUT/bus.log" | base64
echo "==== END bus.log.gz.b64"
if [ -f "$OUT/run.mcap" ]; then
	echo "==== BEGIN run.mcap.gz.b64"
	gzip -c "$OUT/run.mcap" | base64
	echo "==== END run.mcap.gz.b64"
fi
[ "$SIM_RC" -eq 0 ] || echo "e2e-guest: sim-rig exited with $SIM_RC"
exit "$RIGD_RC"
