#!/usr/bin/env bash
# Runs every libFuzzer target of fuzz/ for a bounded time, seeded from the project's own files,
# and prints one line per target: executions, executions per second, corpus size, and whether it
# found a crash, a hang or a leak (then the input is in fuzz/artifacts/<target>/ and this exits 1).
#
#   bash fuzz/run.sh [seconds per target, default 60]
#
# Built optimized with debug assertions and overflow checks on (`-O -a`): an overflow is a find.
# Needs cargo-fuzz (`cargo install cargo-fuzz --locked`). `-s none`: no sanitizer, so the stable
# toolchain builds it (the code under test has no `unsafe` of its own to check with ASan).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
if ! [[ "$seconds" =~ ^[0-9]+$ ]] || ((seconds < 1 || seconds > 3600)); then
	echo "fuzz/run.sh: seconds per target must be 1 to 3600, not '$seconds'" >&2
	exit 2
fi
targets=(rig_config plan dbc frame_decode recording journal drive_file can_log)

corpus=fuzz/corpus
mkdir -p "$corpus"
for t in "${targets[@]}"; do mkdir -p "$corpus/$t"; done
cp rig-configs/*.toml "$corpus/rig_config/"
cp rig-configs/campaigns/*.toml "$corpus/plan/"
cp rig-configs/*.dbc "$corpus/dbc/"
# One frame of each message the DBC defines, as a `struct can_frame` with zeroed data.
python3 - "$corpus/frame_decode" rig-configs/3wpg-3000.dbc <<'PY'
import re, struct, sys, pathlib
out, dbc = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2]).read_text()
for m in re.finditer(r"^BO_ (\d+) (\w+): (\d+)", dbc, re.M):
    can_id, name, dlc = int(m[1]), m[2], int(m[3])
    (out / name).write_bytes(struct.pack("<IB3x8s", can_id, dlc, bytes(8)))
PY
# A short recording made by rigd itself on the simulated bench; journal lines of a real campaign.
if [[ ! -s "$corpus/recording/short-step.mcap" ]]; then
	cargo run --quiet --locked -- run --sim --config rig-configs/3wpg-3000.toml \
		--excitation fuzz/seeds/short-step.toml --suspension rig-configs/suspensions/original.toml \
		--out "$corpus/recording/short-step.mcap" >/dev/null
fi
printf '%s\n' 't_s,displacement_m' '0,0' '0.5,0.01' '1.0,0.0' >"$corpus/drive_file/three-points.csv"
cp fuzz/seeds/journal.jsonl "$corpus/journal/"
printf '%s\n' '(1700000000.000001) can0 123#DEADBEEF' '(1700000000.000002) can0 12345678#01 T' \
	'(1700000000.000003) can0 20000044#0000000000000000 R' '(1700000000.000004) can0 123#R' >"$corpus/can_log/candump.log"
printf '%s\n' 'date Fri Dec 18 04:55:23.123 pm 2026' 'base hex  timestamps absolute' 'Begin Triggerblock' \
	'   0.000000 Start of measurement' '   0.001234 1  123             Rx   d 4 DE AD BE EF' \
	'   0.002000 1  12345678x       Tx   d 2 01 02' '   0.003000 1  ErrorFrame' 'End TriggerBlock' >"$corpus/can_log/python-can.asc"

cargo fuzz build -s none -O -a
status=0
printf '%-13s %10s %9s %8s  %s\n' target executions exec/s corpus result
for t in "${targets[@]}"; do
	log="fuzz/artifacts/$t.log"
	mkdir -p "fuzz/artifacts/$t"
	max_len=4096
	[[ "$t" == recording ]] && max_len=2000000
	if cargo fuzz run -s none -O -a "$t" "$corpus/$t" -- -max_total_time="$seconds" -timeout=10 \
		-rss_limit_mb=2048 -max_len="$max_len" -print_final_stats=1 >"$log" 2>&1; then
		result=ok
	else
		result="FOUND (see $log and fuzz/artifacts/$t/)"
		status=1
	fi
	execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
	rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
	size=$(find "$corpus/$t" -type f | wc -l)
	printf '%-13s %10s %9s %8s  %s\n' "$t" "${execs:-?}" "${rate:-?}" "$size" "$result"
done
exit "$status"
