//! EvaluatePoses: gains of candidate views by ray casting M3D (Section
//! III-D) behind [`nbv_core::GainEvaluator`].
//!
//! Every evaluator here renders a *virtual depth image* from each candidate
//! view `V_i`: one ray per pixel of a pinhole camera with the sensor's field
//! of view at a configurable, usually reduced, resolution
//! ([`GainConfig`], default 160 x 120). Each view's gain is a sum over its
//! pixels in row-major order, multiplied by `(W * H) / (w * h)` (W x H the
//! sensor's full resolution, 640 x 480 for the Xtion) so that gains are in
//! full-resolution pixel units and `g_th` = 5500 (Table I) keeps its meaning
//! at any virtual resolution.
//!
//! Rays are limited to [`GainConfig::max_range`] (default `r_max` = 2.0 m,
//! Table I; the sensor itself sees to 3.5 m, but the planner only trusts
//! views whose POI lies within `r_max`, so the gain counts what the planned
//! views can resolve).
//!
//! Parallelism and determinism: views are evaluated in parallel with rayon,
//! each view's gain by one thread, serially over its pixels in a fixed
//! order, so the result is bit-identical for any number of threads. The
//! camera-frame ray table is built once when the evaluator is created;
//! nothing is allocated per view or per ray.
//!
//! | evaluator | rewards |
//! |---|---|
//! | [`RayCastGain`] | the paper's eq. (10)-(11): rays that stop at unknown voxels, weighted by squared distance |
//! | [`UnobservedVoxelGain`] | the number of unknown voxels visible (not behind an occupied one) |
//! | [`OcclusionAwareGain`] | occupancy entropy of the voxels along each ray, weighted by the probability that they are visible |
//! | [`RearSideVoxelGain`] | observed surfaces whose rear side is still unknown |
//! | [`RearSideEntropyGain`] | entropy of the unknown space right behind observed surfaces |
//! | [`PerRayGain`] | any per-ray score you write ([`RayScore`], or a closure) |

mod cover;
mod per_ray;
mod raycast;
mod volumetric;

pub use per_ray::{march, PerRayGain, RayContext, RaySample, RayScore, StopPolicy};
pub use raycast::{ExplorationReach, RayCastGain};
pub use volumetric::{
    OcclusionAwareGain, OcclusionAwareParams, RearSideEntropyGain, RearSideParams,
    RearSideVoxelGain, UnobservedVoxelGain,
};

use crate::error::ViewsError;
use nalgebra::{Isometry3, Point3, Vector3};
use nbv_core::{geom::isometry_is_finite, CameraIntrinsics, Candidate, Ray};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The virtual camera used by every gain evaluator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct GainConfig {
    /// Virtual image width, pixels (default 160).
    pub width: usize,
    /// Virtual image height, pixels (default 120).
    pub height: usize,
    /// The real sensor at full resolution: its field of view is kept and
    /// its pixel count is the unit of the gains (default the Xtion at
    /// 640 x 480, [`CameraIntrinsics::xtion`]).
    pub sensor: CameraIntrinsics,
    /// Longest ray, metres (default 2.0, `r_max` of Table I).
    pub max_range: f64,
}

impl Default for GainConfig {
    fn default() -> Self {
        Self {
            width: 160,
            height: 120,
            sensor: CameraIntrinsics::xtion(),
            max_range: 2.0,
        }
    }
}

impl GainConfig {
    /// Checks the virtual image size (at most 4096 x 4096), the sensor
    /// intrinsics and the range.
    pub fn validate(&self) -> Result<(), ViewsError> {
        for (name, v) in [("width", self.width), ("height", self.height)] {
            if v == 0 || v > 4096 {
                return Err(ViewsError::InvalidParameter {
                    name,
                    value: v as f64,
                    expected: "1 to 4096 pixels",
                });
            }
        }
        self.sensor.validate()?;
        if !self.max_range.is_finite() || self.max_range <= 0.0 {
            return Err(ViewsError::InvalidParameter {
                name: "max_range",
                value: self.max_range,
                expected: "finite and > 0 metres",
            });
        }
        Ok(())
    }

    /// The intrinsics of the virtual image.
    pub fn virtual_intrinsics(&self) -> CameraIntrinsics {
        self.sensor.scaled(self.width, self.height)
    }

    /// The weight of one virtual pixel in full-resolution pixels,
    /// `(W * H) / (w * h)` (16 at the defaults).
    pub fn pixel_weight(&self) -> f64 {
        self.sensor.pixels() as f64 / (self.width * self.height) as f64
    }
}

/// The camera-frame unit directions of the virtual image, row-major.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct RayTable {
    pub(crate) config: GainConfig,
    pub(crate) dirs: Vec<Vector3<f64>>,
    /// Per pixel, the distance along its unit ray at which the z-depth
    /// reaches the sensor's `min_range`: nearer than this the sensor
    /// measures nothing, metres.
    pub(crate) near: Vec<f64>,
    pub(crate) weight: f64,
    /// The image in tiles of [`TILE`] x [`TILE`] pixels (smaller at the
    /// right and bottom edges), for the EXPLORATION bound.
    pub(crate) tiles: Vec<Tile>,
}

/// Pixels along a tile's edge.
pub(crate) const TILE: usize = 4;

/// A tile of the virtual image: the unit direction at its centre (camera
/// frame) and how far its pixels' unit rays are from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Tile {
    /// Unit direction, camera frame.
    pub(crate) dir: Vector3<f64>,
    /// The largest `|d - dir|` over the tile's unit pixel directions `d`:
    /// at ray parameter `t` every pixel's ray is within `t * chord` of the
    /// centre ray's point.
    pub(crate) chord: f64,
    /// Pixels in the tile.
    pub(crate) pixels: usize,
    /// The smallest [`RayTable::near`] of the tile's pixels, metres: a ray
    /// of the tile that stops nearer scores nothing.
    pub(crate) near: f64,
}

impl RayTable {
    pub(crate) fn new(config: GainConfig) -> Result<Self, ViewsError> {
        config.validate()?;
        Ok(Self::build(config))
    }

    /// Builds without validating (the caller has).
    pub(crate) fn build(config: GainConfig) -> Self {
        let k = config.virtual_intrinsics();
        let mut dirs = Vec::with_capacity(k.pixels());
        for v in 0..k.height {
            for u in 0..k.width {
                dirs.push(k.pixel_ray(u, v).normalize());
            }
        }
        // Unit directions of a pinhole camera have z > 0.
        let near: Vec<f64> = dirs.iter().map(|d| config.sensor.min_range / d.z).collect();
        let mut tiles = Vec::new();
        for v0 in (0..k.height).step_by(TILE) {
            for u0 in (0..k.width).step_by(TILE) {
                let (u1, v1) = ((u0 + TILE).min(k.width), (v0 + TILE).min(k.height));
                let pixel = |u: usize, v: usize| dirs[v * k.width + u];
                let mut sum = Vector3::zeros();
                for v in v0..v1 {
                    for u in u0..u1 {
                        sum += pixel(u, v);
                    }
                }
                let dir = sum.normalize();
                let mut chord: f64 = 0.0;
                let mut tile_near = f64::INFINITY;
                for v in v0..v1 {
                    for u in u0..u1 {
                        chord = chord.max((pixel(u, v) - dir).norm());
                        tile_near = tile_near.min(near[v * k.width + u]);
                    }
                }
                tiles.push(Tile {
                    dir,
                    // A relative 1e-9 for the rounding of the norms.
                    chord: chord * (1.0 + 1e-9),
                    pixels: (u1 - u0) * (v1 - v0),
                    near: tile_near,
                });
            }
        }
        Self {
            config,
            dirs,
            near,
            weight: config.pixel_weight(),
            tiles,
        }
    }

    /// Sums `f(pixel index, world ray)` over the pixels of `view`, in order,
    /// times the pixel weight. A non-finite view scores 0.
    #[inline]
    pub(crate) fn sum_view(
        &self,
        view: &Isometry3<f64>,
        mut f: impl FnMut(usize, &Ray) -> f64,
    ) -> f64 {
        if !isometry_is_finite(view) {
            return 0.0;
        }
        let origin = Point3::from(view.translation.vector);
        let rot = view.rotation.to_rotation_matrix();
        let mut sum = 0.0;
        for (i, d) in self.dirs.iter().enumerate() {
            let ray = Ray {
                origin,
                dir: rot * d,
            };
            sum += f(i, &ray);
        }
        sum * self.weight
    }

    /// [`Self::sum_view`] over the pixels of `mask` only: the same sum when
    /// `f` is 0 elsewhere (adding 0 changes no non-negative sum).
    #[inline]
    pub(crate) fn sum_view_masked(
        &self,
        view: &Isometry3<f64>,
        mask: &cover::PixelMask,
        mut f: impl FnMut(usize, &Ray) -> f64,
    ) -> f64 {
        if mask.is_empty() || !isometry_is_finite(view) {
            return 0.0;
        }
        let origin = Point3::from(view.translation.vector);
        let rot = view.rotation.to_rotation_matrix();
        let w = self.config.width;
        let mut sum = 0.0;
        // Row by row: the pixel index is never divided (an integer division
        // per pixel cost as much as the rest of the loop).
        for (v, row) in self.dirs.chunks_exact(w).enumerate() {
            for (u, d) in row.iter().enumerate() {
                if mask.contains(u, v) {
                    let ray = Ray {
                        origin,
                        dir: rot * d,
                    };
                    sum += f(v * w + u, &ray);
                }
            }
        }
        sum * self.weight
    }
}

/// Evaluates `gain(view)` for every candidate in parallel, in order, into
/// `gains` (cleared first). Each view is computed by one thread, so the
/// output does not depend on the number of threads.
pub(crate) fn par_gains(
    views: &[Candidate],
    gains: &mut Vec<f64>,
    gain: impl Fn(&Candidate) -> f64 + Sync + Send,
) {
    gains.clear();
    views.par_iter().map(gain).collect_into_vec(gains);
}
