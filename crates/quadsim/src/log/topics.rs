//! The log's topics and frames: names, registration order and the path topics.

/// The fixed frame of every logged geometry: ENU, z up, metres.
pub const WORLD_FRAME: &str = "world";

/// The UAV body frame (x forward, y left, z up), child of [`WORLD_FRAME`] on [`TOPIC_UAV_POSE`].
pub const UAV_FRAME: &str = "uav";

/// Topic of the obstacle boxes (`foxglove.SceneUpdate`, one `CubePrimitive` per box).
pub const TOPIC_OBSTACLES: &str = "/obstacles";

/// Topic of the raw search path (`foxglove.SceneUpdate` with a line strip).
pub const TOPIC_PATH_RAW: &str = "/path/raw";

/// Topic of the simplified waypoints (`foxglove.SceneUpdate`: line strip and spheres).
pub const TOPIC_PATH_WAYPOINTS: &str = "/path/waypoints";

/// Topic of the sampled smooth curve (`foxglove.SceneUpdate` with a line strip).
pub const TOPIC_PATH_SMOOTHED: &str = "/path/smoothed";

/// Topic of the UAV pose over time (`foxglove.FrameTransform`, `world` → `uav`).
pub const TOPIC_UAV_POSE: &str = "/uav/pose";

/// Topic of the subsampled flown path (`foxglove.PosesInFrame`).
pub const TOPIC_UAV_TRAJECTORY: &str = "/uav/trajectory";

/// Topic of the run's metrics (JSON object, schema `dastar.Metrics` in `jsonschema`).
pub const TOPIC_METRICS: &str = "/metrics";

/// Schema name of [`TOPIC_METRICS`].
pub const METRICS_SCHEMA_NAME: &str = "dastar.Metrics";

/// The JSON schema of [`TOPIC_METRICS`]: any object (the keys are the caller's).
pub(super) const METRICS_JSON_SCHEMA: &[u8] = br#"{"type":"object"}"#;

/// Every channel, in the order (and with the ids 1, 2, …) in which it is registered.
pub(super) const TOPICS: [&str; 7] = [
    TOPIC_OBSTACLES,
    TOPIC_PATH_RAW,
    TOPIC_PATH_WAYPOINTS,
    TOPIC_PATH_SMOOTHED,
    TOPIC_UAV_POSE,
    TOPIC_UAV_TRAJECTORY,
    TOPIC_METRICS,
];

/// Index into [`TOPICS`].
#[derive(Clone, Copy, Debug)]
pub(super) enum Channel {
    Obstacles = 0,
    PathRaw = 1,
    PathWaypoints = 2,
    PathSmoothed = 3,
    UavPose = 4,
    UavTrajectory = 5,
    Metrics = 6,
}

/// Which of the three path topics a line goes to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PathTopic {
    /// [`TOPIC_PATH_RAW`]: the path as the search returned it (cell centres).
    Raw,
    /// [`TOPIC_PATH_WAYPOINTS`]: the simplified waypoints; also drawn as spheres.
    Waypoints,
    /// [`TOPIC_PATH_SMOOTHED`]: the smooth curve, sampled densely.
    Smoothed,
}

impl PathTopic {
    /// The topic name, for example `"/path/raw"`.
    pub fn topic(self) -> &'static str {
        TOPICS[self.channel() as usize]
    }

    pub(super) fn channel(self) -> Channel {
        match self {
            Self::Raw => Channel::PathRaw,
            Self::Waypoints => Channel::PathWaypoints,
            Self::Smoothed => Channel::PathSmoothed,
        }
    }

    /// The scene entity id used on this topic (a later message replaces an earlier one).
    pub(super) fn entity_id(self) -> &'static str {
        match self {
            Self::Raw => "path_raw",
            Self::Waypoints => "path_waypoints",
            Self::Smoothed => "path_smoothed",
        }
    }
}
