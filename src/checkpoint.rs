//! Saved scenario runs: the state of a run after each iteration, to go on
//! from later (a run cut short, a machine rebooted): `scenario --resume OUT`.
//!
//! A checkpoint is a folder (`OUT/<method>/checkpoint/`) with
//! - `state.nbvstate`: the planner's state ([`nbv_core::PlannerState`]:
//!   behaviour, next iteration, the no-repeat memory, the report so far),
//!   the simulated robot's ([`nbv_nao::sim_executor::SimNaoState`]: feet,
//!   clock, the random generator's position, the walks so far), the scene's
//!   fingerprint and the run's options, and which map file goes with them;
//! - `map_0.tsdf` and `map_1.tsdf`: the map after even and odd iterations
//!   (`nbv_tsdf::TsdfVolume::save`'s format, with its own checksum). The
//!   state is written after its map and names it, so a process killed
//!   between the two leaves the previous state with its own map intact.
//!
//! The state file, version [`CHECKPOINT_VERSION`], little-endian:
//!
//! | bytes | what |
//! |---|---|
//! | 8 | magic `NBVSTATE` |
//! | 4 | format version (`u32`) |
//! | 8 | payload length `n` (`u64`) |
//! | n | payload: [`ScenarioCheckpoint`] as JSON (UTF-8) |
//! | 4 | CRC-32 (IEEE) of every byte before it |
//!
//! Every way a checkpoint can be wrong is a [`CheckpointError`] naming the
//! file: none there, not a state file, another version, cut short, changed
//! bytes, content that does not decode, a map file that is not the one the
//! state names, or a checkpoint of another scene, seed or options than the
//! run asked to resume.

use crate::scenario::ScenarioOptions;
use nbv_core::PlannerState;
use nbv_nao::sim_executor::SimNaoState;
use nbv_sim::Scene;
use serde::{Deserialize, Serialize};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// The state file's first eight bytes.
pub const CHECKPOINT_MAGIC: &[u8; 8] = b"NBVSTATE";
/// The state-file format version this build writes and reads.
pub const CHECKPOINT_VERSION: u32 = 1;
/// The state file's name in a checkpoint folder.
pub const STATE_FILE: &str = "state.nbvstate";
/// Bytes before the payload: magic, version, length.
const HEAD: usize = 8 + 4 + 8;

/// Errors of saving or loading a checkpoint; each names the file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CheckpointError {
    /// Reading or writing failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// There is no checkpoint to resume from.
    #[error("{path}: no saved run to resume (run `scenario` without --resume first; it saves after each iteration)")]
    Missing {
        /// The state file looked for.
        path: PathBuf,
    },
    /// The file does not start with [`CHECKPOINT_MAGIC`].
    #[error("{path}: not a saved scenario state (no NBVSTATE header)")]
    NotCheckpoint {
        /// The file.
        path: PathBuf,
    },
    /// Another format version.
    #[error("{path}: state format version {found}, this build reads version {supported}")]
    UnsupportedVersion {
        /// The file.
        path: PathBuf,
        /// The version in the file.
        found: u32,
        /// [`CHECKPOINT_VERSION`].
        supported: u32,
    },
    /// The file is shorter than its header says.
    #[error("{path}: truncated: {got} bytes, {expected} expected")]
    Truncated {
        /// The file.
        path: PathBuf,
        /// Bytes the header announces (at least the header itself).
        expected: usize,
        /// Bytes in the file.
        got: usize,
    },
    /// The checksum does not match the content: the file was changed.
    #[error("{path}: checksum mismatch (stored {stored:#010x}, computed {computed:#010x}): the file is corrupted")]
    ChecksumMismatch {
        /// The file.
        path: PathBuf,
        /// The CRC-32 in the file.
        stored: u32,
        /// The CRC-32 of its content.
        computed: u32,
    },
    /// The content does not decode (under a valid checksum: written by
    /// another program, or bytes after the checksum).
    #[error("{path}: corrupt saved state: {reason}")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The map file is not the one the state was saved with.
    #[error("{path}: the map is not the one saved with the state (checksum {found:#010x}, the state names {expected:#010x})")]
    MapMismatch {
        /// The map file.
        path: PathBuf,
        /// The map file's checksum.
        found: u32,
        /// The checksum the state records.
        expected: u32,
    },
    /// The checkpoint was made in another scene.
    #[error("{path}: saved in scene {saved}, asked to resume in scene {given}")]
    SceneMismatch {
        /// The state file.
        path: PathBuf,
        /// The saved scene (name and fingerprint).
        saved: String,
        /// The scene given.
        given: String,
    },
    /// The checkpoint was made with another seed.
    #[error("{path}: saved with seed {saved}, asked to resume with seed {given}")]
    SeedMismatch {
        /// The state file.
        path: PathBuf,
        /// The saved seed.
        saved: u64,
        /// The seed given.
        given: u64,
    },
    /// The checkpoint was made with other options.
    #[error("{path}: saved with another `{field}` than the run asked to resume")]
    OptionsMismatch {
        /// The state file.
        path: PathBuf,
        /// The first option that differs (dotted path, e.g. `planner.max_iterations`).
        field: String,
    },
    /// The map could not be saved or loaded.
    #[error(transparent)]
    Map(#[from] nbv_tsdf::TsdfError),
}

/// A scene's identity: its name and a CRC-32 of its whole description (the
/// validated `Scene`, objects, poses, sensor and POI included).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SceneFingerprint {
    /// The scene's name.
    pub name: String,
    /// CRC-32 of the scene's description.
    pub crc32: u32,
}

impl SceneFingerprint {
    /// The fingerprint of `scene`.
    pub fn of(scene: &Scene) -> Self {
        Self {
            name: scene.name.clone(),
            crc32: crc32fast::hash(format!("{scene:?}").as_bytes()),
        }
    }
}

impl std::fmt::Display for SceneFingerprint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "'{}' ({:08x})", self.name, self.crc32)
    }
}

/// What a state file holds (its JSON payload).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScenarioCheckpoint {
    /// The scene the run is in.
    pub scene: SceneFingerprint,
    /// The run's options.
    pub options: ScenarioOptions,
    /// The map file in the checkpoint folder that goes with this state.
    pub map_file: String,
    /// The map file's checksum (its last four bytes, the TSDF file's CRC-32).
    pub map_crc32: u32,
    /// The planner's state after the last iteration saved.
    pub planner: PlannerState,
    /// The simulated robot's state then.
    pub robot: SimNaoState,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> CheckpointError + '_ {
    move |source| CheckpointError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `bytes` to `path` through a `.part` file and a rename, so that a
/// process killed mid-write leaves the previous file intact.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), CheckpointError> {
    let mut part = path.as_os_str().to_owned();
    part.push(".part");
    let part = PathBuf::from(part);
    let mut f = std::fs::File::create(&part).map_err(io(&part))?;
    f.write_all(bytes).map_err(io(&part))?;
    f.sync_all().map_err(io(&part))?;
    drop(f);
    std::fs::rename(&part, path).map_err(io(path))
}

/// The state file's bytes for `payload` (format in the module docs).
pub fn encode_state(payload: &[u8]) -> Vec<u8> {
    let mut bytes = Vec::with_capacity(HEAD + payload.len() + 4);
    bytes.extend_from_slice(CHECKPOINT_MAGIC);
    bytes.extend_from_slice(&CHECKPOINT_VERSION.to_le_bytes());
    bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    bytes.extend_from_slice(payload);
    let crc = crc32fast::hash(&bytes);
    bytes.extend_from_slice(&crc.to_le_bytes());
    bytes
}

/// The payload of a state file's bytes, checked (magic, version, length,
/// checksum); `path` names the file in errors.
pub fn decode_state<'b>(path: &Path, bytes: &'b [u8]) -> Result<&'b [u8], CheckpointError> {
    let p = || path.to_path_buf();
    let magic = &bytes[..bytes.len().min(8)];
    if magic != &CHECKPOINT_MAGIC[..magic.len()] {
        return Err(CheckpointError::NotCheckpoint { path: p() });
    }
    if bytes.len() < HEAD {
        return Err(CheckpointError::Truncated {
            path: p(),
            expected: HEAD + 4,
            got: bytes.len(),
        });
    }
    let word = |k: usize| -> [u8; 4] { [bytes[k], bytes[k + 1], bytes[k + 2], bytes[k + 3]] };
    let version = u32::from_le_bytes(word(8));
    if version != CHECKPOINT_VERSION {
        return Err(CheckpointError::UnsupportedVersion {
            path: p(),
            found: version,
            supported: CHECKPOINT_VERSION,
        });
    }
    let mut len = [0u8; 8];
    len.copy_from_slice(&bytes[12..20]);
    let n = u64::from_le_bytes(len);
    let expected = usize::try_from(n)
        .ok()
        .and_then(|n| n.checked_add(HEAD + 4))
        .ok_or_else(|| CheckpointError::Corrupt {
            path: p(),
            reason: format!("payload length {n} is impossible"),
        })?;
    if bytes.len() < expected {
        return Err(CheckpointError::Truncated {
            path: p(),
            expected,
            got: bytes.len(),
        });
    }
    let stored = u32::from_le_bytes(word(expected - 4));
    let computed = crc32fast::hash(&bytes[..expected - 4]);
    if stored != computed {
        return Err(CheckpointError::ChecksumMismatch {
            path: p(),
            stored,
            computed,
        });
    }
    if bytes.len() > expected {
        return Err(CheckpointError::Corrupt {
            path: p(),
            reason: format!("{} bytes after the checksum", bytes.len() - expected),
        });
    }
    Ok(&bytes[HEAD..expected - 4])
}

/// The last four bytes of the file at `path` (a TSDF file's CRC-32).
fn file_crc(path: &Path) -> Result<u32, CheckpointError> {
    let mut f = std::fs::File::open(path).map_err(io(path))?;
    f.seek(SeekFrom::End(-4)).map_err(io(path))?;
    let mut b = [0u8; 4];
    f.read_exact(&mut b).map_err(io(path))?;
    Ok(u32::from_le_bytes(b))
}

/// The first field (dotted path) in which two JSON values differ.
fn first_difference(a: &serde_json::Value, b: &serde_json::Value, at: &str) -> Option<String> {
    use serde_json::Value;
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for (k, v) in x {
                let here = if at.is_empty() {
                    k.clone()
                } else {
                    format!("{at}.{k}")
                };
                match y.get(k) {
                    Some(w) => {
                        if let Some(d) = first_difference(v, w, &here) {
                            return Some(d);
                        }
                    }
                    None => return Some(here),
                }
            }
            y.keys()
                .find(|k| !x.contains_key(*k))
                .map(|k| format!("{at}.{k}").trim_start_matches('.').to_string())
        }
        _ if a == b => None,
        _ => Some(if at.is_empty() {
            "options".into()
        } else {
            at.into()
        }),
    }
}

impl ScenarioCheckpoint {
    /// The state file of the checkpoint folder `dir`.
    pub fn state_path(dir: &Path) -> PathBuf {
        dir.join(STATE_FILE)
    }

    /// Saves `map` and this state (whose `map_file` and `map_crc32` it
    /// sets) into the checkpoint folder `dir`, creating it: the map into
    /// the file of the iteration's parity, then the state.
    pub fn save(&mut self, dir: &Path, map: &nbv_tsdf::TsdfVolume) -> Result<(), CheckpointError> {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let map_file = format!("map_{}.tsdf", self.planner.next_iteration() % 2);
        let map_path = dir.join(&map_file);
        map.save(&map_path)?;
        self.map_crc32 = file_crc(&map_path)?;
        self.map_file = map_file;
        let path = Self::state_path(dir);
        let payload = serde_json::to_vec(self).map_err(|e| CheckpointError::Corrupt {
            path: path.clone(),
            reason: format!("the state does not serialise: {e}"),
        })?;
        write_atomic(&path, &encode_state(&payload))
    }

    /// Loads the state of the checkpoint folder `dir` and checks it against
    /// the scene and options of the run that resumes it. The map is loaded
    /// by [`Self::load_map`].
    pub fn load(
        dir: &Path,
        scene: &Scene,
        options: &ScenarioOptions,
    ) -> Result<Self, CheckpointError> {
        let path = Self::state_path(dir);
        let bytes = match std::fs::read(&path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err(CheckpointError::Missing { path })
            }
            Err(e) => return Err(io(&path)(e)),
        };
        let payload = decode_state(&path, &bytes)?;
        let c: Self = serde_json::from_slice(payload).map_err(|e| CheckpointError::Corrupt {
            path: path.clone(),
            reason: e.to_string(),
        })?;
        let given = SceneFingerprint::of(scene);
        if c.scene != given {
            return Err(CheckpointError::SceneMismatch {
                path,
                saved: c.scene.to_string(),
                given: given.to_string(),
            });
        }
        if c.options.seed != options.seed {
            return Err(CheckpointError::SeedMismatch {
                path,
                saved: c.options.seed,
                given: options.seed,
            });
        }
        if c.options != *options {
            let (a, b) = (
                serde_json::to_value(&c.options),
                serde_json::to_value(options),
            );
            let field = match (a, b) {
                (Ok(a), Ok(b)) => first_difference(&a, &b, ""),
                _ => None,
            };
            return Err(CheckpointError::OptionsMismatch {
                path,
                field: field.unwrap_or_else(|| "options".into()),
            });
        }
        if c.map_file != "map_0.tsdf" && c.map_file != "map_1.tsdf" {
            return Err(CheckpointError::Corrupt {
                path,
                reason: format!("map file '{}' is not map_0.tsdf or map_1.tsdf", c.map_file),
            });
        }
        Ok(c)
    }

    /// The map saved with this state, from the checkpoint folder `dir`,
    /// checked against the configuration the run builds its map with.
    pub fn load_map(
        &self,
        dir: &Path,
        expected: &nbv_tsdf::TsdfConfig,
    ) -> Result<nbv_tsdf::TsdfVolume, CheckpointError> {
        let path = dir.join(&self.map_file);
        let found = file_crc(&path)?;
        if found != self.map_crc32 {
            return Err(CheckpointError::MapMismatch {
                path,
                found,
                expected: self.map_crc32,
            });
        }
        Ok(nbv_tsdf::TsdfVolume::load_expecting(&path, expected)?)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn path() -> PathBuf {
        PathBuf::from("test.nbvstate")
    }

    #[test]
    fn a_state_file_round_trips() {
        let bytes = encode_state(b"{\"a\":1}");
        assert_eq!(decode_state(&path(), &bytes).unwrap(), b"{\"a\":1}");
        assert_eq!(decode_state(&path(), &encode_state(b"")).unwrap(), b"");
    }

    #[test]
    fn every_way_a_state_file_is_wrong_is_a_typed_error() {
        let good = encode_state(b"{\"payload\":[1,2,3]}");
        // Cut short anywhere after the magic.
        for n in [0, 3, 8, 12, 19, 20, good.len() - 5, good.len() - 1] {
            let e = decode_state(&path(), &good[..n]).unwrap_err();
            assert!(
                matches!(e, CheckpointError::Truncated { got, .. } if got == n),
                "{n}: {e}"
            );
        }
        // Not a state file.
        for bad in [&b"PK\x03\x04"[..], b"NBVTSDF\0rest of it"] {
            let e = decode_state(&path(), bad).unwrap_err();
            assert!(matches!(e, CheckpointError::NotCheckpoint { .. }), "{e}");
        }
        // Another version.
        let mut v2 = good.clone();
        v2[8] = 2;
        let e = decode_state(&path(), &v2).unwrap_err();
        assert!(
            matches!(e, CheckpointError::UnsupportedVersion { found: 2, .. }),
            "{e}"
        );
        // A changed byte in the payload or the checksum.
        for k in [HEAD, good.len() - 6, good.len() - 1] {
            let mut bad = good.clone();
            bad[k] ^= 0x20;
            let e = decode_state(&path(), &bad).unwrap_err();
            assert!(matches!(e, CheckpointError::ChecksumMismatch { .. }), "{e}");
        }
        // Bytes after the checksum.
        let mut long = good.clone();
        long.push(0);
        let e = decode_state(&path(), &long).unwrap_err();
        assert!(matches!(e, CheckpointError::Corrupt { .. }), "{e}");
        // An impossible length.
        let mut huge = good.clone();
        huge[12..20].copy_from_slice(&u64::MAX.to_le_bytes());
        let e = decode_state(&path(), &huge).unwrap_err();
        assert!(matches!(e, CheckpointError::Corrupt { .. }), "{e}");
        assert!(e.to_string().contains("test.nbvstate"), "{e}");
    }

    #[test]
    fn the_first_different_option_is_named() {
        let a = serde_json::json!({"seed": 1, "planner": {"max_iterations": 30, "g": 1.0}});
        let b = serde_json::json!({"seed": 1, "planner": {"max_iterations": 4, "g": 1.0}});
        assert_eq!(
            first_difference(&a, &b, "").as_deref(),
            Some("planner.max_iterations")
        );
        assert_eq!(first_difference(&a, &a, ""), None);
    }
}
