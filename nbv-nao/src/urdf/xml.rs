//! The URDF elements (links, inertials, collisions, revolute and fixed
//! joints) as text, and a limb written from its joint table for one side.

use super::drives::Drive;
use super::tables::{Ax, JointSpec, Limits, Shape};
use super::{
    FOOT_HEIGHT, INERTIA_RADIUS, SOLE_BOX_THICKNESS, SOLE_X_MAX, SOLE_X_MIN, SOLE_Y_MAX_LEFT,
    SOLE_Y_MIN_LEFT, TORSO_LINK,
};
use std::fmt::Write;

/// Side of a limb.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Side {
    Left,
    Right,
}

impl Side {
    pub(super) fn prefix(self) -> &'static str {
        match self {
            Side::Left => "L",
            Side::Right => "R",
        }
    }
    pub(super) fn lower(self) -> &'static str {
        match self {
            Side::Left => "l",
            Side::Right => "r",
        }
    }
    pub(super) fn flip(self, v: [f64; 3]) -> [f64; 3] {
        match self {
            Side::Left => v,
            Side::Right => [v[0], -v[1], v[2]],
        }
    }
}

/// URDF `rpy` that turns the z axis onto the direction `d` (for cylinders,
/// whose URDF axis is z): `R = Ry(p) Rx(r)` with `r = asin(-d_y)`,
/// `p = atan2(d_x, d_z)`.
pub(super) fn rpy_z_onto(d: [f64; 3]) -> [f64; 3] {
    let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    let (x, y, z) = (d[0] / n, d[1] / n, d[2] / n);
    [(-y).clamp(-1.0, 1.0).asin(), x.atan2(z), 0.0]
}

pub(super) fn v3(v: [f64; 3]) -> String {
    format!("{} {} {}", v[0], v[1], v[2])
}

pub(super) fn inertial(out: &mut String, mass: f64, com: [f64; 3]) {
    let i = 0.4 * mass * INERTIA_RADIUS * INERTIA_RADIUS;
    let _ = write!(
        out,
        "    <inertial>\n      <origin xyz=\"{}\" rpy=\"0 0 0\"/>\n      <mass value=\"{mass}\"/>\n      \
         <inertia ixx=\"{i}\" ixy=\"0\" ixz=\"0\" iyy=\"{i}\" iyz=\"0\" izz=\"{i}\"/>\n    </inertial>\n",
        v3(com)
    );
}

pub(super) fn collision(
    out: &mut String,
    name: &str,
    xyz: [f64; 3],
    rpy: [f64; 3],
    geometry: &str,
) {
    let _ = write!(
        out,
        "    <collision name=\"{name}\">\n      <origin xyz=\"{}\" rpy=\"{}\"/>\n      <geometry>{geometry}</geometry>\n    </collision>\n",
        v3(xyz),
        v3(rpy)
    );
}

pub(super) fn shape(out: &mut String, name: &str, s: &Shape, side: Side) {
    match *s {
        Shape::Sphere { r, at } => collision(
            out,
            name,
            side.flip(at),
            [0.0; 3],
            &format!("<sphere radius=\"{r}\"/>"),
        ),
        Shape::Cylinder { r, len, axis, at } => collision(
            out,
            name,
            side.flip(at),
            rpy_z_onto(side.flip(axis)),
            &format!("<cylinder radius=\"{r}\" length=\"{len}\"/>"),
        ),
    }
}

pub(super) fn link_open(out: &mut String, name: &str) {
    let _ = writeln!(out, "  <link name=\"{name}\">");
}

pub(super) fn link_close(out: &mut String) {
    out.push_str("  </link>\n");
}

#[allow(clippy::too_many_arguments)]
pub(super) fn revolute(
    out: &mut String,
    name: &str,
    parent: &str,
    child: &str,
    origin: [f64; 3],
    axis: [f64; 3],
    limits: (f64, f64),
    vmax: f64,
    drive: Drive,
    mimic: Option<&str>,
) {
    let _ = write!(
        out,
        "  <joint name=\"{name}\" type=\"revolute\">\n    <parent link=\"{parent}\"/>\n    <child link=\"{child}\"/>\n    \
         <origin xyz=\"{}\" rpy=\"0 0 0\"/>\n    <axis xyz=\"{}\"/>\n    \
         <limit lower=\"{}\" upper=\"{}\" effort=\"{:.4}\" velocity=\"{vmax}\"/>\n",
        v3(origin),
        v3(axis),
        limits.0,
        limits.1,
        drive.effort()
    );
    if let Some(m) = mimic {
        let _ = writeln!(
            out,
            "    <mimic joint=\"{m}\" multiplier=\"1\" offset=\"0\"/>"
        );
    }
    out.push_str("  </joint>\n");
}

pub(super) fn fixed(
    out: &mut String,
    name: &str,
    parent: &str,
    child: &str,
    xyz: [f64; 3],
    rpy: [f64; 3],
) {
    let _ = write!(
        out,
        "  <joint name=\"{name}\" type=\"fixed\">\n    <parent link=\"{parent}\"/>\n    <child link=\"{child}\"/>\n    \
         <origin xyz=\"{}\" rpy=\"{}\"/>\n  </joint>\n",
        v3(xyz),
        v3(rpy)
    );
}

pub(super) fn axis_vec(a: Ax, side: Side) -> [f64; 3] {
    const H: f64 = std::f64::consts::FRAC_1_SQRT_2;
    match (a, side) {
        (Ax::X, _) => [1.0, 0.0, 0.0],
        (Ax::Y, _) => [0.0, 1.0, 0.0],
        (Ax::Z, _) => [0.0, 0.0, 1.0],
        (Ax::HipYawPitch, Side::Left) => [0.0, H, -H],
        (Ax::HipYawPitch, Side::Right) => [0.0, H, H],
    }
}

pub(super) fn limits_for(j: &JointSpec, side: Side) -> (f64, f64) {
    match (side, j.right) {
        (Side::Left, _) | (Side::Right, Limits::Same) => j.limits,
        (Side::Right, Limits::Mirror) => (-j.limits.1, -j.limits.0),
        (Side::Right, Limits::Explicit(lo, hi)) => (lo, hi),
    }
}

/// Writes a limb (a chain of [`JointSpec`]) hanging from the torso.
pub(super) fn limb(out: &mut String, chain: &[JointSpec], side: Side) {
    let mut parent = TORSO_LINK.to_string();
    for j in chain {
        let jname = format!("{}{}", side.prefix(), j.name);
        let child = format!("{}{}", side.prefix(), j.link);
        let mimic = (side == Side::Right && j.name == "HipYawPitch").then_some("LHipYawPitch");
        revolute(
            out,
            &jname,
            &parent,
            &child,
            side.flip(j.origin),
            axis_vec(j.axis, side),
            limits_for(j, side),
            j.vmax,
            j.drive,
            mimic,
        );
        link_open(out, &child);
        inertial(out, j.mass, side.flip(j.com));
        for (k, s) in j.shapes.iter().enumerate() {
            shape(out, &format!("{child}_{k}"), s, side);
        }
        if j.name == "AnkleRoll" {
            // The sole box: bottom face on the sole plane, outline of nao.md.
            let size = [
                SOLE_X_MAX - SOLE_X_MIN,
                SOLE_Y_MAX_LEFT - SOLE_Y_MIN_LEFT,
                SOLE_BOX_THICKNESS,
            ];
            let centre = side.flip([
                0.5 * (SOLE_X_MAX + SOLE_X_MIN),
                0.5 * (SOLE_Y_MAX_LEFT + SOLE_Y_MIN_LEFT),
                -FOOT_HEIGHT + 0.5 * SOLE_BOX_THICKNESS,
            ]);
            collision(
                out,
                &format!("{child}_sole"),
                centre,
                [0.0; 3],
                &format!("<box size=\"{}\"/>", v3(size)),
            );
        }
        link_close(out);
        parent = child;
    }
    if chain.last().map(|j| j.name) != Some("AnkleRoll") {
        return;
    }
    let sole = format!("{}_sole", side.lower());
    fixed(
        out,
        &format!("{}Leg_sole_fixedjoint", side.prefix()),
        &parent,
        &sole,
        [0.0, 0.0, -FOOT_HEIGHT],
        [0.0; 3],
    );
    link_open(out, &sole);
    link_close(out);
}
