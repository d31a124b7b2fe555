//! Our 8-connected path costs against the Moving AI benchmarks, which
//! nobody here wrote: for every scenario line (a sample of them on the
//! 256×256 map), the optimal length is reproduced by A* and by the distance
//! field within 1e-4. Maps and scenario files are under tests/data/movingai
//! (sources in tests/data/README.md).

use essaim::cost::octile::{OctileField, astar};
use essaim::map::{CellState, LocalMap};
use essaim::scenario::maps::parse_scen;
use essaim::scenario::{load_map_file, parse_movingai};
use std::path::Path;

fn data(p: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/movingai")
        .join(p)
}

fn known(map: &str) -> LocalMap {
    let g = load_map_file(&data(map)).unwrap();
    let dims = g.dims();
    let mut m = LocalMap::new(dims);
    for i in 0..dims.len() {
        let c = dims.cell(i);
        m.observe(
            c,
            if g.is_obstacle(c) {
                CellState::Obstacle
            } else {
                CellState::Free
            },
        );
    }
    m
}

fn check(map: &str, scen: &str, every: usize) -> usize {
    let m = known(map);
    let text = std::fs::read_to_string(data(scen)).unwrap();
    let lines = parse_scen(&text, scen).unwrap();
    let mut field = OctileField::new(m.dims());
    let mut checked = 0;
    for l in lines.iter().step_by(every) {
        assert_eq!(
            (l.width, l.height),
            (m.dims().width, m.dims().height),
            "{scen}"
        );
        let by_astar = astar(&m, l.start, l.goal)
            .unwrap_or_else(|| panic!("{scen}: no path {} -> {}", l.start, l.goal));
        assert!(
            (by_astar.value() - l.optimal).abs() < 1e-4,
            "{scen} {} -> {}: A* {} vs {}",
            l.start,
            l.goal,
            by_astar.value(),
            l.optimal
        );
        field.compute(&m, l.start);
        let by_field = field.cost(l.goal).unwrap();
        assert!(
            (by_field.value() - l.optimal).abs() < 1e-4,
            "{scen} {} -> {}: field {} vs {}",
            l.start,
            l.goal,
            by_field.value(),
            l.optimal
        );
        checked += 1;
    }
    checked
}

#[test]
fn arena() {
    assert_eq!(check("arena.map", "arena.map.scen", 1), 160);
}

#[test]
fn den201d() {
    assert_eq!(check("den201d.map", "den201d.map.scen", 1), 100);
}

#[test]
fn random_32_32_10() {
    assert_eq!(
        check("random-32-32-10.map", "random-32-32-10-random-1.scen", 1),
        461
    );
}

#[test]
fn maze_32_32_4() {
    assert_eq!(check("maze-32-32-4.map", "maze-32-32-4.scen", 1), 200);
}

#[test]
fn berlin_1_256_sampled() {
    // 1010 lines; every 4th keeps the test quick on CI.
    assert_eq!(check("Berlin_1_256.map", "Berlin_1_256.scen", 4), 253);
}

#[test]
fn crlf_and_lf_maps_parse_the_same() {
    let crlf = std::fs::read_to_string(data("Berlin_1_256.map")).unwrap();
    assert!(crlf.contains("\r\n"));
    let lf = crlf.replace("\r\n", "\n");
    assert_eq!(
        parse_movingai(&crlf, "crlf").unwrap(),
        parse_movingai(&lf, "lf").unwrap()
    );
}
