//! Plain `#[repr(C)]` geometry types that cross the plugin boundary.

use abi_stable::StableAbi;

/// A 2D vector in metres (positions) or metres per second (velocities), world frame:
/// origin at the field's lower-left corner, x to the right, y up.
#[repr(C)]
#[derive(StableAbi, Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Vec2f {
    /// x component.
    pub x: f32,
    /// y component.
    pub y: f32,
}

impl Vec2f {
    /// The zero vector.
    pub const ZERO: Vec2f = Vec2f { x: 0.0, y: 0.0 };

    /// Builds a vector from its components.
    pub const fn new(x: f32, y: f32) -> Self {
        Self { x, y }
    }

    /// Euclidean length.
    pub fn length(self) -> f32 {
        (self.x * self.x + self.y * self.y).sqrt()
    }

    /// Distance to another point.
    pub fn distance(self, other: Vec2f) -> f32 {
        (other - self).length()
    }

    /// Angle of this vector in radians, in [−π, π] (`atan2(y, x)`).
    pub fn angle(self) -> f32 {
        self.y.atan2(self.x)
    }

    /// Whether both components are finite.
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }
}

impl From<[f32; 2]> for Vec2f {
    fn from([x, y]: [f32; 2]) -> Self {
        Self { x, y }
    }
}

impl From<Vec2f> for [f32; 2] {
    fn from(v: Vec2f) -> Self {
        [v.x, v.y]
    }
}

impl core::ops::Add for Vec2f {
    type Output = Vec2f;
    fn add(self, o: Vec2f) -> Vec2f {
        Vec2f::new(self.x + o.x, self.y + o.y)
    }
}

impl core::ops::Sub for Vec2f {
    type Output = Vec2f;
    fn sub(self, o: Vec2f) -> Vec2f {
        Vec2f::new(self.x - o.x, self.y - o.y)
    }
}

impl core::ops::Mul<f32> for Vec2f {
    type Output = Vec2f;
    fn mul(self, k: f32) -> Vec2f {
        Vec2f::new(self.x * k, self.y * k)
    }
}

/// An axis-aligned rectangle (a static obstacle), given by its lower-left and upper-right corners.
#[repr(C)]
#[derive(StableAbi, Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Rect {
    /// Lower-left corner (smallest x and y).
    pub min: Vec2f,
    /// Upper-right corner (largest x and y).
    pub max: Vec2f,
}

impl Rect {
    /// Centre of the rectangle.
    pub fn center(&self) -> Vec2f {
        Vec2f::new(
            0.5 * (self.min.x + self.max.x),
            0.5 * (self.min.y + self.max.y),
        )
    }

    /// Half extents (half width, half height).
    pub fn half_extents(&self) -> Vec2f {
        Vec2f::new(
            0.5 * (self.max.x - self.min.x),
            0.5 * (self.max.y - self.min.y),
        )
    }

    /// Whether the point lies inside or on the border.
    pub fn contains(&self, p: Vec2f) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }

    /// Squared distance from a point to the rectangle (0 inside).
    pub fn distance_squared_to(&self, p: Vec2f) -> f32 {
        let dx = (self.min.x - p.x).max(0.0).max(p.x - self.max.x);
        let dy = (self.min.y - p.y).max(0.0).max(p.y - self.max.y);
        dx * dx + dy * dy
    }

    /// Distance from a point to the rectangle (0 inside).
    pub fn distance_to(&self, p: Vec2f) -> f32 {
        self.distance_squared_to(p).sqrt()
    }

    /// The point of the rectangle nearest to `p` (`p` itself inside).
    pub fn closest_point(&self, p: Vec2f) -> Vec2f {
        Vec2f::new(
            p.x.clamp(self.min.x, self.max.x),
            p.y.clamp(self.min.y, self.max.y),
        )
    }
}

/// A circle: one of the covering circles of an obstacle (paper §III-A, radius ρ3).
#[repr(C)]
#[derive(StableAbi, Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Circle {
    /// Centre.
    pub center: Vec2f,
    /// Radius in metres.
    pub radius: f32,
    /// Index into [`crate::MapInfo::rects`] of the obstacle this circle covers.
    pub rect: u32,
}
