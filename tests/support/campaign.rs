//! Campaigns as the tests set them up and read them back: plan texts over the repository's rig
//! config and suspensions, the one campaign folder a run made, and its journal's events.

use std::path::{Path, PathBuf};

use rigd::campaign::journal::{self, Event};

/// The runs of a plan of variants `original` and `optimized`, excitations `step` and `road` and
/// 2 repeats, in the order the campaign makes them.
pub const RUNS_2X2X2: [&str; 8] = [
    "original/step/run-01",
    "original/step/run-02",
    "original/road/run-01",
    "original/road/run-02",
    "optimized/step/run-01",
    "optimized/step/run-02",
    "optimized/road/run-01",
    "optimized/road/run-02",
];

/// A class D road at 3 m/s with its own seed and short fades, named `road`.
pub const ROAD_D_EXCITATION: &str = r#"[excitations.road]
kind = "road"
class = "D"
speed_mps = 3.0
seed = 8608
fade_in_s = 0.2
fade_out_s = 0.2
"#;

/// A plan text: the `[campaign]` table (its name, the rig config, then the settings given), one
/// `[[variants]]` table per suspension named, then the excitation tables given. Lines 1 to 3 are
/// always `[campaign]`, `name` and `rig`, the settings start on line 4: tests of a plan's errors
/// count on where each line is.
pub struct PlanText {
    name: String,
    settings: String,
    variants: Vec<String>,
    excitations: String,
    configs: PathBuf,
}

/// A plan named `name` with both of the repository's suspensions (`original`, `optimized`), no
/// settings and no excitations yet, naming its files by absolute path.
pub fn plan(name: &str) -> PlanText {
    PlanText {
        name: name.into(),
        settings: String::new(),
        variants: vec!["original".into(), "optimized".into()],
        excitations: String::new(),
        configs: super::rig_configs(),
    }
}

/// A plan named `name` of both suspensions and one short step each (0.05 m, 1 s of excitation), one
/// repeat, 0.5 s rests, confirmations as `confirm` says: the smallest campaign with a comparison.
pub fn short_steps(name: &str, confirm: bool) -> PlanText {
    plan(name)
        .settings(&format!(
            "repeats = 1\nrest_s = 0.5\nexcitation_s = 1.0\nconfirm = {confirm}\n\
             on_failure = \"stop\"\nseed = 7\n"
        ))
        .excitations(
            "[excitations.step]\nkind = \"step\"\nheight_m = 0.05\nstart_s = 0.2\n\
             rise_time_s = 0.1\n",
        )
}

impl PlanText {
    /// TOML lines of the `[campaign]` table after `name` and `rig`, as they are.
    pub fn settings(mut self, toml: &str) -> Self {
        self.settings = toml.into();
        self
    }

    /// The variants, each the repository's suspension file of that name.
    pub fn variants(mut self, names: &[&str]) -> Self {
        self.variants = names.iter().map(|n| n.to_string()).collect();
        self
    }

    /// The excitation tables, as they are.
    pub fn excitations(mut self, toml: &str) -> Self {
        self.excitations = toml.into();
        self
    }

    /// Names the rig config and the suspensions from `configs` (say, a path relative to the
    /// plan's folder) instead of the repository's `rig-configs/` by absolute path.
    pub fn configs(mut self, configs: impl Into<PathBuf>) -> Self {
        self.configs = configs.into();
        self
    }

    /// The plan as TOML.
    pub fn text(&self) -> String {
        let c = self.configs.display();
        let mut text = format!(
            "[campaign]\nname = \"{}\"\nrig = \"{c}/3wpg-3000.toml\"\n{}\n",
            self.name, self.settings
        );
        for v in &self.variants {
            text.push_str(&format!(
                "[[variants]]\nname = \"{v}\"\nsuspension = \"{c}/suspensions/{v}.toml\"\n\n"
            ));
        }
        text + &self.excitations
    }

    /// Writes the text at `path`; returns `path`.
    pub fn write(&self, path: impl Into<PathBuf>) -> PathBuf {
        let path = path.into();
        std::fs::write(&path, self.text()).unwrap();
        path
    }
}

/// The one campaign folder under `dir/campaigns` (where the tests send `--out`).
pub fn the_campaign(dir: &Path) -> PathBuf {
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir.join("campaigns"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(found.len(), 1, "{found:?}");
    found.pop().unwrap()
}

/// One journal line, as the campaign runner writes it: `event` at `t_unix_ns`, and its newline.
pub fn journal_line(t_unix_ns: u64, event: Event) -> String {
    serde_json::to_string(&journal::Entry { t_unix_ns, event }).unwrap() + "\n"
}

/// The events of a campaign folder's journal, in order.
pub fn journal_events(campaign: &Path) -> Vec<Event> {
    journal::read(&campaign.join("journal.jsonl"))
        .unwrap()
        .entries
        .into_iter()
        .map(|e| e.event)
        .collect()
}

/// A copy of the repository's rig config, DBC and suspensions in `dir/configs` with the
/// suspensions' thermal model switched on and their oil and gas starting at `initial_c` (the
/// ambient stays the files' 20 C): a bench whose oil warms and cools. For [`PlanText::configs`].
pub fn thermal_configs(dir: &Path, initial_c: f64) -> PathBuf {
    let configs = dir.join("configs");
    std::fs::create_dir_all(configs.join("suspensions")).unwrap();
    let source = super::rig_configs();
    for file in ["3wpg-3000.toml", "3wpg-3000.dbc"] {
        std::fs::copy(source.join(file), configs.join(file)).unwrap();
    }
    for variant in ["original", "optimized"] {
        let name = format!("suspensions/{variant}.toml");
        let text = std::fs::read_to_string(source.join(&name)).unwrap();
        let (head, thermal) = text.split_once("\n[thermal]\n").unwrap();
        assert_eq!(thermal.matches("\nenabled = false\n").count(), 1, "{name}");
        assert_eq!(
            thermal.matches("\ninitial_temperature_c = 20.0\n").count(),
            1,
            "{name}"
        );
        let thermal = thermal
            .replace("\nenabled = false\n", "\nenabled = true\n")
            .replace(
                "\ninitial_temperature_c = 20.0\n",
                &format!("\ninitial_temperature_c = {initial_c:?}\n"),
            );
        std::fs::write(configs.join(&name), format!("{head}\n[thermal]\n{thermal}")).unwrap();
    }
    configs
}
