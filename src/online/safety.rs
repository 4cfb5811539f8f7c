//! The invariant of `docs/design.md` (decision 18): a committed trajectory keeps its keep-out
//! distance from every cell that is not known free, and from every moving obstacle's return by a
//! margin that grows with the time since it was seen.

use nalgebra::Point3;

use crate::grid::GridIndex;
use crate::grid::occupancy::{CellState, OccupancyMap};
use crate::quadsim::TimedReference;

/// Slack added to every ball checked, m: covers the follower's Hermite interpolation between
/// reference samples (well under a millimetre off the chord at the spacing used) and rounding.
pub const CHECK_SLACK_M: f64 = 0.01;

/// A return in a cell the map had seen free again and again: something moved there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MoverReturn {
    /// Where, world ENU, metres.
    pub point: Point3<f64>,
    /// When it was seen, s.
    pub t_s: f64,
}

/// Why a trajectory is not safe on a belief.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Violation {
    /// The ball around `point` reaches a cell that is not known free.
    NotKnownFree {
        /// The trajectory point, metres.
        point: Point3<f64>,
        /// The cell reached.
        cell: [i64; 3],
    },
    /// The trajectory comes within the growing margin of a moving obstacle's return.
    NearMover {
        /// The trajectory point, metres.
        point: Point3<f64>,
        /// The time it is there, s.
        t_s: f64,
    },
}

/// What a committed trajectory is checked against: the belief map, the cells taken as free
/// around the start (the vehicle's own volume), and the movers' returns.
pub struct Belief<'a> {
    /// The map.
    pub map: &'a OccupancyMap,
    /// Cells around the take-off point, free unless the map has seen them occupied.
    pub start_cells: &'a [GridIndex],
    /// Moving obstacles' returns.
    pub movers: &'a [MoverReturn],
    /// The distance kept from every cell that is not known free, m.
    pub keep_out_m: f64,
    /// The assumed top speed of a mover, m/s.
    pub mover_speed_mps: f64,
    /// How long a mover's margin grows after its return was seen, s.
    pub mover_horizon_s: f64,
}

impl Belief<'_> {
    /// Whether `cell` may be flown through.
    pub fn is_free(&self, cell: GridIndex) -> bool {
        match self.map.state(cell) {
            CellState::Free => true,
            CellState::Occupied => false,
            CellState::Unknown => self.start_cells.contains(&cell),
        }
    }

    /// `Ok` when every cell the open ball of `radius_m` around `p` reaches is free
    /// ([`Belief::is_free`]); space outside the map is unknown.
    ///
    /// # Errors
    /// The first cell that is not, as [`Violation::NotKnownFree`].
    pub fn ball_is_free(&self, p: Point3<f64>, radius_m: f64) -> Result<(), Violation> {
        let res = self.map.resolution_m();
        let origin = self.map.origin();
        let dims = self.map.dims();
        let lo = [0, 1, 2].map(|a| ((p[a] - radius_m - origin[a]) / res).floor() as i64);
        let hi = [0, 1, 2].map(|a| ((p[a] + radius_m - origin[a]) / res).floor() as i64);
        let r2 = radius_m * radius_m;
        for k in lo[2]..=hi[2] {
            for j in lo[1]..=hi[1] {
                for i in lo[0]..=hi[0] {
                    let c = [i, j, k];
                    // Squared distance from p to the cell's box.
                    let mut d2 = 0.0;
                    for a in 0..3 {
                        let min = origin[a] + c[a] as f64 * res;
                        let d = (min - p[a]).max(p[a] - (min + res)).max(0.0);
                        d2 += d * d;
                    }
                    if d2 >= r2 {
                        continue;
                    }
                    let inside = (0..3).all(|a| c[a] >= 0 && c[a] < i64::from(dims[a]));
                    if !inside || !self.is_free(GridIndex::new(i as u32, j as u32, k as u32)) {
                        return Err(Violation::NotKnownFree { point: p, cell: c });
                    }
                }
            }
        }
        Ok(())
    }

    /// Checks `reference` from time `from_s` on, densely: the ball of the keep-out distance
    /// grown by half of each step between samples around each step's midpoint, and the growing
    /// margin from every mover's return at the step's later time (grown for at most
    /// `mover_horizon_s`).
    ///
    /// # Errors
    /// The first [`Violation`] along the trajectory.
    pub fn check(&self, reference: &TimedReference, from_s: f64) -> Result<(), Violation> {
        let first = reference
            .t_s
            .partition_point(|&t| t <= from_s)
            .saturating_sub(1);
        let n = reference.t_s.len();
        if n == 1 {
            return self.ball_is_free(reference.position[0], self.keep_out_m + CHECK_SLACK_M);
        }
        for k in first..n - 1 {
            let (a, b) = (reference.position[k], reference.position[k + 1]);
            let mid = nalgebra::center(&a, &b);
            let half = 0.5 * (b - a).norm() + CHECK_SLACK_M;
            self.ball_is_free(mid, self.keep_out_m + half)?;
            let t = reference.t_s[k + 1];
            for m in self.movers {
                let grown = (t - m.t_s).clamp(0.0, self.mover_horizon_s);
                let margin = self.keep_out_m + half + self.mover_speed_mps * grown;
                if (mid - m.point).norm_squared() < margin * margin {
                    return Err(Violation::NearMover { point: mid, t_s: t });
                }
            }
        }
        Ok(())
    }
}
