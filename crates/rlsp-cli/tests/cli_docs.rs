//! The documents speak of the project: versions and commits, never work
//! sessions or tracker issues; and the README's claims about the command
//! line hold.

mod common;
use common::rlsp;

fn doc(name: &str) -> String {
    std::fs::read_to_string(format!("{}/../../{name}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

#[test]
fn documents_name_commits_not_sessions_or_issues() {
    for name in [
        "README.md",
        "BENCHMARKS.md",
        "docs/model.md",
        "docs/problem-files.md",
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
fn every_command_the_readme_lists_has_help_and_json_where_it_says() {
    let readme = doc("README.md");
    for command in [
        "problems",
        "show",
        "gradient",
        "infer",
        "evaluate",
        "explain",
        "conflicts",
        "table1",
        "bench",
        "check",
        "reproduce",
    ] {
        assert!(
            readme.contains(&format!("### `rlsp {command}")),
            "README documents `rlsp {command}`"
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
