//! The suites' structure, held true by a test: no suite imports another (what they share is in
//! `catalogue`), and the driver (`reproduce`) names no suite, so that adding a suite is its file
//! and one line in the `suites!` list; and `docs/ARCHITECTURE.md` maps every crate, briefly.

use std::path::{Path, PathBuf};

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// The suites' module names, from the `suites!` list of `suites/mod.rs`.
fn suites() -> Vec<String> {
    let text = std::fs::read_to_string(src().join("suites/mod.rs")).unwrap();
    let list = text.split("suites! {").nth(1).unwrap();
    let list = &list[..list.find('}').unwrap()];
    list.split(',')
        .filter_map(|entry| entry.trim().split_once("::"))
        .map(|(module, _)| module.to_owned())
        .collect()
}

/// Every `super::NAME` and `suites::NAME` path of `text` whose NAME is a suite's.
fn suite_paths(text: &str, suites: &[String]) -> Vec<String> {
    let mut found = Vec::new();
    for prefix in ["super::", "suites::"] {
        for (i, _) in text.match_indices(prefix) {
            let rest = &text[i + prefix.len()..];
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if suites.contains(&name) {
                found.push(format!("{prefix}{name}"));
            }
        }
    }
    found
}

/// The Rust files below `dir`.
fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(files(&p));
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
    out
}

#[test]
fn no_suite_imports_another() {
    let suites = suites();
    assert!(suites.len() >= 8, "{suites:?}");
    let dir = src().join("suites");
    for file in files(&dir) {
        let rel = file.strip_prefix(&dir).unwrap();
        let own = rel
            .iter()
            .next()
            .unwrap()
            .to_string_lossy()
            .trim_end_matches(".rs")
            .to_owned();
        if own == "mod" {
            continue;
        }
        let text = std::fs::read_to_string(&file).unwrap();
        let others: Vec<String> = suite_paths(&text, &suites)
            .into_iter()
            .filter(|p| !p.ends_with(&format!("::{own}")))
            .collect();
        assert!(
            others.is_empty(),
            "{}: imports another suite ({others:?}); share it through `catalogue`",
            rel.display()
        );
    }
}

#[test]
fn the_driver_names_no_suite() {
    let suites = suites();
    for file in ["reproduce.rs", "report.rs", "study.rs", "curves.rs"] {
        let text = std::fs::read_to_string(src().join(file)).unwrap();
        let named = suite_paths(&text, &suites);
        assert!(named.is_empty(), "{file} names a suite: {named:?}");
    }
}

#[test]
fn the_check_finds_what_it_looks_for() {
    let suites = vec!["held_out".to_owned(), "robustness".to_owned()];
    let text = "use super::robustness::LONG;\nuse crate::suites::held_out;\nuse super::{Context};";
    assert_eq!(
        suite_paths(text, &suites),
        ["super::robustness", "suites::held_out"]
    );
}

#[test]
fn the_architecture_map_has_a_section_for_every_crate() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let doc = std::fs::read_to_string(root.join("docs/ARCHITECTURE.md")).unwrap();
    assert!(
        doc.len() <= 13_000,
        "ARCHITECTURE.md is {} bytes",
        doc.len()
    );
    for e in std::fs::read_dir(root.join("crates")).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(
            doc.contains(&format!("### `crates/{name}`")),
            "ARCHITECTURE.md has no section for crates/{name}"
        );
    }
}
