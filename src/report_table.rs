//! The Table II-like summary of planner runs ([`nbv_core::report_table`],
//! re-exported here) with the paper's column beside each run's
//! ([`render_table_beside_paper`], [`TABLE_II`], with the rows the table
//! does not have taken from Section IV-B's text or left `-`), and the
//! column of a simulated scenario run ([`column()`]).
//!
//! ```
//! use nbv::core::RunReport;
//! use nbv::report_table::{render_table, TableColumn};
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

use crate::scenario::{Method, ScenarioRun};
pub use nbv_core::report_table::{render_rows, render_table, table_rows, TableColumn};

/// The column of a simulated scenario run, headed by the method's name.
pub fn column(method: Method, run: &ScenarioRun) -> TableColumn<'_> {
    TableColumn {
        label: method.name(),
        report: &run.report,
        target_primitives: run.target_primitives,
        exploration_primitives: run.exploration_primitives,
    }
}

/// One row of the paper's Table II ("Average times (seconds) and other data
/// in Scenario 1", mean ± standard deviation over the trials' NBVs), under
/// the name of the matching row of [`render_table`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PaperRow {
    /// The row's name in this crate's table.
    pub name: &'static str,
    /// The proposed method's cell, as the paper prints it.
    pub proposed: &'static str,
    /// The standard method's cell, as the paper prints it.
    pub standard: &'static str,
    /// Where the numbers come from.
    pub source: &'static str,
}

impl PaperRow {
    /// The cell of `method`.
    pub fn cell(&self, method: Method) -> &'static str {
        match method {
            Method::Proposed => self.proposed,
            Method::Standard => self.standard,
        }
    }
}

/// Cited from Table II of the paper.
const T2: &str = "Table II";
/// Cited from the text of Section IV-B (not a Table II row).
const TEXT: &str = "Section IV-B text";
/// The paper reports nothing for this row.
const NONE: &str = "not reported";

/// The paper's column for every row of [`render_table`], in its order.
/// Table II reports Scenario 1 only; its robot times are the real NAO's
/// (it has no Generate2DMap and no PlanWalkTo row). The NBV counts come from the text ("the first two NBVs
/// in the TARGET behavior ... two or three additional NBVs", Scenario 1),
/// and the termination from Algorithm 1 (line 15) as the text tells it.
pub const TABLE_II: [PaperRow; 22] = [
    PaperRow {
        name: "InitialScan (robot s)",
        proposed: "80.1 ± 0.4",
        standard: "80.5 ± 0.1",
        source: T2,
    },
    PaperRow {
        name: "GenPOIViewPoses",
        proposed: "< 0.001",
        standard: "< 0.001",
        source: T2,
    },
    PaperRow {
        name: "GenExplorationViewPoses",
        proposed: "< 0.001",
        standard: "< 0.001",
        source: T2,
    },
    PaperRow {
        name: "Generate2DMap",
        proposed: "-",
        standard: "-",
        source: NONE,
    },
    PaperRow {
        name: "FilterPoses",
        proposed: "< 0.001",
        standard: "< 0.001",
        source: T2,
    },
    PaperRow {
        name: "EvaluatePoses",
        proposed: "1.91 ± 0.22",
        standard: "1.56 ± 0.22",
        source: T2,
    },
    PaperRow {
        name: "CheckMovPrimitiveCollisions",
        proposed: "0.06 ± 0.06",
        standard: "0.03 ± 0.01",
        source: T2,
    },
    PaperRow {
        name: "PlanWalkTo",
        proposed: "-",
        standard: "-",
        source: NONE,
    },
    PaperRow {
        name: "WalkTo (robot s)",
        proposed: "86.6 ± 30.1",
        standard: "93.4 ± 22.3",
        source: T2,
    },
    PaperRow {
        name: "ExecuteMovPrimitive+Observation (robot s)",
        proposed: "14.2 ± 2.1",
        standard: "12.5 ± 0.2",
        source: T2,
    },
    PaperRow {
        name: "Movement primitives (TARGET / EXPLOR.)",
        proposed: "321",
        standard: "47",
        source: T2,
    },
    PaperRow {
        name: "Generated views (TARGET)",
        proposed: "53184",
        standard: "6336",
        source: T2,
    },
    PaperRow {
        name: "Evaluated views (TARGET)",
        proposed: "577 ± 39",
        standard: "38.0 ± 1.2",
        source: T2,
    },
    PaperRow {
        name: "  of which exactly (TARGET)",
        proposed: "-",
        standard: "-",
        source: NONE,
    },
    PaperRow {
        name: "Generated views (EXPLOR.)",
        proposed: "573 ± 462",
        standard: "688 ± 434",
        source: T2,
    },
    PaperRow {
        name: "Evaluated views (EXPLOR.)",
        proposed: "437 ± 328",
        standard: "520 ± 259",
        source: T2,
    },
    PaperRow {
        name: "  of which exactly (EXPLOR.)",
        proposed: "-",
        standard: "-",
        source: NONE,
    },
    PaperRow {
        name: "NBVs (TARGET / EXPLOR.)",
        proposed: "2 / 2-3",
        standard: "2 / 2-3",
        source: TEXT,
    },
    PaperRow {
        name: "Unknown POI voxels (initial -> final)",
        proposed: "-",
        standard: "-",
        source: NONE,
    },
    PaperRow {
        name: "Contacts",
        proposed: "-",
        standard: "-",
        source: NONE,
    },
    PaperRow {
        name: "Termination",
        proposed: "g < g_th",
        standard: "g < g_th",
        source: TEXT,
    },
    PaperRow {
        name: "Wall time (s)",
        proposed: "-",
        standard: "-",
        source: NONE,
    },
];

/// The paper's row named `name`, if [`TABLE_II`] has it.
pub fn paper_row(name: &str) -> Option<&'static PaperRow> {
    TABLE_II.iter().find(|r| r.name == name)
}

/// Like [`render_table`], with the paper's column of each run's method right
/// after the run's column (headed `paper`): the cells of [`TABLE_II`]
/// (Scenario 1's numbers, whatever scene the runs used).
pub fn render_table_beside_paper(columns: &[(Method, TableColumn<'_>)]) -> String {
    let plain: Vec<TableColumn<'_>> = columns.iter().map(|c| c.1).collect();
    let ours = table_rows(&plain);
    let mut labels = Vec::new();
    for (m, c) in columns {
        labels.push(c.label.to_string());
        labels.push(format!("paper ({})", m.name()));
    }
    let rows: Vec<(String, Vec<String>)> = ours
        .into_iter()
        .map(|(name, cells)| {
            let paper = paper_row(&name);
            let mut out = Vec::with_capacity(2 * cells.len());
            for ((m, _), c) in columns.iter().zip(cells) {
                out.push(c);
                out.push(paper.map_or("-", |p| p.cell(*m)).to_string());
            }
            (name, out)
        })
        .collect();
    render_rows(&labels, &rows)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use nbv_core::RunReport;

    fn empty_report() -> RunReport {
        RunReport {
            initial_scan_s: 12.5,
            initial_frames: 4,
            initial_rejected_frames: 0,
            initial_unknown_poi_voxels: 100,
            iterations: Vec::new(),
            termination: nbv_core::Termination::MaxIterations,
            contacts: 0,
            failures: Vec::new(),
            wall_s: 3.0,
        }
    }

    #[test]
    fn every_row_has_the_papers_cell() {
        let report = empty_report();
        let col = TableColumn {
            label: "proposed",
            report: &report,
            target_primitives: 7,
            exploration_primitives: 3,
        };
        let ours = table_rows(&[col]);
        assert_eq!(ours.len(), TABLE_II.len());
        for ((name, _), paper) in ours.iter().zip(TABLE_II.iter()) {
            assert_eq!(name, paper.name, "the paper's rows follow ours");
        }
        // Table II's numbers, as printed.
        let p = |n: &str| paper_row(n).unwrap();
        assert_eq!(
            p("Movement primitives (TARGET / EXPLOR.)").cell(Method::Standard),
            "47"
        );
        assert_eq!(
            p("Generated views (TARGET)").cell(Method::Proposed),
            "53184"
        );
        assert_eq!(
            p("Evaluated views (TARGET)").cell(Method::Standard),
            "38.0 ± 1.2"
        );
        assert_eq!(p("WalkTo (robot s)").cell(Method::Proposed), "86.6 ± 30.1");
    }

    #[test]
    fn the_paper_column_follows_each_run() {
        let report = empty_report();
        let col = |label| TableColumn {
            label,
            report: &report,
            target_primitives: 7,
            exploration_primitives: 3,
        };
        let t = render_table_beside_paper(&[
            (Method::Proposed, col("proposed")),
            (Method::Standard, col("standard")),
        ]);
        let lines: Vec<&str> = t.lines().collect();
        let header: Vec<&str> = lines[0].split(" | ").map(str::trim).collect();
        assert_eq!(
            header[1..],
            [
                "proposed",
                "paper (proposed)",
                "standard",
                "paper (standard)"
            ]
        );
        let row = |name: &str| -> Vec<String> {
            lines
                .iter()
                .find(|l| l.starts_with(name))
                .unwrap()
                .split(" | ")
                .skip(1)
                .map(|c| c.trim().to_string())
                .collect()
        };
        assert_eq!(
            row("InitialScan"),
            ["12.5", "80.1 ± 0.4", "12.5", "80.5 ± 0.1"]
        );
        assert_eq!(row("Movement primitives"), ["7 / 3", "321", "7 / 3", "47"]);
        let w = lines[0].chars().count();
        assert!(lines.iter().all(|l| l.chars().count() == w), "{t}");
    }
}
