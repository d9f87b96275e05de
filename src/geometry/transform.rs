//! The placement of an object in the world: scale, then rotate, then translate.

use glam::{DMat3, DVec3};

use crate::error::{Error, Result};

/// An affine object-to-world transform `p_world = T + R·(S ⊙ p)`.
///
/// The rotation is given as three angles in degrees about the world x, y and z axes, applied in
/// that order (x first), each counter-clockwise when looking down the axis towards the origin
/// (right-handed). So `rotate = [0, 0, 90]` turns the object's +x axis onto world +y.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    linear: DMat3,
    translation: DVec3,
}

impl Default for Transform {
    fn default() -> Self {
        Transform::IDENTITY
    }
}

impl Transform {
    pub const IDENTITY: Transform = Transform {
        linear: DMat3::IDENTITY,
        translation: DVec3::ZERO,
    };

    /// Build from a translation, rotation angles (degrees, about x then y then z) and per-axis
    /// scale. Every scale factor must be finite and non-zero, every value finite.
    pub fn new(translate: [f64; 3], rotate_deg: [f64; 3], scale: [f64; 3]) -> Result<Transform> {
        let all = translate.iter().chain(&rotate_deg).chain(&scale);
        if let Some(v) = all.clone().find(|v| !v.is_finite()) {
            return Err(Error::invalid(format!(
                "transform value {v} is not finite: expected finite translate, rotate and scale"
            )));
        }
        if let Some(s) = scale.iter().find(|s| **s == 0.0) {
            return Err(Error::invalid(format!(
                "scale factor {s} would flatten the object: expected non-zero scale factors"
            )));
        }
        let [rx, ry, rz] = rotate_deg.map(f64::to_radians);
        let rotation =
            DMat3::from_rotation_z(rz) * DMat3::from_rotation_y(ry) * DMat3::from_rotation_x(rx);
        Ok(Transform {
            linear: rotation * DMat3::from_diagonal(DVec3::from_array(scale)),
            translation: DVec3::from_array(translate),
        })
    }

    /// Map an object-space point to world space.
    #[inline]
    pub fn apply(&self, p: DVec3) -> DVec3 {
        self.linear * p + self.translation
    }

    /// The linear part (rotation times scale).
    pub fn linear(&self) -> DMat3 {
        self.linear
    }

    /// The translation: where the object's origin lands.
    pub fn translation(&self) -> DVec3 {
        self.translation
    }

    /// True when this is exactly the identity (lets loaders skip the multiply).
    pub fn is_identity(&self) -> bool {
        *self == Transform::IDENTITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_is_scale_rotate_translate() {
        let t = Transform::new([10.0, 0.0, 0.0], [0.0, 0.0, 90.0], [2.0, 1.0, 1.0]).unwrap();
        // (1,0,0) → scaled (2,0,0) → rotated (0,2,0) → translated (10,2,0).
        let p = t.apply(DVec3::X);
        assert!((p - DVec3::new(10.0, 2.0, 0.0)).length() < 1e-12, "{p}");
    }

    #[test]
    fn x_rotation_comes_before_z_rotation() {
        let t = Transform::new([0.0; 3], [90.0, 0.0, 90.0], [1.0; 3]).unwrap();
        // +y → (x by 90°) +z → (z by 90°) stays +z.
        assert!((t.apply(DVec3::Y) - DVec3::Z).length() < 1e-12);
        // +x → (x) +x → (z) +y.
        assert!((t.apply(DVec3::X) - DVec3::Y).length() < 1e-12);
    }

    #[test]
    fn zero_scale_is_refused() {
        let e = Transform::new([0.0; 3], [0.0; 3], [1.0, 0.0, 1.0]).unwrap_err();
        assert!(e.to_string().contains("non-zero"), "{e}");
    }
}
