//! nbv-nao: the NAO model, movement primitives, reachability and executors
//! (filled in by issues 6, 8 and 9).

pub mod error;
pub mod euler;
pub mod generate;
pub mod head_limits;
pub mod library;
pub mod model;
pub mod qi;
pub mod reach;
pub mod sim_executor;
pub mod urdf;

pub use error::NaoError;
pub use euler::EulerSampling;
pub use generate::{GenerationStats, HeadGrid, PrimitiveParams, SetStats};
pub use head_limits::head_pitch_limits;
pub use library::{MovementPrimitive, PrimitiveLibrary, PrimitiveSet, LIBRARY_VERSION};
pub use model::{NaoJoints, NaoLinks, NaoModel};
pub use reach::{NaoPlan, NaoReachability};
pub use urdf::{nao_urdf, CameraMount};
