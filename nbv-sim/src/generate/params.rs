//! The generator's parameters: ranges drawn from, their defaults, and the
//! domain checks that turn bad values into [`GenerateError::Invalid`].

use super::GenerateError;
use std::f64::consts::FRAC_PI_4;

/// Parameters of [`generate`](fn@super::generate). Ranges `[lo, hi]` are drawn uniformly
/// (integers inclusive); lengths in metres, angles in radians. Of the
/// clutter counts (`panels`, `benches`, `tables`, `screens`), the first `lo`
/// objects must find room ([`GenerateError::Layout`] otherwise); the rest
/// up to the drawn count are placed where room is left and dropped where not.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneratorParams {
    /// Arena extent along x (default [3.0, 4.5] m).
    pub arena_width: [f64; 2],
    /// Arena extent along y (default [2.5, 3.5] m).
    pub arena_depth: [f64; 2],
    /// Wall height (default [0.3, 0.5] m; the camera of a standing NAO is at about 0.5 m).
    pub wall_height: [f64; 2],
    /// Wall thickness (default 0.02 m).
    pub wall_thickness: f64,
    /// Number of openings in the walls (default [0, 2]; at least one for
    /// [`PoiPlacement::OutsideOpening`](super::PoiPlacement::OutsideOpening)).
    pub openings: [usize; 2],
    /// Opening width (default [0.5, 0.8] m).
    pub opening_width: [f64; 2],
    /// Weights of the POI placements, in the order of [`PoiPlacement`](super::PoiPlacement)
    /// (default [0.35, 0.25, 0.25, 0.15]).
    pub placement_weights: [f64; 4],
    /// POI radius `r_poi` (default [0.3, 0.5] m).
    pub poi_radius: [f64; 2],
    /// Height of the stand the POI object sits on (default [0.1, 0.4] m).
    pub stand_height: [f64; 2],
    /// Distance of an outside POI's centre from the wall's outer face (default [0.6, 0.9] m).
    pub outside_distance: [f64; 2],
    /// Height of a sealed POI's pen (default [0.7, 0.9] m).
    pub pen_height: [f64; 2],
    /// Number of extra panels (default [0, 2]).
    pub panels: [usize; 2],
    /// Panel width (default [0.6, 1.4] m).
    pub panel_width: [f64; 2],
    /// Panel height (default [0.6, 0.9] m).
    pub panel_height: [f64; 2],
    /// Number of low benches (default [0, 2]).
    pub benches: [usize; 2],
    /// Bench height (default [0.15, 0.25] m).
    pub bench_height: [f64; 2],
    /// Number of empty legged tables (default [0, 1]).
    pub tables: [usize; 2],
    /// Table height (default [0.3, 0.5] m).
    pub table_height: [f64; 2],
    /// Number of triangle-mesh screens, a board on two legs (default [0, 1]).
    pub screens: [usize; 2],
    /// Screen board bottom and top heights (default [0.3, 0.7] m).
    pub screen_span: [f64; 2],
    /// Free distance around the start feet pose, from its centre to any
    /// object's footprint (default 0.45 m).
    pub start_clearance: f64,
    /// Least distance from the start to the POI centre, in the plane (default 1.2 m).
    pub min_start_distance: f64,
    /// Spread of the start heading around the direction to the POI, +- (default pi/4).
    pub heading_spread: f64,
    /// Free gap between clutter footprints and other objects (default 0.35 m).
    pub clutter_gap: f64,
    /// Map volume margin around the arena walls in x and y (default 1.5 m).
    pub volume_margin: f64,
    /// Map volume bottom (default -0.35 m) and top (default 1.4 m), z.
    pub volume_z: [f64; 2],
    /// Rejection-sampling attempts per object before [`GenerateError::Layout`] (default 300).
    pub attempts: usize,
}

impl Default for GeneratorParams {
    fn default() -> Self {
        Self {
            arena_width: [3.0, 4.5],
            arena_depth: [2.5, 3.5],
            wall_height: [0.3, 0.5],
            wall_thickness: 0.02,
            openings: [0, 2],
            opening_width: [0.5, 0.8],
            placement_weights: [0.35, 0.25, 0.25, 0.15],
            poi_radius: [0.3, 0.5],
            stand_height: [0.1, 0.4],
            outside_distance: [0.6, 0.9],
            pen_height: [0.7, 0.9],
            panels: [0, 2],
            panel_width: [0.6, 1.4],
            panel_height: [0.6, 0.9],
            benches: [0, 2],
            bench_height: [0.15, 0.25],
            tables: [0, 1],
            table_height: [0.3, 0.5],
            screens: [0, 1],
            screen_span: [0.3, 0.7],
            start_clearance: 0.45,
            min_start_distance: 1.2,
            heading_spread: FRAC_PI_4,
            clutter_gap: 0.35,
            volume_margin: 1.5,
            volume_z: [-0.35, 1.4],
            attempts: 300,
        }
    }
}

impl GeneratorParams {
    /// Checks every parameter's domain.
    pub fn validate(&self) -> Result<(), GenerateError> {
        let bad = |parameter: &'static str, message: String| GenerateError::Invalid {
            parameter,
            message,
        };
        let ranges: [(&'static str, [f64; 2]); 14] = [
            ("arena_width", self.arena_width),
            ("arena_depth", self.arena_depth),
            ("wall_height", self.wall_height),
            ("opening_width", self.opening_width),
            ("poi_radius", self.poi_radius),
            ("stand_height", self.stand_height),
            ("outside_distance", self.outside_distance),
            ("pen_height", self.pen_height),
            ("panel_width", self.panel_width),
            ("panel_height", self.panel_height),
            ("bench_height", self.bench_height),
            ("table_height", self.table_height),
            ("screen_span", self.screen_span),
            ("volume_z", self.volume_z),
        ];
        for (name, [lo, hi]) in ranges {
            if !lo.is_finite() || !hi.is_finite() {
                return Err(bad(name, format!("must be finite, got [{lo}, {hi}]")));
            }
            if name != "volume_z" && lo <= 0.0 {
                return Err(bad(name, format!("must be positive, got [{lo}, {hi}]")));
            }
            if lo > hi || (name == "volume_z" && lo >= hi) {
                return Err(bad(
                    name,
                    format!("lower bound must be below the upper, got [{lo}, {hi}]"),
                ));
            }
        }
        if self
            .placement_weights
            .iter()
            .any(|w| !w.is_finite() || *w < 0.0)
        {
            return Err(bad(
                "placement_weights",
                format!("must be finite and >= 0, got {:?}", self.placement_weights),
            ));
        }
        if !self.heading_spread.is_finite() || self.heading_spread < 0.0 {
            return Err(bad(
                "heading_spread",
                format!("must be finite and >= 0, got {}", self.heading_spread),
            ));
        }
        if self.placement_weights.iter().sum::<f64>() <= 0.0 {
            return Err(bad(
                "placement_weights",
                format!(
                    "at least one weight must be positive, got {:?}",
                    self.placement_weights
                ),
            ));
        }
        if self.volume_z[0] > 0.0 {
            return Err(bad(
                "volume_z",
                format!(
                    "the volume must contain the floor (bottom <= 0), got {:?}",
                    self.volume_z
                ),
            ));
        }
        for (name, v, allow_zero) in [
            ("wall_thickness", self.wall_thickness, false),
            ("start_clearance", self.start_clearance, false),
            ("min_start_distance", self.min_start_distance, true),
            ("clutter_gap", self.clutter_gap, true),
            ("volume_margin", self.volume_margin, true),
        ] {
            if !v.is_finite() || v < 0.0 || (!allow_zero && v == 0.0) {
                let need = if allow_zero { ">= 0" } else { "positive" };
                return Err(bad(name, format!("must be finite and {need}, got {v}")));
            }
        }
        for (name, [lo, hi]) in [
            ("openings", self.openings),
            ("panels", self.panels),
            ("benches", self.benches),
            ("tables", self.tables),
            ("screens", self.screens),
        ] {
            if lo > hi {
                return Err(bad(
                    name,
                    format!("lower bound must not exceed the upper, got [{lo}, {hi}]"),
                ));
            }
        }
        if self.screen_span[1] - self.screen_span[0] < 0.1 {
            return Err(bad(
                "screen_span",
                format!(
                    "the board must be at least 10 cm tall, got {:?}",
                    self.screen_span
                ),
            ));
        }
        if self.attempts == 0 {
            return Err(bad("attempts", "must be at least 1".into()));
        }
        // The widest opening must fit in the shortest wall with 0.3 m to each corner.
        let shortest = self.arena_width[0].min(self.arena_depth[0]);
        if self.openings[1] > 0 && self.opening_width[1] + 0.6 > shortest {
            return Err(bad(
                "opening_width",
                format!(
                    "an opening of {} m does not fit in a {} m wall with 0.3 m to each corner",
                    self.opening_width[1], shortest
                ),
            ));
        }
        if self.placement_weights[1] > 0.0 && self.openings[1] == 0 {
            return Err(bad(
                "openings",
                "the outside_opening placement has weight > 0 but no opening is allowed".into(),
            ));
        }
        Ok(())
    }
}
