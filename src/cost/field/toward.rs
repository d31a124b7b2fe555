//! Searches toward one target cell: A* on Dial's buckets, stopped once no
//! cell left can lie on a cheapest path (what a robot needs to walk another
//! robot's path, or a path no field covers). Part of [`DistanceField`]; it
//! may not read the true world.

use super::{DistanceField, General, Relax, Steps, Uniform4};
use crate::cost::{Cost, CostModel};
use crate::geom::{Cell, FastDiv};
use crate::map::LocalMap;

impl DistanceField {
    /// The cost from `source` to `target`, by a search ordered by cost
    /// plus the model's lower bound to `target` (A* on Dial's buckets) that
    /// stops only once no cell left could lie on a cheapest path: every
    /// cell on a cheapest path then holds its final cost, and so
    /// [`path_to`](Self::path_to) gives the path a full field gives (a
    /// cell whose cost reads one step cheaper than its successor's is one
    /// of them). A robot asked to make way walks the asker's path this way
    /// rather than over a wavefront to the target's level, which would
    /// cover the whole disc the path's cost spans (`cargo bench --bench
    /// costs -- peer_path`).
    pub fn compute_toward(
        &mut self,
        map: &LocalMap,
        model: CostModel,
        source: Cell,
        avoid: &[Cell],
        target: Cell,
    ) -> Option<Cost> {
        let dims = map.dims();
        if !dims.contains(source) || !dims.contains(target) {
            self.start(map, source, 2, 0);
            return None;
        }
        if model.uniform4() {
            // The default model's steps and bound by index arithmetic,
            // without the general stepper's iterator or a division per
            // bound (`cargo bench --bench costs -- peer_path`).
            let width = dims.width as usize;
            let div = FastDiv::new(width as u64);
            let (tx, ty) = (target.x as usize, target.y as usize);
            let w = model.step;
            let h = move |i: usize| {
                let y = div.div(i as u64) as usize;
                let x = i - y * width;
                (x.abs_diff(tx) + y.abs_diff(ty)) as Cost * w
            };
            let steps = Uniform4 {
                w,
                width,
                height: dims.height as usize,
            };
            return self.toward(map, &steps, model, source, avoid, target, h);
        }
        let h = |i: usize| model.heuristic(dims.cell(i), target);
        self.toward(map, &General(model), model, source, avoid, target, h)
    }

    /// The search loop of [`compute_toward`](Self::compute_toward), for one
    /// way of stepping and its bound `h` (consistent, in cost units).
    #[allow(clippy::too_many_arguments)]
    fn toward(
        &mut self,
        map: &LocalMap,
        steps: &impl Steps,
        model: CostModel,
        source: Cell,
        avoid: &[Cell],
        target: Cell,
        h: impl Fn(usize) -> Cost,
    ) -> Option<Cost> {
        let dims = map.dims();
        let div = FastDiv::new(dims.width as u64);
        // Keyed by f = cost + bound: a step raises f by at most its cost
        // plus what the bound may grow by over it (as much again, the
        // bound being consistent), and never lowers it.
        let nb = 2 * model.max_step() as usize + 1;
        let s = dims.index(source);
        let f0 = h(s);
        self.start(map, source, nb, f0 as usize % nb);
        self.mark_avoided(avoid);
        let t = dims.index(target);
        let mut best: Option<Cost> = None;
        let mut pending = 1usize;
        let mut f = f0;
        while pending > 0 && best.is_none_or(|b| f <= b) {
            let slot = f as usize % nb;
            let mut bucket = std::mem::take(&mut self.buckets[slot]);
            let mut k = 0;
            while k < bucket.len() {
                let i = bucket[k] as usize;
                k += 1;
                let d = self.dist[i];
                if d + h(i) != f {
                    continue; // stale: reached cheaper later
                }
                if i == t {
                    best = Some(d);
                    continue; // nothing beyond the target is needed
                }
                let mut relax = Relax {
                    dist: &mut self.dist,
                    touched: &mut self.touched,
                    buckets: &mut self.buckets,
                    current: &mut bucket,
                    slot,
                    key: f,
                    bound: &h,
                    pending: &mut pending,
                };
                let y = div.div(i as u64) as u32;
                let c = Cell::new(i as u32 - y * dims.width, y);
                steps.each(map, i, c, d, &mut relax);
            }
            pending -= k;
            bucket.clear();
            self.buckets[slot] = bucket;
            f += 1;
        }
        self.clear_avoided(avoid);
        best
    }
}
