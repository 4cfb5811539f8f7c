//! # dastar
//!
//! Density-A* 3D path planning for drones flying through cities and industrial sites: voxel maps
//! with a safety zone around obstacles, local obstacle density, and an A* whose heuristic weighs
//! density and altitude change (Density-A*, "DA*").
//!
//! This facade re-exports the member crates ([`grid`], [`planner`], [`nurbs`], [`quadsim`]) and adds the
//! end-to-end helpers the `dastar` program and the Python package use: the path generator
//! [`pipeline::Pipeline`] (plan → simplify → NURBS → certify → speed profile) and the paper's
//! reproductions in [`reproduce`].
//!
//! ```
//! use dastar::prelude::*;
//!
//! // The paper's 60×50×20 m city with 10 buildings, seed 7.
//! let scene = Scene::random_urban(&UrbanSceneConfig::default(), 7)?;
//! let grid = scene.voxelize(1.0)?.inflate(0.5)?; // 1 m cells, 0.5 m UAV radius
//! let mut planner = Planner::new(&grid, PlannerConfig::paper_density())?;
//! let cfg = UrbanSceneConfig::default();
//! let path = planner.plan_world(cfg.start, cfg.goal)?;
//! assert!(path.length_m >= (cfg.goal - cfg.start).norm());
//! assert_eq!(path.rows()[0][3], path.d_obs[0]); // (x, y, z, d_obs) rows
//! # Ok::<(), dastar::Error>(())
//! ```
#![warn(missing_docs)]

mod error;
pub mod export;
pub mod fleet;
pub mod fly;
pub mod online;
pub mod pipeline;
pub mod plot;
pub mod reproduce;
pub mod scenarios;
pub mod sensing;

pub use error::{Error, Result};

pub use dastar_grid as grid;
pub use dastar_nurbs as nurbs;
pub use dastar_planner as planner;
pub use dastar_quadsim as quadsim;
pub use nalgebra;

/// The names most programs need.
pub mod prelude {
    pub use crate::Error;
    pub use crate::fly::{Comparison, FlyConfig, FlyRow, Variant, fly_comparison, fly_once};
    pub use crate::grid::{
        Aabb, Certificate, CityConfig, GridError, GridIndex, MapError, MapOptions, ObstacleWorld,
        OutsideCells, Scene, UrbanSceneConfig, VoxelGrid, load_map,
    };
    pub use crate::nurbs::{NurbsCurve, NurbsError, SmoothingConfig, SpeedLimits, Trajectory};
    pub use crate::pipeline::{
        CertifiedPath, Pipeline, PipelineConfig, PipelineResult, StageTimings,
    };
    pub use crate::planner::{
        Algorithm, Connectivity, Heuristic, PenaltyPlacement, PlanError, PlannedPath, Planner,
        PlannerConfig, SimplifyConfig, Waypoints,
    };
    pub use crate::quadsim::{FlightMetrics, Outcome, PidGains, SimConfig, SimError, simulate};
    pub use nalgebra::Point3;
}

/// The README's Rust example, compiled and run as a doc-test.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
