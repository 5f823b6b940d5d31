//! Algorithm 1 on a real NAO reached over NAOqi's qi protocol.
//!
//! ```text
//! cargo run --release --example nao_real -- --url tcp://NAO_IP:9559 --depth TUM_DIR \
//!     --poi X,Y,Z,R --bounds XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX [--start X,Y,THETA] [--out DIR]
//! ```
//!
//! The robot is driven by `nbv_nao::qi::NaoqiExecutor` (ALRobotPosture to
//! stand, ALMotion `angleInterpolation` for primitives, `setFootSteps` to
//! walk, `getRobotPosition` as odometry). Depth comes from a
//! `DepthSource`; this example plays back a TUM RGB-D directory
//! (`TumDepthPlayback`), the way to test the chain without a head-mounted
//! camera. To plug in a live camera, implement `DepthSource` for its driver
//! (see the `nbv_nao::qi::executor` module docs). NAOqi 2.8 and older (NAO V5,
//! V6) need no credentials on port 9559; TLS (NAOqi 2.9) is not implemented yet.
//!
//! Prints one line per NBV and writes `DIR/report.json` and `DIR/mesh.ply`.

use nalgebra::Point3;
use nbv::core::{Aabb, CameraIntrinsics, Event, FeetPose, Planner, PlannerConfig, Poi};
use nbv::nao::qi::{ClientConfig, NaoqiConfig, NaoqiExecutor, Session, TumDepthPlayback};
use nbv::nao::PrimitiveSet;
use nbv::scenario::load_robot;
use nbv::tsdf::{TsdfConfig, TsdfVolume};
use nbv::views::{NbvViewGenerator, RayCastGain, ViewParams};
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
    let session = Session::connect(&url, ClientConfig::default())?;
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
    let generator = NbvViewGenerator::new(
        library.views(PrimitiveSet::Full),
        library.views(PrimitiveSet::Exploration),
        ViewParams::default(),
    )?;
    let mut planner = Planner::new(
        map,
        generator,
        RayCastGain::default(),
        robot,
        poi,
        PlannerConfig::default(),
    )?;
    let mut progress = |e: &Event<'_>| match e {
        Event::InitialScan {
            frames, robot_s, ..
        } => eprintln!("initial scan: {frames} frames, {robot_s:.1} s"),
        Event::IterationEnd { record } => eprintln!(
            "NBV {} ({}): {} generated, {} kept, best gain {:.0}, {:?}, {} unknown POI voxels",
            record.index + 1,
            record.behavior,
            record.generated,
            record.filtered,
            record.best_gain.unwrap_or(0.0),
            record.outcome,
            record.unknown_poi_voxels
        ),
        Event::Terminated { termination } => eprintln!("terminated: {termination:?}"),
        _ => {}
    };
    let report = planner.run(&mut progress)?;
    std::fs::create_dir_all(&out)?;
    std::fs::write(
        out.join("report.json"),
        serde_json::to_string_pretty(&report)?,
    )?;
    planner.map().mesh(None).write_ply(out.join("mesh.ply"))?;
    println!(
        "{} iterations; report and mesh in {}",
        report.iterations.len(),
        out.display()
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
