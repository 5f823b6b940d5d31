//! Algorithm 1 on a real NAO reached over NAOqi's qi protocol.
//!
//! ```text
//! cargo run --release --example nao_real -- --url tcp://NAO_IP:9559 --depth TUM_DIR \
//!     --poi X,Y,Z,R --bounds XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX [--start X,Y,THETA] [--out DIR] \
//!     [--voxel-size M] [--max-iterations N] [--quiet] \
//!     [--user USER --token TOKEN] [--tls-ca FILE | --tls-accept-any] [--tls-server-name NAME]
//! ```
//!
//! The robot is driven by `nbv_nao::qi::NaoqiExecutor` (ALRobotPosture to
//! stand, ALMotion `angleInterpolation` for primitives, `setFootSteps` to
//! walk, `getRobotPosition` as odometry). Depth comes from a
//! `DepthSource`; this example plays back a TUM RGB-D directory
//! (`TumDepthPlayback`), the way to test the chain without a head-mounted
//! camera. To plug in a live camera, implement `DepthSource` for its driver
//! (see the `nbv_nao::qi::executor` module docs). NAOqi 2.8 and older (NAO V5,
//! V6) need no credentials on port 9559. NAOqi 2.9 serves TLS on 9503: build
//! with `--features tls` and pass `--url tcps://NAO_IP:9503 --user nao --token
//! PASSWORD` with `--tls-ca FILE` (a PEM file with the robot's self-signed
//! certificate or its CA) or `--tls-accept-any` (see the `qicli` example).
//!
//! Prints the same progress (a bar per NBV, on stderr) and Table II-like
//! table (on stdout) as the `scenario` example, in one `proposed` column,
//! and writes `DIR/report.json` and `DIR/mesh.ply`. `--max-iterations N`
//! bounds the run, `--quiet` drops the progress bars.

#[path = "common/progress.rs"]
mod progress;

use nalgebra::Point3;
use nbv::core::{Aabb, CameraIntrinsics, FeetPose, Planner, PlannerConfig, Poi};
use nbv::nao::qi::{
    ClientConfig, NaoqiConfig, NaoqiExecutor, Session, TlsVerification, TumDepthPlayback,
};
use nbv::nao::PrimitiveSet;
use nbv::report_table::{render_table, TableColumn};
use nbv::scenario::{load_robot, Method};
use nbv::tsdf::{TsdfConfig, TsdfVolume};
use nbv::views::{NbvViewGenerator, RayCastGain, ViewParams};
use progress::Progress;
use std::path::PathBuf;
use std::process::ExitCode;

fn numbers(arg: &str, what: &str, n: usize) -> Result<Vec<f64>, String> {
    let v: Result<Vec<f64>, _> = arg.split(',').map(|s| s.trim().parse::<f64>()).collect();
    match v {
        Ok(v) if v.len() == n && v.iter().all(|x| x.is_finite()) => Ok(v),
        _ => Err(format!(
            "{what} needs {n} comma-separated finite numbers, got '{arg}'"
        )),
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let (mut url, mut depth, mut poi, mut bounds) = (None, None, None, None);
    let mut start = FeetPose::default();
    let mut out = PathBuf::from("out/nao_real");
    let mut voxel = 0.011;
    let mut planner_config = PlannerConfig::default();
    let mut quiet = false;
    let mut client = ClientConfig::default();
    while let Some(a) = args.next() {
        let mut val = || args.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--url" => url = Some(val()?),
            "--depth" => depth = Some(PathBuf::from(val()?)),
            "--poi" => poi = Some(numbers(&val()?, "--poi", 4)?),
            "--bounds" => bounds = Some(numbers(&val()?, "--bounds", 6)?),
            "--start" => {
                let v = numbers(&val()?, "--start", 3)?;
                start = FeetPose::new(v[0], v[1], v[2]);
            }
            "--out" => out = PathBuf::from(val()?),
            "--voxel-size" => voxel = numbers(&val()?, "--voxel-size", 1)?[0],
            "--max-iterations" => {
                let v = val()?;
                planner_config.max_iterations = v.parse().map_err(|_| {
                    format!("--max-iterations needs a non-negative integer, got '{v}'")
                })?;
            }
            "--quiet" => quiet = true,
            "--user" => client.user = Some(val()?),
            "--token" => client.token = Some(val()?),
            "--tls-ca" => client.tls = TlsVerification::TrustPem(PathBuf::from(val()?)),
            "--tls-accept-any" => client.tls = TlsVerification::AcceptAny,
            "--tls-server-name" => client.tls_server_name = Some(val()?),
            other => return Err(format!("unknown argument '{other}'").into()),
        }
    }
    let url = url.ok_or("--url tcp://HOST:PORT is required")?;
    let depth = depth.ok_or("--depth TUM_DIR is required")?;
    let p = poi.ok_or("--poi X,Y,Z,R is required")?;
    let b = bounds.ok_or("--bounds XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX is required")?;
    let poi = Poi {
        center: Point3::new(p[0], p[1], p[2]),
        radius: p[3],
    };
    let bounds = Aabb::new(Point3::new(b[0], b[1], b[2]), Point3::new(b[3], b[4], b[5]))?;

    let (model, library) = load_robot()?;
    let session = Session::connect(&url, client)?;
    let source = TumDepthPlayback::open(&depth, CameraIntrinsics::xtion())?;
    let robot = NaoqiExecutor::new(
        &session,
        model,
        library.clone(),
        source,
        NaoqiConfig::default(),
        start,
    )?;
    let map = TsdfVolume::new(TsdfConfig::with_bounds(bounds, voxel, 3.0))?;
    // the proposed method: whole-body primitives for TARGET views, the
    // exploration set for EXPLORATION views (as `scenario --method proposed`)
    let target_views = library.views(PrimitiveSet::Full);
    let exploration_views = library.views(PrimitiveSet::Exploration);
    let (target_primitives, exploration_primitives) = (target_views.len(), exploration_views.len());
    let generator = NbvViewGenerator::new(target_views, exploration_views, ViewParams::default())?;
    let mut planner = Planner::new(
        map,
        generator,
        RayCastGain::default(),
        robot,
        poi,
        planner_config,
    )?;
    let method = Method::Proposed;
    let mut progress = Progress {
        bar: None,
        quiet,
        label: method.name().into(),
    };
    let report = planner.run(&mut progress)?;
    std::fs::create_dir_all(&out)?;
    std::fs::write(
        out.join("report.json"),
        serde_json::to_string_pretty(&report)?,
    )?;
    planner.map().mesh(None).write_ply(out.join("mesh.ply"))?;
    eprintln!(
        "{} iterations; report and mesh in {}",
        report.iterations.len(),
        out.display()
    );
    print!(
        "{}",
        render_table(&[TableColumn {
            label: method.name(),
            report: &report,
            target_primitives,
            exploration_primitives,
        }])
    );
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("nao_real: {e}");
            ExitCode::FAILURE
        }
    }
}
