//! Fuses a recorded depth sequence in the TUM RGB-D layout into a TSDF
//! volume (`nbv-tsdf`, M3D of the paper) and writes the mesh and a summary.
//!
//! ```text
//! cargo run --release --example fuse -- DIR --voxel-size 0.011 --out OUTDIR \
//!     [--trunc VOXELS] [--bounds xmin,ymin,zmin,xmax,ymax,zmax] \
//!     [--fx F --fy F --cx C --cy C] [--min-range M] [--max-range M] \
//!     [--max-frames N] [--band] [--render] [--octomap FILE.bt]
//! ```
//!
//! DIR holds `depth.txt` (`timestamp filename` per line, `#` comments),
//! 16-bit depth PNGs scaled by 5000 (1 unit = 0.2 mm), and `groundtruth.txt`
//! (`timestamp tx ty tz qx qy qz qw`, camera-to-world poses of the optical
//! frame). Each depth image takes the ground-truth pose with the nearest
//! timestamp (within `--max-dt`, default 0.02 s; frames without one are
//! skipped). Intrinsics default to the ASUS Xtion's (fx = fy = 570.3422,
//! principal point at the image centre). Without `--bounds` the volume is
//! the box around every measured point plus a 0.1 m margin.
//!
//! Writes `OUTDIR/mesh.ply` (binary PLY) and `OUTDIR/summary.json` with
//! `frames`, `ms_per_frame_median` (integration only), `observed_voxels`,
//! `occupied_voxels`, `memory_bytes` and more. `--band` integrates only the
//! near-surface band (no free-space carving); `--render` also times depth
//! rendering of the fused surface from every frame's pose
//! (`ms_per_render_median`). `--octomap FILE.bt` also exports the fused map
//! as an OctoMap binary tree (occupied and free voxels, unknown left out).

use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};
use nbv::core::nalgebra::{Isometry3, Point3};
use nbv::core::{Aabb, CameraIntrinsics, DepthFrame, DepthImage, Fusion, VolumeMap};
use nbv::sim::tum;
use nbv::tsdf::{TsdfConfig, TsdfVolume};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Parser, Debug)]
#[command(version, about = "Fuse a TUM RGB-D depth sequence into a TSDF volume")]
struct Args {
    /// Dataset directory (TUM RGB-D layout).
    dir: PathBuf,
    /// Voxel edge, metres.
    #[arg(long, default_value_t = 0.011, allow_negative_numbers = true)]
    voxel_size: f64,
    /// Output directory (created).
    #[arg(long)]
    out: PathBuf,
    /// Truncation distance in voxels.
    #[arg(long, default_value_t = 3.0, allow_negative_numbers = true)]
    trunc: f64,
    /// Volume bounds `xmin,ymin,zmin,xmax,ymax,zmax`, metres.
    #[arg(long, allow_hyphen_values = true)]
    bounds: Option<String>,
    /// Focal length x, pixels.
    #[arg(long, default_value_t = 570.3422, allow_negative_numbers = true)]
    fx: f64,
    /// Focal length y, pixels.
    #[arg(long, default_value_t = 570.3422, allow_negative_numbers = true)]
    fy: f64,
    /// Principal point x, pixels (default: image centre).
    #[arg(long, allow_negative_numbers = true)]
    cx: Option<f64>,
    /// Principal point y, pixels (default: image centre).
    #[arg(long, allow_negative_numbers = true)]
    cy: Option<f64>,
    /// Closest valid depth, metres.
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    min_range: f64,
    /// Farthest valid depth, metres.
    #[arg(long, default_value_t = 3.5, allow_negative_numbers = true)]
    max_range: f64,
    /// Largest timestamp difference for the pose association, seconds.
    #[arg(long, default_value_t = 0.02, allow_negative_numbers = true)]
    max_dt: f64,
    /// Fuse at most this many frames.
    #[arg(long)]
    max_frames: Option<usize>,
    /// Near-surface band only (no free-space carving).
    #[arg(long)]
    band: bool,
    /// Also time depth rendering from every frame's pose.
    #[arg(long)]
    render: bool,
    /// Also export the fused map as an OctoMap binary tree (`.bt`) to this
    /// file: occupied and free voxels at the voxel size, unknown left out.
    #[arg(long)]
    octomap: Option<PathBuf>,
}

/// Everything that ends `fuse`, in Display form naming the file, line or frame.
#[derive(Debug, thiserror::Error)]
enum Error {
    /// A message that already names its file, line or option.
    #[error("{0}")]
    Msg(String),
    /// A TUM file (depth list, poses, depth PNG) that cannot be read.
    #[error(transparent)]
    Tum(#[from] tum::TumError),
    /// Bad intrinsics, bounds or image data.
    #[error("{0}")]
    Core(#[from] nbv::core::CoreError),
    /// The TSDF volume (options out of range, writing the mesh).
    #[error("map: {0}")]
    Tsdf(#[from] nbv::tsdf::TsdfError),
    /// A frame the map refused.
    #[error("frame {index} ({}): {source}", path.display())]
    Frame {
        /// 0-based index among the associated frames.
        index: usize,
        /// Its depth image.
        path: PathBuf,
        /// Why.
        source: nbv::core::MapError,
    },
    /// Writing an output.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// Serializing the summary.
    #[error("summary.json: {0}")]
    Json(#[from] serde_json::Error),
    /// The progress bar template.
    #[error("progress bar: {0}")]
    Style(#[from] indicatif::style::TemplateError),
}

impl From<String> for Error {
    fn from(s: String) -> Self {
        Error::Msg(s)
    }
}

impl From<&str> for Error {
    fn from(s: &str) -> Self {
        Error::Msg(s.to_string())
    }
}

/// A 16-bit depth PNG in the TUM scale (5000 units per metre), as metres.
fn read_depth_png(path: &Path) -> Result<DepthImage, Error> {
    Ok(tum::read_depth_png(path, tum::TUM_DEPTH_SCALE, None)?)
}

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fuse: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// A depth frame with the ground-truth pose nearest its stamp: stamp,
/// seconds, the PNG's path, and the camera pose.
type PosedFrame = (f64, PathBuf, Isometry3<f64>);

/// The depth frames with a pose within `--max-dt`, at most `--max-frames`,
/// and the count of frames without one.
fn posed_frames(args: &Args) -> Result<(Vec<PosedFrame>, usize), Error> {
    let depth_list = tum::read_depth_list(&args.dir)?;
    let gt = tum::read_groundtruth(&args.dir.join("groundtruth.txt"))?;
    let mut frames: Vec<PosedFrame> = Vec::new();
    let mut unmatched = 0usize;
    for f in depth_list {
        match tum::nearest_pose(&gt, f.stamp) {
            Some((s, pose)) if (s - f.stamp).abs() <= args.max_dt => {
                frames.push((f.stamp, f.path, pose))
            }
            _ => unmatched += 1,
        }
    }
    if let Some(m) = args.max_frames {
        frames.truncate(m);
    }
    if frames.is_empty() {
        return Err(format!("no depth frame has a pose within {} s", args.max_dt).into());
    }
    Ok((frames, unmatched))
}

/// The map bounds: `--bounds`, or the box around every measured point
/// (every 4th pixel in each direction) and camera position plus 0.1 m.
fn map_bounds(
    args: &Args,
    frames: &[PosedFrame],
    intr: &CameraIntrinsics,
    bar_style: &ProgressStyle,
) -> Result<Aabb, Error> {
    let bounds = match &args.bounds {
        Some(s) => {
            let b: Vec<f64> = s
                .split(',')
                .map(|x| x.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|e| format!("--bounds {s:?}: {e}"))?;
            if b.len() != 6 {
                return Err(format!(
                    "--bounds needs 6 numbers xmin,ymin,zmin,xmax,ymax,zmax, got {}",
                    b.len()
                )
                .into());
            }
            Aabb::new(Point3::new(b[0], b[1], b[2]), Point3::new(b[3], b[4], b[5]))?
        }
        None => {
            let bar = ProgressBar::new(frames.len() as u64).with_style(bar_style.clone());
            bar.set_message("bounds");
            let mut lo = Point3::new(f64::INFINITY, f64::INFINITY, f64::INFINITY);
            let mut hi = -lo;
            for (_, path, pose) in frames {
                let img = read_depth_png(path)?;
                for v in (0..img.height).step_by(4) {
                    for u in (0..img.width).step_by(4) {
                        if let Some(d) = img.get(u, v) {
                            let d = d as f64;
                            if d < intr.min_range || d > intr.max_range {
                                continue;
                            }
                            let p = pose * Point3::from(intr.pixel_ray(u, v) * d);
                            lo = lo.inf(&p);
                            hi = hi.sup(&p);
                        }
                    }
                }
                lo = lo.inf(&Point3::from(pose.translation.vector));
                hi = hi.sup(&Point3::from(pose.translation.vector));
                bar.inc(1);
            }
            bar.finish_and_clear();
            if !lo.x.is_finite() {
                return Err("no frame has a valid depth pixel".into());
            }
            let m = nbv::core::nalgebra::Vector3::repeat(0.1);
            Aabb::new(lo - m, hi + m)?
        }
    };
    Ok(bounds)
}

/// The fused map, each frame's integration time (ms) and the valid pixels.
fn fuse(
    args: &Args,
    frames: &[PosedFrame],
    intr: CameraIntrinsics,
    bounds: Aabb,
    bar_style: ProgressStyle,
) -> Result<(TsdfVolume, Vec<f64>, usize), Error> {
    let mut cfg = TsdfConfig::with_bounds(bounds, args.voxel_size, args.trunc);
    cfg.carve_free_space = !args.band;
    let mut map = TsdfVolume::new(cfg)?;
    let bar = ProgressBar::new(frames.len() as u64).with_style(bar_style);
    bar.set_message("fusing");
    let mut times = Vec::with_capacity(frames.len());
    let mut valid_pixels = 0usize;
    for (index, (t, path, pose)) in frames.iter().enumerate() {
        let image = read_depth_png(path)?;
        if (image.width, image.height) != (intr.width, intr.height) {
            return Err(format!(
                "frame {index} ({}): {}x{} pixels, the first frame (and the intrinsics) {}x{}",
                path.display(),
                image.width,
                image.height,
                intr.width,
                intr.height
            )
            .into());
        }
        let frame = DepthFrame {
            image,
            intrinsics: intr,
            pose: *pose,
            stamp: *t,
        };
        let start = Instant::now();
        let st = map.integrate(&frame).map_err(|source| Error::Frame {
            index,
            path: path.clone(),
            source,
        })?;
        times.push(start.elapsed().as_secs_f64() * 1e3);
        valid_pixels += st.valid_pixels;
        bar.inc(1);
    }
    bar.finish_and_clear();
    Ok((map, times, valid_pixels))
}

fn run() -> Result<(), Error> {
    let args = Args::parse();
    let (frames, unmatched) = posed_frames(&args)?;
    let first = read_depth_png(&frames[0].1)?;
    let intr = CameraIntrinsics {
        width: first.width,
        height: first.height,
        fx: args.fx,
        fy: args.fy,
        cx: args.cx.unwrap_or((first.width as f64 - 1.0) / 2.0),
        cy: args.cy.unwrap_or((first.height as f64 - 1.0) / 2.0),
        min_range: args.min_range,
        max_range: args.max_range,
    };
    intr.validate()?;

    let bar_style = ProgressStyle::with_template(
        "{msg:>10} [{bar:40}] {pos}/{len} frames ({elapsed}, eta {eta})",
    )?
    .progress_chars("=> ");

    let bounds = map_bounds(&args, &frames, &intr, &bar_style)?;
    let (map, mut times, valid_pixels) = fuse(&args, &frames, intr, bounds, bar_style)?;
    let total_ms: f64 = times.iter().sum();

    let mut render_times = Vec::new();
    if args.render {
        for (_, _, pose) in &frames {
            let start = Instant::now();
            let img = map.render_depth(pose, &intr);
            render_times.push(start.elapsed().as_secs_f64() * 1e3);
            std::hint::black_box(img);
        }
    }

    std::fs::create_dir_all(&args.out).map_err(|source| Error::Io {
        path: args.out.clone(),
        source,
    })?;
    let start = Instant::now();
    let mesh = map.mesh(None);
    let mesh_ms = start.elapsed().as_secs_f64() * 1e3;
    mesh.write_ply(args.out.join("mesh.ply"))?;
    if let Some(bt) = &args.octomap {
        let e = map.write_octomap(bt)?;
        eprintln!(
            "wrote {}: {} occupied and {} free voxels in {} OctoMap nodes",
            bt.display(),
            e.occupied_voxels,
            e.free_voxels,
            e.nodes
        );
    }
    let b = map.bounds();
    let summary = serde_json::json!({
        "frames": frames.len(),
        "frames_without_pose": unmatched,
        "ms_per_frame_median": median(&mut times),
        "ms_total_integration": total_ms,
        "ms_per_render_median": if args.render { serde_json::json!(median(&mut render_times)) } else { serde_json::Value::Null },
        "ms_mesh": mesh_ms,
        "valid_pixels": valid_pixels,
        "observed_voxels": map.observed_voxels(),
        "occupied_voxels": map.occupied_voxels(),
        "allocated_blocks": map.allocated_blocks(),
        "memory_bytes": map.memory_bytes(),
        "mesh_vertices": mesh.vertices.len(),
        "mesh_triangles": mesh.triangles.len(),
        "voxel_size": args.voxel_size,
        "truncation": map.config().truncation,
        "carve_free_space": !args.band,
        "threads": rayon::current_num_threads(),
        "bounds": [b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z],
        "dims": map.dims(),
    });
    let summary_path = args.out.join("summary.json");
    std::fs::write(&summary_path, serde_json::to_string_pretty(&summary)?).map_err(|source| {
        Error::Io {
            path: summary_path.clone(),
            source,
        }
    })?;
    println!("{}", serde_json::to_string_pretty(&summary)?);
    Ok(())
}
