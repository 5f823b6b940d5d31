//! Configuration of a [`crate::TsdfVolume`] (Table I: `e_3D` = 1.1 cm).

use crate::error::TsdfError;
use nbv_core::nalgebra::Point3;
use nbv_core::Aabb;
use serde::{Deserialize, Serialize};

/// The largest valid [`TsdfConfig::max_weight`]: weights are stored in a `u8`.
const MAX_WEIGHT_CAP: f32 = u8::MAX as f32;

/// Parameters of a TSDF volume.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TsdfConfig {
    /// The mapped volume, world, metres (default: the paper's 6 x 5 x 1.5 m
    /// room, `[-3, 3] x [-2.5, 2.5] x [0, 1.5]`). The voxel grid starts at
    /// `bounds.min` and covers the box with whole voxels (it may overhang
    /// `bounds.max` by less than one voxel).
    pub bounds: Aabb,
    /// Voxel edge `e_3D`, metres (default 0.011, Table I).
    pub voxel_size: f64,
    /// Truncation distance of the signed distance, metres (default 0.03,
    /// KinFu's). Must be at least one voxel.
    pub truncation: f64,
    /// Weight cap: a voxel's weight (one per observation) never exceeds this
    /// (default 128, KinFu's cap). Between 1 and 255: the weight is stored in
    /// one byte per voxel (see the crate docs' memory layout), so weights
    /// saturate at 255 at most. Rounded to the nearest integer.
    pub max_weight: f32,
    /// Carve free space along the whole ray from the camera to the surface
    /// (default true). When false only the blocks that the truncation band
    /// of some pixel's surface (`|sdf| <= truncation`) overlaps are updated,
    /// every voxel of them in front of its surface or within the truncation
    /// behind it, as Open3D's `VoxelBlockGrid` and voxel hashing do (the
    /// "near-surface" integration); free space in other blocks stays
    /// unknown.
    pub carve_free_space: bool,
    /// For pixels with no return (0, NaN, negative, beyond the sensor's
    /// `max_range`): carve free space up to this z-depth, metres (default
    /// `None`: such pixels change nothing). Only with `carve_free_space`.
    pub carve_no_return: Option<f64>,
}

impl Default for TsdfConfig {
    fn default() -> Self {
        Self {
            bounds: Aabb {
                min: Point3::new(-3.0, -2.5, 0.0),
                max: Point3::new(3.0, 2.5, 1.5),
            },
            voxel_size: 0.011,
            truncation: 0.03,
            max_weight: 128.0,
            carve_free_space: true,
            carve_no_return: None,
        }
    }
}

impl TsdfConfig {
    /// A default configuration over `bounds` with voxel edge `voxel_size`
    /// and a truncation of `trunc_voxels` voxels.
    pub fn with_bounds(bounds: Aabb, voxel_size: f64, trunc_voxels: f64) -> Self {
        Self {
            bounds,
            voxel_size,
            truncation: voxel_size * trunc_voxels,
            ..Self::default()
        }
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), TsdfError> {
        Aabb::new(self.bounds.min, self.bounds.max)?;
        let bad = |field, value: f64, expected| TsdfError::InvalidConfig {
            field,
            value,
            expected,
        };
        if !self.voxel_size.is_finite() || self.voxel_size <= 0.0 {
            return Err(bad("voxel_size", self.voxel_size, "finite and > 0 m"));
        }
        if !self.truncation.is_finite() || self.truncation < self.voxel_size {
            return Err(bad(
                "truncation",
                self.truncation,
                "finite and >= voxel_size",
            ));
        }
        if !self.max_weight.is_finite() || !(1.0..=MAX_WEIGHT_CAP).contains(&self.max_weight) {
            return Err(bad(
                "max_weight",
                self.max_weight as f64,
                "between 1 and 255: the weight is stored in one byte per voxel, so cap it at 255 at most; KinFu's default is 128",
            ));
        }
        if let Some(r) = self.carve_no_return {
            if !r.is_finite() || r <= 0.0 {
                return Err(bad("carve_no_return", r, "finite and > 0 m"));
            }
        }
        let e = self.bounds.extent();
        if e.x <= 0.0 || e.y <= 0.0 || e.z <= 0.0 {
            return Err(bad(
                "bounds",
                e.x.min(e.y).min(e.z),
                "a box with positive extent on every axis",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::TsdfConfig;
    use crate::error::TsdfError;

    /// `max_weight` must fit the one-byte weight: 255 is valid, 300 is an
    /// error that names the field and says why and what to use.
    #[test]
    fn max_weight_must_fit_one_byte() {
        let mut c = TsdfConfig {
            max_weight: 255.0,
            ..TsdfConfig::default()
        };
        assert!(c.validate().is_ok());
        c.max_weight = 1.0;
        assert!(c.validate().is_ok());
        for bad in [300.0, 255.5, 65535.0, 0.5, f32::INFINITY] {
            c.max_weight = bad;
            let e = c.validate().unwrap_err();
            assert!(
                matches!(
                    e,
                    TsdfError::InvalidConfig {
                        field: "max_weight",
                        ..
                    }
                ),
                "{e:?}"
            );
            if bad == 300.0 {
                let msg = e.to_string();
                assert!(msg.contains("max_weight = 300"), "{msg}");
                assert!(msg.contains("one byte"), "{msg}");
                assert!(msg.contains("255"), "{msg}");
            }
        }
    }
}
