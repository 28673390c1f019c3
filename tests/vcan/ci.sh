#!/usr/bin/env bash
# ci.sh: the SocketCAN part of CI, for .ci/run to call: a quick VM selftest, then rig-core's SocketCAN
# integration tests (rig-core/tests/socketcan.rs) inside the VM through the cargo runner, then the
# end-to-end test (e2e.sh: release builds of `rigd run` and `sim-rig run` as two processes over vcan0,
# candump, cangen noise; every frame and sample checked on the host against the bus log and the model's
# offline replay of what sim-rig received).
#
# Fails (non-zero, with a banner) when this machine cannot run the VM: a SocketCAN test that cannot run
# is a failure here, never a silent skip. Extra arguments go to `cargo test` (e.g. --locked).
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$ROOT"
banner() { printf '\n==> vcan: %s\n' "$*"; }
die() {
	printf '\n!!! vcan: %s\n' "$*" >&2
	exit 1
}

# The full selftest (8 cases, 10 boots, 1.5-2 min) is for changes to the runner; CI runs the two quick cases
# that prove vcan0 carries frames and exit codes come back (RIGD_VM_FULL_SELFTEST=1 for all of them).
SELFTEST_CASES=(can_utils exit_status)
if [[ ${RIGD_VM_FULL_SELFTEST:-0} == 1 ]]; then SELFTEST_CASES=(); fi
banner "VM selftest ${SELFTEST_CASES[*]:-(all cases)}"
tests/vcan/selftest.sh "${SELFTEST_CASES[@]}" ||
	die "the SocketCAN VM selftest failed: SocketCAN tests cannot be trusted on this machine"

if [[ -f rig-core/tests/socketcan.rs ]]; then
	banner "cargo test --test socketcan (rig-core's), inside the VM"
	# The workspace's features, as the test stage built them: the binary is the one already built
	# (`-p rig-core` alone unifies features differently and rebuilt every dependency: 10 min loaded).
	CARGO_TARGET_X86_64_UNKNOWN_LINUX_GNU_RUNNER="$ROOT/tests/vcan/run-in-vm.sh" \
		cargo test --workspace --features rigd/test-hooks --test socketcan "$@" ||
		die "rig-core SocketCAN tests failed in the VM (exit 125 from run-in-vm.sh means the VM failed, not a test)"
else
	banner "rig-core/tests/socketcan.rs does not exist yet: the SocketCAN backend tests were NOT run"
fi

banner "end-to-end: rigd run and sim-rig over vcan0 with candump and cangen noise, checked on the host"
# Release builds, as on a bench PC: under TCG a debug rigd served 40-70 % of its 250 Hz control ticks on a
# quiet host (tests/vcan/README.md, "Figures"), a release one 98-99 %. The build costs about 5 min once.
cargo build --release -p rigd -p sim-rig "$@" || die "cannot build rigd and sim-rig for the end-to-end test"
E2E_PROFILE=release tests/vcan/e2e.sh || die "the SocketCAN end-to-end test failed (see above; it did not pass, it was not skipped)"
banner "SocketCAN tests done in $SECONDS s"
