//! The scene file's tables as TOML writes them (with their spans), before
//! any check.

use serde::Deserialize;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawScene {
    pub(super) name: Option<String>,
    pub(super) volume: Spanned<RawVolume>,
    pub(super) start: Spanned<RawStart>,
    pub(super) poi: Spanned<RawPoi>,
    pub(super) sensor: Option<Spanned<RawSensor>>,
    pub(super) floor: Option<Spanned<RawFloor>>,
    #[serde(default)]
    pub(super) object: Vec<Spanned<RawObject>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawVolume {
    pub(super) min: [f64; 3],
    pub(super) max: [f64; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawStart {
    pub(super) x: f64,
    pub(super) y: f64,
    #[serde(default)]
    pub(super) theta: f64,
    pub(super) footprint_radius: Option<f64>,
    pub(super) footprint_height: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawPoi {
    pub(super) center: [f64; 3],
    pub(super) radius: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSensor {
    pub(super) width: Option<usize>,
    pub(super) height: Option<usize>,
    pub(super) fx: Option<f64>,
    pub(super) fy: Option<f64>,
    pub(super) cx: Option<f64>,
    pub(super) cy: Option<f64>,
    pub(super) min_range: Option<f64>,
    pub(super) max_range: Option<f64>,
    pub(super) noise_coeff: Option<f64>,
    pub(super) seed: Option<u64>,
}

#[derive(Deserialize, Clone, Copy, PartialEq, Eq, Debug)]
#[serde(rename_all = "lowercase")]
pub(super) enum FloorKind {
    Plane,
    Box,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawFloor {
    pub(super) kind: FloorKind,
    pub(super) center: Option<[f64; 2]>,
    pub(super) size: Option<[f64; 2]>,
    pub(super) thickness: Option<f64>,
}

#[derive(Deserialize, Clone, Copy, PartialEq, Eq, Debug)]
#[serde(rename_all = "lowercase")]
pub(super) enum ObjectKind {
    Box,
    Cylinder,
    Cone,
    Sphere,
    Mesh,
}

impl ObjectKind {
    pub(super) fn as_str(self) -> &'static str {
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
pub(super) struct RawObject {
    pub(super) name: String,
    pub(super) kind: ObjectKind,
    pub(super) center: Option<[f64; 3]>,
    pub(super) size: Option<[f64; 3]>,
    pub(super) yaw: Option<f64>,
    pub(super) radius: Option<f64>,
    pub(super) height: Option<f64>,
    pub(super) path: Option<String>,
    pub(super) scale: Option<f64>,
}
