//! What Algorithm 1's loop carries from one iteration to the next.

use super::memory::FruitlessMemory;
use super::RunReport;
use crate::candidate::Behavior;

/// The planner's state between two iterations of line 3's loop.
#[derive(Debug, Clone)]
pub(crate) struct PlannerState {
    /// Algorithm 1's `behavior` for the next iteration.
    pub(crate) behavior: Behavior,
    /// Executor failures in a row (reset by an observed view).
    pub(crate) consecutive_failures: usize,
    /// The no-repeat memory (module `memory`).
    pub(crate) memory: FruitlessMemory,
    /// The report so far; its `termination` is final once `finished`.
    pub(crate) report: RunReport,
    /// Whether the run has ended.
    pub(crate) finished: bool,
}
