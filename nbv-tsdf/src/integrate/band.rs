//! Band mode's block selection (Open3D's near-surface integration): the
//! blocks that some pixel's truncation band overlaps, marked in parallel
//! over rows, eight pixels per AVX2 vector where the CPU has AVX2.

use nbv_core::nalgebra::Vector3;
use std::sync::atomic::{AtomicU8, Ordering};

/// Band mode's block marking: for each surface pixel, the blocks that its
/// truncation band `[d - trunc, d + trunc]` along its ray overlaps (the box
/// of the segment grown by half a voxel, so that every voxel centre that
/// projects to the pixel within the band is covered), in block units.
pub(super) struct BandMarker<'a> {
    /// Per block of the grid: 1 once marked.
    pub(super) marks: &'a [AtomicU8],
    /// Camera centre, block units.
    pub(super) cam_b: Vector3<f32>,
    /// Step of a pixel's ray `R (x, y, 1)` per pixel along u, block units.
    pub(super) du: Vector3<f32>,
    /// Half a voxel, block units.
    pub(super) pad: f32,
    /// Truncation distance, metres.
    pub(super) trunc: f32,
    /// Blocks along x, y, z.
    pub(super) n: [f32; 3],
    /// Linear block index strides along y and z.
    pub(super) sy: usize,
    pub(super) sz: usize,
}

impl BandMarker<'_> {
    /// Marks block `b` (read first: a store would bounce the cache line
    /// between the threads).
    #[inline(always)]
    fn mark(&self, b: usize) {
        let m = &self.marks[b];
        if m.load(Ordering::Relaxed) == 0 {
            m.store(1, Ordering::Relaxed);
        }
    }

    /// Marks the blocks `lo ..= hi` (per axis).
    #[inline(always)]
    fn mark_range(&self, lo: [usize; 3], hi: [usize; 3]) {
        if hi[0] - lo[0] <= 1 && hi[1] - lo[1] <= 1 && hi[2] - lo[2] <= 1 {
            // At most two blocks per axis: the eight corners (some
            // repeated), without loops.
            for z in [lo[2], hi[2]] {
                for y in [lo[1], hi[1]] {
                    let row = z * self.sz + y * self.sy;
                    self.mark(row + lo[0]);
                    self.mark(row + hi[0]);
                }
            }
        } else {
            for bk in lo[2]..=hi[2] {
                for bj in lo[1]..=hi[1] {
                    for bi in lo[0]..=hi[0] {
                        self.mark(bk * self.sz + bj * self.sy + bi);
                    }
                }
            }
        }
    }

    /// Marks the blocks of one image row (`depth`, effective depths) whose
    /// ray at pixel 0 is `row0` (block units).
    pub(super) fn mark_row(&self, depth: &[f32], row0: Vector3<f32>) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            let done = unsafe { self.mark_row_avx2(depth, row0) };
            self.mark_pixels(depth, row0, done);
            return;
        }
        self.mark_pixels(depth, row0, 0);
    }

    /// Block range of pixel `u` with effective depth `d > 0`: `[lo x, lo y,
    /// lo z, hi x, hi y, hi z]`, or `None` when the band misses the grid.
    #[inline(always)]
    fn pixel_range(&self, row0: Vector3<f32>, u: usize, d: f32) -> Option<[usize; 6]> {
        // (u < 2^31: the i32 conversion is one instruction.)
        let ray = row0 + self.du * (u as i32 as f32);
        let a = self.cam_b + ray * (d - self.trunc);
        let b = self.cam_b + ray * (d + self.trunc);
        let mut r = [0usize; 6];
        let mut inside = true;
        for ax in 0..3 {
            // Block range floor(l) ..= floor(h), clamped (the truncating
            // conversion is the floor for values >= 0).
            let n = self.n[ax];
            let l = a[ax].min(b[ax]) - self.pad;
            let h = a[ax].max(b[ax]) + self.pad;
            inside &= h >= 0.0 && l < n;
            // SAFETY: both values are finite (a finite pose and depth) and
            // clamped into [0, n - 1] < 2^31 (values outside are not used).
            unsafe {
                r[ax] = l.clamp(0.0, n - 1.0).to_int_unchecked::<i32>() as usize;
                r[3 + ax] = h.clamp(0.0, n - 1.0).to_int_unchecked::<i32>() as usize;
            }
        }
        inside.then_some(r)
    }

    /// Marks the blocks of pixels `from..` of a row, one pixel at a time.
    pub(super) fn mark_pixels(&self, depth: &[f32], row0: Vector3<f32>, from: usize) {
        let mut last = [usize::MAX; 6];
        for (u, &d) in depth.iter().enumerate().skip(from) {
            if d <= 0.0 {
                continue;
            }
            let Some(r) = self.pixel_range(row0, u, d) else {
                continue;
            };
            // Neighbouring pixels mostly mark the blocks just marked.
            if r.iter().zip(&last).fold(0, |acc, (a, b)| acc | (a ^ b)) == 0 {
                continue;
            }
            last = r;
            self.mark_range([r[0], r[1], r[2]], [r[3], r[4], r[5]]);
        }
    }

    /// Marks the blocks of the pixels of a row in groups of eight, the
    /// ranges computed lane for lane with the arithmetic of
    /// `pixel_range`; a pixel whose range equals its left neighbour's is
    /// skipped. Returns the number of pixels done (a multiple of 8; the
    /// rest is left to `mark_pixels`).
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn mark_row_avx2(&self, depth: &[f32], row0: Vector3<f32>) -> usize {
        use std::arch::x86_64::*;
        let groups = depth.len() / 8;
        let zero = _mm256_setzero_ps();
        let trunc = _mm256_set1_ps(self.trunc);
        let pad = _mm256_set1_ps(self.pad);
        let prev_lane = _mm256_setr_epi32(7, 0, 1, 2, 3, 4, 5, 6);
        let axes = [
            (row0.x, self.du.x, self.cam_b.x, self.n[0]),
            (row0.y, self.du.y, self.cam_b.y, self.n[1]),
            (row0.z, self.du.z, self.cam_b.z, self.n[2]),
        ];
        // The previous group's ranges and validity (lane 7 is the left
        // neighbour of the next group's lane 0).
        let mut prev = [_mm256_set1_epi32(-1); 6];
        let mut prev_ok = _mm256_setzero_si256();
        for g in 0..groups {
            let u0 = g * 8;
            // SAFETY: pixels u0 .. u0 + 8 lie in the row.
            let d = unsafe { _mm256_loadu_ps(depth.as_ptr().add(u0)) };
            let uf = _mm256_add_ps(
                _mm256_set1_ps(u0 as i32 as f32),
                _mm256_setr_ps(0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0),
            );
            let dm = _mm256_sub_ps(d, trunc);
            let dp = _mm256_add_ps(d, trunc);
            let mut ok = _mm256_castps_si256(_mm256_cmp_ps::<_CMP_GT_OQ>(d, zero));
            let mut r = [_mm256_setzero_si256(); 6];
            for (ax, &(r0, du, c, n)) in axes.iter().enumerate() {
                let ray = _mm256_add_ps(_mm256_set1_ps(r0), _mm256_mul_ps(_mm256_set1_ps(du), uf));
                let c = _mm256_set1_ps(c);
                let a = _mm256_add_ps(c, _mm256_mul_ps(ray, dm));
                let b = _mm256_add_ps(c, _mm256_mul_ps(ray, dp));
                let l = _mm256_sub_ps(_mm256_min_ps(a, b), pad);
                let h = _mm256_add_ps(_mm256_max_ps(a, b), pad);
                let nv = _mm256_set1_ps(n);
                let inside = _mm256_and_ps(
                    _mm256_cmp_ps::<_CMP_GE_OQ>(h, zero),
                    _mm256_cmp_ps::<_CMP_LT_OQ>(l, nv),
                );
                ok = _mm256_and_si256(ok, _mm256_castps_si256(inside));
                let top = _mm256_set1_ps(n - 1.0);
                let clamp = |x| _mm256_min_ps(_mm256_max_ps(x, zero), top);
                r[ax] = _mm256_cvttps_epi32(clamp(l));
                r[3 + ax] = _mm256_cvttps_epi32(clamp(h));
            }
            // Same range as the left neighbour (which is valid)?
            let shift = |cur: __m256i, before: __m256i| {
                _mm256_blend_epi32::<1>(
                    _mm256_permutevar8x32_epi32(cur, prev_lane),
                    _mm256_permutevar8x32_epi32(before, prev_lane),
                )
            };
            let mut same = shift(ok, prev_ok);
            for ax in 0..6 {
                same = _mm256_and_si256(same, _mm256_cmpeq_epi32(r[ax], shift(r[ax], prev[ax])));
            }
            prev = r;
            prev_ok = ok;
            let todo = _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_andnot_si256(same, ok)));
            if todo == 0 {
                continue;
            }
            let mut lanes = [[0i32; 8]; 6];
            for ax in 0..6 {
                // SAFETY: `lanes[ax]` holds 8 i32 (32 bytes).
                unsafe { _mm256_storeu_si256(lanes[ax].as_mut_ptr() as *mut __m256i, r[ax]) };
            }
            let mut bits = todo as u32;
            while bits != 0 {
                let i = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let at = |ax: usize| lanes[ax][i] as usize;
                self.mark_range([at(0), at(1), at(2)], [at(3), at(4), at(5)]);
            }
        }
        groups * 8
    }
}
