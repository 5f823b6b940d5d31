//! The benchmark: CI-sized suites, sanity of the baselines (the oracle
//! bounds the proposed and random methods on the paper suite; it covers an
//! analytic cube), determinism, typed errors; and (ignored) the larger
//! oracle sanity and the closed loop's figures on 40 generated scenes.

use nbv_bench::{
    mean_sd, run_suite, summary_markdown, write_outputs, BenchError, BenchOptions, Method, Suite,
    SuiteResults,
};
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("nbv_bench_{name}_{}", std::process::id()))
}

/// The CI set-up: coarser than the benchmark's, a short cap. The CI tests
/// use generated scenes 3 and 4, chosen for their run time only (some
/// generated scenes make the footstep planner search for minutes, see
/// BENCHMARKS.md).
fn ci_options(methods: Vec<Method>) -> BenchOptions {
    BenchOptions {
        methods,
        voxel_size: 0.03,
        capture_scale: 0.25,
        gain_size: (40, 30),
        max_iterations: 4,
        ..BenchOptions::default()
    }
}

#[test]
fn two_scenes_two_methods_and_outputs() {
    let dir = tmp("ci");
    let suite = Suite::Generated { count: 2, first: 3 };
    let opts = ci_options(vec![Method::Proposed, Method::Standard]);
    let res = run_suite(&suite, &dir.join("scenes"), &opts, &|_| {}).expect("suite");
    assert_eq!(res.runs.len(), 4);
    for r in &res.runs {
        assert!(r.error.is_none(), "{}: {:?}", r.scene, r.error);
        assert_eq!(r.coverage.len(), r.iterations.len() + 1);
        assert_eq!(r.observable_unknown.len(), r.coverage.len());
        assert!(r.coverage.iter().all(|c| (0.0..=1.0).contains(c)));
        // Coverage is monotone non-decreasing within a run.
        for w in r.coverage.windows(2) {
            assert!(
                w[1] >= w[0] - 1e-12,
                "{} {}: {:?}",
                r.scene,
                r.method.name(),
                r.coverage
            );
        }
        let auc = r.coverage.iter().sum::<f64>() / r.coverage.len() as f64;
        assert!((r.coverage_auc - auc).abs() < 1e-12);
        assert!(r.surface_samples > 100);
    }
    let files = write_outputs(&res, &dir).expect("outputs");
    assert!(files.iter().any(|f| f.ends_with("results.json")));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).expect("json"))
            .expect("parse");
    let run0 = &json["runs"][0];
    for key in [
        "scene",
        "method",
        "seed",
        "coverage",
        "coverage_auc",
        "final_coverage",
        "observable_unknown",
        "termination",
        "contacts",
    ] {
        assert!(!run0[key].is_null(), "results.json lacks {key}");
    }
    let csv = std::fs::read_to_string(dir.join("results.csv")).expect("csv");
    let rows: usize = res.runs.iter().map(|r| r.iterations.len() + 1).sum();
    assert_eq!(csv.lines().count(), rows + 1);
    assert!(dir.join("coverage_vs_nbv.svg").exists());
    assert!(dir.join("coverage_vs_time.svg").exists());
    assert!(summary_markdown(&res).contains("| proposed |"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn parallel_equals_serial() {
    let dir = tmp("par");
    let suite = Suite::Generated { count: 2, first: 3 };
    let mut opts = ci_options(vec![Method::Random, Method::Proposed]);
    opts.max_iterations = 2;
    let a = run_suite(&suite, &dir.join("a"), &opts, &|_| {}).expect("parallel");
    opts.parallel = false;
    let b = run_suite(&suite, &dir.join("b"), &opts, &|_| {}).expect("serial");
    for (x, y) in a.runs.iter().zip(&b.runs) {
        assert_eq!(x.coverage, y.coverage, "{} {}", x.scene, x.method.name());
        assert_eq!(x.observable_unknown, y.observable_unknown);
        assert_eq!(
            x.iterations.iter().map(|i| &i.feet).collect::<Vec<_>>(),
            y.iterations.iter().map(|i| &i.feet).collect::<Vec<_>>()
        );
        assert_eq!(x.termination, y.termination);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Mean coverage AUC of `m` over the successful runs of `res`.
fn mean_auc(res: &SuiteResults, m: Method) -> f64 {
    mean_sd(
        &res.runs
            .iter()
            .filter(|r| r.method == m && r.error.is_none())
            .map(|r| r.coverage_auc)
            .collect::<Vec<_>>(),
    )
    .0
}

/// Every run succeeded and its coverage never drops.
fn assert_runs_sane(res: &SuiteResults) {
    for r in &res.runs {
        assert!(
            r.error.is_none(),
            "{} {}: {:?}",
            r.scene,
            r.method.name(),
            r.error
        );
        for w in r.coverage.windows(2) {
            assert!(
                w[1] >= w[0] - 1e-12,
                "{} {}: coverage drops: {:?}",
                r.scene,
                r.method.name(),
                r.coverage
            );
        }
    }
}

/// Prints the AUC of every run and the means, returns (oracle, proposed, random).
fn report_aucs(res: &SuiteResults) -> (f64, f64, f64) {
    for r in &res.runs {
        eprintln!(
            "{} {}: AUC {:.3}, final {:.3}, {} iterations, {}",
            r.scene,
            r.method.name(),
            r.coverage_auc,
            r.final_coverage,
            r.iterations.len(),
            r.termination
        );
    }
    let (o, p, r) = (
        mean_auc(res, Method::Oracle),
        mean_auc(res, Method::Proposed),
        mean_auc(res, Method::Random),
    );
    eprintln!("mean coverage AUC: oracle {o:.3}, proposed {p:.3}, random {r:.3}");
    (o, p, r)
}

/// The repository root (the paper suite's scenes are under it).
fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the crate lies in the workspace")
        .to_path_buf()
}

/// The sanity of the baselines on the paper suite at the CI set-up, 6 NBVs:
/// the oracle's mean coverage AUC is at least the proposed method's and the
/// random one's, and coverage never drops. In Scenario 2 the POI is hidden
/// at the start and no TARGET view is acceptable: the run must explore to
/// find the way round the barrier, where an oracle with nothing to rank by
/// in EXPLORATION never saw the POI.
#[test]
fn oracle_bounds_proposed_and_random_on_the_paper_suite() {
    let dir = tmp("oracle_paper");
    let mut opts = ci_options(vec![Method::Proposed, Method::Random, Method::Oracle]);
    opts.max_iterations = 6;
    let res = run_suite(&Suite::Paper(repo_root()), &dir, &opts, &|_| {}).expect("suite");
    assert_eq!(res.runs.len(), 6);
    assert_runs_sane(&res);
    let (o, p, r) = report_aucs(&res);
    assert!(o >= p && o >= r, "oracle {o} proposed {p} random {r}");
    // Scenario 2: the oracle reaches the POI (it used to stay at 0).
    let s2 = res
        .runs
        .iter()
        .find(|r| r.scene == "scenario2" && r.method == Method::Oracle)
        .expect("scenario2 oracle run");
    assert!(s2.final_coverage > 0.5, "{:?}", s2.coverage);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The larger version: the paper suite and generated scenes 3 and 4 at the
/// CI set-up, 12 NBVs (minutes; the random and oracle methods try many
/// candidates whose walks fail, and each footstep search is costly, see
/// BENCHMARKS.md); run with `-- --ignored --nocapture`. Expected to fail
/// on the generated scenes while the closed loop makes contacts there: on
/// generated scene 3 the oracle's second view and the proposed method's
/// third end in contacts, then too many failures (BENCHMARKS.md).
#[test]
#[ignore]
fn oracle_bounds_proposed_and_random() {
    let dir = tmp("oracle");
    let mut opts = ci_options(vec![Method::Proposed, Method::Random, Method::Oracle]);
    opts.max_iterations = 12;
    let paper = run_suite(&Suite::Paper(repo_root()), &dir, &opts, &|_| {}).expect("paper");
    let generated = run_suite(
        &Suite::Generated { count: 2, first: 3 },
        &dir.join("scenes"),
        &opts,
        &|_| {},
    )
    .expect("generated");
    for res in [&paper, &generated] {
        assert_runs_sane(res);
        eprintln!("suite {}:", res.suite);
        let (o, p, r) = report_aucs(res);
        assert!(
            o >= p && o >= r,
            "{}: oracle {o} proposed {p} random {r}",
            res.suite
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The analytic scene: a 30 cm cube on the floor in open space, in view
/// from the start. The oracle's run covers at least 95 % of the cube's
/// exposed faces (top and four sides) in 3 NBVs (the initial scan sees
/// about half of them) and coverage never drops.
#[test]
fn oracle_covers_an_open_cube() {
    let dir = tmp("cube");
    let scenes = dir.join("scenes");
    std::fs::create_dir_all(&scenes).expect("dir");
    std::fs::write(scenes.join("cube.toml"), CUBE).expect("write scene");
    let mut opts = ci_options(vec![Method::Oracle]);
    opts.max_iterations = 3;
    let res = run_suite(&Suite::Dir(scenes), &dir, &opts, &|_| {}).expect("suite");
    assert_runs_sane(&res);
    let r = &res.runs[0];
    let objects = r.objects_coverage.last().copied().unwrap_or(0.0);
    eprintln!("cube: objects coverage {:?}", r.objects_coverage);
    assert!(objects >= 0.95, "{:?}", r.objects_coverage);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A 30 cm cube 1.2 m ahead of the robot, the POI sphere around it.
const CUBE: &str = r#"name = "cube"

[volume]
min = [-0.5, -0.5, -0.25]
max = [3.5, 3.5, 1.4]

[floor]
kind = "plane"

[start]
x = 1.5
y = 0.4
theta = 1.5707963267948966

[sensor]
seed = 3

[poi]
center = [1.5, 1.6, 0.15]
radius = 0.3

[[object]]
name = "cube"
kind = "box"
center = [1.5, 1.6, 0.15]
size = [0.3, 0.3, 0.3]
"#;

#[test]
fn bad_input_is_a_typed_error() {
    assert!(matches!(
        Method::parse_list("proposed,best"),
        Err(BenchError::UnknownMethod(m)) if m == "best"
    ));
    assert!(matches!(Method::parse_list(""), Err(BenchError::NoMethods)));
    let dir = tmp("bad");
    let opts = BenchOptions {
        seeds: 0,
        ..ci_options(vec![Method::Proposed])
    };
    assert!(matches!(
        run_suite(
            &Suite::Generated { count: 1, first: 0 },
            &dir,
            &opts,
            &|_| {}
        ),
        Err(BenchError::ZeroSeeds)
    ));
    let empty = tmp("empty");
    std::fs::create_dir_all(&empty).expect("dir");
    let e = run_suite(
        &Suite::Dir(empty.clone()),
        &dir,
        &ci_options(vec![Method::Proposed]),
        &|_| {},
    )
    .expect_err("empty suite");
    assert!(matches!(e, BenchError::EmptySuite(_)), "{e}");
    assert!(e.to_string().contains("no scenes"));
    // A broken scene file is a failed run; the good one still runs.
    std::fs::write(empty.join("a_broken.toml"), "[volume]\nmin = [0, 0").expect("write");
    let mut g = nbv_sim::generate(&nbv_sim::GeneratorParams::default(), 4).expect("gen");
    g.write(&empty).expect("write scene");
    let mut opts = ci_options(vec![Method::Standard]);
    opts.max_iterations = 1;
    let res = run_suite(&Suite::Dir(empty.clone()), &dir, &opts, &|_| {}).expect("suite");
    assert_eq!(res.runs.len(), 2);
    assert!(
        res.runs[0]
            .error
            .as_deref()
            .is_some_and(|e| e.contains("a_broken.toml")),
        "{:?}",
        res.runs[0].error
    );
    assert!(res.runs[1].error.is_none());
    let _ = std::fs::remove_dir_all(&empty);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 16's figures on 40 generated scenes at the coarse set-up (2 cm
/// voxels, half-size frames, 80 x 60 gain image, the core's cap): prints a
/// table, then asserts the figures. Expected to fail before the closed-loop
/// fixes land.
/// `cargo test --release -p nbv-bench --test bench -- --ignored --nocapture`
#[test]
#[ignore]
fn issue16_figures_on_40_generated_scenes() {
    let dir = tmp("issue16");
    let suite = Suite::Generated {
        count: 40,
        first: 0,
    };
    let opts = BenchOptions {
        methods: vec![Method::Proposed, Method::Standard],
        ..BenchOptions::default()
    };
    let res = run_suite(&suite, &dir.join("scenes"), &opts, &|r| {
        eprintln!(
            "{} {}: {} ({} iterations, coverage {:.3})",
            r.scene,
            r.method.name(),
            r.termination,
            r.iterations.len(),
            r.final_coverage
        )
    })
    .expect("suite");
    let _ = write_outputs(&res, &dir);
    println!("{}", summary_markdown(&res));
    let ok: Vec<_> = res.runs.iter().filter(|r| r.error.is_none()).collect();
    let contacts: usize = ok.iter().map(|r| r.contacts).sum();
    let repeated: usize = ok.iter().map(|r| r.repeated_fruitless).sum();
    let own = ok.iter().filter(|r| r.algorithm_termination).count();
    let rate = own as f64 / ok.len().max(1) as f64;
    let mut better = 0usize;
    let mut scenes = 0usize;
    println!("| scene | proposed unknown | standard unknown | proposed end | standard end |");
    println!("|---|---|---|---|---|");
    let names: std::collections::BTreeSet<&str> = ok.iter().map(|r| r.scene.as_str()).collect();
    for s in names {
        let get = |m: Method| ok.iter().find(|r| r.scene == s && r.method == m);
        if let (Some(p), Some(q)) = (get(Method::Proposed), get(Method::Standard)) {
            let (pu, qu) = (
                p.observable_unknown.last().copied().unwrap_or(0),
                q.observable_unknown.last().copied().unwrap_or(0),
            );
            scenes += 1;
            better += usize::from(pu <= qu);
            println!(
                "| {s} | {pu} | {qu} | {} | {} |",
                p.termination, q.termination
            );
        }
    }
    let share = better as f64 / scenes.max(1) as f64;
    println!();
    println!("| figure (closed loop) | target | measured |");
    println!("|---|---|---|");
    println!("| failed runs | 0 | {} |", res.runs.len() - ok.len());
    println!("| contacts | 0 | {contacts} |");
    println!("| repeated fruitless candidates | 0 | {repeated} |");
    println!(
        "| runs ending by Algorithm 1 | >= 95 % | {:.1} % ({own}/{}) |",
        100.0 * rate,
        ok.len()
    );
    println!(
        "| scenes with proposed unknown <= standard | >= 95 % | {:.1} % ({better}/{scenes}) |",
        100.0 * share
    );
    assert_eq!(contacts, 0);
    assert_eq!(repeated, 0);
    assert!(rate >= 0.95);
    assert!(share >= 0.95);
}
