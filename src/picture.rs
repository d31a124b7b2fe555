//! Pictures of runs: a PNG of the end state, an animated GIF sampled every
//! k ticks, coverage plots (explored fraction against ticks) and team-size
//! plots (makespan against robots, from sweeps) as PNG or SVG.
//!
//! Output for people, built on `image` (PNG, GIF encoders) and `plotters`
//! (charts, with an embedded DejaVu Sans so that no system font is needed).
//! The library core never calls it.

use crate::engine::{Finished, Probe, Snapshot};
use crate::geom::{Cell, Dims, Pose};
use crate::map::{CellState, LocalMap};
use crate::world::Grid;
use image::{Rgb, RgbImage};
use std::path::Path;

/// Errors while writing a picture.
#[derive(Debug, thiserror::Error)]
pub enum PictureError {
    /// The file could not be written.
    #[error("cannot write {path}: {message}")]
    Write {
        /// The file.
        path: String,
        /// What the system or the encoder said.
        message: String,
    },
    /// Nothing to draw, or a request that cannot be drawn.
    #[error("{0}")]
    Invalid(String),
}

fn write_err(path: &Path, e: impl std::fmt::Display) -> PictureError {
    PictureError::Write {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Pixels per cell: cells stay visible on small maps (up to 24 px) and a
/// 1024×1024 map fits in 1024 pixels.
pub fn scale_for(dims: Dims, target: u32) -> u32 {
    let side = dims.width.max(dims.height).max(1);
    (target / side).clamp(1, 24)
}

const FREE_SEEN: Rgb<u8> = Rgb([250, 250, 250]);
const FREE_UNSEEN: Rgb<u8> = Rgb([190, 190, 200]);
const WALL_SEEN: Rgb<u8> = Rgb([20, 20, 20]);
const WALL_UNSEEN: Rgb<u8> = Rgb([105, 105, 115]);
const FRONTIER: Rgb<u8> = Rgb([255, 140, 0]);
const CONFLICT: Rgb<u8> = Rgb([220, 0, 220]);
/// A wall the swarm believes free (sensor noise).
const FALSE_FREE: Rgb<u8> = Rgb([230, 0, 0]);
/// A free cell the swarm believes a wall (sensor noise).
const FALSE_WALL: Rgb<u8> = Rgb([120, 0, 160]);

/// Distinct colours for robots (Okabe-Ito and Tableau, readable on white).
const PALETTE: [[u8; 3]; 12] = [
    [0, 114, 178],
    [213, 94, 0],
    [0, 158, 115],
    [204, 121, 167],
    [86, 180, 233],
    [230, 159, 0],
    [148, 103, 189],
    [140, 86, 75],
    [23, 190, 207],
    [188, 189, 34],
    [214, 39, 40],
    [127, 127, 127],
];

/// Robot `r`'s colour.
pub fn robot_colour(r: usize) -> Rgb<u8> {
    Rgb(PALETTE[r % PALETTE.len()])
}

fn fill_cell(img: &mut RgbImage, c: Cell, s: u32, colour: Rgb<u8>, inset: u32) {
    for dy in inset..s.saturating_sub(inset).max(inset + 1) {
        for dx in inset..s.saturating_sub(inset).max(inset + 1) {
            let (x, y) = (c.x * s + dx, c.y * s + dy);
            if x < img.width() && y < img.height() {
                img.put_pixel(x, y, colour);
            }
        }
    }
}

/// The ground truth shaded by what the swarm knows: known cells bright
/// (white free, black walls), unknown cells grey, frontiers orange; where
/// the swarm is wrong (sensor noise), magenta for a cell read both ways,
/// red for a wall believed free, purple for a free cell believed a wall.
fn base_image(grid: &Grid, known: impl Fn(usize) -> Option<CellState>, s: u32) -> RgbImage {
    let dims = grid.dims();
    let mut img = RgbImage::new(dims.width * s, dims.height * s);
    for i in 0..dims.len() {
        let c = dims.cell(i);
        let colour = match (known(i), grid.is_obstacle(c)) {
            (Some(CellState::Conflict), _) => CONFLICT,
            (Some(CellState::Free), true) => FALSE_FREE,
            (Some(CellState::Obstacle), false) => FALSE_WALL,
            (Some(_), true) => WALL_SEEN,
            (Some(_), false) => FREE_SEEN,
            (None, true) => WALL_UNSEEN,
            (None, false) => FREE_UNSEEN,
        };
        fill_cell(&mut img, c, s, colour, 0);
    }
    img
}

fn blend(a: Rgb<u8>, b: Rgb<u8>, t: f32) -> Rgb<u8> {
    let m = |x: u8, y: u8| (x as f32 * (1.0 - t) + y as f32 * t).round() as u8;
    Rgb([m(a[0], b[0]), m(a[1], b[1]), m(a[2], b[2])])
}

/// Draws a line of cells' centres (a trajectory), a quarter of a cell
/// wide, blended over the map so that the map stays readable under dense
/// trails on large maps.
fn draw_path(img: &mut RgbImage, path: &[Cell], s: u32, colour: Rgb<u8>) {
    let alpha = if s >= 8 { 1.0 } else { 0.55 };
    let w = (s / 4).max(1) as i64;
    let centre = |c: Cell| ((c.x * s + s / 2) as i64, (c.y * s + s / 2) as i64);
    for pair in path.windows(2) {
        let (a, b) = (centre(pair[0]), centre(pair[1]));
        let steps = (b.0 - a.0).abs().max((b.1 - a.1).abs()).max(1);
        for k in 0..=steps {
            let x = a.0 + (b.0 - a.0) * k / steps;
            let y = a.1 + (b.1 - a.1) * k / steps;
            for oy in -(w / 2)..=(w - 1) / 2 {
                for ox in -(w / 2)..=(w - 1) / 2 {
                    let (px, py) = (x + ox, y + oy);
                    if px >= 0 && py >= 0 && (px as u32) < img.width() && (py as u32) < img.height()
                    {
                        let under = *img.get_pixel(px as u32, py as u32);
                        img.put_pixel(px as u32, py as u32, blend(under, colour, alpha));
                    }
                }
            }
        }
    }
}

/// A robot: a square in its colour outlined in black, at least 11 pixels
/// wide so that robots stand out on large maps.
fn draw_robot(img: &mut RgbImage, pose: Pose, s: u32, colour: Rgb<u8>) {
    let side = s.max(11) as i64;
    let (cx, cy) = (
        (pose.cell.x * s + s / 2) as i64,
        (pose.cell.y * s + s / 2) as i64,
    );
    let (x0, y0) = (cx - side / 2, cy - side / 2);
    for dy in 0..side {
        for dx in 0..side {
            let (x, y) = (x0 + dx, y0 + dy);
            if x < 0 || y < 0 || x as u32 >= img.width() || y as u32 >= img.height() {
                continue;
            }
            let edge = dx < 2 || dy < 2 || dx >= side - 2 || dy >= side - 2;
            img.put_pixel(
                x as u32,
                y as u32,
                if edge { Rgb([0, 0, 0]) } else { colour },
            );
        }
    }
}

/// The end of a run: the true map, what the swarm explored (bright) and did
/// not (grey), the frontiers left (orange), each robot's trajectory in its
/// own colour and its final cell (a square outlined in black).
pub fn render_run(grid: &Grid, run: &Finished) -> RgbImage {
    let s = scale_for(grid.dims(), 1024);
    let union: LocalMap = run.union_map();
    let mut img = base_image(
        grid,
        |i| Some(union.get_index(i)).filter(|st| st.is_known()),
        s,
    );
    for f in union.frontier_cells() {
        fill_cell(&mut img, f, s, FRONTIER, 0);
    }
    for (r, path) in run.paths.iter().enumerate() {
        draw_path(&mut img, &path.to_vec(), s, robot_colour(r));
    }
    for (r, &p) in run.poses.iter().enumerate() {
        draw_robot(&mut img, p, s, robot_colour(r));
    }
    img
}

/// Saves [`render_run`] as a PNG.
pub fn save_run_png(grid: &Grid, run: &Finished, path: &Path) -> Result<(), PictureError> {
    render_run(grid, run)
        .save_with_format(path, image::ImageFormat::Png)
        .map_err(|e| write_err(path, e))
}

/// A probe that records an animation frame every `every` ticks: the
/// swarm's knowledge, the trails so far and the robots. Frames are at most
/// 512 pixels wide so that a GIF of a large map stays small. Kept in
/// memory ([`new`](Self::new), then [`save_gif`](Self::save_gif)), or
/// encoded into a GIF file as they come ([`streaming_gif`](Self::streaming_gif),
/// then [`finish`](Self::finish)): a long run on a large map holds one
/// frame at a time.
pub struct Animation {
    every: u64,
    scale: u32,
    trails: Vec<Vec<Cell>>,
    frames: Frames,
}

enum Frames {
    Memory(Vec<RgbImage>),
    Gif {
        enc: Box<image::codecs::gif::GifEncoder<Shared>>,
        /// The file behind the encoder, to flush once its trailer is in.
        file: Shared,
        path: std::path::PathBuf,
        frame_ms: u32,
        written: usize,
        /// The first error while encoding; the frames after it are skipped.
        error: Option<PictureError>,
    },
}

impl Animation {
    /// An animation of a map of `dims`, a frame every `every` ticks, kept
    /// in memory.
    pub fn new(dims: Dims, every: u64) -> Self {
        Animation {
            every: every.max(1),
            scale: scale_for(dims, 512).min(12),
            trails: Vec::new(),
            frames: Frames::Memory(Vec::new()),
        }
    }

    /// An animation written to the looping GIF `path` frame by frame as
    /// the run goes, `frame_ms` milliseconds a frame; [`finish`](Self::finish)
    /// ends the file and says whether every frame was written.
    pub fn streaming_gif(
        dims: Dims,
        every: u64,
        path: &Path,
        frame_ms: u32,
    ) -> Result<Self, PictureError> {
        let mut a = Animation::new(dims, every);
        let file = std::fs::File::create(path).map_err(|e| write_err(path, e))?;
        let shared = Shared(std::sync::Arc::new(std::sync::Mutex::new(
            std::io::BufWriter::new(file),
        )));
        let mut enc = image::codecs::gif::GifEncoder::new_with_speed(shared.clone(), 10);
        enc.set_repeat(image::codecs::gif::Repeat::Infinite)
            .map_err(|e| write_err(path, e))?;
        a.frames = Frames::Gif {
            enc: Box::new(enc),
            file: shared,
            path: path.to_path_buf(),
            frame_ms,
            written: 0,
            error: None,
        };
        Ok(a)
    }

    /// Frames recorded so far.
    pub fn frames(&self) -> usize {
        match &self.frames {
            Frames::Memory(v) => v.len(),
            Frames::Gif { written, .. } => *written,
        }
    }

    /// Writes the frames kept in memory as a looping GIF, `frame_ms`
    /// milliseconds each (an error for a streaming animation, whose
    /// frames are in its file already).
    pub fn save_gif(&self, path: &Path, frame_ms: u32) -> Result<(), PictureError> {
        let Frames::Memory(frames) = &self.frames else {
            return Err(PictureError::Invalid(
                "a streaming animation is written as it goes: call finish()".into(),
            ));
        };
        let file = std::fs::File::create(path).map_err(|e| write_err(path, e))?;
        let mut enc =
            image::codecs::gif::GifEncoder::new_with_speed(std::io::BufWriter::new(file), 10);
        enc.set_repeat(image::codecs::gif::Repeat::Infinite)
            .map_err(|e| write_err(path, e))?;
        for f in frames {
            enc.encode_frame(gif_frame(f.clone(), frame_ms))
                .map_err(|e| write_err(path, e))?;
        }
        Ok(())
    }

    /// Ends a streaming animation's file: the frames written, or the
    /// first error met (a kept-in-memory animation: its frame count).
    pub fn finish(self) -> Result<usize, PictureError> {
        match self.frames {
            Frames::Memory(v) => Ok(v.len()),
            Frames::Gif {
                enc,
                file,
                path,
                written,
                error,
                ..
            } => {
                if let Some(e) = error {
                    return Err(e);
                }
                // The encoder writes the trailer when dropped; the flush
                // after it reports a full disk.
                drop(enc);
                use std::io::Write;
                file.lock().flush().map_err(|e| write_err(&path, e))?;
                Ok(written)
            }
        }
    }
}

/// A GIF file the encoder writes through while the animation keeps a
/// handle on it.
#[derive(Clone)]
struct Shared(std::sync::Arc<std::sync::Mutex<std::io::BufWriter<std::fs::File>>>);

impl Shared {
    fn lock(&self) -> std::sync::MutexGuard<'_, std::io::BufWriter<std::fs::File>> {
        // Only this thread writes: a poisoned lock still holds the file.
        self.0.lock().unwrap_or_else(|e| e.into_inner())
    }
}

impl std::io::Write for Shared {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        self.lock().write(b)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.lock().flush()
    }
}

/// One frame of a GIF.
fn gif_frame(img: RgbImage, frame_ms: u32) -> image::Frame {
    let rgba = image::DynamicImage::ImageRgb8(img).into_rgba8();
    image::Frame::from_parts(rgba, 0, 0, image::Delay::from_numer_denom_ms(frame_ms, 1))
}

impl Probe for Animation {
    fn every(&self) -> u64 {
        self.every
    }
    fn sample(&mut self, snap: &Snapshot<'_>) {
        if self.trails.len() < snap.poses.len() {
            self.trails = snap.poses.iter().map(|p| vec![p.cell]).collect();
        }
        for (t, p) in self.trails.iter_mut().zip(&snap.poses) {
            if t.last() != Some(&p.cell) {
                t.push(p.cell);
            }
        }
        if let Frames::Gif { error: Some(_), .. } = self.frames {
            return; // the file failed: no more frames
        }
        let s = self.scale;
        let cov = snap.coverage;
        let mut img = base_image(snap.grid, |i| cov.is_known(i).then_some(CellState::Free), s);
        for (r, t) in self.trails.iter().enumerate() {
            draw_path(&mut img, t, s, robot_colour(r));
        }
        for (r, &p) in snap.poses.iter().enumerate() {
            draw_robot(&mut img, p, s, robot_colour(r));
        }
        match &mut self.frames {
            Frames::Memory(v) => v.push(img),
            Frames::Gif {
                enc,
                path,
                frame_ms,
                written,
                error,
                ..
            } => match enc.encode_frame(gif_frame(img, *frame_ms)) {
                Ok(()) => *written += 1,
                Err(e) => *error = Some(write_err(path, e)),
            },
        }
    }
}

/// One line of a coverage plot.
#[derive(Clone, Debug)]
pub struct Series {
    /// The legend's text.
    pub label: String,
    /// (tick, explored fraction)
    pub points: Vec<(u64, f64)>,
}

static FONT: std::sync::Once = std::sync::Once::new();

fn register_font() {
    FONT.call_once(|| {
        // DejaVu Sans, embedded: plots render the same on machines without
        // fonts installed. Its licence is in assets/fonts/DejaVu-LICENSE.txt.
        let bytes: &'static [u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
        let _ =
            plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, bytes);
    });
}

/// Draws explored fraction against ticks, one line per series, with axes
/// and a legend; PNG or SVG by the file's extension.
pub fn coverage_plot(series: &[Series], title: &str, path: &Path) -> Result<(), PictureError> {
    save_chart(
        path,
        |b| draw_coverage(b, series, title),
        |b| draw_coverage(b, series, title),
    )
}

/// One line of a team-size plot: a configuration's mean makespan at each
/// team size, with its 95% interval.
#[derive(Clone, Debug)]
pub struct TeamSeries {
    /// The legend's text.
    pub label: String,
    /// (robots, mean makespan in ticks, 95% half-width), by robots.
    pub points: Vec<(usize, f64, f64)>,
}

/// Draws mean makespan against team size, both axes logarithmic (team
/// sizes in powers of two, so that "twice the robots, half the time" is a
/// straight line falling one octave a step), one
/// line per series with its 95% intervals as error bars, and a legend; PNG
/// or SVG by the file's extension.
pub fn team_size_plot(series: &[TeamSeries], title: &str, path: &Path) -> Result<(), PictureError> {
    save_chart(
        path,
        |b| draw_team(b, series, title),
        |b| draw_team(b, series, title),
    )
}

/// A 900×560 chart drawn by `png` into a buffer encoded by `image` (so
/// that only one PNG encoder is in the build), or by `svg`, by the file's
/// extension.
fn save_chart(
    path: &Path,
    png: impl FnOnce(plotters::backend::BitMapBackend<'_>) -> Result<(), String>,
    svg: impl FnOnce(plotters::backend::SVGBackend<'_>) -> Result<(), String>,
) -> Result<(), PictureError> {
    register_font();
    let size = (900u32, 560u32);
    if path.extension().and_then(|e| e.to_str()) == Some("svg") {
        svg(plotters::backend::SVGBackend::new(path, size)).map_err(|e| write_err(path, e))
    } else {
        let mut buf = vec![0u8; (size.0 * size.1 * 3) as usize];
        png(plotters::backend::BitMapBackend::with_buffer(
            &mut buf, size,
        ))
        .map_err(|e| write_err(path, e))?;
        let img = RgbImage::from_raw(size.0, size.1, buf)
            .ok_or_else(|| PictureError::Invalid("plot buffer has the wrong size".into()))?;
        img.save_with_format(path, image::ImageFormat::Png)
            .map_err(|e| write_err(path, e))
    }
}

/// Line `k`'s colour in a chart.
fn line_colour(k: usize) -> plotters::style::RGBColor {
    let c = PALETTE[k % PALETTE.len()];
    plotters::style::RGBColor(c[0], c[1], c[2])
}

/// The legend box of a chart, in one style for every plot.
fn legend<'a, DB, CT>(
    chart: &mut plotters::chart::ChartContext<'a, DB, CT>,
    at: plotters::chart::SeriesLabelPosition,
) -> Result<(), String>
where
    DB: plotters::prelude::DrawingBackend + 'a,
    DB::ErrorType: 'static,
    CT: plotters::coord::CoordTranslate,
{
    use plotters::prelude::*;
    chart
        .configure_series_labels()
        .position(at)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(|e| e.to_string())
}

fn draw_team<DB: plotters::prelude::DrawingBackend>(
    backend: DB,
    series: &[TeamSeries],
    title: &str,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    use plotters::prelude::*;
    let pts = || series.iter().flat_map(|s| s.points.iter());
    // Team sizes on a log-2 axis, labelled by the sizes themselves (1, 2,
    // 4, ... 256), which is how studies choose them.
    let lg = |n: usize| (n.max(1) as f64).log2();
    let max_x = lg(pts().map(|p| p.0).max().unwrap_or(1).max(2));
    let (lo, hi) = pts().fold((f64::MAX, 1f64), |(lo, hi), p| {
        (lo.min((p.1 - p.2).max(1.0)), hi.max(p.1 + p.2))
    });
    let lo = if lo > hi { 1.0 } else { lo };
    let root = backend.into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(44)
        .y_label_area_size(72)
        .build_cartesian_2d(-0.3f64..max_x + 0.3, (lo / 1.3..hi * 1.3).log_scale())
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("robots")
        .y_desc("makespan (ticks)")
        .x_label_formatter(&|x| {
            if (x - x.round()).abs() < 1e-6 && *x >= 0.0 {
                format!("{:.0}", 2f64.powf(x.round()))
            } else {
                String::new()
            }
        })
        .y_label_formatter(&|y| format!("{y:.0}"))
        .x_labels(max_x.ceil() as usize + 2)
        .y_labels(20)
        .light_line_style(WHITE)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| e.to_string())?;
    for (k, s) in series.iter().enumerate() {
        let colour = line_colour(k);
        let xy: Vec<(f64, f64)> = s.points.iter().map(|p| (lg(p.0), p.1)).collect();
        chart
            .draw_series(LineSeries::new(xy.iter().copied(), colour.stroke_width(2)))
            .map_err(|e| e.to_string())?
            .label(s.label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        chart
            .draw_series(xy.iter().map(|&p| Circle::new(p, 3, colour.filled())))
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(s.points.iter().filter(|p| p.2 > 0.0).map(|p| {
                let x = lg(p.0);
                ErrorBar::new_vertical(x, (p.1 - p.2).max(lo / 1.3), p.1, p.1 + p.2, colour, 8)
            }))
            .map_err(|e| e.to_string())?;
    }
    legend(&mut chart, SeriesLabelPosition::LowerLeft)?;
    root.present().map_err(|e| e.to_string())
}

fn draw_coverage<DB: plotters::prelude::DrawingBackend>(
    backend: DB,
    series: &[Series],
    title: &str,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    use plotters::prelude::*;
    let root = backend.into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let max_t = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0))
        .max()
        .unwrap_or(1)
        .max(1);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(44)
        .y_label_area_size(56)
        .build_cartesian_2d(0u64..max_t, 0f64..1.02)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("ticks")
        .y_desc("explored fraction")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| e.to_string())?;
    for (k, s) in series.iter().enumerate() {
        let colour = line_colour(k);
        chart
            .draw_series(LineSeries::new(
                s.points.iter().copied(),
                colour.stroke_width(2),
            ))
            .map_err(|e| e.to_string())?
            .label(s.label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
    }
    legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    root.present().map_err(|e| e.to_string())
}
