//! Conversions from nalgebra and log times to Foxglove's message types.

use foxglove::Encode;
use foxglove::messages::{Pose, Quaternion, Timestamp};
use nalgebra::{Point3, UnitQuaternion};

/// Schema (name, encoding, `FileDescriptorSet`) and message encoding of a Foxglove message type.
pub(super) fn foxglove_schema<M: Encode>() -> (Option<foxglove::Schema>, String) {
    (M::get_schema(), M::get_message_encoding())
}

pub(super) fn timestamp(ns: u64) -> Timestamp {
    // Callers keep `ns` within u32 seconds (`McapLogOptions::validate`, `log_times`).
    let sec = u32::try_from(ns / 1_000_000_000).unwrap_or(u32::MAX);
    Timestamp::new(sec, (ns % 1_000_000_000) as u32)
}

pub(super) fn vector3(v: &nalgebra::Vector3<f64>) -> foxglove::messages::Vector3 {
    foxglove::messages::Vector3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

pub(super) fn point3(p: &Point3<f64>) -> foxglove::messages::Point3 {
    foxglove::messages::Point3 {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}

pub(super) fn quaternion(q: &UnitQuaternion<f64>) -> Quaternion {
    Quaternion {
        x: q.i,
        y: q.j,
        z: q.k,
        w: q.w,
    }
}

pub(super) fn pose(position: &Point3<f64>, orientation: &UnitQuaternion<f64>) -> Pose {
    Pose {
        position: Some(vector3(&position.coords)),
        orientation: Some(quaternion(orientation)),
    }
}

/// A line strip through `points` (world frame) in `style`'s colour and thickness.
pub(super) fn line_strip(
    points: &[Point3<f64>],
    style: &super::style::LineStyle,
) -> foxglove::messages::LinePrimitive {
    foxglove::messages::LinePrimitive {
        r#type: foxglove::messages::line_primitive::Type::LineStrip as i32,
        pose: Some(pose(&Point3::origin(), &UnitQuaternion::identity())),
        thickness: style.thickness_m,
        scale_invariant: false,
        points: points.iter().map(point3).collect(),
        color: Some(style.color.to_foxglove()),
        colors: Vec::new(),
        indices: Vec::new(),
    }
}
