//! The documents speak of the project: versions and commits, never work
//! sessions or tracker issues; and the user guide's claims about the
//! command line hold.

use crate::common::{fails, rlsp};

fn doc(name: &str) -> String {
    std::fs::read_to_string(format!("{}/../../{name}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

#[test]
fn documents_name_commits_not_sessions_or_issues() {
    for name in [
        "README.md",
        "BENCHMARKS.md",
        "CHANGELOG.md",
        "docs/model.md",
        "docs/problem-files.md",
        "docs/guide/commands.md",
        "docs/guide/python.md",
        "docs/guide/reproducing.md",
        "docs/guide/library.md",
        "docs/guide/development.md",
    ] {
        let text = doc(name).to_lowercase();
        for word in [
            "this session",
            "work session",
            "session's",
            "issue #",
            "issue 1",
            "issue 2",
            "issue 3",
        ] {
            assert!(!text.contains(word), "{name} says `{word}`");
        }
    }
}

#[test]
fn every_command_the_guide_lists_has_help_and_json_where_it_says() {
    let readme = doc("docs/guide/commands.md");
    for command in [
        "problems",
        "show",
        "gradient",
        "infer",
        "evaluate",
        "explain",
        "conflicts",
        "ask",
        "table1",
        "bench",
        "check",
        "reproduce",
    ] {
        assert!(
            readme.contains(&format!("### `rlsp {command}")),
            "docs/guide/commands.md documents `rlsp {command}`"
        );
        let out = rlsp(&[command, "--help"]);
        assert!(out.status.success(), "rlsp {command} --help");
        let help = String::from_utf8(out.stdout).unwrap();
        if command != "reproduce" {
            assert!(help.contains("--json"), "rlsp {command} has --json");
        }
    }
}

#[test]
fn the_plan_check_numbers_in_the_model_document_are_what_conflicts_prints() {
    let model = doc("docs/model.md");
    for (problem, quoted) in [
        ("room/default", "26.0% (room)"),
        ("train/default", "9.0% (train)"),
    ] {
        assert!(
            model.contains(quoted),
            "docs/model.md no longer quotes {quoted}"
        );
        let out = rlsp(&["conflicts", problem, "--json"]);
        assert!(out.status.success());
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let printed = format!(
            "{:.1}%",
            100.0 * v["plan"]["stays_optimal"].as_f64().unwrap()
        );
        assert!(
            quoted.starts_with(&printed),
            "{problem}: conflicts prints {printed}, docs say {quoted}"
        );
    }
}

#[test]
fn the_readme_opens_with_the_two_commands_and_links_what_exists() {
    let readme = doc("README.md");
    // The declared licence has its text; changes are logged.
    assert!(doc("LICENSE").starts_with("MIT License"));
    assert!(doc("CHANGELOG.md").contains("## Unreleased"));
    let block = readme
        .split("```sh\n")
        .nth(1)
        .unwrap()
        .split("```")
        .next()
        .unwrap();
    let commands: Vec<&str> = block.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(commands.len(), 2, "{block}");
    assert!(commands[0].starts_with("cargo run --release -- table1"));
    assert!(commands[1].starts_with("./test.sh"));
    // Every local link of the README points at a file of the repository.
    for link in readme.split("](").skip(1) {
        let target = link.split(')').next().unwrap();
        if target.starts_with("http") || target.starts_with('#') {
            continue;
        }
        let path = format!("{}/../../{target}", env!("CARGO_MANIFEST_DIR"));
        assert!(
            std::path::Path::new(&path).exists(),
            "README links {target}"
        );
    }
}

#[test]
fn reproduce_and_bench_reach_the_lab() {
    // The lab's commands, through the shipped binary: their errors and
    // subcommands are the lab's own.
    let err = fails(&["reproduce", "figure9", "--out", "/nonexistent"]);
    assert!(err.contains("unknown experiment `figure9`"), "{err}");
    let out = rlsp(&["bench", "--help"]);
    let help = String::from_utf8(out.stdout).unwrap();
    for sub in ["gradient", "samplers", "queries", "joint", "scaling"] {
        assert!(
            help.contains(&format!("  {sub} ")),
            "rlsp bench --help lists {sub}"
        );
    }
}
