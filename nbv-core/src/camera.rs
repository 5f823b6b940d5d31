//! Depth images, pinhole intrinsics and stamped depth frames.

use crate::error::CoreError;
use crate::geom::isometry_is_finite;
use nalgebra::{Isometry3, Vector3};
use serde::{Deserialize, Serialize};

/// A time stamp, seconds (robot clock or simulation time).
pub type Stamp = f64;

/// Pinhole intrinsics of a depth camera in the optical convention
/// (z forward, x right, y down), pixels. Defaults are the ASUS Xtion Pro's
/// at 640 x 480 (see `CameraIntrinsics::xtion`); `min_range` defaults to the
/// paper's 0.5 m and `max_range` to the sensor's 3.5 m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CameraIntrinsics {
    /// Image width, pixels (default 640).
    pub width: usize,
    /// Image height, pixels (default 480).
    pub height: usize,
    /// Focal length x, pixels (default 570.3422).
    pub fx: f64,
    /// Focal length y, pixels (default 570.3422).
    pub fy: f64,
    /// Principal point x, pixels (default 319.5).
    pub cx: f64,
    /// Principal point y, pixels (default 239.5).
    pub cy: f64,
    /// Closest valid depth, metres (default 0.5).
    pub min_range: f64,
    /// Farthest valid depth, metres (default 3.5).
    pub max_range: f64,
}

impl Default for CameraIntrinsics {
    fn default() -> Self {
        Self::xtion()
    }
}

impl CameraIntrinsics {
    /// The ASUS Xtion Pro at 640 x 480 (fx = fy = 570.3422, c = (319.5, 239.5)).
    pub const fn xtion() -> Self {
        Self {
            width: 640,
            height: 480,
            fx: 570.3422,
            fy: 570.3422,
            cx: 319.5,
            cy: 239.5,
            min_range: 0.5,
            max_range: 3.5,
        }
    }

    /// The same field of view at another resolution (focal lengths and
    /// principal point scaled; a virtual image for gain evaluation).
    pub fn scaled(&self, width: usize, height: usize) -> Self {
        let sx = width as f64 / self.width as f64;
        let sy = height as f64 / self.height as f64;
        Self {
            width,
            height,
            fx: self.fx * sx,
            fy: self.fy * sy,
            cx: (self.cx + 0.5) * sx - 0.5,
            cy: (self.cy + 0.5) * sy - 0.5,
            ..*self
        }
    }

    /// Checks that dimensions are non-zero and every value finite and positive.
    pub fn validate(&self) -> Result<(), CoreError> {
        if self.width == 0 || self.height == 0 {
            return Err(CoreError::Empty {
                what: "camera image",
                width: self.width,
                height: self.height,
            });
        }
        for (what, v) in [
            ("fx", self.fx),
            ("fy", self.fy),
            ("max_range", self.max_range),
        ] {
            if !v.is_finite() {
                return Err(CoreError::NotFinite { what, value: v });
            }
            if v <= 0.0 {
                return Err(CoreError::OutOfRange {
                    what,
                    value: v,
                    expected: "> 0",
                });
            }
        }
        for (what, v) in [
            ("cx", self.cx),
            ("cy", self.cy),
            ("min_range", self.min_range),
        ] {
            if !v.is_finite() {
                return Err(CoreError::NotFinite { what, value: v });
            }
        }
        if self.min_range < 0.0 || self.min_range >= self.max_range {
            return Err(CoreError::OutOfRange {
                what: "min_range",
                value: self.min_range,
                expected: "0 <= min_range < max_range",
            });
        }
        Ok(())
    }

    /// Direction (not normalised, z = 1) of the ray through the centre of
    /// pixel `(u, v)` in the camera frame.
    #[inline]
    pub fn pixel_ray(&self, u: usize, v: usize) -> Vector3<f64> {
        Vector3::new(
            (u as f64 - self.cx) / self.fx,
            (v as f64 - self.cy) / self.fy,
            1.0,
        )
    }

    /// Number of pixels.
    pub fn pixels(&self) -> usize {
        self.width * self.height
    }
}

/// A depth image: row-major z-depth along the optical axis, metres, `f32`.
/// A value of 0, NaN, negative or infinite means "no return".
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DepthImage {
    /// Width, pixels.
    pub width: usize,
    /// Height, pixels.
    pub height: usize,
    /// Row-major depth, metres (`data[v * width + u]`).
    pub data: Vec<f32>,
}

impl DepthImage {
    /// An image with every pixel "no return" (0).
    pub fn zeros(width: usize, height: usize) -> Self {
        Self {
            width,
            height,
            data: vec![0.0; width * height],
        }
    }

    /// An image from a buffer; errors when sizes disagree or a dimension is 0.
    pub fn from_vec(width: usize, height: usize, data: Vec<f32>) -> Result<Self, CoreError> {
        let img = Self {
            width,
            height,
            data,
        };
        img.validate()?;
        Ok(img)
    }

    /// Checks non-zero dimensions and buffer size.
    pub fn validate(&self) -> Result<(), CoreError> {
        if self.width == 0 || self.height == 0 {
            return Err(CoreError::Empty {
                what: "depth image",
                width: self.width,
                height: self.height,
            });
        }
        if self.data.len() != self.width * self.height {
            return Err(CoreError::SizeMismatch {
                what: "depth image",
                len: self.data.len(),
                expected: self.width * self.height,
            });
        }
        Ok(())
    }

    /// Depth at `(u, v)`, or `None` for "no return" or out of bounds.
    #[inline]
    pub fn get(&self, u: usize, v: usize) -> Option<f32> {
        if u >= self.width || v >= self.height {
            return None;
        }
        let d = self.data[v * self.width + u];
        (d.is_finite() && d > 0.0).then_some(d)
    }
}

/// A depth image stamped with the pose of the camera (optical frame) in the
/// world, `W_T_C`, as given by the [`crate::Localizer`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DepthFrame {
    /// The depth image. Pixels that saw the robot itself must already be set
    /// to "no return" (0) by whoever produced the frame.
    pub image: DepthImage,
    /// The camera's intrinsics (dimensions must match the image).
    pub intrinsics: CameraIntrinsics,
    /// Camera-to-world pose of the optical frame.
    pub pose: Isometry3<f64>,
    /// Capture time, seconds.
    pub stamp: Stamp,
}

impl DepthFrame {
    /// Checks image, intrinsics, their agreement and the pose's finiteness.
    pub fn validate(&self) -> Result<(), CoreError> {
        self.image.validate()?;
        self.intrinsics.validate()?;
        if self.image.width != self.intrinsics.width || self.image.height != self.intrinsics.height
        {
            return Err(CoreError::SizeMismatch {
                what: "depth frame image vs intrinsics",
                len: self.image.width * self.image.height,
                expected: self.intrinsics.pixels(),
            });
        }
        if !isometry_is_finite(&self.pose) {
            return Err(CoreError::NotFinite {
                what: "depth frame pose",
                value: f64::NAN,
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scaled_intrinsics_keep_the_field_of_view() {
        let k = CameraIntrinsics::xtion();
        let s = k.scaled(160, 120);
        let fov = |w: usize, f: f64| 2.0 * ((w as f64 / 2.0) / f).atan();
        assert!((fov(640, k.fx) - fov(160, s.fx)).abs() < 1e-12);
        // The ray through the image corner keeps its direction.
        let a = k.pixel_ray(0, 0).normalize();
        let b = s.pixel_ray(0, 0).normalize();
        assert!((a - b).norm() < 0.01);
    }

    #[test]
    fn malformed_images_are_errors() {
        assert!(DepthImage::from_vec(0, 10, vec![]).is_err());
        assert!(DepthImage::from_vec(2, 2, vec![1.0; 3]).is_err());
        let img = DepthImage::from_vec(2, 1, vec![f32::NAN, -1.0]).unwrap();
        assert_eq!(img.get(0, 0), None);
        assert_eq!(img.get(1, 0), None);
        assert_eq!(img.get(5, 0), None);
    }
    #[test]
    fn xtion_is_the_default_and_valid() {
        let k = CameraIntrinsics::default();
        assert_eq!(k, CameraIntrinsics::xtion());
        assert_eq!((k.width, k.height, k.pixels()), (640, 480, 640 * 480));
        assert_eq!((k.min_range, k.max_range), (0.5, 3.5));
        assert!(k.validate().is_ok());
        // The principal point's ray is the optical axis.
        assert_eq!(k.pixel_ray(0, 0).z, 1.0);
        let c = k.pixel_ray(320, 240);
        assert!((c.x - 0.5 / k.fx).abs() < 1e-12 && (c.y - 0.5 / k.fy).abs() < 1e-12);
    }

    #[test]
    fn bad_intrinsics_are_errors() {
        let k = CameraIntrinsics::xtion();
        let bad = [
            CameraIntrinsics { width: 0, ..k },
            CameraIntrinsics { fx: 0.0, ..k },
            CameraIntrinsics { fy: f64::NAN, ..k },
            CameraIntrinsics {
                cx: f64::INFINITY,
                ..k
            },
            CameraIntrinsics {
                min_range: -0.1,
                ..k
            },
            CameraIntrinsics {
                min_range: 4.0,
                ..k
            },
            CameraIntrinsics {
                max_range: f64::NAN,
                ..k
            },
        ];
        for b in bad {
            assert!(b.validate().is_err(), "{b:?}");
        }
    }

    #[test]
    fn depth_frame_validation() {
        let k = CameraIntrinsics::xtion().scaled(4, 3);
        let ok = DepthFrame {
            image: DepthImage::zeros(4, 3),
            intrinsics: k,
            pose: Isometry3::identity(),
            stamp: 0.0,
        };
        assert!(ok.validate().is_ok());
        let mut f = ok.clone();
        f.image = DepthImage::zeros(3, 4);
        assert!(matches!(f.validate(), Err(CoreError::SizeMismatch { .. })));
        let mut f = ok.clone();
        f.pose.translation.vector.x = f64::NAN;
        assert!(matches!(f.validate(), Err(CoreError::NotFinite { .. })));
        let mut f = ok;
        f.image.data.pop();
        assert!(matches!(f.validate(), Err(CoreError::SizeMismatch { .. })));
    }

    #[test]
    fn depth_image_get_reads_row_major() {
        let img = DepthImage::from_vec(3, 2, vec![1.0, 2.0, 3.0, 4.0, 0.0, f32::INFINITY]).unwrap();
        assert_eq!(img.get(2, 0), Some(3.0));
        assert_eq!(img.get(0, 1), Some(4.0));
        assert_eq!(img.get(1, 1), None);
        assert_eq!(img.get(2, 1), None);
        assert_eq!(img.get(0, 2), None);
    }
}
