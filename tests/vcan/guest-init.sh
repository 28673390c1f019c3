#!/bin/busybox sh
# shellcheck shell=dash
# guest-init.sh: the /init of the throw-away VM that run-in-vm.sh boots (busybox sh, PID 1).
#
# Mounts the kernel filesystems, loads the CAN modules, brings up vcan0 (..vcanN-1), runs the command that
# run-in-vm.sh wrote to /etc/rigd-vm/cmd.sh with a time limit, and powers off. The serial ports:
#   ttyS0  kernel console and this script's own log (a file on the host, printed on a VM failure)
#   ttyS1  the command's stdout and stderr (run-in-vm.sh's stdout, live), and with --stdin its stdin
#   ttyS2  one line "RIGD_VM_STATUS <code> <exited|timeout>" (a file on the host)
# Any failure before the command runs powers off without writing a status: the host reports a VM failure.
#
# Files from run-in-vm.sh: /etc/rigd-vm/run.conf (RIGD_VM_VCAN_COUNT, RIGD_VM_TIMEOUT_S, RIGD_VM_WORKDIR),
# /etc/rigd-vm/modules (the .ko files in load order), /etc/rigd-vm/cmd.sh (exports, exec).

/bin/busybox mount -t devtmpfs devtmpfs /dev
# PID 1 starts with no console when the initramfs has no /dev/console: use ttyS0 from here on.
exec </dev/null >/dev/ttyS0 2>&1
export PATH=/bin:/sbin:/usr/bin:/usr/sbin

log() { echo "rigd-vm-init: $*"; }
fail() {
	log "FAILED: $*"
	poweroff -f
}

mount -t proc proc /proc || fail "mount /proc"
mount -t sysfs sysfs /sys || fail "mount /sys"
# /tmp and /run stay on the initramfs root (itself in RAM), so that files shipped there stay visible.
chmod 1777 /tmp
mkdir -p /dev/pts /dev/shm
mount -t devpts devpts /dev/pts || fail "mount /dev/pts"
mount -t tmpfs -o mode=1777 tmpfs /dev/shm || fail "mount /dev/shm"
# Raw, or the tty turns LF into CRLF and may hold back the tail of the output.
stty -F /dev/ttyS1 raw -echo || fail "stty ttyS1"
stty -F /dev/ttyS2 raw -echo || fail "stty ttyS2"

# shellcheck source=/dev/null # written by run-in-vm.sh
. /etc/rigd-vm/run.conf || fail "no /etc/rigd-vm/run.conf"
while read -r ko; do
	insmod "$ko" || fail "insmod $ko"
done </etc/rigd-vm/modules
ip link set lo up || fail "ip link set lo up"
i=0
while [ "$i" -lt "$RIGD_VM_VCAN_COUNT" ]; do
	ip link add dev "vcan$i" type vcan || fail "ip link add dev vcan$i type vcan"
	ip link set up "vcan$i" || fail "ip link set up vcan$i"
	i=$((i + 1))
done
log "$RIGD_VM_VCAN_COUNT vcan interface(s) up; running the command (limit ${RIGD_VM_TIMEOUT_S} s)"

cd "$RIGD_VM_WORKDIR" || fail "cd $RIGD_VM_WORKDIR"
# The command in its own session, so that a time-out kills everything it started. Its stdin is ttyS1
# (what the host writes to run-in-vm.sh's stdin) with --stdin, else nothing.
stdin=/dev/null
if [ "${RIGD_VM_STDIN:-0}" = 1 ]; then stdin=/dev/ttyS1; fi
setsid sh /etc/rigd-vm/cmd.sh <"$stdin" >/dev/ttyS1 2>&1 &
pid=$!
(
	sleep "$RIGD_VM_TIMEOUT_S"
	: >/run/timed-out
	kill -TERM "-$pid" 2>/dev/null
	sleep 3
	kill -KILL "-$pid" 2>/dev/null
) &
watchdog=$!
wait "$pid"
code=$?
kill "$watchdog" 2>/dev/null
how=exited
if [ -e /run/timed-out ]; then
	how=timeout
	code=124
fi
log "command $how, status $code"
# Leftover background processes of the command would keep ttyS1 open.
kill -KILL "-$pid" 2>/dev/null
# stty sets the mode with TCSADRAIN: it returns once everything written has left the UART.
stty -F /dev/ttyS1 raw -echo
echo "RIGD_VM_STATUS $code $how" >/dev/ttyS2
stty -F /dev/ttyS2 raw -echo
poweroff -f
