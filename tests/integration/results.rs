//! The measured tables of `docs/results/` that are cheap to compute (a few
//! seconds each), computed again: each must equal its insta snapshot and
//! appear, number for number, in the committed page. A change that moves a
//! figure fails here; regenerate the page with the command at its top
//! (`cargo run --release --example results -- PAGE --out docs/results/PAGE.md`)
//! and review the snapshot.

use crate::common;

#[path = "../../examples/results/tables.rs"]
#[allow(dead_code)]
mod tables;

/// The pages pinned here; the others take minutes to hours.
const PINNED: &[&str] = &[
    "strategies",
    "protocols",
    "isolation",
    "sensing",
    "bodies",
    "peers",
];

#[test]
fn cheap_result_pages_are_as_committed() {
    let inputs = tables::Inputs {
        from: Vec::new(),
        scale: tables::scale::Options::default(),
    };
    for name in PINNED {
        let page = tables::PAGES
            .iter()
            .find(|p| p.name == *name)
            .expect("a page of the generator");
        let body = (page.make)(&inputs).expect("the shipped scenarios run");
        common::snapshots().bind(|| insta::assert_snapshot!(format!("results_{name}"), body));
        let path = common::root()
            .join("docs/results")
            .join(format!("{name}.md"));
        let committed = std::fs::read_to_string(&path).expect("the page is committed");
        assert!(
            committed.contains(&body),
            "{} no longer shows what `cargo run --release --example results -- {name}` measures; regenerate it",
            path.display()
        );
    }
}

#[test]
fn every_page_of_the_generator_is_committed() {
    for page in tables::PAGES {
        let path = common::root()
            .join("docs/results")
            .join(format!("{}.md", page.name));
        let text =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(
            text.contains(&format!(
                "cargo run --release --example results -- {}",
                page.name
            )),
            "{} must open with the command that writes it",
            path.display()
        );
    }
}
