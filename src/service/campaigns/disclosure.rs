//! What a client is told when a plan it posted does not load and the load read a file that client
//! may not read itself ([`Peer::may_read`]): every problem keeps its place in the plan (file, line,
//! column and field: the client's own text), but its description, which may quote the unreadable
//! file (a key name, a value, a line in a parse error), is replaced by one that names only the file
//! the field names, as the plan writes it, and what it should be. A load whose files the client
//! could all read (or whose missing files it could see are missing) is answered in full.

use std::path::{Path, PathBuf};

use rig_core::config::{ConfigError, parse_toml, path_key};
use rig_core::excitation::ExcitationSpec;

use crate::campaign::PlanFile;
use crate::service::peer::Peer;

/// Why the description is left out, at the end of each withheld problem.
const WHY: &str = "the daemon does not describe a file its client may not read";

/// `err`, the loader's answer to the plan `text` (named `source`, relative paths against `base`),
/// as `peer` may be told it, given the files the load asked for (`read`).
pub fn for_client(
    err: ConfigError,
    text: &str,
    source: &str,
    base: &Path,
    read: &[PathBuf],
    peer: &Peer,
) -> ConfigError {
    let hidden = |p: &Path| !peer.may_read(p) && !peer.may_see_missing(p);
    let ConfigError::Invalid(mut problems) = err else {
        // Only the plan's own reading fails so, and the client sent the plan.
        return err;
    };
    if !read.iter().any(|p| hidden(p)) {
        return ConfigError::Invalid(problems);
    }
    // The load got past the plan's own parse, so this parses.
    let plan: Option<PlanFile> = parse_toml(source, text).ok();
    for p in &mut problems {
        p.message = match plan.as_ref().and_then(|f| named_file(f, &p.field)) {
            Some((what, path)) if hidden(&base.join(&path)) => {
                format!("`{}` is not a valid {what} ({WHY})", path.display())
            }
            _ => format!(
                "not accepted, for a reason found in a file this client may not read ({WHY})"
            ),
        };
    }
    ConfigError::Invalid(problems)
}

/// The file the plan names at `field` (the field of a problem), as the plan writes it, and what it
/// is meant to be.
fn named_file(plan: &PlanFile, field: &str) -> Option<(&'static str, PathBuf)> {
    if field == "campaign.rig" {
        return Some(("rig config", plan.campaign.rig.clone()));
    }
    if let Some(rest) = field.strip_prefix("variants[") {
        let index: usize = rest.split(']').next()?.parse().ok()?;
        let variant = plan.variants.get(index)?;
        return Some(("suspension file", variant.suspension.clone()));
    }
    plan.excitations
        .iter()
        .find(|(name, _)| field == format!("excitations.{}", path_key(name)))
        .and_then(|(_, spec)| match spec {
            ExcitationSpec::Replay(replay) => Some(("drive file", replay.file.clone())),
            _ => None,
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::service::campaigns::intake::{RigIdentity, load_posted_plan};
    use crate::service::test_dirs::{repo, scratch};
    use std::os::unix::fs::PermissionsExt;

    /// The paper protocol with its first suspension file replaced by `secret`, its key names
    /// (`api_key`) and a value in the file; posted as `peer`.
    fn post_with_secret(peer: &Peer, mode: u32) -> String {
        let dir = scratch("disclosure", &format!("secret-{mode:o}"));
        std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o755)).unwrap();
        let secret = dir.join("secret.toml");
        std::fs::write(
            &secret,
            "api_key = \"hunter2-value\"\n[variant]\nname = \"x\"\n",
        )
        .unwrap();
        std::fs::set_permissions(&secret, std::fs::Permissions::from_mode(mode)).unwrap();
        let configs = repo().join("rig-configs");
        let paper = std::fs::read_to_string(configs.join("campaigns/paper-protocol.toml")).unwrap();
        let first = paper
            .lines()
            .find(|l| l.starts_with("suspension = "))
            .unwrap();
        let text = paper.replace(first, &format!("suspension = \"{}\"", secret.display()));
        let rig = RigIdentity::of(&configs.join("3wpg-3000.toml")).unwrap();
        let err = load_posted_plan(&text, "posted plan", &configs.join("campaigns"), &rig, peer)
            .unwrap_err();
        err.to_string()
    }

    #[test]
    fn a_file_the_client_may_not_read_is_named_not_described() {
        let stranger = Peer::Local {
            uid: 65533,
            gids: vec![65533],
        };
        let told = post_with_secret(&stranger, 0o600);
        assert!(
            told.contains("variants[0].suspension: `")
                && told.contains(
                    "secret.toml` is not a valid suspension file (the daemon does not describe"
                ),
            "{told}"
        );
        for content in ["api_key", "hunter2", "unknown field"] {
            assert!(!told.contains(content), "`{content}` told: {told}");
        }
        // Readable by everyone: the loader's own description, key and all.
        let told = post_with_secret(&stranger, 0o644);
        assert!(told.contains("api_key"), "{told}");
        // Over TCP nothing is known of the client: only what everyone may read is described.
        let told = post_with_secret(&Peer::Unknown, 0o600);
        assert!(!told.contains("api_key"), "{told}");
        assert!(post_with_secret(&Peer::Unknown, 0o644).contains("api_key"));
    }
}
