//! nbv-kin: URDF robot model, kinematics, whole-body IK, collision checking
//! and footstep planning (filled in by issues 4 and 5).

pub mod footstep;
