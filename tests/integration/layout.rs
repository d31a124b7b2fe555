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

/// Every `crate::NAME` a module's code (not its comments) names, with the
/// line it is on.
fn crate_paths(dir_or_file: &Path) -> Vec<(String, String)> {
    let mut files = Vec::new();
    if dir_or_file.is_dir() {
        rust_files(dir_or_file, &mut files);
    } else {
        files.push(dir_or_file.to_path_buf());
    }
    files.sort();
    let mut out = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).expect("read");
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            let mut rest = code;
            while let Some(k) = rest.find("crate::") {
                let name: String = rest[k + 7..]
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                out.push((name, format!("{}:{}: {}", f.display(), n + 1, line.trim())));
                rest = &rest[k + 7..];
            }
        }
    }
    out
}

/// The module `name` as a directory or a file under `src/`.
fn module(name: &str) -> PathBuf {
    let dir = src().join(name);
    if dir.is_dir() {
        dir
    } else {
        src().join(format!("{name}.rs"))
    }
}

fn assert_imports_only(name: &str, allowed: &[&str], why: &str) {
    let bad: Vec<String> = crate_paths(&module(name))
        .into_iter()
        .filter(|(m, _)| m != name && !allowed.contains(&m.as_str()))
        .map(|(_, at)| at)
        .collect();
    assert!(bad.is_empty(), "{why}:\n{}", bad.join("\n"));
}

fn assert_imports_none(name: &str, forbidden: &[&str], why: &str) {
    let bad: Vec<String> = crate_paths(&module(name))
        .into_iter()
        .filter(|(m, _)| forbidden.contains(&m.as_str()))
        .map(|(_, at)| at)
        .collect();
    assert!(bad.is_empty(), "{why}:\n{}", bad.join("\n"));
}

#[test]
fn the_map_knows_only_the_lattice_geometry() {
    assert_imports_only(
        "map",
        &["geom", "ids"],
        "map may import only geom: it must not know about robots or the radio",
    );
}

#[test]
fn the_radio_protocols_see_neither_the_world_nor_the_pilots() {
    assert_imports_none(
        "net",
        &["pilot", "world", "engine", "simulation"],
        "net holds messages and protocols, which run inside a pilot: the channel's physics lives in world::channel",
    );
}

/// The modules a run is made of; the outer ones (`report`, `picture`,
/// `experiment`, `sweep`, `viewer`, `ui`, `serve`) are built on them.
const CORE: &[&str] = &[
    "body",
    "cost",
    "engine",
    "geom",
    "ids",
    "map",
    "metrics",
    "net",
    "pilot",
    "scenario",
    "simulation",
    "strategy",
    "trace",
    "trail",
    "world",
];

#[test]
fn the_core_never_imports_the_tools_built_on_it() {
    for m in CORE {
        assert_imports_none(
            m,
            &[
                "report",
                "picture",
                "experiment",
                "sweep",
                "viewer",
                "ui",
                "serve",
            ],
            &format!(
                "{m} is core: reports, pictures, experiments, sweeps and servers are built on it, not the other way round"
            ),
        );
    }
}

#[test]
fn a_scenario_never_runs_a_simulation() {
    // It may name the engine's settings (`Schedule`), never its machinery.
    assert_imports_none(
        "scenario",
        &["simulation"],
        "scenario reads and checks files; running them is the simulation's job",
    );
    let mut files = Vec::new();
    rust_files(&module("scenario"), &mut files);
    for f in files {
        let text = std::fs::read_to_string(&f).expect("read");
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            assert!(
                !code.contains("Simulation")
                    && !code.contains("Engine")
                    && !code.contains(".run()"),
                "{}:{}: scenario may not run anything: {}",
                f.display(),
                n + 1,
                line.trim()
            );
        }
    }
}

#[test]
fn assets_are_not_in_the_source_tree() {
    let mut stray = Vec::new();
    let mut stack = vec![src()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).expect("read") {
            let p = e.expect("entry").path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_none_or(|x| x != "rs") {
                stray.push(p.display().to_string());
            }
        }
    }
    assert!(
        stray.is_empty(),
        "fonts, pages and other assets belong in assets/:\n{}",
        stray.join("\n")
    );
}

/// The Markdown files a reader follows from the README.
fn doc_files() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![
        root.join("README.md"),
        root.join("ARCHITECTURE.md"),
        root.join("CHANGELOG.md"),
    ];
    let mut stack = vec![root.join("docs")];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).expect("read docs") {
            let p = e.expect("entry").path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "md") {
                files.push(p);
            }
        }
    }
    files.sort();
    files
}

#[test]
fn every_relative_link_in_the_docs_resolves() {
    let mut broken = Vec::new();
    for f in doc_files() {
        let text = std::fs::read_to_string(&f).expect("read");
        let mut rest = text.as_str();
        while let Some(k) = rest.find("](") {
            rest = &rest[k + 2..];
            let Some(end) = rest.find(')') else { break };
            let target = &rest[..end];
            rest = &rest[end..];
            if target.contains("://") || target.starts_with('#') || target.starts_with("mailto:") {
                continue;
            }
            let path = target.split('#').next().unwrap_or("");
            if path.is_empty() {
                continue;
            }
            let full = f.parent().expect("a folder").join(path);
            if !full.exists() {
                broken.push(format!("{}: {target}", f.display()));
            }
        }
    }
    assert!(
        broken.is_empty(),
        "links to nothing:\n{}",
        broken.join("\n")
    );
}

#[test]
fn every_guide_page_is_reachable_from_the_readme() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).expect("read");
    let index = std::fs::read_to_string(root.join("docs/guide/README.md")).expect("read");
    assert!(readme.contains("docs/guide/README.md"));
    for e in std::fs::read_dir(root.join("docs/guide")).expect("read") {
        let name = e.expect("entry").file_name().into_string().expect("utf-8");
        if name.ends_with(".md") && name != "README.md" {
            assert!(
                index.contains(&format!("]({name})")),
                "docs/guide/README.md does not link {name}"
            );
        }
    }
    assert!(
        readme.lines().count() <= 250,
        "the README is a landing page: the guide is in docs/"
    );
}
