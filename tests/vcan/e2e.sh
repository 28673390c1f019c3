#!/usr/bin/env bash
# e2e.sh: the SocketCAN end-to-end test in ONE VM boot (issue 7, part 2), for ci.sh to call.
#
# Guest (tests/vcan/e2e-guest.sh): sim-rig runs the emulated bench on vcan0 in real time and one
# `rigd run --bus vcan0` drives it (two processes over the kernel's bus), while candump -L records the
# bus and cangen puts frames with an id unknown to the DBC (0x5A5) on it. The guest prints both
# summaries, the candump log and rigd's recording. Host: the same run with `rigd run --sim` (virtual bus,
# virtual time, same rig config, excitation, suspension and seeds), then
#   tests/vcan/e2e_check.py          the bus log: cantools decode against the DBC, checksums, counters,
#                                    sim-rig's counts equal to what candump saw, the noise ignored;
#   tests/vcan/two_process_check.py  rigd's recording: opens with the mcap reader, channels, metadata,
#                                    attachments, every frame rigd sent is on the bus, the unknown id
#                                    counted and recorded, control-tick jitter, and the comparison of
#                                    sample counts and RMS metrics with the virtual-bus run.
# Fails loudly (non-zero, banner) when the VM cannot run: exit 125 from run-in-vm.sh is a VM failure and
# fails this script too.
#
# Usage: tests/vcan/e2e.sh    (env: CARGO_TARGET_DIR, where debug/sim-rig and debug/rigd are built;
#                              RIGD_VM_E2E_ARGS, extra run-in-vm.sh options; E2E_KEEP=DIR keeps the
#                              VM's raw output and both recordings there, to rerun the checks on them)
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$ROOT"
TARGET=${CARGO_TARGET_DIR:-$ROOT/target}
SIM_RIG=$TARGET/debug/sim-rig
RIGD=$TARGET/debug/rigd
# The rig config both processes load: the bench's, at rates and limits a TCG VM can hold (see its header).
CONFIG=tests/vcan/3wpg-3000-vm.toml
EXCITATION=tests/vcan/step-short.toml
SUSPENSION=rig-configs/suspensions/original.toml
DBC=rig-configs/3wpg-3000.dbc
read -r -a EXTRA <<<"${RIGD_VM_E2E_ARGS:-}"
die() {
	printf '\n!!! vcan e2e: %s\n' "$*" >&2
	exit 1
}
[[ -x $SIM_RIG ]] || die "$SIM_RIG is not built (cargo build -p sim-rig)"
[[ -x $RIGD ]] || die "$RIGD is not built (cargo build -p rigd)"
"$SIM_RIG" run --help >/dev/null 2>&1 || die "$SIM_RIG has no 'run' subcommand: rebuild it (cargo build -p sim-rig)"
"$RIGD" run --help >/dev/null 2>&1 || die "$RIGD has no 'run' subcommand: rebuild it (cargo build -p rigd)"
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
set +e
# Two vCPUs: sim-rig and rigd each get one (QEMU runs them on two host threads); with one, the VM's
# stalls were three times longer (tests/vcan/README.md).
tests/vcan/run-in-vm.sh --cpus 2 "${EXTRA[@]}" --timeout 150 --workdir "$ROOT" \
	--also "$SIM_RIG" --also "$RIGD" --also /usr/bin/candump --also /usr/bin/cangen --also tests/vcan \
	--env "SIM_RIG=$SIM_RIG" --env "RIGD=$RIGD" --env "E2E_RIG_CONFIG=$CONFIG" \
	--env "E2E_EXCITATION=$EXCITATION" --env "E2E_SUSPENSION=$SUSPENSION" \
	-- "$ROOT/tests/vcan/e2e-guest.sh" >"$WORK/vm.out"
RC=$?
set -e
echo "vcan e2e: VM run took $((SECONDS - t0)) s (boot, warm-up, the two-process run, output), exit $RC"
# What the guest said, and the two processes' stderr; not the summaries and files (the checks read them).
awk '/^==== BEGIN /{sec=$3; if (sec ~ /stderr$/) print "--- " sec; next} /^==== END /{sec=""; next}
	sec == "" || sec ~ /stderr$/' "$WORK/vm.out" | head -n 80 || true
((RC != 125)) || die "run-in-vm.sh exit 125: the VM could not run, the SocketCAN end-to-end test did NOT run"

# The same run on the virtual bus, in virtual time: the reference the VM run is compared with.
t1=$SECONDS
rm -f "$WORK/sim.mcap"
"$RIGD" run --sim --config "$CONFIG" --excitation "$EXCITATION" --suspension "$SUSPENSION" \
	--out "$WORK/sim.mcap" --json >"$WORK/sim.json" 2>"$WORK/sim.stderr" ||
	{ cat "$WORK/sim.stderr" >&2; die "the reference run on the virtual bus (rigd run --sim) failed"; }
echo "vcan e2e: reference run (rigd run --sim) took $((SECONDS - t1)) s"

# Every check runs even when rigd's run failed, so a failure shows all that went wrong (a bad checksum
# on the bus as well as the refused run it caused).
FAILED=()
((RC == 0)) || FAILED+=("rigd run in the guest failed (exit $RC; its stderr is above)")
python3 tests/vcan/e2e_check.py "$WORK/vm.out" "$DBC" || FAILED+=("host-side checks of the VM's bus log failed")
if python3 tests/vcan/two_process_check.py --vm-out "$WORK/vm.out" --sim-mcap "$WORK/sim.mcap" \
	--sim-summary "$WORK/sim.json" --config "$CONFIG" --suspension "$SUSPENSION" --dbc "$DBC" \
	--save-mcap "$WORK/vm-run.mcap"; then
	if python3 tests/python/check_mcap.py "$WORK/vm-run.mcap" --validate >/dev/null; then
		echo "vcan e2e: tests/python/check_mcap.py --validate: rigd's VM recording is valid"
	else
		FAILED+=("rigd's VM recording fails tests/python/check_mcap.py --validate")
	fi
else
	FAILED+=("host-side checks of rigd's VM run and its recording failed")
fi
((${#FAILED[@]} == 0)) || die "$(printf '%s; ' "${FAILED[@]}")"
echo "vcan e2e: PASS in $((SECONDS - t0)) s"
