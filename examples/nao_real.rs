//! Algorithm 1 on a real NAO reached over NAOqi's qi protocol.
//!
//! ```text
//! cargo run --release --example nao_real -- --url tcp://NAO_IP:9559 --depth TUM_DIR \
//!     --poi X,Y,Z,R --bounds XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX [--start X,Y,THETA] [--out DIR] \
//!     [--voxel-size M] [--max-iterations N] [--timeout S] [--quiet] [--no-rest] \
//!     [--size WxH] [--fx F --fy F --cx C --cy C] [--depth-scale UNITS_PER_M] \
//!     [--user USER --token TOKEN] [--tls-ca FILE | --tls-accept-any] [--tls-server-name NAME] \
//!     [--record FILE.mcap]
//! ```
//!
//! (`--help` lists every option with its default.)
//!
//! The robot is driven by `nbv_nao::qi::NaoqiExecutor` (ALRobotPosture to
//! stand, ALMotion `angleInterpolation` for primitives, `setFootSteps` to
//! walk, `getRobotPosition` as odometry). Depth comes from a
//! `DepthSource`; this example plays back a TUM RGB-D directory
//! (`TumDepthPlayback`), the way to test the chain without a head-mounted
//! camera; its intrinsics are the Xtion's (640x480) unless `--size` (which
//! scales them) or `--fx/--fy/--cx/--cy` say otherwise. To plug in a live
//! camera, implement `DepthSource` for its driver (see the
//! `nbv_nao::qi::executor` module docs). NAOqi 2.8 and older (NAO V5, V6)
//! need no credentials on port 9559. NAOqi 2.9 serves TLS on 9503: build
//! with `--features tls` and pass `--url tcps://NAO_IP:9503 --user nao
//! --token PASSWORD` with `--tls-ca FILE` (a PEM file with the robot's
//! self-signed certificate or its CA) or `--tls-accept-any` (see the `qicli`
//! example).
//!
//! Safety: every setting is checked before anything is sent that moves the
//! robot (voxel size and bounds, the POI and the start pose inside the
//! bounds, the intrinsics, every depth frame's size, that ALMotion and
//! ALRobotPosture answer); the robot wakes up at the initial scan. On a
//! motion error the motion is stopped (`stopMove`); a fall, a lost connection
//! or a timeout ends the run (termination `robot_fault`). At the end the
//! robot crouches and rests (only rests after a fall) unless `--no-rest`.
//!
//! Prints the same progress (a bar per NBV, on stderr) and Table II-like
//! table (on stdout) as the `scenario` example, in one `proposed` column,
//! and writes `DIR/report.json` and `DIR/mesh.ply` on every exit of the run:
//! when the run ends with an error, `report.json` holds `{"error", "step",
//! "initial_scan", "iterations", "failures"}` (what was recorded until the
//! error) instead of the run report. Exit status: 0 when the run ended
//! normally, 1 on an error (bad option, unreachable robot, error mid-run),
//! 3 when the run ended on a fault of the robot, 2 for a command-line
//! syntax error.
//!
//! `--record FILE.mcap` (build with `--features record`) records the run
//! in MCAP with Foxglove's schemas, as `scenario --record` does (see
//! `nbv::record`): each depth frame with the commanded whole-body
//! configuration it was taken in (the link frames), the fused surface, the
//! 2D maps, the candidates, the footsteps sent, each iteration's record and
//! the termination. The file is created before the robot is contacted (a
//! path that cannot be written is refused with nothing sent) and closed on
//! every exit of the run.

#[path = "common/progress.rs"]
mod progress;

use clap::Parser;
use nalgebra::Point3;
use nbv::core::{
    Aabb, CameraIntrinsics, Event, ExecError, FeetPose, IterationRecord, Planner, PlannerConfig,
    PlannerError, PlannerObserver, Poi, RunReport,
};
use nbv::nao::qi::{
    ClientConfig, NaoqiConfig, NaoqiExecutor, QiError, Session, TlsVerification, TumDepthPlayback,
};
use nbv::nao::PrimitiveSet;
use nbv::report_table::{render_table, TableColumn};
use nbv::scenario::{load_robot, Method, ScenarioError};
use nbv::tap::{FrameTap, Tapped};
use nbv::tsdf::{TsdfConfig, TsdfError, TsdfVolume};
use nbv::views::{NbvViewGenerator, RayCastGain, ViewParams, ViewsError};
use progress::Progress;
use serde::Serialize;
use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `N` comma-separated finite numbers.
fn numbers<const N: usize>(arg: &str) -> Result<[f64; N], String> {
    let v: Result<Vec<f64>, _> = arg.split(',').map(|s| s.trim().parse::<f64>()).collect();
    match v {
        Ok(v) if v.len() == N && v.iter().all(|x| x.is_finite()) => {
            let mut out = [0.0; N];
            out.copy_from_slice(&v);
            Ok(out)
        }
        _ => Err(format!(
            "needs {N} comma-separated finite numbers, got '{arg}'"
        )),
    }
}

/// `WIDTHxHEIGHT`.
fn size(arg: &str) -> Result<(usize, usize), String> {
    let parse = |s: &str| s.trim().parse::<usize>().ok().filter(|v| *v > 0);
    match arg.split_once(['x', 'X']) {
        Some((w, h)) => match (parse(w), parse(h)) {
            (Some(w), Some(h)) => Ok((w, h)),
            _ => Err(format!("needs WIDTHxHEIGHT in pixels (> 0), got '{arg}'")),
        },
        None => Err(format!("needs WIDTHxHEIGHT, got '{arg}'")),
    }
}

#[derive(Parser, Debug)]
#[command(
    name = "nao_real",
    version,
    about = "Algorithm 1 on a real NAO over NAOqi (qi protocol)",
    args_override_self = true
)]
struct Args {
    /// NAOqi address: tcp://HOST:PORT (NAOqi <= 2.8: port 9559), or
    /// tcps://HOST:9503 for NAOqi 2.9 (feature `tls`).
    #[arg(long)]
    url: String,
    /// TUM RGB-D directory played back as the depth camera (`depth.txt`
    /// and 16-bit PNGs).
    #[arg(long, value_name = "TUM_DIR")]
    depth: PathBuf,
    /// Point of interest: centre and radius, metres (world frame).
    #[arg(long, value_name = "X,Y,Z,R", allow_hyphen_values = true, value_parser = numbers::<4>)]
    poi: [f64; 4],
    /// Bounds of the map, metres (world frame).
    #[arg(long, value_name = "XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX", allow_hyphen_values = true, value_parser = numbers::<6>)]
    bounds: [f64; 6],
    /// Where the robot stands at the start (feet pose x, y in metres, theta
    /// in radians, world frame); must lie inside the bounds.
    #[arg(long, value_name = "X,Y,THETA", default_value = "0,0,0", allow_hyphen_values = true, value_parser = numbers::<3>)]
    start: [f64; 3],
    /// Output directory of report.json and mesh.ply.
    #[arg(long, value_name = "DIR", default_value = "out/nao_real")]
    out: PathBuf,
    /// TSDF voxel size, metres.
    #[arg(
        long,
        value_name = "M",
        default_value_t = 0.011,
        allow_hyphen_values = true
    )]
    voxel_size: f64,
    /// Bound on the NBV iterations.
    #[arg(long, value_name = "N", default_value_t = PlannerConfig::default().max_iterations)]
    max_iterations: usize,
    /// EXPLORATION as the paper's listing: go on exploring until no
    /// EXPLORATION view reaches g_th, also once no TARGET view is left
    /// (`PlannerConfig::explore_only_for_target_views = false`).
    #[arg(long)]
    explore_all: bool,
    /// Timeout of one NAOqi call that is not a motion (motions get their
    /// duration plus a margin), seconds, > 0.
    #[arg(
        long,
        value_name = "S",
        default_value_t = 10.0,
        allow_hyphen_values = true
    )]
    timeout: f64,
    /// Depth image size; the Xtion's intrinsics are scaled to it unless
    /// --fx/--fy/--cx/--cy are given.
    #[arg(long, value_name = "WxH", default_value = "640x480", value_parser = size)]
    size: (usize, usize),
    /// Focal length along x, pixels (default: the Xtion's, scaled to --size).
    #[arg(long, allow_hyphen_values = true)]
    fx: Option<f64>,
    /// Focal length along y, pixels (default: the Xtion's, scaled).
    #[arg(long, allow_hyphen_values = true)]
    fy: Option<f64>,
    /// Principal point x, pixels (default: the Xtion's, scaled).
    #[arg(long, allow_hyphen_values = true)]
    cx: Option<f64>,
    /// Principal point y, pixels (default: the Xtion's, scaled).
    #[arg(long, allow_hyphen_values = true)]
    cy: Option<f64>,
    /// Depth units per metre of the PNGs (TUM: 5000).
    #[arg(
        long,
        value_name = "UNITS",
        default_value_t = 5000.0,
        allow_hyphen_values = true
    )]
    depth_scale: f64,
    /// No progress bars.
    #[arg(long)]
    quiet: bool,
    /// Leave the robot as it is at the end (default: crouch, then rest).
    #[arg(long)]
    no_rest: bool,
    /// NAOqi 2.9 user (with a tcps:// URL).
    #[arg(long)]
    user: Option<String>,
    /// NAOqi 2.9 token (the robot's password).
    #[arg(long)]
    token: Option<String>,
    /// With tcps://: trust the certificates of this PEM file.
    #[arg(long, value_name = "FILE", conflicts_with = "tls_accept_any")]
    tls_ca: Option<PathBuf>,
    /// With tcps://: accept any server certificate (trusted networks only).
    #[arg(long)]
    tls_accept_any: bool,
    /// With tcps://: the name the certificate must carry, when not the URL's host.
    #[arg(long, value_name = "NAME")]
    tls_server_name: Option<String>,
    /// Record the run in MCAP (Foxglove schemas) in this file. Needs
    /// `--features record`.
    #[arg(long, value_name = "FILE.mcap")]
    record: Option<PathBuf>,
}

/// Everything that ends `nao_real`, in a form a person can act on.
#[derive(Debug, thiserror::Error)]
enum Error {
    /// An option out of range.
    #[error("--{flag}: {reason}")]
    Flag {
        /// The option, without dashes.
        flag: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// The robot model or primitive library.
    #[error("robot model: {0}")]
    Robot(#[from] ScenarioError),
    /// Connecting to NAOqi.
    #[error("NAOqi: {0}")]
    Qi(#[from] QiError),
    /// Setting up the executor (the robot does not answer, a depth frame).
    #[error("robot: {0}")]
    Exec(#[from] ExecError),
    /// The view generator.
    #[error("views: {0}")]
    Views(#[from] ViewsError),
    /// The planner (set-up, or an error that ended the run).
    #[error("planner: {0}")]
    Planner(#[from] PlannerError),
    /// Writing the outputs.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// Writing the mesh.
    #[error("mesh: {0}")]
    Mesh(#[from] TsdfError),
    /// Serializing the report.
    #[error("report.json: {0}")]
    Json(#[from] serde_json::Error),
    /// The run ended on a fault of the robot (outputs written).
    #[error("the run ended on a fault of the robot: {0}")]
    Fault(String),
    /// The robot could not be set to its safe posture.
    #[error("safe posture at the end: {0}")]
    SafePosture(ExecError),
    /// Writing the run recording (`--record`).
    #[cfg(feature = "record")]
    #[error("{0}")]
    Record(#[from] nbv::record::RecordError),
}

/// What the progress observer saw, for a report when the run ends with an error.
#[derive(Default, Serialize)]
struct Recorded {
    initial_scan: Option<(usize, f64)>,
    iterations: Vec<IterationRecord>,
    failures: Vec<String>,
}

/// A shared observer of the planner's events (the run recording).
type ObserverCell<'a> = RefCell<dyn PlannerObserver + 'a>;

/// The progress display, recording what a partial report needs, and the
/// run recording's observer (`--record`).
struct Observer<'a> {
    progress: Progress,
    recorded: Recorded,
    also: Option<&'a ObserverCell<'a>>,
}

impl PlannerObserver for Observer<'_> {
    fn on_event(&mut self, event: &Event<'_>) {
        if let Some(o) = self.also {
            o.borrow_mut().on_event(event);
        }
        match event {
            Event::InitialScan {
                frames, robot_s, ..
            } => self.recorded.initial_scan = Some((*frames, *robot_s)),
            Event::IterationEnd { record } => self.recorded.iterations.push((*record).clone()),
            Event::ExecutionFailed { error } => self.recorded.failures.push(error.to_string()),
            _ => {}
        }
        self.progress.on_event(event);
    }
}

/// `report.json` of a run that ended with an error.
#[derive(Serialize)]
struct AbortedRun<'a> {
    error: String,
    step: Option<&'static str>,
    #[serde(flatten)]
    recorded: &'a Recorded,
}

fn bad(flag: &'static str, reason: impl Into<String>) -> Error {
    Error::Flag {
        flag,
        reason: reason.into(),
    }
}

fn intrinsics(a: &Args) -> Result<CameraIntrinsics, Error> {
    let (w, h) = a.size;
    let mut k = CameraIntrinsics::xtion().scaled(w, h);
    for (flag, v, field) in [
        ("fx", a.fx, &mut k.fx),
        ("fy", a.fy, &mut k.fy),
        ("cx", a.cx, &mut k.cx),
        ("cy", a.cy, &mut k.cy),
    ] {
        if let Some(v) = v {
            if !v.is_finite() {
                return Err(bad(flag, format!("must be finite, got {v}")));
            }
            *field = v;
        }
    }
    k.validate()
        .map_err(|e| bad("fx/--fy/--cx/--cy/--size", e.to_string()))?;
    Ok(k)
}

fn write_outputs(out: &Path, json: &str, map: &TsdfVolume) -> Result<(), Error> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| Error::Io { path, source }
    };
    std::fs::create_dir_all(out).map_err(io(out))?;
    let report = out.join("report.json");
    std::fs::write(&report, json).map_err(io(&report))?;
    map.mesh(None).write_ply(out.join("mesh.ply"))?;
    Ok(())
}

/// The empty map, the POI and the start pose the options give, each option
/// checked (before the robot is contacted).
fn checked_world(a: &Args) -> Result<(TsdfVolume, Poi, FeetPose), Error> {
    if !(a.timeout.is_finite() && a.timeout > 0.0 && a.timeout <= 1.0e6) {
        return Err(bad(
            "timeout",
            format!("must be a number of seconds in (0, 1e6], got {}", a.timeout),
        ));
    }
    if !(a.voxel_size.is_finite() && a.voxel_size > 0.0) {
        return Err(bad(
            "voxel-size",
            format!("must be finite and > 0 metres, got {}", a.voxel_size),
        ));
    }
    if !(a.depth_scale.is_finite() && a.depth_scale > 0.0) {
        return Err(bad(
            "depth-scale",
            format!("must be finite and > 0, got {}", a.depth_scale),
        ));
    }
    let b = a.bounds;
    let bounds = Aabb::new(Point3::new(b[0], b[1], b[2]), Point3::new(b[3], b[4], b[5]))
        .map_err(|e| bad("bounds", e.to_string()))?;
    let map = TsdfVolume::new(TsdfConfig::with_bounds(bounds, a.voxel_size, 3.0))
        .map_err(|e| bad("voxel-size", format!("with these --bounds: {e}")))?;
    let [px, py, pz, pr] = a.poi;
    let poi = Poi {
        center: Point3::new(px, py, pz),
        radius: pr,
    };
    if pr <= 0.0 {
        return Err(bad("poi", format!("radius must be > 0 m, got {pr}")));
    }
    if !bounds.contains(&poi.center) {
        return Err(bad(
            "poi",
            format!(
                "centre ({px}, {py}, {pz}) is outside the bounds {:?} .. {:?}",
                bounds.min, bounds.max
            ),
        ));
    }
    let [sx, sy, st] = a.start;
    if !(sx >= bounds.min.x && sx <= bounds.max.x && sy >= bounds.min.y && sy <= bounds.max.y) {
        return Err(bad(
            "start",
            format!(
                "({sx}, {sy}) is outside the bounds' x [{}, {}] and y [{}, {}]",
                bounds.min.x, bounds.max.x, bounds.min.y, bounds.max.y
            ),
        ));
    }
    let start = FeetPose::new(sx, sy, st);
    Ok((map, poi, start))
}

fn run(a: Args) -> Result<(), Error> {
    // Everything is checked before the robot is contacted.
    let (map, poi, start) = checked_world(&a)?;
    let intr = intrinsics(&a)?;
    let mut source =
        TumDepthPlayback::open(&a.depth, intr).map_err(|e| bad("depth", e.to_string()))?;
    source.depth_scale = a.depth_scale;
    source
        .check_frames()
        .map_err(|e| bad("depth", e.to_string()))?;
    let config = NaoqiConfig {
        safe_posture_at_end: !a.no_rest,
        ..NaoqiConfig::default()
    };
    config.validate()?;
    let (model, library) = load_robot()?;
    #[cfg(feature = "record")]
    let recorder = match &a.record {
        Some(path) => Some(RefCell::new(nbv::record::McapRecorder::create(
            path,
            model.clone(),
        )?)),
        None => None,
    };
    #[cfg(feature = "record")]
    let (tap, also) = match &recorder {
        Some(r) => (
            Some(r as &RefCell<dyn FrameTap>),
            Some(r as &RefCell<dyn PlannerObserver>),
        ),
        None => (None, None),
    };
    #[cfg(not(feature = "record"))]
    let (tap, also): (Option<&RefCell<dyn FrameTap>>, Option<&ObserverCell>) =
        match &a.record {
            Some(_) => return Err(bad(
                "record",
                "needs the `record` feature: cargo run --release --features record --example nao_real -- ...",
            )),
            None => (None, None),
        };
    let target_views = library.views(PrimitiveSet::Full);
    let exploration_views = library.views(PrimitiveSet::Exploration);
    let (target_primitives, exploration_primitives) = (target_views.len(), exploration_views.len());
    let generator = NbvViewGenerator::new(target_views, exploration_views, ViewParams::default())?;
    let planner_config = PlannerConfig {
        max_iterations: a.max_iterations,
        explore_only_for_target_views: !a.explore_all,
        ..PlannerConfig::default()
    };
    planner_config.validate()?;

    // The robot: connected and checked; nothing moves until the initial scan.
    let client = ClientConfig {
        call_timeout_s: a.timeout,
        user: a.user,
        token: a.token,
        tls: match (a.tls_ca, a.tls_accept_any) {
            (Some(file), _) => TlsVerification::TrustPem(file),
            (None, true) => TlsVerification::AcceptAny,
            (None, false) => TlsVerification::WebPkiRoots,
        },
        tls_server_name: a.tls_server_name,
        ..ClientConfig::default()
    };
    let session = Session::connect(&a.url, client)?;
    let robot = Tapped::new(
        NaoqiExecutor::new(&session, model, library, source, config, start)?,
        tap,
    );
    // the proposed method: whole-body primitives for TARGET views, the
    // exploration set for EXPLORATION views (as `scenario --method proposed`)
    let mut planner = Planner::new(
        map,
        generator,
        RayCastGain::default(),
        robot,
        poi,
        planner_config,
    )?;
    let method = Method::Proposed;
    let mut observer = Observer {
        progress: Progress {
            bar: None,
            quiet: a.quiet,
            label: method.name().into(),
        },
        recorded: Recorded::default(),
        also,
    };
    let result = planner.run(&mut observer);
    // Outputs on every exit of the run, then the safe posture.
    let json = match &result {
        Ok(report) => serde_json::to_string_pretty(report)?,
        Err(e) => serde_json::to_string_pretty(&AbortedRun {
            error: e.to_string(),
            step: match e {
                PlannerError::Executor { step, .. } => Some(step),
                _ => None,
            },
            recorded: &observer.recorded,
        })?,
    };
    let written = write_outputs(&a.out, &json, planner.map());
    let rested = planner.executor_mut().inner_mut().finish();
    #[cfg(feature = "record")]
    let recorded = {
        let mesh = recorder.as_ref().map(|_| planner.map().mesh(None));
        // the planner and the observer hold the recorder: done with both
        drop((planner, observer));
        recorder.zip(mesh).map(|(r, mesh)| {
            let mut r = r.into_inner();
            r.mesh(&mesh);
            r.finish()
        })
    };
    // when the run itself failed, these are printed and the run's error returned
    #[cfg(feature = "record")]
    let recorded = match recorded {
        Some(Ok(counts)) => {
            if !a.quiet {
                let total: usize = counts.values().sum();
                eprintln!("recorded {total} messages");
            }
            Ok(())
        }
        Some(Err(e)) => Err(Error::from(e)),
        None => Ok(()),
    };
    #[cfg(not(feature = "record"))]
    let recorded: Result<(), Error> = Ok(());
    let ends = RunEnds {
        written,
        rested,
        recorded,
    };
    conclude(
        &a.out,
        result,
        ends,
        method,
        (target_primitives, exploration_primitives),
    )
}

/// How the steps after the run went: the outputs written, the safe posture
/// taken, the recording finished (`Ok` without `--record`).
struct RunEnds {
    written: Result<(), Error>,
    rested: Result<(), ExecError>,
    recorded: Result<(), Error>,
}

/// Prints the table of a finished run and turns the run's end into the
/// exit: the run's own error first (the other steps' errors printed), then
/// a robot fault, then the outputs, the safe posture and the recording.
fn conclude(
    out: &Path,
    result: Result<RunReport, PlannerError>,
    ends: RunEnds,
    method: Method,
    (target_primitives, exploration_primitives): (usize, usize),
) -> Result<(), Error> {
    let RunEnds {
        written,
        rested,
        recorded,
    } = ends;
    let also = || {
        if let Err(e) = &written {
            eprintln!("nao_real: {e}");
        }
        if let Err(e) = &recorded {
            eprintln!("nao_real: {e}");
        }
        if let Err(e) = &rested {
            eprintln!("nao_real: safe posture at the end: {e}");
        }
    };
    let report = match result {
        Ok(r) => r,
        // a fault during the initial scan: the run ended on it, too
        Err(PlannerError::Executor {
            source: ExecError::Stopped(cause),
            ..
        }) => {
            also();
            return Err(Error::Fault(format!("the robot was stopped: {cause}")));
        }
        Err(e) => {
            also();
            return Err(e.into());
        }
    };
    print!(
        "{}",
        render_table(&[TableColumn {
            label: method.name(),
            report: &report,
            target_primitives,
            exploration_primitives,
        }])
    );
    if let nbv::core::Termination::RobotFault { error, .. } = &report.termination {
        also();
        return Err(Error::Fault(error.clone()));
    }
    written?;
    rested.map_err(Error::SafePosture)?;
    recorded?;
    eprintln!(
        "{} iterations; report and mesh in {}",
        report.iterations.len(),
        out.display()
    );
    Ok(())
}

fn main() -> ExitCode {
    let args = Args::parse();
    let out = args.out.clone();
    match run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e @ Error::Fault(_)) => {
            eprintln!("nao_real: {e} (report and mesh in {})", out.display());
            ExitCode::from(3)
        }
        Err(e) => {
            eprintln!("nao_real: {e}");
            ExitCode::FAILURE
        }
    }
}
