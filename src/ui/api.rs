//! What the editor's requests do, without HTTP: apply an edit to scenario
//! text and check it with the same code as `essaim validate`, save, load,
//! import a map. Every function takes the request's data and returns the
//! reply; none keeps state (the page holds the scenario as RON text plus
//! its pending edits), so each can be tested alone.

use super::UiError;
use crate::net::ProtocolSpec;
use crate::scenario::{self, ImportOptions, MapSpec, RobotsSpec, Scenario, ScenarioFile};
use crate::world::Grid;
use crate::world::Loss;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The settings the editor's form shows (`None`: not changed by this
/// request, or not expressible in the form: see the RON).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Settings {
    /// The scenario's name.
    pub name: Option<String>,
    /// The strategy's name.
    pub strategy: Option<String>,
    /// The protocol's name.
    pub protocol: Option<String>,
    /// Constant loss (0: none).
    pub loss: Option<f64>,
    /// Radio range, in cells.
    pub range: Option<f64>,
    /// The seed.
    pub seed: Option<u64>,
    /// The cut-off.
    pub max_ticks: Option<u64>,
}

/// One request from the editor: the scenario as RON text, and what the
/// person changed since that text (each `None` if untouched).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct Edit {
    /// Where the scenario is (or will be) saved, relative to the directory
    /// `essaim ui` was started in: names it in errors and anchors map files.
    pub path: String,
    /// The scenario as the text box holds it.
    pub ron: String,
    /// The map, edited (top row first, `#` and `.`): becomes `Inline`.
    pub rows: Option<Vec<String>>,
    /// The robots' cells, edited: becomes `At`.
    pub starts: Option<Vec<(u32, u32)>>,
    /// The form's changes.
    pub set: Settings,
}

/// The editor's view of a scenario after a request.
#[derive(Clone, Debug, Default, Serialize)]
pub struct View {
    /// The scenario as it would be saved.
    pub ron: String,
    /// The scenario passed every check `essaim validate` makes.
    pub ok: bool,
    /// The first problem, as `essaim validate` prints it.
    pub error: Option<String>,
    /// The map's width.
    pub width: u32,
    /// The map's height.
    pub height: u32,
    /// Empty when the map could not be read.
    pub rows: Vec<String>,
    /// The robots' start cells.
    pub starts: Vec<(u32, u32)>,
    /// The form's values.
    pub settings: Settings,
    /// One line: size, free cells, robots, strategy, protocol.
    pub summary: String,
}

/// The directory map files are looked up from, for a scenario at `path`.
fn base_of(root: &Path, path: &str) -> PathBuf {
    root.join(path)
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| root.to_path_buf())
}

/// Applies `edit` and checks the result. A request the editor cannot make
/// sense of (unknown strategy, RON that does not parse) still gets a view:
/// its `error` says what is wrong and its `ron` is the text as sent.
pub fn apply(edit: &Edit, root: &Path) -> View {
    let origin = if edit.path.is_empty() {
        "scenario.ron"
    } else {
        &edit.path
    };
    let failed = |message: String| View {
        ron: edit.ron.clone(),
        error: Some(message),
        ..View::default()
    };
    let mut file = match ScenarioFile::parse(&edit.ron, origin) {
        Ok(f) => f,
        Err(e) => return failed(e.to_string()),
    };
    if let Some(rows) = &edit.rows {
        file.map = MapSpec::Inline(rows.clone());
        file.map_import = ImportOptions::default();
    }
    if let Some(starts) = &edit.starts {
        file.robots = RobotsSpec::At(starts.clone());
    }
    if let Err(e) = set(&mut file, &edit.set) {
        return failed(e);
    }
    // The file's opening comment lines (what the scenario is) survive
    // the rewrite; settings are written as `to_ron` does.
    let comment: String = edit
        .ron
        .lines()
        .take_while(|l| l.trim_start().starts_with("//") || l.trim().is_empty())
        .filter(|l| !l.trim().is_empty())
        .map(|l| format!("{l}\n"))
        .collect();
    let ron = comment + &file.to_ron();
    let base = base_of(root, origin);
    if let MapSpec::File(rel) = &file.map {
        let under = Path::new(origin)
            .parent()
            .unwrap_or(Path::new(""))
            .join(rel);
        if let Err(e @ UiError::Forbidden(_)) =
            super::paths::readable(root, &under.to_string_lossy())
        {
            return View {
                ron,
                error: Some(format!("map file {rel}: {e}")),
                settings: settings_of(&file),
                ..View::default()
            };
        }
    }
    let grid = file.load_grid(origin, &base);
    let mut view = View {
        settings: settings_of(&file),
        ron,
        ..View::default()
    };
    if let Ok(g) = &grid {
        view.width = g.dims().width;
        view.height = g.dims().height;
        view.rows = g.to_ascii();
    }
    if let RobotsSpec::At(cells) = &file.robots {
        view.starts = cells.clone();
    }
    match Scenario::from_ron(&view.ron, origin, &base) {
        Ok(s) => {
            view.ok = true;
            view.starts = s.starts.iter().map(|p| (p.cell.x, p.cell.y)).collect();
            view.summary = summary(&s);
        }
        Err(e) => view.error = Some(e.to_string()),
    }
    view
}

/// The changes of the form, applied as `essaim run`'s flags apply them.
fn set(file: &mut ScenarioFile, s: &Settings) -> Result<(), String> {
    if let Some(n) = &s.name {
        file.name = n.clone();
    }
    if let Some(n) = &s.strategy {
        crate::strategy::by_name(n).map_err(|e| e.to_string())?;
        file.strategy = n.clone();
    }
    if let Some(p) = &s.protocol
        && p != file.comm.protocol.name()
    {
        file.comm.set_protocol(ProtocolSpec::by_name(p)?);
    }
    if let Some(p) = s.loss {
        if !(0.0..=1.0).contains(&p) {
            return Err(format!("loss {p}: expected a probability in 0..1"));
        }
        file.comm.loss = if p == 0.0 {
            Loss::None
        } else {
            Loss::Constant(p)
        };
    }
    if let Some(r) = s.range {
        if !(r.is_finite() && r >= 0.0) {
            return Err(format!("range {r}: expected cells, 0 or more"));
        }
        file.comm.range = r;
    }
    if let Some(seed) = s.seed {
        file.seed = seed;
    }
    if let Some(m) = s.max_ticks {
        file.max_ticks = m;
    }
    Ok(())
}

fn settings_of(f: &ScenarioFile) -> Settings {
    Settings {
        name: Some(f.name.clone()),
        strategy: Some(f.strategy.clone()),
        protocol: Some(f.comm.protocol.name().to_string()),
        loss: match f.comm.loss {
            Loss::None => Some(0.0),
            Loss::Constant(p) => Some(p),
            _ => None,
        },
        range: Some(f.comm.range),
        seed: Some(f.seed),
        max_ticks: Some(f.max_ticks),
    }
}

fn summary(s: &Scenario) -> String {
    let d = s.grid.dims();
    let walled = s.unreachable_free_cells();
    format!(
        "{}×{}, {} free cells, {} robot{}, {}, {} protocol, range {}{}",
        d.width,
        d.height,
        s.grid.free_count(),
        s.starts.len(),
        if s.starts.len() == 1 { "" } else { "s" },
        s.strategy,
        s.comm.protocol.name(),
        s.comm.range,
        if walled > 0 {
            format!(
                "; ⚠ {walled} free cells no robot can reach (walled off): the run does not count them"
            )
        } else {
            String::new()
        }
    )
}

/// What a save did.
#[derive(Clone, Debug, Serialize)]
pub struct Saved {
    /// Where it was written, relative to the editor's directory.
    pub path: String,
    /// Something the person should know (a map file written inline).
    pub note: Option<String>,
    /// The scenario as saved.
    pub view: View,
}

/// Writes the edited scenario to `to` (relative to `root`) once it passes
/// every check: an invalid scenario is not written. An existing file other
/// than the one edited (`edit.path`) is replaced only with `overwrite`.
pub fn save(edit: &Edit, to: &str, overwrite: bool, root: &Path) -> Result<Saved, UiError> {
    if !to.ends_with(".ron") {
        return Err(UiError::Request(format!(
            "{to}: a scenario is saved as .ron (the file format `essaim run` reads)"
        )));
    }
    let mut view = apply(edit, root);
    if let Some(e) = &view.error {
        return Err(UiError::Request(format!("not saved: {e}")));
    }
    let target = super::paths::writable(root, to)?;
    if target.exists() && !overwrite && to != edit.path {
        return Err(UiError::Exists(to.to_string()));
    }
    // A map file named relative to the scenario must still be found from
    // the new place: keep the name if it is, else write the map inline.
    let mut note = None;
    let file = ScenarioFile::parse(&view.ron, to).map_err(|e| UiError::Request(e.to_string()))?;
    let old_base = base_of(root, &edit.path);
    let new_base = base_of(root, to);
    if let MapSpec::File(rel) = &file.map
        && old_base != new_base
    {
        let map_path = old_base.join(rel);
        let mut moved = file.clone();
        match map_path.strip_prefix(&new_base) {
            Ok(r) => moved.map = MapSpec::File(r.display().to_string()),
            Err(_) => {
                let grid = file
                    .load_grid(&edit.path, &old_base)
                    .map_err(|e| UiError::Request(e.to_string()))?;
                moved.map = MapSpec::Inline(grid.to_ascii());
                moved.map_import = ImportOptions::default();
                note = Some(format!(
                    "the map file {} is not under {}: the map is written inline",
                    map_path.display(),
                    new_base.display()
                ));
            }
        }
        let moved_edit = Edit {
            path: to.to_string(),
            ron: moved.to_ron(),
            ..Edit::default()
        };
        view = apply(&moved_edit, root);
        if let Some(e) = &view.error {
            return Err(UiError::Request(format!("not saved: {e}")));
        }
    }
    if let Some(dir) = target.parent() {
        std::fs::create_dir_all(dir).map_err(|e| UiError::Io(format!("{}: {e}", dir.display())))?;
    }
    std::fs::write(&target, &view.ron)
        .map_err(|e| UiError::Io(format!("cannot write {}: {e}", target.display())))?;
    Ok(Saved {
        path: to.to_string(),
        note,
        view,
    })
}

/// Reads a scenario file (`path` relative to `root`, and under it) into a
/// view.
pub fn load(path: &str, root: &Path) -> Result<View, UiError> {
    let full = super::paths::readable(root, path)?;
    let ron = std::fs::read_to_string(&full)
        .map_err(|e| UiError::Request(format!("cannot read {}: {e}", full.display())))?;
    Ok(apply(
        &Edit {
            path: path.to_string(),
            ron,
            ..Edit::default()
        },
        root,
    ))
}

/// An imported map and where its robots go.
#[derive(Clone, Debug, Serialize)]
pub struct Imported {
    /// The map's width.
    pub width: u32,
    /// The map's height.
    pub height: u32,
    /// Its rows, top first, `#` and `.`.
    pub rows: Vec<String>,
    /// `count` robots placed around the start `essaim run` picks on a
    /// bare map (the largest free area's first cell).
    pub starts: Vec<(u32, u32)>,
}

/// A map read by the same code as a scenario's `File` map (Moving AI
/// `.map`, ASCII `.txt`, ROS `.yaml`, `.png`), placed `count` robots.
pub fn import_file(path: &Path, opts: ImportOptions, count: usize) -> Result<Imported, UiError> {
    let grid = scenario::maps::load_map_file_with(path, opts)
        .map_err(|e| UiError::Request(e.to_string()))?;
    placed(grid, &path.display().to_string(), count)
}

/// A map sent as bytes, named `name` (its extension says the format).
/// A ROS `.yaml` names an image beside it, which an upload does not carry:
/// import it by path instead.
pub fn import_bytes(
    name: &str,
    bytes: &[u8],
    opts: ImportOptions,
    count: usize,
) -> Result<Imported, UiError> {
    let ext = Path::new(name)
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .unwrap_or_default();
    if ext == "yaml" || ext == "yml" {
        return Err(UiError::Request(format!(
            "{name}: a ROS map_server .yaml names its image file; type the .yaml's path (relative to where essaim ui runs) instead of uploading it"
        )));
    }
    // A directory of this process's own (mode 0700, a name nobody can
    // predict) and a file created new in it: no other local user can
    // plant a link where the upload is written. Both go when `dir` drops.
    let dir = tempfile::Builder::new()
        .prefix("essaim-ui-")
        .tempdir()
        .map_err(|e| {
            UiError::Io(format!(
                "cannot make a private directory for the upload: {e}"
            ))
        })?;
    let tmp = dir.path().join(format!("import.{ext}"));
    let write = || -> std::io::Result<()> {
        use std::io::Write;
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)?;
        f.write_all(bytes)
    };
    write().map_err(|e| UiError::Io(format!("{}: {e}", tmp.display())))?;
    let result = scenario::maps::load_map_file_with(&tmp, opts)
        .map_err(|e| UiError::Request(e.to_string().replace(&tmp.display().to_string(), name)));
    placed(result?, name, count)
}

fn placed(grid: Grid, origin: &str, count: usize) -> Result<Imported, UiError> {
    let d = grid.dims();
    let rows = grid.to_ascii();
    let s = Scenario::from_grid(grid, "imported", origin, count.max(1), None)
        .map_err(|e| UiError::Request(e.to_string()))?;
    Ok(Imported {
        width: d.width,
        height: d.height,
        rows,
        starts: s.starts.iter().map(|p| (p.cell.x, p.cell.y)).collect(),
    })
}

/// A checked scenario for a run, from an edit.
pub fn scenario_for_run(edit: &Edit, root: &Path) -> Result<Scenario, UiError> {
    let view = apply(edit, root);
    if let Some(e) = view.error {
        return Err(UiError::Request(format!("not launched: {e}")));
    }
    let origin = if edit.path.is_empty() {
        "scenario.ron"
    } else {
        &edit.path
    };
    Scenario::from_ron(&view.ron, origin, &base_of(root, origin))
        .map_err(|e| UiError::Request(e.to_string()))
}
