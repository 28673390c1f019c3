#!/usr/bin/env bash
# e2e.sh: the SocketCAN end-to-end test in ONE VM boot (issue 7, part 2), for ci.sh to call.
#
# Guest (tests/vcan/e2e-guest.sh): sim-rig runs the emulated bench on vcan0 in real time, writing its
# input trace, and one `rigd run --bus vcan0` drives it (two processes over the kernel's bus), while
# candump -L records the bus and cangen puts frames with an id unknown to the DBC (0x5A5) on it. The
# guest prints both summaries, the candump log, the trace and rigd's recording. Host:
#   tests/vcan/e2e_check.py          the bus log: cantools decode against the DBC, checksums, counters,
#                                    sim-rig's counts equal to what candump saw, the noise ignored;
#   tests/vcan/two_process_check.py  the chain rigd -> bus -> sim-rig -> bus -> rigd, byte for byte,
#                                    with sim-rig's frames checked against `sim-rig replay` of its
#                                    trace (the model, offline) and rigd's /sensors against the model
#                                    sample by sample; the recording; then it prints the timing figures
#                                    (tests/vcan/distortion.py: jitter, stalls, distortion against the
#                                    same run with `rigd run --sim` on the virtual bus);
#   tests/vcan/import_check.py       on a completed run: candump's own log of it through `rigd import`
#                                    and `rigd report`; every sample rigd recorded live is in the
#                                    import, bit for bit;
#   tests/vcan/checker_selftest.py   on a passing attempt: broken copies of its output (a wrong sensor
#                                    value, a command recorded but never sent) must fail the checks.
# Fails loudly (non-zero, banner) when the VM cannot run: exit 125 from run-in-vm.sh is a VM failure and
# fails this script too.
#
# Retries, for measured causes only: the guest makes up to E2E_ATTEMPTS (3) attempts in the one boot.
# Each attempt is checked here as soon as the guest has printed it, while the guest waits (run-in-vm.sh
# --stdin), and e2e.sh answers `retry` ONLY when every correctness check passed and what remains is a
# run the emulated CPU was too slow for: rigd's run ended on an enable timeout or a timeout-type trip
# (with the CommandWatchdog fault and EStop that follow on sim-rig's side), or the kernel dropped
# frames from rigd's full receive queue. How many control ticks were served is printed, never judged:
# a starved but correct run passes. Any other problem fails at once. Each attempt's verdict, and the reason for a retry, is printed.
#
# Usage: tests/vcan/e2e.sh    (env: CARGO_TARGET_DIR, where sim-rig and rigd are built; E2E_PROFILE,
#                              which build: release (default) or debug;
#                              RIGD_VM_E2E_ARGS, extra run-in-vm.sh options; E2E_KEEP=DIR keeps the
#                              VM's raw output, each attempt's and both recordings there, to rerun the
#                              checks on them; E2E_ATTEMPTS, at most this many attempts, default 3)
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$ROOT"
TARGET=${CARGO_TARGET_DIR:-$ROOT/target}
# Which build runs in the VM (ci.sh builds it): release by default, as on a bench PC; see ci.sh.
PROFILE=${E2E_PROFILE:-release}
[[ $PROFILE == debug || $PROFILE == release ]] || { echo "vcan e2e: E2E_PROFILE must be debug or release" >&2; exit 1; }
SIM_RIG=$TARGET/$PROFILE/sim-rig
RIGD=$TARGET/$PROFILE/rigd
# The rig config both processes load: the bench's, at rates and limits a TCG VM can hold (see its header).
CONFIG=${E2E_RIG_CONFIG:-tests/vcan/3wpg-3000-vm.toml}
EXCITATION=tests/vcan/step-short.toml
SUSPENSION=rig-configs/suspensions/original.toml
DBC=rig-configs/3wpg-3000.dbc
read -r -a EXTRA <<<"${RIGD_VM_E2E_ARGS:-}"
ATTEMPTS=${E2E_ATTEMPTS:-3}
[[ $ATTEMPTS =~ ^[1-9]$ ]] || { echo "vcan e2e: E2E_ATTEMPTS must be 1 to 9, got '$ATTEMPTS'" >&2; exit 1; }
die() {
	printf '\n!!! vcan e2e: %s\n' "$*" >&2
	exit 1
}
[[ -x $SIM_RIG ]] || die "$SIM_RIG is not built (cargo build --profile $PROFILE -p sim-rig)"
[[ -x $RIGD ]] || die "$RIGD is not built (cargo build --profile $PROFILE -p rigd)"
"$SIM_RIG" replay --help >/dev/null 2>&1 || die "$SIM_RIG has no 'replay' subcommand: rebuild it"
"$RIGD" run --help >/dev/null 2>&1 || die "$RIGD has no 'run' subcommand: rebuild it"
for module in cantools mcap jsonschema; do
	python3 -c "import $module" 2>/dev/null || die "python3 $module is not installed on the host (pip install $module)"
done

if [[ -n ${E2E_KEEP:-} ]]; then
	WORK=$E2E_KEEP
	mkdir -p "$WORK"
else
	WORK=$(mktemp -d "${TMPDIR:-/tmp}/rigd-vm-e2e.XXXXXX")
	trap 'rm -rf "$WORK"' EXIT
fi
t0=$SECONDS
# The reference first, on the virtual bus in virtual time (the VM run is compared with it): run while
# the VM is up it would take the host CPU from the emulated one.
rm -f "$WORK/sim.mcap"
"$RIGD" run --sim --config "$CONFIG" --excitation "$EXCITATION" --suspension "$SUSPENSION" \
	--out "$WORK/sim.mcap" --json >"$WORK/sim.json" 2>"$WORK/sim.stderr" ||
	{ cat "$WORK/sim.stderr" >&2; die "the reference run on the virtual bus (rigd run --sim) failed"; }
echo "vcan e2e: reference run (rigd run --sim) took $((SECONDS - t0)) s"

# The guest reads our answers from its stdin: a FIFO held open here (fd 3), so it never sees EOF early.
rm -f "$WORK/answers"
mkfifo "$WORK/answers"
exec 3<>"$WORK/answers"
t1=$SECONDS
# Two vCPUs, rigd pinned to one and sim-rig to the other (e2e-guest.sh says why; README "Frame order").
tests/vcan/run-in-vm.sh --stdin --cpus 2 "${EXTRA[@]}" --timeout $((60 + 50 * ATTEMPTS)) --workdir "$ROOT" \
	--also "$SIM_RIG" --also "$RIGD" --also /usr/bin/candump --also /usr/bin/cangen --also tests/vcan \
	--env "SIM_RIG=$SIM_RIG" --env "RIGD=$RIGD" --env "E2E_RIG_CONFIG=$CONFIG" \
	--env "E2E_EXCITATION=$EXCITATION" --env "E2E_SUSPENSION=$SUSPENSION" --env "E2E_ATTEMPTS=$ATTEMPTS" \
	-- "$ROOT/tests/vcan/e2e-guest.sh" <"$WORK/answers" >"$WORK/vm.out" &
VM=$!
trap 'kill "$VM" 2>/dev/null || true; [[ -n ${E2E_KEEP:-} ]] || rm -rf "$WORK"' EXIT

# What two_process_check.py (and checker_selftest.py) are given besides the attempt's output.
CHECK_ARGS=(--sim-mcap "$WORK/sim.mcap" --sim-summary "$WORK/sim.json" --config "$CONFIG"
	--suspension "$SUSPENSION" --dbc "$DBC" --sim-rig "$SIM_RIG")

# check_attempt N: the checks on attempt N's part of the VM output; sets VERDICT (pass, retry or fail)
# and WHY, and prints both.
check_attempt() {
	local n=$1 out=$WORK/attempt-$n.out
	sed -n "/^==== ATTEMPT $n BEGIN\$/,/^==== ATTEMPT $n END /p" "$WORK/vm.out" >"$out"
	local rc
	rc=$(sed -n "s/^==== ATTEMPT $n END rigd-exit \([0-9]*\)\$/\1/p" "$out")
	echo "--- attempt $n: what the guest said, and the two processes' stderr"
	awk '/^==== BEGIN /{sec=$3; if (sec ~ /stderr$/) print "--- " sec; next} /^==== END /{sec=""; next}
		sec == "" || sec ~ /stderr$/' "$out" | head -n 60 || true
	echo "--- attempt $n: checks"
	python3 tests/vcan/e2e_check.py "$out" "$DBC" --verdict "$out.bus.json" || true
	python3 tests/vcan/two_process_check.py --vm-out "$out" "${CHECK_ARGS[@]}" \
		--save-mcap "$WORK/vm-run-$n.mcap" --verdict "$out.run.json" || true
	if [[ -f $WORK/vm-run-$n.mcap ]] && ! python3 tests/python/check_mcap.py "$WORK/vm-run-$n.mcap" --validate >/dev/null; then
		echo '{"fatal": ["rigd'"'"'s VM recording fails tests/python/check_mcap.py --validate"], "timing": []}' >"$out.mcap.json"
	else
		echo '{"fatal": [], "timing": []}' >"$out.mcap.json"
		[[ -f $WORK/vm-run-$n.mcap ]] && echo "vcan e2e: tests/python/check_mcap.py --validate: rigd's VM recording is valid"
	fi
	# can-utils' own candump -L capture of a completed run, imported and reported (rigd import).
	if [[ $rc == 0 && -f $WORK/vm-run-$n.mcap ]]; then
		python3 tests/vcan/import_check.py --vm-out "$out" --vm-mcap "$WORK/vm-run-$n.mcap" --rigd "$RIGD" \
			--config "$CONFIG" --excitation "$EXCITATION" --suspension "$SUSPENSION" \
			--work "$WORK/import-$n" --verdict "$out.import.json" || true
	else
		echo '{"fatal": [], "timing": []}' >"$out.import.json"
	fi
	local decision
	decision=$(python3 - "$rc" "$out.bus.json" "$out.run.json" "$out.mcap.json" "$out.import.json" <<-'PY'
		import json, sys
		rc, paths = sys.argv[1], sys.argv[2:]
		fatal, timing = [], []
		for p in paths:
		    try:
		        v = json.load(open(p))
		        fatal += v["fatal"]; timing += v["timing"]
		    except (OSError, ValueError, KeyError) as e:
		        fatal.append(f"{p}: no verdict from the check ({e})")
		if rc == "":
		    fatal.append("the guest printed no rigd exit status for this attempt")
		elif rc != "0" and not timing:
		    fatal.append(f"rigd run exited {rc} for no reason a slow emulated CPU explains")
		if fatal:
		    print("fail " + "; ".join(fatal)[:1500])
		elif timing:
		    print("retry " + "; ".join(timing)[:1500])
		else:
		    print("pass")
	PY
	)
	VERDICT=${decision%% *}
	WHY=${decision#"$VERDICT"}
	WHY=${WHY# }
}

RESULT=fail
REASONS=()
n=1
while :; do
	# Wait for attempt n, or for the VM to end without it.
	until grep -q "^==== ATTEMPT $n END " "$WORK/vm.out" 2>/dev/null; do
		kill -0 "$VM" 2>/dev/null || break
		sleep 0.2
	done
	if ! grep -q "^==== ATTEMPT $n END " "$WORK/vm.out" 2>/dev/null; then
		REASONS+=("the guest ended before attempt $n was complete")
		break
	fi
	echo "vcan e2e: attempt $n printed after $((SECONDS - t1)) s of VM; checking it"
	check_attempt "$n"
	case $VERDICT in
	pass)
		echo "vcan e2e: attempt $n of $ATTEMPTS: PASS"
		RESULT=pass
		# The checks must also be able to fail: broken copies of this attempt's output (a wrong
		# sensor value in rigd's recording, a command rigd recorded but never sent) must fail them.
		if ! python3 tests/vcan/checker_selftest.py "$WORK/attempt-$n.out" -- "${CHECK_ARGS[@]}"; then
			RESULT=fail
			REASONS+=("the checks passed broken copies of attempt $n's output (checker_selftest.py)")
		fi
		;;
	retry)
		echo "vcan e2e: attempt $n of $ATTEMPTS: FAILED on what a slow emulated CPU explains: $WHY"
		REASONS+=("attempt $n: $WHY")
		if ((n < ATTEMPTS)); then
			echo "vcan e2e: attempt $n: RETRY (every timing-independent check passed)"
			echo retry >&3
			n=$((n + 1))
			continue
		fi
		REASONS+=("all $ATTEMPTS attempts were too slow to be control runs")
		;;
	*)
		echo "vcan e2e: attempt $n of $ATTEMPTS: FAIL (not retried): $WHY"
		REASONS+=("attempt $n: $WHY")
		;;
	esac
	break
done
echo stop >&3
set +e
wait "$VM"
RC=$?
set -e
exec 3>&-
echo "vcan e2e: VM run took $((SECONDS - t1)) s (boot, warm-up, $n attempt(s), output), exit $RC"
awk '!/^==== ATTEMPT /{next} {print "vcan e2e: guest: " $0}' "$WORK/vm.out" | head -n 20
((RC != 125)) || die "run-in-vm.sh exit 125: the VM could not run, the SocketCAN end-to-end test did NOT run"
[[ $RESULT == pass ]] || die "$(printf '%s; ' "${REASONS[@]}")"
((RC == 0)) || die "attempt $n passed its checks but the guest exited $RC"
echo "vcan e2e: PASS in $((SECONDS - t0)) s, attempt $n of $ATTEMPTS${REASONS[0]:+ (retried: ${REASONS[*]})}"
