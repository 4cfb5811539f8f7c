//! Planner configuration.

use dastar_grid::OutsideCells;

use crate::{PlanError, Result};

/// Which neighbours a search step may reach.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Connectivity {
    /// Face neighbours only (cost 1 cell).
    Six,
    /// Face and edge neighbours (cost 1, √2).
    Eighteen,
    /// Face, edge and corner neighbours (cost 1, √2, √3). The default, as in the paper and the
    /// MovingAI voxel benchmarks.
    #[default]
    TwentySix,
}

impl Connectivity {
    /// The connectivity with `n` neighbours (6, 18 or 26).
    ///
    /// # Errors
    /// [`PlanError::InvalidConfig`] for any other `n`.
    pub fn from_neighbours(n: u32) -> Result<Self> {
        match n {
            6 => Ok(Self::Six),
            18 => Ok(Self::Eighteen),
            26 => Ok(Self::TwentySix),
            _ => Err(PlanError::InvalidConfig {
                field: "connectivity",
                reason: format!("must be 6, 18 or 26, got {n}"),
            }),
        }
    }

    /// The number of neighbours, 6, 18 or 26.
    pub fn neighbours(self) -> u32 {
        match self {
            Self::Six => 6,
            Self::Eighteen => 18,
            Self::TwentySix => 26,
        }
    }

    /// The most axes one step may change: 1, 2 or 3.
    pub(crate) fn max_axes(self) -> u32 {
        match self {
            Self::Six => 1,
            Self::Eighteen => 2,
            Self::TwentySix => 3,
        }
    }
}

/// The heuristic that orders the search.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Heuristic {
    /// Straight-line distance (the paper's Eq. 2). Admissible for every connectivity.
    Euclidean,
    /// Sum of axis distances (Eq. 3). Admissible only with 6-connectivity.
    Manhattan,
    /// Largest axis distance (Eq. 4). Admissible for every connectivity, but weak.
    Chebyshev,
    /// The obstacle-free 26-connected distance `√3·d_min + √2·(d_mid − d_min) + (d_max − d_mid)`:
    /// the tightest admissible, consistent heuristic for 26-connected grids, and the one the
    /// MovingAI benchmarks use. The default.
    #[default]
    Octile,
    /// The paper's Density-A* (Eq. 5): `chebyshev + w_alt·|z_goal − z| + w_obs·d_obs(n)`, with the
    /// penalties placed according to [`PlannerConfig::penalty`].
    Density,
}

/// Where Density-A* charges its altitude and density penalties (docs/design.md, decision 4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PenaltyPlacement {
    /// In the heuristic, as the paper prints Eq. 5. Inadmissible: the path is not optimal for any
    /// stated cost, but this is the faithful reproduction ([`PlannerConfig::paper_density`]).
    Heuristic,
    /// On the edges: each step costs `length + w_alt·|Δz| + w_obs·d_obs(next)`, searched under the
    /// consistent heuristic `octile + w_alt·|z_goal − z|` (Manhattan-based with 6-connectivity),
    /// so the returned path is optimal for the penalised cost (or within
    /// [`PlannerConfig::weight`] of it). The default: with the Chebyshev base and the penalties in
    /// the heuristic, Eq. 5 as printed expands about 100× more nodes than octile A* in a city.
    #[default]
    EdgeCost,
}

/// Which exact search a [`crate::Planner`] runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Algorithm {
    /// A* over every cell: any heuristic and cost model.
    AStar,
    /// Jump point search (Nobes et al., `SoCS` 2022, diagonal-first): the same optimal cost as
    /// A* with far fewer expansions, for uniform step costs under a consistent heuristic only
    /// (see [`PlannerConfig::jps_applies`]); other configurations are refused.
    Jps,
    /// The fastest exact method that applies: jump point search where it applies, A* otherwise.
    /// The default.
    #[default]
    Auto,
}

/// How a [`crate::Planner`] searches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlannerConfig {
    /// Neighbours per step. Default: [`Connectivity::TwentySix`].
    pub connectivity: Connectivity,
    /// Whether diagonal steps may cut the corners and edges of occupied cells. Default `false`:
    /// the strict rule of the MovingAI voxel benchmarks, where a diagonal step needs every cell of
    /// the box it spans free. With `true` only the target cell must be free.
    pub corner_cutting: bool,
    /// Search heuristic. Default: [`Heuristic::Octile`].
    pub heuristic: Heuristic,
    /// Altitude-change weight of Density-A*. Default 1.2 (the paper's Table 1).
    pub w_alt: f64,
    /// Obstacle-density weight of Density-A*. Default 3 (the paper's Table 1).
    pub w_obs: f64,
    /// Where Density-A* places its penalties. Default: [`PenaltyPlacement::EdgeCost`] (the paper's
    /// Eq. 5 as printed is [`PenaltyPlacement::Heuristic`]).
    pub penalty: PenaltyPlacement,
    /// Stop with [`PlanError::BudgetExhausted`] after this many expansions. Default `None`.
    pub max_expansions: Option<u64>,
    /// How cells outside the map count in the density `d_obs`. Default
    /// [`OutsideCells::Free`] (docs/design.md, decision 3). For movement, outside is always
    /// blocked.
    pub density_outside: OutsideCells,
    /// The search run. Default [`Algorithm::Auto`]: jump point search where it applies.
    pub algorithm: Algorithm,
    /// Weighted A*: the search orders nodes by `g + weight·h`. Default 1 (plain A*). Above 1,
    /// with a consistent heuristic (every admissible configuration), the returned cost is at most
    /// `weight` times the optimum for the cost the search charges, and no node is expanded twice
    /// (Likhachev, Gordon and Thrun, *ARA\**, NIPS 2003, Theorem 1); the search then skips the
    /// tie stack, whose order assumes `f` never drops along an edge. With the paper's printed
    /// Eq. 5 it only makes an inadmissible search greedier. Must be finite and ≥ 1.
    pub weight: f64,
}

/// The weight of [`PlannerConfig::density_aware`]. Measured corner to corner at 30 m on the
/// 1 km and 2 km cities of `Scene::city` (`examples/city_modes.rs`, `benches/scale.rs`): weights
/// 1.2, 1.3 and 1.5 all answer well within 3× octile A*'s time; 1.5 expands about 40×
/// fewer nodes than octile A* on both, and its penalised cost came out within 0.1 % (1 km) and 2 % (2 km) of the
/// exact optimum, far inside the guaranteed 1.5×.
pub const DENSITY_AWARE_WEIGHT: f64 = 1.5;

impl Default for PlannerConfig {
    fn default() -> Self {
        Self {
            connectivity: Connectivity::TwentySix,
            corner_cutting: false,
            heuristic: Heuristic::Octile,
            w_alt: 1.2,
            w_obs: 3.0,
            penalty: PenaltyPlacement::EdgeCost,
            max_expansions: None,
            density_outside: OutsideCells::Free,
            algorithm: Algorithm::Auto,
            weight: 1.0,
        }
    }
}

impl PlannerConfig {
    /// The paper's Density-A*: Eq. 5 with `w_alt = 1.2`, `w_obs = 3`, penalties in the heuristic.
    pub fn paper_density() -> Self {
        Self {
            heuristic: Heuristic::Density,
            penalty: PenaltyPlacement::Heuristic,
            ..Self::default()
        }
    }

    /// Density-A* with the penalties charged on edges: optimal for the penalised cost.
    pub fn density_cost() -> Self {
        Self {
            heuristic: Heuristic::Density,
            penalty: PenaltyPlacement::EdgeCost,
            ..Self::default()
        }
    }

    /// Density-A* that scales, the default of the path generator: the paper's altitude and density
    /// penalties charged on edges (as [`PlannerConfig::density_cost`]) under a weighted A* of
    /// weight [`DENSITY_AWARE_WEIGHT`], so the returned penalised cost is at most 1.5× the
    /// optimal penalised cost. The exact penalised search ([`PlannerConfig::density_cost`])
    /// expands about 3× more nodes than octile A* in a city and the printed Eq. 5
    /// ([`PlannerConfig::paper_density`]) about 100×; this one stays within a small factor of
    /// octile A*'s time.
    pub fn density_aware() -> Self {
        Self {
            weight: DENSITY_AWARE_WEIGHT,
            ..Self::density_cost()
        }
    }

    /// The weight a configuration of `heuristic` and `penalty` gets when none is given: that of
    /// [`PlannerConfig::density_aware`] for penalties on edges, 1 otherwise (the exact searches,
    /// and the paper's printed Eq. 5).
    pub fn default_weight(heuristic: Heuristic, penalty: PenaltyPlacement) -> f64 {
        if heuristic == Heuristic::Density && penalty == PenaltyPlacement::EdgeCost {
            DENSITY_AWARE_WEIGHT
        } else {
            1.0
        }
    }

    /// Sets the heuristic.
    #[must_use]
    pub fn with_heuristic(mut self, heuristic: Heuristic) -> Self {
        self.heuristic = heuristic;
        self
    }

    /// Sets the connectivity.
    #[must_use]
    pub fn with_connectivity(mut self, connectivity: Connectivity) -> Self {
        self.connectivity = connectivity;
        self
    }

    /// Sets the corner-cutting rule.
    #[must_use]
    pub fn with_corner_cutting(mut self, corner_cutting: bool) -> Self {
        self.corner_cutting = corner_cutting;
        self
    }

    /// Whether the returned cost is provably optimal for the cost the search charges: every
    /// heuristic but the paper's Density mode (penalties in the heuristic), and Manhattan only
    /// with 6-connectivity, each with `weight == 1`.
    #[expect(
        clippy::float_cmp,
        reason = "a weight of exactly 1 is the unweighted search"
    )]
    pub fn is_admissible(&self) -> bool {
        self.weight == 1.0 && self.is_consistent()
    }

    /// Whether the heuristic (before weighting) is admissible and consistent, so that a weight
    /// `w` bounds the returned cost at `w` times the optimum.
    pub fn is_consistent(&self) -> bool {
        match self.heuristic {
            Heuristic::Euclidean | Heuristic::Chebyshev | Heuristic::Octile => true,
            Heuristic::Manhattan => self.connectivity == Connectivity::Six,
            Heuristic::Density => self.penalty == PenaltyPlacement::EdgeCost,
        }
    }

    /// Sets the search algorithm.
    #[must_use]
    pub fn with_algorithm(mut self, algorithm: Algorithm) -> Self {
        self.algorithm = algorithm;
        self
    }

    /// Whether jump point search returns the optimal cost under this configuration: every step
    /// costs its length (no Density-A* penalties) and the heuristic is consistent (octile,
    /// Euclidean or Chebyshev; Manhattan only with 6-connectivity).
    pub fn jps_applies(&self) -> bool {
        // `is_admissible` also asks for weight 1: weighted A* is not what the jump rules assume.
        self.heuristic != Heuristic::Density && self.is_admissible()
    }

    /// The algorithm [`Algorithm::Auto`] stands for here (the others stand for themselves).
    pub fn resolved_algorithm(&self) -> Algorithm {
        match self.algorithm {
            Algorithm::Auto if self.jps_applies() => Algorithm::Jps,
            Algorithm::Auto => Algorithm::AStar,
            other => other,
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`PlanError::InvalidConfig`] naming the field: weights must be finite and ≥ 0, an
    /// expansion budget at least 1, the weight finite and ≥ 1, and [`Algorithm::Jps`] needs a
    /// configuration it applies to.
    pub fn validate(&self) -> Result<()> {
        for (field, value) in [("w_alt", self.w_alt), ("w_obs", self.w_obs)] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(PlanError::InvalidConfig {
                    field,
                    reason: format!("must be a finite number ≥ 0, got {value}"),
                });
            }
        }
        if !(self.weight.is_finite() && self.weight >= 1.0) {
            return Err(PlanError::InvalidConfig {
                field: "weight",
                reason: format!("must be a finite number ≥ 1, got {}", self.weight),
            });
        }
        if self.algorithm == Algorithm::Jps && !self.jps_applies() {
            return Err(PlanError::InvalidConfig {
                field: "algorithm",
                reason: format!(
                    "jump point search needs uniform step costs, a consistent heuristic \
                     (octile, Euclidean or Chebyshev; Manhattan only with 6-connectivity) and \
                     weight 1, got {:?} with {:?}, {}-connectivity and weight {}; use \
                     Algorithm::AStar or Auto",
                    self.heuristic,
                    self.penalty,
                    self.connectivity.neighbours(),
                    self.weight
                ),
            });
        }
        if self.max_expansions == Some(0) {
            return Err(PlanError::InvalidConfig {
                field: "max_expansions",
                reason: "must be at least 1 when set, got 0".to_owned(),
            });
        }
        Ok(())
    }
}
