//! Scene files: the true world of a simulated run (Section IV-B, Fig. 7).
//!
//! A scene is a TOML file (format in the crate README) with named objects
//! (boxes, cylinders, cones, spheres, triangle meshes), a floor at z = 0, the
//! map volume, the robot's start feet pose, the POI and the depth sensor.
//! Loading validates everything before any run starts: a file with an error
//! gets a [`SimError`] naming the file, the line and the field.

use crate::error::SimError;
use crate::mesh::{load_mesh, TriangleMesh};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use nbv_core::{Aabb, CameraIntrinsics, FeetPose, Poi};
use parry3d_f64::shape::{SharedShape, TriMeshFlags};
use serde::Deserialize;
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// Sensor noise coefficient of the Xtion: sigma_z = 1.425e-3 z^2 (metres).
pub const XTION_NOISE_COEFF: f64 = 1.425e-3;

/// Default radius of the robot's footprint circle tested against the
/// objects at the start pose, metres (the NAO is about 0.3 m wide).
pub const DEFAULT_FOOTPRINT_RADIUS: f64 = 0.15;

/// Default height of the robot's footprint cylinder, metres (a standing NAO
/// is about 0.58 m tall).
pub const DEFAULT_FOOTPRINT_HEIGHT: f64 = 0.58;

/// Default thickness of a box floor, metres.
pub const DEFAULT_FLOOR_THICKNESS: f64 = 0.05;

/// The name that contacts with the floor report; no object may use it.
pub const FLOOR_NAME: &str = "floor";

/// Label used in messages for scenes parsed from a string.
const STRING_LABEL: &str = "<string>";

/// The depth sensor of a scene: intrinsics with range, noise and seed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorConfig {
    /// Pinhole intrinsics and range (default: the Xtion at 640 x 480,
    /// fx = fy = 570.3422 px, c = (319.5, 239.5), range 0.5 to 3.5 m).
    pub intrinsics: CameraIntrinsics,
    /// Noise coefficient c of sigma_z = c z^2, 1/metres (default 1.425e-3; 0 = no noise).
    pub noise_coeff: f64,
    /// Seed of the depth noise (default 0).
    pub seed: u64,
}

impl Default for SensorConfig {
    fn default() -> Self {
        Self {
            intrinsics: CameraIntrinsics::xtion(),
            noise_coeff: XTION_NOISE_COEFF,
            seed: 0,
        }
    }
}

/// The robot's footprint at the start pose: a vertical cylinder standing on
/// the floor, tested against every object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footprint {
    /// Radius, metres (default 0.15).
    pub radius: f64,
    /// Height, metres (default 0.58).
    pub height: f64,
}

impl Default for Footprint {
    fn default() -> Self {
        Self {
            radius: DEFAULT_FOOTPRINT_RADIUS,
            height: DEFAULT_FOOTPRINT_HEIGHT,
        }
    }
}

/// The floor: its top surface is the plane z = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Floor {
    /// The infinite plane z = 0 (solid below).
    Plane,
    /// A box whose top face is at z = 0.
    Box {
        /// Centre of the box in x and y, metres.
        center: [f64; 2],
        /// Extent in x and y, metres.
        size: [f64; 2],
        /// Thickness, metres (default 0.05).
        thickness: f64,
    },
}

/// The geometry of one object, in the object's own frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// A box of full edge lengths `size` (x, y, z), centred on the frame.
    Box {
        /// Full edge lengths, metres.
        size: Vector3<f64>,
    },
    /// A cylinder with its axis along z, centred on the frame.
    Cylinder {
        /// Radius, metres.
        radius: f64,
        /// Full height, metres.
        height: f64,
    },
    /// A cone with its axis along z, apex up, centred (half height) on the frame.
    Cone {
        /// Base radius, metres.
        radius: f64,
        /// Full height, metres.
        height: f64,
    },
    /// A sphere centred on the frame.
    Sphere {
        /// Radius, metres.
        radius: f64,
    },
    /// A triangle mesh, vertices in the object frame (already scaled).
    Mesh(TriangleMesh),
}

/// One named object of the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneObject {
    /// Unique name (reported by contacts).
    pub name: String,
    /// Shape in the object frame.
    pub geometry: Geometry,
    /// World pose of the object frame: translation `center`, rotation `yaw` about z.
    pub pose: Isometry3<f64>,
    /// Line (1-based) of the object's table in the scene file.
    pub line: usize,
}

impl SceneObject {
    /// The parry shape and its world pose (cylinders and cones get the
    /// rotation that maps parry's y axis onto the object's z axis).
    pub fn shape(&self) -> Result<(SharedShape, Isometry3<f64>), String> {
        let y_to_z =
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
        let along_z = Isometry3::from_parts(Translation3::identity(), y_to_z);
        Ok(match &self.geometry {
            Geometry::Box { size } => (
                SharedShape::cuboid(size.x / 2.0, size.y / 2.0, size.z / 2.0),
                self.pose,
            ),
            Geometry::Cylinder { radius, height } => (
                SharedShape::cylinder(height / 2.0, *radius),
                self.pose * along_z,
            ),
            Geometry::Cone { radius, height } => (
                SharedShape::cone(height / 2.0, *radius),
                self.pose * along_z,
            ),
            Geometry::Sphere { radius } => (SharedShape::ball(*radius), self.pose),
            Geometry::Mesh(mesh) => (mesh_shape(mesh)?, self.pose),
        })
    }
}

/// A parry triangle mesh, oriented (so that point queries know inside from
/// outside) when the mesh is a closed manifold, plain otherwise.
fn mesh_shape(mesh: &TriangleMesh) -> Result<SharedShape, String> {
    let oriented = SharedShape::trimesh_with_flags(
        mesh.vertices.clone(),
        mesh.triangles.clone(),
        TriMeshFlags::ORIENTED | TriMeshFlags::MERGE_DUPLICATE_VERTICES,
    );
    match oriented {
        Ok(s) => Ok(s),
        Err(_) => SharedShape::trimesh(mesh.vertices.clone(), mesh.triangles.clone())
            .map_err(|e| format!("{e:?}")),
    }
}

/// A validated scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Scene name (default: the file stem).
    pub name: String,
    /// The objects, in file order.
    pub objects: Vec<SceneObject>,
    /// The floor (mandatory).
    pub floor: Floor,
    /// The map volume, world, metres (must contain the POI sphere).
    pub volume: Aabb,
    /// The robot's start feet pose.
    pub start: FeetPose,
    /// The footprint tested at the start pose.
    pub footprint: Footprint,
    /// The primary POI and its radius.
    pub poi: Poi,
    /// The depth sensor.
    pub sensor: SensorConfig,
    /// Where the scene came from (the file path or `<string>`), for messages.
    pub source: String,
}

// ---------------------------------------------------------------- raw TOML

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScene {
    name: Option<String>,
    volume: Spanned<RawVolume>,
    start: Spanned<RawStart>,
    poi: Spanned<RawPoi>,
    sensor: Option<Spanned<RawSensor>>,
    floor: Option<Spanned<RawFloor>>,
    #[serde(default)]
    object: Vec<Spanned<RawObject>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawVolume {
    min: [f64; 3],
    max: [f64; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStart {
    x: f64,
    y: f64,
    #[serde(default)]
    theta: f64,
    footprint_radius: Option<f64>,
    footprint_height: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPoi {
    center: [f64; 3],
    radius: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSensor {
    width: Option<usize>,
    height: Option<usize>,
    fx: Option<f64>,
    fy: Option<f64>,
    cx: Option<f64>,
    cy: Option<f64>,
    min_range: Option<f64>,
    max_range: Option<f64>,
    noise_coeff: Option<f64>,
    seed: Option<u64>,
}

#[derive(Deserialize, Clone, Copy, PartialEq, Eq, Debug)]
#[serde(rename_all = "lowercase")]
enum FloorKind {
    Plane,
    Box,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFloor {
    kind: FloorKind,
    center: Option<[f64; 2]>,
    size: Option<[f64; 2]>,
    thickness: Option<f64>,
}

#[derive(Deserialize, Clone, Copy, PartialEq, Eq, Debug)]
#[serde(rename_all = "lowercase")]
enum ObjectKind {
    Box,
    Cylinder,
    Cone,
    Sphere,
    Mesh,
}

impl ObjectKind {
    fn as_str(self) -> &'static str {
        match self {
            ObjectKind::Box => "box",
            ObjectKind::Cylinder => "cylinder",
            ObjectKind::Cone => "cone",
            ObjectKind::Sphere => "sphere",
            ObjectKind::Mesh => "mesh",
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawObject {
    name: String,
    kind: ObjectKind,
    center: Option<[f64; 3]>,
    size: Option<[f64; 3]>,
    yaw: Option<f64>,
    radius: Option<f64>,
    height: Option<f64>,
    path: Option<String>,
    scale: Option<f64>,
}

// ---------------------------------------------------------------- loading

/// Context for error messages: the file label and the source text (for lines).
struct Ctx<'a> {
    file: &'a str,
    text: &'a str,
}

impl Ctx<'_> {
    /// Line (1-based) of a byte offset.
    fn line_at(&self, offset: usize) -> usize {
        let start = offset.min(self.text.len());
        self.text.as_bytes()[..start]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1
    }

    /// Line of a table's header.
    fn line<T>(&self, s: &Spanned<T>) -> usize {
        self.line_at(s.span().start)
    }

    /// Line of `field = ...` in the table that starts at `span` (searched
    /// up to the next table header), or the table's own line.
    fn field_line(&self, span: &Range<usize>, field: &str) -> usize {
        let start = span.start.min(self.text.len());
        let mut offset = start;
        for (i, l) in self.text[start..].split_inclusive('\n').enumerate() {
            let t = l.trim_start();
            if i > 0 && t.starts_with('[') {
                break;
            }
            if let Some(rest) = t.strip_prefix(field) {
                if rest.trim_start().starts_with('=') {
                    return self.line_at(offset);
                }
            }
            offset += l.len();
        }
        self.line_at(start)
    }

    fn invalid(&self, span: &Range<usize>, what: &str, field: &str, message: String) -> SimError {
        SimError::Invalid {
            file: self.file.to_string(),
            line: self.field_line(span, field),
            what: what.to_string(),
            field: field.to_string(),
            message,
        }
    }

    fn finite(
        &self,
        span: &Range<usize>,
        what: &str,
        field: &str,
        vals: &[f64],
    ) -> Result<(), SimError> {
        for &v in vals {
            if !v.is_finite() {
                return Err(SimError::NotFinite {
                    file: self.file.to_string(),
                    line: self.field_line(span, field),
                    what: what.to_string(),
                    field: field.to_string(),
                    value: v,
                });
            }
        }
        Ok(())
    }

    fn positive(
        &self,
        span: &Range<usize>,
        what: &str,
        field: &str,
        vals: &[f64],
    ) -> Result<(), SimError> {
        self.finite(span, what, field, vals)?;
        if vals.iter().any(|&v| v <= 0.0) {
            let shown = if vals.len() == 1 {
                format!("{}", vals[0])
            } else {
                format!("{vals:?}")
            };
            return Err(self.invalid(span, what, field, format!("must be positive, got {shown}")));
        }
        Ok(())
    }
}

impl Scene {
    /// Parses and validates a scene from TOML text. Relative mesh paths are
    /// resolved against the current directory; use [`Scene::from_file`] or
    /// [`Scene::from_toml_str_in`] to resolve them against the scene's folder.
    pub fn from_toml_str(s: &str) -> Result<Self, SimError> {
        Self::from_toml_str_in(s, STRING_LABEL, Path::new("."))
    }

    /// Reads, parses and validates a scene file; mesh paths are relative to
    /// the file's folder.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, SimError> {
        let path = path.as_ref();
        let label = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| SimError::Io {
            file: label.clone(),
            message: e.to_string(),
        })?;
        let base = path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."));
        let mut scene = Self::from_toml_str_in(&text, &label, &base)?;
        if scene.name.is_empty() {
            scene.name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
        }
        Ok(scene)
    }

    /// Parses and validates TOML text; `label` names the source in messages
    /// and `base_dir` is where relative mesh paths start.
    pub fn from_toml_str_in(s: &str, label: &str, base_dir: &Path) -> Result<Self, SimError> {
        let raw: RawScene = toml::from_str(s).map_err(|e| SimError::Parse {
            file: label.to_string(),
            message: e.to_string().trim_end().to_string(),
        })?;
        let ctx = Ctx {
            file: label,
            text: s,
        };
        let scene = build(&ctx, raw, base_dir)?;
        scene.validate()?;
        Ok(scene)
    }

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

    /// The object with this name.
    pub fn object(&self, name: &str) -> Option<&SceneObject> {
        self.objects.iter().find(|o| o.name == name)
    }
}

fn build(ctx: &Ctx<'_>, raw: RawScene, base_dir: &Path) -> Result<Scene, SimError> {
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
