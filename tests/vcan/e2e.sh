#!/usr/bin/env bash
# e2e.sh: the SocketCAN end-to-end test in ONE VM boot (issue 7, part 2), for ci.sh to call.
#
# Guest (tests/vcan/e2e-guest.sh): sim-rig runs the emulated bench on vcan0 in real time, candump -L
# records the bus, cangen puts frames with an id unknown to the DBC (0x5A5) on it. Host
# (tests/vcan/e2e_check.py): decodes the candump log with cantools against the DBC and checks checksums,
# alive and sample counters, the noise frames, and sim-rig's summary. Fails loudly (non-zero, banner)
# when the VM cannot run: exit 125 from run-in-vm.sh is a VM failure and fails this script too.
#
# Usage: tests/vcan/e2e.sh    (env: CARGO_TARGET_DIR, where debug/sim-rig is built; E2E_DURATION_S;
#                              RIGD_VM_E2E_ARGS, extra run-in-vm.sh options; E2E_KEEP_VM_OUT=FILE keeps
#                              the VM's raw output, e.g. to rerun e2e_check.py on it)
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$ROOT"
TARGET=${CARGO_TARGET_DIR:-$ROOT/target}
SIM_RIG=$TARGET/debug/sim-rig
read -r -a EXTRA <<<"${RIGD_VM_E2E_ARGS:-}"
die() {
	printf '\n!!! vcan e2e: %s\n' "$*" >&2
	exit 1
}
[[ -x $SIM_RIG ]] || die "$SIM_RIG is not built (cargo build -p sim-rig)"
"$SIM_RIG" run --help >/dev/null 2>&1 || die "$SIM_RIG has no 'run' subcommand: rebuild it (cargo build -p sim-rig)"
python3 -c 'import cantools' 2>/dev/null || die "python3 cantools is not installed on the host"

WORK=$(mktemp -d "${TMPDIR:-/tmp}/rigd-vm-e2e.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
t0=$SECONDS
set +e
tests/vcan/run-in-vm.sh "${EXTRA[@]}" --timeout 90 --workdir "$ROOT" \
	--also "$SIM_RIG" --also /usr/bin/candump --also /usr/bin/cangen --also tests/vcan/e2e-guest.sh \
	--env "SIM_RIG=$SIM_RIG" --env "E2E_DURATION_S=${E2E_DURATION_S:-3}" \
	-- "$ROOT/tests/vcan/e2e-guest.sh" >"$WORK/vm.out"
RC=$?
set -e
if [[ -n ${E2E_KEEP_VM_OUT:-} ]]; then cp "$WORK/vm.out" "$E2E_KEEP_VM_OUT"; fi
echo "vcan e2e: VM run took $((SECONDS - t0)) s (boot + ${E2E_DURATION_S:-3} s sim-rig run + output), exit $RC"
grep -v '^[A-Za-z0-9+/=]*$' "$WORK/vm.out" | grep -v '^==== ' | head -n 60 || true
((RC != 125)) || die "run-in-vm.sh exit 125: the VM could not run, the SocketCAN end-to-end test did NOT run"
((RC == 0)) || die "the guest half failed (exit $RC)"
python3 tests/vcan/e2e_check.py "$WORK/vm.out" rig-configs/3wpg-3000.dbc || die "host-side checks of the VM's bus log failed"
