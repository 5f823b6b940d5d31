//! What Algorithm 1's loop carries from one iteration to the next, as a
//! value that can be saved and resumed from ([`PlannerState`]).

use super::memory::FruitlessMemory;
use super::RunReport;
use crate::candidate::Behavior;
use serde::{Deserialize, Serialize};

/// The planner's state between two iterations of Algorithm 1's loop (line
/// 3): everything the next iteration reads that is not in the map or the
/// executor. [`crate::Planner::start`] makes it (lines 1-2),
/// [`crate::Planner::step`] advances it by one iteration,
/// [`crate::Planner::resume`] runs it to the end.
///
/// It is plain data (serde): save it after an iteration, together with the
/// map (`nbv_tsdf::TsdfVolume::save`) and the executor's own state (for the
/// simulated NAO, `SimulatedNao::state`), and a planner built later on the
/// loaded map and the restored executor goes on exactly as the first one
/// would have: same candidates, same choices, same report (wall times
/// aside). The planner holds nothing else across iterations (its candidate
/// and gain buffers are scratch).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlannerState {
    /// Algorithm 1's `behavior` for the next iteration.
    pub(crate) behavior: Behavior,
    /// Executor failures in a row (reset by an observed view).
    pub(crate) consecutive_failures: usize,
    /// The no-repeat memory (module `memory`).
    pub(crate) memory: FruitlessMemory,
    /// The report so far; its `termination` is final once `finished`
    /// (before that it reads `MaxIterations`), its `wall_s` is the wall
    /// time spent so far.
    pub(crate) report: RunReport,
    /// Whether the run has ended.
    pub(crate) finished: bool,
}

impl PlannerState {
    /// The behaviour the next iteration runs in.
    pub fn behavior(&self) -> Behavior {
        self.behavior
    }

    /// The 0-based index of the next iteration (= iterations done).
    pub fn next_iteration(&self) -> usize {
        self.report.iterations.len()
    }

    /// Executor failures in a row so far (the count that
    /// `PlannerConfig::max_consecutive_failures` bounds).
    pub fn consecutive_failures(&self) -> usize {
        self.consecutive_failures
    }

    /// Candidates remembered as fruitless (see the planner's `memory`
    /// module).
    pub fn remembered(&self) -> usize {
        self.memory.len()
    }

    /// The report so far: the initial scan and every iteration done. Its
    /// `termination` is meaningful once [`Self::is_finished`]; its `wall_s`
    /// is the wall time spent so far, seconds.
    pub fn report(&self) -> &RunReport {
        &self.report
    }

    /// Whether the run has ended ([`crate::Planner::step`] does nothing more).
    pub fn is_finished(&self) -> bool {
        self.finished
    }
}
