//! The `nao_real` example against the fake NAOqi (real libqi, see
//! nbv-qi/tests/fake_naoqi), as a new user runs it: bad
//! settings are refused naming the option with nothing sent to the robot;
//! a fall on a walk ends the run with a fault, exit status 3, the report
//! and mesh written, the motion stopped and the robot resting.
//!
//! Runs the example binary `cargo test --release` builds next to this test
//! (target/release/examples/nao_real); when it is missing the tests say so
//! and pass, unless `NBV_REQUIRE_QI=1`.
#![allow(clippy::unwrap_used)]

#[path = "../nbv-qi/tests/fake_naoqi/mod.rs"]
mod fake;

use serde_json::Value as Json;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn example() -> Option<PathBuf> {
    let exe = std::env::current_exe().unwrap();
    let dir = exe.parent()?.parent()?;
    let p = dir.join("examples").join("nao_real");
    if p.exists() {
        let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/nao_real.rs");
        let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
        assert!(
            modified(&p) >= modified(&src),
            "{} is older than its source: build it again (cargo build --release --example nao_real)",
            p.display()
        );
        return Some(p);
    }
    if std::env::var("NBV_REQUIRE_QI").is_ok_and(|v| v == "1") {
        panic!(
            "{} is missing: build the examples (cargo test --release builds them)",
            p.display()
        );
    }
    eprintln!(
        "SKIPPED: {} is missing (cargo build --release --examples)",
        p.display()
    );
    None
}

fn write_depth_png(path: &Path, w: u32, h: u32, value: u16) {
    let f = std::fs::File::create(path).unwrap();
    let mut e = png::Encoder::new(std::io::BufWriter::new(f), w, h);
    e.set_color(png::ColorType::Grayscale);
    e.set_depth(png::BitDepth::Sixteen);
    let mut wr = e.write_header().unwrap();
    let data: Vec<u8> = (0..w * h).flat_map(|_| value.to_be_bytes()).collect();
    wr.write_image_data(&data).unwrap();
}

fn tum_dir(w: u32, h: u32, tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("nbv-nao-real-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("depth")).unwrap();
    write_depth_png(&dir.join("depth/1.png"), w, h, 10000);
    std::fs::write(dir.join("depth.txt"), "1.0 depth/1.png\n").unwrap();
    dir
}

fn calls(url: &str) -> Vec<String> {
    let s = nbv::nao::qi::Session::connect(url, Default::default()).unwrap();
    let v = s.service("FakeNaoqi").unwrap().call("calls", &[]).unwrap();
    let j: Json = serde_json::from_str(v.as_str().unwrap()).unwrap();
    j.as_array()
        .unwrap()
        .iter()
        .map(|c| c[1].as_str().unwrap().to_string())
        .filter(|m| !matches!(m.as_str(), "getRobotPosition" | "getAngles"))
        .collect()
}

fn run(exe: &Path, url: &str, depth: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "--url",
        url,
        "--depth",
        depth.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--size",
        "64x48",
        "--poi",
        "1.5,0,0.3,0.2",
        "--bounds",
        "-1,-1.5,0,2.5,1.5,1",
        "--voxel-size",
        "0.02",
        "--quiet",
    ];
    args.extend_from_slice(extra);
    Command::new(exe).args(&args).output().unwrap()
}

/// What a run test needs: the example, a fresh fake NAOqi, a TUM directory
/// of 64 x 48 frames and an output folder (not created), all named by
/// `tag`; `None` (the test passes, having said why) when the example or
/// libqi is missing.
fn rig(tag: &str) -> Option<(PathBuf, fake::FakeNaoqi, PathBuf, PathBuf)> {
    let exe = example()?;
    let f = fake::FakeNaoqi::start(tag)?;
    let depth = tum_dir(64, 48, tag);
    let out = std::env::temp_dir().join(format!("nbv-nao-real-out-{tag}-{}", std::process::id()));
    Some((exe, f, depth, out))
}

/// Makes the fake NAOqi answer the first `setFootSteps` with `fault`
/// (`fall`, `crash`).
fn fault_on_first_walk(url: &str, fault: &str) {
    let s = nbv::nao::qi::Session::connect(url, Default::default()).unwrap();
    s.service("FakeNaoqi")
        .unwrap()
        .call(
            "inject",
            &[
                nbv::nao::qi::Value::str("setFootSteps"),
                nbv::nao::qi::Value::str(fault),
                nbv::nao::qi::Value::Int32(0),
            ],
        )
        .unwrap();
}

#[test]
fn bad_settings_are_refused_with_nothing_sent() {
    let Some((exe, f, depth, out)) = rig("bad") else {
        return;
    };
    let small = tum_dir(16, 12, "small");
    let cases: Vec<(Vec<&str>, &Path, &str)> = vec![
        (vec!["--voxel-size", "0"], &depth, "--voxel-size"),
        (vec!["--voxel-size", "-1"], &depth, "--voxel-size"),
        (vec!["--voxel-size", "1e-5"], &depth, "--voxel-size"),
        (vec!["--poi", "1.5,0,0.3,0"], &depth, "--poi"),
        (vec!["--poi", "9,0,0.3,0.2"], &depth, "--poi"),
        (vec!["--start", "50,0,0"], &depth, "--start"),
        (vec!["--start", "-50,0,0"], &depth, "--start"),
        (vec![], &small, "16x12"),
        (vec!["--timeout", "0"], &depth, "--timeout"),
        (vec!["--timeout", "NaN"], &depth, "--timeout"),
        (vec!["--fx", "-5"], &depth, "fx"),
    ];
    for (extra, dir, want) in cases {
        let o = run(&exe, &f.url, dir, &out, &extra);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{extra:?}: {err}");
        assert!(err.contains(want), "{extra:?}: {err}");
        assert!(!err.contains("{ "), "{extra:?}: a Debug form: {err}");
        let c = calls(&f.url);
        assert!(c.is_empty(), "{extra:?}: the robot received {c:?}");
    }
    assert!(!out.exists(), "nothing ran, nothing written");
}

#[test]
fn a_fall_on_a_walk_ends_the_run_with_a_fault_and_the_outputs() {
    let Some((exe, f, depth, out)) = rig("fall") else {
        return;
    };
    fault_on_first_walk(&f.url, "fall");
    // The rig's frames show no TARGET view worth a walk: explore as the
    // paper's listing does, so that the robot walks.
    let o = run(
        &exe,
        &f.url,
        &depth,
        &out,
        &["--max-iterations", "5", "--explore-all"],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(err.contains("fault") && err.contains("fell"), "{err}");
    let report: Json =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["termination"]["reason"], "robot_fault", "{report}");
    assert_eq!(report["termination"]["fall"], true);
    assert!(std::fs::metadata(out.join("mesh.ply")).unwrap().len() > 0);
    // after the walk that fell: stop, rest; nothing else moved
    let c = calls(&f.url);
    let k = c.iter().position(|m| m == "setFootSteps").unwrap();
    assert_eq!(&c[k + 1..], ["stopMove", "rest"], "{c:?}");
    assert_eq!(c.iter().filter(|m| *m == "setFootSteps").count(), 1);
}

#[test]
fn a_killed_robot_ends_the_run_with_a_fault_and_the_outputs() {
    let Some((exe, f, depth, out)) = rig("crash") else {
        return;
    };
    fault_on_first_walk(&f.url, "crash");
    // The rig's frames show no TARGET view worth a walk: explore as the
    // paper's listing does, so that the robot walks.
    let o = run(
        &exe,
        &f.url,
        &depth,
        &out,
        &["--max-iterations", "5", "--explore-all"],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(
        err.contains("does not answer"),
        "the safe posture could not be reached: {err}"
    );
    let report: Json =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["termination"]["reason"], "robot_fault", "{report}");
    assert_eq!(report["termination"]["fall"], false);
    assert!(std::fs::metadata(out.join("mesh.ply")).unwrap().len() > 0);
}

/// `nao_real --record` (built with `--features record`): the recording of a
/// short run against the fake NAOqi reads back with Foxglove's `mcap`
/// reader and agrees with the run's report.json (tests/mcap/check.py, the
/// same check as `scenario --record`'s). Needs `.venv-formats` (made by
/// `.ci/setup`); skipped without it unless `NBV_REQUIRE_FORMATS=1` (CI's
/// formats check runs it). The example binary must be the feature build:
/// `cargo build --release --features record --example nao_real` first
/// (`cargo test` does not replace it).
#[cfg(feature = "record")]
#[test]
fn a_recorded_run_reads_back_with_foxglove_mcap() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let python = root.join(".venv-formats/bin/python");
    if !python.exists() {
        assert!(
            std::env::var("NBV_REQUIRE_FORMATS").as_deref() != Ok("1"),
            "NBV_REQUIRE_FORMATS=1 but {} is missing; run .ci/setup",
            python.display()
        );
        eprintln!("SKIPPED: {} is missing (run .ci/setup)", python.display());
        return;
    }
    let Some((exe, f, depth, out)) = rig("record") else {
        return;
    };
    let mcap = out.with_extension("mcap");
    let o = run(
        &exe,
        &f.url,
        &depth,
        &out,
        &[
            "--max-iterations",
            "3",
            "--explore-all",
            "--record",
            mcap.to_str().unwrap(),
        ],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    let check = Command::new(&python)
        .arg(root.join("tests/mcap/check.py"))
        .arg(&mcap)
        .arg(out.join("report.json"))
        .output()
        .unwrap();
    assert!(
        check.status.success(),
        "{}{}",
        String::from_utf8_lossy(&check.stdout),
        String::from_utf8_lossy(&check.stderr)
    );
    let _ = std::fs::remove_file(&mcap);
}

/// A `--record` file that cannot be created is refused before the robot
/// is contacted, with nothing written: built without the `record` feature
/// the flag itself is refused (naming the feature), built with it the
/// recording file is created first.
#[test]
fn a_record_file_that_cannot_be_written_is_refused_with_nothing_sent() {
    let Some((exe, f, depth, out)) = rig("norec") else {
        return;
    };
    let o = run(
        &exe,
        &f.url,
        &depth,
        &out,
        &["--record", "/nonexistent-nbv-dir/run.mcap"],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("--record: needs the `record` feature")
            || err.contains("MCAP recording /nonexistent-nbv-dir/run.mcap"),
        "{err}"
    );
    assert!(calls(&f.url).is_empty());
    assert!(!out.exists());
}
