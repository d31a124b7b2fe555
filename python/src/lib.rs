//! essaim from Python: whole runs as dicts (the fields of `essaim run
//! --format json`), stepped simulations whose maps are numpy arrays,
//! strategies written in Python, sweeps as lists of rows. Owns the
//! translation between Python values and the core's types; every run is
//! the core's, so a run from Python is the run the CLI makes of the same
//! scenario and seed, trace hash included.

use essaim::cost::UNREACHABLE;
use essaim::engine::Finished;
use essaim::geom::{Cell, Dims, Heading};
use essaim::map::LocalMap;
use essaim::strategy::{Decision, DecisionContext, Strategy};
use essaim::{Scenario, Simulation as CoreSimulation};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::create_exception;
use pyo3::exceptions::{PyIndexError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

create_exception!(
    essaim,
    ScenarioError,
    PyValueError,
    "A scenario, map or sweep file that cannot be run: the message says where (file, line, column) and what was expected."
);
create_exception!(
    essaim,
    StrategyError,
    PyRuntimeError,
    "A Python strategy raised: the message names the robot and the tick; the strategy's own exception is the cause. (A return value that is not a candidate is a ValueError.)"
);

fn scenario_error(e: impl std::fmt::Display) -> PyErr {
    ScenarioError::new_err(e.to_string())
}

/// A scenario file (`.ron`) or a bare map file (`.map`, `.txt`, `.png`,
/// ROS `.yaml`: four robots placed from the first free cell), as `essaim
/// run PATH` reads it.
fn load(path: &Path) -> PyResult<Scenario> {
    if path.extension().and_then(|e| e.to_str()) == Some("ron") {
        Scenario::from_file(path).map_err(scenario_error)
    } else {
        Scenario::from_map_file(path, 4, None).map_err(scenario_error)
    }
}

/// A Python value as the RON text of a scenario field: numbers and
/// booleans as written, strings as they are (RON text: `"constant(0.1)"`,
/// `"every_step"`, `"\"minpos\""`).
fn ron_text(v: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(b) = v.extract::<bool>() {
        return Ok(b.to_string());
    }
    if let Ok(i) = v.extract::<i64>() {
        return Ok(i.to_string());
    }
    if let Ok(f) = v.extract::<f64>() {
        return Ok(format!("{f:?}"));
    }
    if let Ok(s) = v.extract::<String>() {
        return Ok(s);
    }
    Err(PyValueError::new_err(format!(
        "a field value must be a number, a boolean or RON text, not {}",
        v.get_type().name()?
    )))
}

/// The strategy argument: a registered name, or an object with `decide`.
enum StrategyArg {
    Named(String),
    Python(Py<PyAny>),
}

fn strategy_arg(s: Option<&Bound<'_, PyAny>>) -> PyResult<Option<StrategyArg>> {
    let Some(s) = s else { return Ok(None) };
    if s.is_none() {
        return Ok(None);
    }
    if let Ok(name) = s.cast::<PyString>() {
        return Ok(Some(StrategyArg::Named(name.to_string())));
    }
    if s.hasattr("decide")? {
        return Ok(Some(StrategyArg::Python(s.clone().unbind())));
    }
    Err(PyValueError::new_err(format!(
        "strategy must be a registered name (see essaim.strategies()) or an object with a decide(ctx) method, not {}",
        s.get_type().name()?
    )))
}

/// The scenario at `path` (or in `text`) with the caller's settings.
fn scenario_with(
    mut s: Scenario,
    strategy: &Option<StrategyArg>,
    seed: Option<u64>,
    max_ticks: Option<u64>,
    fields: Option<&Bound<'_, PyDict>>,
) -> PyResult<Scenario> {
    if let Some(fields) = fields {
        for (k, v) in fields.iter() {
            let path: String = k.extract()?;
            s.set_field(&path, &ron_text(&v)?)
                .map_err(|m| scenario_error(format!("{}: {m}", s.origin)))?;
        }
    }
    if let Some(seed) = seed {
        s.seed = seed;
    }
    if let Some(t) = max_ticks {
        s.set_field("max_ticks", &t.to_string())
            .map_err(|m| scenario_error(format!("{}: {m}", s.origin)))?;
    }
    if let Some(StrategyArg::Named(name)) = strategy {
        s.set_strategy(name)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
    }
    Ok(s)
}

/// Where a Python strategy's failure waits for the run's driver.
type Failure = Arc<Mutex<Option<PyErr>>>;

/// A strategy written in Python: `obj.decide(ctx)` at every decision of
/// every robot (the same object for all; `ctx.robot` says which).
struct PyStrategy {
    obj: Py<PyAny>,
    failure: Failure,
}

impl Strategy for PyStrategy {
    fn name(&self) -> &str {
        "python"
    }

    fn decide(&mut self, ctx: &mut DecisionContext<'_>) -> Option<Decision> {
        if self.failure.lock().map(|f| f.is_some()).unwrap_or(true) {
            return None; // the run is being stopped
        }
        // The candidates this robot can reach, with its own path costs.
        let field = ctx.costs.field(ctx.map, ctx.position);
        let (cells, costs): (Vec<Cell>, Vec<i64>) = ctx
            .frontiers
            .iter()
            .filter(|&&f| field.cost(f) != UNREACHABLE)
            .map(|&f| (f, i64::from(field.cost(f))))
            .unzip();
        let (me, tick) = (ctx.me, ctx.tick);
        let answer = Python::attach(|py| -> PyResult<Option<usize>> {
            let c = context(py, ctx, &cells, costs.clone())?;
            let got = self
                .obj
                .bind(py)
                .call_method1("decide", (c,))
                .map_err(|e| {
                    let err = StrategyError::new_err(format!(
                        "the strategy's decide() raised for robot {me} at tick {tick}: {e}"
                    ));
                    err.set_cause(py, Some(e));
                    err
                })?;
            if got.is_none() {
                return Ok(None);
            }
            match got.extract::<i64>() {
                Ok(k) if (0..cells.len() as i64).contains(&k) => Ok(Some(k as usize)),
                _ => Err(PyValueError::new_err(format!(
                    "decide() returned {} for robot {me} at tick {tick}; expected an index into ctx.candidates (0 to {}) or None",
                    got.repr().map(|r| r.to_string()).unwrap_or_default(),
                    cells.len() as i64 - 1
                ))),
            }
        });
        match answer {
            Ok(k) => k.map(|k| Decision {
                target: cells[k],
                cost: costs[k] as essaim::cost::Cost,
            }),
            Err(e) => {
                if let Ok(mut f) = self.failure.lock() {
                    f.get_or_insert(e);
                }
                None
            }
        }
    }
}

/// What a Python strategy sees: a namespace of plain values and arrays.
fn context<'py>(
    py: Python<'py>,
    ctx: &DecisionContext<'_>,
    cells: &[Cell],
    costs: Vec<i64>,
) -> PyResult<Bound<'py, PyAny>> {
    let kw = PyDict::new(py);
    kw.set_item("robot", ctx.me)?;
    kw.set_item("tick", ctx.tick)?;
    kw.set_item("position", (ctx.position.x, ctx.position.y))?;
    kw.set_item("candidates", cell_array(py, cells.iter().copied())?)?;
    kw.set_item("costs", costs.into_pyarray(py))?;
    kw.set_item(
        "peers",
        id_cell_array(py, ctx.peers.iter().map(|p| (p.id, p.cell)))?,
    )?;
    kw.set_item(
        "peer_targets",
        id_cell_array(
            py,
            ctx.peers
                .iter()
                .filter_map(|p| p.intention.map(|t| (p.id, t))),
        )?,
    )?;
    kw.set_item(
        "heard_at",
        ctx.peers
            .iter()
            .map(|p| p.heard_at as i64)
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    kw.set_item("current_target", ctx.current_target.map(|c| (c.x, c.y)))?;
    kw.set_item("map", map_array(py, ctx.map)?)?;
    py.import("types")?
        .getattr("SimpleNamespace")?
        .call((), Some(&kw))
}

/// Cells as an `int64` array of (x, y) rows.
fn cell_array<'py>(
    py: Python<'py>,
    cells: impl Iterator<Item = Cell>,
) -> PyResult<Bound<'py, PyArray2<i64>>> {
    let flat: Vec<i64> = cells.flat_map(|c| [c.x as i64, c.y as i64]).collect();
    let n = flat.len() / 2;
    Ok(Array2::from_shape_vec((n, 2), flat)
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?
        .into_pyarray(py))
}

/// (id, cell) pairs as an `int64` array of (id, x, y) rows.
fn id_cell_array<'py>(
    py: Python<'py>,
    rows: impl Iterator<Item = (u32, Cell)>,
) -> PyResult<Bound<'py, PyArray2<i64>>> {
    let flat: Vec<i64> = rows
        .flat_map(|(id, c)| [id as i64, c.x as i64, c.y as i64])
        .collect();
    let n = flat.len() / 3;
    Ok(Array2::from_shape_vec((n, 3), flat)
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?
        .into_pyarray(py))
}

/// A robot's map as `uint8` (height, width): 0 unknown, 1 free, 2
/// obstacle, 3 conflict.
fn map_array<'py>(py: Python<'py>, map: &LocalMap) -> PyResult<Bound<'py, PyArray2<u8>>> {
    let d = map.dims();
    let v: Vec<u8> = (0..d.len()).map(|i| map.get_index(i) as u8).collect();
    grid_array(py, d, v)
}

fn grid_array<'py>(py: Python<'py>, d: Dims, v: Vec<u8>) -> PyResult<Bound<'py, PyArray2<u8>>> {
    Ok(
        Array2::from_shape_vec((d.height as usize, d.width as usize), v)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?
            .into_pyarray(py),
    )
}

/// The outcome as the dict `essaim run --format json` prints.
fn outcome_dict(py: Python<'_>, f: &Finished) -> PyResult<Py<PyAny>> {
    let text =
        serde_json::to_string(&f.outcome).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

/// A decision as Python sees it: (tick, target (x, y) or None, cost or None).
type DecisionSeen = (u64, Option<(u32, u32)>, Option<u32>);

/// A run being driven: stepping, or over.
enum State {
    Running(Box<CoreSimulation<'static>>),
    Over(Box<Finished>),
}

/// A simulation of one scenario, stepped from Python.
///
/// ``Simulation(path, strategy=None, seed=None, max_ticks=None,
/// fields=None)``: the scenario at `path` (a `.ron` scenario or a bare map
/// file) with the strategy it names, or `strategy` (a registered name or
/// an object with ``decide(ctx)``), `seed`, `max_ticks` and any scenario
/// fields by path (``{"comm.range": 20.0}``).
#[pyclass(unsendable, module = "essaim")]
struct Simulation {
    state: Option<State>,
    failure: Failure,
    /// Whether a Python strategy decides (then the run goes tick by tick,
    /// so that its failure stops it at once).
    python: bool,
    robots: usize,
    starts: Vec<Cell>,
    dims: Dims,
    true_map: Vec<u8>,
    /// The last tick run, once the run is over.
    last_tick: Option<u64>,
    /// The moves of robots driven from Python (``commanded=True``).
    commands: Option<essaim::pilot::Commands>,
    /// Headings a move may take: 4, or 8 with 8-connected movement.
    headings: usize,
}

/// Move codes: 0 stays, then the headings in this order (N, E, S, W,
/// NE, SE, SW, NW).
const HEADINGS: [Heading; 8] = Heading::ALL8;

impl Simulation {
    fn build(s: Scenario, strategy: Option<StrategyArg>, commanded: bool) -> PyResult<Simulation> {
        let failure: Failure = Arc::new(Mutex::new(None));
        let dims = s.grid.dims();
        let true_map = (0..dims.len())
            .map(|i| s.grid.is_obstacle(dims.cell(i)) as u8)
            .collect();
        let robots = s.starts.len();
        let starts = s.starts.iter().map(|p| p.cell).collect();
        let python = matches!(strategy, Some(StrategyArg::Python(_)));
        if commanded && strategy.is_some() {
            return Err(PyValueError::new_err(
                "a commanded simulation's robots take moves, not a strategy: give one or the other",
            ));
        }
        let headings = match s.movement {
            essaim::geom::Movement::Four => 4,
            essaim::geom::Movement::Eight => 8,
        };
        let mut sim =
            CoreSimulation::owning(s).map_err(|e| PyValueError::new_err(e.to_string()))?;
        if let Some(StrategyArg::Python(obj)) = strategy {
            let slot = failure.clone();
            sim = sim.with_strategy("python", move |_| {
                let obj = Python::attach(|py| obj.clone_ref(py));
                Box::new(PyStrategy {
                    obj,
                    failure: slot.clone(),
                })
            });
        }
        let commands = commanded.then(|| essaim::pilot::Commands::new(robots));
        if let Some(c) = &commands {
            sim = sim.with_commands(c);
        }
        Ok(Simulation {
            state: Some(State::Running(Box::new(sim))),
            failure,
            python,
            robots,
            starts,
            dims,
            true_map,
            last_tick: None,
            commands,
            headings,
        })
    }

    /// A Python strategy's failure, taken.
    fn failed(&self) -> Option<PyErr> {
        self.failure.lock().ok().and_then(|mut f| f.take())
    }

    fn running(&mut self) -> Option<&mut CoreSimulation<'static>> {
        match self.state.as_mut() {
            Some(State::Running(s)) => Some(s),
            _ => None,
        }
    }

    /// Steps up to `until` (to the end when `None`), tick by tick while a
    /// Python strategy might fail, and finishes the run once it is over.
    fn advance(&mut self, until: Option<u64>) -> PyResult<()> {
        let python = self.python;
        loop {
            let Some(sim) = self.running() else {
                return Ok(());
            };
            let next = sim.tick().map_or(0, |t| t + 1);
            if sim.is_done() || until.is_some_and(|u| next > u) {
                break;
            }
            match until {
                _ if python => sim.step(),
                Some(u) => sim.run_until(u),
                None => break, // finished below in one go
            }
            if let Some(e) = self.failed() {
                self.state = None;
                return Err(e);
            }
        }
        if until.is_none() || self.running().is_some_and(|s| s.is_done()) {
            self.finish();
        }
        Ok(())
    }

    fn finish(&mut self) {
        if let Some(State::Running(sim)) = self.state.take() {
            let f = sim.run();
            self.last_tick = Some(f.outcome.finished_ticks);
            self.state = Some(State::Over(Box::new(f)));
        }
    }

    fn commands(&self) -> PyResult<&essaim::pilot::Commands> {
        self.commands.as_ref().ok_or_else(|| {
            PyRuntimeError::new_err(
                "this simulation's robots follow a strategy: Simulation(..., commanded=True) takes moves",
            )
        })
    }

    /// Each body's true cell (its start before the first step).
    fn cells(&self) -> PyResult<Vec<Cell>> {
        Ok(match self.state()? {
            State::Running(s) => (0..self.robots)
                .map(|r| s.pose(r).map_or(self.starts[r], |p| p.cell))
                .collect(),
            State::Over(f) => f.poses.iter().map(|p| p.cell).collect(),
        })
    }

    fn state(&self) -> PyResult<&State> {
        self.state
            .as_ref()
            .ok_or_else(|| PyRuntimeError::new_err("this simulation stopped on an error"))
    }
}

#[pymethods]
impl Simulation {
    #[new]
    #[pyo3(signature = (path, strategy=None, seed=None, max_ticks=None, fields=None, commanded=false))]
    fn new(
        path: PathBuf,
        strategy: Option<&Bound<'_, PyAny>>,
        seed: Option<u64>,
        max_ticks: Option<u64>,
        fields: Option<&Bound<'_, PyDict>>,
        commanded: bool,
    ) -> PyResult<Simulation> {
        let strategy = strategy_arg(strategy)?;
        let s = scenario_with(load(&path)?, &strategy, seed, max_ticks, fields)?;
        Simulation::build(s, strategy, commanded)
    }

    /// A simulation of scenario text (RON, as a `.ron` file holds; map
    /// files it names are looked up from the working directory).
    #[staticmethod]
    #[pyo3(signature = (text, strategy=None, seed=None, max_ticks=None, fields=None, commanded=false))]
    fn from_ron(
        text: &str,
        strategy: Option<&Bound<'_, PyAny>>,
        seed: Option<u64>,
        max_ticks: Option<u64>,
        fields: Option<&Bound<'_, PyDict>>,
        commanded: bool,
    ) -> PyResult<Simulation> {
        let strategy = strategy_arg(strategy)?;
        let s = Scenario::from_ron(text, "<text>", Path::new(".")).map_err(scenario_error)?;
        let s = scenario_with(s, &strategy, seed, max_ticks, fields)?;
        Simulation::build(s, strategy, commanded)
    }

    /// Acts on the run between steps, as ``essaim::engine::Action``:
    /// ``"crash"``, ``"revive"``, ``"blackout_start"``, ``"blackout_end"``
    /// (with ``robot=``) or ``"close"``, ``"open"`` (with ``cell=(x, y)``,
    /// a cell of the true world). It takes effect first of the next tick
    /// and is traced there; one that does not fit the run (a robot crashed
    /// twice, a cell closed under a robot) is a ``ValueError``.
    #[pyo3(signature = (action, robot=None, cell=None))]
    fn act(&mut self, action: &str, robot: Option<u32>, cell: Option<(u32, u32)>) -> PyResult<()> {
        use essaim::engine::Action;
        let need_robot =
            || robot.ok_or_else(|| PyValueError::new_err(format!("{action} needs robot=")));
        let need_cell = || {
            cell.map(|(x, y)| Cell::new(x, y))
                .ok_or_else(|| PyValueError::new_err(format!("{action} needs cell=(x, y)")))
        };
        let a = match action {
            "crash" => Action::Crash(need_robot()?),
            "revive" => Action::Revive(need_robot()?),
            "blackout_start" => Action::BlackoutStart(need_robot()?),
            "blackout_end" => Action::BlackoutEnd(need_robot()?),
            "close" => Action::Close(need_cell()?),
            "open" => Action::Open(need_cell()?),
            other => {
                return Err(PyValueError::new_err(format!(
                    "no action {other:?}; expected crash, revive, blackout_start, blackout_end, close or open"
                )));
            }
        };
        match self.running() {
            Some(sim) => sim.act(a).map_err(|e| PyValueError::new_err(e.to_string())),
            None => Err(PyValueError::new_err("the run is over")),
        }
    }

    /// Robot `robot`'s latest decision: ``(tick, (x, y) or None, cost or
    /// None)``, or None before its first.
    fn last_decision(&self, robot: usize) -> PyResult<Option<DecisionSeen>> {
        Ok(match self.state()? {
            State::Running(s) => s
                .last_decision(robot)
                .map(|d| (d.tick, d.target.map(|c| (c.x, c.y)), d.cost)),
            State::Over(_) => None,
        })
    }

    /// The radio's counts so far: a dict of ``messages_sent``,
    /// ``messages_relayed``, ``messages_delivered``, ``messages_dropped``,
    /// ``bytes_sent``.
    fn radio<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let r = match self.state()? {
            State::Running(s) => s.radio(),
            State::Over(f) => essaim::engine::RadioCounters {
                messages_sent: f.outcome.messages_sent,
                messages_relayed: f.outcome.messages_relayed,
                messages_delivered: f.outcome.messages_delivered,
                messages_dropped: f.outcome.messages_dropped,
                bytes_sent: f.outcome.bytes_sent,
            },
        };
        d.set_item("messages_sent", r.messages_sent)?;
        d.set_item("messages_relayed", r.messages_relayed)?;
        d.set_item("messages_delivered", r.messages_delivered)?;
        d.set_item("messages_dropped", r.messages_dropped)?;
        d.set_item("bytes_sent", r.bytes_sent)?;
        Ok(d)
    }

    /// Gives robot `robot` of a commanded simulation its next move: 0
    /// stays, 1 to 4 go one cell N, E, S, W (5 to 8: NE, SE, SW, NW, with
    /// 8-connected movement). It begins at the robot's next tick.
    fn give(&self, robot: usize, move_code: usize) -> PyResult<()> {
        let c = self.commands()?;
        if robot >= self.robots {
            return Err(PyIndexError::new_err(format!(
                "no robot {robot}; the run has {}",
                self.robots
            )));
        }
        let m = match move_code {
            0 => essaim::pilot::Move::Stay,
            k if k <= self.headings => essaim::pilot::Move::Go(HEADINGS[k - 1]),
            k => {
                return Err(PyValueError::new_err(format!(
                    "move {k}; expected 0 (stay) to {} (the headings)",
                    self.headings
                )));
            }
        };
        c.give(robot, m);
        Ok(())
    }

    /// Whether robot `robot` has a move given and not yet over.
    fn pending(&self, robot: usize) -> PyResult<bool> {
        Ok(self.commands()?.pending(robot))
    }

    /// Whether every robot's moves are over.
    fn all_over(&self) -> PyResult<bool> {
        Ok(self.commands()?.all_over())
    }

    /// Moves a commanded robot may take: 5 (stay and 4 headings) or 9.
    #[getter]
    fn moves(&self) -> usize {
        self.headings + 1
    }

    /// Cells (free or obstacle) some robot knows.
    #[getter]
    fn known_cells(&self) -> PyResult<u64> {
        Ok(match self.state()? {
            State::Running(s) => s.known_cells(),
            State::Over(f) => f.union_map().known_count() as u64,
        })
    }

    /// Each robot's own map around its cell: ``uint8`` (robots, 2·half+1,
    /// 2·half+1), in the encoding of ``known_map``; cells past the map's
    /// edge read 2 (an obstacle: no robot crosses it).
    fn windows<'py>(
        &self,
        py: Python<'py>,
        half: usize,
    ) -> PyResult<Bound<'py, numpy::PyArray3<u8>>> {
        let side = 2 * half + 1;
        let poses = self.cells()?;
        let mut v = vec![2u8; self.robots * side * side];
        for (r, at) in poses.iter().enumerate() {
            let read = |m: &LocalMap, out: &mut [u8]| {
                for dy in 0..side {
                    for dx in 0..side {
                        let x = at.x as i64 + dx as i64 - half as i64;
                        let y = at.y as i64 + dy as i64 - half as i64;
                        if x >= 0
                            && y >= 0
                            && (x as u32) < self.dims.width
                            && (y as u32) < self.dims.height
                        {
                            out[dy * side + dx] = m.get(Cell::new(x as u32, y as u32)) as u8;
                        }
                    }
                }
            };
            let out = &mut v[r * side * side..(r + 1) * side * side];
            match self.state()? {
                State::Running(s) => match s.robot_map(r) {
                    Some(m) => read(m, out),
                    None => out.fill(0),
                },
                State::Over(f) => read(&f.maps[r], out),
            }
        }
        Ok(
            numpy::ndarray::Array3::from_shape_vec((self.robots, side, side), v)
                .map_err(|e| PyRuntimeError::new_err(e.to_string()))?
                .into_pyarray(py),
        )
    }

    /// Each body's true pose: ``int64`` (robots, 3), x, y and the heading
    /// (0 N, 1 E, 2 S, 3 W, 4 NE, 5 SE, 6 SW, 7 NW).
    fn poses<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        let poses: Vec<essaim::geom::Pose> = match self.state()? {
            State::Running(s) => (0..self.robots)
                .map(|r| {
                    s.pose(r).unwrap_or(essaim::geom::Pose {
                        cell: self.starts[r],
                        heading: Heading::E,
                    })
                })
                .collect(),
            State::Over(f) => f.poses.clone(),
        };
        let flat: Vec<i64> = poses
            .iter()
            .flat_map(|p| {
                let h = HEADINGS.iter().position(|&h| h == p.heading).unwrap_or(0);
                [p.cell.x as i64, p.cell.y as i64, h as i64]
            })
            .collect();
        Ok(Array2::from_shape_vec((self.robots, 3), flat)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?
            .into_pyarray(py))
    }

    /// Runs one tick (tick 0 at the first call).
    fn step(&mut self) -> PyResult<()> {
        let next = match self.state()? {
            State::Running(s) => s.tick().map_or(0, |t| t + 1),
            State::Over(_) => return Ok(()),
        };
        self.advance(Some(next))
    }

    /// Runs every tick up to and including `until`, or to the end.
    #[pyo3(signature = (until=None))]
    fn run(&mut self, until: Option<u64>) -> PyResult<()> {
        self.state()?;
        self.advance(until)
    }

    /// The last tick run (None before the first step).
    #[getter]
    fn tick(&self) -> PyResult<Option<u64>> {
        Ok(match self.state()? {
            State::Running(s) => s.tick(),
            State::Over(_) => self.last_tick,
        })
    }

    /// Whether the run is over.
    #[getter]
    fn done(&self) -> PyResult<bool> {
        Ok(match self.state()? {
            State::Running(s) => s.is_done(),
            State::Over(_) => true,
        })
    }

    /// Robots in the run.
    #[getter]
    fn robots(&self) -> usize {
        self.robots
    }

    /// The fraction of the reachable free cells the swarm knows.
    #[getter]
    fn explored_fraction(&self) -> PyResult<f64> {
        Ok(match self.state()? {
            State::Running(s) => s.explored_fraction(),
            State::Over(f) => f.outcome.explored_fraction,
        })
    }

    /// The outcome, the dict ``essaim.run`` returns; the run must be over.
    fn outcome(&mut self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        if let State::Running(s) = self.state()? {
            if !s.is_done() {
                return Err(PyRuntimeError::new_err(
                    "the run is not over: run() it to the end first",
                ));
            }
            self.finish();
        }
        match self.state()? {
            State::Over(f) => outcome_dict(py, f),
            State::Running(_) => unreachable!("finished above"),
        }
    }

    /// The true world, ``uint8`` (height, width): 0 free, 1 obstacle.
    fn true_map<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<u8>>> {
        grid_array(py, self.dims, self.true_map.clone())
    }

    /// Robot `robot`'s own map, ``uint8`` (height, width): 0 unknown, 1
    /// free, 2 obstacle, 3 conflict.
    fn known_map<'py>(&self, py: Python<'py>, robot: usize) -> PyResult<Bound<'py, PyArray2<u8>>> {
        if robot >= self.robots {
            return Err(PyIndexError::new_err(format!(
                "no robot {robot}; the run has {}",
                self.robots
            )));
        }
        match self.state()? {
            State::Running(s) => match s.robot_map(robot) {
                Some(m) => map_array(py, m),
                None => Ok(empty_known(py, self.dims)?),
            },
            State::Over(f) => map_array(py, &f.maps[robot]),
        }
    }

    /// What the swarm knows together (the join of every robot's map), in
    /// the encoding of ``known_map``.
    fn swarm_map<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<u8>>> {
        let union = match self.state()? {
            State::Running(s) => {
                let mut u: Option<LocalMap> = None;
                for r in 0..self.robots {
                    if let Some(m) = s.robot_map(r) {
                        match &mut u {
                            Some(u) => u.merge(m),
                            None => u = Some(m.clone()),
                        }
                    }
                }
                u
            }
            State::Over(f) => Some(f.union_map()),
        };
        match union {
            Some(u) => map_array(py, &u),
            None => empty_known(py, self.dims),
        }
    }

    /// Where each body truly stands: ``int64`` (robots, 2), x then y.
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        cell_array(py, self.cells()?.into_iter())
    }

    fn __repr__(&self) -> String {
        let at = match &self.state {
            Some(State::Running(s)) => s
                .tick()
                .map_or("not started".to_string(), |t| format!("at tick {t}")),
            Some(State::Over(_)) => "over".to_string(),
            None => "stopped on an error".to_string(),
        };
        format!("<essaim.Simulation of {} robots, {at}>", self.robots)
    }
}

fn empty_known(py: Python<'_>, d: Dims) -> PyResult<Bound<'_, PyArray2<u8>>> {
    grid_array(py, d, vec![0; d.len()])
}

/// Runs the scenario at `path` to the end; the outcome as a dict with
/// exactly the fields of ``essaim run --format json`` (the same
/// ``trace_hash`` for the same scenario and seed).
#[pyfunction]
#[pyo3(signature = (path, strategy=None, seed=None, max_ticks=None, fields=None))]
fn run(
    py: Python<'_>,
    path: PathBuf,
    strategy: Option<&Bound<'_, PyAny>>,
    seed: Option<u64>,
    max_ticks: Option<u64>,
    fields: Option<&Bound<'_, PyDict>>,
) -> PyResult<Py<PyAny>> {
    let strategy = strategy_arg(strategy)?;
    let s = scenario_with(load(&path)?, &strategy, seed, max_ticks, fields)?;
    match strategy {
        Some(StrategyArg::Python(_)) => {
            let mut sim = Simulation::build(s, strategy, false)?;
            sim.advance(None)?;
            sim.outcome(py)
        }
        _ => {
            // No Python in the run: it goes without the interpreter's lock.
            let finished = py.detach(move || CoreSimulation::owning(s).map(|sim| sim.run()));
            let f = finished.map_err(|e| PyValueError::new_err(e.to_string()))?;
            outcome_dict(py, &f)
        }
    }
}

/// The names ``strategy=`` accepts: the built-in strategies, then any
/// registered ones.
#[pyfunction]
fn strategies() -> Vec<String> {
    essaim::strategy::names()
}

/// Runs a sweep file (every job, on `jobs` threads, 0 for one per core)
/// into `out` (a temporary directory when None, removed after) and
/// returns its rows: one dict per run, the columns of ``results.csv``
/// (one key per axis of the sweep's ``vary`` too).
#[pyfunction]
#[pyo3(signature = (path, jobs=0, out=None))]
fn sweep(py: Python<'_>, path: PathBuf, jobs: usize, out: Option<PathBuf>) -> PyResult<Py<PyAny>> {
    use essaim::sweep::{self, RunOptions, Sweep};
    let sw = Sweep::from_file(&path).map_err(scenario_error)?;
    let (dir, temporary) = match out {
        Some(d) => (d, false),
        None => (
            std::env::temp_dir().join(format!(
                "essaim-py-sweep-{}-{}",
                std::process::id(),
                path.file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default()
            )),
            true,
        ),
    };
    let opts = RunOptions {
        out: dir.clone(),
        jobs,
        shard: None,
        on_progress: None,
    };
    let report = py.detach(|| sweep::run(&sw, &opts));
    if temporary {
        let _ = std::fs::remove_dir_all(&dir);
    }
    let report = report.map_err(scenario_error)?;
    let json = py.import("json")?;
    let rows = PyList::empty(py);
    for r in &report.rows {
        let text = serde_json::to_string(r).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        let d = json.call_method1("loads", (text,))?;
        for (p, v) in &r.axes {
            d.set_item(p, v)?;
        }
        rows.append(d)?;
    }
    Ok(rows.into_any().unbind())
}

/// The extension module; `essaim/__init__.py` re-exports it.
#[pymodule]
fn _essaim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(strategies, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_class::<Simulation>()?;
    m.add("ScenarioError", m.py().get_type::<ScenarioError>())?;
    m.add("StrategyError", m.py().get_type::<StrategyError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
