//! Free disk space where a recording is going to be written (statvfs of its directory).

use std::path::Path;

/// Free space available to this (unprivileged) process in the file system holding `dir`, MB
/// (10^6 bytes). The error says which directory and why.
pub fn free_space_mb(dir: &Path) -> Result<u64, String> {
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    let st = nix::sys::statvfs::statvfs(dir)
        .map_err(|e| format!("cannot read the free space of {}: {e}", dir.display()))?;
    let bytes = u128::from(st.blocks_available()) * u128::from(st.fragment_size());
    Ok(u64::try_from(bytes / 1_000_000).unwrap_or(u64::MAX))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn free_space_of_a_real_directory_and_an_error_for_a_missing_one() {
        assert!(free_space_mb(&std::env::temp_dir()).is_ok());
        let err = free_space_mb(Path::new("/no/such/dir/for/rigd")).unwrap_err();
        assert!(err.contains("/no/such/dir/for/rigd"), "{err}");
    }
}
