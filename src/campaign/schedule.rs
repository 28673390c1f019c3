//! The runs of a campaign, in the order they are made, with their ids, recording paths and
//! sensor-noise seeds: a pure function of the variant and excitation names, the repeat count and
//! the plan's base seed.

use std::path::PathBuf;

/// The sensor-noise seed of the run at `index` (0-based, in campaign order): the `index + 1`-th
/// output of SplitMix64 started at `base`. Depends on nothing but the two, so a redone or resumed
/// run gets the seed it would have had in an uninterrupted campaign.
pub fn noise_seed(base: u64, index: u32) -> u64 {
    let mut z = base.wrapping_add(
        u64::from(index)
            .wrapping_add(1)
            .wrapping_mul(0x9E37_79B9_7F4A_7C15),
    );
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// One run of the campaign, as the runner and resume see it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlannedRun {
    /// 0-based position in the campaign's order.
    pub index: u32,
    /// `<variant>/<excitation>/run-NN`, as in the journal.
    pub id: String,
    /// Index of the run's variant in the plan's variants.
    pub variant: usize,
    /// Index of the run's excitation in the plan's excitations (file order).
    pub excitation: usize,
    /// 1-based repeat within its variant and excitation.
    pub repeat: u32,
    /// The recording, relative to the campaign folder: `runs/<variant>/<excitation>/run-NN.mcap`.
    pub file: PathBuf,
    /// Seed of the simulated bench's sensor noise for this run (see [`noise_seed`]).
    pub noise_seed: u64,
}

/// Every run, in campaign order: variant by variant, excitation by excitation, repeat by repeat.
pub fn planned_runs(
    variants: &[String],
    excitations: &[String],
    repeats: u32,
    seed: u64,
) -> Vec<PlannedRun> {
    let width = repeats.to_string().len().max(2);
    let mut runs = Vec::new();
    for (v, variant) in variants.iter().enumerate() {
        for (e, excitation) in excitations.iter().enumerate() {
            for repeat in 1..=repeats {
                let index = runs.len() as u32;
                let stem = format!("run-{repeat:0width$}");
                runs.push(PlannedRun {
                    index,
                    id: format!("{variant}/{excitation}/{stem}"),
                    variant: v,
                    excitation: e,
                    repeat,
                    file: PathBuf::from(super::folder::RUNS_DIR)
                        .join(variant)
                        .join(excitation)
                        .join(format!("{stem}.mcap")),
                    noise_seed: noise_seed(seed, index),
                });
            }
        }
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_in_campaign_order_with_stable_seeds() {
        let v = ["original", "optimized"].map(String::from);
        let e = ["step", "road"].map(String::from);
        let runs = planned_runs(&v, &e, 3, 7);
        assert_eq!(runs.len(), 12);
        let ids: Vec<&str> = runs.iter().map(|r| r.id.as_str()).collect();
        assert_eq!(
            ids[..4],
            [
                "original/step/run-01",
                "original/step/run-02",
                "original/step/run-03",
                "original/road/run-01"
            ]
        );
        assert_eq!(ids[11], "optimized/road/run-03");
        assert_eq!(
            runs[4].file,
            PathBuf::from("runs/original/road/run-02.mcap")
        );
        assert!(runs.iter().enumerate().all(|(i, r)| r.index as usize == i));
        // Seeds depend on base and index only, and differ between runs.
        assert_eq!(runs[5].noise_seed, noise_seed(7, 5));
        let mut seeds: Vec<u64> = runs.iter().map(|r| r.noise_seed).collect();
        seeds.sort_unstable();
        seeds.dedup();
        assert_eq!(seeds.len(), 12);
        // Three-digit repeats widen the number.
        assert_eq!(planned_runs(&v, &e, 120, 7)[0].id, "original/step/run-001");
    }

    #[test]
    fn splitmix_reference_values() {
        // SplitMix64 seeded with 0, its first two outputs (computed independently with Python's
        // arbitrary-precision integers).
        assert_eq!(noise_seed(0, 0), 0xE220_A839_7B1D_CDAF);
        assert_eq!(noise_seed(0, 1), 0x6E78_9E6A_A1B9_65F4);
    }
}
