#!/usr/bin/env bash
# ci.sh: the SocketCAN part of CI, for .ci/run to call: the VM selftest, then rig-core's SocketCAN
# integration tests (rig-core/tests/socketcan.rs) inside the VM through the cargo runner.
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

banner "VM selftest (can-utils on vcan0/vcan1, exit codes, VM-failure detection)"
tests/vcan/selftest.sh || die "the SocketCAN VM selftest failed: SocketCAN tests cannot be trusted on this machine"

if [[ -f rig-core/tests/socketcan.rs ]]; then
	banner "cargo test -p rig-core --test socketcan, inside the VM"
	CARGO_TARGET_X86_64_UNKNOWN_LINUX_GNU_RUNNER="$ROOT/tests/vcan/run-in-vm.sh" \
		cargo test -p rig-core --test socketcan "$@" ||
		die "rig-core SocketCAN tests failed in the VM (exit 125 from run-in-vm.sh means the VM failed, not a test)"
else
	banner "rig-core/tests/socketcan.rs does not exist yet: the SocketCAN backend tests were NOT run"
fi
