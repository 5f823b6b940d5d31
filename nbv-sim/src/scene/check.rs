//! The cross-object checks of a scene: the POI sphere and the start inside
//! the volume, the robot's footprint cylinder at the start clear of every
//! object.

use super::Scene;
use crate::error::SimError;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

impl Scene {
    /// Cross-object checks: the POI inside the volume, the start inside the
    /// volume and clear of every object. Called by the loaders; call it
    /// again after editing a scene in code.
    pub fn validate(&self) -> Result<(), SimError> {
        let file = self.source.clone();
        let c = self.poi.center;
        let r = self.poi.radius;
        let inside =
            (0..3).all(|i| c[i] - r >= self.volume.min[i] && c[i] + r <= self.volume.max[i]);
        if !inside {
            return Err(SimError::PoiOutsideVolume {
                file,
                center: [c.x, c.y, c.z],
                radius: r,
                min: [self.volume.min.x, self.volume.min.y, self.volume.min.z],
                max: [self.volume.max.x, self.volume.max.y, self.volume.max.z],
            });
        }
        let (sx, sy) = (self.start.x, self.start.y);
        if sx < self.volume.min.x
            || sx > self.volume.max.x
            || sy < self.volume.min.y
            || sy > self.volume.max.y
        {
            return Err(SimError::StartOutsideVolume { file, x: sx, y: sy });
        }
        // The footprint cylinder stands 5 mm above the floor, so that the
        // floor itself is no obstacle.
        const LIFT: f64 = 0.005;
        let h = (self.footprint.height - LIFT).max(LIFT);
        let foot = parry3d_f64::shape::Cylinder::new(h / 2.0, self.footprint.radius);
        let foot_pose = Isometry3::from_parts(
            Translation3::new(sx, sy, LIFT + h / 2.0),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
        );
        for obj in &self.objects {
            let (shape, pose) = obj.shape().map_err(|message| SimError::Mesh {
                file: file.clone(),
                object: obj.name.clone(),
                path: String::new(),
                line: 0,
                message,
            })?;
            let hit =
                parry3d_f64::query::intersection_test(&foot_pose, &foot, &pose, shape.as_ref())
                    .map_err(|_| SimError::Unsupported {
                        query: "start footprint test",
                        detail: format!("object '{}'", obj.name),
                    })?;
            if hit {
                return Err(SimError::StartInObstacle {
                    file,
                    x: sx,
                    y: sy,
                    radius: self.footprint.radius,
                    object: obj.name.clone(),
                });
            }
        }
        Ok(())
    }
}
