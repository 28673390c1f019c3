//! Who is at the other end of a control connection, as far as the daemon can tell, and whether
//! that client could read a given file itself: the daemon reads files a posted plan names with its
//! own rights, and must not tell a client what is in a file the client may not read (its keys, its
//! structure, a line of it in a parse error).
//!
//! What the daemon knows:
//! - Over the Unix socket, the kernel gives the client's uid and gid (`SO_PEERCRED`) and its
//!   supplementary groups (`SO_PEERGROUPS`), as seen in the daemon's user namespace (under the
//!   unit's `PrivateUsers=yes` an unmapped uid or gid is the overflow id 65534, which is taken to
//!   match no file).
//! - Over TCP, nothing: the bearer token says a client may steer the bench, not which files it
//!   may read.
//!
//! The rule ([`Peer::may_read`]): the client could read a file if root or the daemon's own uid is
//! asking (either can read whatever the daemon read), or if by the mode bits of the file (read) and
//! of every directory on its path (search), owner, group or other as they apply to the client's
//! uid and groups, it may. Over TCP only the "other" bits count. A file with an access control list
//! counts as unreadable to anyone but its owner (its mode bits do not tell who may read it). This
//! errs on the side of saying less: a client who could read a file by a route the bits do not show
//! gets the shorter message.

use std::ffi::CString;
use std::io;
use std::os::fd::{AsFd, AsRawFd};
use std::os::unix::ffi::OsStrExt;
use std::os::unix::fs::MetadataExt;
use std::path::Path;

use nix::libc;

/// The uid and gid the kernel shows for an id not mapped into the daemon's user namespace.
const OVERFLOW_ID: u32 = 65534;

/// The client of one control connection.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Peer {
    /// A process on this machine, over the Unix socket.
    Local {
        /// Its effective uid.
        uid: u32,
        /// Its effective gid and supplementary groups.
        gids: Vec<u32>,
    },
    /// A client over TCP (or one whose credentials could not be read): nothing is known of it.
    Unknown,
}

/// What a permission check asks for.
#[derive(Debug, Clone, Copy)]
enum Want {
    Read = 4,
    Search = 1,
}

impl Peer {
    /// The client at the other end of a Unix stream socket; [`Peer::Unknown`] if the kernel does
    /// not say (it always does on Linux).
    pub fn of_unix(stream: &impl AsFd) -> Self {
        use nix::sys::socket::{getsockopt, sockopt::PeerCredentials};
        let Ok(cred) = getsockopt(stream, PeerCredentials) else {
            return Peer::Unknown;
        };
        let mut gids = vec![cred.gid()];
        match peer_groups(stream) {
            Ok(more) => gids.extend(more),
            Err(e) => tracing::debug!("SO_PEERGROUPS: {e}; only the client's gid is known"),
        }
        gids.sort_unstable();
        gids.dedup();
        Peer::Local {
            uid: cred.uid(),
            gids,
        }
    }

    /// Whether the client could read the file at `path` itself (see the module docs for the
    /// rule). Always for root and the daemon's own uid; else `false` for a file that does not
    /// exist.
    pub fn may_read(&self, path: &Path) -> bool {
        if let Peer::Local { uid, .. } = self
            && (*uid == 0 || *uid == nix::unistd::geteuid().as_raw())
        {
            return true;
        }
        let Ok(real) = std::fs::canonicalize(path) else {
            return false;
        };
        // The directories as written (a symlink's own folder) and as resolved must both be
        // searchable; the file itself readable.
        let written = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
        let folders = written.ancestors().skip(1).chain(real.ancestors().skip(1));
        for dir in folders {
            match std::fs::metadata(dir) {
                Ok(meta) if self.allows(dir, &meta, Want::Search) => {}
                _ => return false,
            }
        }
        std::fs::metadata(&real).is_ok_and(|meta| self.allows(&real, &meta, Want::Read))
    }

    /// Whether the client could find out itself that nothing is at `path`: nothing is there and
    /// every folder above it that exists is searchable by it.
    pub fn may_see_missing(&self, path: &Path) -> bool {
        if std::fs::symlink_metadata(path).is_ok() {
            return false;
        }
        let written = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
        written
            .ancestors()
            .skip(1)
            .all(|dir| match std::fs::metadata(dir) {
                Ok(meta) => self.allows(dir, &meta, Want::Search),
                Err(_) => true,
            })
    }

    /// Whether the mode bits of `meta` (the file at `path`) give the client `want`.
    fn allows(&self, path: &Path, meta: &std::fs::Metadata, want: Want) -> bool {
        let mode = meta.mode();
        let (owner, in_group) = match self {
            Peer::Local { uid, gids } => (
                *uid == meta.uid() && *uid != OVERFLOW_ID,
                meta.gid() != OVERFLOW_ID && gids.contains(&meta.gid()),
            ),
            Peer::Unknown => (false, false),
        };
        let shift = if owner {
            6
        } else if has_acl(path) {
            return false;
        } else if in_group {
            3
        } else {
            0
        };
        (mode >> shift) & want as u32 != 0
    }
}

/// The supplementary groups of the peer of a Unix socket (`SO_PEERGROUPS`, Linux 4.13).
fn peer_groups(stream: &impl AsFd) -> io::Result<Vec<u32>> {
    let size = std::mem::size_of::<libc::gid_t>();
    let mut groups: Vec<libc::gid_t> = vec![0; 64];
    loop {
        let mut len = (groups.len() * size) as libc::socklen_t;
        // SAFETY: `groups` holds `len` bytes of gid_t; the kernel writes at most `len` bytes and
        // sets `len` to what it wrote (or, with ERANGE, to what it needs).
        let rc = unsafe {
            libc::getsockopt(
                stream.as_fd().as_raw_fd(),
                libc::SOL_SOCKET,
                libc::SO_PEERGROUPS,
                groups.as_mut_ptr().cast(),
                &mut len,
            )
        };
        let needed = len as usize / size;
        if rc == 0 {
            groups.truncate(needed);
            return Ok(groups);
        }
        let err = io::Error::last_os_error();
        if err.raw_os_error() == Some(libc::ERANGE) && needed > groups.len() {
            groups.resize(needed, 0);
            continue;
        }
        return Err(err);
    }
}

/// Whether the file at `path` has a POSIX access control list (beyond its mode bits).
fn has_acl(path: &Path) -> bool {
    let Ok(c_path) = CString::new(path.as_os_str().as_bytes()) else {
        return true;
    };
    // SAFETY: both strings are NUL-terminated; a null buffer of size 0 asks only for the
    // attribute's size.
    let size = unsafe {
        libc::getxattr(
            c_path.as_ptr(),
            c"system.posix_acl_access".as_ptr(),
            std::ptr::null_mut(),
            0,
        )
    };
    // ENODATA: none; ENOTSUP: the file system has none. Anything else (it has one, or it cannot
    // be told) counts as one.
    size >= 0
        || !matches!(
            io::Error::last_os_error().raw_os_error(),
            Some(libc::ENODATA) | Some(libc::ENOTSUP)
        )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::fs::PermissionsExt;

    fn scratch(name: &str) -> std::path::PathBuf {
        crate::service::test_dirs::scratch("peer", name)
    }

    fn chmod(path: &Path, mode: u32) {
        std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode)).unwrap();
    }

    #[test]
    fn mode_bits_decide_for_another_uid_and_the_daemons_own_uid_reads_all() {
        let dir = scratch("bits");
        chmod(&dir, 0o755);
        let file = dir.join("secret.toml");
        std::fs::write(&file, "key = 1\n").unwrap();
        let meta = std::fs::metadata(&file).unwrap();
        let (uid, gid) = (meta.uid(), meta.gid());
        let other = Peer::Local {
            uid: 65533,
            gids: vec![65533],
        };
        let same_group = Peer::Local {
            uid: 65533,
            gids: vec![65533, gid],
        };
        let me = Peer::Local {
            uid: nix::unistd::geteuid().as_raw(),
            gids: vec![],
        };
        chmod(&file, 0o600);
        assert!(!other.may_read(&file) && !same_group.may_read(&file));
        assert!(!Peer::Unknown.may_read(&file));
        assert!(me.may_read(&file));
        chmod(&file, 0o640);
        assert!(!other.may_read(&file) && same_group.may_read(&file));
        chmod(&file, 0o644);
        assert!(other.may_read(&file) && Peer::Unknown.may_read(&file));
        // A folder on the way that the client cannot search hides the file.
        chmod(&dir, 0o750);
        assert!(!other.may_read(&file) && same_group.may_read(&file));
        // The owner's bits apply to the owner, even where others' would allow more (as root the
        // file can be given to the other uid).
        chmod(&dir, 0o755);
        if nix::unistd::geteuid().is_root() {
            std::os::unix::fs::lchown(&file, Some(65533), None).unwrap();
            chmod(&file, 0o044);
            assert!(!other.may_read(&file));
            chmod(&file, 0o400);
            assert!(other.may_read(&file));
            std::os::unix::fs::lchown(&file, Some(uid), None).unwrap();
        }
        // An unmapped uid or gid (the overflow id) owns nothing and is in no group.
        let overflow = Peer::Local {
            uid: OVERFLOW_ID,
            gids: vec![OVERFLOW_ID],
        };
        chmod(&file, 0o640);
        assert!(!overflow.may_read(&file));
        // Missing: readable by nobody, its absence seen by whoever can search the folders.
        let missing = dir.join("missing.toml");
        assert!(!other.may_read(&missing) && me.may_read(&missing));
        assert!(other.may_see_missing(&missing));
        assert!(!other.may_see_missing(&file));
        chmod(&dir, 0o700);
        assert!(!other.may_see_missing(&missing));
        chmod(&dir, 0o755);
    }
}
