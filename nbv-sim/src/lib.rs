#![doc = include_str!("../README.md")]
#![cfg_attr(not(test), deny(clippy::unwrap_used))]

pub mod error;
pub mod generate;
pub mod localizer;
pub mod mesh;
pub mod noise;
pub mod scene;
pub mod truth;
pub mod tum;
pub mod world;

pub use error::SimError;
pub use generate::{generate, GenerateError, GeneratedScene, GeneratorParams, PoiPlacement};
pub use localizer::{GroundTruthLocalizer, LocalizerNoise};
pub use mesh::TriangleMesh;
pub use scene::{
    Floor, Footprint, Geometry, Scene, SceneObject, SensorConfig, FLOOR_NAME, XTION_NOISE_COEFF,
};
pub use truth::{mesh_accuracy, Coverage, MeshAccuracy, PoiTruth, SurfaceSample};
pub use tum::{TumDepthPlayback, TumError, TumFrame};
pub use world::{
    Contact, DepthNoise, HitTarget, PosedShape, SurfacePoint, World, WorldHit,
    DEFAULT_FLOOR_TOLERANCE,
};
