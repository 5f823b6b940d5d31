//! The ground-truth localizer: exact by default, seeded noise of the
//! configured size, and stamp look-ups that fail loudly.

#![allow(clippy::unwrap_used)]

use nalgebra::{Isometry3, Vector3};
use nbv_core::{FeetPose, LocalizationError, Localizer};
use nbv_sim::{GroundTruthLocalizer, LocalizerNoise};

#[test]
fn exact_localizer_returns_what_was_recorded() {
    let mut l = GroundTruthLocalizer::new(FeetPose::new(1.0, 2.0, 0.3));
    assert!(matches!(
        l.sensor_pose(0.0),
        Err(LocalizationError::Unavailable { .. })
    ));
    let a = Isometry3::translation(1.0, 2.0, 0.5);
    let b = Isometry3::translation(1.1, 2.0, 0.5);
    l.record_sensor_pose(1.0, a);
    l.record_sensor_pose(2.0, b);
    assert!(l.sensor_pose(0.5).is_err());
    assert_eq!(l.sensor_pose(1.0).unwrap(), a);
    assert_eq!(l.sensor_pose(1.5).unwrap(), a);
    assert_eq!(l.sensor_pose(2.0).unwrap(), b);
    assert_eq!(l.sensor_pose(9.0).unwrap(), b);
    assert!(l.sensor_pose(f64::NAN).is_err());
    assert_eq!(l.feet_pose().unwrap(), FeetPose::new(1.0, 2.0, 0.3));
    l.set_feet_pose(FeetPose::new(0.0, 0.0, 1.0));
    assert_eq!(l.feet_pose().unwrap(), FeetPose::new(0.0, 0.0, 1.0));
}

#[test]
fn noise_has_the_configured_size_and_is_reproducible() {
    let noise = LocalizerNoise {
        sensor_position_sigma: 0.01,
        sensor_rotation_sigma: 0.002,
        feet_position_sigma: 0.02,
        feet_theta_sigma: 0.05,
        seed: 3,
    };
    let mut l = GroundTruthLocalizer::with_noise(FeetPose::new(0.0, 0.0, 0.0), noise);
    let n = 4000;
    for i in 0..n {
        l.record_sensor_pose(i as f64 * 0.1, Isometry3::identity());
    }
    let mut sx = 0.0;
    let mut sr = 0.0;
    for i in 0..n {
        let p = l.sensor_pose(i as f64 * 0.1).unwrap();
        sx += p.translation.vector.x.powi(2);
        sr += p.rotation.scaled_axis().y.powi(2);
        // Asking twice gives the same answer.
        assert_eq!(p, l.sensor_pose(i as f64 * 0.1).unwrap());
    }
    let std_x = (sx / n as f64).sqrt();
    let std_r = (sr / n as f64).sqrt();
    assert!((std_x - 0.01).abs() < 0.001, "{std_x}");
    assert!((std_r - 0.002).abs() < 0.0002, "{std_r}");
    let mut st = 0.0;
    for i in 0..n {
        l.set_feet_pose(FeetPose::new(0.0, 0.0, 0.0));
        let f = l.feet_pose().unwrap();
        st += f.theta.powi(2);
        let _ = i;
    }
    let std_t = (st / n as f64).sqrt();
    assert!((std_t - 0.05).abs() < 0.005, "{std_t}");
    // Same seed, same answers.
    let mut m = GroundTruthLocalizer::with_noise(FeetPose::new(0.0, 0.0, 0.0), noise);
    m.record_sensor_pose(0.3, Isometry3::identity());
    l.record_sensor_pose(1e6, Isometry3::identity());
    let mut k = GroundTruthLocalizer::with_noise(FeetPose::new(0.0, 0.0, 0.0), noise);
    k.record_sensor_pose(0.3, Isometry3::identity());
    assert_eq!(m.sensor_pose(0.3).unwrap(), k.sensor_pose(0.3).unwrap());
    assert_ne!(
        m.sensor_pose(0.3).unwrap().translation.vector,
        Vector3::zeros()
    );
}
