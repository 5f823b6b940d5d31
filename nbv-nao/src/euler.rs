//! The admissible head orientations of eq. (1) and their sampling, eq. (2)
//! (Section III-A, Table I).
//!
//! A head orientation relative to the feet frame is a triplet
//! `(alpha, beta, gamma)` of rotations about the x, y and z axes of the
//! robot (feet) frame, in that order about fixed axes (Fig. 2):
//! `R = Rz(gamma) Ry(beta) Rx(alpha)`. A positive `beta` looks down, a
//! positive `gamma` looks to the left, a positive `alpha` rolls the head to
//! the right (its top moves toward -y).

use crate::error::NaoError;
use nalgebra::UnitQuaternion;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The half widths, centres and sampling steps of eq. (1)-(2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct EulerSampling {
    /// `alpha_max`, rad (Table I: pi/6).
    pub alpha_max: f64,
    /// `beta_max`, rad (Table I: pi/6).
    pub beta_max: f64,
    /// `gamma_max`, rad (Table I: pi/4).
    pub gamma_max: f64,
    /// `alpha_c`, rad (Table I: 0).
    pub alpha_c: f64,
    /// `beta_c`, rad (Table I: pi/9).
    pub beta_c: f64,
    /// `gamma_c`, rad (Table I: 0).
    pub gamma_c: f64,
    /// `s_alpha`, rad (Table I: pi/18).
    pub s_alpha: f64,
    /// `s_beta`, rad (Table I: pi/18).
    pub s_beta: f64,
}

impl Default for EulerSampling {
    /// Table I.
    fn default() -> Self {
        Self {
            alpha_max: PI / 6.0,
            beta_max: PI / 6.0,
            gamma_max: PI / 4.0,
            alpha_c: 0.0,
            beta_c: PI / 9.0,
            gamma_c: 0.0,
            s_alpha: PI / 18.0,
            s_beta: PI / 18.0,
        }
    }
}

/// Relative slack when comparing sums of eq. (1) with 1.
const EPS: f64 = 1e-9;

impl EulerSampling {
    /// The narrower range of the EXPLORATION set (Section IV-A: "a more
    /// limited range of motion", no numbers given): `alpha_max = pi/18`
    /// (almost no sideways lean, the robot does not peer around obstacles),
    /// `beta_max = pi/9`, `gamma_max = pi/4`, the same centres and steps as
    /// Table I.
    pub fn exploration() -> Self {
        Self {
            alpha_max: PI / 18.0,
            beta_max: PI / 9.0,
            ..Self::default()
        }
    }

    /// Errors when a width or step is not finite and positive, or a centre is not finite.
    pub fn validate(&self) -> Result<(), NaoError> {
        for (field, v) in [
            ("alpha_max", self.alpha_max),
            ("beta_max", self.beta_max),
            ("gamma_max", self.gamma_max),
            ("s_alpha", self.s_alpha),
            ("s_beta", self.s_beta),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(NaoError::InvalidParameter {
                    field,
                    value: v,
                    expected: "finite and > 0 rad",
                });
            }
        }
        for (field, v) in [
            ("alpha_c", self.alpha_c),
            ("beta_c", self.beta_c),
            ("gamma_c", self.gamma_c),
        ] {
            if !v.is_finite() {
                return Err(NaoError::InvalidParameter {
                    field,
                    value: v,
                    expected: "finite rad",
                });
            }
        }
        for (field, w, s) in [
            ("s_alpha", self.alpha_max, self.s_alpha),
            ("s_beta", self.beta_max, self.s_beta),
        ] {
            if w / s > 1000.0 {
                return Err(NaoError::InvalidParameter {
                    field,
                    value: s,
                    expected: "at most 1000 samples per half width",
                });
            }
        }
        Ok(())
    }

    /// The left-hand side of eq. (1) for a triplet (admissible when <= 1).
    pub fn eq1(&self, e: [f64; 3]) -> f64 {
        (e[0] - self.alpha_c).abs() / self.alpha_max
            + (e[1] - self.beta_c).abs() / self.beta_max
            + (e[2] - self.gamma_c).abs() / self.gamma_max
    }

    /// `E_max` of eq. (2): `alpha` and `beta` on their grids (centre plus
    /// integer multiples of the step, within the half width), `gamma =
    /// gamma_c +- (1 - |alpha - alpha_c|/alpha_max - |beta - beta_c|/beta_max)
    /// gamma_max`; one triplet (`gamma = gamma_c`) where the bracket is 0,
    /// none where it is negative. Order: alpha ascending, then beta
    /// ascending, then `+` before `-`. Deterministic.
    pub fn triplets(&self) -> Result<Vec<[f64; 3]>, NaoError> {
        self.validate()?;
        let na = (self.alpha_max / self.s_alpha + EPS).floor() as i64;
        let nb = (self.beta_max / self.s_beta + EPS).floor() as i64;
        let mut out = Vec::new();
        for i in -na..=na {
            let alpha = self.alpha_c + i as f64 * self.s_alpha;
            for j in -nb..=nb {
                let beta = self.beta_c + j as f64 * self.s_beta;
                let f = 1.0
                    - (i as f64 * self.s_alpha).abs() / self.alpha_max
                    - (j as f64 * self.s_beta).abs() / self.beta_max;
                if f < -EPS {
                    continue;
                }
                if f <= EPS {
                    out.push([alpha, beta, self.gamma_c]);
                } else {
                    out.push([alpha, beta, self.gamma_c + f * self.gamma_max]);
                    out.push([alpha, beta, self.gamma_c - f * self.gamma_max]);
                }
            }
        }
        Ok(out)
    }
}

/// The head orientation of a triplet in the feet frame,
/// `Rz(gamma) Ry(beta) Rx(alpha)`.
pub fn euler_rotation(e: [f64; 3]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(e[0], e[1], e[2])
}

/// The triplet of a rotation (inverse of [`euler_rotation`], `beta` in
/// `[-pi/2, pi/2]`).
pub fn rotation_euler(r: &UnitQuaternion<f64>) -> [f64; 3] {
    let (a, b, c) = r.euler_angles();
    [a, b, c]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_i_gives_38_admissible_triplets() {
        let s = EulerSampling::default();
        let t = s.triplets().unwrap();
        // A lattice diamond of radius 3 has 25 (alpha, beta) points; the 12 on
        // its boundary give one triplet, the 13 inside two.
        assert_eq!(t.len(), 12 + 2 * 13);
        for e in &t {
            assert!(s.eq1(*e) <= 1.0 + 1e-9, "{e:?}");
            // Boundary of eq. (1): gamma saturates it.
            assert!((s.eq1(*e) - 1.0).abs() < 1e-9, "{e:?}");
        }
        let betas: Vec<f64> = t.iter().map(|e| e[1]).collect();
        let bmin = betas.iter().cloned().fold(f64::INFINITY, f64::min);
        let bmax = betas.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        assert!((bmin - (PI / 9.0 - PI / 6.0)).abs() < 1e-12);
        assert!((bmax - (PI / 9.0 + PI / 6.0)).abs() < 1e-12);
    }

    #[test]
    fn rotation_order_is_x_then_y_then_z_about_fixed_axes() {
        let e = [0.1, 0.2, 0.3];
        let r = euler_rotation(e);
        let m = nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::z_axis(), 0.3)
            * nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::y_axis(), 0.2)
            * nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::x_axis(), 0.1);
        assert!((r.to_rotation_matrix().matrix() - m.matrix()).norm() < 1e-12);
        let back = rotation_euler(&r);
        for k in 0..3 {
            assert!((back[k] - e[k]).abs() < 1e-12);
        }
    }

    #[test]
    fn bad_parameters_are_errors() {
        let s = EulerSampling {
            s_alpha: 0.0,
            ..EulerSampling::default()
        };
        assert!(s.triplets().is_err());
        let s = EulerSampling {
            beta_c: f64::NAN,
            ..EulerSampling::default()
        };
        assert!(s.triplets().is_err());
    }
}
