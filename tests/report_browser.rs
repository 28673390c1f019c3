//! `report.html` as an engineer sees it (issue 17): a short simulated campaign of both suspensions
//! over a step, a class D road and a sine sweep, reported by `rigd campaign run`, then opened in
//! headless Chromium (Debian's `chromium`) at 1280 x 1024. Every plot the report wrote is on the
//! page, laid out at a readable size inside the page width and drawn (not an empty box); the
//! verdict and the traceability block start on the first screen; a screenshot of that screen is
//! left in `target/tmp/ci-artifacts/` for CI to keep.
//!
//! The page is checked by a script appended to a copy of it (the report itself has none): it
//! measures the laid-out page and writes what it found into the DOM, which `--dump-dom` prints.
//! `RIGD_SKIP_BROWSER=1` skips the test where no Chromium is installed; CI installs it.

mod support;

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;
use support::campaign::{plan, the_campaign};
use support::process::{rigd_output, sim_campaign_args};
use support::scratch;

/// The viewport: a common lab monitor, and what "the first screen" means here.
const WIDTH_PX: u32 = 1280;
const HEIGHT_PX: u32 = 1024;

/// Measures the laid-out page: every figure's plot, the headings' positions, the viewport.
const CHECK_SCRIPT: &str = r#"<script>
(function () {
  const found = { figures: [], headings: {}, innerHeight: window.innerHeight,
                  clientWidth: document.documentElement.clientWidth, title: document.title };
  document.querySelectorAll("figure").forEach(function (figure, i) {
    const svg = figure.querySelector("svg");
    if (!svg) { found.figures.push({ index: i, svg: false }); return; }
    const r = svg.getBoundingClientRect();
    const style = getComputedStyle(svg);
    found.figures.push({
      index: i, svg: true, width: r.width, height: r.height, left: r.left, right: r.right,
      shown: style.display !== "none" && style.visibility === "visible" && style.opacity !== "0",
      marks: svg.querySelectorAll("path, polyline, line, circle, rect").length,
      caption: (figure.querySelector("figcaption") || {}).textContent || ""
    });
  });
  document.querySelectorAll("h2").forEach(function (h) {
    found.headings[h.textContent] = h.getBoundingClientRect().top + window.scrollY;
  });
  const out = document.createElement("pre");
  out.id = "rigd-browser-check";
  out.textContent = JSON.stringify(found);
  document.body.appendChild(out);
})();
</script>"#;

/// Chromium, or `None` when the test is told to skip. Missing otherwise is a failure: CI must
/// have it.
fn chromium() -> Option<PathBuf> {
    if std::env::var("RIGD_SKIP_BROWSER").as_deref() == Ok("1") {
        eprintln!("RIGD_SKIP_BROWSER=1: not running the browser check");
        return None;
    }
    let found = ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|name| Command::new(name).arg("--version").output().is_ok());
    match found {
        Some(name) => Some(PathBuf::from(name)),
        None => panic!(
            "no Chromium to render report.html with (apt-get install chromium), or set \
             RIGD_SKIP_BROWSER=1"
        ),
    }
}

/// Headless Chromium on `page` with `flags`; its stdout.
fn headless(browser: &Path, page: &Path, flags: &[String]) -> String {
    let out = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox", // CI runs as root, where Chromium's sandbox will not start
            "--disable-gpu",
            "--hide-scrollbars",
            "--no-first-run",
            "--disable-extensions",
            &format!("--window-size={WIDTH_PX},{HEIGHT_PX}"),
        ])
        .args(flags)
        .arg(format!("file://{}", page.display()))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "chromium failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// A finished simulated campaign with its report: the campaign folder.
fn reported_campaign(dir: &Path) -> PathBuf {
    let plan = plan("browser")
        .settings(
            "repeats = 2\nrest_s = 0.5\nexcitation_s = 2.0\non_failure = \"stop\"\nseed = 11\n",
        )
        .excitations(
            "[excitations.step]\nkind = \"step\"\nheight_m = 0.05\nstart_s = 0.2\n\
             rise_time_s = 0.1\n\n\
             [excitations.road]\nkind = \"road\"\nclass = \"D\"\nspeed_mps = 3.0\nseed = 8608\n\
             fade_in_s = 0.5\nfade_out_s = 0.5\nduration_s = 4.0\n\n\
             [excitations.sweep]\nkind = \"sweep\"\namplitude_m = 0.005\n\
             start_frequency_hz = 0.5\nend_frequency_hz = 8.0\nduration_s = 6.0\nfade_in_s = 0.5\nfade_out_s = 0.5\n",
        )
        .write(dir.join("browser.toml"));
    let out = dir.join("campaigns");
    let args = sim_campaign_args(plan.to_str().unwrap(), out.to_str().unwrap());
    let (code, _, err) = rigd_output(&args);
    assert_eq!(code, 0, "{err}");
    the_campaign(dir)
}

/// The file named `name` somewhere under `dir`.
fn find(dir: &Path, name: &str) -> Option<PathBuf> {
    for entry in std::fs::read_dir(dir).ok()? {
        let path = entry.ok()?.path();
        if path.file_name().is_some_and(|n| n == name) {
            return Some(path);
        }
        if path.is_dir()
            && let Some(found) = find(&path, name)
        {
            return Some(found);
        }
    }
    None
}

#[test]
fn every_plot_is_drawn_and_the_verdict_and_traceability_open_the_page() {
    let Some(browser) = chromium() else {
        return;
    };
    let dir = scratch("report-browser");
    let folder = reported_campaign(&dir);
    let html = find(&folder, "report.html").expect("the campaign wrote no report.html");
    let plots_dir = html.parent().unwrap().join("plots");
    let plots = std::fs::read_dir(&plots_dir)
        .unwrap_or_else(|e| panic!("{}: {e}", plots_dir.display()))
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "svg")
        })
        .count();

    // The copy with the measuring script, beside the original so that the page is the same.
    let text = std::fs::read_to_string(&html).unwrap();
    assert!(
        !text.contains("<script"),
        "the report itself runs no script"
    );
    let probe = html.with_file_name("report-browser-check.html");
    std::fs::write(
        &probe,
        text.replace("</body>", &format!("{CHECK_SCRIPT}\n</body>")),
    )
    .unwrap();
    let dom = headless(&browser, &probe, &["--dump-dom".to_string()]);
    let start = dom
        .find("<pre id=\"rigd-browser-check\">")
        .expect("the check script did not run")
        + "<pre id=\"rigd-browser-check\">".len();
    let end = start + dom[start..].find("</pre>").unwrap();
    let json = dom[start..end]
        .replace("&quot;", "\"")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&");
    let found: Value = serde_json::from_str(&json).unwrap();

    assert!(
        found["title"].as_str().unwrap().contains("SIMULATED"),
        "{}",
        found["title"]
    );
    let figures = found["figures"].as_array().unwrap();
    assert_eq!(
        figures.len(),
        plots,
        "every plot in plots/ is on the page, and only those"
    );
    // Step responses, transmissibilities, road PSDs, tracking, overlays, drift: a campaign over
    // three kinds of excitation has many.
    assert!(plots >= 8, "only {plots} plots");
    let page_width = found["clientWidth"].as_f64().unwrap();
    for f in figures {
        let what = format!("figure {} ({})", f["index"], f["caption"]);
        assert_eq!(f["svg"], true, "{what}: no plot");
        assert_eq!(f["shown"], true, "{what}: hidden");
        assert!(
            f["width"].as_f64().unwrap() >= 400.0 && f["height"].as_f64().unwrap() >= 200.0,
            "{what}: {} x {} px is too small to read",
            f["width"],
            f["height"]
        );
        assert!(
            f["left"].as_f64().unwrap() >= 0.0 && f["right"].as_f64().unwrap() <= page_width + 0.5,
            "{what}: outside the page ({} to {} of {page_width} px)",
            f["left"],
            f["right"]
        );
        assert!(f["marks"].as_u64().unwrap() >= 5, "{what}: nothing drawn");
    }
    let first_screen = found["innerHeight"].as_f64().unwrap();
    for heading in ["Verdict", "Traceability"] {
        let top = found["headings"][heading]
            .as_f64()
            .unwrap_or_else(|| panic!("no `{heading}` heading: {}", found["headings"]));
        assert!(
            top < first_screen * 0.75,
            "`{heading}` starts at {top} px, below the first screen's upper three quarters \
             ({first_screen} px)"
        );
    }
    std::fs::remove_file(&probe).unwrap();

    // The first screen as a picture, for CI to keep.
    let artifacts = Path::new(env!("CARGO_TARGET_TMPDIR")).join("ci-artifacts");
    std::fs::create_dir_all(&artifacts).unwrap();
    let png = artifacts.join("report-first-screen.png");
    let _ = std::fs::remove_file(&png);
    headless(
        &browser,
        &html,
        &[format!("--screenshot={}", png.display())],
    );
    let bytes = std::fs::read(&png).unwrap();
    assert!(
        bytes.starts_with(b"\x89PNG\r\n\x1a\n") && bytes.len() > 10_000,
        "{}: not a screenshot ({} bytes)",
        png.display(),
        bytes.len()
    );
}
