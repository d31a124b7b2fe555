//! Sensor noise (study 2.3: a cell seen free by one robot and obstacle by
//! another comes from imperfect sensing): each cell a range sensor reports
//! is misread with a probability that may grow with its distance. Part of
//! the world, drawn from each robot's own noise stream; the pilot only
//! ever sees the misread value. It may not touch a pilot or the radio.

use crate::map::CellState;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// How a sensor misreads: `sensor: (..., noise: (false_free: p,
/// false_obstacle: q, per_cell: r))`. An obstacle is read free with
/// probability `p + r·d`, a free cell read as an obstacle with `q + r·d`,
/// `d` the cell's distance from the robot in cells (capped at 1). The cell
/// a robot stands on is never misread (it is there), nor is the wall it
/// bumps into (it touched it). All zero, the default, is the perfect
/// sensor: no draw is made at all.
///
/// ```
/// use essaim::world::SensorNoise;
/// let n = SensorNoise { false_free: 0.0, false_obstacle: 0.05, per_cell: 0.01 };
/// assert_eq!(n.false_obstacle_at(3.0), 0.08);
/// assert!(!n.is_off());
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorNoise {
    /// Probability that an obstacle is read free.
    pub false_free: f64,
    /// Probability that a free cell is read as an obstacle.
    pub false_obstacle: f64,
    /// Added to both per cell of distance from the robot.
    pub per_cell: f64,
}

impl SensorNoise {
    /// The perfect sensor.
    pub fn is_off(&self) -> bool {
        self.false_free == 0.0 && self.false_obstacle == 0.0 && self.per_cell == 0.0
    }

    /// The probability of reading an obstacle free at `distance` cells.
    pub fn false_free_at(&self, distance: f64) -> f64 {
        (self.false_free + self.per_cell * distance).min(1.0)
    }

    /// The probability of reading a free cell as an obstacle at `distance`.
    pub fn false_obstacle_at(&self, distance: f64) -> f64 {
        (self.false_obstacle + self.per_cell * distance).min(1.0)
    }

    /// What the sensor reports for a cell whose true state is `truth`, at
    /// `distance` cells, drawing from `rng` (one draw, only when the
    /// probability is above zero).
    pub fn read(&self, truth: CellState, distance: f64, rng: &mut ChaCha8Rng) -> CellState {
        let (p, wrong) = match truth {
            CellState::Obstacle => (self.false_free_at(distance), CellState::Free),
            CellState::Free => (self.false_obstacle_at(distance), CellState::Obstacle),
            other => return other,
        };
        if p > 0.0 && rng.random::<f64>() < p {
            wrong
        } else {
            truth
        }
    }

    /// Why this noise cannot be used, if it cannot.
    pub fn check(&self) -> Result<(), String> {
        for (name, v) in [
            ("false_free", self.false_free),
            ("false_obstacle", self.false_obstacle),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return Err(format!(
                    "sensor.noise.{name} is {v}; a probability is 0 to 1"
                ));
            }
        }
        if !(self.per_cell.is_finite() && self.per_cell >= 0.0 && self.per_cell <= 1.0) {
            return Err(format!(
                "sensor.noise.per_cell is {}; expected 0 to 1 (added per cell of distance)",
                self.per_cell
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn the_misread_rate_is_within_three_sigma_of_p() {
        let n = SensorNoise {
            false_free: 0.02,
            false_obstacle: 0.05,
            per_cell: 0.01,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let draws = 200_000;
        for (truth, d, p) in [
            (CellState::Free, 0.0, 0.05),
            (CellState::Free, 2.0, 0.07),
            (CellState::Obstacle, 1.0, 0.03),
        ] {
            let wrong = (0..draws)
                .filter(|_| n.read(truth, d, &mut rng) != truth)
                .count() as f64;
            let sigma = (draws as f64 * p * (1.0 - p)).sqrt();
            assert!(
                (wrong - draws as f64 * p).abs() < 3.0 * sigma,
                "{truth:?} at {d}: {wrong} misreads of {draws}, expected {}",
                draws as f64 * p
            );
        }
        // No noise: no draw, the stream untouched.
        let mut a = ChaCha8Rng::seed_from_u64(4);
        let b = a.clone();
        assert_eq!(
            SensorNoise::default().read(CellState::Free, 5.0, &mut a),
            CellState::Free
        );
        assert_eq!(a, b);
    }

    #[test]
    fn bad_probabilities_are_refused() {
        let bad = SensorNoise {
            false_free: 1.5,
            ..SensorNoise::default()
        };
        assert!(bad.check().unwrap_err().contains("false_free is 1.5"));
        let bad = SensorNoise {
            per_cell: f64::NAN,
            ..SensorNoise::default()
        };
        assert!(bad.check().is_err());
    }
}
