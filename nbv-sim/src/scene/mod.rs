//! Scene files: the true world of a simulated run (Section IV-B, Fig. 7).
//!
//! A scene is a TOML file (format in the crate README) with named objects
//! (boxes, cylinders, cones, spheres, triangle meshes), a floor at z = 0, the
//! map volume, the robot's start feet pose, the POI and the depth sensor.
//! Loading validates everything before any run starts: a file with an error
//! gets a [`SimError`] naming the file, the line and the field.

//!
//! The files: `raw` (the TOML tables as written), `ctx` (file and line of
//! each field, for messages), `build` (the raw tables checked and turned
//! into a [`Scene`]) and `check` (the cross-object checks of
//! [`Scene::validate`]).

mod build;
mod check;
mod ctx;
mod raw;

use crate::error::SimError;
use crate::mesh::TriangleMesh;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use nbv_core::{Aabb, CameraIntrinsics, FeetPose, Poi};
use parry3d_f64::shape::{SharedShape, TriMeshFlags};
use std::path::{Path, PathBuf};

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
        let raw: raw::RawScene = toml::from_str(s).map_err(|e| SimError::Parse {
            file: label.to_string(),
            message: e.to_string().trim_end().to_string(),
        })?;
        let ctx = ctx::Ctx {
            file: label,
            text: s,
        };
        let scene = build::build(&ctx, raw, base_dir)?;
        scene.validate()?;
        Ok(scene)
    }

    /// The object with this name.
    pub fn object(&self, name: &str) -> Option<&SceneObject> {
        self.objects.iter().find(|o| o.name == name)
    }
}
