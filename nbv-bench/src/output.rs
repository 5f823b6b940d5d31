//! The suite's outputs: `results.json`, `results.csv`, `summary.md` and
//! the SVG plots ([`crate::plots`]), and the summary statistics they use.

use crate::{plots, BenchError, Method, RunRecord, SuiteResults};
use std::path::{Path, PathBuf};

/// Mean and standard deviation (population) of a list (0, 0 when empty).
pub fn mean_sd(v: &[f64]) -> (f64, f64) {
    if v.is_empty() {
        return (0.0, 0.0);
    }
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / n;
    (m, var.sqrt())
}

/// The markdown summary: one row per method (successful runs), mean +- sd.
pub fn summary_markdown(res: &SuiteResults) -> String {
    let mut methods: Vec<Method> = res.runs.iter().map(|r| r.method).collect();
    methods.sort();
    methods.dedup();
    let mut s = format!(
        "Suite `{}`: {} runs, voxel {} m, capture scale {}, gain {}x{}, cap {}.\n\n",
        res.suite,
        res.runs.len(),
        res.voxel_size,
        res.capture_scale,
        res.gain_size.0,
        res.gain_size.1,
        res.max_iterations
    );
    s.push_str("| method | runs (failed) | coverage AUC | final coverage | observable unknown (final) | iterations | NBVs | Alg. 1 termination | contacts | repeated fruitless | path (m) | robot time (s) | mesh RMS (mm) |\n");
    s.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for m in methods {
        let all: Vec<&RunRecord> = res.runs.iter().filter(|r| r.method == m).collect();
        let ok: Vec<&RunRecord> = all.iter().copied().filter(|r| r.error.is_none()).collect();
        let f = |g: &dyn Fn(&RunRecord) -> f64| -> (f64, f64) {
            mean_sd(&ok.iter().map(|r| g(r)).collect::<Vec<_>>())
        };
        let auc = f(&|r| r.coverage_auc);
        let fin = f(&|r| r.final_coverage);
        let unk = f(&|r| r.observable_unknown.last().copied().unwrap_or(0) as f64);
        let its = f(&|r| r.iterations.len() as f64);
        // NBVs: the iterations whose view was executed and observed.
        let nbv = f(&|r| r.iterations.iter().filter(|i| i.executed).count() as f64);
        let path = f(&|r| r.path_length_m);
        let rt = f(&|r| r.robot_s);
        let rms = f(&|r| 1000.0 * r.mesh_rms_m);
        let term = ok.iter().filter(|r| r.algorithm_termination).count();
        let contacts: usize = ok.iter().map(|r| r.contacts).sum();
        let rep: usize = ok.iter().map(|r| r.repeated_fruitless).sum();
        s.push_str(&format!(
            "| {} | {} ({}) | {:.3} ± {:.3} | {:.3} ± {:.3} | {:.0} ± {:.0} | {:.1} ± {:.1} | {:.1} ± {:.1} | {}/{} | {} | {} | {:.2} ± {:.2} | {:.0} ± {:.0} | {:.1} ± {:.1} |\n",
            m.name(),
            all.len(),
            all.len() - ok.len(),
            auc.0, auc.1, fin.0, fin.1, unk.0, unk.1, its.0, its.1, nbv.0, nbv.1,
            term,
            ok.len(),
            contacts,
            rep,
            path.0, path.1, rt.0, rt.1, rms.0, rms.1
        ));
    }
    s
}

/// Writes `results.json`, `results.csv`, `summary.md` and the SVG plots
/// into `out`. Returns the files written.
pub fn write_outputs(res: &SuiteResults, out: &Path) -> Result<Vec<PathBuf>, BenchError> {
    let io = |p: &Path, e: &dyn std::fmt::Display| BenchError::Io {
        path: p.display().to_string(),
        message: e.to_string(),
    };
    std::fs::create_dir_all(out).map_err(|e| io(out, &e))?;
    let mut written = Vec::new();
    let json = out.join("results.json");
    let text = serde_json::to_string_pretty(res).map_err(|e| io(&json, &e))?;
    std::fs::write(&json, text).map_err(|e| io(&json, &e))?;
    written.push(json);
    let csv = out.join("results.csv");
    std::fs::write(&csv, results_csv(res)).map_err(|e| io(&csv, &e))?;
    written.push(csv);
    let md = out.join("summary.md");
    std::fs::write(&md, summary_markdown(res)).map_err(|e| io(&md, &e))?;
    written.push(md);
    written.extend(plots::write_plots(res, out)?);
    Ok(written)
}

/// `results.csv`: one row per run and iteration (iteration -1 is the
/// initial scan; a failed run has one row with its error).
pub fn results_csv(res: &SuiteResults) -> String {
    let mut s = String::from("scene,method,seed,iteration,behavior,executed,coverage,observable_unknown,unknown_poi_voxels,robot_time_s,steps,chosen_gain,termination,contacts,error\n");
    for r in &res.runs {
        let term = &r.termination;
        if let Some(e) = &r.error {
            s.push_str(&format!(
                "{},{},{},,,,,,,,,,{},0,\"{}\"\n",
                r.scene,
                r.method.name(),
                r.seed,
                term,
                e.replace('"', "'")
            ));
            continue;
        }
        s.push_str(&format!(
            "{},{},{},-1,initial,true,{},{},{},{},0,,{},{},\n",
            r.scene,
            r.method.name(),
            r.seed,
            r.coverage[0],
            r.observable_unknown[0],
            r.unknown_poi_voxels[0],
            r.robot_time_s[0],
            term,
            r.contacts
        ));
        for (k, it) in r.iterations.iter().enumerate() {
            s.push_str(&format!(
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},\n",
                r.scene,
                r.method.name(),
                r.seed,
                it.iteration,
                it.behavior,
                it.executed,
                it.coverage,
                it.observable_unknown,
                it.unknown_poi_voxels,
                r.robot_time_s.get(k + 1).copied().unwrap_or(0.0),
                it.steps,
                it.chosen_gain.map(|g| g.to_string()).unwrap_or_default(),
                term,
                r.contacts
            ));
        }
    }
    s
}
