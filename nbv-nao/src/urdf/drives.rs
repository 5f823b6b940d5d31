//! The NAO H25's joint actuators (Aldebaran's motor tables): the two Maxon
//! motors and the reduction ratios of the joint groups, which give each
//! joint's URDF `effort` (stall torque) and bound its velocity (no-load speed).

/// A DC motor of the NAO H25's joints (Aldebaran's motor table).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motor {
    /// Stall torque at the motor shaft, N m.
    pub stall_torque: f64,
    /// No-load speed at the motor shaft, revolutions per minute.
    pub no_load_rpm: f64,
}

/// Maxon RE-max 17: the head and arm joints.
pub const RE_MAX_17: Motor = Motor {
    stall_torque: 15.1e-3,
    no_load_rpm: 11_900.0,
};
/// Maxon RE-max 24: the leg joints.
pub const RE_MAX_24: Motor = Motor {
    stall_torque: 59.5e-3,
    no_load_rpm: 8_000.0,
};

/// A joint's actuator: a motor and its speed reduction ratio.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drive {
    /// The motor.
    pub motor: Motor,
    /// Speed reduction ratio (motor turns per joint turn).
    pub ratio: f64,
}

impl Drive {
    /// Stall torque at the joint, N m: motor stall torque times the ratio
    /// (the gearbox's efficiency left out, so an upper bound). This is the
    /// URDF `effort` limit.
    pub fn effort(&self) -> f64 {
        self.motor.stall_torque * self.ratio
    }

    /// No-load speed at the joint, rad/s.
    pub fn no_load_speed(&self) -> f64 {
        self.motor.no_load_rpm * std::f64::consts::TAU / 60.0 / self.ratio
    }
}

/// HeadYaw, ShoulderPitch, ElbowYaw: RE-max 17, ratio 150.27.
pub(super) const ARM_A: Drive = Drive {
    motor: RE_MAX_17,
    ratio: 150.27,
};
/// HeadPitch, ShoulderRoll, ElbowRoll: RE-max 17, ratio 173.22.
pub(super) const ARM_B: Drive = Drive {
    motor: RE_MAX_17,
    ratio: 173.22,
};
/// WristYaw: RE-max 17, ratio 50.61.
pub(super) const WRIST: Drive = Drive {
    motor: RE_MAX_17,
    ratio: 50.61,
};
/// HipYawPitch, HipRoll, AnkleRoll: RE-max 24, ratio 201.3.
pub(super) const LEG_A: Drive = Drive {
    motor: RE_MAX_24,
    ratio: 201.3,
};
/// HipPitch, KneePitch, AnklePitch: RE-max 24, ratio 130.85.
pub(super) const LEG_B: Drive = Drive {
    motor: RE_MAX_24,
    ratio: 130.85,
};
