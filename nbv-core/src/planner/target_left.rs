//! Whether exploring can still serve the POI: the check that ends
//! EXPLORATION once no TARGET view is left (an extension of Algorithm 1,
//! [`PlannerConfig::explore_only_for_target_views`]).
//!
//! The paper gives EXPLORATION one purpose: the robot "explores other
//! unknown parts of the environment, attempting to find new paths that may
//! enable observation of the POI" (Section III-A). The listing ends it only
//! when every EXPLORATION gain is below `g_th` (lines 14-15), that is when
//! the whole reachable map is observed. In a room larger than the sensor's
//! range that takes many views after the POI is done with: on generated
//! scenes both methods ran to the iteration cap of 30 with the POI's
//! reconstruction finished after the first TARGET NBVs.
//!
//! The check, at the start of each EXPLORATION iteration:
//!
//! 1. GenPOIViewPoses gives the TARGET views (no FilterPoses: a view whose
//!    feet stand on unknown ground may become usable once that ground is
//!    seen, which is what exploring does).
//! 2. A view stays *open* when its feet lie in a cell connected
//!    (4-neighbours) to the robot's cell through cells that are not within
//!    `r_e` ([`GroundMapParams::dilation`](crate::GroundMapParams)) of a
//!    cell known to be blocked (one that holds an observed occupied voxel
//!    in `[z_low, z_max]`), the feet cell included. Those cells stay
//!    blocked in M2D^e while the obstacle stays in the map, however much
//!    unknown space exploring turns free, so FilterPoses, which
//!    keeps only feet on free cells of M2D^e connected through free cells
//!    of M2D^e, could never keep such a view; every other cell (free, or
//!    unknown and so perhaps free) may yet pass. Feet behind closed,
//!    observed walls (inside a sealed pen) or beside an observed obstacle
//!    are not open.
//! 3. The open views are scored with the planner's own [`GainEvaluator`]
//!    ([`GainEvaluator::prospective_target`]: the TARGET rule, without what
//!    only the unknown space near the camera hides), in decreasing order of
//!    their TARGET bounds ([`GainEvaluator::bounds`]; views bounded below
//!    `g_th` are not scored), in batches of 32, 64, 128, ... until one has
//!    a score of at least `g_th`.
//!
//! When none has, the run ends with [`Termination::NoTargetViewLeft`]:
//! no place the robot could still get to shows enough of the POI's unknown
//! space. The TARGET rule passes through unknown voxels outside the POI
//! sphere (eq. 10), so a view's gain already assumes that every unknown
//! occluder turns out empty, and the prospective score drops the one place
//! where RayCastGain does not (unknown space within the sensor's near
//! limit, which scores a ray 0): observing the unknown space can only
//! lower it. (It can rise where an unknown voxel inside the sphere turns
//! out empty and a farther unknown one is counted at a larger distance;
//! the check uses the scores as they are.)

use super::lazy;
use super::report::TargetViewsLeft;
use super::steps::{secs, Iteration};
use super::Planner;
use crate::candidate::{Behavior, Candidate};
use crate::error::PlannerError;
use crate::geom::FeetPose;
use crate::grid::{Connectivity, GroundMaps};
use crate::traits::{Fusion, GainEvaluator, MotionExecutor, ViewGenerator};
use std::time::Instant;

/// Views scored in the first batch; each later batch is twice as large.
const FIRST_BATCH: usize = 32;

/// Keeps the views whose feet the robot at `feet` could still reach on
/// `ground` with M2D dilated by `dilation` cells (item 2 of the module
/// docs); none when the robot's own cell is blocked or outside the maps.
pub(crate) fn retain_open(
    ground: &GroundMaps,
    feet: FeetPose,
    dilation: usize,
    views: &mut Vec<Candidate>,
) {
    let conn = Connectivity::new(&ground.known_blocked().dilated(dilation));
    match conn.label_at(feet.x, feet.y) {
        Some(here) => views.retain(|c| conn.label_at(c.feet.x, c.feet.y) == Some(here)),
        None => views.clear(),
    }
}

impl<M, G, E, X> Planner<M, G, E, X>
where
    M: Fusion,
    G: ViewGenerator<M>,
    E: GainEvaluator<M>,
    X: MotionExecutor<M>,
{
    /// The check of the module docs on the iteration's maps; records what
    /// it found and its wall time in `it.rec`.
    pub(super) fn target_views_left(
        &self,
        it: &mut Iteration,
    ) -> Result<TargetViewsLeft, PlannerError> {
        let t = Instant::now();
        let ctx = it.maps.context(&self.map, &self.poi);
        let mut views = Vec::new();
        self.generator.generate(&ctx, Behavior::Target, &mut views);
        super::steps::check_candidates(&views)?;
        let generated = views.len();
        retain_open(
            ctx.ground,
            ctx.feet,
            self.config.ground.dilation,
            &mut views,
        );
        let open = views.len();
        let mut bounds = Vec::new();
        self.evaluator
            .bounds(&ctx, Behavior::Target, &views, &mut bounds);
        if bounds.len() != views.len() {
            return Err(PlannerError::evaluator(format!(
                "{} bounds for {} TARGET views",
                bounds.len(),
                views.len()
            )));
        }
        let g_th = self.config.gain_threshold;
        lazy::check_bounds(&bounds)?;
        // Views that may reach g_th, by decreasing bound (then index).
        let mut order: Vec<usize> = (0..open).filter(|&i| bounds[i] >= g_th).collect();
        order.sort_by(|&a, &b| bounds[b].total_cmp(&bounds[a]).then(a.cmp(&b)));
        let bounded_above = order.len();
        let (mut evaluated, mut best_gain, mut found) = (0, 0.0f64, false);
        let (mut batch, mut scores) = (Vec::new(), Vec::new());
        let mut size = FIRST_BATCH;
        let mut rest = order.as_slice();
        while !found && !rest.is_empty() {
            let (now, later) = rest.split_at(size.min(rest.len()));
            rest = later;
            size = size.saturating_mul(2);
            batch.clear();
            batch.extend(now.iter().map(|&i| views[i]));
            self.evaluator.prospective_target(&ctx, &batch, &mut scores);
            lazy::check_exact(now, &scores, &bounds)?;
            for &g in &scores {
                best_gain = best_gain.max(g + 0.0);
                found |= g >= g_th;
            }
            evaluated += now.len();
        }
        let left = TargetViewsLeft {
            generated,
            open,
            bounded_above,
            evaluated,
            best_gain,
            found,
        };
        it.rec.durations_s.target_views_left = secs(t);
        it.rec.target_views_left = Some(left);
        Ok(left)
    }
}
