#!/usr/bin/env bash
# deploy/check.sh: checks the deployment files in deploy/ with systemd's own tools, offline.
#
# Owns: the CI check of rigd.service (+ its bus drop-ins), sysusers.d, tmpfiles.d and the systemd-networkd
# files. Runs as root on a machine without systemd as PID 1 (a container, a CI runner); installs the systemd
# package if its tools are missing (Debian/Ubuntu). Fails on the first problem, and treats every warning the
# tools print as a problem: systemd-analyze verify exits 0 on unknown keys and unparsable values (it only
# logs "..., ignoring"), so its output is checked too.
#
# How each check works:
#   1. A throw-away root (mktemp) gets the files installed exactly as deploy/README.md says, plus a copy of
#      this machine's systemd units (for multi-user.target, systemd-networkd-wait-online@.service, ...).
#      /usr/bin/rigd there is $RIGD_BIN if set (e.g. target/debug/rigd), else a stub script: verify only
#      checks that ExecStart's binary exists and is executable, it never runs it.
#   2. systemd-analyze verify --root on rigd.service, once per bus drop-in (can0, vcan0); every unit the
#      files name in Wants=/After=/WantedBy= must exist in that root (verify itself ignores a missing one).
#   3. systemd-analyze security --offline=true on the installed unit and on deploy/rigd.service itself, with
#      --threshold (tenths: 15 = exposure 1.5; override with RIGD_SECURITY_THRESHOLD). Prints the score.
#   4. systemd-sysusers and systemd-tmpfiles --create in the root; the accounts and directories they make
#      must match what rigd.service assumes (User=, Group=, StateDirectoryMode=).
#   5. systemd-networkd itself parses deploy/network/* inside private mount and network namespaces (so it
#      touches no real interface and no real bus); any diagnostic naming one of the files fails. This kernel
#      may lack vcan: networkd then cannot *create* vcan0, which is expected and not checked here.
#      Needs unshare (CAP_SYS_ADMIN); RIGD_DEPLOY_SKIP_NETWORKD=1 skips it, saying so.
#   6. Only with RIGD_DEPLOY_VM=1: deploy/vm/vm-check.sh, the end-to-end check in a VM (about 2 minutes).
set -euo pipefail
cd "$(dirname "$0")/.."

THRESHOLD="${RIGD_SECURITY_THRESHOLD:-15}"
UNIT=deploy/rigd.service

step() { printf '\n==> %s\n' "$*"; }
fail() {
    printf 'deploy/check.sh: FAIL: %s\n' "$*" >&2
    exit 1
}

# Runs a command; fails if it exits non-zero or prints anything to stderr (systemd's tools log every
# problem they "ignore" there), except stderr lines matching the extended regex $ALLOW_STDERR (for tools
# that log progress there). Its stdout goes to stdout.
ALLOW_STDERR='^$'
run_clean() {
    local err rc=0
    err=$(mktemp)
    "$@" 2>"$err" || rc=$?
    if [[ $rc -ne 0 ]] || grep -qvE "$ALLOW_STDERR" "$err"; then
        cat "$err" >&2
        rm -f "$err"
        fail "'$*' exited $rc or printed the warnings above"
    fi
    rm -f "$err"
}

step "Tools"
need_install=0
for tool in systemd-analyze systemd-sysusers systemd-tmpfiles; do
    command -v "$tool" >/dev/null || need_install=1
done
NETWORKD=""
for candidate in /usr/lib/systemd/systemd-networkd /lib/systemd/systemd-networkd; do
    [[ -x $candidate ]] && NETWORKD=$candidate && break
done
[[ -n $NETWORKD ]] || need_install=1
if [[ $need_install -eq 1 ]]; then
    command -v apt-get >/dev/null || fail "systemd's tools are missing and there is no apt-get to install them"
    echo "installing the systemd package (systemd-analyze, systemd-sysusers, systemd-tmpfiles, systemd-networkd)"
    DEBIAN_FRONTEND=noninteractive apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends systemd >/dev/null
    for candidate in /usr/lib/systemd/systemd-networkd /lib/systemd/systemd-networkd; do
        [[ -x $candidate ]] && NETWORKD=$candidate && break
    done
fi
for tool in systemd-analyze systemd-sysusers systemd-tmpfiles; do
    command -v "$tool" >/dev/null || fail "$tool not found even after installing systemd"
done
systemd-analyze --version | head -n 1

HOST_UNITS=""
for candidate in /usr/lib/systemd/system /lib/systemd/system; do
    [[ -f $candidate/multi-user.target ]] && HOST_UNITS=$candidate && break
done
[[ -n $HOST_UNITS ]] || fail "no systemd unit directory with multi-user.target on this machine"

ROOT=$(mktemp -d /tmp/rigd-deploy-check.XXXXXX)
trap 'rm -rf "$ROOT"' EXIT

# Installs deploy/ into $ROOT the way deploy/README.md does, with bus drop-in $1 (can0 or vcan0).
install_into_root() {
    local bus=$1
    rm -rf "$ROOT"
    mkdir -p "$ROOT"/usr/bin "$ROOT"/usr/lib/systemd "$ROOT"/etc/systemd/system/rigd.service.d \
        "$ROOT"/etc/systemd/network "$ROOT"/etc/sysusers.d "$ROOT"/etc/tmpfiles.d
    ln -s usr/lib "$ROOT"/lib
    cp -a "$HOST_UNITS" "$ROOT"/usr/lib/systemd/system
    if [[ -n ${RIGD_BIN:-} ]]; then
        [[ -x $RIGD_BIN ]] || fail "RIGD_BIN=$RIGD_BIN is not an executable file"
        install -m 0755 "$RIGD_BIN" "$ROOT"/usr/bin/rigd
    else
        printf '#!/bin/sh\necho "stub installed by deploy/check.sh: never meant to run" >&2\nexit 1\n' \
            >"$ROOT"/usr/bin/rigd
        chmod 0755 "$ROOT"/usr/bin/rigd
    fi
    install -m 0644 "$UNIT" "$ROOT"/etc/systemd/system/rigd.service
    install -m 0644 "deploy/rigd.service.d/bus-$bus.conf" "$ROOT"/etc/systemd/system/rigd.service.d/bus.conf
    install -m 0644 deploy/sysusers.d/rigd.conf "$ROOT"/etc/sysusers.d/rigd.conf
    install -m 0644 deploy/tmpfiles.d/rigd.conf "$ROOT"/etc/tmpfiles.d/rigd.conf
}

# Fails unless every unit named in Wants=/Requires=/After=/Before=/WantedBy= of the given files exists in
# $ROOT, as a file or as the template of an instance (foo@bar.service -> foo@.service).
check_referenced_units() {
    local file name template found dir
    for file in "$@"; do
        while read -r name; do
            template=$(sed -E 's/@[^.]+\./@./' <<<"$name")
            found=0
            for dir in "$ROOT"/etc/systemd/system "$ROOT"/usr/lib/systemd/system; do
                [[ -e $dir/$name || -e $dir/$template ]] && found=1
            done
            [[ $found -eq 1 ]] || fail "${file#"$ROOT"/}: names unit '$name', which does not exist"
            echo "  ${file##*/}: $name exists"
        done < <(sed -nE 's/^(Wants|Requires|After|Before|WantedBy)=//p' "$file" | tr ' ' '\n' | sed '/^$/d' | sort -u)
    done
}

for bus in can0 vcan0; do
    step "systemd-analyze verify: rigd.service with rigd.service.d/bus.conf = bus-$bus.conf"
    install_into_root "$bus"
    run_clean systemd-analyze verify --root="$ROOT" --man=no rigd.service
    check_referenced_units "$ROOT"/etc/systemd/system/rigd.service "$ROOT"/etc/systemd/system/rigd.service.d/bus.conf
    echo "  verify: clean"
done

step "systemd-analyze security --offline=true (fails above exposure $THRESHOLD/10)"
install_into_root can0
security_out=$(mktemp)
run_clean systemd-analyze security --offline=true --root="$ROOT" --threshold="$THRESHOLD" --no-pager \
    rigd.service >"$security_out"
grep -E '^✗' "$security_out" || true
installed_score=$(sed -nE 's/.*Overall exposure level for rigd\.service: ([0-9.]+ [A-Z]+).*/\1/p' "$security_out")
run_clean systemd-analyze security --offline=true --threshold="$THRESHOLD" --no-pager "$UNIT" >"$security_out"
file_score=$(sed -nE 's/.*Overall exposure level for rigd\.service: ([0-9.]+ [A-Z]+).*/\1/p' "$security_out")
rm -f "$security_out"
[[ -n $installed_score && -n $file_score ]] || fail "could not read the exposure score from systemd-analyze security"
echo "  exposure, installed with its drop-in: $installed_score"
echo "  exposure, $UNIT as a file:       $file_score"

step "systemd-sysusers and systemd-tmpfiles --create in the test root"
# systemd-sysusers reports each account it creates on stderr: that much is expected.
ALLOW_STDERR="^Creating (group|user) '(rig|rigd)'"
run_clean systemd-sysusers --root="$ROOT" rigd.conf
ALLOW_STDERR='^$'
run_clean systemd-tmpfiles --root="$ROOT" --create rigd.conf
unit_user=$(sed -nE 's/^User=(.*)/\1/p' "$UNIT")
unit_group=$(sed -nE 's/^Group=(.*)/\1/p' "$UNIT")
state_mode=$(sed -nE 's/^StateDirectoryMode=0?(.*)/\1/p' "$UNIT")
passwd_line=$(grep -E "^$unit_user:" "$ROOT"/etc/passwd) || fail "sysusers did not create User=$unit_user"
group_line=$(grep -E "^$unit_group:" "$ROOT"/etc/group) || fail "sysusers did not create Group=$unit_group"
uid=$(cut -d: -f3 <<<"$passwd_line")
gid=$(cut -d: -f3 <<<"$group_line")
[[ $(cut -d: -f4 <<<"$passwd_line") == "$gid" ]] || fail "$unit_user's primary group is not $unit_group"
[[ $(cut -d: -f7 <<<"$passwd_line") == */nologin ]] || fail "$unit_user has a login shell"
echo "  $passwd_line"
echo "  $group_line"
expect_dir() { # path owner_uid owner_gid mode
    local got
    got=$(stat -c '%u %g %a' "$ROOT$1" 2>/dev/null) || fail "tmpfiles did not create $1"
    [[ $got == "$2 $3 $4" ]] || fail "$1 is 'uid gid mode' = '$got', expected '$2 $3 $4'"
    echo "  $1: uid $2 gid $3 mode $4"
}
expect_dir /etc/rigd 0 "$gid" 750
expect_dir /var/lib/rigd "$uid" "$gid" "$state_mode"
expect_dir /var/lib/rigd/campaigns "$uid" "$gid" "$state_mode"

step "systemd-networkd parses deploy/network/* (private mount + network namespaces)"
if [[ ${RIGD_DEPLOY_SKIP_NETWORKD:-} == 1 ]]; then
    echo "  SKIPPED (RIGD_DEPLOY_SKIP_NETWORKD=1): the networkd files were not checked"
else
    [[ -n $NETWORKD ]] || fail "systemd-networkd not found"
    command -v unshare >/dev/null || fail "unshare (util-linux) not found; RIGD_DEPLOY_SKIP_NETWORKD=1 skips this check"
    id systemd-network >/dev/null 2>&1 || fail "user systemd-network (from the systemd package) is missing"
    networkd_log=$(mktemp)
    # A tmpfs over /run hides the host's D-Bus and networkd state, so this networkd cannot talk to or replace
    # a running one; a tmpfs over /etc/systemd/network hides the admin's own files.
    # shellcheck disable=SC2016 # the inner script expands its own variables
    unshare --mount --net --propagation private env NETWORKD="$NETWORKD" bash -c '
        set -e
        mount -t tmpfs tmpfs /run
        mkdir -p /run/systemd/network /run/systemd/netif
        chown systemd-network:systemd-network /run/systemd/netif
        if [ -d /etc/systemd/network ]; then mount -t tmpfs tmpfs /etc/systemd/network; fi
        cp "$@" /run/systemd/network/
        SYSTEMD_LOG_LEVEL=debug SYSTEMD_LOG_TARGET=console timeout 5 "$NETWORKD" || true
    ' _ deploy/network/* >"$networkd_log" 2>&1 || {
        cat "$networkd_log" >&2
        fail "could not run systemd-networkd in private namespaces (needs root/CAP_SYS_ADMIN; RIGD_DEPLOY_SKIP_NETWORKD=1 skips)"
    }
    if grep -E '/run/systemd/network/' "$networkd_log" >&2; then
        fail "systemd-networkd reported the problems above in deploy/network/"
    fi
    grep -q 'Enumeration completed' "$networkd_log" || {
        cat "$networkd_log" >&2
        fail "systemd-networkd did not start up (log above)"
    }
    grep -q 'vcan0: loaded "vcan"' "$networkd_log" || {
        cat "$networkd_log" >&2
        fail "systemd-networkd did not load 80-vcan0.netdev as a vcan netdev"
    }
    rm -f "$networkd_log"
    echo "  80-can0.network, 80-vcan0.netdev, 80-vcan0.network: parsed without a diagnostic"
fi

if [[ ${RIGD_DEPLOY_VM:-} == 1 ]]; then
    step "End to end in a VM (deploy/vm/vm-check.sh)"
    deploy/vm/vm-check.sh || fail "deploy/vm/vm-check.sh failed (exit $?)"
fi

step "deploy/check.sh: all checks passed; rigd.service exposure $file_score (threshold $THRESHOLD/10)"
