//! Recorded depth in the TUM RGB-D layout: the depth list (`depth.txt`),
//! camera poses (`groundtruth.txt`), 16-bit depth PNGs, and a playback that
//! replays the frames in order. One reader for every consumer: the `fuse`
//! example (a recorded sequence into a TSDF), `nao_real` and
//! `nbv_nao::qi::NaoqiExecutor` (a recorded sequence standing in for the
//! head camera; nbv-nao implements its `DepthSource` for
//! [`TumDepthPlayback`]).
//!
//! The layout (<https://cvg.cit.tum.de/data/datasets/rgbd-dataset/file_formats>):
//! `depth.txt` lists `timestamp path` per line (`#` starts a comment line),
//! paths relative to the directory; depth PNGs are 16-bit grayscale with
//! [`TUM_DEPTH_SCALE`] units per metre (0 = no return); `groundtruth.txt`
//! lists `timestamp tx ty tz qx qy qz qw`, the camera-to-world pose of the
//! optical frame. Image headers are checked (size at most
//! [`MAX_DEPTH_PIXELS`], 16-bit grayscale, an expected size) before any
//! pixel buffer is allocated. Every error names the file, and the line for
//! the text files.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use nbv_core::{CameraIntrinsics, DepthImage};
use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};

/// Depth units per metre of the TUM RGB-D format (1 unit = 0.2 mm).
pub const TUM_DEPTH_SCALE: f64 = 5000.0;

/// Largest depth image read, pixels (4096 x 4096): larger headers are
/// refused before anything is allocated.
pub const MAX_DEPTH_PIXELS: usize = 4096 * 4096;

/// Errors reading TUM RGB-D files.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TumError {
    /// A file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// A line of a text file is malformed.
    #[error("{} line {line}: {message}", path.display())]
    Line {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong, with the expected form.
        message: String,
    },
    /// A text file lists nothing.
    #[error("{} lists no {what}", path.display())]
    Empty {
        /// The file.
        path: PathBuf,
        /// What it should list (`frame`, `pose`).
        what: &'static str,
    },
    /// A depth image is unreadable, too large, of the wrong kind or size.
    #[error("depth image {}: {message}", path.display())]
    Image {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A depth scale that is not a finite number > 0.
    #[error("depth scale must be finite and > 0 units per metre, got {0}")]
    Scale(f64),
}

/// One entry of `depth.txt`.
#[derive(Debug, Clone, PartialEq)]
pub struct TumFrame {
    /// Timestamp, seconds.
    pub stamp: f64,
    /// The depth PNG (the directory joined with the listed path).
    pub path: PathBuf,
}

/// The non-empty, non-comment lines of `path`, with their 1-based numbers,
/// split at whitespace.
fn lines(path: &Path) -> Result<Vec<(usize, Vec<String>)>, TumError> {
    let text = std::fs::read_to_string(path).map_err(|source| TumError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'))
        .map(|(i, l)| (i, l.split_whitespace().map(String::from).collect()))
        .collect())
}

fn number(s: &str, what: &str, path: &Path, line: usize) -> Result<f64, TumError> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(TumError::Line {
            path: path.to_path_buf(),
            line,
            message: format!("{what} {s:?} is not a finite number"),
        }),
    }
}

/// Reads `dir/depth.txt`: the frames in file order. Errors when it is
/// missing, a line is not `timestamp path`, or it lists no frame.
pub fn read_depth_list(dir: &Path) -> Result<Vec<TumFrame>, TumError> {
    let list = dir.join("depth.txt");
    let mut frames = Vec::new();
    for (line, f) in lines(&list)? {
        let [ts, path, ..] = f.as_slice() else {
            return Err(TumError::Line {
                path: list,
                line,
                message: "expected `timestamp path`".into(),
            });
        };
        frames.push(TumFrame {
            stamp: number(ts, "timestamp", &list, line)?,
            path: dir.join(path),
        });
    }
    if frames.is_empty() {
        return Err(TumError::Empty {
            path: list,
            what: "frame",
        });
    }
    Ok(frames)
}

/// Reads a `groundtruth.txt`: `(timestamp, camera-to-world pose)` sorted by
/// time. Errors when it is missing, a line is not `timestamp tx ty tz qx qy
/// qz qw` (finite numbers, a non-zero quaternion), or it lists no pose.
pub fn read_groundtruth(path: &Path) -> Result<Vec<(f64, Isometry3<f64>)>, TumError> {
    let mut out = Vec::new();
    for (line, f) in lines(path)? {
        if f.len() < 8 {
            return Err(TumError::Line {
                path: path.to_path_buf(),
                line,
                message: "expected `timestamp tx ty tz qx qy qz qw`".into(),
            });
        }
        let mut v = [0.0; 8];
        for (k, s) in f[..8].iter().enumerate() {
            v[k] = number(s, "number", path, line)?;
        }
        let q = Quaternion::new(v[7], v[4], v[5], v[6]);
        if q.norm() < 1e-9 {
            return Err(TumError::Line {
                path: path.to_path_buf(),
                line,
                message: "the quaternion (qx qy qz qw) is zero".into(),
            });
        }
        out.push((
            v[0],
            Isometry3::from_parts(
                Translation3::new(v[1], v[2], v[3]),
                UnitQuaternion::from_quaternion(q),
            ),
        ));
    }
    if out.is_empty() {
        return Err(TumError::Empty {
            path: path.to_path_buf(),
            what: "pose",
        });
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(out)
}

/// The pose of `poses` (sorted by time, as [`read_groundtruth`] returns
/// them) nearest in time to `t`, with its timestamp; `None` when empty.
pub fn nearest_pose(poses: &[(f64, Isometry3<f64>)], t: f64) -> Option<(f64, Isometry3<f64>)> {
    let i = poses.partition_point(|(s, _)| *s < t);
    [i.checked_sub(1), (i < poses.len()).then_some(i)]
        .into_iter()
        .flatten()
        .map(|k| poses[k])
        .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()))
}

/// Opens a depth PNG and checks its header: at most [`MAX_DEPTH_PIXELS`],
/// 16-bit grayscale, and `(width, height)` when `expect` gives one.
fn open_png(
    path: &Path,
    expect: Option<(usize, usize)>,
) -> Result<png::Reader<BufReader<File>>, TumError> {
    let bad = |message: String| TumError::Image {
        path: path.to_path_buf(),
        message,
    };
    let file = File::open(path).map_err(|source| TumError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let limits = png::Limits {
        bytes: 2 * MAX_DEPTH_PIXELS + (1 << 20),
    };
    let decoder = png::Decoder::new_with_limits(BufReader::new(file), limits);
    let reader = decoder.read_info().map_err(|e| bad(e.to_string()))?;
    let info = reader.info();
    let (w, h) = (info.width as usize, info.height as usize);
    if w.saturating_mul(h) > MAX_DEPTH_PIXELS {
        return Err(bad(format!(
            "{w}x{h} pixels exceed the limit of {MAX_DEPTH_PIXELS} (MAX_DEPTH_PIXELS)"
        )));
    }
    if info.color_type != png::ColorType::Grayscale || info.bit_depth != png::BitDepth::Sixteen {
        return Err(bad(format!(
            "expected a 16-bit grayscale PNG, got {:?} {:?}",
            info.bit_depth, info.color_type
        )));
    }
    if let Some((ew, eh)) = expect {
        if (w, h) != (ew, eh) {
            return Err(bad(format!(
                "{w}x{h} does not match the depth intrinsics' {ew}x{eh}"
            )));
        }
    }
    Ok(reader)
}

/// The size `(width, height)` of a depth PNG, from its header only (checked
/// as [`read_depth_png`] checks it).
pub fn depth_png_size(
    path: &Path,
    expect: Option<(usize, usize)>,
) -> Result<(usize, usize), TumError> {
    let r = open_png(path, expect)?;
    let info = r.info();
    Ok((info.width as usize, info.height as usize))
}

/// Reads a 16-bit depth PNG as metres (`depth_scale` units per metre,
/// [`TUM_DEPTH_SCALE`] in the TUM format; 0 stays 0, no return). `expect`
/// is the size the image must have, when known.
pub fn read_depth_png(
    path: &Path,
    depth_scale: f64,
    expect: Option<(usize, usize)>,
) -> Result<DepthImage, TumError> {
    if !(depth_scale.is_finite() && depth_scale > 0.0) {
        return Err(TumError::Scale(depth_scale));
    }
    let bad = |message: String| TumError::Image {
        path: path.to_path_buf(),
        message,
    };
    let mut reader = open_png(path, expect)?;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| bad("image too large".into()))?;
    let mut buf = vec![0u8; size];
    let frame = reader
        .next_frame(&mut buf)
        .map_err(|e| bad(e.to_string()))?;
    let (w, h) = (frame.width as usize, frame.height as usize);
    let data = buf[..frame.buffer_size()]
        .chunks_exact(2)
        .map(|c| (f64::from(u16::from_be_bytes([c[0], c[1]])) / depth_scale) as f32)
        .collect();
    DepthImage::from_vec(w, h, data).map_err(|e| bad(e.to_string()))
}

/// Replays the depth images of a TUM RGB-D directory in order, wrapping
/// around at the end (the frames' timestamps are not used: each capture
/// takes the next frame).
#[derive(Debug, Clone)]
pub struct TumDepthPlayback {
    frames: Vec<TumFrame>,
    next: usize,
    /// Intrinsics of the recorded camera (their size is the size every
    /// frame must have).
    pub intrinsics: CameraIntrinsics,
    /// Depth units per metre (default [`TUM_DEPTH_SCALE`]).
    pub depth_scale: f64,
}

impl TumDepthPlayback {
    /// Reads `dir/depth.txt` (see [`read_depth_list`]); the images are read
    /// when captured ([`TumDepthPlayback::check_frames`] checks them all).
    pub fn open(dir: impl AsRef<Path>, intrinsics: CameraIntrinsics) -> Result<Self, TumError> {
        Ok(Self {
            frames: read_depth_list(dir.as_ref())?,
            next: 0,
            intrinsics,
            depth_scale: TUM_DEPTH_SCALE,
        })
    }

    /// Number of frames listed.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// Whether no frame is listed (never true after `open`).
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// The frames listed, in order.
    pub fn frames(&self) -> &[TumFrame] {
        &self.frames
    }

    /// Checks every listed frame's PNG header (16-bit grayscale, at most
    /// [`MAX_DEPTH_PIXELS`], the intrinsics' size) without decoding the
    /// pixels; the first bad frame is named. The intrinsics are checked
    /// by the caller (they belong to the camera, not to the files).
    pub fn check_frames(&self) -> Result<(), TumError> {
        let size = (self.intrinsics.width, self.intrinsics.height);
        for f in &self.frames {
            depth_png_size(&f.path, Some(size))?;
        }
        Ok(())
    }

    /// The next frame (metres) and the intrinsics.
    pub fn next_frame(&mut self) -> Result<(DepthImage, CameraIntrinsics), TumError> {
        let k = self.next % self.frames.len().max(1);
        let Some(f) = self.frames.get(k) else {
            return Err(TumError::Empty {
                path: PathBuf::from("depth.txt"),
                what: "frame",
            });
        };
        let size = (self.intrinsics.width, self.intrinsics.height);
        let image = read_depth_png(&f.path, self.depth_scale, Some(size))?;
        self.next = (k + 1) % self.frames.len();
        Ok((image, self.intrinsics))
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn dir(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("nbv-sim-tum-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(d.join("depth")).unwrap();
        d
    }

    fn write_png(path: &Path, w: u32, h: u32, bits: png::BitDepth, px: impl Fn(u32, u32) -> u16) {
        let f = File::create(path).unwrap();
        let mut e = png::Encoder::new(std::io::BufWriter::new(f), w, h);
        e.set_color(png::ColorType::Grayscale);
        e.set_depth(bits);
        let mut wr = e.write_header().unwrap();
        let data: Vec<u8> = (0..h)
            .flat_map(|v| (0..w).map(move |u| (u, v)))
            .flat_map(|(u, v)| match bits {
                png::BitDepth::Sixteen => px(u, v).to_be_bytes().to_vec(),
                _ => vec![px(u, v) as u8],
            })
            .collect();
        wr.write_image_data(&data).unwrap();
    }

    #[test]
    fn depth_pngs_read_as_metres_in_pixel_order() {
        let d = dir("read");
        let p = d.join("depth/a.png");
        write_png(&p, 4, 3, png::BitDepth::Sixteen, |u, v| {
            (1000 * u + 10 * v + 1) as u16
        });
        let img = read_depth_png(&p, TUM_DEPTH_SCALE, Some((4, 3))).unwrap();
        assert_eq!((img.width, img.height), (4, 3));
        for v in 0..3 {
            for u in 0..4 {
                let want = (1000 * u + 10 * v + 1) as f64 / 5000.0;
                assert!((img.get(u, v).unwrap() as f64 - want).abs() < 1e-6);
            }
        }
        assert_eq!(depth_png_size(&p, None).unwrap(), (4, 3));
    }

    #[test]
    fn wrong_images_are_refused_naming_the_file() {
        let d = dir("wrong");
        let p = d.join("depth/8bit.png");
        write_png(&p, 4, 3, png::BitDepth::Eight, |_, _| 7);
        let e = read_depth_png(&p, TUM_DEPTH_SCALE, None).unwrap_err();
        assert!(
            e.to_string().contains("8bit.png") && e.to_string().contains("16-bit"),
            "{e}"
        );
        let q = d.join("depth/small.png");
        write_png(&q, 4, 3, png::BitDepth::Sixteen, |_, _| 7);
        let e = read_depth_png(&q, TUM_DEPTH_SCALE, Some((8, 6))).unwrap_err();
        assert!(e.to_string().contains("4x3 does not match"), "{e}");
        std::fs::write(d.join("depth/junk.png"), b"not a png").unwrap();
        assert!(matches!(
            read_depth_png(&d.join("depth/junk.png"), TUM_DEPTH_SCALE, None),
            Err(TumError::Image { .. })
        ));
        assert!(matches!(
            read_depth_png(&d.join("depth/missing.png"), TUM_DEPTH_SCALE, None),
            Err(TumError::Io { .. })
        ));
        assert!(matches!(
            read_depth_png(&q, f64::NAN, None),
            Err(TumError::Scale(_))
        ));
    }

    #[test]
    fn malformed_lists_name_the_line() {
        let d = dir("lists");
        assert!(matches!(
            read_depth_list(&d.join("none")),
            Err(TumError::Io { .. })
        ));
        std::fs::write(d.join("depth.txt"), "# comment\n\n").unwrap();
        assert!(matches!(read_depth_list(&d), Err(TumError::Empty { .. })));
        std::fs::write(
            d.join("depth.txt"),
            "# c\n1.0 depth/a.png\nabc depth/b.png\n",
        )
        .unwrap();
        let e = read_depth_list(&d).unwrap_err();
        assert!(
            e.to_string().contains("line 3") && e.to_string().contains("\"abc\""),
            "{e}"
        );
        std::fs::write(d.join("depth.txt"), "1.0\n").unwrap();
        assert!(read_depth_list(&d)
            .unwrap_err()
            .to_string()
            .contains("line 1: expected"));
        std::fs::write(d.join("depth.txt"), "2.5 depth/a.png\n1.5 depth/b.png\n").unwrap();
        let f = read_depth_list(&d).unwrap();
        assert_eq!(f.len(), 2);
        assert_eq!(
            (f[0].stamp, f[0].path.clone()),
            (2.5, d.join("depth/a.png"))
        );
        let gt = d.join("groundtruth.txt");
        std::fs::write(&gt, "1.0 0 0 0 0 0 0 1\n2.0 1 2\n").unwrap();
        assert!(read_groundtruth(&gt)
            .unwrap_err()
            .to_string()
            .contains("line 2"));
        std::fs::write(&gt, "1.0 0 0 0 0 0 0 0\n").unwrap();
        assert!(read_groundtruth(&gt)
            .unwrap_err()
            .to_string()
            .contains("zero"));
        std::fs::write(&gt, "1.0 0 0 0 0 0 0 1\n2.0 1 2 3 0 0 0 1 extra\n").unwrap();
        assert_eq!(read_groundtruth(&gt).unwrap().len(), 2);
    }

    #[test]
    fn poses_are_sorted_and_the_nearest_in_time_is_found() {
        let d = dir("gt");
        let gt = d.join("groundtruth.txt");
        // a rotation of 90 degrees about z: (qx qy qz qw) = (0 0 s s)
        let s = std::f64::consts::FRAC_1_SQRT_2;
        std::fs::write(
            &gt,
            format!("3.0 3 0 0 0 0 0 1\n1.0 1 0 0 0 0 {s} {s}\n2.0 2 0 0 0 0 0 1\n"),
        )
        .unwrap();
        let p = read_groundtruth(&gt).unwrap();
        assert_eq!(p.iter().map(|x| x.0).collect::<Vec<_>>(), [1.0, 2.0, 3.0]);
        let r = p[0].1 * nalgebra::Point3::new(1.0, 0.0, 0.0);
        assert!(
            (r - nalgebra::Point3::new(1.0, 1.0, 0.0)).norm() < 1e-12,
            "{r}"
        );
        assert_eq!(nearest_pose(&p, 1.4).unwrap().0, 1.0);
        assert_eq!(nearest_pose(&p, 1.6).unwrap().0, 2.0);
        assert_eq!(nearest_pose(&p, 9.0).unwrap().0, 3.0);
        assert_eq!(nearest_pose(&p, -9.0).unwrap().0, 1.0);
        assert!(nearest_pose(&[], 1.0).is_none());
    }

    #[test]
    fn playback_replays_in_order_and_wraps() {
        let d = dir("play");
        for (k, v) in [(0, 5000u16), (1, 10000)] {
            write_png(
                &d.join(format!("depth/{k}.png")),
                4,
                3,
                png::BitDepth::Sixteen,
                |_, _| v,
            );
        }
        std::fs::write(d.join("depth.txt"), "1 depth/0.png\n2 depth/1.png\n").unwrap();
        let intr = CameraIntrinsics::xtion().scaled(4, 3);
        let mut p = TumDepthPlayback::open(&d, intr).unwrap();
        p.check_frames().unwrap();
        let depths: Vec<f32> = (0..3)
            .map(|_| p.next_frame().unwrap().0.get(0, 0).unwrap())
            .collect();
        assert_eq!(depths, [1.0, 2.0, 1.0]);
        let mut wrong = TumDepthPlayback::open(&d, CameraIntrinsics::xtion().scaled(8, 6)).unwrap();
        assert!(wrong
            .check_frames()
            .unwrap_err()
            .to_string()
            .contains("0.png"));
        assert!(wrong.next_frame().is_err());
    }
}
