//! Map importers on real public maps (copied under tests/data; sources in
//! tests/data/README.md). The expected sizes and free-cell counts were
//! computed independently (a short Python reading of the PGM bytes with the
//! map_server rule: occupancy (255 - v) / 255 > occupied_thresh is an
//! obstacle, < free_thresh free, unknown otherwise; unknown counted as
//! obstacle; a downsampled cell is an obstacle if any pixel in it is).

use essaim::scenario::{ImportOptions, UnknownPixels, load_map_file, maps};
use essaim::{Scenario, Simulation};
use std::path::Path;

fn data(p: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(p)
}

fn opts(cell_size: u32) -> ImportOptions {
    ImportOptions {
        cell_size,
        ..Default::default()
    }
}

#[test]
fn ros_maps_match_an_independent_reading() {
    for (file, k, w, h, free) in [
        ("ros/lse_arena/lse_arena.yaml", 1, 80, 60, 4455),
        ("ros/turtlebot3_world/map.yaml", 1, 384, 384, 7939),
        ("ros/turtlebot3_world/map.yaml", 4, 96, 96, 417),
        (
            "ros/willow_garage/willow-2010-02-18-0.10.yaml",
            2,
            283,
            304,
            24161,
        ),
    ] {
        let g = maps::load_map_file_with(&data(file), opts(k)).unwrap();
        assert_eq!(
            (g.dims().width, g.dims().height),
            (w, h),
            "{file} cell_size {k}"
        );
        assert_eq!(g.free_count(), free, "{file} cell_size {k}");
    }
}

#[test]
fn p2_and_p5_give_the_same_grid() {
    let p5 = load_map_file(&data("ros/lse_arena/lse_arena.yaml")).unwrap();
    let p2 = load_map_file(&data("ros/lse_arena_p2.yaml")).unwrap();
    assert_eq!(p5, p2);
}

#[test]
fn unknown_pixels_can_be_free() {
    let o = ImportOptions {
        ros_unknown: UnknownPixels::Free,
        ..Default::default()
    };
    let g = maps::load_map_file_with(&data("ros/turtlebot3_world/map.yaml"), o).unwrap();
    // 138 722 unknown pixels join the 7 939 free ones.
    assert_eq!(g.free_count(), 7939 + 138_722);
}

#[test]
fn png_threshold_and_downsampling() {
    // lse_arena.png is the same map drawn black (occupied or unknown) on
    // white (free).
    let png = load_map_file(&data("png/lse_arena.png")).unwrap();
    let ros = load_map_file(&data("ros/lse_arena/lse_arena.yaml")).unwrap();
    assert_eq!(png, ros);
    let half = maps::load_map_file_with(&data("png/lse_arena.png"), opts(2)).unwrap();
    assert_eq!((half.dims().width, half.dims().height), (40, 30));
    // A downsampled cell is free only if all its pixels are.
    for y in 0..30 {
        for x in 0..40 {
            let c = essaim::geom::Cell::new(x, y);
            let any = (0..2).any(|dy| {
                (0..2).any(|dx| ros.is_obstacle(essaim::geom::Cell::new(2 * x + dx, 2 * y + dy)))
            });
            assert_eq!(half.is_obstacle(c), any, "cell {c}");
        }
    }
}

#[test]
fn bad_image_maps_are_clear_errors() {
    let dir = std::env::temp_dir().join(format!("essaim-imports-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let yaml = dir.join("m.yaml");
    std::fs::write(&yaml, "image: nothere.pgm\nresolution: 0.05\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n").unwrap();
    let e = load_map_file(&yaml).unwrap_err().to_string();
    assert!(e.contains("nothere.pgm") && e.contains("m.yaml"), "{e}");
    std::fs::write(&yaml, "resolution: [oops\n").unwrap();
    let e = load_map_file(&yaml).unwrap_err().to_string();
    assert!(e.contains("not a ROS map_server yaml"), "{e}");
    std::fs::write(&yaml, "image: x.pgm\nmode: scale\n").unwrap();
    let e = load_map_file(&yaml).unwrap_err().to_string();
    assert!(e.contains("only trinary"), "{e}");
    let png = dir.join("junk.png");
    std::fs::write(&png, b"not a png at all").unwrap();
    let e = load_map_file(&png).unwrap_err().to_string();
    assert!(e.contains("cannot decode the PNG"), "{e}");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn image_maps_run_as_scenarios() {
    for name in [
        "ros_turtlebot3.ron",
        "png_lse_arena.ron",
        "movingai_maze.ron",
        "maze_eight.ron",
    ] {
        let s = Scenario::from_file(
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("scenarios")
                .join(name),
        )
        .unwrap();
        let o = Simulation::new(&s).unwrap().run().outcome;
        assert!(o.completed, "{name}: {:?}", o.reason);
        assert_eq!(o.explored_fraction, 1.0, "{name}");
    }
}

/// A byte-order mark before `type octile` (some editors write one) is not
/// part of the header (nor an "unexpected header line").
#[test]
fn a_byte_order_mark_is_read_past() {
    let g = essaim::scenario::maps::parse_movingai(
        "\u{feff}type octile\nheight 2\nwidth 3\nmap\n...\n.@.\n",
        "bom.map",
    )
    .unwrap();
    assert_eq!(g.free_count(), 5);
}
