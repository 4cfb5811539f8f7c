//! The paper's ten path-generator inputs: 60×50×20 m scenes with 10 buildings (seeds 0–9), each
//! with its default pipeline and the Density-A* path between the paper's ends, planned once.

use dastar::grid::{UrbanSceneConfig, paper_scene};
use dastar::pipeline::{Pipeline, PipelineConfig};
use dastar::planner::PlannedPath;

/// Scenes, seeds `0..SCENES`.
pub const SCENES: u64 = 10;
/// Buildings per scene.
pub const OBSTACLES: usize = 10;

/// The ten pipelines with their planned (raw) paths.
pub fn scenes() -> Vec<(Pipeline, PlannedPath)> {
    let ends = UrbanSceneConfig::default();
    (0..SCENES)
        .map(|seed| {
            let scene = paper_scene(OBSTACLES, seed).expect("the paper's scene generates");
            let mut pipeline = Pipeline::from_scene(&scene, PipelineConfig::default())
                .expect("the default pipeline builds");
            let path = pipeline
                .run_without_speed_profile(ends.start, ends.goal)
                .expect("every benchmark scene certifies");
            (pipeline, path.raw)
        })
        .collect()
}
