//! [`McapLog`]: the MCAP file being written, its options, and the checks on what it is given.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use dastar_atomic::PendingFile;
use foxglove::Encode;
use foxglove::messages::{
    CubePrimitive, FrameTransform, PosesInFrame, SceneEntity, SceneUpdate, SpherePrimitive,
};
use nalgebra::{Point3, UnitQuaternion};

use super::messages::{foxglove_schema, line_strip, pose, quaternion, timestamp, vector3};
use super::style::{Box3, LineStyle, Rgba};
use super::timed::TimedChannels;
use super::topics::{
    Channel, METRICS_JSON_SCHEMA, METRICS_SCHEMA_NAME, PathTopic, TOPICS, UAV_FRAME, WORLD_FRAME,
};
use crate::{Result, SimError};

/// Nanoseconds per second.
const NS_PER_S: f64 = 1e9;

/// Options of an [`McapLog`].
#[derive(Clone, Debug, PartialEq)]
pub struct McapLogOptions {
    /// Log time of the flight start (`t = 0`), nanoseconds since the Unix epoch.
    ///
    /// Default 0: a fixed time, so that the same inputs give the same bytes. Pass the wall-clock
    /// start for logs that should line up with other recordings. Must leave room for the flight:
    /// Foxglove timestamps hold `u32` seconds (until 2106).
    pub base_time_ns: u64,
    /// Minimum interval between two [`TOPIC_UAV_POSE`] messages, in seconds; `0` logs every
    /// sample. Default 0.02 s (50 Hz): smooth playback, and a 250 s flight simulated at 1 kHz
    /// gives 12,500 messages instead of 250,000.
    ///
    /// [`TOPIC_UAV_POSE`]: crate::TOPIC_UAV_POSE
    pub pose_period_s: f64,
    /// Minimum interval between two poses of the [`TOPIC_UAV_TRAJECTORY`] overview, in seconds;
    /// `0` keeps every sample. Default 0.1 s: at the paper's 5 m/s one pose every 0.5 m.
    ///
    /// [`TOPIC_UAV_TRAJECTORY`]: crate::TOPIC_UAV_TRAJECTORY
    pub trajectory_period_s: f64,
    /// Compress chunks with zstd. Default `true` (single-threaded, so the bytes do not depend on
    /// the machine's core count).
    pub compress: bool,
}

impl Default for McapLogOptions {
    fn default() -> Self {
        Self {
            base_time_ns: 0,
            pose_period_s: 0.02,
            trajectory_period_s: 0.1,
            compress: true,
        }
    }
}

impl McapLogOptions {
    /// Checks the options.
    ///
    /// # Errors
    /// [`SimError::InvalidInput`] naming the field: a period that is negative or not finite, or a
    /// base time past what a Foxglove timestamp holds.
    pub fn validate(&self) -> Result<()> {
        for (name, value) in [
            ("pose_period_s", self.pose_period_s),
            ("trajectory_period_s", self.trajectory_period_s),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(SimError::InvalidInput {
                    name,
                    reason: format!("{value} is not a finite period >= 0 s"),
                });
            }
        }
        if self.base_time_ns / 1_000_000_000 > u64::from(u32::MAX) {
            return Err(SimError::InvalidInput {
                name: "base_time_ns",
                reason: format!(
                    "{} ns is past the last Foxglove timestamp (u32 seconds)",
                    self.base_time_ns
                ),
            });
        }
        Ok(())
    }
}

/// A Foxglove-ready MCAP log of a planned and flown run, being written.
///
/// It writes an [MCAP](https://mcap.dev) file whose channels carry
/// [Foxglove schemas](https://docs.foxglove.dev/docs/visualization/message-schemas), so the
/// Foxglove app shows the scene, the paths and the flight in its 3D panel without set-up:
///
/// | topic | schema | content |
/// |---|---|---|
/// | [`TOPIC_OBSTACLES`] `/obstacles` | `foxglove.SceneUpdate` | one `CubePrimitive` per box |
/// | [`TOPIC_PATH_RAW`] `/path/raw` | `foxglove.SceneUpdate` | the search's path, a line strip |
/// | [`TOPIC_PATH_WAYPOINTS`] `/path/waypoints` | `foxglove.SceneUpdate` | simplified waypoints: line strip and spheres |
/// | [`TOPIC_PATH_SMOOTHED`] `/path/smoothed` | `foxglove.SceneUpdate` | the sampled smooth curve, a line strip |
/// | [`TOPIC_UAV_POSE`] `/uav/pose` | `foxglove.FrameTransform` | `world` → `uav` over time |
/// | [`TOPIC_UAV_TRAJECTORY`] `/uav/trajectory` | `foxglove.PosesInFrame` | the flown path, subsampled |
/// | [`TOPIC_METRICS`] `/metrics` | `dastar.Metrics` (`jsonschema`) | a JSON object of metrics |
///
/// Timed content goes to channels the caller names, registered on first use after these:
/// boxes at their pose at a time ([`McapLog::write_boxes_at`], moving obstacles on
/// [`TOPIC_MOVERS`](crate::TOPIC_MOVERS)), point clouds ([`McapLog::write_point_cloud`],
/// `foxglove.PointCloud`, for sensor scans) and occupied cells
/// ([`McapLog::write_occupied_cells`], an occupancy snapshot on
/// [`TOPIC_OCCUPIED_CELLS`](crate::TOPIC_OCCUPIED_CELLS)).
///
/// # Conventions
///
/// - Frames: everything is in the `world` frame ([`WORLD_FRAME`]), ENU, z up, metres. The UAV
///   body frame is `uav` ([`UAV_FRAME`]), x forward, y left, z up; its attitude is given as ZYX
///   Euler angles `[yaw, pitch, roll]` in radians, `R = Rz(yaw)·Ry(pitch)·Rx(roll)`.
/// - Time: `t = 0` is the flight start, logged at [`McapLogOptions::base_time_ns`] (0 by
///   default, so the same inputs give the same bytes). Scene content (obstacles, paths, the
///   flown-path overview) is logged at `t = 0` so that it is visible for the whole replay; poses at
///   their sample times; metrics at the last time written. Call the writers in the order scene,
///   paths, flight, metrics and the log times in the file never decrease.
/// - Crash safety: the file is written under a unique temporary name in the target's directory and
///   renamed to the target by [`McapLog::finish`], through [`dastar_atomic::PendingFile`] like
///   every file dastar writes. Dropping an unfinished log, or an error, removes the temporary file
///   and leaves the target untouched.
///
/// Messages are Foxglove's own protobuf types (`foxglove::messages`) encoded through
/// [`foxglove::Encode`], which also supplies each schema's name and `FileDescriptorSet`; they are
/// written with the `mcap` crate's writer. Foxglove's `McapWriter` is not used: it logs through a
/// `Context` with process-global channel ids and swallows write errors (`Channel::log` returns
/// nothing), while here every I/O error reaches the caller.
///
/// # Example
///
/// ```
/// use dastar_quadsim::{Box3, LineStyle, McapLog, PathTopic, TOPIC_OBSTACLES, TOPIC_UAV_POSE};
/// use nalgebra::Point3;
///
/// let path = std::env::temp_dir().join(format!("dastar-log-doc-{}.mcap", std::process::id()));
/// let mut log = McapLog::create(&path)?;
/// log.write_obstacles(&[Box3::new(Point3::new(1.0, 1.0, 0.0), Point3::new(2.0, 2.0, 3.0))?])?;
/// let points = [Point3::new(0.0, 0.0, 1.0), Point3::new(3.0, 3.0, 1.0)];
/// log.write_path(PathTopic::Smoothed, &points, &LineStyle::for_topic(PathTopic::Smoothed))?;
/// let t_s = [0.0, 0.5, 1.0];
/// let positions = [Point3::new(0.0, 0.0, 1.0), Point3::new(1.5, 1.5, 1.0), Point3::new(3.0, 3.0, 1.0)];
/// let attitude = [[0.785, 0.0, 0.0]; 3];
/// log.write_flight(&t_s, &positions, &attitude)?;
/// log.write_metrics(&serde_json::json!({ "distance_m": 4.24 }))?;
/// let written = log.finish()?;
///
/// let bytes = std::fs::read(&written).unwrap();
/// let summary = mcap::read::Summary::read(&bytes).unwrap().unwrap();
/// let topics: Vec<_> = summary.channels.values().map(|c| c.topic.clone()).collect();
/// assert!(topics.iter().any(|t| t == TOPIC_OBSTACLES));
/// let stats = summary.stats.unwrap();
/// let pose_channel = summary.channels.values().find(|c| c.topic == TOPIC_UAV_POSE).unwrap();
/// assert_eq!(stats.channel_message_counts[&pose_channel.id], 3);
/// std::fs::remove_file(written).unwrap();
/// # Ok::<(), dastar_quadsim::SimError>(())
/// ```
///
/// [`TOPIC_OBSTACLES`]: crate::TOPIC_OBSTACLES
/// [`TOPIC_PATH_RAW`]: crate::TOPIC_PATH_RAW
/// [`TOPIC_PATH_WAYPOINTS`]: crate::TOPIC_PATH_WAYPOINTS
/// [`TOPIC_PATH_SMOOTHED`]: crate::TOPIC_PATH_SMOOTHED
/// [`TOPIC_UAV_POSE`]: crate::TOPIC_UAV_POSE
/// [`TOPIC_UAV_TRAJECTORY`]: crate::TOPIC_UAV_TRAJECTORY
/// [`TOPIC_METRICS`]: crate::TOPIC_METRICS
pub struct McapLog {
    /// `None` once finished (or after a failure inside `finish`).
    writer: Option<mcap::Writer<BufWriter<File>>>,
    final_path: PathBuf,
    /// The temporary file the data go to; `None` once renamed to `final_path`. Dropped
    /// uncommitted, it removes the file.
    pending: Option<PendingFile>,
    options: McapLogOptions,
    /// MCAP channel id of each entry of [`TOPICS`].
    channel_ids: [u16; TOPICS.len()],
    /// Next sequence number of each channel.
    sequences: [u32; TOPICS.len()],
    /// Latest log time written, ns (metrics are logged there).
    last_log_time_ns: u64,
    /// Reused encoding buffer.
    buf: Vec<u8>,
    /// Channels the caller names (moving boxes, point clouds, occupied cells).
    pub(super) timed: TimedChannels,
}

impl McapLog {
    /// Starts a log that will be committed to `path`, with default [`McapLogOptions`].
    ///
    /// # Errors
    /// See [`McapLog::create_with_options`].
    pub fn create(path: impl AsRef<Path>) -> Result<Self> {
        Self::create_with_options(path, &McapLogOptions::default())
    }

    /// Starts a log that will be committed to `path`.
    ///
    /// The data go to a new file `.<name>.XXXXXX.tmp.mcap` beside `path`
    /// ([`dastar_atomic::PendingFile`], the writer behind every file dastar writes); every
    /// channel is registered at once, in the fixed order of the table in the [`McapLog`] docs.
    ///
    /// # Errors
    /// [`SimError::InvalidInput`] for bad options or a path without a file name;
    /// [`SimError::Io`] naming `path` when the temporary file cannot be created beside it
    /// (missing directory, no permission).
    pub fn create_with_options(path: impl AsRef<Path>, options: &McapLogOptions) -> Result<Self> {
        options.validate()?;
        let final_path = path.as_ref().to_path_buf();
        if final_path.file_name().is_none() {
            return Err(SimError::InvalidInput {
                name: "path",
                reason: format!("{} has no file name", final_path.display()),
            });
        }
        let pending = PendingFile::beside(&final_path).map_err(|source| SimError::Io {
            path: final_path.clone(),
            source,
        })?;
        let file = pending.open().map_err(|source| SimError::Io {
            path: pending.path().to_path_buf(),
            source,
        })?;
        // From here on dropping `pending` removes the temporary file on any early return.
        let mut log = Self {
            writer: None,
            final_path,
            pending: Some(pending),
            options: options.clone(),
            channel_ids: [0; TOPICS.len()],
            sequences: [0; TOPICS.len()],
            last_log_time_ns: options.base_time_ns,
            buf: Vec::new(),
            timed: TimedChannels::new(),
        };
        let write_options = mcap::WriteOptions::new()
            .compression(options.compress.then_some(mcap::Compression::Zstd))
            .compression_threads(0)
            .library(format!(
                "dastar-quadsim/{}; {}",
                env!("CARGO_PKG_VERSION"),
                mcap::LIBRARY_IDENTIFIER
            ));
        let mut writer = write_options
            .create(BufWriter::new(file))
            .map_err(|e| log.mcap_error(e))?;
        log.register_channels(&mut writer)?;
        log.writer = Some(writer);
        Ok(log)
    }

    /// The path the log is committed to by [`McapLog::finish`].
    pub fn path(&self) -> &Path {
        &self.final_path
    }

    /// The options the log was created with.
    pub fn options(&self) -> &McapLogOptions {
        &self.options
    }

    fn register_channels(&mut self, writer: &mut mcap::Writer<BufWriter<File>>) -> Result<()> {
        let no_metadata = BTreeMap::new();
        for (k, topic) in TOPICS.iter().enumerate() {
            let (schema, message_encoding) = match k {
                k if k == Channel::UavPose as usize => foxglove_schema::<FrameTransform>(),
                k if k == Channel::UavTrajectory as usize => foxglove_schema::<PosesInFrame>(),
                k if k == Channel::Metrics as usize => (
                    Some(foxglove::Schema::new(
                        METRICS_SCHEMA_NAME,
                        "jsonschema",
                        METRICS_JSON_SCHEMA,
                    )),
                    "json".to_owned(),
                ),
                _ => foxglove_schema::<SceneUpdate>(),
            };
            // `add_schema` returns the existing id for a schema already added (the four
            // SceneUpdate channels share one); id 0 is MCAP's "no schema".
            let schema_id = schema
                .map_or(Ok(0), |s| writer.add_schema(&s.name, &s.encoding, &s.data))
                .map_err(|e| self.mcap_error(e))?;
            self.channel_ids[k] = writer
                .add_channel(schema_id, topic, &message_encoding, &no_metadata)
                .map_err(|e| self.mcap_error(e))?;
        }
        Ok(())
    }

    /// Logs the obstacles at `t = 0` as one scene entity `obstacles` with one
    /// `CubePrimitive` per box, in [`Rgba::OBSTACLE`].
    ///
    /// # Errors
    /// See [`McapLog::write_obstacles_with_color`].
    pub fn write_obstacles(&mut self, boxes: &[Box3]) -> Result<()> {
        self.write_obstacles_with_color(boxes, Rgba::OBSTACLE)
    }

    /// Logs the obstacles at `t = 0` as one scene entity `obstacles` with one
    /// `CubePrimitive` per box (an empty slice logs an empty scene).
    ///
    /// # Errors
    /// [`SimError::NonFinite`] / [`SimError::InvalidInput`] naming the first bad box (non-finite
    /// corner, `min > max`), or [`SimError::InvalidInput`] for a colour channel outside `[0, 1]`,
    /// before anything is written; [`SimError::Io`] /
    /// [`SimError::Mcap`] when writing fails.
    pub fn write_obstacles_with_color(&mut self, boxes: &[Box3], color: Rgba) -> Result<()> {
        color.validate("color")?;
        for (i, b) in boxes.iter().enumerate() {
            b.validate(i)?;
        }
        let t0 = self.options.base_time_ns;
        let color = Some(color.to_foxglove());
        let cubes = boxes
            .iter()
            .map(|b| CubePrimitive {
                pose: Some(pose(
                    &nalgebra::center(&b.min, &b.max),
                    &UnitQuaternion::identity(),
                )),
                size: Some(vector3(&(b.max - b.min))),
                color,
            })
            .collect();
        let update = SceneUpdate {
            deletions: Vec::new(),
            entities: vec![SceneEntity {
                timestamp: Some(timestamp(t0)),
                frame_id: WORLD_FRAME.to_owned(),
                id: "obstacles".to_owned(),
                cubes,
                ..SceneEntity::default()
            }],
        };
        self.write_message(Channel::Obstacles, t0, &update)
    }

    /// Logs a path at `t = 0` on `topic` as one line strip (and, for
    /// [`PathTopic::Waypoints`], a sphere of 3.75 line thicknesses on every point).
    ///
    /// # Errors
    /// [`SimError::EmptyInput`] for an empty path, [`SimError::NonFinite`] naming the first NaN or
    /// infinite point, [`SimError::InvalidInput`] for a bad style, before anything is written; [`SimError::Io`] / [`SimError::Mcap`] when writing
    /// fails.
    pub fn write_path(
        &mut self,
        topic: PathTopic,
        points: &[Point3<f64>],
        style: &LineStyle,
    ) -> Result<()> {
        style.validate()?;
        check_points("points", points)?;
        let t0 = self.options.base_time_ns;
        let color = style.color.to_foxglove();
        let line = line_strip(points, style);
        let spheres = if topic == PathTopic::Waypoints {
            let diameter = 3.75 * style.thickness_m;
            points
                .iter()
                .map(|p| SpherePrimitive {
                    pose: Some(pose(p, &UnitQuaternion::identity())),
                    size: Some(foxglove::messages::Vector3 {
                        x: diameter,
                        y: diameter,
                        z: diameter,
                    }),
                    color: Some(color),
                })
                .collect()
        } else {
            Vec::new()
        };
        let update = SceneUpdate {
            deletions: Vec::new(),
            entities: vec![SceneEntity {
                timestamp: Some(timestamp(t0)),
                frame_id: WORLD_FRAME.to_owned(),
                id: topic.entity_id().to_owned(),
                lines: vec![line],
                spheres,
                ..SceneEntity::default()
            }],
        };
        self.write_message(topic.channel(), t0, &update)
    }

    /// Logs a flight: the flown path overview on [`TOPIC_UAV_TRAJECTORY`] at `t = 0`
    /// (subsampled every [`McapLogOptions::trajectory_period_s`]), then the pose on
    /// [`TOPIC_UAV_POSE`](crate::TOPIC_UAV_POSE) at each sample time (subsampled every
    /// [`McapLogOptions::pose_period_s`]). The first and last samples are always kept.
    ///
    /// `t_s` are seconds since the flight start (finite, `≥ 0`, non-decreasing); `positions` are
    /// ENU metres; `yaw_pitch_roll_rad` are ZYX Euler angles of the body in the world frame,
    /// `R = Rz(yaw)·Ry(pitch)·Rx(roll)` (converted with nalgebra's
    /// `UnitQuaternion::from_euler_angles(roll, pitch, yaw)`).
    ///
    /// # Errors
    /// [`SimError::LengthMismatch`] when the three slices differ in length;
    /// [`SimError::EmptyInput`] for an empty flight; [`SimError::NonFinite`] naming the first NaN
    /// or infinite time, position or angle; [`SimError::InvalidInput`] for a time that is
    /// negative, decreasing, or past the last Foxglove timestamp (index and value). Nothing is
    /// written then. [`SimError::Io`] /
    /// [`SimError::Mcap`] when writing fails.
    ///
    /// [`TOPIC_UAV_TRAJECTORY`]: crate::TOPIC_UAV_TRAJECTORY
    pub fn write_flight(
        &mut self,
        t_s: &[f64],
        positions: &[Point3<f64>],
        yaw_pitch_roll_rad: &[[f64; 3]],
    ) -> Result<()> {
        for (name, found) in [
            ("positions", positions.len()),
            ("yaw_pitch_roll_rad", yaw_pitch_roll_rad.len()),
        ] {
            if found != t_s.len() {
                return Err(SimError::LengthMismatch {
                    name,
                    expected: t_s.len(),
                    found,
                });
            }
        }
        if t_s.is_empty() {
            return Err(SimError::EmptyInput { name: "t_s" });
        }
        let log_times = self.log_times(t_s)?;
        check_points("positions", positions)?;
        if let Some(index) = yaw_pitch_roll_rad
            .iter()
            .position(|a| !a.iter().all(|v| v.is_finite()))
        {
            return Err(SimError::NonFinite {
                name: "yaw_pitch_roll_rad",
                index,
            });
        }

        let attitude = |i: usize| {
            let [yaw, pitch, roll] = yaw_pitch_roll_rad[i];
            UnitQuaternion::from_euler_angles(roll, pitch, yaw)
        };

        let t0 = self.options.base_time_ns;
        let overview = PosesInFrame {
            timestamp: Some(timestamp(t0)),
            frame_id: WORLD_FRAME.to_owned(),
            poses: subsample(t_s, self.options.trajectory_period_s)
                .map(|i| pose(&positions[i], &attitude(i)))
                .collect(),
        };
        self.write_message(Channel::UavTrajectory, t0, &overview)?;

        let mut transform = FrameTransform {
            timestamp: None,
            parent_frame_id: WORLD_FRAME.to_owned(),
            child_frame_id: UAV_FRAME.to_owned(),
            translation: None,
            rotation: None,
        };
        for i in subsample(t_s, self.options.pose_period_s) {
            let q = attitude(i);
            transform.timestamp = Some(timestamp(log_times[i]));
            transform.translation = Some(vector3(&positions[i].coords));
            transform.rotation = Some(quaternion(&q));
            self.write_message(Channel::UavPose, log_times[i], &transform)?;
        }
        Ok(())
    }

    /// Logs the run's metrics as one JSON object on [`TOPIC_METRICS`], at the latest log time
    /// written so far (the end of the flight when called after [`McapLog::write_flight`]).
    ///
    /// Object keys are written in `serde_json`'s order (sorted), so the bytes are reproducible.
    ///
    /// # Errors
    /// [`SimError::InvalidInput`] when `metrics` is not a JSON object; [`SimError::Io`] /
    /// [`SimError::Mcap`] when writing fails.
    ///
    /// [`TOPIC_METRICS`]: crate::TOPIC_METRICS
    pub fn write_metrics(&mut self, metrics: &serde_json::Value) -> Result<()> {
        if !metrics.is_object() {
            return Err(SimError::InvalidInput {
                name: "metrics",
                reason: format!("expected a JSON object, got {metrics}"),
            });
        }
        let bytes = metrics.to_string().into_bytes();
        let log_time = self.last_log_time_ns;
        self.write_raw(Channel::Metrics, log_time, &bytes)
    }

    /// Writes the summary, flushes and syncs the temporary file, and renames it to the target
    /// path, which it replaces if it exists. Returns the target path.
    ///
    /// # Errors
    /// [`SimError::Io`] naming the temporary file (flush, sync) or the target (rename, for
    /// example when the target is a directory); [`SimError::Mcap`] from the writer. The
    /// temporary file is removed and the target left untouched in every case.
    pub fn finish(mut self) -> Result<PathBuf> {
        let Some(mut writer) = self.writer.take() else {
            return Err(self.finished_error());
        };
        writer.finish().map_err(|e| self.mcap_error(e))?;
        let file = writer.into_inner().into_inner().map_err(|e| SimError::Io {
            path: self.temp_path().to_path_buf(),
            source: e.into_error(),
        })?;
        // Durability: the data reach the disk before the rename makes them visible.
        file.sync_all().map_err(|source| SimError::Io {
            path: self.temp_path().to_path_buf(),
            source,
        })?;
        drop(file);
        let Some(pending) = self.pending.take() else {
            return Err(self.finished_error());
        };
        pending.commit().map_err(|source| SimError::Io {
            path: self.final_path.clone(),
            source,
        })?;
        Ok(self.final_path.clone())
    }

    /// Log time of each sample, checking the times.
    fn log_times(&self, t_s: &[f64]) -> Result<Vec<u64>> {
        let base = self.options.base_time_ns;
        // Last nanosecond a Foxglove `Timestamp` (u32 seconds) holds.
        let max_ns = (u64::from(u32::MAX) + 1) * 1_000_000_000 - 1;
        let room_s = (max_ns - base) as f64 / NS_PER_S;
        let mut previous = 0.0;
        let mut out = Vec::with_capacity(t_s.len());
        for (i, &t) in t_s.iter().enumerate() {
            if !t.is_finite() {
                return Err(SimError::NonFinite {
                    name: "t_s",
                    index: i,
                });
            }
            if !(t >= 0.0 && t >= previous && t <= room_s) {
                return Err(SimError::InvalidInput {
                    name: "t_s",
                    reason: format!(
                        "sample {i} is {t} s: times must be >= 0, non-decreasing \
                         (previous {previous} s) and within {room_s} s of the base time"
                    ),
                });
            }
            previous = t;
            out.push(base + ((t * NS_PER_S).round() as u64).min(max_ns - base));
        }
        Ok(out)
    }

    /// The log time of one time `t_s` since the flight start (checked as [`McapLog::log_times`]).
    pub(super) fn log_time(&self, t_s: f64) -> Result<u64> {
        Ok(self.log_times(&[t_s])?[0])
    }

    /// Registers a channel on `topic` (with its schema, shared when already added).
    pub(super) fn add_channel(
        &mut self,
        topic: &str,
        schema: Option<foxglove::Schema>,
        message_encoding: &str,
    ) -> Result<u16> {
        let Some(writer) = self.writer.as_mut() else {
            return Err(self.finished_error());
        };
        let added = schema
            .map_or(Ok(0), |s| writer.add_schema(&s.name, &s.encoding, &s.data))
            .and_then(|schema_id| {
                writer.add_channel(schema_id, topic, message_encoding, &BTreeMap::new())
            });
        added.map_err(|e| self.mcap_error(e))
    }

    /// Encodes `msg` and writes it on the caller-named channel `channel_id`.
    pub(super) fn write_encoded<M: Encode>(
        &mut self,
        topic: &str,
        channel_id: u16,
        sequence: u32,
        log_time: u64,
        msg: &M,
    ) -> Result<()> {
        let mut buf = std::mem::take(&mut self.buf);
        buf.clear();
        if let Err(e) = msg.encode(&mut buf) {
            self.buf = buf;
            return Err(SimError::LogEncode {
                topic: "caller-named topic",
                reason: format!("{topic}: {e}"),
            });
        }
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence,
            log_time,
            publish_time: log_time,
        };
        let result = match self.writer.as_mut() {
            None => Err(self.finished_error()),
            Some(writer) => writer
                .write_to_known_channel(&header, &buf)
                .map_err(|e| self.mcap_error(e)),
        };
        self.buf = buf;
        if result.is_ok() {
            self.last_log_time_ns = self.last_log_time_ns.max(log_time);
        }
        result
    }

    fn write_message<M: Encode>(&mut self, channel: Channel, log_time: u64, msg: &M) -> Result<()> {
        let mut buf = std::mem::take(&mut self.buf);
        buf.clear();
        let encoded = msg.encode(&mut buf).map_err(|e| SimError::LogEncode {
            topic: TOPICS[channel as usize],
            reason: e.to_string(),
        });
        let result = encoded.and_then(|()| self.write_raw(channel, log_time, &buf));
        self.buf = buf;
        result
    }

    fn write_raw(&mut self, channel: Channel, log_time: u64, data: &[u8]) -> Result<()> {
        let k = channel as usize;
        let header = mcap::records::MessageHeader {
            channel_id: self.channel_ids[k],
            sequence: self.sequences[k],
            log_time,
            publish_time: log_time,
        };
        let Some(writer) = self.writer.as_mut() else {
            return Err(self.finished_error());
        };
        let written = writer.write_to_known_channel(&header, data);
        written.map_err(|e| self.mcap_error(e))?;
        self.sequences[k] = self.sequences[k].wrapping_add(1);
        self.last_log_time_ns = self.last_log_time_ns.max(log_time);
        Ok(())
    }

    /// The temporary file while the log is open, the target once it is committed.
    fn temp_path(&self) -> &Path {
        self.pending
            .as_ref()
            .map_or(&self.final_path, PendingFile::path)
    }

    fn mcap_error(&self, e: mcap::McapError) -> SimError {
        let path = self.temp_path().to_path_buf();
        match e {
            mcap::McapError::Io(source) => SimError::Io { path, source },
            source => SimError::Mcap { path, source },
        }
    }

    fn finished_error(&self) -> SimError {
        SimError::InvalidInput {
            name: "log",
            reason: format!("{} was already finished", self.final_path.display()),
        }
    }
}

impl std::fmt::Debug for McapLog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapLog")
            .field("final_path", &self.final_path)
            .field("temp_path", &self.pending.as_ref().map(PendingFile::path))
            .field("open", &self.writer.is_some())
            .field("options", &self.options)
            .field("sequences", &self.sequences)
            .finish_non_exhaustive()
    }
}

impl Drop for McapLog {
    fn drop(&mut self) {
        if let Some(writer) = self.writer.take() {
            // `into_inner` skips the summary that dropping the writer would write.
            drop(writer.into_inner());
        }
        // An uncommitted `pending`, dropped after this, removes the temporary file; the target
        // was never touched.
    }
}

fn check_points(name: &'static str, points: &[Point3<f64>]) -> Result<()> {
    if points.is_empty() {
        return Err(SimError::EmptyInput { name });
    }
    match points.iter().position(|p| !p.iter().all(|v| v.is_finite())) {
        Some(index) => Err(SimError::NonFinite { name, index }),
        None => Ok(()),
    }
}

/// Indices kept when keeping at most one sample per `period_s`: the first, each one at least
/// `period_s` after the last kept (1 ns slack for accumulated time steps), and the last.
pub(super) fn subsample(t_s: &[f64], period_s: f64) -> impl Iterator<Item = usize> + '_ {
    let last_index = t_s.len().saturating_sub(1);
    let mut last_kept: Option<f64> = None;
    t_s.iter().enumerate().filter_map(move |(i, &t)| {
        let keep = match last_kept {
            None => true,
            Some(kept) => i == last_index || t - kept >= period_s - 1e-9,
        };
        if keep {
            last_kept = Some(t);
        }
        keep.then_some(i)
    })
}
