//! The layers the architecture promises, checked on the sources as the
//! compiler reads them (`syn` parses every file; `#[cfg(test)]` items
//! aside): the numerical core (`rlsp-core`) uses no environment, problem
//! file, TOML, serde or experiment crate, neither it nor the library
//! depends on the lab or the figures, and no two modules of either crate
//! import each other in a circle.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use syn::visit::{self, Visit};

/// Every `.rs` file under `dir`.
fn sources(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            out.extend(sources(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
    out
}

/// Whether `attrs` hold `#[cfg(test)]`.
fn is_test(attrs: &[syn::Attribute]) -> bool {
    attrs.iter().any(|a| {
        a.path().is_ident("cfg") && a.parse_args::<syn::Ident>().is_ok_and(|i| i == "test")
    })
}

/// Every path a file names outside its tests: `use` trees flattened to
/// each name they bring in, and the paths of expressions, types and
/// macros, as lists of segments.
#[derive(Default)]
struct Paths(Vec<Vec<String>>);

impl Paths {
    fn of(file: &Path) -> Self {
        let text = std::fs::read_to_string(file).unwrap();
        Self::of_text(&text).unwrap_or_else(|e| panic!("{}: {e}", file.display()))
    }

    fn of_text(text: &str) -> syn::Result<Self> {
        let ast = syn::parse_file(text)?;
        let mut paths = Paths::default();
        if !is_test(&ast.attrs) {
            paths.visit_file(&ast);
        }
        Ok(paths)
    }

    fn use_tree(&mut self, prefix: &mut Vec<String>, tree: &syn::UseTree) {
        match tree {
            syn::UseTree::Path(p) => {
                prefix.push(p.ident.to_string());
                self.use_tree(prefix, &p.tree);
                prefix.pop();
            }
            syn::UseTree::Name(n) => self.push_with(prefix, &n.ident),
            syn::UseTree::Rename(r) => self.push_with(prefix, &r.ident),
            syn::UseTree::Glob(_) => self.0.push(prefix.clone()),
            syn::UseTree::Group(g) => g.items.iter().for_each(|t| self.use_tree(prefix, t)),
        }
    }

    fn push_with(&mut self, prefix: &[String], last: &syn::Ident) {
        let mut path = prefix.to_vec();
        path.push(last.to_string());
        self.0.push(path);
    }
}

impl<'ast> Visit<'ast> for Paths {
    fn visit_item(&mut self, item: &'ast syn::Item) {
        let attrs = match item {
            syn::Item::Mod(m) => &m.attrs,
            syn::Item::Fn(f) => &f.attrs,
            syn::Item::Impl(i) => &i.attrs,
            syn::Item::Use(u) => &u.attrs,
            _ => return visit::visit_item(self, item),
        };
        if !is_test(attrs) {
            visit::visit_item(self, item);
        }
    }

    fn visit_item_use(&mut self, item: &'ast syn::ItemUse) {
        self.use_tree(&mut Vec::new(), &item.tree);
    }

    fn visit_macro(&mut self, mac: &'ast syn::Macro) {
        // A macro's arguments are tokens, not parsed paths: every
        // `a::b` among them (`format!("{}", crate::Opt::Prior)`).
        fn scan(tokens: proc_macro2::TokenStream, out: &mut Vec<Vec<String>>) {
            let trees: Vec<_> = tokens.into_iter().collect();
            for (i, tree) in trees.iter().enumerate() {
                use proc_macro2::TokenTree::{Group, Ident, Punct};
                match (tree, trees.get(i + 1), trees.get(i + 2), trees.get(i + 3)) {
                    (Ident(a), Some(Punct(p)), Some(Punct(q)), Some(Ident(b)))
                        if p.as_char() == ':' && q.as_char() == ':' =>
                    {
                        out.push(vec![a.to_string(), b.to_string()]);
                    }
                    (Group(g), ..) => scan(g.stream(), out),
                    _ => {}
                }
            }
        }
        scan(mac.tokens.clone(), &mut self.0);
        visit::visit_macro(self, mac);
    }

    fn visit_path(&mut self, path: &'ast syn::Path) {
        self.0
            .push(path.segments.iter().map(|s| s.ident.to_string()).collect());
        visit::visit_path(self, path);
    }
}

/// Module -> the modules of the same crate it names (`crate::x`).
fn imports(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for file in sources(src) {
        let rel = file.strip_prefix(src).unwrap();
        let top = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy();
        let module = top.trim_end_matches(".rs").to_string();
        if module == "lib" || rel.ends_with("tests.rs") {
            continue;
        }
        let entry = graph.entry(module.clone()).or_default();
        for path in Paths::of(&file).0 {
            if let [first, name, ..] = path.as_slice() {
                if first == "crate" && *name != module {
                    entry.insert(name.clone());
                }
            }
        }
    }
    graph
}

/// A circle in `graph`, if there is one.
fn circle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        graph: &BTreeMap<String, BTreeSet<String>>,
        node: &str,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(i) = path.iter().position(|p| p == node) {
            let mut c = path[i..].to_vec();
            c.push(node.to_string());
            return Some(c);
        }
        if !done.insert(node.to_string()) {
            return None;
        }
        path.push(node.to_string());
        for next in graph.get(node).into_iter().flatten() {
            if let Some(c) = visit(graph, next, path, done) {
                return Some(c);
            }
        }
        path.pop();
        None
    }
    let mut done = BTreeSet::new();
    graph
        .keys()
        .find_map(|k| visit(graph, k, &mut Vec::new(), &mut done))
}

fn crate_dir(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(name)
}

/// The names of a crate's `[dependencies]`, from its manifest.
fn dependencies(name: &str) -> BTreeSet<String> {
    let text = std::fs::read_to_string(crate_dir(name).join("Cargo.toml")).unwrap();
    let manifest: toml::Table = text.parse().unwrap();
    manifest["dependencies"]
        .as_table()
        .unwrap()
        .keys()
        .cloned()
        .collect()
}

#[test]
fn no_module_imports_another_in_a_circle() {
    for krate in ["rlsp-core", "rlsp"] {
        let graph = imports(&crate_dir(krate).join("src"));
        assert!(graph.len() > 5, "{krate}: read {} modules", graph.len());
        let edges: usize = graph.values().map(BTreeSet::len).sum();
        assert!(edges > 10, "{krate}: found {edges} imports");
        if let Some(c) = circle(&graph) {
            panic!("{krate}: {}", c.join(" -> "));
        }
    }
}

#[test]
fn the_core_knows_nothing_of_environments_files_or_experiments() {
    let core = dependencies("rlsp-core");
    assert!(core.contains("rayon"), "read the manifest: {core:?}");
    let lab = ["rlsp-lab", "rlsp-figures", "plotters", "clap"];
    for banned in ["toml", "serde", "rlsp"].iter().chain(&lab) {
        assert!(!core.contains(*banned), "rlsp-core depends on {banned}");
    }
    let library = dependencies("rlsp");
    for banned in lab {
        assert!(!library.contains(banned), "rlsp depends on {banned}");
    }
    let mut read = 0;
    for file in sources(&crate_dir("rlsp-core").join("src")) {
        for path in Paths::of(&file).0 {
            read += 1;
            let banned = match path.as_slice() {
                [c, ..]
                    if ["toml", "serde", "rlsp", "rlsp_lab", "rlsp_figures"]
                        .contains(&c.as_str()) =>
                {
                    true
                }
                [c, m, ..] if c == "crate" => {
                    ["envs", "problem_file", "problems", "experiments", "theta"]
                        .contains(&m.as_str())
                }
                _ => false,
            };
            assert!(!banned, "{} uses {}", file.display(), path.join("::"));
        }
    }
    assert!(read > 1000, "read {read} paths");
}

#[test]
fn the_reader_sees_uses_paths_and_macros_but_not_tests_or_comments() {
    let text = r#"
        // use toml::Value;
        use crate::{mdp::{TabularMdp, rows}, planning as p};
        fn f() -> serde::Value { toml::toml!(x) }
        fn g() -> String { format!("{}", crate::option::Opt::Prior) }
        #[cfg(test)]
        mod tests { use crate::envs::Room; }
    "#;
    let paths: Vec<String> = Paths::of_text(text)
        .unwrap()
        .0
        .iter()
        .map(|p| p.join("::"))
        .collect();
    for seen in [
        "crate::mdp::TabularMdp",
        "crate::mdp::rows",
        "crate::planning",
        "serde::Value",
        "toml::toml",
        "crate::option",
    ] {
        assert!(paths.iter().any(|p| p == seen), "{seen} in {paths:?}");
    }
    assert!(!paths.iter().any(|p| p.contains("envs")), "{paths:?}");
    let graph = BTreeMap::from([
        ("a".to_string(), BTreeSet::from(["b".to_string()])),
        ("b".to_string(), BTreeSet::from(["a".to_string()])),
    ]);
    assert_eq!(circle(&graph).unwrap(), ["a", "b", "a"]);
}

/// The text of a `///` line.
fn doc(attr: &syn::Attribute) -> Option<String> {
    match &attr.meta {
        syn::Meta::NameValue(nv) if nv.path.is_ident("doc") => match &nv.value {
            syn::Expr::Lit(syn::ExprLit {
                lit: syn::Lit::Str(s),
                ..
            }) => Some(s.value()),
            _ => None,
        },
        _ => None,
    }
}

/// The variants of enum `name` in `file`, each with its docs and its
/// fields' docs.
fn variants(file: &Path, name: &str) -> Vec<(String, String)> {
    let ast = syn::parse_file(&std::fs::read_to_string(file).unwrap()).unwrap();
    let found = ast.items.iter().find_map(|item| match item {
        syn::Item::Enum(e) if e.ident == name => Some(e),
        _ => None,
    });
    let Some(found) = found else {
        panic!("no enum {name} in {}", file.display())
    };
    found
        .variants
        .iter()
        .map(|v| {
            let docs: Vec<String> = v
                .attrs
                .iter()
                .chain(v.fields.iter().flat_map(|f| &f.attrs))
                .filter_map(doc)
                .collect();
            (v.ident.to_string(), docs.join(" "))
        })
        .collect()
}

/// The word of the library's world (problem names, environments, files,
/// written theta) that a variant's name or docs use, if any.
fn library_word(name: &str, docs: &str) -> Option<&'static str> {
    let in_name = ["Problem", "Spec", "Env", "File", "TrueReward"];
    let in_docs = [
        "problem",
        "specification",
        "environment",
        "file",
        "written theta",
        "true reward",
    ];
    let docs = docs.to_lowercase();
    in_name
        .into_iter()
        .find(|w| name.contains(w))
        .or_else(|| in_docs.into_iter().find(|w| docs.contains(w)))
}

#[test]
fn the_core_error_holds_only_numerical_and_input_errors() {
    let core = variants(&crate_dir("rlsp-core").join("src/error.rs"), "CoreError");
    assert!(core.len() > 10, "read {} variants", core.len());
    for (name, docs) in &core {
        if let Some(word) = library_word(name, docs) {
            panic!("CoreError::{name} is about the library's world ({word:?}): {docs}");
        }
    }
    // Each of the library's own variants would be caught there.
    let library = variants(&crate_dir("rlsp").join("src/error.rs"), "RlspError");
    assert!(library.len() > 3, "read {} variants", library.len());
    for (name, docs) in library.iter().filter(|(n, _)| n != "Core") {
        assert!(
            library_word(name, docs).is_some(),
            "RlspError::{name}: {docs}"
        );
        assert!(!core.iter().any(|(n, _)| n == name), "{name} in both");
    }
}
