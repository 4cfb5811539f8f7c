//! What the log draws with: colours, line styles and obstacle boxes, checked before writing.

use foxglove::messages::Color;
use nalgebra::Point3;

use super::topics::PathTopic;
use crate::{Result, SimError};

/// An RGBA colour, each channel in `[0, 1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rgba {
    /// Red, in `[0, 1]`.
    pub r: f64,
    /// Green, in `[0, 1]`.
    pub g: f64,
    /// Blue, in `[0, 1]`.
    pub b: f64,
    /// Opacity, in `[0, 1]` (1 is opaque).
    pub a: f64,
}

impl Rgba {
    /// A colour from its four channels (checked when it is written).
    pub const fn new(r: f64, g: f64, b: f64, a: f64) -> Self {
        Self { r, g, b, a }
    }

    /// Default obstacle colour: translucent grey, so paths behind boxes stay visible.
    pub const OBSTACLE: Self = Self::new(0.55, 0.57, 0.62, 0.6);

    pub(super) fn validate(self, name: &'static str) -> Result<()> {
        for (channel, value) in [("r", self.r), ("g", self.g), ("b", self.b), ("a", self.a)] {
            if !(0.0..=1.0).contains(&value) {
                return Err(SimError::InvalidInput {
                    name,
                    reason: format!("colour channel {channel} = {value} is outside [0, 1]"),
                });
            }
        }
        Ok(())
    }

    pub(super) fn to_foxglove(self) -> Color {
        Color {
            r: self.r,
            g: self.g,
            b: self.b,
            a: self.a,
        }
    }
}

/// How a path is drawn: colour and line thickness in world metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineStyle {
    /// Line colour.
    pub color: Rgba,
    /// Line thickness in metres (scales with distance from the camera); finite, `> 0`.
    pub thickness_m: f64,
}

impl LineStyle {
    /// The default style of each topic, chosen to tell the three apart at a glance:
    /// raw path red, 0.05 m; waypoints orange, 0.08 m (spheres of 0.3 m); smoothed curve green,
    /// 0.12 m.
    pub fn for_topic(topic: PathTopic) -> Self {
        match topic {
            PathTopic::Raw => Self {
                color: Rgba::new(0.85, 0.2, 0.2, 1.0),
                thickness_m: 0.05,
            },
            PathTopic::Waypoints => Self {
                color: Rgba::new(1.0, 0.6, 0.1, 1.0),
                thickness_m: 0.08,
            },
            PathTopic::Smoothed => Self {
                color: Rgba::new(0.15, 0.75, 0.3, 1.0),
                thickness_m: 0.12,
            },
        }
    }

    pub(super) fn validate(&self) -> Result<()> {
        self.color.validate("style.color")?;
        if !(self.thickness_m.is_finite() && self.thickness_m > 0.0) {
            return Err(SimError::InvalidInput {
                name: "style.thickness_m",
                reason: format!("{} is not a finite positive thickness", self.thickness_m),
            });
        }
        Ok(())
    }
}

/// An axis-aligned box in world coordinates (ENU, metres): an obstacle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Box3 {
    /// The corner with the smallest coordinates.
    pub min: Point3<f64>,
    /// The corner with the largest coordinates.
    pub max: Point3<f64>,
}

impl Box3 {
    /// A box from its two corners; every coordinate finite and `min ≤ max` on each axis.
    ///
    /// # Errors
    /// [`SimError::NonFinite`] when a coordinate is NaN or infinite; [`SimError::InvalidInput`]
    /// naming the corners when `min > max` on some axis.
    pub fn new(min: Point3<f64>, max: Point3<f64>) -> Result<Self> {
        let b = Self { min, max };
        b.validate(0)?;
        Ok(b)
    }

    pub(super) fn validate(&self, index: usize) -> Result<()> {
        if !self
            .min
            .iter()
            .chain(self.max.iter())
            .all(|v| v.is_finite())
        {
            return Err(SimError::NonFinite {
                name: "boxes",
                index,
            });
        }
        if (0..3).all(|k| self.min[k] <= self.max[k]) {
            Ok(())
        } else {
            Err(SimError::InvalidInput {
                name: "boxes",
                reason: format!(
                    "box {index} has min {:?} > max {:?} on some axis",
                    self.min.coords.as_slice(),
                    self.max.coords.as_slice()
                ),
            })
        }
    }
}
