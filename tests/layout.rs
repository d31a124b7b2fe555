//! The layout rules that keep the swarm decentralised and the rooms small,
//! checked on the source tree itself so that a change that breaks them
//! fails here rather than in review.

use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("read src") {
        let p = entry.expect("dir entry").path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// Lines before the file's `#[cfg(test)]` (all of them if it has none).
fn lines_before_tests(text: &str) -> usize {
    text.lines()
        .position(|l| l.trim_start().starts_with("#[cfg(test)]"))
        .unwrap_or_else(|| text.lines().count())
}

#[test]
fn pilots_and_strategies_never_name_the_world_or_the_engine() {
    let mut files = Vec::new();
    rust_files(&src().join("pilot"), &mut files);
    rust_files(&src().join("strategy"), &mut files);
    assert!(files.len() > 10, "found {files:?}");
    let mut offenders = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).expect("read");
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            if code.contains("world::") || code.contains("engine::") {
                offenders.push(format!("{}:{}: {}", f.display(), n + 1, line.trim()));
            }
        }
    }
    assert!(
        offenders.is_empty(),
        "a pilot or a strategy must see only its body, its map and its messages:\n{}",
        offenders.join("\n")
    );
}

#[test]
fn no_source_file_has_more_than_800_lines_before_its_tests() {
    let mut files = Vec::new();
    rust_files(&src(), &mut files);
    files.sort();
    let long: Vec<String> = files
        .iter()
        .filter_map(|f| {
            let n = lines_before_tests(&std::fs::read_to_string(f).expect("read"));
            (n > 800).then(|| format!("{}: {n} lines", f.display()))
        })
        .collect();
    assert!(
        long.is_empty(),
        "split these along their responsibilities:\n{}",
        long.join("\n")
    );
}

#[test]
fn main_only_parses_and_dispatches() {
    let text = std::fs::read_to_string(src().join("main.rs")).expect("read main.rs");
    let n = text.lines().count();
    assert!(
        n <= 200,
        "src/main.rs has {n} lines; a command's code goes in src/cli/commands/"
    );
}

#[test]
fn every_source_file_opens_with_a_doc_comment() {
    let mut files = Vec::new();
    rust_files(&src(), &mut files);
    files.sort();
    let bare: Vec<String> = files
        .iter()
        .filter(|f| {
            let text = std::fs::read_to_string(f).expect("read");
            !text.trim_start().starts_with("//!")
        })
        .map(|f| f.display().to_string())
        .collect();
    assert!(
        bare.is_empty(),
        "say what these own and may not touch:\n{}",
        bare.join("\n")
    );
}
