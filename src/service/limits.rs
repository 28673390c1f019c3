//! How many control connections the daemon takes at once, sized from its descriptor limit so that
//! clients can never use the descriptors its campaign needs (the recording, the journal, the CAN
//! socket, the report's files).
//!
//! At start the soft `RLIMIT_NOFILE` is raised to the hard one (the unit's `LimitNOFILE=` sets
//! both, 4096), then the descriptors already open and [`RESERVED_FDS`] for the daemon's own use are
//! set aside; what is left is the budget for connections, each of which costs one descriptor. The
//! Unix socket gets at most [`MAX_UNIX_CONNECTIONS`], the TCP listener (when there is one) at most
//! [`MAX_TCP_CONNECTIONS`] and never more than a quarter of the budget, so that remote clients
//! cannot crowd out the technicians on the socket. A connection beyond its listener's cap is not
//! accepted: it waits in the kernel's listen backlog, costing the daemon nothing, until one
//! closes (or the waiting client gives up).

use std::io;

/// Descriptors kept for the daemon itself beyond those open at start: its campaign (recording,
/// journal, frozen inputs, its runtime's epoll and event descriptors, the report's files; on the
/// real bench the CAN socket and the tick timer too). Measured on the simulated bench: 11 open
/// idle, 17 at the peak of the paper protocol's campaign and report; 256 is many times that.
pub const RESERVED_FDS: u64 = 256;

/// The most connections on the Unix socket at once: each is a technician's `rigd` command or
/// `rigd watch`; far more than a bench has.
pub const MAX_UNIX_CONNECTIONS: usize = 512;

/// The most connections on the TCP listener at once (`--listen`).
pub const MAX_TCP_CONNECTIONS: usize = 64;

/// Fewer connections than this on a listener and the daemon refuses to start: its descriptor
/// limit is too low to serve and run a campaign (raise `LimitNOFILE=`).
pub const MIN_CONNECTIONS: usize = 4;

/// The connection caps of each listener.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ConnectionCaps {
    /// On the Unix socket.
    pub unix: usize,
    /// On the TCP listener (0 without one).
    pub tcp: usize,
}

/// The descriptor limit is too low for the daemon.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "the descriptor limit (RLIMIT_NOFILE) is {limit}, with {open} open at start and {reserved} \
     kept for the campaign: room for {budget} control connections, fewer than the {min} needed; \
     raise LimitNOFILE= (ulimit -n)",
    reserved = RESERVED_FDS,
    min = MIN_CONNECTIONS
)]
pub struct TooFewDescriptors {
    /// The soft limit.
    pub limit: u64,
    /// Descriptors open when the caps were sized.
    pub open: u64,
    /// What was left for connections.
    pub budget: u64,
}

impl ConnectionCaps {
    /// The caps for a descriptor limit of `limit` with `open` descriptors open, with or without a
    /// TCP listener (see the module docs).
    pub fn sized(limit: u64, open: u64, tcp: bool) -> Result<Self, TooFewDescriptors> {
        let budget = limit.saturating_sub(open).saturating_sub(RESERVED_FDS);
        let fits = |n: u64, max: usize| usize::try_from(n).unwrap_or(usize::MAX).min(max);
        let tcp_cap = if tcp {
            fits(budget / 4, MAX_TCP_CONNECTIONS)
        } else {
            0
        };
        let caps = Self {
            unix: fits(budget - tcp_cap as u64, MAX_UNIX_CONNECTIONS),
            tcp: tcp_cap,
        };
        if caps.unix < MIN_CONNECTIONS || (tcp && caps.tcp < MIN_CONNECTIONS) {
            return Err(TooFewDescriptors {
                limit,
                open,
                budget,
            });
        }
        Ok(caps)
    }

    /// Raises this process's soft descriptor limit to its hard limit, then sizes the caps from it
    /// and the descriptors open now. A limit that cannot be raised (a seccomp filter) is kept.
    pub fn for_this_process(tcp: bool) -> Result<Self, String> {
        let limit = raise_nofile_limit().map_err(|e| format!("RLIMIT_NOFILE: {e}"))?;
        let open = open_descriptors().map_err(|e| format!("/proc/self/fd: {e}"))?;
        Self::sized(limit, open, tcp).map_err(|e| e.to_string())
    }
}

/// Sets the soft `RLIMIT_NOFILE` to the hard limit; returns the soft limit now in force.
pub fn raise_nofile_limit() -> io::Result<u64> {
    use nix::sys::resource::{Resource, getrlimit, setrlimit};
    let (soft, hard) = getrlimit(Resource::RLIMIT_NOFILE).map_err(io::Error::from)?;
    if soft < hard
        && let Err(e) = setrlimit(Resource::RLIMIT_NOFILE, hard, hard)
    {
        tracing::warn!("cannot raise the descriptor limit from {soft} to {hard}: {e}");
        return Ok(soft);
    }
    Ok(hard.max(soft))
}

/// How many descriptors this process has open.
pub fn open_descriptors() -> io::Result<u64> {
    Ok(std::fs::read_dir("/proc/self/fd")?.count() as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_caps_leave_the_reserve_and_bound_the_tcp_share() {
        // The unit's LimitNOFILE=4096: both listeners at their bounds.
        let caps = ConnectionCaps::sized(4096, 20, true).unwrap();
        assert_eq!(
            (caps.unix, caps.tcp),
            (MAX_UNIX_CONNECTIONS, MAX_TCP_CONNECTIONS)
        );
        // A tight limit: the budget is what the reserve leaves, TCP gets a quarter of it.
        let caps = ConnectionCaps::sized(300, 20, true).unwrap();
        assert_eq!((caps.unix, caps.tcp), (18, 6));
        assert_eq!(ConnectionCaps::sized(300, 20, false).unwrap().unix, 24);
        // Too tight: refused, saying why.
        let err = ConnectionCaps::sized(270, 20, false).unwrap_err();
        assert_eq!(err.budget, 0);
        assert!(err.to_string().contains("raise LimitNOFILE="), "{err}");
        assert!(ConnectionCaps::sized(290, 20, true).is_err());
    }

    #[test]
    fn the_soft_limit_is_raised_to_the_hard_one() {
        use nix::sys::resource::{Resource, getrlimit};
        let limit = raise_nofile_limit().unwrap();
        let (soft, hard) = getrlimit(Resource::RLIMIT_NOFILE).unwrap();
        assert_eq!((limit, soft), (hard, hard));
        assert!(open_descriptors().unwrap() >= 3);
    }
}
