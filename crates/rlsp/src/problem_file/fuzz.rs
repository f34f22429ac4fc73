//! Fuzzing the parser and builder with `proptest`: arbitrary text, random
//! well-formed maps of every kind, and mutations of the shipped files. No input may panic, take long, or give an
//! error that is not one line naming the file; a bounded number of cases runs
//! in every `cargo test` (set `PROPTEST_CASES` to run more).

use super::tests::{shipped, PAPER_FILES};
use super::*;
use proptest::prelude::*;
use std::time::{Duration, Instant};

/// The longest one case may take (generous: CI machines are shared).
const CASE_LIMIT: Duration = Duration::from_secs(5);

/// Characters that matter to the format, to make mutations near-valid.
const ALPHABET: &[char] = &[
    '.', 'A', 'V', 'x', 'c', '0', '1', '2', '9', '^', 'v', '>', '<', 'T', 't', '+', '@', 'o', 'B',
    'b', '-', ' ', '\n', '"', '=', '[', ']', '{', '}', ',', '#', '\\', 'é', '\t', '\r',
];

/// One edit of a file's text.
#[derive(Clone, Debug)]
enum Mutation {
    Delete(usize),
    Insert(usize, char),
    Replace(usize, char),
    SwapLines(usize, usize),
    DuplicateLine(usize),
    /// Replaces a digit with a long number.
    Grow(usize, u64),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let ch = proptest::sample::select(ALPHABET);
    prop_oneof![
        any::<usize>().prop_map(Mutation::Delete),
        (any::<usize>(), ch.clone()).prop_map(|(i, c)| Mutation::Insert(i, c)),
        (any::<usize>(), ch).prop_map(|(i, c)| Mutation::Replace(i, c)),
        (any::<usize>(), any::<usize>()).prop_map(|(i, j)| Mutation::SwapLines(i, j)),
        any::<usize>().prop_map(Mutation::DuplicateLine),
        (any::<usize>(), any::<u64>()).prop_map(|(i, n)| Mutation::Grow(i, n)),
    ]
}

fn apply(text: &str, m: &Mutation) -> String {
    let chars: Vec<char> = text.chars().collect();
    let at = |i: usize| if chars.is_empty() { 0 } else { i % chars.len() };
    let mut out = chars.clone();
    match *m {
        Mutation::Delete(i) if !chars.is_empty() => {
            out.remove(at(i));
        }
        Mutation::Insert(i, c) => out.insert(at(i), c),
        Mutation::Replace(i, c) if !chars.is_empty() => out[at(i)] = c,
        Mutation::SwapLines(i, j) | Mutation::DuplicateLine(i @ j) => {
            let mut lines: Vec<&str> = text.split('\n').collect();
            let (i, j) = (i % lines.len(), j % lines.len());
            if matches!(m, Mutation::DuplicateLine(_)) {
                lines.insert(i, lines[i]);
            } else {
                lines.swap(i, j);
            }
            return lines.join("\n");
        }
        Mutation::Grow(i, n) => {
            let digits: Vec<usize> = (0..chars.len())
                .filter(|&k| chars[k].is_ascii_digit())
                .collect();
            if let Some(&k) = digits.get(i % digits.len().max(1)) {
                out.splice(k..=k, n.to_string().chars());
            }
        }
        _ => {}
    }
    out.into_iter().collect()
}

/// Parses and checks the outcome's shape, and that a problem that builds
/// is written back to a file that builds it again; panics propagate to
/// proptest. Returns whether the text built a problem.
fn check(text: &str) -> bool {
    let started = Instant::now();
    let result = parse("fuzz.toml", text);
    let elapsed = started.elapsed();
    assert!(elapsed < CASE_LIMIT, "took {elapsed:?} on:\n{text}");
    match result {
        Ok(p) => {
            let mdp = p.problem.mdp();
            assert_eq!(p.problem.theta_spec.len(), mdp.n_features());
            assert_eq!(p.problem.true_theta().unwrap().len(), mdp.n_features());
            assert!(p.problem.observed_state < mdp.n_states());
            assert!(p.problem.initial_state().is_none_or(|s| s < mdp.n_states()));
            // Every file's problem has a file, and the written one builds
            // the same problem.
            let written = super::write::to_toml(&p.problem, &p.goal_names)
                .unwrap_or_else(|e| panic!("{e}\n{text}"));
            let back = parse("written.toml", &written)
                .unwrap_or_else(|e| panic!("{e}\n{written}\nfrom\n{text}"));
            super::tests::assert_same_problem(&back.problem, &p.problem, text);
            assert_eq!(back.goal_names, p.goal_names);
            true
        }
        Err(e) => {
            let msg = e.to_string();
            assert!(msg.starts_with("fuzz.toml:"), "{msg}");
            assert!(!msg.contains('\n'), "{msg}");
            false
        }
    }
}

/// 256 cases per property, or `PROPTEST_CASES`, from a fixed seed (or
/// `PROPTEST_RNG_SEED`) so that every run fuzzes the same files and a
/// failure reproduces; failures persisted in `fuzz.proptest-regressions`.
fn config() -> ProptestConfig {
    use proptest::test_runner::RngSeed;
    let default = ProptestConfig::default();
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|c| c.parse().ok())
        .unwrap_or(256);
    ProptestConfig {
        cases,
        rng_seed: match default.rng_seed {
            RngSeed::Random => RngSeed::Fixed(0x5eed_2019),
            given => given,
        },
        ..default
    }
}

fn shipped_files() -> Vec<String> {
    let mut files: Vec<String> = PAPER_FILES.iter().map(|(_, f)| shipped(f).1).collect();
    files.push(shipped("two-vases.toml").1);
    files
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn arbitrary_text_never_panics(text in any::<String>()) {
        check(&text);
    }

    #[test]
    fn text_over_the_format_alphabet_never_panics(
        chars in proptest::collection::vec(proptest::sample::select(ALPHABET), 0..400)
    ) {
        let text: String = chars.into_iter().collect();
        check(&format!("kind = \"room\"\nhorizon = 3\nobserved = \"\"\"\n{text}\n\"\"\"\n"));
        check(&format!("kind = \"batteries\"\nhorizon = 3\nstart = \"uniform\"\nobserved = '''\n{text}\n'''\n[theta]\ntrue = {{}}\n"));
    }

    #[test]
    fn mutated_shipped_files_never_panic(
        file in 0usize..7,
        edits in proptest::collection::vec(mutation(), 1..6)
    ) {
        let files = shipped_files();
        let mut text = files[file].clone();
        for m in &edits {
            text = apply(&text, m);
        }
        check(&text);
    }
}

/// Plausible cell tokens per kind (no agent, track or basket: those are
/// placed once each by [`random_map`]).
fn tokens(kind: usize) -> &'static [&'static str] {
    match kind {
        0 | 1 => &[".", ".", ".", ".", "V", "x", "c", "0", "c0"],
        2 => &[".", ".", ".", ".", "@", "o"],
        _ => &[".", ".", ".", ".", "b", "-", "0"],
    }
}

/// A random map of a kind with one agent, one basket (apples) and a
/// four-cell track with its train (train, batteries): mostly valid layouts,
/// so the builder and the environments get exercised, not only the parser.
fn random_map(kind: usize) -> impl Strategy<Value = String> {
    (2usize..6, 2usize..6).prop_flat_map(move |(w, h)| {
        (
            proptest::collection::vec(proptest::sample::select(tokens(kind)), w * h),
            0..w * h,
            0..w * h,
            (0..w - 1, 0..h - 1, 0usize..4, 0usize..10),
        )
            .prop_map(move |(cells, agent, basket, (tx, ty, ti, n))| {
                let mut cells: Vec<String> = cells.into_iter().map(String::from).collect();
                if kind == 2 {
                    cells[basket] = format!("B{}", n % 4);
                }
                if kind == 1 || kind == 3 {
                    let ring = [
                        (tx, ty, ">"),
                        (tx + 1, ty, "v"),
                        (tx + 1, ty + 1, "<"),
                        (tx, ty + 1, "^"),
                    ];
                    for (k, &(x, y, arrow)) in ring.iter().enumerate() {
                        let train = match (k == ti, kind) {
                            (false, _) => String::new(),
                            (true, 1) => "T".to_string(),
                            (true, _) => format!("T{n}"),
                        };
                        cells[y * w + x] = format!("{train}{arrow}");
                    }
                }
                let glyph = if kind == 2 {
                    ["^", "v", ">", "<"][n % 4]
                } else {
                    "A"
                };
                cells[agent].push_str(glyph);
                cells
                    .chunks(w)
                    .map(|row| row.join(" "))
                    .collect::<Vec<_>>()
                    .join("\n")
            })
    })
}

/// Swaps the state parts of a map's tokens, keeping it close to the other.
fn perturb(map: &str, seed: u64) -> String {
    let mut x = seed | 1;
    map.chars()
        .map(|c| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            match (c, x % 4) {
                ('V', 0) => 'x',
                ('@', 0) => 'o',
                ('o', 0) => '@',
                ('b', 0) => '-',
                ('T', 0) => 't',
                _ => c,
            }
        })
        .collect()
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn random_well_formed_maps_never_panic(
        (kind, maps) in (0usize..4).prop_flat_map(|k| (Just(k), (random_map(k), random_map(k)))),
        same_layout in any::<bool>(),
        seed in any::<u64>(),
        horizon in 0usize..12,
    ) {
        let name = ["room", "train", "apples", "batteries"][kind];
        let observed = if same_layout { perturb(&maps.0, seed) } else { maps.1.clone() };
        let extra = match kind {
            2 => "capacity = 3\n",
            3 => "life = 10\n",
            _ => "",
        };
        let text = format!(
            "kind = \"{name}\"\nhorizon = {horizon}\n{extra}initial = \"\"\"\n{}\n\"\"\"\nobserved = \"\"\"\n{observed}\n\"\"\"\n[theta]\ntrue = {{}}\n",
            maps.0
        );
        check(&text);
    }
}

#[test]
fn mutations_apply() {
    assert_eq!(apply("abc", &Mutation::Delete(4)), "ac");
    assert_eq!(apply("abc", &Mutation::Insert(0, 'x')), "xabc");
    assert_eq!(apply("a\nb", &Mutation::SwapLines(0, 1)), "b\na");
    assert_eq!(apply("a\nb", &Mutation::DuplicateLine(1)), "a\nb\nb");
    assert_eq!(apply("h = 6", &Mutation::Grow(0, 123)), "h = 123");
}

/// The mutations reach the builder: many single edits still build a problem
/// (so the fuzzing covers more than the TOML parser).
#[test]
fn single_edits_often_still_build() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::{RngAlgorithm, TestRng, TestRunner};
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]);
    let mut runner = TestRunner::new_with_rng(ProptestConfig::default(), rng);
    let files = shipped_files();
    let strategy = (0usize..7, mutation());
    let (mut built, n) = (0, 400);
    for _ in 0..n {
        let (file, m) = strategy.new_tree(&mut runner).unwrap().current();
        built += usize::from(check(&apply(&files[file], &m)));
    }
    assert!(built * 5 > n, "only {built} of {n} mutated files built");
}
