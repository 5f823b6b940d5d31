//! Derived maps of Section III-C and III-E: M2D, MU (and through
//! [`GroundMaps::from_m2d_mu`] the frontier of eq. (7) and M2D^e), the
//! collision grid M'3D, and the number of unknown voxels in a sphere
//! (Fig. 11).
//!
//! These override the provided methods of [`nbv_core::VolumeMap`] and
//! follow the rules of [`nbv_core::derived`]: a voxel belongs to a 2D cell
//! (or a cell of M'3D) when its centre lies in the cell, and counts when
//! its centre's z lies in `[z_min, z_max]`, or when it is occupied and its
//! centre lies in the low-obstacle layer `[z_low, z_min)`
//! ([`GroundMapParams::counts`]). Only voxels of the grid are
//! considered; voxels whose centre lies in one of [`RobotRegions::free`]
//! (the robot's body now) count as empty, and unknown voxels in one of
//! [`RobotRegions::blind`] (what the body has swept) count as empty, by the
//! one rule of [`nbv_core::region_counts_as_empty`]. The scans read the
//! block summaries first: an unallocated block is all unknown and an
//! all-empty block contributes nothing, so only mixed blocks are read voxel
//! by voxel. Both maps are computed in parallel over rows of cells; the
//! output is a pure function of the map (no reduction order issues).

use crate::volume::{TsdfVolume, BLOCK_SHIFT, HAS_OCCUPIED, HAS_UNKNOWN, NO_BLOCK};
use nbv_core::derived::{check_inputs, collision_dims, plane_dims};
use nbv_core::nalgebra::{Point2, Point3};
use nbv_core::{
    region_counts_as_empty, FreeRegion, Grid2D, GroundMapParams, GroundMaps, MapError,
    RobotRegions, VoxelGrid,
};
use rayon::prelude::*;
use std::ops::Range;

impl TsdfVolume {
    /// World coordinate of voxel centre `i` along axis `a` (the same
    /// expression as [`TsdfVolume::voxel_center`]).
    #[inline]
    fn center_coord(&self, a: usize, i: usize) -> f64 {
        self.origin[a] + (i as f64 + 0.5) * self.cfg.voxel_size
    }

    /// For each of `n` cells of size `cell` starting at `start` along axis
    /// `a`, the range of voxels whose centre falls in it, with the cell
    /// lookup of [`Grid2D::cell_of`] / [`VoxelGrid::cell_of`] (floor of the
    /// offset over the cell size), so that both agree on every voxel.
    fn cell_ranges(&self, a: usize, start: f64, cell: f64, n: usize) -> Vec<Range<usize>> {
        let mut out = vec![0..0; n];
        for i in 0..self.dims[a] {
            let f = ((self.center_coord(a, i) - start) / cell).floor();
            if f >= 0.0 && f < n as f64 {
                let r = &mut out[f as usize];
                if r.start == r.end {
                    *r = i..i + 1;
                } else {
                    r.end = i + 1;
                }
            }
        }
        out
    }

    /// Voxel range along axis `a` of the centres in the closed `[lo, hi]`.
    pub(crate) fn closed_range(&self, a: usize, lo: f64, hi: f64) -> Range<usize> {
        let mut first = usize::MAX;
        let mut end = 0;
        // The range is contiguous; find it by a scan (dims is at most a few thousand).
        for i in 0..self.dims[a] {
            let c = self.center_coord(a, i);
            if c >= lo && c <= hi {
                first = first.min(i);
                end = i + 1;
            }
        }
        if first == usize::MAX {
            0..0
        } else {
            first..end
        }
    }

    /// Summary bits (`HAS_UNKNOWN`, `HAS_OCCUPIED`) of the voxels in a box of
    /// voxel ranges, with free regions counted as empty. Stops early once
    /// every bit of `enough` is set.
    fn scan(
        &self,
        xr: &Range<usize>,
        yr: &Range<usize>,
        zr: &Range<usize>,
        regions: &[FreeRegion],
        blind: &[FreeRegion],
        enough: u8,
    ) -> u8 {
        // `enough == 0` means: stop at the first bit set.
        let done = |f: u8| {
            if enough == 0 {
                f != 0
            } else {
                f & enough == enough
            }
        };
        let mut flags = 0u8;
        if xr.is_empty() || yr.is_empty() || zr.is_empty() {
            return 0;
        }
        // Only the regions that may hold a voxel centre of this cell (a
        // walk's swept regions are many; a cell meets a few).
        let (local_free, local_blind);
        let (regions, blind) = if regions.is_empty() && blind.is_empty() {
            (regions, blind)
        } else {
            let lo = self.voxel_center(xr.start as i64, yr.start as i64, zr.start as i64);
            let hi = self.voxel_center(xr.end as i64 - 1, yr.end as i64 - 1, zr.end as i64 - 1);
            let pick = |rs: &[FreeRegion]| -> Vec<FreeRegion> {
                rs.iter()
                    .filter(|r| r.meets_box(&lo, &hi))
                    .copied()
                    .collect()
            };
            local_free = pick(regions);
            local_blind = pick(blind);
            (&local_free[..], &local_blind[..])
        };
        let vs = self.cfg.voxel_size;
        let bx = (xr.start >> BLOCK_SHIFT)..=((xr.end - 1) >> BLOCK_SHIFT);
        let by = (yr.start >> BLOCK_SHIFT)..=((yr.end - 1) >> BLOCK_SHIFT);
        let bz = (zr.start >> BLOCK_SHIFT)..=((zr.end - 1) >> BLOCK_SHIFT);
        for bk in bz {
            for bj in by.clone() {
                for bi in bx.clone() {
                    let b = self.block_linear(bi, bj, bk);
                    let s = self.summary[b];
                    // The part of the scan box inside this block.
                    let sub = |r: &Range<usize>, bb: usize| {
                        let lo = (bb << BLOCK_SHIFT).max(r.start);
                        let hi = ((bb + 1) << BLOCK_SHIFT).min(r.end);
                        lo..hi
                    };
                    // Regions only turn voxels empty: a block that can set
                    // no new bit (no new bit of `enough`, when given) is
                    // skipped whether a region meets it or not.
                    if s == 0 || (s | flags) == flags || (enough != 0 && s & enough & !flags == 0) {
                        continue;
                    }
                    let (sx, sy, sz) = (sub(xr, bi), sub(yr, bj), sub(zr, bk));
                    let in_region = !(regions.is_empty() && blind.is_empty()) && {
                        let lo =
                            self.voxel_center(sx.start as i64, sy.start as i64, sz.start as i64);
                        let hi = self.voxel_center(
                            sx.end as i64 - 1,
                            sy.end as i64 - 1,
                            sz.end as i64 - 1,
                        );
                        regions.iter().chain(blind).any(|r| r.meets_box(&lo, &hi))
                    };
                    if !in_region && self.index[b] == NO_BLOCK {
                        flags |= HAS_UNKNOWN;
                        if done(flags) {
                            return flags;
                        }
                        continue;
                    }
                    let slot = self.index[b];
                    for k in sz.clone() {
                        for j in sy.clone() {
                            for i in sx.clone() {
                                let v = if slot == NO_BLOCK {
                                    Default::default()
                                } else {
                                    self.voxel_in_grid(i, j, k)
                                };
                                if in_region {
                                    let c = Point3::new(
                                        self.origin.x + (i as f64 + 0.5) * vs,
                                        self.origin.y + (j as f64 + 0.5) * vs,
                                        self.origin.z + (k as f64 + 0.5) * vs,
                                    );
                                    if region_counts_as_empty(regions, blind, &c, v.weight == 0) {
                                        continue;
                                    }
                                }
                                if v.weight == 0 {
                                    flags |= HAS_UNKNOWN;
                                } else if v.tsdf < 0 {
                                    flags |= HAS_OCCUPIED;
                                }
                                if done(flags) {
                                    return flags;
                                }
                            }
                        }
                    }
                }
            }
        }
        flags
    }

    /// The free and blind regions of `regions` that may contain a voxel centre of
    /// the voxel ranges (a row of cells): the scans then test only those
    /// (a walk's swept regions number in the hundreds).
    fn regions_meeting(
        &self,
        regions: &RobotRegions,
        xr: &Range<usize>,
        yr: &Range<usize>,
        zr: &Range<usize>,
    ) -> (Vec<FreeRegion>, Vec<FreeRegion>) {
        if xr.is_empty() || yr.is_empty() || zr.is_empty() {
            return (Vec::new(), Vec::new());
        }
        let lo = self.voxel_center(xr.start as i64, yr.start as i64, zr.start as i64);
        let hi = self.voxel_center(xr.end as i64 - 1, yr.end as i64 - 1, zr.end as i64 - 1);
        let pick = |rs: &[FreeRegion]| -> Vec<FreeRegion> {
            rs.iter()
                .filter(|r| r.meets_box(&lo, &hi))
                .copied()
                .collect()
        };
        (pick(&regions.free), pick(&regions.blind))
    }

    /// The voxel ranges along z of the band `[z_min, z_max]` and of the
    /// low-obstacle layer `[z_low, z_min)` (empty when the layer is off).
    fn band_and_low(&self, p: &GroundMapParams) -> (Range<usize>, Range<usize>) {
        let band = self.closed_range(2, p.z_min, p.z_max);
        let low = if p.z_low < p.z_min {
            let r = self.closed_range(2, p.z_low, p.z_min);
            // A centre at exactly z_min belongs to the band.
            let end = if band.is_empty() {
                r.end
            } else {
                r.end.min(band.start)
            };
            r.start..end.max(r.start)
        } else {
            0..0
        };
        (band, low)
    }

    pub(crate) fn ground_maps_impl(
        &self,
        p: &GroundMapParams,
        regions: &RobotRegions,
    ) -> Result<GroundMaps, MapError> {
        check_inputs(p, regions)?;
        let (w, h) = plane_dims(&self.grid_bounds(), p.cell)?;
        let o = Point2::new(self.origin.x, self.origin.y);
        let (zr, low) = self.band_and_low(p);
        let xr = self.cell_ranges(0, o.x, p.cell, w);
        let yrs = self.cell_ranges(1, o.y, p.cell, h);
        let mut flags = vec![0u8; w * h];
        let zall = hull(&low, &zr);
        flags.par_chunks_mut(w).enumerate().for_each(|(j, row)| {
            let (free, blind) = self.regions_meeting(regions, &(0..self.dims[0]), &yrs[j], &zall);
            for (i, f) in row.iter_mut().enumerate() {
                *f = self.scan(
                    &xr[i],
                    &yrs[j],
                    &zr,
                    &free,
                    &blind,
                    HAS_UNKNOWN | HAS_OCCUPIED,
                );
                if *f & HAS_OCCUPIED == 0 && !low.is_empty() {
                    *f |= self.scan(&xr[i], &yrs[j], &low, &free, &blind, HAS_OCCUPIED)
                        & HAS_OCCUPIED;
                }
            }
        });
        let m2d = Grid2D {
            origin: o,
            cell: p.cell,
            width: w,
            height: h,
            data: flags.iter().map(|&f| f != 0).collect(),
        };
        let mu = Grid2D {
            origin: o,
            cell: p.cell,
            width: w,
            height: h,
            data: flags.iter().map(|&f| f == HAS_UNKNOWN).collect(),
        };
        Ok(GroundMaps::from_m2d_mu(m2d, mu, p.dilation))
    }

    pub(crate) fn collision_grid_impl(
        &self,
        p: &GroundMapParams,
        regions: &RobotRegions,
    ) -> Result<VoxelGrid, MapError> {
        check_inputs(p, regions)?;
        let [w, h, nz] = collision_dims(&self.grid_bounds(), p)?;
        let origin = Point3::new(self.origin.x, self.origin.y, p.collision_floor());
        let mut grid = VoxelGrid::new(origin, p.cell, [w, h, nz])
            .map_err(|e| MapError::invalid_parameter_from("ground map parameters", e))?;
        let xr = self.cell_ranges(0, origin.x, p.cell, w);
        let yrs = self.cell_ranges(1, origin.y, p.cell, h);
        let zrs = self.cell_ranges(2, origin.z, p.cell, nz);
        let (band, low) = self.band_and_low(p);
        let clip = |zc: &Range<usize>, r: &Range<usize>| {
            let (a, b) = (zc.start.max(r.start), zc.end.min(r.end));
            a..b.max(a)
        };
        grid.data
            .par_chunks_mut(w)
            .enumerate()
            .for_each(|(row, out)| {
                let (j, k) = (row % h, row / h);
                let zr = clip(&zrs[k], &band);
                let zl = clip(&zrs[k], &low);
                let (free, blind) =
                    self.regions_meeting(regions, &(0..self.dims[0]), &yrs[j], &hull(&zl, &zr));
                for (i, c) in out.iter_mut().enumerate() {
                    *c = self.scan(&xr[i], &yrs[j], &zr, &free, &blind, 0) != 0
                        || (!zl.is_empty()
                            && self.scan(&xr[i], &yrs[j], &zl, &free, &blind, HAS_OCCUPIED)
                                & HAS_OCCUPIED
                                != 0);
                }
            });
        Ok(grid)
    }

    pub(crate) fn unknown_in_sphere_impl(&self, center: Point3<f64>, radius: f64) -> usize {
        if !(center.iter().all(|v| v.is_finite()) && radius.is_finite() && radius > 0.0) {
            return 0;
        }
        let m = radius + self.cfg.voxel_size;
        let xr = self.closed_range(0, center.x - m, center.x + m);
        let yr = self.closed_range(1, center.y - m, center.y + m);
        let zr = self.closed_range(2, center.z - m, center.z + m);
        let r2 = radius * radius;
        zr.into_par_iter()
            .map(|k| {
                let mut n = 0usize;
                for j in yr.clone() {
                    for i in xr.clone() {
                        let c = self.voxel_center(i as i64, j as i64, k as i64);
                        if (c - center).norm_squared() < r2
                            && self.voxel_in_grid(i, j, k).weight == 0
                        {
                            n += 1;
                        }
                    }
                }
                n
            })
            .sum()
    }
}

/// The smallest range holding both ranges (either may be empty): the voxels
/// along z that a scan of the low-obstacle layer and the band together
/// reads, for picking the regions that may meet them.
fn hull(a: &Range<usize>, b: &Range<usize>) -> Range<usize> {
    match (a.is_empty(), b.is_empty()) {
        (true, _) => b.clone(),
        (_, true) => a.clone(),
        _ => a.start.min(b.start)..a.end.max(b.end),
    }
}
