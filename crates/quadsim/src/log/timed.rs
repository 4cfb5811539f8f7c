//! Timed content on channels the caller names: boxes at their pose at a time (moving
//! obstacles), point clouds (sensor scans) and occupied cells (an occupancy-map snapshot), so a
//! log can show a map filling in and obstacles moving through it.

use std::collections::BTreeMap;

use foxglove::messages::{
    CubePrimitive, PackedElementField, PointCloud, SceneEntity, SceneUpdate, packed_element_field,
};
use nalgebra::{Point3, UnitQuaternion, Vector3};

use super::messages::{foxglove_schema, line_strip, pose, timestamp, vector3};
use super::style::{Box3, LineStyle, Rgba};
use super::topics::{TOPICS, WORLD_FRAME};
use super::writer::McapLog;
use crate::{Result, SimError};

/// Topic on which a flight log puts its moving obstacles (`foxglove.SceneUpdate`, one cube per
/// mover, one message per logged time).
pub const TOPIC_MOVERS: &str = "/obstacles/moving";

/// Topic on which a log puts occupancy-map snapshots (`foxglove.SceneUpdate`, one cube per
/// occupied cell).
pub const TOPIC_OCCUPIED_CELLS: &str = "/map/occupied";

/// Colour of moving obstacles: orange, so they stand out from the grey static ones.
pub const MOVER_COLOR: Rgba = Rgba::new(0.95, 0.55, 0.1, 0.8);

/// Colour of occupied cells: a translucent blue.
pub const OCCUPIED_COLOR: Rgba = Rgba::new(0.2, 0.45, 0.9, 0.5);

/// The schema of a caller-named channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum TimedSchema {
    SceneUpdate,
    PointCloud,
}

impl TimedSchema {
    fn name(self) -> &'static str {
        match self {
            Self::SceneUpdate => "foxglove.SceneUpdate",
            Self::PointCloud => "foxglove.PointCloud",
        }
    }
}

/// A caller-named channel: its MCAP id, schema and next sequence number.
#[derive(Debug)]
pub(super) struct TimedChannel {
    id: u16,
    schema: TimedSchema,
    sequence: u32,
}

/// Caller-named channels by topic; registered on first use, so ids follow first-use order.
pub(super) type TimedChannels = BTreeMap<String, TimedChannel>;

impl McapLog {
    /// Logs `boxes` at time `t_s` (seconds since the flight start) on `topic` as one scene
    /// entity named after the topic, one `CubePrimitive` per box in `color`. A later message on
    /// the same topic replaces it in Foxglove, so calling this at a fixed rate shows the boxes
    /// moving ([`TOPIC_MOVERS`] is the topic flight logs use). An empty slice clears the entity.
    ///
    /// # Errors
    /// [`SimError::InvalidInput`] for a topic that is empty, one of the fixed topics, or already
    /// used with another schema; for a bad box or colour; for a time that is negative or past
    /// the last Foxglove timestamp; [`SimError::NonFinite`] for a NaN or infinite time. Nothing
    /// is written then. [`SimError::Io`] / [`SimError::Mcap`] when writing fails.
    pub fn write_boxes_at(
        &mut self,
        topic: &str,
        t_s: f64,
        boxes: &[Box3],
        color: Rgba,
    ) -> Result<()> {
        color.validate("color")?;
        for (i, b) in boxes.iter().enumerate() {
            b.validate(i)?;
        }
        let log_time = self.log_time(t_s)?;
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
        self.write_cubes(topic, log_time, cubes)
    }

    /// Logs an occupancy snapshot at time `t_s` on `topic` as one scene entity of one
    /// `CubePrimitive` of edge `cell_size_m` per occupied cell, centred on `centres` (world
    /// frame, metres; [`TOPIC_OCCUPIED_CELLS`] is the usual topic). A later snapshot on the same
    /// topic replaces it, so logging one per map update shows the map filling in.
    ///
    /// # Errors
    /// As [`McapLog::write_boxes_at`], and [`SimError::InvalidInput`] unless `cell_size_m` is
    /// finite and `> 0`, [`SimError::NonFinite`] naming the first NaN or infinite centre.
    pub fn write_occupied_cells(
        &mut self,
        topic: &str,
        t_s: f64,
        centres: &[Point3<f64>],
        cell_size_m: f64,
    ) -> Result<()> {
        if !(cell_size_m.is_finite() && cell_size_m > 0.0) {
            return Err(SimError::InvalidInput {
                name: "cell_size_m",
                reason: format!("{cell_size_m} is not a finite size > 0 m"),
            });
        }
        check_finite_points("centres", centres)?;
        let log_time = self.log_time(t_s)?;
        let color = Some(OCCUPIED_COLOR.to_foxglove());
        let size = Some(vector3(&Vector3::repeat(cell_size_m)));
        let cubes = centres
            .iter()
            .map(|c| CubePrimitive {
                pose: Some(pose(c, &UnitQuaternion::identity())),
                size,
                color,
            })
            .collect();
        self.write_cubes(topic, log_time, cubes)
    }

    /// Logs `points` (world frame, metres) at time `t_s` on `topic` as a `foxglove.PointCloud`
    /// with `float32` fields `x`, `y`, `z` (12 bytes a point): the format sensor scans use. An
    /// empty slice logs an empty cloud. `float32` keeps positions to about 0.1 mm within 2 km of
    /// the origin.
    ///
    /// # Errors
    /// [`SimError::InvalidInput`] for a topic that is empty, one of the fixed topics, or already
    /// used with another schema, or for a bad time; [`SimError::NonFinite`] naming the first NaN
    /// or infinite point or a non-finite time. Nothing is written then. [`SimError::Io`] /
    /// [`SimError::Mcap`] when writing fails.
    pub fn write_point_cloud(
        &mut self,
        topic: &str,
        t_s: f64,
        points: &[Point3<f64>],
    ) -> Result<()> {
        check_finite_points("points", points)?;
        let log_time = self.log_time(t_s)?;
        let mut data = Vec::with_capacity(points.len() * 12);
        for p in points {
            for v in [p.x, p.y, p.z] {
                // f32 on purpose: the size Foxglove and sensor drivers use.
                #[expect(clippy::cast_possible_truncation, reason = "float32 point fields")]
                data.extend_from_slice(&(v as f32).to_le_bytes());
            }
        }
        let field = |name: &str, offset: u32| PackedElementField {
            name: name.to_owned(),
            offset,
            r#type: packed_element_field::NumericType::Float32 as i32,
        };
        let cloud = PointCloud {
            timestamp: Some(timestamp(log_time)),
            frame_id: WORLD_FRAME.to_owned(),
            pose: Some(pose(&Point3::origin(), &UnitQuaternion::identity())),
            point_stride: 12,
            fields: vec![field("x", 0), field("y", 4), field("z", 8)],
            data: data.into(),
        };
        let id = self.timed_channel(topic, TimedSchema::PointCloud)?;
        self.write_timed(topic, id, log_time, &cloud)
    }

    /// Logs a line strip through `points` (world frame, metres) at time `t_s` on `topic` as one
    /// scene entity named after the topic. A later message on the same topic replaces it, so a
    /// plan logged at every replan shows the plan changing. An empty slice clears the entity.
    ///
    /// # Errors
    /// As [`McapLog::write_boxes_at`] for the topic and time; [`SimError::InvalidInput`] for a
    /// bad style; [`SimError::NonFinite`] naming the first NaN or infinite point. Nothing is
    /// written then. [`SimError::Io`] / [`SimError::Mcap`] when writing fails.
    pub fn write_line_at(
        &mut self,
        topic: &str,
        t_s: f64,
        points: &[Point3<f64>],
        style: &LineStyle,
    ) -> Result<()> {
        style.validate()?;
        check_finite_points("points", points)?;
        let log_time = self.log_time(t_s)?;
        let lines = if points.is_empty() {
            Vec::new()
        } else {
            vec![line_strip(points, style)]
        };
        self.write_entity(
            topic,
            log_time,
            SceneEntity {
                lines,
                ..SceneEntity::default()
            },
        )
    }

    fn write_cubes(&mut self, topic: &str, log_time: u64, cubes: Vec<CubePrimitive>) -> Result<()> {
        self.write_entity(
            topic,
            log_time,
            SceneEntity {
                cubes,
                ..SceneEntity::default()
            },
        )
    }

    /// Writes `entity` (its primitives) as the one entity of a scene update on `topic`, stamped
    /// `log_time` in the world frame, with the topic as its id so a later update replaces it.
    fn write_entity(&mut self, topic: &str, log_time: u64, entity: SceneEntity) -> Result<()> {
        let update = SceneUpdate {
            deletions: Vec::new(),
            entities: vec![SceneEntity {
                timestamp: Some(timestamp(log_time)),
                frame_id: WORLD_FRAME.to_owned(),
                id: topic.to_owned(),
                ..entity
            }],
        };
        let id = self.timed_channel(topic, TimedSchema::SceneUpdate)?;
        self.write_timed(topic, id, log_time, &update)
    }

    /// The channel id of `topic`, registering it with `schema` on first use.
    fn timed_channel(&mut self, topic: &str, schema: TimedSchema) -> Result<u16> {
        let bad = |reason: String| SimError::InvalidInput {
            name: "topic",
            reason,
        };
        if topic.is_empty() {
            return Err(bad("a topic needs a name, got \"\"".to_owned()));
        }
        if TOPICS.contains(&topic) {
            return Err(bad(format!(
                "{topic:?} is one of the log's fixed topics; choose another name"
            )));
        }
        if let Some(c) = self.timed.get(topic) {
            if c.schema != schema {
                return Err(bad(format!(
                    "{topic:?} carries {}, not {}",
                    c.schema.name(),
                    schema.name()
                )));
            }
            return Ok(c.id);
        }
        let (schema_def, encoding) = match schema {
            TimedSchema::SceneUpdate => foxglove_schema::<SceneUpdate>(),
            TimedSchema::PointCloud => foxglove_schema::<PointCloud>(),
        };
        let id = self.add_channel(topic, schema_def, &encoding)?;
        self.timed.insert(
            topic.to_owned(),
            TimedChannel {
                id,
                schema,
                sequence: 0,
            },
        );
        Ok(id)
    }

    fn write_timed<M: foxglove::Encode>(
        &mut self,
        topic: &str,
        id: u16,
        log_time: u64,
        msg: &M,
    ) -> Result<()> {
        let sequence = self.timed.get(topic).map_or(0, |c| c.sequence);
        self.write_encoded(topic, id, sequence, log_time, msg)?;
        if let Some(c) = self.timed.get_mut(topic) {
            c.sequence = c.sequence.wrapping_add(1);
        }
        Ok(())
    }
}

fn check_finite_points(name: &'static str, points: &[Point3<f64>]) -> Result<()> {
    match points.iter().position(|p| !p.iter().all(|v| v.is_finite())) {
        Some(index) => Err(SimError::NonFinite { name, index }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests;
