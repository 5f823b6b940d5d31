//! Planar pose algebra of the footstep search: offsets between foot poses,
//! their composition, the mirror between the legs' conventions, the foot
//! poses of a feet midpoint and the midpoint of two feet (Section III-E's
//! footstep states; the feet frame of the whole-body checks).

use super::params::StepOffset;
use super::types::Leg;
use nbv_core::geom::wrap_angle;
use nbv_core::FeetPose;

/// `b` expressed in the frame of `a`.
#[inline]
pub(crate) fn relative(a: &FeetPose, b: &FeetPose) -> StepOffset {
    let (s, c) = a.theta.sin_cos();
    let dx = b.x - a.x;
    let dy = b.y - a.y;
    StepOffset {
        x: c * dx + s * dy,
        y: -s * dx + c * dy,
        theta: wrap_angle(b.theta - a.theta),
    }
}

/// `a` composed with offset `o` (given in `a`'s frame).
#[inline]
pub(crate) fn compose(a: &FeetPose, o: &StepOffset) -> FeetPose {
    let (s, c) = a.theta.sin_cos();
    FeetPose {
        x: a.x + c * o.x - s * o.y,
        y: a.y + s * o.x + c * o.y,
        theta: wrap_angle(a.theta + o.theta),
    }
}

/// [`compose`] with `a.theta.sin_cos()` precomputed, for `a.theta` in
/// `(-pi, pi]` and `|o.theta| <= pi`.
#[inline]
pub(crate) fn compose_sc(a: &FeetPose, (s, c): (f64, f64), o: &StepOffset) -> FeetPose {
    FeetPose {
        x: a.x + c * o.x - s * o.y,
        y: a.y + s * o.x + c * o.y,
        theta: wrap_small(a.theta + o.theta),
    }
}

/// Wraps an angle known to lie in `(-3 pi, 3 pi]` to `(-pi, pi]`.
#[inline]
fn wrap_small(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if a > PI {
        a - TAU
    } else if a <= -PI {
        a + TAU
    } else {
        a
    }
}

/// Mirror between the left-foot convention and the right foot.
#[inline]
pub(crate) fn mirror(o: &StepOffset) -> StepOffset {
    StepOffset {
        x: o.x,
        y: -o.y,
        theta: -o.theta,
    }
}

/// The pose of `leg`'s foot centre when the feet midpoint is at `mid`.
pub fn foot_of(mid: &FeetPose, leg: Leg, separation: f64) -> FeetPose {
    compose(
        mid,
        &StepOffset::new(0.0, 0.5 * leg.side() * separation, 0.0),
    )
}

/// The step from support foot `support` (leg `swing.other()`) to the swing
/// foot pose `landing`, in the left-foot convention of
/// [`StepOffset`](super::StepOffset).
pub fn step_offset(support: &FeetPose, landing: &FeetPose, swing: Leg) -> StepOffset {
    let r = relative(support, landing);
    match swing {
        Leg::Left => r,
        Leg::Right => mirror(&r),
    }
}

/// The feet midpoint (the feet frame) of the left and right foot poses:
/// the mean position, and the heading halfway from `left` to `right`.
pub fn midpoint(left: &FeetPose, right: &FeetPose) -> FeetPose {
    let d = wrap_angle(right.theta - left.theta);
    FeetPose::new(
        0.5 * (left.x + right.x),
        0.5 * (left.y + right.y),
        wrap_angle(left.theta + 0.5 * d),
    )
}
