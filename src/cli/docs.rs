//! `rigd completions <shell>` and `rigd man --out-dir <dir>`: the shell completion scripts and the
//! man pages, generated from the clap definitions themselves (`clap_complete`, `clap_mangen`), so
//! they cannot drift from the flags. `deploy/README.md` installs them.

use std::io::{self, Write};
use std::path::{Path, PathBuf};

pub use clap_complete::Shell;

/// Writes the completion script of `command` (named `bin`) for `shell` to `out`.
pub fn write_completions(
    command: &mut clap::Command,
    bin: &str,
    shell: Shell,
    out: &mut dyn Write,
) {
    clap_complete::generate(shell, command, bin, out);
}

/// Writes one man page per command into `dir`: `<bin>.1` for the top, `<bin>-<sub>.1` for each
/// subcommand, at every depth (`rigd-campaign-run.1`); returns the files written.
pub fn write_man_pages(command: clap::Command, dir: &Path) -> io::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    let mut written = Vec::new();
    let name = command.get_name().to_string();
    write_pages(command, &name, dir, &mut written)?;
    Ok(written)
}

fn write_pages(
    command: clap::Command,
    name: &str,
    dir: &Path,
    written: &mut Vec<PathBuf>,
) -> io::Result<()> {
    // The page's title is the full name (`rigd-campaign`), as man(1) looks it up.
    let command = command.name(name.to_string());
    let path = dir.join(format!("{name}.1"));
    let mut page = Vec::new();
    clap_mangen::Man::new(command.clone()).render(&mut page)?;
    std::fs::write(&path, page)?;
    written.push(path);
    for sub in command.get_subcommands().filter(|s| !s.is_hide_set()) {
        if sub.get_name() == "help" {
            continue;
        }
        let sub_name = format!("{name}-{}", sub.get_name());
        write_pages(sub.clone(), &sub_name, dir, written)?;
    }
    Ok(())
}
