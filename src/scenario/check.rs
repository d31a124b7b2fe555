//! What a scenario must satisfy before it runs: the range of every field
//! (bounded by what the map and the run make meaningful, so that resource
//! use follows the map and the robots, never a number in a file), and the
//! robots' placement. Each section checks itself (`SensorSpec`,
//! `PlannerSpec`, `CommSpec`, the body, the faults, the robots); `check`
//! calls them in a fixed order, so that of several mistakes the same one
//! is reported first. Owns these checks; it runs nothing.

use super::*;
use crate::geom::Dims;

impl Scenario {
    /// Validates everything and places the robots.
    pub(super) fn check(&mut self) -> Result<(), ScenarioError> {
        let dims = self.grid.dims();
        if dims.len() > MAX_CELLS {
            return Err(self.invalid(format!(
                "the map has {} cells; at most {MAX_CELLS} are supported (cell indices travel in 30 bits)",
                dims.len()
            )));
        }
        if self.grid.free_count() == 0 {
            return Err(self.invalid("the map has no free cell"));
        }
        if let Some(m) = name_problem(&self.name) {
            return Err(self.invalid(m));
        }
        if let Some(o) = self.mapping.occupancy() {
            o.check().map_err(|m| self.invalid(m))?;
        }
        strategy::by_name(&self.strategy).map_err(|source| ScenarioError::Strategy {
            path: self.origin.clone(),
            source,
        })?;
        let diagonal = f64::from(dims.width).hypot(f64::from(dims.height)).ceil();
        let invalid = |m: String| self.invalid(m);
        self.sensor.check_radius(diagonal).map_err(invalid)?;
        self.planner.check_unknown_cost().map_err(invalid)?;
        self.check_targets().map_err(invalid)?;
        self.sensor.noise.check().map_err(invalid)?;
        self.planner.check_max_move().map_err(invalid)?;
        self.sensor.check_model().map_err(invalid)?;
        self.comm
            .check_within(diagonal, self.max_ticks)
            .map_err(invalid)?;
        if self.isolation.ticks > 0 && self.isolation.backoff == 0 {
            return Err(self.invalid(
                "isolation.backoff is 0; expected at least 1 (1: no hysteresis, 2: each return doubles the silence before the next)",
            ));
        }
        if !(1..=MAX_STEP_PRICE).contains(&self.costs.step)
            || !(1..=MAX_STEP_PRICE).contains(&self.costs.frontier_step)
        {
            return Err(self.invalid(format!(
                "costs: (step: {}, frontier_step: {}); each must be 1 to {MAX_STEP_PRICE} (they are prices relative to each other, and a wavefront keeps one bucket per unit of the dearest step)",
                self.costs.step, self.costs.frontier_step
            )));
        }
        self.check_body().map_err(invalid)?;
        self.check_known().map_err(invalid)?;
        let n = match &self.robots {
            RobotsSpec::At(v) => v.len(),
            RobotsSpec::Around { count, .. } => *count,
        };
        check_faults(&self.faults, n).map_err(invalid)?;
        self.comm.check_blackouts(n, dims).map_err(invalid)?;
        self.comm.check_protocol_parameters().map_err(invalid)?;
        if self.body.diagonal_ticks == Some(0) {
            return Err(self.invalid(
                "body.diagonal_ticks is Some(0); a diagonal step takes at least 1 tick (or None: move_ticks × 99/70)",
            ));
        }
        if let Redecide::Every(0) = self.redecide {
            return Err(self.invalid("redecide: Every(0); expected a period of at least 1 tick"));
        }
        let cells = self.start_cells()?;
        self.check_starts(&cells)?;
        self.starts = cells
            .into_iter()
            .map(|cell| Pose {
                cell,
                heading: Heading::E,
            })
            .collect();
        Ok(())
    }

    /// `targets: unknown` needs what it plans with.
    fn check_targets(&self) -> Result<(), String> {
        if self.targets == crate::strategy::Targets::Unknown {
            if self.planner.unknown_cost.is_none() {
                return Err(
                    "targets: unknown needs optimistic planning, a path ending in an unknown cell: add planner: (unknown_cost: Some(1)) (CLI --unknown-cost 1)"
                        .to_string(),
                );
            }
            if self.movement != crate::geom::Movement::Four {
                return Err(
                    "targets: unknown is for movement: four (its candidates are the unknown cells 4-adjacent to a known free cell)"
                        .to_string(),
                );
            }
        }
        Ok(())
    }

    /// The body: its size and what a wide body needs, its timing, its drift.
    fn check_body(&self) -> Result<(), String> {
        if self.body.size != 1 {
            let k = self.body.size;
            if k.is_multiple_of(2) || k > 9 {
                return Err(format!(
                    "body.size is {k}; expected an odd number of cells from 1 to 9 (a body is centred on its cell)"
                ));
            }
            if self.movement != crate::geom::Movement::Four {
                return Err(format!(
                    "body.size {k} needs movement: four (a wide body's diagonal steps are not modelled)"
                ));
            }
            let need = f64::from(self.body.half() + 1);
            if self.sensor.model != SensorModel::LineOfSight || self.sensor.radius < need {
                return Err(format!(
                    "body.size {k} needs a line_of_sight sensor of radius at least {need}, to see past its own body"
                ));
            }
        }
        if self.body.move_ticks == 0 {
            return Err("body.move_ticks is 0; a cell step takes at least 1 tick".into());
        }
        for (name, p) in [
            ("slip", self.body.slip),
            ("heading_error", self.body.heading_error),
        ] {
            if !(0.0..1.0).contains(&p) {
                return Err(format!(
                    "body.{name} is {p}; expected a probability from 0 (a body that knows where it is) up to, not including, 1"
                ));
            }
        }
        Ok(())
    }

    /// The floor plan's rectangles lie inside the map.
    fn check_known(&self) -> Result<(), String> {
        let dims = self.grid.dims();
        for &(x0, y0, x1, y1) in &self.known {
            if x0 > x1 || y0 > y1 || x1 >= dims.width || y1 >= dims.height {
                return Err(format!(
                    "known: ({x0}, {y0}, {x1}, {y1}) is not a rectangle inside the {}x{} map; expected (x0, y0, x1, y1) with x0 <= x1 < width and y0 <= y1 < height",
                    dims.width, dims.height
                ));
            }
        }
        Ok(())
    }

    /// The robots' start cells, as listed or placed around a start.
    fn start_cells(&self) -> Result<Vec<Cell>, ScenarioError> {
        let dims = self.grid.dims();
        let cells: Vec<Cell> = match &self.robots {
            RobotsSpec::At(list) => {
                if list.is_empty() {
                    return Err(self.invalid("robots: At([]) lists no robot"));
                }
                list.iter().map(|&(x, y)| Cell::new(x, y)).collect()
            }
            RobotsSpec::Around { count, start } => {
                let s = Cell::new(start.0, start.1);
                if *count == 0 {
                    return Err(self.invalid("robots: Around(count: 0, ..) places no robot"));
                }
                if !dims.contains(s) {
                    return Err(self.invalid(format!(
                        "robots start cell {s} is outside the {}x{} map",
                        dims.width, dims.height
                    )));
                }
                if self.grid.is_obstacle(s) {
                    return Err(self.invalid(format!("robots start cell {s} is an obstacle")));
                }
                let half = self.body.half();
                if half > 0 && !self.grid.fits(s, half) {
                    return Err(self.invalid(format!(
                        "robots start cell {s}: a {k}×{k} body centred there covers a wall or the map's edge",
                        k = self.body.size
                    )));
                }
                let placed = if half == 0 {
                    self.grid.bfs_order(s, *count)
                } else {
                    self.grid.bfs_order_sized(s, *count, half)
                };
                if placed.len() < *count && half > 0 {
                    return Err(self.invalid(format!(
                        "{count} robots asked around {s}, but only {} bodies of {k}×{k} cells fit apart from each other in reach of it",
                        placed.len(),
                        k = self.body.size
                    )));
                }
                if placed.len() < *count {
                    return Err(self.invalid(format!(
                        "{count} robots asked around {s}, but only {} free cells are reachable from it",
                        placed.len()
                    )));
                }
                placed
            }
        };
        Ok(cells)
    }

    /// Every start cell is free, holds its body, is no other robot's, and
    /// all are connected.
    fn check_starts(&self, cells: &[Cell]) -> Result<(), ScenarioError> {
        let dims = self.grid.dims();
        for (r, &c) in cells.iter().enumerate() {
            let robot_err = |problem: String| ScenarioError::Robot {
                path: self.origin.clone(),
                robot: r,
                cell: c,
                problem,
            };
            if !dims.contains(c) {
                return Err(robot_err(format!(
                    "outside the {}x{} map",
                    dims.width, dims.height
                )));
            }
            if self.grid.is_obstacle(c) {
                return Err(robot_err("the cell is an obstacle".into()));
            }
            let half = self.body.half();
            if half > 0 {
                let k = self.body.size;
                let Some(cover) = self.grid.footprint(c, half) else {
                    return Err(robot_err(format!(
                        "a {k}×{k} body centred there crosses the map's edge"
                    )));
                };
                let cover: Vec<Cell> = cover.collect();
                if let Some(w) = cover.iter().find(|&&x| self.grid.is_obstacle(x)) {
                    return Err(robot_err(format!("its {k}×{k} body covers a wall at {w}")));
                }
                if self.traffic.robots_block
                    && let Some(o) = cells[..r].iter().position(|&d| {
                        d.x.abs_diff(c.x) <= 2 * half && d.y.abs_diff(c.y) <= 2 * half
                    })
                {
                    return Err(robot_err(format!(
                        "its {k}×{k} body overlaps robot {o}'s at {}",
                        cells[o]
                    )));
                }
            }
            if self.traffic.robots_block
                && let Some(o) = cells[..r].iter().position(|&d| d == c)
            {
                return Err(robot_err(format!(
                    "robot {o} already starts there (robots share cells only with `traffic: (robots_block: false)`)"
                )));
            }
        }
        let (reach, _) = self.grid.reachable_from(&cells[..1]);
        if let Some(r) = cells.iter().position(|&c| !reach[dims.index(c)]) {
            return Err(ScenarioError::Robot {
                path: self.origin.clone(),
                robot: r,
                cell: cells[r],
                problem: format!(
                    "cannot reach robot 0 at {}: the start cells are walled off from each other",
                    cells[0]
                ),
            });
        }
        if cells.len() > u16::MAX as usize {
            return Err(self.invalid("too many robots (the wire format numbers them in 16 bits)"));
        }
        Ok(())
    }
}

impl SensorSpec {
    /// A line-of-sight radius that sees its neighbours and is no larger
    /// than the map (`diagonal`) or the supported maximum.
    fn check_radius(&self, diagonal: f64) -> Result<(), String> {
        if self.model == SensorModel::LineOfSight
            && !(self.radius >= 1.0 && self.radius.is_finite())
        {
            return Err(format!(
                "sensor.radius is {}; a line-of-sight sensor needs at least 1 to see its neighbours (use model: bump for a robot without range sensing)",
                self.radius
            ));
        }
        // Beyond the map's diagonal a radius sees nothing more, and the
        // sensor's offset table grows with its square.
        if self.model == SensorModel::LineOfSight && self.radius > diagonal {
            return Err(format!(
                "sensor.radius is {}; at most the map's diagonal, {diagonal}, is meaningful (the sensor then sees every cell in line of sight)",
                self.radius
            ));
        }
        // Every sensing traces a ray to each cell within the radius: past
        // this, one step of one robot costs more than whole runs do.
        if self.model == SensorModel::LineOfSight && self.radius > MAX_SENSOR_RADIUS {
            return Err(format!(
                "sensor.radius is {}; at most {MAX_SENSOR_RADIUS} cells are supported (each sensing traces a ray to every cell within the radius)",
                self.radius
            ));
        }
        Ok(())
    }

    /// The rays' and the square's sizes.
    fn check_model(&self) -> Result<(), String> {
        match self.model {
            SensorModel::Rays { count, range, .. } => {
                if count != 4 && count != 8 {
                    return Err(format!(
                        "sensor: rays(count: {count}, ..); count must be 4 (the axes) or 8 (axes and diagonals)"
                    ));
                }
                if range == 0 || f64::from(range) > MAX_SENSOR_RADIUS {
                    return Err(format!(
                        "sensor: rays(range: {range}, ..); the range must be 1 to {MAX_SENSOR_RADIUS} cells"
                    ));
                }
            }
            SensorModel::Square { half } => {
                if half == 0 || f64::from(half) > MAX_SENSOR_RADIUS {
                    return Err(format!(
                        "sensor: square(half: {half}); half the side must be 1 to {MAX_SENSOR_RADIUS} cells"
                    ));
                }
            }
            SensorModel::LineOfSight | SensorModel::Bump | SensorModel::Registered(_) => {}
        }
        Ok(())
    }
}

impl PlannerSpec {
    /// A step onto an unknown cell has a price in range.
    fn check_unknown_cost(&self) -> Result<(), String> {
        if let Some(k) = self.unknown_cost
            && !(1..=MAX_STEP_PRICE).contains(&k)
        {
            return Err(format!(
                "planner: (unknown_cost: Some({k})); a step onto an unknown cell must cost 1 to {MAX_STEP_PRICE}"
            ));
        }
        Ok(())
    }

    /// A move order covers at least one cell.
    fn check_max_move(&self) -> Result<(), String> {
        if self.max_move == Some(0) {
            return Err(
                "planner: (max_move: Some(0)); a move order covers at least one cell (None: a whole leg)"
                    .to_string(),
            );
        }
        Ok(())
    }
}

impl CommSpec {
    /// The protocol's radius within the map (`diagonal`), the range, the
    /// loss and bandwidth settings, and delays no longer than the run.
    fn check_within(&self, diagonal: f64, max_ticks: u64) -> Result<(), String> {
        if let crate::net::ProtocolSpec::Radius { radius } = self.protocol
            && f64::from(radius) > diagonal
        {
            return Err(format!(
                "comm.protocol: radius(radius: {radius}); at most the map's diagonal, {diagonal}, is meaningful (a larger square holds no more cells)"
            ));
        }
        if !(self.range >= 0.0 && self.range.is_finite()) {
            return Err(format!(
                "comm.range is {}; expected a distance in cells, 0 or more",
                self.range
            ));
        }
        self.check()?;
        // A delay longer than the run means the message never arrives: a
        // typo, not an experiment.
        for (what, v) in [
            ("latency", self.latency),
            ("jitter", self.jitter),
            ("period", self.period),
        ] {
            if v > max_ticks {
                return Err(format!(
                    "comm.{what} is {v} ticks, longer than the whole run (max_ticks {}); expected at most max_ticks",
                    max_ticks
                ));
            }
        }
        if self.period == 0 {
            return Err("comm.period is 0; expected at least 1 tick between broadcasts".into());
        }
        Ok(())
    }

    /// Blackouts that start before they end, on robots that exist (`n`) and
    /// rectangles inside the map.
    fn check_blackouts(&self, n: usize, dims: Dims) -> Result<(), String> {
        for b in &self.blackouts {
            let (from, to) = match *b {
                Blackout::Robot { from, to, .. } | Blackout::Area { from, to, .. } => (from, to),
            };
            if from > to {
                return Err(format!(
                    "comm.blackouts: {b:?} ends before it starts; expected from <= to (ticks from..=to)"
                ));
            }
            match *b {
                Blackout::Robot { robot, .. } if robot as usize >= n => {
                    return Err(format!(
                        "comm.blackouts: {b:?} names robot {robot}, but the scenario has {n} robots (0..{n})"
                    ));
                }
                Blackout::Area {
                    rect: (x0, y0, x1, y1),
                    ..
                } if x0 > x1 || y0 > y1 || x1 >= dims.width || y1 >= dims.height => {
                    return Err(format!(
                        "comm.blackouts: {b:?}: the rectangle is not inside the {}x{} map; expected (x0, y0, x1, y1) with x0 <= x1 < width and y0 <= y1 < height",
                        dims.width, dims.height
                    ));
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// The protocol's periods, timeouts and sizes are at least 1.
    fn check_protocol_parameters(&self) -> Result<(), String> {
        let zero = |what: &str| {
            format!(
                "comm.protocol: {} has {what} 0; expected at least 1",
                self.protocol.name()
            )
        };
        match self.protocol {
            ProtocolSpec::Full { period: 0 } | ProtocolSpec::AntiEntropy { period: 0 } => {
                return Err(zero("period"));
            }
            ProtocolSpec::Buffer { k: 0 } => return Err(zero("k (deltas kept)")),
            ProtocolSpec::Nack {
                period,
                history,
                timeout,
            } if period == 0 || history == 0 || timeout == 0 => {
                return Err(zero(if period == 0 {
                    "period"
                } else if history == 0 {
                    "history"
                } else {
                    "timeout"
                }));
            }
            ProtocolSpec::Ack { period, timeout } if period == 0 || timeout == 0 => {
                return Err(zero(if period == 0 { "period" } else { "timeout" }));
            }
            _ => {}
        }
        Ok(())
    }
}

/// Crashes name robots that exist (`n`); lost acknowledgements have a
/// probability below 1.
fn check_faults(faults: &[Fault], n: usize) -> Result<(), String> {
    for f in faults {
        match *f {
            Fault::Crash { robot, .. } if robot >= n => {
                return Err(format!(
                    "faults: Crash(robot: {robot}, ..) but the scenario has {n} robots (0..{n})"
                ));
            }
            Fault::AckLoss(p) if !(0.0..1.0).contains(&p) => {
                return Err(format!(
                    "faults: AckLoss({p}); expected a probability in 0..1 (1 would lose every answer)"
                ));
            }
            _ => {}
        }
    }
    Ok(())
}

/// Characters a spreadsheet takes for the start of a formula when a CSV
/// cell begins with one.
const FORMULA_START: [char; 4] = ['=', '+', '-', '@'];

/// Why `name` cannot name a scenario: it is printed on terminals, written
/// into CSV files read by spreadsheets and into HTML pages, so a control
/// character (a terminal escape) or a formula's first character is
/// refused rather than passed on.
pub(super) fn name_problem(name: &str) -> Option<String> {
    if let Some(c) = name.chars().find(|c| c.is_control()) {
        return Some(format!(
            "name {name:?} holds the control character U+{:04X}; a name is printed on terminals, so it may hold none",
            c as u32
        ));
    }
    if name.starts_with(FORMULA_START) {
        return Some(format!(
            "name {name:?} starts with `{}`, which a spreadsheet reading results.csv takes for a formula; start it with a letter or a digit",
            name.chars().next().unwrap_or('=')
        ));
    }
    None
}

/// A name made from a file's name, with what [`name_problem`] refuses
/// replaced by `_`.
pub(super) fn name_from_file(stem: &str) -> String {
    let mut n: String = stem
        .chars()
        .map(|c| if c.is_control() { '_' } else { c })
        .collect();
    if n.starts_with(FORMULA_START) {
        n.insert(0, '_');
    }
    n
}
