#!/bin/sh
# e2e-guest.sh: the guest half of e2e.sh (busybox sh, inside the VM started by run-in-vm.sh).
#
# Two processes over the kernel's vcan0, in real time: the emulated bench (`sim-rig run --bus vcan0`)
# in the background, and one `rigd run --bus vcan0` against it, while `candump -L vcan0` records the
# bus and `cangen vcan0 -I 5A5 -g 20` puts frames with an identifier unknown to the DBC on it. Both
# processes take the same rig config (E2E_RIG_CONFIG). python3 is not in the guest, so nothing is
# decoded here: rigd's and sim-rig's summaries, the candump log, sim-rig's input trace (every frame it
# received, with the tick that handled it: `sim-rig run --trace`) and rigd's recording (gzip + base64)
# are printed between `==== BEGIN name` / `==== END name` lines on stdout, which run-in-vm.sh
# streams back; e2e.sh checks them on the host.
#
# Attempts (E2E_ATTEMPTS, default 1): each is a fresh candump, cangen, sim-rig and rigd run, printed
# between `==== ATTEMPT n BEGIN` / `==== ATTEMPT n END` lines. After an attempt that is not the last, the
# guest reads one line from stdin (run-in-vm.sh --stdin: e2e.sh, once it has checked the attempt):
# `retry` runs the next attempt, anything else (or nothing within 120 s) ends here. So a run spoilt by a
# VM stall can be repeated in the same boot; e2e.sh decides which failures may be retried.
#
# Environment: SIM_RIG, RIGD (binary paths), E2E_RIG_CONFIG, E2E_EXCITATION, E2E_SUSPENSION, E2E_ATTEMPTS.
# Exit status: the last attempt's rigd exit status (0 when its run completed), or 9/10 when the setup
# here failed.
set -e
: "${SIM_RIG:?SIM_RIG is not set}"
: "${RIGD:?RIGD is not set}"
CONFIG=${E2E_RIG_CONFIG:?E2E_RIG_CONFIG is not set}
EXCITATION=${E2E_EXCITATION:?E2E_EXCITATION is not set}
SUSPENSION=${E2E_SUSPENSION:-rig-configs/suspensions/original.toml}
OUT=/tmp/e2e
ATTEMPTS=${E2E_ATTEMPTS:-1}
# Each process on one CPU of its own. The PF_CAN core delivers a sent frame to the other sockets on
# vcan0 through the sending CPU's network backlog (netif_rx); a thread that moves to the other CPU
# between two sends can have its second frame delivered before the first, which is still queued on the
# CPU it left (seen: DaqSampleA 1329 before 1328). A real CAN controller sends in order. Pinned, each
# sender's frames go through one backlog, in order. (tests/vcan/README.md, "Frame order".)
if [ "$(nproc)" -ge 2 ]; then
	PIN_RIGD="taskset -c 0" PIN_SIM="taskset -c 1"
else
	PIN_RIGD="" PIN_SIM=""
fi
# Socket receive buffers of 4 MiB (the kernel's default is 208 KiB, about 60 ms of this bus's traffic):
# a starved emulated CPU was seen to leave rigd unread for 100 ms and more, and the kernel then drops
# what no longer fits (counted: rigd's rx_dropped). 4 MiB holds over a second of traffic, longer than
# the VM config's timeouts, so a stall that long trips rigd before a frame is lost. Where /proc/sys is
# not writable (a host without root), the defaults stay.
echo 4194304 >/proc/sys/net/core/rmem_max 2>/dev/null || true
echo 4194304 >/proc/sys/net/core/rmem_default 2>/dev/null || true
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

attempt() { # attempt N: one two-process run in $OUT/N; prints its sections; returns rigd's exit status
	dir=$OUT/$1
	mkdir -p "$dir"
	candump -L vcan0 >"$dir/bus.log" </dev/null &
	CANDUMP=$!
	# Wait until candump's raw socket is bound, so no frame of the run is missed.
	n=0
	until grep -qE '^ +vcan0 ' /proc/net/can/rcvlist_all; do
		n=$((n + 1)); [ $n -lt 200 ] || { echo "e2e-guest: candump never bound to vcan0"; exit 9; }
		sleep 0.05
	done

	# 50 noise frames/s: enough to be heard and counted, little enough not to load the emulated CPU.
	cangen vcan0 -I 5A5 -L 8 -g 20 </dev/null &
	CANGEN=$!

	t_sim=$(uptime_s)
	$PIN_SIM "$SIM_RIG" run --bus vcan0 --config "$CONFIG" --suspension "$SUSPENSION" --json \
		--trace "$dir/trace.jsonl" </dev/null >"$dir/sim-rig.json" 2>"$dir/sim-rig.stderr" &
	SIM=$!
	# rigd's preflight listens for one heartbeat timeout and refuses a bench it has not heard: start it
	# once sim-rig's actuator heartbeat (0x702, 10 Hz) is on the bus.
	n=0
	until grep -q ' 702#' "$dir/bus.log"; do
		n=$((n + 1)); [ $n -lt 300 ] || { echo "e2e-guest: sim-rig sent no heartbeat in 15 s"; exit 10; }
		kill -0 "$SIM" 2>/dev/null || { echo "e2e-guest: sim-rig exited early"; cat "$dir/sim-rig.stderr"; exit 10; }
		sleep 0.05
	done

	if [ "$1" = 1 ]; then
		# Second warm-up, of rigd's SocketCAN receive path (not run by the virtual-bus warm-up): one
		# second of `rigd monitor` on the live bus. Without it a 750 ms translation stall at rigd's
		# start was seen to outlast the 200 ms the actuator then had to report Enabled.
		$PIN_RIGD "$RIGD" monitor --bus vcan0 --config "$CONFIG" --duration-s 1 </dev/null >/dev/null 2>&1 ||
			{ echo "e2e-guest: rigd monitor --bus vcan0 (the receive-path warm-up) failed"; exit 10; }
	fi

	t_rigd=$(uptime_s)
	set +e
	$PIN_RIGD "$RIGD" run --bus vcan0 --config "$CONFIG" --excitation "$EXCITATION" --suspension "$SUSPENSION" \
		--out "$dir/run.mcap" --json </dev/null >"$dir/rigd.json" 2>"$dir/rigd.stderr"
	rc=$?
	set -e
	t_end=$(uptime_s)
	# SIGTERM: sim-rig stops and prints its summary.
	kill -TERM "$SIM" 2>/dev/null || true
	set +e
	wait "$SIM" 2>/dev/null
	sim_rc=$?
	set -e
	kill "$CANGEN" 2>/dev/null || true
	sleep 0.2
	kill "$CANDUMP" 2>/dev/null || true
	wait 2>/dev/null || true

	echo "==== ATTEMPT $1 BEGIN"
	echo "e2e-guest: attempt $1: guest uptime: sim-rig started $t_sim s, rigd $t_rigd .. $t_end s"
	echo "e2e-guest: attempt $1: rigd run exit $rc, sim-rig exit $sim_rc, bus.log $(wc -l <"$dir/bus.log") lines," \
		"run.mcap $(wc -c <"$dir/run.mcap" 2>/dev/null || echo none) bytes"
	echo "==== BEGIN rigd.stderr"
	tail -n 40 "$dir/rigd.stderr"
	echo "==== END rigd.stderr"
	echo "==== BEGIN sim-rig.stderr"
	tail -n 40 "$dir/sim-rig.stderr"
	echo "==== END sim-rig.stderr"
	echo "==== BEGIN rigd.json"
	cat "$dir/rigd.json"
	echo
	echo "==== END rigd.json"
	echo "==== BEGIN summary.json"
	cat "$dir/sim-rig.json"
	echo
	echo "==== END summary.json"
	echo "==== BEGIN trace.jsonl.gz.b64"
	gzip -c "$dir/trace.jsonl" 2>/dev/null | base64
	echo "==== END trace.jsonl.gz.b64"
	echo "==== BEGIN bus.log.gz.b64"
	gzip -c "$dir/bus.log" | base64
	echo "==== END bus.log.gz.b64"
	if [ -f "$dir/run.mcap" ]; then
		echo "==== BEGIN run.mcap.gz.b64"
		gzip -c "$dir/run.mcap" | base64
		echo "==== END run.mcap.gz.b64"
	fi
	[ "$sim_rc" -eq 0 ] || echo "e2e-guest: attempt $1: sim-rig exited with $sim_rc"
	echo "==== ATTEMPT $1 END rigd-exit $rc"
	# The guest's /tmp is RAM.
	rm -rf "$dir"
	return "$rc"
}

echo "e2e-guest: warm-up from $t_warm s to $(uptime_s) s; pinning: rigd ${PIN_RIGD:-none}, sim-rig ${PIN_SIM:-none}"
i=1
while :; do
	set +e
	attempt "$i"
	RIGD_RC=$?
	set -e
	[ "$i" -lt "$ATTEMPTS" ] || break
	answer=""
	read -r -t 120 answer || true
	[ "$answer" = retry ] || break
	i=$((i + 1))
done
exit "$RIGD_RC"
