//! Foxglove-ready MCAP logs of a planned and flown run: [`McapLog`] and its inputs.
//!
//! Messages are Foxglove's own protobuf types encoded through `foxglove::Encode` and written with
//! the `mcap` crate's writer (not Foxglove's `McapWriter`, which needs a logging `Context` and
//! drops write errors).

mod messages;
mod style;
mod timed;
mod topics;
mod writer;

pub use style::{Box3, LineStyle, Rgba};
pub use timed::{MOVER_COLOR, OCCUPIED_COLOR, TOPIC_MOVERS, TOPIC_OCCUPIED_CELLS};
pub use topics::{
    METRICS_SCHEMA_NAME, PathTopic, TOPIC_METRICS, TOPIC_OBSTACLES, TOPIC_PATH_RAW,
    TOPIC_PATH_SMOOTHED, TOPIC_PATH_WAYPOINTS, TOPIC_UAV_POSE, TOPIC_UAV_TRAJECTORY, UAV_FRAME,
    WORLD_FRAME,
};
pub use writer::{McapLog, McapLogOptions};

#[cfg(test)]
mod tests;
