//! The per-block TSDF update (the hot kernel): projective distance of
//! every voxel of a block to its pixel's surface, the running average, the
//! shortcut for blocks wholly in carved free space. AVX2 where the CPU has
//! it, bit for bit the per-voxel code (tested).

use super::depth::EDGE_PAD;
use crate::volume::{voxel_linear, Block, TSDF_SCALE};
use nbv_core::nalgebra::Vector3;

#[derive(Clone, Copy)]
pub(super) struct Kernel<'a> {
    pub(super) depth: &'a [f32],
    pub(super) edge: &'a [u8],
    pub(super) width: usize,
    pub(super) height: usize,
    pub(super) fx: f32,
    pub(super) fy: f32,
    pub(super) cx: f32,
    pub(super) cy: f32,
    pub(super) trunc: f32,
    /// [`crate::TsdfConfig::max_weight`], rounded (validated to `1..=255`).
    pub(super) max_weight: u8,
    /// Camera-frame offset of one voxel step along grid x, y, z.
    pub(super) step: [Vector3<f32>; 3],
}

/// Updates one block (voxels with `sdf < -trunc` are skipped); returns the
/// number of voxels that changed.
///
/// Where the CPU has AVX2 (detected at run time), eight voxels of a block
/// row are updated per vector by `avx2::update_block`: the results are bit
/// for bit those of the per-voxel code (the same IEEE operations in the
/// same order, no fused multiply-add; tested against it).
pub(super) fn update_block(
    block: &mut Block,
    k: &Kernel<'_>,
    base: Vector3<f32>,
    ext: [usize; 3],
) -> u32 {
    let pixels = k.width * k.height;
    #[cfg(target_arch = "x86_64")]
    if pixels <= i32::MAX as usize
        && k.depth.len() >= pixels
        && k.edge.len() >= pixels + EDGE_PAD
        && std::arch::is_x86_feature_detected!("avx2")
    {
        // SAFETY: the CPU supports AVX2 (checked just above), and the
        // image sizes are those the kernel requires.
        return unsafe { avx2::update_block(block, k, base, ext) };
    }
    update_block_reference(block, k, base, ext)
}

/// The AVX2 kernel of [`update_block`].
#[cfg(target_arch = "x86_64")]
pub(super) mod avx2 {
    use super::{Block, Kernel, TSDF_SCALE};
    use crate::volume::voxel_linear;
    use nbv_core::nalgebra::Vector3;
    use std::arch::x86_64::*;

    /// One block, eight voxels (a row along x) per vector. Lane for lane
    /// the operations of `update_block_reference`: the projection, the
    /// pixel lookup (gathers), the observation and `fuse_voxel`'s running
    /// average (without its shortcut for free voxels observed free, which
    /// gives the same values: tested), with the voxels that take no
    /// observation blended back unchanged.
    ///
    /// # Safety
    /// The CPU must support AVX2; `k.depth` must hold `width * height`
    /// pixels and `k.edge` `EDGE_PAD` bytes more, with `width * height`
    /// at most `i32::MAX`.
    #[target_feature(enable = "avx2")]
    pub(in crate::integrate) unsafe fn update_block(
        block: &mut Block,
        k: &Kernel<'_>,
        base: Vector3<f32>,
        ext: [usize; 3],
    ) -> u32 {
        let mut changed = 0u32;
        let xs = _mm256_setr_ps(0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0);
        let lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        let in_ext = _mm256_cmpgt_epi32(_mm256_set1_epi32(ext[0] as i32), lanes);
        let (sx, sy, sz) = (
            _mm256_set1_ps(k.step[0].x),
            _mm256_set1_ps(k.step[0].y),
            _mm256_set1_ps(k.step[0].z),
        );
        let (fx, fy, cx, cy) = (
            _mm256_set1_ps(k.fx),
            _mm256_set1_ps(k.fy),
            _mm256_set1_ps(k.cx),
            _mm256_set1_ps(k.cy),
        );
        let half = _mm256_set1_ps(0.5);
        let one = _mm256_set1_ps(1.0);
        let zero = _mm256_setzero_ps();
        let near = _mm256_set1_ps(1e-4);
        let (wf, hf) = (
            _mm256_set1_ps(k.width as f32),
            _mm256_set1_ps(k.height as f32),
        );
        let width = _mm256_set1_epi32(k.width as i32);
        let neg_trunc = _mm256_set1_ps(-k.trunc);
        let inv_trunc = _mm256_set1_ps(1.0 / k.trunc);
        let sign = _mm256_set1_ps(-0.0);
        let unit = _mm256_set1_ps(1.0 / TSDF_SCALE);
        let scale = _mm256_set1_ps(TSDF_SCALE);
        let qmax = _mm256_set1_epi32(TSDF_SCALE as i32);
        let qmin = _mm256_set1_epi32(-(TSDF_SCALE as i32));
        let wmax = _mm256_set1_epi32(k.max_weight as i32);
        let ione = _mm256_set1_epi32(1);
        let byte = _mm256_set1_epi32(0xff);
        let depth = k.depth.as_ptr();
        let edge = k.edge.as_ptr() as *const i32;
        for z in 0..ext[2] {
            for y in 0..ext[1] {
                let row = base + k.step[1] * y as f32 + k.step[2] * z as f32;
                let px = _mm256_add_ps(_mm256_set1_ps(row.x), _mm256_mul_ps(sx, xs));
                let py = _mm256_add_ps(_mm256_set1_ps(row.y), _mm256_mul_ps(sy, xs));
                let pz = _mm256_add_ps(_mm256_set1_ps(row.z), _mm256_mul_ps(sz, xs));
                let inv = _mm256_div_ps(one, pz);
                let u = _mm256_add_ps(
                    _mm256_add_ps(_mm256_mul_ps(_mm256_mul_ps(fx, px), inv), cx),
                    half,
                );
                let v = _mm256_add_ps(
                    _mm256_add_ps(_mm256_mul_ps(_mm256_mul_ps(fy, py), inv), cy),
                    half,
                );
                let ok = _mm256_and_ps(
                    _mm256_and_ps(
                        _mm256_cmp_ps::<_CMP_GT_OQ>(pz, near),
                        _mm256_and_ps(
                            _mm256_cmp_ps::<_CMP_GE_OQ>(u, zero),
                            _mm256_cmp_ps::<_CMP_GE_OQ>(v, zero),
                        ),
                    ),
                    _mm256_and_ps(
                        _mm256_cmp_ps::<_CMP_LT_OQ>(u, wf),
                        _mm256_cmp_ps::<_CMP_LT_OQ>(v, hf),
                    ),
                );
                let ok = _mm256_and_si256(_mm256_castps_si256(ok), in_ext);
                if _mm256_testz_si256(ok, ok) != 0 {
                    continue; // no voxel of the row projects into the image
                }
                // Pixel index, 0 in the lanes that do not project.
                let pix = _mm256_add_epi32(
                    _mm256_mullo_epi32(_mm256_cvttps_epi32(v), width),
                    _mm256_cvttps_epi32(u),
                );
                let pix = _mm256_and_si256(pix, ok);
                // SAFETY: every lane's index is a pixel of the image (0
                // in the masked lanes), and the edge image has `EDGE_PAD`
                // bytes after its last pixel for the 4-byte reads.
                let (d, e) = unsafe {
                    (
                        _mm256_i32gather_ps::<4>(depth, pix),
                        _mm256_and_si256(_mm256_i32gather_epi32::<1>(edge, pix), byte),
                    )
                };
                let sdf = _mm256_sub_ps(d, pz);
                let pos = _mm256_cmp_ps::<_CMP_GT_OQ>(d, zero);
                let behind = _mm256_cmp_ps::<_CMP_LT_OQ>(sdf, neg_trunc);
                let edge_neg = _mm256_and_ps(
                    _mm256_cmp_ps::<_CMP_LT_OQ>(sdf, zero),
                    _mm256_castsi256_ps(_mm256_xor_si256(
                        _mm256_cmpeq_epi32(e, _mm256_setzero_si256()),
                        _mm256_set1_epi32(-1),
                    )),
                );
                let surf = _mm256_andnot_ps(_mm256_or_ps(behind, edge_neg), pos);
                let carve = _mm256_and_ps(
                    _mm256_cmp_ps::<_CMP_LT_OQ>(d, zero),
                    _mm256_cmp_ps::<_CMP_LT_OQ>(pz, _mm256_xor_ps(d, sign)),
                );
                let valid = _mm256_and_si256(ok, _mm256_castps_si256(_mm256_or_ps(surf, carve)));
                if _mm256_testz_si256(valid, valid) != 0 {
                    continue;
                }
                let obs =
                    _mm256_blendv_ps(one, _mm256_min_ps(_mm256_mul_ps(sdf, inv_trunc), one), pos);
                // The running average (`fuse_voxel`).
                let start = voxel_linear(0, y, z);
                // The row's eight voxels: 16 bytes of TSDF values and
                // 8 bytes of weights, widened to i32 lanes.
                let tsdf = &mut block.tsdf[start..start + 8];
                let weight = &mut block.weight[start..start + 8];
                let tptr = tsdf.as_mut_ptr() as *mut __m128i;
                let wptr = weight.as_mut_ptr() as *mut __m128i;
                // SAFETY: `tptr` points to 8 i16 (16 bytes) and `wptr` to
                // 8 u8 (8 bytes, read and written as the low half of a
                // 128-bit lane) of the block.
                let (old_t, old_w) = unsafe { (_mm_loadu_si128(tptr), _mm_loadl_epi64(wptr)) };
                let t = _mm256_cvtepi16_epi32(old_t);
                let w = _mm256_cvtepu8_epi32(old_w);
                let w0 = _mm256_cvtepi32_ps(w);
                let f = _mm256_div_ps(
                    _mm256_add_ps(
                        _mm256_mul_ps(_mm256_mul_ps(_mm256_cvtepi32_ps(t), unit), w0),
                        obs,
                    ),
                    _mm256_add_ps(w0, one),
                );
                // round_to_i16: truncate, then step away from zero on a
                // remainder of at least a half.
                let x = _mm256_mul_ps(f, scale);
                let ti = _mm256_cvttps_epi32(x);
                let r = _mm256_sub_ps(x, _mm256_cvtepi32_ps(ti));
                let up = _mm256_castps_si256(_mm256_cmp_ps::<_CMP_GE_OQ>(r, half));
                let down =
                    _mm256_castps_si256(_mm256_cmp_ps::<_CMP_LE_OQ>(r, _mm256_xor_ps(half, sign)));
                // A true mask is -1: subtracting it adds one.
                let q = _mm256_add_epi32(_mm256_sub_epi32(ti, up), down);
                let q = _mm256_max_epi32(_mm256_min_epi32(q, qmax), qmin);
                let nw = _mm256_min_epi32(_mm256_add_epi32(w, ione), wmax);
                let same = _mm256_and_si256(_mm256_cmpeq_epi32(q, t), _mm256_cmpeq_epi32(nw, w));
                let moved = _mm256_andnot_si256(same, valid);
                changed += (_mm256_movemask_ps(_mm256_castsi256_ps(moved)) as u32).count_ones();
                // Narrow back (the values fit: |q| <= 32767, nw <= 255)
                // and blend the voxels that took an observation.
                let pack16 = |v: __m256i| {
                    _mm_packs_epi32(_mm256_castsi256_si128(v), _mm256_extracti128_si256::<1>(v))
                };
                let m16 = pack16(valid);
                let new_t = _mm_blendv_epi8(old_t, pack16(q), m16);
                let new_w = _mm_blendv_epi8(
                    old_w,
                    _mm_packus_epi16(pack16(nw), _mm_setzero_si128()),
                    _mm_packs_epi16(m16, _mm_setzero_si128()),
                );
                // SAFETY: as for the loads.
                unsafe {
                    _mm_storeu_si128(tptr, new_t);
                    _mm_storel_epi64(wptr, new_w);
                }
            }
        }
        changed
    }
}

/// The per-voxel kernel: [`update_block`] where the CPU has no AVX2 (or
/// the image is past the AVX2 kernel's 2^31 pixels), and the tests'
/// reference for the AVX2 kernel.
pub(super) fn update_block_reference(
    block: &mut Block,
    k: &Kernel<'_>,
    base: Vector3<f32>,
    ext: [usize; 3],
) -> u32 {
    let mut changed = 0u32;
    let inv_trunc = 1.0 / k.trunc;
    let (wf, hf) = (k.width as f32, k.height as f32);
    for z in 0..ext[2] {
        for y in 0..ext[1] {
            let row = base + k.step[1] * y as f32 + k.step[2] * z as f32;
            let start = voxel_linear(0, y, z);
            let (tsdf, weight) = (&mut block.tsdf, &mut block.weight);
            let voxels = tsdf[start..start + ext[0]]
                .iter_mut()
                .zip(&mut weight[start..start + ext[0]]);
            for (x, (f, w)) in voxels.enumerate() {
                let p = row + k.step[0] * x as f32;
                if p.z <= 1e-4 {
                    continue;
                }
                let inv = 1.0 / p.z;
                let u = k.fx * p.x * inv + k.cx + 0.5;
                let v = k.fy * p.y * inv + k.cy + 0.5;
                if !(u >= 0.0 && v >= 0.0 && u < wf && v < hf) {
                    continue;
                }
                let pix = v as usize * k.width + u as usize;
                let d = k.depth[pix];
                let obs = if d > 0.0 {
                    let sdf = d - p.z;
                    if sdf < -k.trunc || (sdf < 0.0 && k.edge[pix] != 0) {
                        continue;
                    }
                    (sdf * inv_trunc).min(1.0)
                } else if d < 0.0 {
                    if p.z >= -d {
                        continue;
                    }
                    1.0
                } else {
                    continue;
                };
                changed += fuse_voxel(f, w, obs, k.max_weight) as u32;
            }
        }
    }
    changed
}

/// The running average of one voxel (quantised TSDF value `tsdf`, weight
/// `weight`) with an observation `obs` (fraction of the truncation,
/// `[-1, 1]`); returns whether the voxel changed. The new weight is
/// `min(w + 1, max_weight)` (`max_weight <= 255`, so the `u8` never wraps).
#[inline(always)]
pub(super) fn fuse_voxel(tsdf: &mut i16, weight: &mut u8, obs: f32, max_weight: u8) -> bool {
    let w = *weight;
    let nw = w.saturating_add(1).min(max_weight);
    if obs == 1.0 && *tsdf == TSDF_SCALE as i16 && w > 0 {
        // (1 w + 1) / (w + 1) = 1, which the average below rounds back to
        // 32767 (tested): only the weight moves, without the division.
        *weight = nw;
        return nw != w;
    }
    let w0 = w as f32;
    let f = (*tsdf as f32 * (1.0 / TSDF_SCALE) * w0 + obs) / (w0 + 1.0);
    let q = round_to_i16(f * TSDF_SCALE);
    let changed = q != *tsdf || nw != w;
    *tsdf = q;
    *weight = nw;
    changed
}

/// `x.round().clamp(-32767, 32767) as i16` (halves away from zero) for
/// `|x| < 2^24`, without the libm call `f32::round` costs on baseline x86-64.
#[inline(always)]
pub(super) fn round_to_i16(x: f32) -> i16 {
    let t = x as i32;
    let r = x - t as f32;
    let q = if r >= 0.5 {
        t + 1
    } else if r <= -0.5 {
        t - 1
    } else {
        t
    };
    q.clamp(-(TSDF_SCALE as i32), TSDF_SCALE as i32) as i16
}

/// Updates a block that lies wholly in carved free space: every voxel in
/// the grid gets the observation `f_obs = 1` (what [`update_block`] would
/// compute for each of them, without projecting them); returns the number
/// of voxels that changed.
pub(super) fn update_free_block(block: &mut Block, max_weight: u8, ext: [usize; 3]) -> u32 {
    let mut changed = 0u32;
    let (tsdf, weight) = (&mut block.tsdf, &mut block.weight);
    for z in 0..ext[2] {
        for y in 0..ext[1] {
            let row = voxel_linear(0, y, z)..voxel_linear(0, y, z) + ext[0];
            for (f, w) in tsdf[row.clone()].iter_mut().zip(&mut weight[row]) {
                changed += fuse_voxel(f, w, 1.0, max_weight) as u32;
            }
        }
    }
    changed
}
