//! `kin_dump URDF OUT_PREFIX [N] [SEED]`: forward kinematics, Jacobians and
//! centre of mass of `N` (default 500) random configurations, for the
//! cross-check against Pinocchio (`tests/pinocchio/check.py`).
//!
//! Writes `OUT_PREFIX.json` (the layout: dof, joint names, link names,
//! mimic table, sample count) and `OUT_PREFIX.bin`: little-endian f64, per
//! sample `q` (dof), then per link the translation (3), the quaternion
//! `x y z w` (4) and the 6 x dof Jacobian (row-major, linear rows first, root
//! frame, at the link origin), then the CoM (3) and its 3 x dof Jacobian.
//! Random joints are uniform in their (effective) limits, continuous joints in
//! [-pi, pi]; the seed makes the run reproducible.

use nalgebra::DMatrix;
use nbv_kin::{JointKind, KinWorkspace, RobotModel};
use rand::{Rng, SeedableRng};
use std::io::Write;
use std::process::ExitCode;

fn run(args: &[String]) -> Result<(), String> {
    let urdf = std::fs::read_to_string(&args[1]).map_err(|e| format!("{}: {e}", args[1]))?;
    let prefix = &args[2];
    let n: usize = args.get(3).map(|s| s.parse().unwrap_or(500)).unwrap_or(500);
    let seed: u64 = args.get(4).map(|s| s.parse().unwrap_or(1)).unwrap_or(1);
    let model = RobotModel::from_urdf_str(&urdf).map_err(|e| e.to_string())?;
    let mimics: Vec<_> = model
        .joints()
        .iter()
        .filter_map(|j| {
            let c = j.coordinate?;
            (model.joint_index(&j.name).is_none()).then(|| {
                serde_json::json!({"joint": j.name, "source": model.joint_names()[c.index],
                                   "multiplier": c.multiplier, "offset": c.offset})
            })
        })
        .collect();
    let kinds: Vec<_> = (0..model.dof())
        .map(|i| {
            model
                .independent_joint(i)
                .map(|j| format!("{:?}", j.kind).to_lowercase())
                .unwrap_or_default()
        })
        .collect();
    let meta = serde_json::json!({
        "dof": model.dof(), "joint_names": model.joint_names(), "joint_kinds": kinds,
        "link_names": model.link_names(), "root": model.link_names()[model.root_link()],
        "mimics": mimics, "samples": n, "total_mass": model.total_mass(),
    });
    std::fs::write(format!("{prefix}.json"), meta.to_string()).map_err(|e| e.to_string())?;
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let mut ws = KinWorkspace::default();
    let mut j = DMatrix::zeros(6, model.dof());
    let mut jc = DMatrix::zeros(3, model.dof());
    let mut buf: Vec<f64> = Vec::new();
    for _ in 0..n {
        let q: Vec<f64> = (0..model.dof())
            .map(|i| {
                let l = model.effective_limits(i);
                let continuous =
                    model.independent_joint(i).map(|j| j.kind) == Some(JointKind::Continuous);
                if continuous || !l.lower.is_finite() || !l.upper.is_finite() {
                    rng.random_range(-std::f64::consts::PI..std::f64::consts::PI)
                } else if l.upper > l.lower {
                    rng.random_range(l.lower..l.upper)
                } else {
                    l.lower
                }
            })
            .collect();
        model
            .forward_kinematics(&q, &mut ws)
            .map_err(|e| e.to_string())?;
        buf.extend_from_slice(&q);
        for l in 0..model.link_names().len() {
            let p = ws.link_pose(l);
            buf.extend_from_slice(p.translation.vector.as_slice());
            buf.extend_from_slice(p.rotation.coords.as_slice());
            model.jacobian(&ws, l, &mut j);
            for r in 0..6 {
                for c in 0..model.dof() {
                    buf.push(j[(r, c)]);
                }
            }
        }
        let com = model.center_of_mass(&ws);
        buf.extend_from_slice(com.coords.as_slice());
        model.com_jacobian(&ws, &mut jc);
        for r in 0..3 {
            for c in 0..model.dof() {
                buf.push(jc[(r, c)]);
            }
        }
    }
    let mut f = std::io::BufWriter::new(
        std::fs::File::create(format!("{prefix}.bin")).map_err(|e| e.to_string())?,
    );
    for x in &buf {
        f.write_all(&x.to_le_bytes()).map_err(|e| e.to_string())?;
    }
    f.flush().map_err(|e| e.to_string())?;
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        eprintln!("usage: kin_dump URDF OUT_PREFIX [N] [SEED]");
        return ExitCode::from(2);
    }
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("kin_dump: {e}");
            ExitCode::FAILURE
        }
    }
}
