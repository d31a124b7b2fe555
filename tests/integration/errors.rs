//! Bad input gets a clear error that says where and what, never a panic.
//! The messages are snapshots: changing one is a visible decision.

use crate::common;

use essaim::Scenario;
use std::path::Path;

fn file_error(path: &str) -> String {
    // Relative paths, so that the messages are the same on every machine
    // (cargo runs tests from the package root).
    Scenario::from_file(path).unwrap_err().to_string()
}

fn ron_error(text: &str) -> String {
    Scenario::from_ron(text, "test.ron", Path::new("."))
        .unwrap_err()
        .to_string()
}

fn movingai_error(text: &str) -> String {
    essaim::scenario::maps::parse_movingai(text, "test.map")
        .unwrap_err()
        .to_string()
}

fn inline(rows: &[&str], robots: &str) -> String {
    format!("Scenario(map: Inline({rows:?}), robots: {robots})")
}

#[test]
fn error_messages() {
    let room = ["#####", "#...#", "#...#", "#####"];
    let cases: Vec<(&str, String)> = vec![
        (
            "syntax: wrong type, with line and column",
            file_error("tests/data/bad/syntax.ron"),
        ),
        (
            "syntax: misspelt field",
            file_error("tests/data/bad/unknown_field.ron"),
        ),
        (
            "missing scenario file",
            file_error("tests/data/bad/nope.ron"),
        ),
        (
            "missing map file",
            file_error("tests/data/bad/missing_map.ron"),
        ),
        (
            "ragged ASCII map file (CRLF)",
            file_error("tests/data/bad/ragged_ref.ron"),
        ),
        (
            "Moving AI map: bad character",
            Scenario::from_map_file("tests/data/bad/badchar.map", 1, None)
                .unwrap_err()
                .to_string(),
        ),
        (
            "Moving AI map: fewer rows than the header",
            Scenario::from_map_file("tests/data/bad/short.map", 1, None)
                .unwrap_err()
                .to_string(),
        ),
        (
            "Moving AI map: absurd header",
            Scenario::from_map_file("tests/data/bad/huge.map", 1, None)
                .unwrap_err()
                .to_string(),
        ),
        (
            "robot on an obstacle",
            ron_error(&inline(&room, "At([(1, 1), (0, 0)])")),
        ),
        (
            "robot outside the map",
            ron_error(&inline(&room, "At([(1, 1), (9, 2)])")),
        ),
        (
            "two robots on one cell",
            ron_error(&inline(&room, "At([(1, 1), (2, 1), (1, 1)])")),
        ),
        (
            "no free cell",
            ron_error(&inline(&["###", "###"], "At([(1, 1)])")),
        ),
        (
            "robots walled off from each other",
            ron_error(&inline(
                &["#####", "#.#.#", "#####"],
                "At([(1, 1), (3, 1)])",
            )),
        ),
        (
            "more robots than cells",
            ron_error(&inline(&room, "Around(count: 7, start: (1, 1))")),
        ),
        (
            "start on an obstacle",
            ron_error(&inline(&room, "Around(count: 2, start: (0, 1))")),
        ),
        (
            "bad inline row",
            ron_error(&inline(&["#####", "#.x.#", "#####"], "At([(1, 1)])")),
        ),
        (
            "unknown strategy",
            ron_error(&format!(
                "Scenario(map: Inline({room:?}), robots: At([(1, 1)]), strategy: \"nearst\")"
            )),
        ),
        (
            "sensor too short",
            ron_error(&format!(
                "Scenario(map: Inline({room:?}), robots: At([(1, 1)]), sensor: (radius: 0.5))"
            )),
        ),
        (
            "isolation backoff of 0",
            ron_error(&format!(
                "Scenario(map: Inline({room:?}), robots: At([(1, 1)]), isolation: (ticks: 5, backoff: 0))"
            )),
        ),
        (
            "unknown protocol parameter",
            ron_error(&format!(
                "Scenario(map: Inline({room:?}), robots: At([(1, 1)]), comm: (protocol: nack(histroy: 5)))"
            )),
        ),
        // Hostile numbers, each of which could abort, hang or allocate by
        // the number: refused at load time, as `validate` says.
        (
            "a step price the wavefront cannot hold",
            ron_error(&format!(
                "Scenario(map: Inline({room:?}), robots: At([(1, 1)]), costs: (step: 4294967295, frontier_step: 1))"
            )),
        ),
        (
            "a sensor radius beyond the map",
            ron_error(&format!(
                "Scenario(map: Inline({room:?}), robots: At([(1, 1)]), sensor: (radius: 1e9))"
            )),
        ),
        (
            "a sensor radius beyond what sensing can afford",
            ron_error(&format!(
                "Scenario(map: Inline({:?}), robots: At([(1, 1)]), sensor: (radius: 280.0))",
                [
                    "#".repeat(302),
                    format!("#{}#", ".".repeat(300)),
                    "#".repeat(302)
                ]
            )),
        ),
        (
            "a map-sharing radius beyond the map",
            ron_error(&format!(
                "Scenario(map: Inline({room:?}), robots: At([(1, 1)]), comm: (protocol: radius(radius: 4294967295)))"
            )),
        ),
        // Accepted without a word before, although a sibling check existed.
        (
            "a blackout that ends before it starts",
            ron_error(&format!(
                "Scenario(map: Inline({room:?}), robots: At([(1, 1)]), comm: (blackouts: [Robot(robot: 0, from: 50, to: 10)]))"
            )),
        ),
        (
            "a blackout for a robot that does not exist",
            ron_error(&format!(
                "Scenario(map: Inline({room:?}), robots: At([(1, 1)]), comm: (blackouts: [Robot(robot: 3, from: 0, to: 10)]))"
            )),
        ),
        (
            "a reversed blackout rectangle",
            ron_error(&format!(
                "Scenario(map: Inline({room:?}), robots: At([(1, 1)]), comm: (blackouts: [Area(rect: (3, 2, 1, 1), from: 0, to: 10)]))"
            )),
        ),
        (
            "a protocol period of 0",
            ron_error(&format!(
                "Scenario(map: Inline({room:?}), robots: At([(1, 1)]), comm: (protocol: full(period: 0), settle_ticks: 10))"
            )),
        ),
        (
            "an action buffer of 0",
            ron_error(&format!(
                "Scenario(map: Inline({room:?}), robots: At([(1, 1)]), comm: (protocol: buffer(k: 0)))"
            )),
        ),
        (
            "a nack timeout of 0",
            ron_error(&format!(
                "Scenario(map: Inline({room:?}), robots: At([(1, 1)]), comm: (protocol: nack(timeout: 0), settle_ticks: 10))"
            )),
        ),
        (
            "a latency longer than the run",
            ron_error(&format!(
                "Scenario(map: Inline({room:?}), robots: At([(1, 1)]), comm: (latency: 18446744073709551615))"
            )),
        ),
        (
            "a diagonal step of 0 ticks",
            ron_error(&format!(
                "Scenario(map: Inline({room:?}), robots: At([(1, 1)]), body: (diagonal_ticks: Some(0)))"
            )),
        ),
        (
            "a move order of 0 cells",
            ron_error(&format!(
                "Scenario(map: Inline({room:?}), robots: At([(1, 1)]), planner: (max_move: Some(0)))"
            )),
        ),
        (
            "unknown cells as targets without optimistic planning",
            ron_error(&format!(
                "Scenario(map: Inline({room:?}), robots: At([(1, 1)]), targets: unknown)"
            )),
        ),
        (
            "unknown cells as targets with diagonal steps",
            ron_error(&format!(
                "Scenario(map: Inline({room:?}), robots: At([(1, 1)]), targets: unknown, movement: eight, planner: (unknown_cost: Some(1)))"
            )),
        ),
        (
            "a misreading probability above 1",
            ron_error(&format!(
                "Scenario(map: Inline({room:?}), robots: At([(1, 1)]), sensor: (noise: (false_free: 1.5)))"
            )),
        ),
        // Misspelt fields inside a variant's parentheses.
        (
            "a misspelt occupancy setting",
            ron_error(&format!(
                "Scenario(map: Inline({room:?}), robots: At([(1, 1)]), mapping: occupancy(margni: 2))"
            )),
        ),
        (
            "a misspelt rays setting",
            ron_error(&format!(
                "Scenario(map: Inline({room:?}), robots: At([(1, 1)]), sensor: (model: rays(count: 4, range: 2, rnage: 3)))"
            )),
        ),
        (
            "an unknown square setting",
            ron_error(&format!(
                "Scenario(map: Inline({room:?}), robots: At([(1, 1)]), sensor: (model: square(half: 1, radius: 3)))"
            )),
        ),
        (
            "an unknown field of Around",
            ron_error(&format!(
                "Scenario(map: Inline({room:?}), robots: Around(count: 1, start: (1, 1), spread: 2))"
            )),
        ),
        // Moving AI headers a hostile file might carry.
        (
            "Moving AI map: a second height",
            movingai_error("type octile\nheight 2\nheight 3\nwidth 2\nmap\n..\n..\n"),
        ),
        (
            "Moving AI map: extra words on a header line",
            movingai_error("type octile\nheight 2 7\nwidth 2\nmap\n..\n..\n"),
        ),
        (
            "Moving AI map: a long garbage first line is quoted short",
            movingai_error(&format!("{}\n", "x".repeat(2000))),
        ),
    ];
    let body: String = cases
        .iter()
        .map(|(what, msg)| format!("{what}:\n    {msg}\n"))
        .collect();
    common::snapshots().bind(|| insta::assert_snapshot!("error_messages", body));
}

#[test]
fn an_empty_or_garbage_file_is_an_error_not_a_panic() {
    for text in [
        "",
        "\u{0}\u{1}\u{2}",
        "Scenario(",
        "Scenario(map: Inline([]), robots: At([]))",
        "[1, 2, 3]",
    ] {
        assert!(
            Scenario::from_ron(text, "junk", Path::new(".")).is_err(),
            "{text:?}"
        );
    }
}

#[test]
fn files_that_never_end_or_fill_the_memory_are_refused_before_reading() {
    use essaim::scenario::maps::load_map_file;
    let dir = std::env::temp_dir().join(format!("essaim-errors-big-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Sparse: no disk is used, yet it is larger than any map is read.
    let big = dir.join("big.map");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(essaim::scenario::MAX_FILE_BYTES + 1)
        .unwrap();
    let e = load_map_file(&big).unwrap_err().to_string();
    assert!(
        e.contains("a scenario or map file is at most 256 MiB"),
        "{e}"
    );
    let e = Scenario::from_file(&big).unwrap_err().to_string();
    assert!(e.contains("at most 256 MiB"), "{e}");
    if Path::new("/dev/zero").exists() {
        for f in ["/dev/zero", "/dev/null"] {
            let e = load_map_file(Path::new(f)).unwrap_err().to_string();
            assert!(e.contains("not a regular file"), "{e}");
        }
        // An image that is a device, behind a link: refused before decoding.
        #[cfg(unix)]
        {
            let png = dir.join("zero.png");
            std::os::unix::fs::symlink("/dev/zero", &png).unwrap();
            let e = load_map_file(&png).unwrap_err().to_string();
            assert!(e.contains("not a regular file"), "{e}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
