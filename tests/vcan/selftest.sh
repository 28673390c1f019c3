#!/usr/bin/env bash
# selftest.sh: proves that run-in-vm.sh gives a real SocketCAN vcan0 and reports results faithfully.
#
# Each case boots the VM (a few seconds each) and checks, on the host, what came back: can-utils frames
# on vcan0 and vcan1, arguments, environment and working directory, a large output intact, exit codes
# (the command's own, signals, the guest-side time-out) and the VM-failure code with the console tail
# (a hung guest, a kernel panic). Exits 0 only if every case passed; the last line is "N passed, N failed".
#
# Usage: tests/vcan/selftest.sh [case-name...]      (default: all cases; run-in-vm.sh options via
#                                                    RIGD_VM_SELFTEST_ARGS, e.g. "--cache-dir /tmp/c")
set -euo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
RUN=$HERE/run-in-vm.sh
read -r -a EXTRA <<<"${RIGD_VM_SELFTEST_ARGS:-}"

WORK=$(mktemp -d "${TMPDIR:-/tmp}/rigd-vm-selftest.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
cd "$WORK"

PASSED=0 FAILED=0 FAILED_NAMES=()
OUT=$WORK/stdout ERR=$WORK/stderr
# vm ARGS...: run run-in-vm.sh, stdout to $OUT, stderr to $ERR, exit status to $RC.
vm() {
	set +e
	"$RUN" "${EXTRA[@]}" "$@" >"$OUT" 2>"$ERR"
	RC=$?
	set -e
}
# expect_rc N: the last vm call exited N.
expect_rc() { [[ $RC == "$1" ]] || problem "exit status $RC, expected $1"; }
# expect_out REGEX / expect_err REGEX: a line of stdout / stderr matches (grep -E).
expect_out() { grep -qE -- "$1" "$OUT" || problem "stdout has no line matching /$1/"; }
expect_err() { grep -qE -- "$1" "$ERR" || problem "stderr has no line matching /$1/"; }
PROBLEMS=()
problem() { PROBLEMS+=("$*"); }
run_case() { # run_case NAME FUNCTION
	PROBLEMS=()
	local t0=$SECONDS
	"$2"
	if ((${#PROBLEMS[@]} == 0)); then
		PASSED=$((PASSED + 1))
		printf 'selftest: PASS %-22s (%d s)\n' "$1" $((SECONDS - t0))
	else
		FAILED=$((FAILED + 1))
		FAILED_NAMES+=("$1")
		printf 'selftest: FAIL %-22s (%d s)\n' "$1" $((SECONDS - t0))
		printf '    - %s\n' "${PROBLEMS[@]}"
		printf '    stdout (last 20 lines):\n'
		tail -n 20 "$OUT" | sed 's/^/      | /'
		printf '    stderr (last 30 lines):\n'
		tail -n 30 "$ERR" | sed 's/^/      | /'
	fi
}
script() { # script NAME <<BODY: an executable /bin/sh script in the work dir (busybox sh in the guest)
	{
		echo '#!/bin/sh'
		cat
	} >"$WORK/$1"
	chmod +x "$WORK/$1"
}

# ---------------------------------------------------------------------------------------------------------
case_can_utils() {
	# candump on vcan0 and vcan1 receives what cansend sends; the host checks the exact dump lines.
	script can.sh <<'EOF'
set -e
for i in vcan0 vcan1; do
	echo "$i type=$(cat /sys/class/net/$i/type) flags=$(cat /sys/class/net/$i/flags)"
done
candump -n 4 -T 10000 vcan0 vcan1 >/tmp/dump.txt &
# Wait until candump's raw sockets are bound (both interfaces listed in the receive list).
n=0
until [ "$(grep -cE '^ +vcan[01] ' /proc/net/can/rcvlist_all)" -ge 2 ]; do
	n=$((n + 1)); [ $n -lt 200 ] || { echo "candump never bound"; exit 9; }
	sleep 0.05
done
cansend vcan0 123#DEADBEEF
cansend vcan0 1F334455#1122334455667788
cansend vcan1 7FF#R
cansend vcan1 001#
wait
cat /tmp/dump.txt
EOF
	vm --vcan 2 --also /usr/bin/candump --also /usr/bin/cansend -- ./can.sh
	expect_rc 0
	# ARPHRD_CAN is 280; flags 0x..1 = IFF_UP.
	expect_out '^vcan0 type=280 flags=0x[0-9a-f]*[13579bdf]$'
	expect_out '^vcan1 type=280 flags=0x[0-9a-f]*[13579bdf]$'
	expect_out '^  vcan0 +123   \[4\]  DE AD BE EF$'
	expect_out '^  vcan0 +1F334455   \[8\]  11 22 33 44 55 66 77 88$'
	expect_out '^  vcan1 +7FF   \[0\]  remote request$'
	expect_out '^  vcan1 +001   \[0\] *$'
}

# shellcheck disable=SC2016 # the $ words are meant literally: they must arrive unexpanded
case_args_env_workdir() {
	# Words with spaces, quotes and $ arrive as they were; --env, the pass-through and the fixed
	# RIGD_VCAN_IFACE are set; the working directory is the host's, with --also files beneath it.
	mkdir -p "$WORK/data/sub"
	echo "payload" >"$WORK/data/sub/file.txt"
	script args.sh <<'EOF'
for a in "$@"; do printf 'arg=<%s>\n' "$a"; done
printf 'pwd=<%s>\n' "$(pwd)"
printf 'iface=<%s> foo=<%s> pass=<%s> gone=<%s>\n' "$RIGD_VCAN_IFACE" "$FOO" "$RIGD_SELFTEST_PASS" "${HOST_ONLY-unset}"
printf 'file=<%s>\n' "$(cat data/sub/file.txt)"
EOF
	RIGD_VCAN_IFACE=can0 RIGD_SELFTEST_PASS=through HOST_ONLY=x \
		vm --also data --env 'FOO=a b '\''c'\'' $HOME' -- ./args.sh 'two words' "it's" '$PATH' '' 'last'
	expect_rc 0
	expect_out '^arg=<two words>$'
	expect_out "^arg=<it's>\$"
	expect_out '^arg=<\$PATH>$'
	expect_out '^arg=<>$'
	expect_out '^arg=<last>$'
	[[ $(grep -c '^arg=' "$OUT") == 5 ]] || problem "expected 5 arguments, got $(grep -c '^arg=' "$OUT")"
	expect_out "^pwd=<$WORK>\$"
	expect_out "^iface=<vcan0> foo=<a b 'c' \\\$HOME> pass=<through> gone=<unset>\$"
	expect_out '^file=<payload>$'
}

case_large_output() {
	# 50 000 lines (289 KB) on stdout and a marker on stderr come back complete, LF only, in order.
	script big.sh <<'EOF'
seq 1 50000
echo "on stderr" >&2
EOF
	vm -- ./big.sh
	expect_rc 0
	local want got
	want=$({
		seq 1 50000
		echo "on stderr"
	} | md5sum)
	got=$(md5sum <"$OUT")
	[[ $want == "$got" ]] || problem "output differs from seq 1 50000 + marker ($(wc -lc <"$OUT") lines/bytes)"
}

case_exit_status() {
	script exit3.sh <<<'echo before; exit 3'
	vm -- ./exit3.sh
	expect_rc 3
	expect_out '^before$'
	script selfkill.sh <<<'kill -KILL $$'
	vm -- ./selfkill.sh
	expect_rc 137
}

case_guest_timeout() {
	# A command that runs too long is killed by the guest: 124, a test failure, not a VM failure.
	script slow.sh <<<'echo started; sleep 600'
	vm --timeout 3 -- ./slow.sh
	expect_rc 124
	expect_out '^started$'
	expect_err 'ran over --timeout 3 s'
	if grep -q 'VM FAILURE' "$ERR"; then problem "a guest-side time-out was reported as a VM failure"; fi
}

case_hung_guest() {
	# The guest's own limit is beyond the host's: the host gives up, 125 with the console tail.
	script hang.sh <<<'echo hanging; sleep 600'
	vm --timeout 300 --host-timeout 25 -- ./hang.sh
	expect_rc 125
	expect_out '^hanging$'
	expect_err 'VM FAILURE: the VM did not finish within --host-timeout 25 s'
	expect_err 'last lines of the guest console'
	expect_err 'rigd-vm-init: .* running the command'
}

case_kernel_panic() {
	script panic.sh <<'EOF'
echo 1 >/proc/sys/kernel/sysrq
echo c >/proc/sysrq-trigger
EOF
	vm -- ./panic.sh
	expect_rc 125
	expect_err 'VM FAILURE: the guest stopped without writing an exit status'
	expect_err 'Kernel panic|sysrq'
}

case_host_side_errors() {
	# Resolved on the host, without a boot.
	vm -- ./no-such-binary
	expect_rc 127
	vm --no-such-option true
	expect_rc 125
	expect_err 'usage error: unknown option'
	vm --also no-such-file true
	expect_rc 125
	expect_err '--also no-such-file: no such file'
}

# ---------------------------------------------------------------------------------------------------------
CASES=(can_utils args_env_workdir large_output exit_status guest_timeout hung_guest kernel_panic host_side_errors)
if (($#)); then CASES=("$@"); fi

# The cache first, alone: a machine that cannot prepare the VM fails here, loudly, before any case.
t0=$SECONDS
if ! "$RUN" "${EXTRA[@]}" --prepare; then
	echo "selftest: FAIL: run-in-vm.sh --prepare failed: this machine cannot run the SocketCAN VM" >&2
	echo "selftest: 0 passed, ${#CASES[@]} failed"
	exit 1
fi
echo "selftest: cache ready ($((SECONDS - t0)) s)"
for c in "${CASES[@]}"; do
	declare -F "case_$c" >/dev/null || {
		echo "selftest: no case '$c' (have: ${CASES[*]})" >&2
		exit 2
	}
	run_case "$c" "case_$c"
done
if ((FAILED)); then echo "selftest: failed: ${FAILED_NAMES[*]}"; fi
echo "selftest: $PASSED passed, $FAILED failed"
((FAILED == 0))
