//! Tests of the integrator's parts against their per-voxel and per-pixel
//! definitions (the AVX2 paths, the free-space shortcut, the band marking,
//! the edges), and of whole frames.

use crate::{TsdfConfig, TsdfVolume};
use nbv_core::nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use nbv_core::{Aabb, CameraIntrinsics, DepthFrame, DepthImage, Fusion};

/// z-depth of a room corner (floor z = 0, walls x = 2.5 and y = 1.5)
/// and a box, from `pose`, with a hole of no-return pixels.
fn frame(pose: Isometry3<f64>) -> DepthFrame {
    let k = CameraIntrinsics::xtion().scaled(160, 120);
    let mut img = DepthImage::zeros(k.width, k.height);
    let o = pose.translation.vector;
    let bx = Aabb::new(Point3::new(1.2, -0.3, 0.0), Point3::new(1.5, 0.2, 0.4)).unwrap();
    for v in 0..k.height {
        for u in 0..k.width {
            if (40..50).contains(&u) && (10..20).contains(&v) {
                continue; // no return
            }
            let r = k.pixel_ray(u, v);
            let d = pose.rotation * r;
            let mut t = f64::INFINITY;
            for (a, c) in [(2usize, 0.0), (0, 2.5), (1, 1.5), (1, -1.5)] {
                let ta = (c - o[a]) / d[a];
                if ta > 1e-9 {
                    t = t.min(ta);
                }
            }
            let ray = nbv_core::Ray {
                origin: Point3::from(o),
                dir: d,
            };
            if let Some((t0, t1)) = bx.ray_interval(&ray) {
                if t1 > 0.0 {
                    t = t.min(t0.max(0.0));
                }
            }
            // d = R * (x, y, 1): t is the z-depth already.
            if t.is_finite() && t >= k.min_range && t <= k.max_range {
                img.data[v * k.width + u] = t as f32;
            }
        }
    }
    DepthFrame {
        image: img,
        intrinsics: k,
        pose,
        stamp: 0.0,
    }
}

fn look(eye: Point3<f64>, yaw: f64) -> Isometry3<f64> {
    let level = UnitQuaternion::from_basis_unchecked(&[-Vector3::y(), -Vector3::z(), Vector3::x()]);
    let rot = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw)
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 0.3)
        * level;
    Isometry3::from_parts(eye.coords.into(), rot)
}

/// The shortcut of `fuse_voxel` for a free voxel observed free again
/// gives what the running average gives, for every weight.
#[test]
fn saturated_free_shortcut_equals_the_average() {
    for w in 1..=u8::MAX {
        let w0 = w as f32;
        let f = (32767.0 * (1.0 / crate::volume::TSDF_SCALE) * w0 + 1.0) / (w0 + 1.0);
        assert_eq!(
            super::kernel::round_to_i16(f * crate::volume::TSDF_SCALE),
            32767,
            "weight {w}"
        );
        let (mut tsdf, mut weight) = (32767i16, w);
        super::kernel::fuse_voxel(&mut tsdf, &mut weight, 1.0, u8::MAX);
        assert_eq!((tsdf, weight), (32767, w.saturating_add(1)));
    }
}

/// The `u8` weight update is the `u16` one of the 4-byte layout for
/// every weight and cap up to 255: `min(w + 1, max_weight)`, and the
/// average computed from the same `f32` weight.
#[test]
fn weight_update_matches_the_u16_rule() {
    for max_weight in [1u8, 2, 4, 128, 254, 255] {
        for w in 0..=u8::MAX {
            for (tsdf0, obs) in [(32767i16, 1.0f32), (-1200, 0.25), (5000, -1.0), (0, 1.0)] {
                let want_w = (w as u16).saturating_add(1).min(max_weight as u16);
                let w0 = w as f32;
                let f = (tsdf0 as f32 * (1.0 / crate::volume::TSDF_SCALE) * w0 + obs) / (w0 + 1.0);
                let want_f = super::kernel::round_to_i16(f * crate::volume::TSDF_SCALE);
                let (mut tsdf, mut weight) = (tsdf0, w);
                let changed = super::kernel::fuse_voxel(&mut tsdf, &mut weight, obs, max_weight);
                assert_eq!(weight as u16, want_w, "w {w} cap {max_weight}");
                assert_eq!(tsdf, want_f, "w {w} cap {max_weight} f {tsdf0} obs {obs}");
                assert_eq!(changed, (tsdf, weight) != (tsdf0, w));
            }
        }
    }
}

/// The AVX2 kernel (where the CPU has it; called directly and through
/// the dispatch) gives bit for bit the voxels and the change count of
/// the per-voxel kernel, for blocks cut by the image border, the camera
/// plane, surfaces, edges, no-return carving, saturated weights and the
/// grid's edge.
#[test]
fn avx2_kernel_equals_the_per_voxel_kernel() {
    use super::kernel::Kernel;
    use crate::volume::Block;
    use crate::volume::Voxel;
    use nbv_core::nalgebra::Vector3;
    let (w, h) = (64usize, 48usize);
    let mut bits = crate::test_rng(0x2545_f491_4f6c_dd1d);
    let mut rnd = move || (bits() >> 11) as f64 / (1u64 << 53) as f64;
    let mut depth = vec![0f32; w * h];
    let mut edge = vec![0u8; w * h + super::depth::EDGE_PAD];
    for (d, e) in depth.iter_mut().zip(edge.iter_mut()) {
        let r = rnd();
        *d = if r < 0.1 {
            0.0
        } else if r < 0.2 {
            -(0.5 + rnd() as f32)
        } else {
            0.3 + rnd() as f32
        };
        *e = (rnd() < 0.2) as u8;
    }
    let mut changed = 0;
    let mut vectored = 0;
    for case in 0..400 {
        let a = rnd() * std::f64::consts::TAU;
        let (c, s) = (a.cos() as f32, a.sin() as f32);
        let vs = 0.01 + 0.03 * rnd() as f32;
        let k = Kernel {
            depth: &depth,
            edge: &edge,
            width: w,
            height: h,
            fx: 50.0,
            fy: 50.0,
            cx: 31.5,
            cy: 23.5,
            trunc: 0.03,
            max_weight: 1 + (case % 5) as u8,
            step: [
                Vector3::new(c, 0.0, s) * vs,
                Vector3::new(0.0, 1.0, 0.0) * vs,
                Vector3::new(-s, 0.0, c) * vs,
            ],
        };
        let base = Vector3::new(
            (rnd() - 0.5) as f32 * 0.8,
            (rnd() - 0.5) as f32 * 0.6,
            (rnd() * 1.2 - 0.1) as f32,
        );
        let ext = if case % 7 == 0 {
            [1 + case % 8, 8, 1 + (case / 8) % 8]
        } else {
            [8, 8, 8]
        };
        let mut block = Block::EMPTY;
        for i in 0..crate::volume::BLOCK_VOXELS {
            if rnd() < 0.7 {
                block.set(
                    i,
                    Voxel {
                        tsdf: ((rnd() * 2.0 - 1.0) * 32767.0) as i16,
                        weight: (rnd() * 6.0) as u8,
                    },
                );
            }
        }
        let mut fast = block.clone();
        #[cfg(target_arch = "x86_64")]
        let mut vector = block.clone();
        let n_ref = super::kernel::update_block_reference(&mut block, &k, base, ext);
        let n_fast = super::kernel::update_block(&mut fast, &k, base, ext);
        assert_eq!(n_fast, n_ref, "case {case}");
        assert!(fast == block, "case {case}");
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: AVX2 is present; the images have the kernel's sizes.
            let n = unsafe { super::kernel::avx2::update_block(&mut vector, &k, base, ext) };
            assert_eq!(n, n_ref, "case {case}");
            assert!(vector == block, "case {case}");
            vectored += 1;
        }
        changed += n_ref;
    }
    assert!(changed > 10_000, "only {changed} voxels changed");
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        assert_eq!(vectored, 400);
    }
}

/// Band marking: the AVX2 row marker marks exactly the blocks the
/// per-pixel marker marks, for rows with holes, carve-only pixels,
/// rays leaving the grid and lengths that are not multiples of 8.
#[test]
fn vector_band_marking_equals_the_per_pixel_marking() {
    use super::band::BandMarker;
    use nbv_core::nalgebra::Vector3;
    use std::sync::atomic::{AtomicU8, Ordering};
    let mut bits = crate::test_rng(0x9e37_79b9_7f4a_7c15);
    let mut rnd = move || (bits() >> 11) as f32 / (1u64 << 53) as f32;
    let bd = [12usize, 10, 7];
    let nb = bd[0] * bd[1] * bd[2];
    let mut total = 0;
    for case in 0..200 {
        let len = 1 + (case * 37) % 203;
        let mut depth = vec![0f32; len];
        let mut smooth = 0.5 + 3.0 * rnd();
        for d in depth.iter_mut() {
            smooth = (smooth + (rnd() - 0.5) * 0.05).clamp(0.3, 4.0);
            let r = rnd();
            *d = if r < 0.1 {
                0.0
            } else if r < 0.15 {
                -smooth
            } else if r < 0.2 {
                0.3 + 3.0 * rnd()
            } else {
                smooth
            };
        }
        let fresh = || (0..nb).map(|_| AtomicU8::new(0)).collect::<Vec<_>>();
        let (a, b) = (fresh(), fresh());
        let make = |marks| BandMarker {
            marks,
            cam_b: Vector3::new(6.0, -1.0 + 2.0 * case as f32 / 200.0, 3.5),
            du: Vector3::new(0.05, 0.004, -0.002),
            pad: 0.0625,
            trunc: 0.033 / 0.088,
            n: [bd[0] as f32, bd[1] as f32, bd[2] as f32],
            sy: bd[0],
            sz: bd[0] * bd[1],
        };
        let row0 = Vector3::new(-3.0 + 0.5 * rnd(), -1.0 + 2.0 * rnd(), 1.0);
        make(&a).mark_pixels(&depth, row0, 0);
        make(&b).mark_row(&depth, row0);
        let got =
            |m: &[AtomicU8]| -> Vec<u8> { m.iter().map(|x| x.load(Ordering::Relaxed)).collect() };
        assert_eq!(got(&a), got(&b), "case {case}");
        total += got(&a).iter().filter(|&&x| x != 0).count();
    }
    assert!(total > 1000, "only {total} blocks marked");
}

/// Edge marking (an interior loop without border cases) equals the
/// per-pixel definition: a surface pixel with a missing, non-positive or
/// more than `trunc` deeper or shallower 4-neighbour (a neighbour
/// outside the image counts as the pixel itself), at widths and heights
/// from 1 up.
#[test]
fn edge_marking_equals_the_per_pixel_definition() {
    let mut next = crate::test_rng(0x5eed_0ed9e);
    for (w, h) in [(1, 1), (1, 5), (2, 3), (3, 2), (7, 4), (64, 9), (640, 3)] {
        let depth: Vec<f32> = (0..w * h)
            .map(|_| match next() % 7 {
                0 => 0.0,
                1 => -1.0,
                k => 1.0 + 0.02 * k as f32 + (next() % 100) as f32 * 1e-4,
            })
            .collect();
        let trunc = 0.03;
        let mut edge = vec![7u8; 3];
        super::depth::mark_edges(&depth, w, h, trunc, &mut edge);
        assert_eq!(edge.len(), w * h + super::depth::EDGE_PAD);
        assert!(edge[w * h..].iter().all(|&e| e == 0));
        for v in 0..h {
            for u in 0..w {
                let d = depth[v * w + u];
                let at = |uu: isize, vv: isize| {
                    if uu < 0 || vv < 0 || uu >= w as isize || vv >= h as isize {
                        d
                    } else {
                        depth[vv as usize * w + uu as usize]
                    }
                };
                let (ui, vi) = (u as isize, v as isize);
                let jump = [
                    at(ui - 1, vi),
                    at(ui + 1, vi),
                    at(ui, vi - 1),
                    at(ui, vi + 1),
                ]
                .iter()
                .any(|&n| n <= 0.0 || (n - d).abs() > trunc);
                let want = (d > 0.0 && jump) as u8;
                assert_eq!(edge[v * w + u], want, "{w} x {h}, pixel ({u}, {v})");
            }
        }
    }
}

/// The effective depth of every kind of raw value.
#[test]
fn effective_depth_of_every_kind_of_value() {
    let eff = |d: f32| super::depth::effective_depth(d, 0.5, 3.5, -2.0);
    assert_eq!(eff(1.25), (1.25, true));
    assert_eq!(eff(0.5), (0.5, true));
    assert_eq!(eff(3.5), (3.5, true));
    assert_eq!(eff(0.25), (0.0, false)); // a return nearer than min_r
    for d in [0.0, -1.0, 3.75, f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        assert_eq!(eff(d), (-2.0, false), "{d}"); // no return
    }
}

/// The free-space path (blocks wholly in front of every surface get
/// `f_obs = 1` without projecting their voxels) gives bit for bit the
/// map of the projecting kernel, also with no-return carving and after
/// the weights saturate.
#[test]
fn free_space_path_equals_the_projecting_kernel() {
    let b = Aabb::new(Point3::new(-0.5, -1.6, -0.1), Point3::new(2.6, 1.6, 1.2)).unwrap();
    let mut cfg = TsdfConfig::with_bounds(b, 0.02, 3.0);
    cfg.max_weight = 4.0;
    cfg.carve_no_return = Some(1.5);
    let mut fast = TsdfVolume::new(cfg.clone()).unwrap();
    let mut slow = TsdfVolume::new(cfg).unwrap();
    slow.scratch.no_free_path = true;
    let mut used = 0;
    for i in 0..8 {
        let f = frame(look(
            Point3::new(-0.2, -0.1 * i as f64, 0.6),
            -0.2 + 0.06 * i as f64,
        ));
        let a = fast.integrate(&f).unwrap();
        let free = |m: &TsdfVolume| m.scratch.touched_free.iter().filter(|&&f| f).count();
        used += free(&fast);
        let s = slow.integrate(&f).unwrap();
        slow.scratch.no_free_path = true;
        assert_eq!(a.updated_voxels, s.updated_voxels, "frame {i}");
        assert_eq!(free(&slow), 0);
    }
    assert!(
        used > 100,
        "the free-space path was taken for only {used} blocks"
    );
    assert!(fast == slow, "the two maps differ");
    fast.check_summaries().unwrap();
}
