//! The facade's error type.

use std::path::PathBuf;

use nalgebra::Point3;

/// Any error of the dastar crates.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// From the grid crate: maps, scenes, files, certification input.
    #[error(transparent)]
    Grid(#[from] dastar_grid::GridError),
    /// From the planner: search and simplification.
    #[error(transparent)]
    Plan(#[from] dastar_planner::PlanError),
    /// From the NURBS crate: curve fitting and speed profiles.
    #[error(transparent)]
    Nurbs(#[from] dastar_nurbs::NurbsError),
    /// From the quadrotor simulation: flights, metrics and MCAP logs.
    #[error(transparent)]
    Sim(#[from] dastar_quadsim::SimError),
    /// A mission could not be exported; see [`crate::export::ExportError`].
    #[error(transparent)]
    Export(#[from] crate::export::ExportError),
    /// A [`crate::pipeline::PipelineConfig`] (or reproduction) field is out of range.
    #[error("invalid configuration: {field} {reason}")]
    InvalidConfig {
        /// The field.
        field: &'static str,
        /// What was wrong, with the value.
        reason: String,
    },
    /// Start and goal lie in the same cell, so the planned path is a single node and there is
    /// no curve to fit.
    #[error(
        "start and goal lie in the same cell (centre ({:.3}, {:.3}, {:.3}) m): there is no path to smooth",
        point.x, point.y, point.z
    )]
    StartIsGoal {
        /// The centre of that cell, metres.
        point: Point3<f64>,
    },
    /// No smoothed curve could be certified collision-free, and the straight-legs fallback was
    /// off ([`crate::pipeline::PipelineConfig::straight_legs`]): raising the mobility setting up
    /// to `alpha_tried` and `refinements` rounds of inserting control points left the swept UAV
    /// sphere touching an obstacle. Fields describe the last collision found.
    #[error(
        "no collision-free smooth curve: after raising alpha to {alpha_tried} and {}, the UAV sphere still touches obstacle {obstacle} at ({:.3}, {:.3}, {:.3}) m (sample segment {segment_index}); try the straight-legs fallback (on unless turned off: --no-straight-legs, straight_legs=False), a larger max_refinements, a finer resolution or a smaller UAV radius",
        refinement_story(*refinements, *budget_spent), point.x, point.y, point.z
    )]
    Uncertifiable {
        /// The highest mobility setting tried on the final waypoints.
        alpha_tried: f64,
        /// Refinement rounds run before giving up.
        refinements: usize,
        /// Whether the refinement budget (`max_refinements`) ran out; `false` when no span near
        /// the collision had a dropped path node left to put back.
        budget_spent: bool,
        /// The segment of the sampled curve (from sample `segment_index` to the next) where the
        /// sphere first touches.
        segment_index: usize,
        /// The sphere's centre at first contact, metres.
        point: Point3<f64>,
        /// The obstacle touched: its index in [`crate::grid::ObstacleWorld::boxes`].
        obstacle: usize,
    },
    /// A straight leg between two nodes of the search path comes within the UAV radius of an
    /// obstacle: the grid's safety zone (cell centres farther than the radius from every
    /// obstacle) lets the path itself pass closer between two cells.
    #[error(
        "the planned path itself passes within the {uav_radius_m} m UAV radius of obstacle {obstacle} at ({:.3}, {:.3}, {:.3}) m (before path node {node}); try a finer resolution or a smaller UAV radius",
        point.x, point.y, point.z
    )]
    PathTouches {
        /// The path node that ends the leg.
        node: usize,
        /// The sphere's centre at first contact, metres.
        point: Point3<f64>,
        /// The obstacle touched: its index in [`crate::grid::ObstacleWorld::boxes`].
        obstacle: usize,
        /// The radius swept, metres.
        uav_radius_m: f64,
    },
    /// Reading or writing a file failed.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// Drawing a plot failed.
    #[error("cannot draw {}: {reason}", path.display())]
    Plot {
        /// The image file.
        path: PathBuf,
        /// What the plotting library reported.
        reason: String,
    },
}

impl From<dastar_grid::geo::GeoError> for Error {
    fn from(e: dastar_grid::geo::GeoError) -> Self {
        Self::Grid(dastar_grid::GridError::Geo(e))
    }
}

/// What refinement did, for [`Error::Uncertifiable`]'s message.
fn refinement_story(refinements: usize, budget_spent: bool) -> String {
    let rounds = if refinements == 1 { "round" } else { "rounds" };
    match (refinements, budget_spent) {
        (0, false) => "finding no dropped path node near a collision to put back".to_owned(),
        (n, false) => format!(
            "{n} {rounds} of putting back path nodes as control points, until none was left \
             near a collision"
        ),
        (0, true) => "with refinement off (max_refinements = 0)".to_owned(),
        (n, true) => {
            format!(
                "{n} {rounds} of putting back path nodes as control points (all \
                 max_refinements allows)"
            )
        }
    }
}

/// `Result` with [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
