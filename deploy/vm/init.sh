#!/bin/busybox sh
# init.sh: /init of the initramfs deploy/vm/vm-check.sh boots; busybox sh, PID 1 until switch_root.
#
# Owns: turning the host's own filesystem into the guest's root and installing deploy/ into it, so that
# the guest boots the host's systemd (Debian 12) on Debian's kernel (which has SocketCAN). The root is an
# overlay: the host's / over 9p, read-only, under a tmpfs. The kernel modules come from the cache over the
# same share. deploy/ is installed exactly as deploy/README.md's vcan variant says. Then systemd becomes
# PID 1 and boots rigd-vm-check.target (kernel command line).
# Any failure here writes "125" to the status port (ttyS2) and powers off: a VM failure, not a result.
/bin/busybox mkdir -p /bin /sbin /usr/bin /usr/sbin
/bin/busybox --install -s

mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev

vm_failure() {
    echo "rigd-vm-init: VM FAILURE: $*" >/dev/console
    printf '125\n' >/dev/ttyS2
    sync
    poweroff -f
}

# Parameters from the host, on the kernel command line: rigd_cache=DIR rigd_kver=VERSION.
# shellcheck disable=SC2013 # the command line is words, not lines
for word in $(cat /proc/cmdline); do
    case $word in
    rigd_cache=*) CACHE=${word#rigd_cache=} ;;
    rigd_kver=*) KVER=${word#rigd_kver=} ;;
    esac
done
{ [ -n "$CACHE" ] && [ -n "$KVER" ]; } || vm_failure "rigd_cache= or rigd_kver= missing on the kernel command line"

# Load order matters (dependencies first): vm-check.sh wrote it to /modules/order.
while read -r mod; do
    insmod "/modules/$mod" || vm_failure "insmod $mod"
done </modules/order

mkdir -p /lower /stage /upper /newroot
mount -t 9p -o trans=virtio,version=9p2000.L,ro,cache=loose,msize=262144 hostroot /lower ||
    vm_failure "mount the host root (9p tag hostroot)"
mount -t 9p -o trans=virtio,version=9p2000.L,ro,msize=262144 stage /stage || vm_failure "mount 9p tag stage"
mount -t tmpfs -o mode=0755 tmpfs /upper
mkdir -p /upper/data /upper/work
mount -t overlay overlay -o lowerdir=/lower,upperdir=/upper/data,workdir=/upper/work /newroot ||
    vm_failure "overlay mount over the 9p root"

R=/newroot
# A fresh /run and /tmp: the host's must not show through. (/proc, /sys, /dev are moved in at the end.)
mount -t tmpfs -o mode=0755 tmpfs "$R/run"
mount -t tmpfs -o mode=1777 tmpfs "$R/tmp"
# The guest kernel's modules, where kmod and systemd-modules-load look for them.
mkdir -p "$R/lib/modules/$KVER"
mount --bind "$R$CACHE/modules/$KVER" "$R/lib/modules/$KVER" || vm_failure "bind the kernel modules"
# kmod (modprobe, for systemd-modules-load and the kernel's module autoloader), from the cache.
cp "$R$CACHE/kmod/bin/kmod" "$R/usr/bin/kmod"
for tool in modprobe insmod rmmod lsmod depmod modinfo; do
    ln -sf ../bin/kmod "$R/usr/sbin/$tool"
done
# This machine is a container: its /.dockerenv would make the guest's systemd believe it is one too (and then
# ignore the kernel command line, systemd.unit= included).
rm -f "$R/.dockerenv" "$R/run/.containerenv"
# udev (from the cache, see vm-check.sh): systemd-networkd waits for udev before it configures a link.
(cd "$R$CACHE/udev" && tar cf - .) | (cd "$R" && tar xf -) || vm_failure "install udev into the guest root"
# No state from the host's own boots.
rm -f "$R/etc/machine-id" && : >"$R/etc/machine-id"
rm -rf "$R/var/log/journal"
mkdir -p "$R/stage"
mount --bind /stage "$R/stage"

# --- install deploy/ as deploy/README.md's vcan variant does ---
D=/stage/deploy
install_file() { # mode src dst
    { mkdir -p "$(dirname "$3")" && cp "$2" "$3" && chmod "$1" "$3"; } || vm_failure "install $2 -> $3"
}
if [ -f /stage/rigd-bin ]; then
    install_file 0755 /stage/rigd-bin "$R/usr/bin/rigd"
else
    install_file 0755 /stage/deploy/vm/rigd-stub.py "$R/usr/bin/rigd"
fi
install_file 0644 $D/sysusers.d/rigd.conf "$R/etc/sysusers.d/rigd.conf"
install_file 0644 $D/tmpfiles.d/rigd.conf "$R/etc/tmpfiles.d/rigd.conf"
install_file 0644 $D/rigd.service "$R/etc/systemd/system/rigd.service"
install_file 0644 $D/rigd.service.d/bus-vcan0.conf "$R/etc/systemd/system/rigd.service.d/bus.conf"
install_file 0644 $D/network/80-vcan0.netdev "$R/etc/systemd/network/80-vcan0.netdev"
install_file 0644 $D/network/80-vcan0.network "$R/etc/systemd/network/80-vcan0.network"
install_file 0644 $D/modules-load.d/vcan.conf "$R/etc/modules-load.d/vcan.conf"
install_file 0644 $D/vm/rigd-vm-check.service "$R/etc/systemd/system/rigd-vm-check.service"
install_file 0644 $D/vm/rigd-vm-check.target "$R/etc/systemd/system/rigd-vm-check.target"
# The admin's part of the README: accounts, directories, the vcan rig config, two people.
mount -t proc proc "$R/proc"
chroot "$R" systemd-sysusers rigd.conf || vm_failure "systemd-sysusers rigd.conf"
chroot "$R" systemd-tmpfiles --create rigd.conf || vm_failure "systemd-tmpfiles --create rigd.conf"
printf '# vcan rig config for the VM check (the stub reads only this key)\ninterface = "vcan0"\n' \
    >"$R/etc/rigd/3wpg-3000-vcan.toml"
chroot "$R" chown root:rig /etc/rigd/3wpg-3000-vcan.toml
chmod 0640 "$R/etc/rigd/3wpg-3000-vcan.toml"
chroot "$R" useradd -m -G rig tech || vm_failure "useradd tech"
chroot "$R" useradd -m other || vm_failure "useradd other"
umount "$R/proc"
# Seen only from outside rigd's PrivateTmp=.
: >"$R/tmp/rigd-vm-check-host-marker"

for d in dev proc sys; do
    mount --move "/$d" "$R/$d" || vm_failure "move /$d into the new root"
done
exec switch_root "$R" /lib/systemd/systemd
