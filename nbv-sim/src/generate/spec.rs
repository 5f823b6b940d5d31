//! What a generated scene is made of: the POI placement, the objects as the
//! scene file writes them, and the [`GeneratedScene`] itself.

use crate::scene::Scene;
use nalgebra::Point3;

/// How the POI is placed relative to the arena and its occluders.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PoiPlacement {
    /// On a stand inside the arena, with a panel between the start and the POI.
    BehindPanel,
    /// On a stand outside the arena, past an opening in a wall; a low bench
    /// inside the opening may stop the robot from walking through.
    OutsideOpening,
    /// On an open legged table inside the arena.
    OpenTable,
    /// Inside a closed pen taller than the camera: parts of it cannot be seen
    /// from anywhere the robot can stand.
    Sealed,
}

impl PoiPlacement {
    /// Lower-case name (`behind_panel`, `outside_opening`, `open_table`, `sealed`).
    pub fn name(self) -> &'static str {
        match self {
            PoiPlacement::BehindPanel => "behind_panel",
            PoiPlacement::OutsideOpening => "outside_opening",
            PoiPlacement::OpenTable => "open_table",
            PoiPlacement::Sealed => "sealed",
        }
    }
}

/// The shape of a generated object, as written to the scene file.
#[derive(Debug, Clone, PartialEq)]
pub enum ObjectShape {
    /// A box of full edge lengths (x, y, z), metres.
    Box([f64; 3]),
    /// A cylinder (axis z): radius and height, metres.
    Cylinder(f64, f64),
    /// A cone (axis z, apex up): base radius and height, metres.
    Cone(f64, f64),
    /// A sphere of this radius, metres.
    Sphere(f64),
    /// A triangle mesh, written to `meshes/<file>` next to the scene file.
    Mesh {
        /// File name under `meshes/`.
        file: String,
        /// Vertices (object frame, metres).
        vertices: Vec<Point3<f64>>,
        /// Triangles.
        triangles: Vec<[u32; 3]>,
    },
}

/// One generated object: what the scene file says about it.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectSpec {
    /// Unique name.
    pub name: String,
    /// Shape.
    pub shape: ObjectShape,
    /// Centre (the frame origin), world, metres.
    pub center: [f64; 3],
    /// Rotation about z, radians (ignored for spheres).
    pub yaw: f64,
}

/// A generated scene: the [`Scene`] and what its file says.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneratedScene {
    /// The scene, ready for [`crate::World::new`]. Mesh paths are relative
    /// (`meshes/<file>`) until [`GeneratedScene::write`] places them.
    pub scene: Scene,
    /// The seed it came from.
    pub seed: u64,
    /// How the POI was placed.
    pub placement: PoiPlacement,
    /// The objects, in file order (the same order as `scene.objects`).
    pub objects: Vec<ObjectSpec>,
    /// Names of the objects that carry or enclose the POI (the POI object
    /// itself first).
    pub poi_objects: Vec<String>,
}
