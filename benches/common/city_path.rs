//! The city's path-generator input: the Density-A* path corner to corner across the 1 km
//! `Scene::city` (seed 0, 1 m cells, at 5.5 m), with its default pipeline, planned once.

use dastar::grid::{CityConfig, Scene};
use dastar::nalgebra::Point3;
use dastar::pipeline::{Pipeline, PipelineConfig};
use dastar::planner::PlannedPath;

/// The pipeline on the 1 km city and the corner-to-corner path planned on it.
pub fn city_corner() -> (Pipeline, PlannedPath) {
    let scene = Scene::city(&CityConfig::default(), 0).expect("the default city generates");
    let mut pipeline = Pipeline::from_scene(&scene, PipelineConfig::default())
        .expect("the default pipeline builds");
    let raw = pipeline
        .run_without_speed_profile(Point3::new(10.5, 10.5, 5.5), Point3::new(989.5, 989.5, 5.5))
        .expect("the corner-to-corner query plans")
        .raw;
    (pipeline, raw)
}
