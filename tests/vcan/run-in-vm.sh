#!/usr/bin/env bash
# run-in-vm.sh: run binaries inside a throw-away QEMU VM whose kernel has SocketCAN, with vcan0 up.
#
# The host kernel may have no CAN at all (CONFIG_CAN unset); this boots Debian's own kernel (which has
# can, can-raw, can-dev, vcan as modules) under QEMU, creates vcan0, runs one command there, streams its
# stdout and stderr back live, and exits with the command's exit status. See tests/vcan/README.md.
#
# Usage:
#   run-in-vm.sh [options] [--] <binary> [args...]
#   run-in-vm.sh --prepare [options]              prepare (download, extract, build) the cache only
# As a cargo runner (cargo runs `runner <test-binary> <args>`; options end at the first non-option word):
#   CARGO_TARGET_X86_64_UNKNOWN_LINUX_GNU_RUNNER="$PWD/tests/vcan/run-in-vm.sh" \
#       cargo test -p rig-core --test socketcan
#
# Options:
#   --also PATH        ship a file or directory (recursively) into the guest at the same absolute path;
#                      repeatable. ELF files get their `ldd` libraries shipped too. A relative PATH is taken
#                      from the current directory, or else from the workspace root (so a runner string works
#                      from whatever package directory cargo runs it in).
#   --env K=V          set K=V in the command's environment; repeatable. RIGD_VCAN_IFACE=vcan0 is always set
#                      (an --env can override it); RUST_*, RIGD_*, CARGO_MANIFEST_DIR, CARGO_PKG_NAME and
#                      CARGO_CRATE_NAME are passed through from the host (but not a host RIGD_VCAN_IFACE).
#   --workdir DIR      the command's working directory in the guest (default: the host's current directory,
#                      created in the guest; it holds whatever was shipped beneath it).
#   --vcan N           number of vcan interfaces to create and bring up: vcan0 .. vcan<N-1> (default 1).
#   --timeout S        guest-side limit on the command, in seconds (default 120, env RIGD_VM_TIMEOUT).
#   --host-timeout S   host-side limit on the whole VM, in seconds (default: --timeout + 60).
#   --mem MB           guest RAM (default: 256, more when the shipped files are large).
#   --cpus N           guest vCPUs (default 1).
#   --accel A          tcg, kvm or auto (default auto: kvm only when /dev/kvm is usable and the CPU shows
#                      vmx/svm; a nested software hypervisor without them crashes stock kernels).
#   --kernel PKG       Debian kernel package to use (default: what linux-image-amd64 depends on; env
#                      RIGD_VM_KERNEL).
#   --cache-dir DIR    cache for the kernel and base initramfs (env RIGD_VM_CACHE, default
#                      ${XDG_CACHE_HOME:-$HOME/.cache}/rigd-vcan-vm).
#   --kernel-args S    extra kernel command line words (e.g. "loglevel=7" to see the whole boot with -v).
#   --no-strip         ship ELF files as they are (default: debug info stripped, symbols kept, to keep the
#                      initramfs small).
#   --no-rig-configs   do not ship the workspace's rig-configs/ directory (shipped by default if present).
#   --stdin            pass this script's stdin to the command: QEMU reads it into ttyS1, which becomes the
#                      command's stdin (raw, no echo), so a host script can answer a guest that asks
#                      (e2e.sh's retry decisions). Default: the command's stdin is /dev/null.
#   --keep             keep the run's scratch directory (initrd, console log) and print its path.
#   -v, --verbose      print what is shipped, phase times and the kernel console log.
#   -h, --help         print this header.
#
# Exit status:
#   0-255 except 125   the command's own exit status, as the guest saw it (128+N when killed by signal N);
#                      124: the command ran over --timeout and was killed in the guest;
#                      126: the command could not be executed in the guest; 127: not found.
#   125                VM or runner failure, never a test result: bad usage, a missing package that could
#                      not be installed, kernel download or extraction failed, QEMU did not start, the guest
#                      panicked, hung past --host-timeout, or wrote no exit status. The tail of the guest's
#                      kernel console is printed to stderr. (Should the command itself exit 125, that is
#                      passed on with a warning.)
#
# Output: the command's stdout and stderr, merged, on this script's stdout, live. The script's own messages
# go to stderr, prefixed "run-in-vm:".
set -euo pipefail

readonly VM_FAILURE=125
# Bump when the base initramfs layout changes, so caches built by an older script are not reused.
readonly LAYOUT_VERSION=1
# Modules loaded in the guest (with their modules.dep dependencies), by module name.
readonly CAN_MODULES=(can can-raw can-dev vcan can-bcm can-gw)

SCRIPT_DIR=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
readonly SCRIPT_DIR

say() { printf 'run-in-vm: %s\n' "$*" >&2; }
verbose() { if ((VERBOSE)); then say "$@"; fi; }
vm_failure() {
	say "VM FAILURE: $*"
	exit "$VM_FAILURE"
}
usage() {
	sed -n '2,/^set -euo/{/^set -euo/d;s/^# \{0,1\}//;p}' "${BASH_SOURCE[0]}" >&2
}
usage_error() {
	say "usage error: $*  (see --help)"
	exit "$VM_FAILURE"
}
now_ms() { date +%s%3N; }
elapsed_s() { # elapsed_s START_MS -> "1.234"
	local d=$(($(now_ms) - $1))
	printf '%d.%03d' $((d / 1000)) $((d % 1000))
}
# Quote one word for a POSIX shell (the guest's busybox sh): 'it'\''s'.
sq() { printf "'%s'" "${1//\'/\'\\\'\'}"; }
is_uint() { [[ $1 =~ ^[0-9]+$ ]]; }

# ---------------------------------------------------------------------------------------------------------
# Options
# ---------------------------------------------------------------------------------------------------------
ALSO=()
ENV_SET=()
WORKDIR=""
VCAN_COUNT=1
TIMEOUT_S=${RIGD_VM_TIMEOUT:-120}
HOST_TIMEOUT_S=""
MEM_MB=""
CPUS=1
ACCEL=auto
KERNEL_PKG_GIVEN=${RIGD_VM_KERNEL:-}
CACHE_DIR=${RIGD_VM_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/rigd-vcan-vm}
KERNEL_ARGS=""
STRIP=1
SHIP_RIG_CONFIGS=1
KEEP=0
STDIN=0
VERBOSE=0
PREPARE_ONLY=0

need_arg() { if (($2 < 2)); then usage_error "$1 needs a value"; fi; }
while (($#)); do
	case $1 in
	--also) need_arg "$1" $# && ALSO+=("$2") && shift 2 ;;
	--env) need_arg "$1" $# && ENV_SET+=("$2") && shift 2 ;;
	--workdir) need_arg "$1" $# && WORKDIR=$2 && shift 2 ;;
	--vcan) need_arg "$1" $# && VCAN_COUNT=$2 && shift 2 ;;
	--timeout) need_arg "$1" $# && TIMEOUT_S=$2 && shift 2 ;;
	--host-timeout) need_arg "$1" $# && HOST_TIMEOUT_S=$2 && shift 2 ;;
	--mem) need_arg "$1" $# && MEM_MB=$2 && shift 2 ;;
	--cpus) need_arg "$1" $# && CPUS=$2 && shift 2 ;;
	--accel) need_arg "$1" $# && ACCEL=$2 && shift 2 ;;
	--kernel) need_arg "$1" $# && KERNEL_PKG_GIVEN=$2 && shift 2 ;;
	--cache-dir) need_arg "$1" $# && CACHE_DIR=$2 && shift 2 ;;
	--kernel-args) need_arg "$1" $# && KERNEL_ARGS=$2 && shift 2 ;;
	--no-strip) STRIP=0 && shift ;;
	--no-rig-configs) SHIP_RIG_CONFIGS=0 && shift ;;
	--keep) KEEP=1 && shift ;;
	--stdin) STDIN=1 && shift ;;
	--prepare) PREPARE_ONLY=1 && shift ;;
	-v | --verbose) VERBOSE=1 && shift ;;
	-h | --help) usage && exit 0 ;;
	--) shift && break ;;
	-*) usage_error "unknown option '$1'" ;;
	*) break ;; # the command: cargo's runner form, `runner <binary> <args>`
	esac
done

if ((!PREPARE_ONLY)) && (($# == 0)); then usage_error "no command given"; fi
# require_int OPTION VALUE MIN [MAX]
require_int() {
	if ! is_uint "$2" || (($2 < $3)) || { [[ -n ${4:-} ]] && (($2 > $4)); }; then
		usage_error "$1 must be a whole number${4:+ up to $4}, at least $3, got '$2'"
	fi
}
require_int --vcan "$VCAN_COUNT" 1 16
require_int --timeout "$TIMEOUT_S" 1
if [[ -z $HOST_TIMEOUT_S ]]; then HOST_TIMEOUT_S=$((TIMEOUT_S + 60)); fi
require_int --host-timeout "$HOST_TIMEOUT_S" 1
if [[ -n $MEM_MB ]]; then require_int "--mem (MB)" "$MEM_MB" 128; fi
require_int --cpus "$CPUS" 1 64
[[ $ACCEL == auto || $ACCEL == tcg || $ACCEL == kvm ]] || usage_error "--accel must be tcg, kvm or auto, got '$ACCEL'"
for kv in "${ENV_SET[@]}"; do
	[[ $kv =~ ^[A-Za-z_][A-Za-z0-9_]*= ]] || usage_error "--env wants NAME=VALUE with a valid NAME, got '$kv'"
done

# The workspace root: the nearest Cargo.toml with a [workspace] table above the current directory, or else
# the one this script belongs to (tests/vcan/ -> ../..).
find_workspace_root() {
	local d=$PWD
	while [[ $d != / ]]; do
		if [[ -f $d/Cargo.toml ]] && grep -q '^\[workspace\]' "$d/Cargo.toml"; then
			printf '%s\n' "$d"
			return
		fi
		d=$(dirname "$d")
	done
	(cd "$SCRIPT_DIR/../.." && pwd)
}
WORKSPACE_ROOT=$(find_workspace_root)
readonly WORKSPACE_ROOT

# ---------------------------------------------------------------------------------------------------------
# Host packages
# ---------------------------------------------------------------------------------------------------------
APT_UPDATED=0
as_root() {
	if ((EUID == 0)); then
		"$@"
	elif command -v sudo >/dev/null && sudo -n true 2>/dev/null; then
		sudo -n "$@"
	else
		return 1
	fi
}
apt_get() { as_root env DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=300 -q "$@"; }
apt_update_once() {
	if ((APT_UPDATED)); then return 1; fi
	APT_UPDATED=1
	say "apt-get update"
	apt_get update >&2 || vm_failure "apt-get update failed"
}
# True when apt knows no candidate for the package: the package lists are missing or too old.
apt_has_no_candidate() { ! apt-cache policy "$1" 2>/dev/null | grep -q 'Candidate: [^(]'; }
is_static_busybox() {
	local b
	b=$(command -v busybox) && ! ldd "$b" >/dev/null 2>&1
}

# Checks the tools, not the package database, so that a host with them from elsewhere needs no apt.
ensure_packages() {
	local missing=()
	command -v qemu-system-x86_64 >/dev/null || missing+=(qemu-system-x86)
	is_static_busybox || missing+=(busybox-static)
	command -v cpio >/dev/null || missing+=(cpio)
	command -v candump >/dev/null || missing+=(can-utils)
	command -v python3 >/dev/null || missing+=(python3-minimal)
	((${#missing[@]})) || return 0
	command -v apt-get >/dev/null || vm_failure "missing packages ${missing[*]}, and no apt-get to install them"
	if ((EUID != 0)) && ! { command -v sudo >/dev/null && sudo -n true 2>/dev/null; }; then
		vm_failure "missing packages ${missing[*]}; install them as root: apt-get install --no-install-recommends ${missing[*]}"
	fi
	say "installing ${missing[*]}"
	if apt_has_no_candidate "${missing[0]}"; then apt_update_once; fi
	if ! apt_get install -y --no-install-recommends "${missing[@]}" >&2; then
		# A stale package list names versions the mirror no longer has: refresh once and retry.
		apt_update_once || true
		apt_get install -y --no-install-recommends "${missing[@]}" >&2 ||
			vm_failure "apt-get install ${missing[*]} failed"
	fi
}

# ---------------------------------------------------------------------------------------------------------
# Kernel and base initramfs, cached per kernel package version
# ---------------------------------------------------------------------------------------------------------
# Sets KERNEL_PKG (linux-image-<release>-amd64) and KERNEL_VERSION (the Debian version of that package).
# The answer is cached against the apt lists' identity, since apt-cache takes about a second here.
resolve_kernel() {
	local lists_key memo=$CACHE_DIR/kernel-choice m_key m_pkg m_version
	lists_key=$(stat -c '%n %Y %s' /var/lib/apt/lists/*_Packages* 2>/dev/null | md5sum | cut -c1-16 || true)
	if [[ -f $memo ]] && read -r m_key m_pkg m_version <"$memo" && [[ $m_key == "$lists_key" && -n $m_version ]] &&
		[[ -z $KERNEL_PKG_GIVEN || $KERNEL_PKG_GIVEN == "$m_pkg" ]]; then
		KERNEL_PKG=$m_pkg KERNEL_VERSION=$m_version
		return
	fi
	local attempt
	for attempt in 1 2; do
		KERNEL_PKG=$KERNEL_PKG_GIVEN
		if [[ -z $KERNEL_PKG ]]; then
			KERNEL_PKG=$(apt-cache depends linux-image-amd64 2>/dev/null |
				awk '$1 == "Depends:" && $2 ~ /^linux-image-[0-9].*-amd64$/ { print $2; exit }')
		fi
		KERNEL_VERSION=""
		if [[ -n $KERNEL_PKG ]]; then
			KERNEL_VERSION=$(apt-cache policy "$KERNEL_PKG" 2>/dev/null |
				awk '$1 == "Candidate:" && $2 != "(none)" { print $2 }')
		fi
		if [[ -n $KERNEL_VERSION ]]; then break; fi
		if ((attempt == 1)) && command -v apt-get >/dev/null; then apt_update_once || true; fi
	done
	if [[ -z $KERNEL_VERSION ]]; then
		# No package lists (offline?): fall back to the newest kernel already in the cache.
		local newest
		newest=$(find "$CACHE_DIR" -mindepth 2 -maxdepth 2 -name ok -path "*/${KERNEL_PKG_GIVEN:-linux-image-}*" \
			-printf '%T@ %h\n' 2>/dev/null | sort -n | tail -n 1 | cut -d' ' -f2-)
		[[ -n $newest ]] ||
			vm_failure "cannot tell which kernel package to use: apt knows no candidate for '${KERNEL_PKG:-linux-image-amd64}'"
		say "apt knows no kernel candidate; using the cached $(basename "$newest")"
		KERNEL_PKG=$(basename "$newest" | cut -d_ -f1) KERNEL_VERSION=$(basename "$newest" | cut -d_ -f2)
		return
	fi
	mkdir -p "$CACHE_DIR"
	printf '%s %s %s\n' "$lists_key" "$KERNEL_PKG" "$KERNEL_VERSION" >"$memo.$$" && mv -f "$memo.$$" "$memo"
}

# Writes the uncompressed ELF vmlinux from a bzImage, if it has the PVH entry note QEMU needs to boot it
# directly (about twice as fast under emulation as letting the guest decompress itself); otherwise copies
# the bzImage. Prints "vmlinux" or "bzImage".
extract_kernel() { # extract_kernel VMLINUZ OUT
	python3 - "$1" "$2" <<'PY'
import lzma, shutil, struct, sys

src, out = sys.argv[1], sys.argv[2]
data = open(src, "rb").read()

def has_pvh_note(elf):
    # ELF64 little-endian: program headers, PT_NOTE segments, a "Xen" note of type 18 (PHYS32_ENTRY).
    if elf[:4] != b"\x7fELF" or elf[4] != 2:
        return False
    phoff, = struct.unpack_from("<Q", elf, 0x20)
    phentsize, phnum = struct.unpack_from("<HH", elf, 0x36)
    for i in range(phnum):
        p_type, _, p_offset, _, _, p_filesz = struct.unpack_from("<IIQQQQ", elf, phoff + i * phentsize)
        if p_type != 4:
            continue
        pos, end = p_offset, p_offset + p_filesz
        while pos + 12 <= end:
            namesz, descsz, ntype = struct.unpack_from("<III", elf, pos)
            name = elf[pos + 12:pos + 12 + namesz].rstrip(b"\0")
            if name == b"Xen" and ntype == 18:
                return True
            pos += 12 + (namesz + 3) // 4 * 4 + (descsz + 3) // 4 * 4
    return False

start = 0
while True:
    at = data.find(b"\xfd7zXZ\x00", start)
    if at < 0:
        break
    start = at + 1
    try:
        elf = lzma.LZMADecompressor(format=lzma.FORMAT_XZ).decompress(data[at:])
    except lzma.LZMAError:
        continue
    if has_pvh_note(elf):
        open(out, "wb").write(elf)
        print("vmlinux")
        sys.exit(0)
shutil.copyfile(src, out)
print("bzImage")
PY
}

# The CAN modules and everything they need, dependencies first, as paths relative to the modules dir.
# Uses modules.dep where the tree has one; Debian's linux-image packages leave it to depmod at install
# time, so otherwise the same graph is read from each module's .modinfo "depends=" (which modpost writes
# from the same symbol resolution that depmod does).
module_load_order() { # module_load_order MODULES_DIR NAME...
	python3 - "$@" <<'PY'
import lzma, os, struct, sys

moddir, wanted = sys.argv[1], sys.argv[2:]

def norm(name):
    return name.replace("-", "_")

def name_of(path):
    return norm(os.path.basename(path).split(".ko")[0])

def modinfo_depends(path):
    data = open(os.path.join(moddir, path), "rb").read()
    if path.endswith(".xz"):
        data = lzma.decompress(data)
    elif not path.endswith(".ko"):
        sys.exit(f"{path}: cannot read a module compressed this way")
    # ELF64: find the .modinfo section, a run of NUL-terminated "key=value" strings.
    shoff, = struct.unpack_from("<Q", data, 0x28)
    shentsize, shnum, shstrndx = struct.unpack_from("<HHH", data, 0x3A)
    def section(i):
        name, _, _, _, off, size = struct.unpack_from("<IIQQQQ", data, shoff + i * shentsize)
        return name, off, size
    _, stroff, _ = section(shstrndx)
    for i in range(shnum):
        name, off, size = section(i)
        if data[stroff + name:].split(b"\0", 1)[0] == b".modinfo":
            for entry in data[off:off + size].split(b"\0"):
                if entry.startswith(b"depends="):
                    return [d for d in entry[8:].decode().split(",") if d]
            return []
    sys.exit(f"{path}: no .modinfo section")

paths = {}
for top, _, files in os.walk(moddir):
    for f in files:
        if ".ko" in f:
            rel = os.path.relpath(os.path.join(top, f), moddir)
            paths[name_of(rel)] = rel

depfile = os.path.join(moddir, "modules.dep")
deps = None
if os.path.exists(depfile):
    deps = {}
    with open(depfile) as f:
        for line in f:
            target, _, rest = line.partition(":")
            deps[target.strip()] = rest.split()

order, seen = [], set()

def visit(name, wanted_by):
    path = paths.get(norm(name))
    if path is None:
        sys.exit(f"module {name} (needed by {wanted_by}) is not in {moddir}: this kernel has no CAN support")
    if path in seen:
        return
    seen.add(path)
    needs = deps.get(path, []) if deps is not None else modinfo_depends(path)
    for dep in needs:
        visit(name_of(dep), name)
    order.append(path)

for name in wanted:
    visit(name, "the rigd VM")
print("\n".join(order))
PY
}

# Prepares (once per kernel package version) $CACHE_DIR/<pkg>_<version>_L<layout>/ with:
#   vmlinux (or bzImage), base.cpio (static busybox, the CAN modules, /etc), ok (a stamp).
KERNEL_DIR=""
prepare_cache() {
	resolve_kernel
	KERNEL_DIR=$CACHE_DIR/${KERNEL_PKG}_${KERNEL_VERSION}_L${LAYOUT_VERSION}
	[[ -f $KERNEL_DIR/ok ]] && return
	mkdir -p "$CACHE_DIR"
	exec 9>"$CACHE_DIR/.lock"
	flock 9 # another run may be preparing the same kernel: wait for it
	if [[ -f $KERNEL_DIR/ok ]]; then
		exec 9>&-
		return
	fi
	local t0 build
	t0=$(now_ms)
	say "preparing $KERNEL_PKG $KERNEL_VERSION in $KERNEL_DIR (once per kernel version)"
	build=$(mktemp -d "$CACHE_DIR/.build.XXXXXX")
	# shellcheck disable=SC2064 # expand now: the path is fixed
	trap "rm -rf '$build'" EXIT

	# apt-get download needs no root; as root, tell it not to hand the download to the _apt user, who
	# cannot write here.
	local deb sandbox=()
	if ((EUID == 0)); then sandbox=(-o APT::Sandbox::User=root); fi
	if ! (cd "$build" && apt-get -q "${sandbox[@]}" download "$KERNEL_PKG=$KERNEL_VERSION" >&2); then
		apt_update_once || true
		resolve_kernel
		(cd "$build" && apt-get -q "${sandbox[@]}" download "$KERNEL_PKG=$KERNEL_VERSION" >&2) ||
			vm_failure "apt-get download $KERNEL_PKG=$KERNEL_VERSION failed"
		KERNEL_DIR=$CACHE_DIR/${KERNEL_PKG}_${KERNEL_VERSION}_L${LAYOUT_VERSION}
	fi
	deb=$(find "$build" -maxdepth 1 -name "${KERNEL_PKG}_*.deb" | head -n 1)
	[[ -n $deb ]] || vm_failure "apt-get download left no ${KERNEL_PKG}_*.deb"
	dpkg-deb -x "$deb" "$build/pkg" || vm_failure "dpkg-deb -x $deb failed"
	rm -f "$deb"

	local release=${KERNEL_PKG#linux-image-}
	local vmlinuz=$build/pkg/boot/vmlinuz-$release moddir=$build/pkg/lib/modules/$release
	[[ -f $vmlinuz ]] || vm_failure "$KERNEL_PKG has no boot/vmlinuz-$release"
	[[ -d $moddir/kernel ]] || vm_failure "$KERNEL_PKG has no lib/modules/$release/kernel/"

	mkdir -p "$build/out"
	local kind
	kind=$(extract_kernel "$vmlinuz" "$build/out/kernel") || vm_failure "cannot extract the kernel from $vmlinuz"
	verbose "kernel image: $kind"

	# The base root: static busybox with every applet linked in /bin, the modules, a minimal /etc.
	local root=$build/root busybox
	busybox=$(command -v busybox) || vm_failure "busybox not found after installing busybox-static"
	mkdir -p "$root"/{bin,sbin,usr/bin,usr/sbin,lib,lib64,dev,proc,sys,tmp,run,root,etc/rigd-vm,lib/modules/"$release"}
	cp "$busybox" "$root/bin/busybox"
	local applet
	for applet in $("$busybox" --list); do
		[[ -e $root/bin/$applet ]] || ln -s busybox "$root/bin/$applet"
	done
	local mods rel dst
	mods=$(module_load_order "$moddir" "${CAN_MODULES[@]}") || vm_failure "cannot resolve the CAN modules of $KERNEL_PKG"
	: >"$root/etc/rigd-vm/modules"
	while read -r rel; do
		dst=$root/lib/modules/$release/$rel
		mkdir -p "$(dirname "$dst")"
		# busybox insmod wants plain .ko files: decompress on the host.
		case $rel in
		*.ko.xz) xz -dc "$moddir/$rel" >"${dst%.xz}" && dst=${dst%.xz} ;;
		*.ko.zst) zstd -qdc "$moddir/$rel" >"${dst%.zst}" && dst=${dst%.zst} ;;
		*.ko.gz) gzip -dc "$moddir/$rel" >"${dst%.gz}" && dst=${dst%.gz} ;;
		*) cp "$moddir/$rel" "$dst" ;;
		esac
		printf '%s\n' "${dst#"$root"}" >>"$root/etc/rigd-vm/modules"
	done <<<"$mods"
	verbose "modules: $(tr '\n' ' ' <"$root/etc/rigd-vm/modules")"
	printf '127.0.0.1\tlocalhost\n::1\tlocalhost\n' >"$root/etc/hosts"
	printf 'root:x:0:0:root:/root:/bin/sh\n' >"$root/etc/passwd"
	printf 'root:x:0:\n' >"$root/etc/group"
	make_cpio "$root" "$build/out/base.cpio"
	printf '%s %s %s\n' "$KERNEL_PKG" "$KERNEL_VERSION" "$kind" >"$build/out/ok"

	rm -rf "$KERNEL_DIR"
	mv "$build/out" "$KERNEL_DIR"
	rm -rf "$build"
	trap - EXIT
	# Keep this kernel and the one before it (a run may still be using it); older ones go.
	local old
	find "$CACHE_DIR" -mindepth 1 -maxdepth 1 -type d -name 'linux-image-*_L*' -printf '%T@ %p\n' |
		sort -rn | tail -n +3 | cut -d' ' -f2- | while read -r old; do
		say "removing the old cached kernel $old"
		rm -rf "$old"
	done
	exec 9>&-
	say "prepared $KERNEL_DIR in $(elapsed_s "$t0") s ($(du -sh "$KERNEL_DIR" | cut -f1))"
}

# An uncompressed newc cpio of DIR, owned by root, its length padded to a multiple of 4 bytes: the kernel
# looks for a following archive only at a 4-byte-aligned offset and otherwise drops it without a word.
make_cpio() { # make_cpio DIR OUT
	(cd "$1" && find . -mindepth 1 -print0 | LC_ALL=C sort -z | cpio --null -o -H newc -R 0:0 --quiet) >"$2" ||
		vm_failure "cpio of $1 failed"
	local size
	size=$(stat -c %s "$2")
	truncate -s $(((size + 3) / 4 * 4)) "$2"
}

# ---------------------------------------------------------------------------------------------------------
# The per-run archive: the command, --also files, their libraries, /init, the command script
# ---------------------------------------------------------------------------------------------------------
is_elf() { [[ -f $1 && $(od -An -tx1 -N4 "$1" 2>/dev/null | tr -d ' \n') == 7f454c46 ]]; }

# An absolute, normalised (not symlink-resolved) path: relative ones from $PWD, else the workspace root.
absolute_path() { # absolute_path PATH -> prints it, fails if it does not exist
	local p=$1
	if [[ $p != /* ]]; then
		if [[ -e $PWD/$p ]]; then p=$PWD/$p; elif [[ -e $WORKSPACE_ROOT/$p ]]; then p=$WORKSPACE_ROOT/$p; else return 1; fi
	fi
	[[ -e $p ]] || return 1
	realpath -s "$p"
}

ELF_FILES=()
ship_file() { # ship_file HOST_PATH GUEST_PATH
	local dst=$STAGE$2
	mkdir -p "$(dirname "$dst")"
	if is_elf "$1"; then
		ELF_FILES+=("$1")
		if ((STRIP)) && objcopy --strip-debug "$1" "$dst" 2>/dev/null; then
			chmod --reference="$1" "$dst"
			return
		fi
	fi
	cp -L --preserve=mode,timestamps "$1" "$dst"
}
ship() { # ship HOST_PATH (absolute): a file, or a directory recursively, at the same path in the guest
	local f
	if [[ $1 == /bin/busybox || $1 == /init || $1 == /etc/rigd-vm* ]]; then
		usage_error "'$1' would replace part of the guest itself"
	fi
	if [[ -d $1 ]]; then
		verbose "ship dir  $1"
		while IFS= read -r -d '' f; do
			ship_file "$f" "$f"
		done < <(find -L "$1" -type f -print0)
		mkdir -p "$STAGE$1"
	else
		verbose "ship file $1"
		ship_file "$1" "$1"
	fi
}
# Ships the shared libraries (and the dynamic loader) that `ldd` lists for every shipped ELF file.
ship_libraries() {
	local elf line lib out
	declare -A seen=()
	for elf in "${ELF_FILES[@]}"; do
		out=$(ldd "$elf" 2>&1) || {
			# Static binaries and non-executables (e.g. object files) have nothing to ship.
			[[ $out == *"not a dynamic executable"* || $out == *"statically linked"* ]] && continue
			usage_error "ldd $elf failed: $out"
		}
		while IFS= read -r line; do
			if [[ $line == *"=> not found"* ]]; then
				usage_error "$elf needs a library the host does not have: ${line%% *}"
			elif [[ $line =~ =\>\ (/[^ ]+)\ \( ]]; then
				lib=${BASH_REMATCH[1]}
			elif [[ $line =~ ^[[:space:]]*(/[^ ]+)\ \( ]]; then
				lib=${BASH_REMATCH[1]} # the dynamic loader
			else
				continue
			fi
			if [[ -z ${seen[$lib]:-} ]]; then
				seen[$lib]=1
				mkdir -p "$(dirname "$STAGE$lib")"
				cp -L --preserve=mode "$lib" "$STAGE$lib"
			fi
		done <<<"$out"
	done
	verbose "libraries: ${!seen[*]}"
}

write_guest_files() { # write_guest_files COMMAND_PATH ARGS...
	mkdir -p "$STAGE/etc/rigd-vm" "$STAGE$WORKDIR"
	cp "$SCRIPT_DIR/guest-init.sh" "$STAGE/init"
	chmod 755 "$STAGE/init"
	{
		printf 'RIGD_VM_VCAN_COUNT=%d\n' "$VCAN_COUNT"
		printf 'RIGD_VM_TIMEOUT_S=%d\n' "$TIMEOUT_S"
		printf 'RIGD_VM_WORKDIR=%s\n' "$(sq "$WORKDIR")"
		printf 'RIGD_VM_STDIN=%s\n' "$STDIN"
	} >"$STAGE/etc/rigd-vm/run.conf"

	local name kv word
	{
		printf '# generated by run-in-vm.sh: the command and its environment (/init has cd to the workdir)\n'
		printf 'export PATH=/bin:/sbin:/usr/bin:/usr/sbin HOME=/root USER=root TMPDIR=/tmp\n'
		# Pass-through from the host, then the fixed interface, then --env (which wins).
		for name in $(compgen -e); do
			case $name in
			RIGD_VCAN_IFACE | RIGD_VM_*) ;;
			RUST_* | RIGD_* | CARGO_MANIFEST_DIR | CARGO_PKG_NAME | CARGO_CRATE_NAME)
				printf 'export %s\n' "$(sq "$name=${!name}")"
				;;
			esac
		done
		printf 'export RIGD_VCAN_IFACE=vcan0\n'
		for kv in "${ENV_SET[@]}"; do printf 'export %s\n' "$(sq "$kv")"; done
		printf 'exec'
		for word in "$@"; do printf ' %s' "$(sq "$word")"; done
		printf '\n'
	} >"$STAGE/etc/rigd-vm/cmd.sh"
}

# ---------------------------------------------------------------------------------------------------------
# Main
# ---------------------------------------------------------------------------------------------------------
T_START=$(now_ms)
ensure_packages
prepare_cache
if ((PREPARE_ONLY)); then
	say "cache ready: $KERNEL_DIR"
	exit 0
fi
T_PREPARED=$(now_ms)

RUN_DIR=$(mktemp -d "${TMPDIR:-/tmp}/rigd-vm.XXXXXX")
STAGE=$RUN_DIR/root
# shellcheck disable=SC2317 # called by the EXIT trap
cleanup() {
	if ((KEEP)); then say "kept $RUN_DIR"; else rm -rf "$RUN_DIR"; fi
}
trap cleanup EXIT

# The command: a path (shipped), a host command on PATH (shipped), or else a busybox applet of the guest.
CMD=$1
shift
if [[ $CMD == */* ]]; then
	CMD_PATH=$(absolute_path "$CMD") || { say "command not found: $CMD"; exit 127; }
	[[ -f $CMD_PATH ]] || { say "command is not a file: $CMD_PATH"; exit 126; }
	ship "$CMD_PATH"
elif CMD_PATH=$(type -P "$CMD"); then
	CMD_PATH=$(realpath -s "$CMD_PATH")
	ship "$CMD_PATH"
elif "$(command -v busybox)" --list | grep -qxF "$CMD"; then
	CMD_PATH=/bin/$CMD
else
	say "command not found on the host nor a busybox applet: $CMD"
	exit 127
fi

WORKDIR=${WORKDIR:-$PWD}
[[ $WORKDIR == /* ]] || WORKDIR=$PWD/$WORKDIR
WORKDIR=$(realpath -sm "$WORKDIR")
if ((SHIP_RIG_CONFIGS)) && [[ -d $WORKSPACE_ROOT/rig-configs ]]; then ship "$WORKSPACE_ROOT/rig-configs"; fi
for a in "${ALSO[@]}"; do
	p=$(absolute_path "$a") || usage_error "--also $a: no such file or directory (looked in $PWD and $WORKSPACE_ROOT)"
	ship "$p"
done
ship_libraries
write_guest_files "$CMD_PATH" "$@"
make_cpio "$STAGE" "$RUN_DIR/run.cpio"
cat "$KERNEL_DIR/base.cpio" "$RUN_DIR/run.cpio" >"$RUN_DIR/initrd.img"
rm -f "$RUN_DIR/run.cpio"
INITRD_MB=$(($(stat -c %s "$RUN_DIR/initrd.img") / 1048576))
if [[ -z $MEM_MB ]]; then
	# The initrd is in RAM twice while it unpacks, then once as files.
	MEM_MB=$((256 + 2 * INITRD_MB))
fi

if [[ $ACCEL == auto ]]; then
	ACCEL=tcg
	if [[ -w /dev/kvm ]] && grep -qwE 'vmx|svm' /proc/cpuinfo; then ACCEL=kvm; fi
fi
read -r _ _ KERNEL_KIND <"$KERNEL_DIR/ok"
verbose "accel $ACCEL, ${MEM_MB} MB, $CPUS vCPU, initrd ${INITRD_MB} MB, kernel $KERNEL_KIND," \
	"prepared in $(elapsed_s "$T_START") s"

CONSOLE=$RUN_DIR/console.log
STATUS=$RUN_DIR/status
: >"$STATUS"
# shellcheck disable=SC2054 # the commas are QEMU option syntax
QEMU=(
	qemu-system-x86_64 -accel "$ACCEL" -m "${MEM_MB}M" -smp "$CPUS"
	-nodefaults -no-user-config -display none -no-reboot -monitor none
	-kernel "$KERNEL_DIR/kernel" -initrd "$RUN_DIR/initrd.img"
	-append "console=ttyS0 quiet loglevel=3 panic=-1 mitigations=off nokaslr${KERNEL_ARGS:+ $KERNEL_ARGS}"
	-chardev "file,id=console,path=$CONSOLE" -serial chardev:console # ttyS0: kernel console, /init's log
	-chardev stdio,id=out,signal=off -serial chardev:out             # ttyS1: the command's stdout+stderr
	-chardev "file,id=status,path=$STATUS" -serial chardev:status    # ttyS2: the exit status
)
if [[ $ACCEL == kvm ]]; then QEMU+=(-cpu host); fi

T_BOOT=$(now_ms)
set +e
if ((STDIN)); then
	timeout --foreground --kill-after=10 "$HOST_TIMEOUT_S" "${QEMU[@]}"
else
	timeout --foreground --kill-after=10 "$HOST_TIMEOUT_S" "${QEMU[@]}" </dev/null
fi
QEMU_RC=$?
set -e
verbose "boot to exit: $(elapsed_s "$T_BOOT") s (whole run $(elapsed_s "$T_START") s, prepare $((T_PREPARED - T_START)) ms)"

console_tail() {
	say "last lines of the guest console ($CONSOLE):"
	tail -n 40 "$CONSOLE" 2>/dev/null | sed 's/^/  | /' >&2 || true
}
if ((VERBOSE)); then
	say "guest console:"
	sed 's/^/  | /' "$CONSOLE" >&2 || true
fi

# "RIGD_VM_STATUS <code> <exited|timeout>", written by the guest's /init as its last act.
read -r tag code how <"$STATUS" || true
if [[ ${tag:-} == RIGD_VM_STATUS ]] && is_uint "${code:-x}" && ((code <= 255)); then
	if ((QEMU_RC != 0)); then say "warning: QEMU exited $QEMU_RC after the guest reported the command's status"; fi
	case ${how:-} in
	timeout) say "the command ran over --timeout ${TIMEOUT_S} s in the guest and was killed (exit 124)" ;;
	*) if ((code == VM_FAILURE)); then say "warning: the command itself exited $VM_FAILURE (not a VM failure)"; fi ;;
	esac
	exit "$code"
fi
case $QEMU_RC in
124 | 137) why="the VM did not finish within --host-timeout ${HOST_TIMEOUT_S} s" ;;
0) why="the guest stopped without writing an exit status (kernel panic or /init failure?)" ;;
*) why="QEMU exited with status $QEMU_RC" ;;
esac
console_tail
vm_failure "$why"
