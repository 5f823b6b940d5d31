//! The Table II-like summary of one or more planner runs (Section IV-C of
//! the paper: the duration of every step of Algorithm 1 as mean ± standard
//! deviation over the NBV iterations, the robot time of the motions, the
//! view counts, NBVs and the unknown POI voxels), for any robot and map:
//! the facade's `scenario` example prints it for the simulated NAO,
//! `nao_real` for a real one, and the facade's `nbv::report_table` puts
//! the paper's own column beside it.
//!
//! ```
//! use nbv_core::report_table::{render_table, TableColumn};
//! use nbv_core::RunReport;
//! # fn show(report: &RunReport) {
//! let text = render_table(&[TableColumn {
//!     label: "proposed",
//!     report,
//!     target_primitives: 120,
//!     exploration_primitives: 40,
//! }]);
//! print!("{text}");
//! # }
//! ```

use crate::{Behavior, IterationRecord, RunReport};
use std::fmt::Write as _;

/// One column of the table: a run and its label.
#[derive(Debug, Clone, Copy)]
pub struct TableColumn<'a> {
    /// Column header (the method's name: `proposed`, `standard`).
    pub label: &'a str,
    /// The planner's report of the run.
    pub report: &'a RunReport,
    /// Number of primitives the TARGET behaviour could use.
    pub target_primitives: usize,
    /// Number of primitives the EXPLORATION behaviour could use.
    pub exploration_primitives: usize,
}

/// Mean and population standard deviation; `None` for no samples.
fn mean_std(v: &[f64]) -> Option<(f64, f64)> {
    if v.is_empty() {
        return None;
    }
    let m = v.iter().sum::<f64>() / v.len() as f64;
    let s = (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / v.len() as f64).sqrt();
    Some((m, s))
}

/// `mean ± std` with three decimals, `< 0.001` for tiny values, `-` for none.
fn cell(v: &[f64]) -> String {
    match mean_std(v) {
        Some((m, s)) if m < 0.001 && s < 0.001 => "< 0.001".into(),
        Some((m, s)) => format!("{m:.3} ± {s:.3}"),
        None => "-".into(),
    }
}

fn per_iter(r: &RunReport, f: impl Fn(&IterationRecord) -> Option<f64>) -> Vec<f64> {
    r.iterations.iter().filter_map(f).collect()
}

/// The rows of [`render_table`] as `(name, one cell per column)`, in order.
pub fn table_rows(columns: &[TableColumn<'_>]) -> Vec<(String, Vec<String>)> {
    rows(columns)
}

/// The rows of the table: a name and one cell per column.
fn rows(columns: &[TableColumn<'_>]) -> Vec<(String, Vec<String>)> {
    let mut rows: Vec<(String, Vec<String>)> = Vec::new();
    let mut push = |name: &str, f: &dyn Fn(&TableColumn<'_>) -> String| {
        rows.push((name.to_string(), columns.iter().map(f).collect()));
    };
    push("InitialScan (robot s)", &|r| {
        format!("{:.1}", r.report.initial_scan_s)
    });
    push("GenPOIViewPoses", &|r| {
        cell(&per_iter(r.report, |x| {
            (x.behavior == Behavior::Target).then_some(x.durations_s.gen_poi_view_poses)
        }))
    });
    push("GenExplorationViewPoses", &|r| {
        cell(&per_iter(r.report, |x| {
            (x.behavior == Behavior::Exploration)
                .then_some(x.durations_s.gen_exploration_view_poses)
        }))
    });
    push("Generate2DMap", &|r| {
        cell(&per_iter(r.report, |x| Some(x.durations_s.generate_2d_map)))
    });
    push("FilterPoses", &|r| {
        cell(&per_iter(r.report, |x| Some(x.durations_s.filter_poses)))
    });
    push("EvaluatePoses", &|r| {
        cell(&per_iter(r.report, |x| Some(x.durations_s.evaluate_poses)))
    });
    push("CheckMovPrimitiveCollisions", &|r| {
        cell(&per_iter(r.report, |x| {
            (x.collision_checked > 0).then_some(x.durations_s.check_mov_primitive_collisions)
        }))
    });
    push("PlanWalkTo", &|r| {
        cell(&per_iter(r.report, |x| {
            (x.walk_planned > 0).then_some(x.durations_s.plan_walk_to)
        }))
    });
    push("WalkTo (robot s)", &|r| {
        cell(&per_iter(r.report, |x| x.execution.map(|e| e.walk_s)))
    });
    push("ExecuteMovPrimitive+Observation (robot s)", &|r| {
        cell(&per_iter(r.report, |x| {
            x.execution
                .map(|e| e.primitive_s + x.durations_s.observation)
        }))
    });
    push("Movement primitives (TARGET / EXPLOR.)", &|r| {
        format!("{} / {}", r.target_primitives, r.exploration_primitives)
    });
    let counts = |b: Behavior, gen: bool| {
        move |r: &TableColumn<'_>| {
            cell(&per_iter(r.report, |x| {
                (x.behavior == b).then_some(if gen {
                    x.generated as f64
                } else {
                    x.evaluated as f64
                })
            }))
        }
    };
    // Beside the paper's count of evaluated views (after FilterPoses), the
    // views whose gain was computed exactly (lazy EvaluatePoses; the rest
    // were ruled out by an upper bound). Reports written before the count
    // was recorded have neither field and give "-".
    let exact = |b: Behavior| {
        move |r: &TableColumn<'_>| {
            cell(&per_iter(r.report, |x| {
                let recorded = x.evaluated_exactly + x.bounded_only == x.evaluated;
                (x.behavior == b && recorded).then_some(x.evaluated_exactly as f64)
            }))
        }
    };
    push("Generated views (TARGET)", &counts(Behavior::Target, true));
    push("Evaluated views (TARGET)", &counts(Behavior::Target, false));
    push("  of which exactly (TARGET)", &exact(Behavior::Target));
    push(
        "Generated views (EXPLOR.)",
        &counts(Behavior::Exploration, true),
    );
    push(
        "Evaluated views (EXPLOR.)",
        &counts(Behavior::Exploration, false),
    );
    push(
        "  of which exactly (EXPLOR.)",
        &exact(Behavior::Exploration),
    );
    push("NBVs (TARGET / EXPLOR.)", &|r| {
        let n = |b| r.report.nbvs().filter(|x| x.behavior == b).count();
        format!("{} / {}", n(Behavior::Target), n(Behavior::Exploration))
    });
    push("Unknown POI voxels (initial -> final)", &|r| {
        let c = r.report.unknown_curve();
        match (c.first(), c.last()) {
            (Some(a), Some(b)) => format!("{a} -> {b}"),
            _ => "-".into(),
        }
    });
    push("Contacts", &|r| r.report.contacts.to_string());
    push("Termination", &|r| format!("{:?}", r.report.termination));
    push("Wall time (s)", &|r| format!("{:.1}", r.report.wall_s));
    rows
}

/// The table as text, one line per row ending in `\n`: a header line with
/// the column labels, a rule, then the rows, cells right-aligned and
/// separated by ` | `. Durations are seconds of wall time unless the row
/// says robot time.
pub fn render_table(columns: &[TableColumn<'_>]) -> String {
    let labels: Vec<String> = columns.iter().map(|c| c.label.to_string()).collect();
    render_rows(&labels, &rows(columns))
}

/// Lays out `rows` (a name and one cell per label) under the column
/// `labels` as [`render_table`] does: a header line, a rule, one line per
/// row, cells right-aligned.
pub fn render_rows(labels: &[String], rows: &[(String, Vec<String>)]) -> String {
    let w0 = rows.iter().map(|r| r.0.len()).max().unwrap_or(10);
    let wc: Vec<usize> = labels
        .iter()
        .enumerate()
        .map(|(k, c)| {
            rows.iter()
                .map(|r| r.1[k].chars().count())
                .max()
                .unwrap_or(8)
                .max(c.chars().count())
        })
        .collect();
    let mut out = String::new();
    // writing into a String cannot fail
    let _ = write!(out, "{:w0$}", "seconds unless noted");
    for (k, c) in labels.iter().enumerate() {
        let _ = write!(out, " | {:>w$}", c, w = wc[k]);
    }
    out.push('\n');
    out.push_str(&"-".repeat(w0 + wc.iter().map(|w| w + 3).sum::<usize>()));
    out.push('\n');
    for (name, cells) in rows {
        let _ = write!(out, "{name:w0$}");
        for (k, c) in cells.iter().enumerate() {
            let _ = write!(out, " | {c:>w$}", w = wc[k]);
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn cells_are_mean_and_std() {
        assert_eq!(cell(&[]), "-");
        assert_eq!(cell(&[0.0, 0.0]), "< 0.001");
        assert_eq!(cell(&[1.0, 3.0]), "2.000 ± 1.000");
    }

    #[test]
    fn empty_report_renders_every_row() {
        let report = empty_report();
        let t = render_table(&[TableColumn {
            label: "proposed",
            report: &report,
            target_primitives: 7,
            exploration_primitives: 3,
        }]);
        let lines: Vec<&str> = t.lines().collect();
        assert_eq!(lines.len(), 2 + 22, "{t}");
        assert!(lines[0].starts_with("seconds unless noted") && lines[0].ends_with("proposed"));
        assert!(lines[1].chars().all(|c| c == '-'));
        assert!(t.contains("InitialScan (robot s)"), "{t}");
        let row = |name: &str| {
            lines
                .iter()
                .find(|l| l.starts_with(name))
                .unwrap()
                .rsplit(" | ")
                .next()
                .unwrap()
                .trim()
                .to_string()
        };
        assert_eq!(row("InitialScan"), "12.5");
        assert_eq!(row("Movement primitives"), "7 / 3");
        assert_eq!(row("GenPOIViewPoses"), "-");
        assert_eq!(row("Unknown POI voxels"), "100 -> 100");
        assert_eq!(row("Wall time"), "3.0");
        // every line has the same width
        let w = lines[0].chars().count();
        assert!(lines.iter().all(|l| l.chars().count() == w), "{t}");
    }

    fn empty_report() -> RunReport {
        RunReport {
            initial_scan_s: 12.5,
            initial_frames: 4,
            initial_rejected_frames: 0,
            initial_unknown_poi_voxels: 100,
            iterations: Vec::new(),
            termination: crate::Termination::MaxIterations,
            contacts: 0,
            failures: Vec::new(),
            wall_s: 3.0,
        }
    }

    #[test]
    fn exact_evaluations_are_shown_beside_the_evaluated_views() {
        let it = |behavior, evaluated, exactly| IterationRecord {
            generated: 2 * evaluated,
            filtered: evaluated,
            evaluated,
            evaluated_exactly: exactly,
            bounded_only: evaluated - exactly,
            outcome: crate::IterationOutcome::LowGainSwitch,
            ..IterationRecord::new(0, behavior, crate::FeetPose::default())
        };
        let mut old = it(Behavior::Exploration, 30, 0);
        old.bounded_only = 0; // written before the counts were recorded
        let report = RunReport {
            iterations: vec![
                it(Behavior::Target, 100, 20),
                it(Behavior::Target, 300, 40),
                old,
            ],
            ..empty_report()
        };
        let t = render_table(&[TableColumn {
            label: "proposed",
            report: &report,
            target_primitives: 7,
            exploration_primitives: 3,
        }]);
        let row = |name: &str| {
            t.lines()
                .find(|l| l.starts_with(name))
                .unwrap()
                .rsplit(" | ")
                .next()
                .unwrap()
                .trim()
                .to_string()
        };
        assert_eq!(row("Evaluated views (TARGET)"), cell(&[100.0, 300.0]));
        assert_eq!(row("  of which exactly (TARGET)"), cell(&[20.0, 40.0]));
        assert_eq!(row("Evaluated views (EXPLOR.)"), cell(&[30.0]));
        assert_eq!(row("  of which exactly (EXPLOR.)"), "-");
    }
}
