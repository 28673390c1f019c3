//! The control socket on disk: a stale socket file from a killed daemon removed (only a socket,
//! and only if nobody answers on it; a symlink or any other file is refused, never followed),
//! bound, then made mode 0660 and given to the `rig` group, so that the kernel itself refuses
//! every client outside the group (connect(2) needs write permission on the socket file).

use std::io;
use std::os::unix::fs::{FileTypeExt, PermissionsExt};
use std::path::{Path, PathBuf};

/// The socket's mode: owner and group read/write, nobody else.
pub const SOCKET_MODE: u32 = 0o660;

/// Why the control socket could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum SocketError {
    /// A daemon already answers on the socket.
    #[error("{}: another daemon is listening on this socket", path.display())]
    InUse {
        /// The socket.
        path: PathBuf,
    },
    /// Something other than a socket is at the path.
    #[error("{}: exists and is not a socket ({kind}); refusing to replace it", path.display())]
    NotASocket {
        /// The path.
        path: PathBuf,
        /// What it is (`a directory`, `a regular file`, ...).
        kind: &'static str,
    },
    /// A file operation on the socket failed.
    #[error("{}: cannot {action}: {source}", path.display())]
    Io {
        /// The socket.
        path: PathBuf,
        /// What was being done (`bind`, `chmod 0660`, `remove the stale socket`, ...).
        action: &'static str,
        /// The operating system's error.
        source: io::Error,
    },
    /// The group the socket is to be given does not exist.
    #[error("socket group `{group}` does not exist")]
    NoSuchGroup {
        /// The group's name.
        group: String,
    },
}

/// What happened to the socket's group, for the log.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum GroupOutcome {
    /// chown'ed to this group id.
    Set {
        /// The group id.
        gid: u32,
    },
    /// The group does not exist: the socket keeps the process's group.
    Missing,
    /// Not permitted (not root and not a member): the socket keeps the process's group.
    NotPermitted {
        /// The group id it could not be given.
        gid: u32,
    },
}

/// Clears the way for a socket at `path`: removes a stale socket file, refuses anything else.
pub fn remove_stale(path: &Path) -> Result<(), SocketError> {
    let io_err = |action, source| SocketError::Io {
        path: path.to_path_buf(),
        action,
        source,
    };
    let meta = match std::fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(io_err("look at the socket path", e)),
    };
    let ft = meta.file_type();
    if !ft.is_socket() {
        let kind = if ft.is_symlink() {
            "a symbolic link"
        } else if ft.is_dir() {
            "a directory"
        } else if ft.is_file() {
            "a regular file"
        } else {
            "a special file"
        };
        return Err(SocketError::NotASocket {
            path: path.to_path_buf(),
            kind,
        });
    }
    match std::os::unix::net::UnixStream::connect(path) {
        Ok(_) => Err(SocketError::InUse {
            path: path.to_path_buf(),
        }),
        Err(_) => std::fs::remove_file(path).map_err(|e| io_err("remove the stale socket", e)),
    }
}

/// Binds the control socket at `path` and sets its mode and group (see the module docs).
/// `group` is a group name; `None` leaves the process's group.
pub fn bind(
    path: &Path,
    group: Option<&str>,
) -> Result<(tokio::net::UnixListener, Option<GroupOutcome>), SocketError> {
    let io_err = |action, source| SocketError::Io {
        path: path.to_path_buf(),
        action,
        source,
    };
    remove_stale(path)?;
    let listener = tokio::net::UnixListener::bind(path).map_err(|e| io_err("bind", e))?;
    // bind(2) does not follow a symlink, but the chmod below would: check that what is at the
    // path is still a socket (the runtime directory is 0750 and ours, so this is belt and
    // braces).
    let meta =
        std::fs::symlink_metadata(path).map_err(|e| io_err("look at the bound socket", e))?;
    if !meta.file_type().is_socket() {
        return Err(SocketError::NotASocket {
            path: path.to_path_buf(),
            kind: "replaced after bind",
        });
    }
    let outcome = match group {
        Some(name) => Some(set_group(path, name)?),
        None => None,
    };
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(SOCKET_MODE))
        .map_err(|e| io_err("chmod 0660", e))?;
    Ok((listener, outcome))
}

/// Gives the socket file to group `name`; lchown, so a symlink would never be followed.
fn set_group(path: &Path, name: &str) -> Result<GroupOutcome, SocketError> {
    let group = nix::unistd::Group::from_name(name).map_err(|e| SocketError::Io {
        path: path.to_path_buf(),
        action: "look the socket group up",
        source: io::Error::from_raw_os_error(e as i32),
    })?;
    let Some(group) = group else {
        return Ok(GroupOutcome::Missing);
    };
    let gid = group.gid.as_raw();
    match std::os::unix::fs::lchown(path, None, Some(gid)) {
        Ok(()) => Ok(GroupOutcome::Set { gid }),
        Err(e) if e.raw_os_error() == Some(nix::libc::EPERM) => {
            Ok(GroupOutcome::NotPermitted { gid })
        }
        Err(e) => Err(SocketError::Io {
            path: path.to_path_buf(),
            action: "chown the socket to its group",
            source: e,
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::fs::MetadataExt;

    fn tmp(name: &str) -> PathBuf {
        crate::service::test_dirs::scratch("socket", name)
    }

    #[tokio::test]
    async fn bound_socket_is_0660_and_a_stale_one_is_replaced() {
        let dir = tmp("stale");
        let path = dir.join("rigd.sock");
        let (listener, _) = bind(&path, None).unwrap();
        let mode = std::fs::symlink_metadata(&path).unwrap().mode() & 0o777;
        assert_eq!(mode, 0o660);
        // A second daemon is refused while the first listens...
        assert!(matches!(bind(&path, None), Err(SocketError::InUse { .. })));
        // ...and takes over once it is gone (its socket file left behind, as after SIGKILL).
        drop(listener);
        assert!(path.exists());
        bind(&path, None).unwrap();
    }

    #[test]
    fn a_symlink_or_a_file_is_never_replaced() {
        let dir = tmp("symlink");
        let target = dir.join("precious");
        std::fs::write(&target, "keep").unwrap();
        let link = dir.join("rigd.sock");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        let err = remove_stale(&link).unwrap_err();
        assert!(err.to_string().contains("symbolic link"), "{err}");
        let err = remove_stale(&target).unwrap_err();
        assert!(err.to_string().contains("regular file"), "{err}");
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep");
    }

    #[tokio::test]
    async fn a_missing_group_leaves_the_socket_as_bound() {
        let dir = tmp("group");
        let path = dir.join("rigd.sock");
        let (_l, outcome) = bind(&path, Some("no-such-group-rigd-test")).unwrap();
        assert_eq!(outcome, Some(GroupOutcome::Missing));
    }
}
