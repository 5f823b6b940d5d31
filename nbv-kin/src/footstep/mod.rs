//! Footstep planning on the 2D map (PlanWalkTo, Section III-E).
