//! `rlsp reproduce`: the files each experiment writes, their validity, and
//! independence from the thread count.
//!
//! The full published grids take minutes, so most checks run the hidden
//! `--smoke` setting: every cell of every experiment, one gradient
//! step each. `figure2` runs at its published settings (seconds).

use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the `rlsp-lab` binary (the same commands as `rlsp reproduce` and
/// `rlsp bench`).
pub fn lab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rlsp-lab"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Runs a command expected to succeed and parses its JSON.
pub fn json(args: &[&str]) -> serde_json::Value {
    let out = lab(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

/// A fresh directory under the system temp dir, unique per test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rlsp-reproduce-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run_ok(args: &[&str]) {
    let out = lab(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Parses a CSV, checks its header, and returns (header, rows).
fn read_csv(path: &Path) -> (Vec<String>, Vec<csv::StringRecord>) {
    let mut reader = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    for column in [
        "experiment",
        "problem",
        "method",
        "start",
        "horizon",
        "lr",
        "steps",
        "prior_std",
        "combination",
        "seed",
        "robot_horizon",
        "living_reward",
        "robot_temperature",
        "score",
        "trajectory",
    ] {
        assert!(
            header.iter().any(|h| h == column),
            "{path:?} lacks {column}"
        );
    }
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    if !rows.is_empty() {
        for column in ["theta_alice_0", "theta_final_0"] {
            assert!(
                header.iter().any(|h| h == column),
                "{path:?} lacks {column}"
            );
        }
    }
    for r in &rows {
        assert_eq!(r.len(), header.len(), "{path:?}: ragged row");
        let score: f64 = r[header.iter().position(|h| h == "score").unwrap()]
            .parse()
            .unwrap();
        assert!(score.is_finite());
    }
    (header, rows)
}

fn column<'a>(header: &[String], row: &'a csv::StringRecord, name: &str) -> &'a str {
    &row[header.iter().position(|h| h == name).unwrap()]
}

fn check_png(path: &Path) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    assert!(
        bytes.len() > 5_000,
        "{path:?} is only {} bytes",
        bytes.len()
    );
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{path:?}: not a PNG");
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let reader = decoder.read_info().expect("a decodable PNG");
    let info = reader.info();
    assert!(
        info.width >= 600 && info.height >= 400,
        "{path:?}: {}x{}",
        info.width,
        info.height
    );
}

fn check_svg(path: &Path) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    assert!(text.len() > 5_000, "{path:?} is only {} bytes", text.len());
    assert!(
        text.trim_start().starts_with("<svg"),
        "{path:?}: not an SVG"
    );
    let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    assert!(doc.descendants().filter(|n| n.is_element()).count() > 50);
}

/// The report embeds its figures and has one verdict line per claim.
fn check_report(dir: &Path, figures: &[&str], phrases: &[&str]) {
    let text = std::fs::read_to_string(dir.join("report.md")).unwrap();
    for f in figures {
        assert!(
            text.contains(&format!("]({f}.png)")),
            "report lacks {f}.png"
        );
        check_png(&dir.join(format!("{f}.png")));
        check_svg(&dir.join(format!("{f}.svg")));
    }
    let claims: Vec<&str> = text.lines().filter(|l| l.contains(" — **")).collect();
    assert!(!claims.is_empty(), "no claims in {dir:?}");
    for c in &claims {
        assert!(
            c.contains("**yes**") || c.contains("**no**") || c.contains("**not measured**"),
            "{c}"
        );
    }
    for p in phrases {
        assert!(
            claims.iter().any(|c| c.contains(p)),
            "{dir:?}: no claim mentions `{p}`"
        );
    }
}

#[test]
#[ignore = "slow (smoke reproductions, about 10 s): ./test.sh runs it"]
fn paper_runs_the_papers_seven_experiments_and_no_other() {
    let out = scratch("paper");
    run_ok(&[
        "reproduce",
        "paper",
        "--smoke",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    let index = std::fs::read_to_string(out.join("README.md")).unwrap();
    assert!(index.starts_with("# `rlsp reproduce paper`"), "{index}");
    for name in rlsp_lab::experiments::Experiment::ALL.map(|e| e.name()) {
        let csv = out.join(name).join(format!("{name}.csv"));
        assert!(csv.is_file(), "{csv:?}");
        assert!(index.contains(name), "{name} not in the index");
    }
    for other in ["queries", "frame-task", "minigrid", "nonlinear"] {
        assert!(!out.join(other).exists(), "{other} is not the paper's");
    }
}

#[test]
#[ignore = "slow (smoke reproductions, about 20 s): ./test.sh runs it"]
fn every_experiment_writes_csv_figures_and_report() {
    let out = scratch("all");
    run_ok(&[
        "reproduce",
        "all",
        "--smoke",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(out.join("README.md").is_file());

    let (h, rows) = read_csv(&out.join("table1/table1.csv"));
    assert_eq!(rows.len(), 24);
    let cells: HashSet<(&str, &str)> = rows
        .iter()
        .map(|r| (column(&h, r, "problem"), column(&h, r, "method")))
        .collect();
    assert_eq!(cells.len(), 24, "every problem x method once");
    check_report(
        &out.join("table1"),
        &["table1"],
        &["authors' published code", "pi_rlsp", "pi_deviation"],
    );

    let (h, rows) = read_csv(&out.join("figure2/figure2.csv"));
    assert_eq!(rows.len(), 12);
    for r in &rows {
        // 20 states: s_0 and 19 actions.
        assert_eq!(column(&h, r, "trajectory").split(' ').count(), 20);
    }
    check_report(
        &out.join("figure2"),
        &["figure2"],
        &["room/far-vase", "apples"],
    );

    let (h, rows) = read_csv(&out.join("uniform-prior/uniform-prior.csv"));
    assert_eq!(rows.len(), 12);
    let cells: HashSet<(&str, &str)> = rows
        .iter()
        .map(|r| (column(&h, r, "problem"), column(&h, r, "start")))
        .collect();
    assert_eq!(cells.len(), 12, "every problem x {{known, uniform}}");
    check_report(
        &out.join("uniform-prior"),
        &["uniform-prior"],
        &[
            "room:",
            "train:",
            "apples:",
            "batteries:",
            "far-away vase",
            "overall",
        ],
    );

    let (h, rows) = read_csv(&out.join("horizon/horizon.csv"));
    assert_eq!(rows.len(), 4 * 9 * 6, "problems x horizons x temperatures");
    let cells: HashSet<(&str, &str, &str)> = rows
        .iter()
        .map(|r| {
            (
                column(&h, r, "problem"),
                column(&h, r, "horizon"),
                column(&h, r, "robot_temperature"),
            )
        })
        .collect();
    assert_eq!(cells.len(), 216);
    assert!(rows.iter().all(|r| column(&h, r, "start") == "uniform"));
    check_report(
        &out.join("horizon"),
        &["horizon"],
        &["shorter horizon", "apples", "batteries"],
    );

    let (h, rows) = read_csv(&out.join("combination/combination.csv"));
    assert_eq!(
        rows.len(),
        3 * 2 * 10 * 6,
        "problems x combinations x stds x temperatures"
    );
    let cells: HashSet<(&str, &str, &str, &str)> = rows
        .iter()
        .map(|r| {
            (
                column(&h, r, "problem"),
                column(&h, r, "combination"),
                column(&h, r, "prior_std"),
                column(&h, r, "robot_temperature"),
            )
        })
        .collect();
    assert_eq!(cells.len(), 360);
    for r in &rows {
        let horizon: usize = column(&h, r, "horizon").parse().unwrap();
        assert_eq!(column(&h, r, "robot_horizon"), (horizon + 1).to_string());
    }
    check_report(
        &out.join("combination"),
        &["combination"],
        &["very similarly", "temperature 0"],
    );

    // The sampler's experiment: every problem x seed x {sampler, gradient},
    // plus one NUTS run per problem.
    let (h, rows) = read_csv(&out.join("sampling/sampling.csv"));
    assert_eq!(
        rows.len(),
        6 * 5 * 2 + 6,
        "problems x seeds x {{sampler, gradient}} + NUTS per problem"
    );
    assert_eq!(
        rows.iter()
            .filter(|r| column(&h, r, "method") == "nuts")
            .count(),
        6
    );
    check_report(&out.join("sampling"), &["sampling"], &["noisier"]);

    // The horizon choice: every problem x start x {true, chosen} H_A, the
    // chosen one searched at full ascent even in the smoke grid.
    let (h, rows) = read_csv(&out.join("horizon-choice/horizon-choice.csv"));
    assert_eq!(
        rows.len(),
        6 * 2 * 2,
        "problems x starts x {{true, chosen}}"
    );
    for r in rows
        .iter()
        .filter(|r| column(&h, r, "method") == "rlsp-auto-horizon")
    {
        let chosen: usize = column(&h, r, "horizon").parse().unwrap();
        assert!((1..=20).contains(&chosen), "{chosen}");
    }
    check_report(
        &out.join("horizon-choice"),
        &["horizon-choice", "horizon-choice-scores"],
        &["known start", "uniform start", "true H_A"],
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
#[ignore = "slow (smoke reproductions, about 20 s): ./test.sh runs it"]
fn results_do_not_depend_on_the_thread_count() {
    let runs: Vec<(PathBuf, &str)> = ["1", "2"]
        .iter()
        .map(|t| (scratch(&format!("threads{t}")), *t))
        .collect();
    for (dir, threads) in &runs {
        let d = dir.to_str().unwrap();
        // Published settings for figure2; the smoke grid for the sweep.
        run_ok(&[
            "reproduce",
            "figure2",
            "--quiet",
            "--threads",
            threads,
            "--out",
            d,
        ]);
        run_ok(&[
            "reproduce",
            "combination",
            "--smoke",
            "--quiet",
            "--threads",
            threads,
            "--out",
            d,
        ]);
    }
    for file in ["figure2/figure2.csv", "combination/combination.csv"] {
        let a = std::fs::read(runs[0].0.join(file)).unwrap();
        let b = std::fs::read(runs[1].0.join(file)).unwrap();
        assert!(!a.is_empty());
        assert!(a == b, "{file} differs between 1 and 2 threads");
    }
    for (dir, _) in runs {
        let _ = std::fs::remove_dir_all(dir);
    }
}

#[test]
fn bad_arguments_are_one_line_errors() {
    for (args, expect) in [
        (vec!["reproduce", "figure9"], "unknown experiment `figure9`"),
        (
            vec!["reproduce", "table1", "--threads", "0"],
            "--threads must be at least 1",
        ),
        (
            vec!["reproduce", "table1", "--threads", "two"],
            "--threads expects a whole number",
        ),
    ] {
        let out = lab(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains(expect), "{args:?}: {err}");
    }
}

#[test]
fn a_run_cut_short_leaves_no_output_and_resume_finishes_it() {
    let whole = scratch("whole");
    let cut = scratch("cut");
    let (w, c) = (whole.to_str().unwrap(), cut.to_str().unwrap());
    run_ok(&["reproduce", "table1", "--smoke", "--quiet", "--out", w]);
    // Killed (exit 3, no cleanup) after five cells: nothing that looks
    // finished is left, only the kept cells.
    let out = lab(&[
        "reproduce",
        "table1",
        "--smoke",
        "--quiet",
        "--out",
        c,
        "--stop-after",
        "5",
    ]);
    assert_eq!(out.status.code(), Some(3));
    let visible: Vec<String> = std::fs::read_dir(cut.join("table1"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.'))
        .collect();
    assert!(visible.is_empty(), "{visible:?}");
    let kept = std::fs::read_dir(cut.join("table1/.cells"))
        .unwrap()
        .count();
    assert_eq!(kept, 5);
    // --resume runs the other cells and writes the same bytes.
    let out = lab(&["reproduce", "table1", "--smoke", "--out", c, "--resume"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(said.contains("(5 kept from the earlier run)"), "{said}");
    for file in ["table1.csv", "report.md"] {
        let a = std::fs::read(whole.join("table1").join(file)).unwrap();
        let b = std::fs::read(cut.join("table1").join(file)).unwrap();
        if file == "table1.csv" {
            assert_eq!(a, b, "{file}");
        } else {
            assert!(!b.is_empty());
        }
    }
    assert!(!cut.join("table1/.cells").exists());
    // Without --resume an earlier run's kept cells are not used.
    let out = lab(&[
        "reproduce",
        "table1",
        "--smoke",
        "--out",
        c,
        "--stop-after",
        "2",
    ]);
    assert_eq!(out.status.code(), Some(3));
    let out = lab(&["reproduce", "table1", "--smoke", "--out", c]);
    assert!(!String::from_utf8_lossy(&out.stderr).contains("kept from"));
}

#[test]
fn methods_belong_to_the_table1_experiment() {
    let out = lab(&[
        "reproduce",
        "figure2",
        "--methods",
        "aup",
        "--out",
        "/nonexistent",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("--methods applies to the table1 experiment"),
        "{err}"
    );
}
