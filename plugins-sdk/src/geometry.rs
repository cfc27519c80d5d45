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
    #[inline]
    pub const fn new(x: f32, y: f32) -> Self {
        Self { x, y }
    }

    /// The unit vector of heading `angle` (radians counter-clockwise from +x): `(cos, sin)`.
    /// Any finite angle works, wrapped or not.
    ///
    /// ```
    /// use plugins_sdk::Vec2f;
    /// let north = Vec2f::from_angle(std::f32::consts::FRAC_PI_2);
    /// assert!(north.x.abs() < 1e-6 && (north.y - 1.0).abs() < 1e-6);
    /// assert_eq!(Vec2f::from_angle(0.0), Vec2f::new(1.0, 0.0));
    /// ```
    #[inline]
    pub fn from_angle(angle: f32) -> Self {
        let (sin, cos) = angle.sin_cos();
        Self::new(cos, sin)
    }

    /// Dot product `x·x' + y·y'`.
    ///
    /// ```
    /// use plugins_sdk::Vec2f;
    /// assert_eq!(Vec2f::new(1.0, 2.0).dot(Vec2f::new(3.0, -1.0)), 1.0);
    /// ```
    #[inline]
    pub fn dot(self, other: Vec2f) -> f32 {
        self.x * other.x + self.y * other.y
    }

    /// Squared Euclidean length (`self.dot(self)`, no square root).
    #[inline]
    pub fn length_squared(self) -> f32 {
        self.dot(self)
    }

    /// Euclidean length.
    #[inline]
    pub fn length(self) -> f32 {
        (self.x * self.x + self.y * self.y).sqrt()
    }

    /// Distance to another point.
    #[inline]
    pub fn distance(self, other: Vec2f) -> f32 {
        (other - self).length()
    }

    /// The unit vector with this direction, or [`Vec2f::ZERO`] when there is none: when the
    /// length is zero or not finite (a component is NaN or infinite). Never NaN.
    ///
    /// ```
    /// use plugins_sdk::Vec2f;
    /// assert_eq!(Vec2f::new(3.0, 4.0).normalized(), Vec2f::new(0.6, 0.8));
    /// assert_eq!(Vec2f::ZERO.normalized(), Vec2f::ZERO);
    /// assert_eq!(Vec2f::new(f32::NAN, 1.0).normalized(), Vec2f::ZERO);
    /// ```
    #[inline]
    pub fn normalized(self) -> Vec2f {
        let len = self.length();
        if len > 0.0 && len.is_finite() {
            Vec2f::new(self.x / len, self.y / len)
        } else {
            Vec2f::ZERO
        }
    }

    /// Angle of this vector in radians, in [−π, π] (`atan2(y, x)`; 0 for the zero vector).
    ///
    /// ```
    /// use plugins_sdk::Vec2f;
    /// assert_eq!(Vec2f::new(-1.0, 0.0).angle(), std::f32::consts::PI);
    /// assert_eq!(Vec2f::ZERO.angle(), 0.0);
    /// ```
    #[inline]
    pub fn angle(self) -> f32 {
        self.y.atan2(self.x)
    }

    /// Whether both components are finite.
    #[inline]
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }
}

/// `Vec2f::from([x, y])`, or `[x, y].into()`.
impl From<[f32; 2]> for Vec2f {
    #[inline]
    fn from([x, y]: [f32; 2]) -> Self {
        Self { x, y }
    }
}

impl From<Vec2f> for [f32; 2] {
    #[inline]
    fn from(v: Vec2f) -> Self {
        [v.x, v.y]
    }
}

impl core::ops::Add for Vec2f {
    type Output = Vec2f;
    #[inline]
    fn add(self, o: Vec2f) -> Vec2f {
        Vec2f::new(self.x + o.x, self.y + o.y)
    }
}

impl core::ops::Sub for Vec2f {
    type Output = Vec2f;
    #[inline]
    fn sub(self, o: Vec2f) -> Vec2f {
        Vec2f::new(self.x - o.x, self.y - o.y)
    }
}

impl core::ops::Mul<f32> for Vec2f {
    type Output = Vec2f;
    #[inline]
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
    #[inline]
    pub fn center(&self) -> Vec2f {
        Vec2f::new(
            0.5 * (self.min.x + self.max.x),
            0.5 * (self.min.y + self.max.y),
        )
    }

    /// Half extents (half width, half height).
    #[inline]
    pub fn half_extents(&self) -> Vec2f {
        Vec2f::new(
            0.5 * (self.max.x - self.min.x),
            0.5 * (self.max.y - self.min.y),
        )
    }

    /// Whether the point lies inside or on the border.
    #[inline]
    pub fn contains(&self, p: Vec2f) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }

    /// Squared distance from a point to the rectangle (0 inside and on the border): compare it
    /// with a squared radius to test "within r of the obstacle" without a square root.
    ///
    /// ```
    /// use plugins_sdk::{Rect, Vec2f};
    /// let r = Rect { min: Vec2f::new(1.0, 1.0), max: Vec2f::new(2.0, 2.0) };
    /// assert_eq!(r.distance_squared_to(Vec2f::new(5.0, 6.0)), 25.0); // 3² + 4²
    /// assert_eq!(r.distance_squared_to(Vec2f::new(1.5, 2.0)), 0.0);
    /// ```
    #[inline]
    pub fn distance_squared_to(&self, p: Vec2f) -> f32 {
        let dx = (self.min.x - p.x).max(0.0).max(p.x - self.max.x);
        let dy = (self.min.y - p.y).max(0.0).max(p.y - self.max.y);
        dx * dx + dy * dy
    }

    /// Distance from a point to the rectangle (0 inside).
    #[inline]
    pub fn distance_to(&self, p: Vec2f) -> f32 {
        self.distance_squared_to(p).sqrt()
    }

    /// The point of the rectangle nearest to `p` (`p` itself inside).
    #[inline]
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
