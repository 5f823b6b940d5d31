//! The scene file's tables checked field by field and turned into a
//! [`Scene`]: the floor, volume, start, POI, sensor and objects (meshes
//! loaded relative to the scene's folder).

use super::ctx::Ctx;
use super::raw::{FloorKind, ObjectKind, RawFloor, RawObject, RawScene, RawSensor};
use super::{
    Floor, Footprint, Geometry, Scene, SceneObject, SensorConfig, DEFAULT_FLOOR_THICKNESS,
    DEFAULT_FOOTPRINT_HEIGHT, DEFAULT_FOOTPRINT_RADIUS, FLOOR_NAME, XTION_NOISE_COEFF,
};
use crate::error::SimError;
use crate::mesh::load_mesh;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use nbv_core::{Aabb, CameraIntrinsics, FeetPose, Poi};
use std::path::Path;
use toml::Spanned;

/// Checks the raw tables and builds the scene (before [`Scene::validate`]).
pub(super) fn build(ctx: &Ctx<'_>, raw: RawScene, base_dir: &Path) -> Result<Scene, SimError> {
    // Floor first: a scene without a floor is rejected before anything else
    // is looked at in detail.
    let Some(raw_floor) = raw.floor else {
        return Err(SimError::NoFloor {
            file: ctx.file.to_string(),
        });
    };
    let floor = build_floor(ctx, &raw_floor)?;

    let vline = raw.volume.span();
    let v = raw.volume.get_ref();
    ctx.finite(&vline, "volume", "min", &v.min)?;
    ctx.finite(&vline, "volume", "max", &v.max)?;
    for i in 0..3 {
        if v.min[i] >= v.max[i] {
            return Err(ctx.invalid(
                &vline,
                "volume",
                "max",
                format!(
                    "must be greater than min on every axis, got min {:?} and max {:?}",
                    v.min, v.max
                ),
            ));
        }
    }
    let volume = Aabb {
        min: Point3::from(v.min),
        max: Point3::from(v.max),
    };

    let sline = raw.start.span();
    let st = raw.start.get_ref();
    ctx.finite(&sline, "start", "x", &[st.x])?;
    ctx.finite(&sline, "start", "y", &[st.y])?;
    ctx.finite(&sline, "start", "theta", &[st.theta])?;
    let footprint = Footprint {
        radius: st.footprint_radius.unwrap_or(DEFAULT_FOOTPRINT_RADIUS),
        height: st.footprint_height.unwrap_or(DEFAULT_FOOTPRINT_HEIGHT),
    };
    ctx.positive(&sline, "start", "footprint_radius", &[footprint.radius])?;
    ctx.positive(&sline, "start", "footprint_height", &[footprint.height])?;

    let pline = raw.poi.span();
    let p = raw.poi.get_ref();
    ctx.finite(&pline, "poi", "center", &p.center)?;
    ctx.positive(&pline, "poi", "radius", &[p.radius])?;
    let poi = Poi {
        center: Point3::from(p.center),
        radius: p.radius,
    };

    let sensor = match &raw.sensor {
        None => SensorConfig::default(),
        Some(s) => build_sensor(ctx, s)?,
    };

    let mut objects: Vec<SceneObject> = Vec::with_capacity(raw.object.len());
    for ro in &raw.object {
        let obj = build_object(ctx, ro, base_dir)?;
        if obj.name == FLOOR_NAME {
            return Err(ctx.invalid(
                &ro.span(),
                &format!("object '{}'", obj.name),
                "name",
                format!("'{FLOOR_NAME}' is reserved for the [floor] table"),
            ));
        }
        if let Some(first) = objects.iter().find(|o| o.name == obj.name) {
            return Err(SimError::DuplicateName {
                file: ctx.file.to_string(),
                line: obj.line,
                first_line: first.line,
                name: obj.name,
            });
        }
        objects.push(obj);
    }

    Ok(Scene {
        name: raw.name.unwrap_or_default(),
        objects,
        floor,
        volume,
        start: FeetPose::new(st.x, st.y, st.theta),
        footprint,
        poi,
        sensor,
        source: ctx.file.to_string(),
    })
}

fn build_floor(ctx: &Ctx<'_>, raw: &Spanned<RawFloor>) -> Result<Floor, SimError> {
    let span = raw.span();
    let f = raw.get_ref();
    match f.kind {
        FloorKind::Plane => {
            for (field, present) in [
                ("center", f.center.is_some()),
                ("size", f.size.is_some()),
                ("thickness", f.thickness.is_some()),
            ] {
                if present {
                    return Err(ctx.invalid(
                        &span,
                        "floor",
                        field,
                        "is not used by kind = \"plane\" (remove it or use kind = \"box\")".into(),
                    ));
                }
            }
            Ok(Floor::Plane)
        }
        FloorKind::Box => {
            let size = f.size.ok_or_else(|| {
                ctx.invalid(
                    &span,
                    "floor",
                    "size",
                    "is required for kind = \"box\" ([x, y] metres)".into(),
                )
            })?;
            ctx.positive(&span, "floor", "size", &size)?;
            let center = f.center.unwrap_or([0.0, 0.0]);
            ctx.finite(&span, "floor", "center", &center)?;
            let thickness = f.thickness.unwrap_or(DEFAULT_FLOOR_THICKNESS);
            ctx.positive(&span, "floor", "thickness", &[thickness])?;
            Ok(Floor::Box {
                center,
                size,
                thickness,
            })
        }
    }
}

fn build_sensor(ctx: &Ctx<'_>, raw: &Spanned<RawSensor>) -> Result<SensorConfig, SimError> {
    let span = raw.span();
    let s = raw.get_ref();
    let d = CameraIntrinsics::xtion();
    let width = s.width.unwrap_or(d.width);
    let height = s.height.unwrap_or(d.height);
    // Unset intrinsics follow the resolution (the Xtion's field of view).
    let base = if width != d.width || height != d.height {
        if width == 0 || height == 0 {
            return Err(ctx.invalid(
                &span,
                "sensor",
                if width == 0 { "width" } else { "height" },
                format!("must be positive, got {width} x {height}"),
            ));
        }
        d.scaled(width, height)
    } else {
        d
    };
    let intr = CameraIntrinsics {
        width,
        height,
        fx: s.fx.unwrap_or(base.fx),
        fy: s.fy.unwrap_or(base.fy),
        cx: s.cx.unwrap_or(base.cx),
        cy: s.cy.unwrap_or(base.cy),
        min_range: s.min_range.unwrap_or(base.min_range),
        max_range: s.max_range.unwrap_or(base.max_range),
    };
    ctx.positive(&span, "sensor", "fx", &[intr.fx])?;
    ctx.positive(&span, "sensor", "fy", &[intr.fy])?;
    ctx.finite(&span, "sensor", "cx", &[intr.cx])?;
    ctx.finite(&span, "sensor", "cy", &[intr.cy])?;
    ctx.finite(&span, "sensor", "min_range", &[intr.min_range])?;
    ctx.finite(&span, "sensor", "max_range", &[intr.max_range])?;
    if intr.max_range <= 0.0 || intr.min_range < 0.0 || intr.min_range >= intr.max_range {
        return Err(SimError::SensorRange {
            file: ctx.file.to_string(),
            min_range: intr.min_range,
            max_range: intr.max_range,
        });
    }
    let noise_coeff = s.noise_coeff.unwrap_or(XTION_NOISE_COEFF);
    ctx.finite(&span, "sensor", "noise_coeff", &[noise_coeff])?;
    if noise_coeff < 0.0 {
        return Err(ctx.invalid(
            &span,
            "sensor",
            "noise_coeff",
            format!("must be >= 0, got {noise_coeff}"),
        ));
    }
    Ok(SensorConfig {
        intrinsics: intr,
        noise_coeff,
        seed: s.seed.unwrap_or(0),
    })
}

fn build_object(
    ctx: &Ctx<'_>,
    raw: &Spanned<RawObject>,
    base_dir: &Path,
) -> Result<SceneObject, SimError> {
    let span = raw.span();
    let line = ctx.line(raw);
    let o = raw.get_ref();
    if o.name.trim().is_empty() {
        return Err(ctx.invalid(&span, "object", "name", "must not be empty".into()));
    }
    let what = format!("object '{}'", o.name);
    let kind = o.kind.as_str();
    let forbid = |field: &str, present: bool| -> Result<(), SimError> {
        if present {
            Err(ctx.invalid(
                &span,
                &what,
                field,
                format!("is not used by kind = \"{kind}\""),
            ))
        } else {
            Ok(())
        }
    };
    let require = |field: &str, v: Option<f64>| -> Result<f64, SimError> {
        let v = v.ok_or_else(|| {
            ctx.invalid(
                &span,
                &what,
                field,
                format!("is required for kind = \"{kind}\""),
            )
        })?;
        ctx.positive(&span, &what, field, &[v])?;
        Ok(v)
    };
    let yaw = o.yaw.unwrap_or(0.0);
    ctx.finite(&span, &what, "yaw", &[yaw])?;
    let center = match (o.kind, o.center) {
        (ObjectKind::Mesh, c) => c.unwrap_or([0.0; 3]),
        (_, Some(c)) => c,
        (_, None) => {
            return Err(ctx.invalid(
                &span,
                &what,
                "center",
                format!("is required for kind = \"{kind}\" ([x, y, z] metres)"),
            ))
        }
    };
    ctx.finite(&span, &what, "center", &center)?;

    let geometry = match o.kind {
        ObjectKind::Box => {
            forbid("radius", o.radius.is_some())?;
            forbid("height", o.height.is_some())?;
            forbid("path", o.path.is_some())?;
            forbid("scale", o.scale.is_some())?;
            let size = o.size.ok_or_else(|| {
                ctx.invalid(
                    &span,
                    &what,
                    "size",
                    "is required for kind = \"box\" ([x, y, z] metres)".into(),
                )
            })?;
            ctx.positive(&span, &what, "size", &size)?;
            Geometry::Box {
                size: Vector3::from(size),
            }
        }
        ObjectKind::Cylinder | ObjectKind::Cone => {
            forbid("size", o.size.is_some())?;
            forbid("path", o.path.is_some())?;
            forbid("scale", o.scale.is_some())?;
            let radius = require("radius", o.radius)?;
            let height = require("height", o.height)?;
            if o.kind == ObjectKind::Cylinder {
                Geometry::Cylinder { radius, height }
            } else {
                Geometry::Cone { radius, height }
            }
        }
        ObjectKind::Sphere => {
            forbid("size", o.size.is_some())?;
            forbid("height", o.height.is_some())?;
            forbid("path", o.path.is_some())?;
            forbid("scale", o.scale.is_some())?;
            forbid("yaw", o.yaw.is_some())?;
            Geometry::Sphere {
                radius: require("radius", o.radius)?,
            }
        }
        ObjectKind::Mesh => {
            forbid("size", o.size.is_some())?;
            forbid("radius", o.radius.is_some())?;
            forbid("height", o.height.is_some())?;
            let rel = o.path.as_ref().ok_or_else(|| ctx.invalid(&span, &what, "path", "is required for kind = \"mesh\" (an .obj or .ply file, relative to the scene file)".into()))?;
            let scale = o.scale.unwrap_or(1.0);
            ctx.positive(&span, &what, "scale", &[scale])?;
            let path = base_dir.join(rel);
            let mut mesh = load_mesh(&path).map_err(|(mline, message)| SimError::Mesh {
                file: ctx.file.to_string(),
                object: o.name.clone(),
                path: path.display().to_string(),
                line: mline,
                message,
            })?;
            for v in &mut mesh.vertices {
                v.coords *= scale;
            }
            Geometry::Mesh(mesh)
        }
    };
    Ok(SceneObject {
        name: o.name.clone(),
        geometry,
        pose: Isometry3::from_parts(
            Translation3::new(center[0], center[1], center[2]),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
        ),
        line,
    })
}
