//! The exit codes of every rigd command, in one place (README, "Campaigns"; `deploy/` relies on
//! `EXIT_CONFIG`).

/// Done.
pub const EXIT_OK: u8 = 0;
/// A runtime failure: the run or campaign failed, or the bus did.
pub const EXIT_RUNTIME: u8 = 1;
/// Bad input: a file, flag or value refused before anything moved.
pub const EXIT_BAD_INPUT: u8 = 2;
/// Stopped by the operator (Ctrl-C, or SIGTERM/SIGHUP to a foreground run or campaign, which stop
/// it safely): 128 + SIGINT, as a shell reports a Ctrl-C.
pub const EXIT_STOPPED: u8 = 130;
/// sysexits.h EX_CONFIG: the unit's `RestartPreventExitStatus=78`.
pub const EXIT_CONFIG: u8 = 78;
