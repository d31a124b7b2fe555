//! Map importers: ASCII rows, Moving AI `.map`, ROS map_server
//! (`.yaml` + `.pgm`) and PNG images, with downsampling to robot-sized
//! cells.
//!
//! Each importer turns a file into a ground-truth [`Grid`], or an error that
//! names the file and the line (or pixel) and says what was expected.

use super::{MAX_CELLS, ScenarioError, check_file, read};
use crate::geom::{Cell, Dims};
use crate::world::Grid;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// What ROS pixels that are neither free nor occupied become.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UnknownPixels {
    /// Obstacles (the default): the robots explore what the map's author saw.
    #[default]
    Obstacle,
    /// Free space.
    Free,
}

/// How image maps (ROS, PNG) become grids.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ImportOptions {
    /// Pixels per cell side: a cell is an obstacle if any pixel in it is
    /// (default 1: one cell per pixel).
    pub cell_size: u32,
    /// PNG: a pixel darker than this (luma 0..255) is an obstacle
    /// (default 128).
    pub png_threshold: u8,
    /// ROS: what unknown pixels become (default obstacle).
    pub ros_unknown: UnknownPixels,
}

impl Default for ImportOptions {
    fn default() -> Self {
        ImportOptions {
            cell_size: 1,
            png_threshold: 128,
            ros_unknown: UnknownPixels::Obstacle,
        }
    }
}

/// An error at `line` of the map file or text named `origin`.
fn map_error_in(origin: &str, line: usize, message: String) -> ScenarioError {
    ScenarioError::Map {
        path: origin.to_string(),
        line,
        message,
        inline: false,
    }
}

fn map_error(path: &Path, line: usize, message: String) -> ScenarioError {
    map_error_in(&path.display().to_string(), line, message)
}

/// An error in an image (or about a whole file), where a line number would
/// mean nothing.
fn image_error(path: &Path, message: String) -> ScenarioError {
    ScenarioError::Invalid {
        path: path.display().to_string(),
        message,
    }
}
/// Loads a map file by extension: `.map` (Moving AI), `.yaml` (ROS
/// map_server), `.png`, anything else as ASCII rows.
pub fn load_map_file(path: &Path) -> Result<Grid, ScenarioError> {
    load_map_file_with(path, ImportOptions::default())
}

/// As [`load_map_file`], with options for image maps.
pub fn load_map_file_with(path: &Path, opts: ImportOptions) -> Result<Grid, ScenarioError> {
    if opts.cell_size == 0 {
        return Err(image_error(
            path,
            "cell_size is 0; expected at least 1 pixel per cell".into(),
        ));
    }
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .as_deref()
    {
        Some("map") => {
            let text = read(path)?;
            parse_movingai(&text, &path.display().to_string())
        }
        Some("yaml") | Some("yml") => load_ros(path, opts),
        Some("png") => load_png(path, opts),
        // An image without its yaml has no thresholds: reading it as ASCII
        // rows would only give a puzzling error about its bytes.
        Some("pgm") => Err(image_error(
            path,
            "a bare .pgm image: give its ROS map_server .yaml (which names the image and its thresholds), or convert it to .png".into(),
        )),
        _ => {
            let text = read(path)?;
            parse_ascii(text.lines(), &path.display().to_string(), 1)
        }
    }
}

/// The fields of a ROS map_server `.yaml` that matter here.
#[derive(Debug, Deserialize)]
struct RosYaml {
    image: String,
    #[serde(default)]
    resolution: Option<f64>,
    #[serde(default)]
    negate: i64,
    #[serde(default = "default_occupied")]
    occupied_thresh: f64,
    #[serde(default = "default_free")]
    free_thresh: f64,
    #[serde(default)]
    mode: Option<String>,
}

fn default_occupied() -> f64 {
    0.65
}
fn default_free() -> f64 {
    0.196
}

/// Reads a ROS map_server map: the `.yaml` and the image it names (`.pgm`,
/// P5 or P2, relative to the yaml). A pixel's occupancy is
/// `(255 − v) / 255` (or `v / 255` with `negate: 1`): above
/// `occupied_thresh` it is an obstacle, below `free_thresh` free, between
/// unknown ([`ImportOptions::ros_unknown`]). Trinary mode is the only one
/// there is for a grid of free and obstacle cells; `scale` and `raw` are
/// refused.
pub fn load_ros(path: &Path, opts: ImportOptions) -> Result<Grid, ScenarioError> {
    let text = read(path)?;
    let y: RosYaml = serde_yaml_ng::from_str(&text).map_err(|e| {
        let line = e.location().map_or(1, |l| l.line());
        map_error(path, line, format!("not a ROS map_server yaml: {e} (expected image, resolution, origin, negate, occupied_thresh, free_thresh)"))
    })?;
    if let Some(m) = &y.mode
        && m != "trinary"
    {
        return Err(map_error(
            path,
            1,
            format!("mode: {m}; only trinary maps (free, occupied, unknown) can become a grid"),
        ));
    }
    if !(0.0..=1.0).contains(&y.free_thresh)
        || !(0.0..=1.0).contains(&y.occupied_thresh)
        || y.free_thresh > y.occupied_thresh
    {
        return Err(map_error(
            path,
            1,
            format!(
                "free_thresh {} and occupied_thresh {} must lie in 0..1 with free_thresh <= occupied_thresh",
                y.free_thresh, y.occupied_thresh
            ),
        ));
    }
    // Not used for the grid (cells are pixels, or cell_size of them), but
    // a map whose scale is not a length is not a map.
    if let Some(r) = y.resolution
        && !(r > 0.0 && r.is_finite())
    {
        let line = text
            .lines()
            .position(|l| l.trim_start().starts_with("resolution"))
            .map_or(1, |k| k + 1);
        return Err(map_error(
            path,
            line,
            format!("resolution {r}; expected metres per pixel, a positive number"),
        ));
    }
    let image_path = path.parent().unwrap_or(Path::new(".")).join(&y.image);
    let named = format!(
        "{} (the image named in {})",
        image_path.display(),
        path.display()
    );
    check_file(&image_path).map_err(|e| match e {
        ScenarioError::Io { source, .. } => ScenarioError::Io {
            path: named.clone(),
            source,
        },
        ScenarioError::Invalid { message, .. } => ScenarioError::Invalid {
            path: named.clone(),
            message,
        },
        other => other,
    })?;
    let img = image::ImageReader::open(&image_path)
        .map_err(|e| ScenarioError::Io {
            path: named,
            source: e,
        })?
        .with_guessed_format()
        .map_err(|e| ScenarioError::Io {
            path: image_path.display().to_string(),
            source: e,
        })?
        .decode()
        .map_err(|e| image_error(&image_path, format!("cannot decode the image: {e}")))?
        .into_luma8();
    let (w, h) = img.dimensions();
    let negate = y.negate != 0;
    let blocked = |x: u32, yy: u32| {
        let v = img.get_pixel(x, yy)[0] as f64;
        let p = if negate {
            v / 255.0
        } else {
            (255.0 - v) / 255.0
        };
        if p > y.occupied_thresh {
            true
        } else if p < y.free_thresh {
            false
        } else {
            opts.ros_unknown == UnknownPixels::Obstacle
        }
    };
    downsample(w, h, opts.cell_size, blocked, &image_path)
}

/// Reads a PNG: pixels darker than `png_threshold` are obstacles.
pub fn load_png(path: &Path, opts: ImportOptions) -> Result<Grid, ScenarioError> {
    check_file(path)?;
    let img = image::ImageReader::open(path)
        .map_err(|e| ScenarioError::Io {
            path: path.display().to_string(),
            source: e,
        })?
        .decode()
        .map_err(|e| image_error(path, format!("cannot decode the PNG: {e}")))?
        .into_luma8();
    let (w, h) = img.dimensions();
    downsample(
        w,
        h,
        opts.cell_size,
        |x, y| img.get_pixel(x, y)[0] < opts.png_threshold,
        path,
    )
}

/// Cells of `k`×`k` pixels (partial cells at the right and bottom edges
/// kept); a cell is an obstacle if any of its pixels is.
fn downsample(
    w: u32,
    h: u32,
    k: u32,
    blocked: impl Fn(u32, u32) -> bool,
    path: &Path,
) -> Result<Grid, ScenarioError> {
    if w == 0 || h == 0 {
        return Err(image_error(path, "the image is empty".into()));
    }
    let (cw, ch) = (w.div_ceil(k), h.div_ceil(k));
    if cw as usize * ch as usize > MAX_CELLS {
        return Err(image_error(
            path,
            format!("{cw}x{ch} cells; at most {MAX_CELLS} are supported (use a larger cell_size)"),
        ));
    }
    let dims = Dims::new(cw, ch);
    let mut cells = vec![false; dims.len()];
    for y in 0..h {
        for x in 0..w {
            if blocked(x, y) {
                cells[dims.index(Cell::new(x / k, y / k))] = true;
            }
        }
    }
    Ok(Grid::from_cells(dims, &cells))
}

/// Parses ASCII rows (`#` obstacle, `.` free). `first_line` numbers the
/// first row in error messages. Trailing empty lines are ignored; `\r` from
/// CRLF files is stripped.
pub fn parse_ascii<'a>(
    rows: impl Iterator<Item = &'a str>,
    origin: &str,
    first_line: usize,
) -> Result<Grid, ScenarioError> {
    let mut rows: Vec<&str> = rows.map(|r| r.strip_suffix('\r').unwrap_or(r)).collect();
    while rows.last().is_some_and(|r| r.trim().is_empty()) {
        rows.pop();
    }
    let map_err = |line: usize, message: String| map_error_in(origin, line, message);
    if rows.is_empty() {
        return Err(map_err(first_line, "the map has no rows".into()));
    }
    let width = rows[0].chars().count();
    if width == 0 {
        return Err(map_err(first_line, "the first row is empty".into()));
    }
    let mut cells = Vec::with_capacity(width * rows.len());
    for (k, row) in rows.iter().enumerate() {
        let line = first_line + k;
        let n = row.chars().count();
        if n != width {
            return Err(map_err(
                line,
                format!("row has {n} cells, expected {width} like the first row"),
            ));
        }
        for (col, ch) in row.chars().enumerate() {
            match ch {
                '.' => cells.push(false),
                '#' => cells.push(true),
                other => {
                    return Err(map_err(
                        line,
                        format!(
                            "column {}: unexpected {other:?}; expected '#' (obstacle) or '.' (free)",
                            col + 1
                        ),
                    ));
                }
            }
        }
    }
    Ok(Grid::from_cells(
        Dims::new(width as u32, rows.len() as u32),
        &cells,
    ))
}

/// Parses a Moving AI `.map` file (`type`, `height`, `width`, `map` header;
/// `.`, `G`, `S` free; `@`, `O`, `T`, `W` obstacles; LF or CRLF).
pub fn parse_movingai(text: &str, origin: &str) -> Result<Grid, ScenarioError> {
    let map_err = |line: usize, message: String| map_error_in(origin, line, message);
    let mut lines = text
        .lines()
        .map(|l| l.strip_suffix('\r').unwrap_or(l))
        .enumerate();
    let (mut width, mut height) = (None, None);
    // What a header line may say, and a short quote of one that says
    // something else (a binary file's first line can be kilobytes).
    let quote = |l: &str| -> String {
        let short: String = l.chars().take(60).collect();
        if short.len() < l.len() {
            format!("{short:?}… ({} characters)", l.chars().count())
        } else {
            format!("{short:?}")
        }
    };
    loop {
        let Some((k, l)) = lines.next() else {
            return Err(map_err(
                1,
                "no `map` line: expected the header `type octile`, `height H`, `width W`, `map`"
                    .into(),
            ));
        };
        // An editor's byte-order mark is not part of the first word.
        let l = if k == 0 {
            l.trim_start_matches('\u{feff}')
        } else {
            l
        };
        let words: Vec<&str> = l.split_whitespace().take(3).collect();
        let size = |v: &str, what: &str, seen: Option<u32>| -> Result<u32, ScenarioError> {
            if seen.is_some() {
                return Err(map_err(k + 1, format!("a second `{what}` line")));
            }
            v.parse::<u32>()
                .map_err(|_| map_err(k + 1, format!("{what} {} is not a number", quote(v))))
        };
        match words[..] {
            ["type", _] => {}
            ["height", v] => height = Some(size(v, "height", height)?),
            ["width", v] => width = Some(size(v, "width", width)?),
            ["map"] => break,
            [] => {}
            _ => {
                return Err(map_err(
                    k + 1,
                    format!(
                        "unexpected header line {}; expected `type octile`, `height H`, `width W` or `map`",
                        quote(l)
                    ),
                ));
            }
        }
    }
    let (Some(w), Some(h)) = (width, height) else {
        return Err(map_err(
            1,
            "the header must give both `height` and `width`".into(),
        ));
    };
    if w == 0 || h == 0 {
        return Err(map_err(1, "the map is empty (width or height 0)".into()));
    }
    if w as usize * h as usize > MAX_CELLS {
        return Err(map_err(
            1,
            format!("the header announces {w}x{h} cells; at most {MAX_CELLS} are supported"),
        ));
    }
    let mut cells = Vec::with_capacity(w as usize * h as usize);
    let mut rows = 0u32;
    for (k, l) in lines {
        if rows == h {
            if l.trim().is_empty() {
                continue;
            }
            return Err(map_err(
                k + 1,
                format!("more than the {h} rows the header announces"),
            ));
        }
        let n = l.chars().count();
        if n != w as usize {
            return Err(map_err(
                k + 1,
                format!("row has {n} cells, the header says width {w}"),
            ));
        }
        for (col, ch) in l.chars().enumerate() {
            match ch {
                '.' | 'G' | 'S' => cells.push(false),
                '@' | 'O' | 'T' | 'W' => cells.push(true),
                other => {
                    return Err(map_err(
                        k + 1,
                        format!(
                            "column {}: unexpected {other:?}; Moving AI maps use . G S (free) and @ O T W (obstacle)",
                            col + 1
                        ),
                    ));
                }
            }
        }
        rows += 1;
    }
    if rows < h {
        return Err(map_err(
            text.lines().count(),
            format!("only {rows} rows, the header says height {h}"),
        ));
    }
    Ok(Grid::from_cells(Dims::new(w, h), &cells))
}

/// One problem of a Moving AI `.scen` file.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenLine {
    /// The benchmark's difficulty bucket.
    pub bucket: u32,
    /// The map file it is for.
    pub map: String,
    /// The map's width.
    pub width: u32,
    /// The map's height.
    pub height: u32,
    /// Where the path starts.
    pub start: Cell,
    /// Where it ends.
    pub goal: Cell,
    /// The optimal 8-connected path length (diagonals √2, no corner cutting).
    pub optimal: f64,
}

/// Parses a Moving AI `.scen` file (`version 1`, then tab-separated bucket,
/// map, width, height, start x, start y, goal x, goal y, optimal length).
pub fn parse_scen(text: &str, origin: &str) -> Result<Vec<ScenLine>, ScenarioError> {
    let err = |line: usize, message: String| map_error_in(origin, line, message);
    let mut lines = text
        .lines()
        .map(|l| l.strip_suffix('\r').unwrap_or(l))
        .enumerate();
    match lines.next() {
        Some((_, l)) if l.trim().starts_with("version") => {}
        _ => return Err(err(1, "expected `version 1` on the first line".into())),
    }
    let mut out = Vec::new();
    for (k, l) in lines {
        if l.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = l.split('\t').collect();
        if f.len() != 9 {
            return Err(err(
                k + 1,
                format!(
                    "{} fields; expected 9 separated by tabs (bucket, map, width, height, start x, start y, goal x, goal y, optimal)",
                    f.len()
                ),
            ));
        }
        let num = |i: usize, what: &str| {
            f[i].trim()
                .parse::<u32>()
                .map_err(|_| err(k + 1, format!("{what} {:?} is not a whole number", f[i])))
        };
        let optimal = f[8]
            .trim()
            .parse::<f64>()
            .map_err(|_| err(k + 1, format!("optimal length {:?} is not a number", f[8])))?;
        out.push(ScenLine {
            bucket: num(0, "bucket")?,
            map: f[1].to_string(),
            width: num(2, "width")?,
            height: num(3, "height")?,
            start: Cell::new(num(4, "start x")?, num(5, "start y")?),
            goal: Cell::new(num(6, "goal x")?, num(7, "goal y")?),
            optimal,
        });
    }
    Ok(out)
}
