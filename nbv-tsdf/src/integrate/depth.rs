//! Depth preprocessing of a frame: the effective depth of every pixel,
//! the surface pixels on depth discontinuities, and the depth tiles that
//! full carving culls blocks against.

use rayon::prelude::*;

/// The effective depth of a raw depth value (see `IntegrateScratch::depth`)
/// and whether it is a valid return: the depth of a return within
/// `[min_r, max_r]`; 0 for a return nearer than `min_r`; `no_return` (0, or
/// minus the no-return carving range) for no return (0, NaN, infinite,
/// negative or beyond `max_r`). Selects, not branches.
#[inline(always)]
pub(super) fn effective_depth(d: f32, min_r: f32, max_r: f32, no_return: f32) -> (f32, bool) {
    let ret = (d.abs() < f32::INFINITY) & (d > 0.0) & (d <= max_r);
    let ok = ret & (d >= min_r);
    let o = if ok { d } else { 0.0 };
    (if ret { o } else { no_return }, ok)
}

/// Marks the surface pixels on depth discontinuities (see `IntegrateScratch::edge`).
pub(super) fn mark_edges(depth: &[f32], w: usize, h: usize, trunc: f32, edge: &mut Vec<u8>) {
    // Every pixel is written below: resized, not cleared (the padding is).
    edge.resize(w * h + EDGE_PAD, 0);
    edge[w * h..].fill(0);
    edge[..w * h]
        .par_chunks_mut(w)
        .enumerate()
        .for_each(|(v, row)| {
            // A missing neighbour (image border) is replaced by the pixel
            // itself, which is never a jump; the tests are selects, not
            // branches, and the interior of the row is one loop without
            // border cases (so that it vectorises).
            let cur = &depth[v * w..(v + 1) * w];
            let up = if v > 0 {
                &depth[(v - 1) * w..v * w]
            } else {
                cur
            };
            let down = if v + 1 < h {
                &depth[(v + 1) * w..(v + 2) * w]
            } else {
                cur
            };
            let test = |d: f32, l: f32, r: f32, u: f32, dn: f32| {
                let jump = |n: f32| (n <= 0.0) | ((n - d).abs() > trunc);
                ((d > 0.0) & (jump(l) | jump(r) | jump(u) | jump(dn))) as u8
            };
            if w < 3 {
                for (u, e) in row.iter_mut().enumerate() {
                    let d = cur[u];
                    let left = if u > 0 { cur[u - 1] } else { d };
                    let right = if u + 1 < w { cur[u + 1] } else { d };
                    *e = test(d, left, right, up[u], down[u]);
                }
                return;
            }
            row[0] = test(cur[0], cur[0], cur[1], up[0], down[0]);
            let last = w - 1;
            row[last] = test(cur[last], cur[last - 1], cur[last], up[last], down[last]);
            let inner = row[1..last]
                .iter_mut()
                .zip(cur.windows(3))
                .zip(up[1..last].iter().zip(&down[1..last]));
            for ((e, c), (&u, &dn)) in inner {
                *e = test(c[1], c[0], c[2], u, dn);
            }
        });
}

/// Bytes after the last pixel of the edge image, so that the AVX2 kernel
/// can read each pixel's edge flag as a 4-byte lane.
pub(super) const EDGE_PAD: usize = 3;

/// The effective depth of every pixel of `image` (row width `w`) into
/// `out` (see `IntegrateScratch::depth`), parallel over rows; `ranges` is
/// `(min_range, max_range, no_return)` as [`effective_depth`] takes them.
/// Returns the valid returns and the deepest effective depth (absolute).
pub(super) fn effective_depths(
    image: &[f32],
    w: usize,
    ranges: (f32, f32, f32),
    out: &mut Vec<f32>,
) -> (usize, f32) {
    let (min_r, max_r, no_return) = ranges;
    // Every pixel is written below: resized, not cleared.
    out.resize(image.len(), 0.0);
    out.par_chunks_mut(w)
        .zip(image.par_chunks(w))
        .map(|(out, row)| {
            // Selects, not branches, on eight lanes of accumulators so
            // that the loop vectorises (the effective depth is never
            // NaN, so the lanes' maxima are the row's).
            let mut n = [0u32; 8];
            let mut far = [0f32; 8];
            let mut lanes = out.chunks_exact_mut(8);
            let mut raw = row.chunks_exact(8);
            for (o8, d8) in (&mut lanes).zip(&mut raw) {
                for l in 0..8 {
                    let (o, ok) = effective_depth(d8[l], min_r, max_r, no_return);
                    o8[l] = o;
                    n[l] += ok as u32;
                    far[l] = far[l].max(o.abs());
                }
            }
            for (o, &d) in lanes.into_remainder().iter_mut().zip(raw.remainder()) {
                let (e, ok) = effective_depth(d, min_r, max_r, no_return);
                *o = e;
                n[0] += ok as u32;
                far[0] = far[0].max(e.abs());
            }
            let n: usize = n.iter().map(|&c| c as usize).sum();
            (n, far.iter().copied().fold(0.0f32, f32::max))
        })
        .reduce(|| (0, 0.0), |a, b| (a.0 + b.0, a.1.max(b.1)))
}

/// The depth tiles of full carving (`TILE` x `TILE` pixels, row-major):
/// per tile (min surface depth, max surface depth, max effective depth)
/// and whether every pixel has a surface depth; parallel over rows of
/// tiles. `tiles` and `full` are filled anew.
pub(super) fn depth_tiles(
    depth: &[f32],
    w: usize,
    h: usize,
    tiles: &mut Vec<[f32; 3]>,
    full: &mut Vec<bool>,
) {
    use super::TILE;
    let (tw, th) = (w.div_ceil(TILE), h.div_ceil(TILE));
    tiles.clear();
    full.clear();
    tiles.resize(
        tw * th,
        [f32::INFINITY, f32::NEG_INFINITY, f32::NEG_INFINITY],
    );
    full.resize(tw * th, true);
    tiles
        .par_chunks_mut(tw)
        .zip(full.par_chunks_mut(tw))
        .enumerate()
        .for_each(|(ty, (tiles, full))| {
            for v in ty * TILE..((ty + 1) * TILE).min(h) {
                for (u, &d) in depth[v * w..(v + 1) * w].iter().enumerate() {
                    let ti = u / TILE;
                    if d <= 0.0 {
                        full[ti] = false;
                    }
                    if d == 0.0 {
                        continue;
                    }
                    let t = &mut tiles[ti];
                    if d > 0.0 {
                        t[0] = t[0].min(d);
                        t[1] = t[1].max(d);
                    }
                    t[2] = t[2].max(d.abs());
                }
            }
        });
}
