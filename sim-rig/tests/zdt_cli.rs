//! `sim-rig zdt` (issue 14 part 2 as a subcommand): a small check writes the IGD history, the
//! convergence plot, the final fronts and the table beside the paper's Table 4.

use std::process::Command;

#[test]
fn a_small_zdt_check_writes_its_table_and_plots() {
    let out = std::env::temp_dir().join(format!("sim-rig-zdt-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(env!("CARGO_BIN_EXE_sim-rig"))
        .args(["zdt", "--algorithm", "all", "--function", "zdt1"])
        .args([
            "--population",
            "10",
            "--iterations",
            "5",
            "--repeats",
            "2",
            "--front-points",
            "50",
        ])
        .args(["--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for file in ["table.md", "zdt1_igd.csv", "zdt1_convergence.svg"] {
        assert!(out.join(file).is_file(), "{file}");
    }
    let table = std::fs::read_to_string(out.join("table.md")).unwrap();
    assert!(table.to_lowercase().contains("zdt1"), "{table}");
    let igd = std::fs::read_to_string(out.join("zdt1_igd.csv")).unwrap();
    assert_eq!(igd.lines().count(), 1 + 6, "a header and iterations 0 to 5");
    let _ = std::fs::remove_dir_all(&out);
}
