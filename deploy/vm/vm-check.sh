#!/usr/bin/env bash
# deploy/vm/vm-check.sh: boots a throw-away QEMU VM with systemd as PID 1 and a kernel that has SocketCAN,
# installs deploy/ as deploy/README.md's vcan variant says, and checks that it really works.
#
# Owns: the end-to-end check of the deployment files that deploy/check.sh (static, offline) cannot do:
# systemd-networkd creating and raising vcan0 from 80-vcan0.netdev/.network, systemd-networkd-wait-online@vcan0
# gating rigd, sysusers/tmpfiles at install, the hardened rigd.service actually letting rigd use AF_CAN,
# netlink and its socket while refusing the rest, and a clean SIGTERM stop. The daemon is deploy/vm/
# rigd-stub.py unless RIGD_BIN names a real rigd binary (then the stub's sandbox probes are skipped).
# 80-can0.network cannot be exercised here (vcan has no bit timing): check.sh parses it.
#
# How: Debian's kernel package (the one linux-image-amd64 depends on) and kmod are fetched with apt-get
# download and cached; the guest's root is an overlay of this machine's own / (9p, read-only) under a tmpfs,
# so the guest runs this machine's systemd 252, python3 and curl. deploy/vm/init.sh prepares that root;
# the VM boots rigd-vm-check.target, deploy/vm/guest-check.sh prints its checks over a serial port.
#
# Usage: deploy/vm/vm-check.sh [--keep]     (as root; about a minute under TCG emulation)
#   --keep                keep the scratch directory (initramfs, guest console log) and print its path
#   RIGD_BIN=PATH         run this rigd instead of the stub
#   RIGD_DEPLOY_VM_CACHE  cache directory (default ${XDG_CACHE_HOME:-$HOME/.cache}/rigd-deploy-vm)
#   RIGD_VM_TIMEOUT       host-side limit on the VM, seconds (default 600)
# Exit status: 0 all guest checks passed; 1 a guest check failed; 125 the VM itself failed (no result).
set -euo pipefail
cd "$(dirname "$0")/../.."

readonly VM_FAILURE=125
KEEP=0
for arg in "$@"; do
    case $arg in
    --keep) KEEP=1 ;;
    -h | --help) sed -n '2,/^set -euo/{/^set -euo/d;s/^# \{0,1\}//;p}' "$0" && exit 0 ;;
    *) echo "vm-check: unknown argument '$arg' (see --help)" >&2 && exit $VM_FAILURE ;;
    esac
done
say() { printf 'vm-check: %s\n' "$*" >&2; }
vm_failure() {
    say "VM FAILURE: $*"
    exit $VM_FAILURE
}
CACHE_ROOT=${RIGD_DEPLOY_VM_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/rigd-deploy-vm}
HOST_TIMEOUT_S=${RIGD_VM_TIMEOUT:-600}
[[ $CACHE_ROOT != *[[:space:]]* ]] || vm_failure "the cache path must not contain spaces (it goes on the kernel command line)"
[[ $(id -u) -eq 0 ]] || vm_failure "run as root (QEMU exports / to the guest with the host's permissions)"

# --- host packages ---
missing=()
command -v qemu-system-x86_64 >/dev/null || missing+=(qemu-system-x86)
busybox_bin=$(command -v busybox || true)
if [[ -z $busybox_bin ]] || ! file -L "$busybox_bin" 2>/dev/null | grep -q 'statically linked'; then
    [[ -x /bin/busybox ]] && file -L /bin/busybox | grep -q 'statically linked' && busybox_bin=/bin/busybox ||
        missing+=(busybox-static)
fi
command -v cpio >/dev/null || missing+=(cpio)
if ((${#missing[@]})); then
    say "installing ${missing[*]}"
    DEBIAN_FRONTEND=noninteractive apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" file >/dev/null ||
        vm_failure "apt-get install ${missing[*]} failed"
    busybox_bin=$(command -v busybox)
fi
for tool in /usr/bin/python3 /usr/bin/curl /usr/bin/setpriv /usr/sbin/useradd /usr/bin/systemd-analyze; do
    [[ -x $tool ]] || vm_failure "the guest runs this machine's $tool, which is missing"
done

# --- kernel and modules (cached) ---
KPKG=$(apt-cache depends linux-image-amd64 2>/dev/null | sed -nE 's/^ *Depends: (linux-image-[0-9][^ ]*-amd64)$/\1/p' | head -n 1)
[[ -n $KPKG ]] || vm_failure "apt-cache does not know which kernel linux-image-amd64 depends on (apt-get update?)"
CACHE=$CACHE_ROOT/$KPKG
# The modules the initramfs loads to reach the root (9p, overlay), and those the guest may load later.
readonly KEEP_MODULE_DIRS=(kernel/drivers/virtio kernel/net/9p kernel/fs/9p kernel/fs/netfs kernel/fs/fscache
    kernel/fs/overlayfs kernel/net/can kernel/drivers/net/can)
if [[ ! -f $CACHE/ok ]]; then
    say "fetching $KPKG and kmod into $CACHE"
    rm -rf "$CACHE" && mkdir -p "$CACHE"
    dl=$(mktemp -d)
    # udev too: this machine (a container) has none, and networkd leaves a link "pending" until udev has
    # seen it. The udev package must match this machine's systemd (same source version), as on a real PC.
    udev_version=$(dpkg-query -W -f '${Version}' systemd)
    (cd "$dl" && apt-get download "$KPKG" kmod "udev=$udev_version" 2>&1 |
        grep -v '^W: Download is performed unsandboxed') || vm_failure "apt-get download $KPKG kmod udev=$udev_version"
    dpkg-deb -x "$dl"/linux-image-*.deb "$dl/k"
    dpkg-deb -x "$dl"/kmod_*.deb "$CACHE/kmod"
    # udev's files in the merged-/usr layout of the guest root (/lib, /bin, /sbin are symlinks into /usr there).
    dpkg-deb -x "$dl"/udev_*.deb "$dl/u"
    mkdir -p "$CACHE/udev/usr"
    for d in lib bin sbin; do
        if [[ -d $dl/u/$d ]]; then mkdir -p "$dl/u/usr/$d" && cp -a "$dl/u/$d/." "$dl/u/usr/$d/" && rm -rf "${dl:?}/u/$d"; fi
    done
    cp -a "$dl/u/." "$CACHE/udev/"
    kver=$(ls "$dl/k/lib/modules")
    cp "$dl/k/boot/vmlinuz-$kver" "$CACHE/vmlinuz"
    mkdir -p "$CACHE/modules/$kver"
    for d in "${KEEP_MODULE_DIRS[@]}"; do
        mkdir -p "$CACHE/modules/$kver/$(dirname "$d")"
        cp -a "$dl/k/lib/modules/$kver/$d" "$CACHE/modules/$kver/$d"
    done
    cp "$dl/k/lib/modules/$kver"/modules.{builtin,builtin.modinfo,order} "$CACHE/modules/$kver/"
    rm -rf "$dl"
    # depmod -b wants BASE/lib/modules/VERSION.
    depbase=$(mktemp -d) && mkdir -p "$depbase/lib/modules" && ln -s "$CACHE/modules/$kver" "$depbase/lib/modules/$kver"
    # kmod acts by the name it is called by.
    ln -s "$CACHE/kmod/bin/kmod" "$depbase/depmod"
    "$depbase/depmod" -b "$depbase" "$kver" || vm_failure "depmod"
    rm -rf "$depbase"
    echo "$kver" >"$CACHE/ok"
fi
KVER=$(cat "$CACHE/ok")
MODDIR=$CACHE/modules/$KVER

# --- initramfs: busybox, init.sh, the modules to reach the root, in dependency order ---
SCRATCH=$(mktemp -d /tmp/rigd-deploy-vm.XXXXXX)
cleanup() { if ((KEEP)); then say "kept $SCRATCH"; else rm -rf "$SCRATCH"; fi; }
trap cleanup EXIT
mkdir -p "$SCRATCH/initrd/bin" "$SCRATCH/initrd/modules" "$SCRATCH/initrd"/{proc,sys,dev}
cp "$busybox_bin" "$SCRATCH/initrd/bin/busybox"
install -m 0755 deploy/vm/init.sh "$SCRATCH/initrd/init"
declare -A loaded=()
order=()
load_module() { # name (as in modules.dep, without .ko): appends it after its dependencies
    local name=$1 line dep
    [[ -n ${loaded[$name]:-} ]] && return 0
    line=$(grep -E "(^|/)$name\.ko:" "$MODDIR/modules.dep") || vm_failure "module $name not in modules.dep"
    for dep in ${line#*:}; do
        load_module "$(basename "$dep" .ko)"
    done
    loaded[$name]=1
    cp "$MODDIR/${line%%:*}" "$SCRATCH/initrd/modules/"
    order+=("$name.ko")
}
for m in virtio_pci 9pnet_virtio 9p overlay; do load_module "$m"; done
printf '%s\n' "${order[@]}" >"$SCRATCH/initrd/modules/order"
(cd "$SCRATCH/initrd" && find . | cpio -o -H newc --quiet) >"$SCRATCH/initrd.cpio"

# --- what the guest installs: deploy/ (and a real rigd if given) ---
mkdir -p "$SCRATCH/stage"
cp -a deploy "$SCRATCH/stage/deploy"
if [[ -n ${RIGD_BIN:-} ]]; then
    [[ -x $RIGD_BIN ]] || vm_failure "RIGD_BIN=$RIGD_BIN is not executable"
    cp "$RIGD_BIN" "$SCRATCH/stage/rigd-bin"
fi

# --- boot ---
say "booting $KPKG with systemd ($(systemd-analyze --version | head -n 1)); guest output follows"
: >"$SCRATCH/status"
append="console=ttyS0 loglevel=4 panic=-1 mitigations=off nokaslr rigd_cache=$CACHE rigd_kver=$KVER"
append+=" systemd.unit=rigd-vm-check.target systemd.mask=timers.target systemd.show_status=1"
rc=0
timeout --kill-after=10 "$HOST_TIMEOUT_S" qemu-system-x86_64 \
    -accel tcg -m 768M -smp 1 -nodefaults -no-user-config -display none -no-reboot -monitor none \
    -kernel "$CACHE/vmlinuz" -initrd "$SCRATCH/initrd.cpio" -append "$append" \
    -serial "file:$SCRATCH/console.log" \
    -chardev stdio,id=out,signal=off -serial chardev:out \
    -serial "file:$SCRATCH/status" \
    -fsdev local,id=hostroot,path=/,security_model=none,readonly=on,multidevs=remap \
    -device virtio-9p-pci,fsdev=hostroot,mount_tag=hostroot \
    -fsdev local,id=stage,path="$SCRATCH/stage",security_model=none,readonly=on \
    -device virtio-9p-pci,fsdev=stage,mount_tag=stage </dev/null || rc=$?
status=$(tr -dc '0-9' <"$SCRATCH/status")
if [[ -z $status || $status == 125 ]]; then
    say "no result from the guest (qemu exit $rc); the end of its console:"
    tail -n 40 "$SCRATCH/console.log" >&2 || true
    exit $VM_FAILURE
fi
if [[ $status != 0 ]]; then
    say "guest checks FAILED; the end of its console:"
    tail -n 30 "$SCRATCH/console.log" >&2 || true
    exit 1
fi
say "all guest checks passed"
