//! The planner's memory of fruitless candidates: how this crate extends
//! Algorithm 1 so that it does not repeat a view that cannot succeed.
//!
//! Algorithm 1 is memoryless: each iteration re-generates, re-scores and
//! re-checks every candidate from the map alone. When a candidate's
//! execution fails (a contact while walking, a failed primitive or
//! observation) nothing in the map changes, so the next iteration picks the
//! same candidate and fails the same way; when a view's observation reveals
//! nothing of what its gain counted (the gain predicted unknown voxels that
//! the sensor cannot resolve from there), its gain stays as high and it is
//! chosen again. Both loop until the iteration cap.
//!
//! The extension (line 12 of the listing, "for candidates by decreasing
//! gain"): a candidate is *remembered* when
//! - its WalkTo / ExecuteMovPrimitive / Observation failed, with the gain it
//!   was chosen with; or
//! - its observation was *fruitless*: the gain the same rule gives for the
//!   same view right after the observation,
//!   [`crate::IterationRecord::gain_after_observation`], is still at least
//!   `1 - repeat_tolerance` of the gain it was chosen with (it revealed less
//!   than that share of the unknown space its gain counted), remembered
//!   with that later gain.
//!
//! Line 12 then skips (does not check, does not execute) a candidate of the
//! same behaviour, the same primitive and the same feet pose (within
//! [`SAME_POSITION`] and [`SAME_HEADING`]) while its gain now lies within
//! `repeat_tolerance` of the remembered gain: the gain is a function of the
//! map along the view's rays, so an unchanged gain means that the map the
//! view looks at has not changed. A skipped candidate is counted in
//! [`crate::IterationRecord::repeats_skipped`]; the candidates after it are
//! checked as usual, so when every candidate above `g_th` is remembered the
//! iteration ends as if they were unreachable (or reaches one below
//! `g_th`, line 13). Once the map along the view changes (its gain moves
//! by more than the tolerance), the candidate may be tried again, and is
//! forgotten.

use crate::candidate::{Behavior, Candidate};
use serde::{Deserialize, Serialize};

/// Two feet positions closer than this are the same candidate, metres.
pub const SAME_POSITION: f64 = 0.01;
/// Two feet headings closer than this are the same candidate, radians.
pub const SAME_HEADING: f64 = 0.01;

/// One remembered candidate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct Remembered {
    behavior: Behavior,
    candidate: Candidate,
    /// The gain the candidate had when remembered.
    gain: f64,
}

/// Candidates whose execution failed or whose observation was fruitless.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub(crate) struct FruitlessMemory {
    entries: Vec<Remembered>,
}

fn same_candidate(a: &Candidate, b: &Candidate) -> bool {
    a.primitive == b.primitive
        && (a.feet.x - b.feet.x).hypot(a.feet.y - b.feet.y) <= SAME_POSITION
        && crate::geom::wrap_angle(a.feet.theta - b.feet.theta).abs() <= SAME_HEADING
}

impl FruitlessMemory {
    /// Remembers `candidate` with `gain` (replacing an entry for the same
    /// candidate).
    pub(crate) fn remember(&mut self, behavior: Behavior, candidate: Candidate, gain: f64) {
        self.entries
            .retain(|e| !(e.behavior == behavior && same_candidate(&e.candidate, &candidate)));
        self.entries.push(Remembered {
            behavior,
            candidate,
            gain,
        });
    }

    /// Whether `candidate`, scored `gain` now, is remembered and its gain
    /// has not moved by more than `tolerance` (a fraction of the
    /// remembered gain). An entry whose gain has moved is forgotten.
    pub(crate) fn blocks(
        &mut self,
        behavior: Behavior,
        candidate: &Candidate,
        gain: f64,
        tolerance: f64,
    ) -> bool {
        let Some(k) = self
            .entries
            .iter()
            .position(|e| e.behavior == behavior && same_candidate(&e.candidate, candidate))
        else {
            return false;
        };
        let then = self.entries[k].gain;
        if (gain - then).abs() <= tolerance * then {
            true
        } else {
            self.entries.swap_remove(k);
            false
        }
    }

    /// Number of remembered candidates.
    pub(crate) fn len(&self) -> usize {
        self.entries.len()
    }
}

/// Whether an observation that left the view's gain at `after` (it was
/// chosen at `predicted`) revealed less than the share `tolerance` of it.
pub(crate) fn is_fruitless(predicted: f64, after: f64, tolerance: f64) -> bool {
    after >= (1.0 - tolerance) * predicted
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::candidate::PrimitiveId;
    use crate::geom::FeetPose;
    use nalgebra::{Isometry3, Point3};

    fn cand(x: f64, theta: f64, prim: u32) -> Candidate {
        Candidate {
            view: Isometry3::identity(),
            feet: FeetPose::new(x, 0.0, theta),
            primitive: PrimitiveId(prim),
            aim: Point3::origin(),
        }
    }

    #[test]
    fn blocks_the_same_candidate_while_its_gain_stays() {
        let mut m = FruitlessMemory::default();
        m.remember(Behavior::Target, cand(1.0, 0.5, 3), 10_000.0);
        // Same candidate, gain within 5 %: blocked.
        assert!(m.blocks(Behavior::Target, &cand(1.005, 0.505, 3), 10_400.0, 0.05));
        // Another primitive, another pose, another behaviour: not blocked.
        assert!(!m.blocks(Behavior::Target, &cand(1.0, 0.5, 4), 10_000.0, 0.05));
        assert!(!m.blocks(Behavior::Target, &cand(1.03, 0.5, 3), 10_000.0, 0.05));
        assert!(!m.blocks(Behavior::Target, &cand(1.0, 0.53, 3), 10_000.0, 0.05));
        assert!(!m.blocks(Behavior::Exploration, &cand(1.0, 0.5, 3), 10_000.0, 0.05));
        assert_eq!(m.len(), 1);
        // The gain moved by more than 5 %: the map changed; forgotten.
        assert!(!m.blocks(Behavior::Target, &cand(1.0, 0.5, 3), 8_000.0, 0.05));
        assert_eq!(m.len(), 0);
        assert!(!m.blocks(Behavior::Target, &cand(1.0, 0.5, 3), 10_000.0, 0.05));
    }

    #[test]
    fn remembering_again_replaces_the_gain() {
        let mut m = FruitlessMemory::default();
        m.remember(Behavior::Target, cand(1.0, 0.0, 1), 10_000.0);
        m.remember(Behavior::Target, cand(1.0, 0.0, 1), 20_000.0);
        assert_eq!(m.len(), 1);
        assert!(m.blocks(Behavior::Target, &cand(1.0, 0.0, 1), 20_000.0, 0.0));
    }

    #[test]
    fn fruitless_means_little_of_the_gain_revealed() {
        assert!(is_fruitless(50_800.0, 50_800.0, 0.05));
        assert!(is_fruitless(50_800.0, 49_000.0, 0.05));
        assert!(!is_fruitless(50_800.0, 40_000.0, 0.05));
        assert!(!is_fruitless(50_800.0, 0.0, 0.05));
    }
}
