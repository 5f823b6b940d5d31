#!/usr/bin/env python3
"""Open3D (open3d-cpu 0.20.0, VoxelBlockGrid) versus nbv-tsdf on the same frames.

Generates (or reuses) a TUM-layout sequence of an analytic room (640 x 480,
16-bit PNGs scaled by 5000, groundtruth.txt with camera-to-world poses),
runs the Rust `fuse` example on it (near-surface band, then full carving,
with --render) and Open3D's VoxelBlockGrid at the same voxel size and
truncation, and prints both times, the ratios against the issue's targets,
and the Chamfer distance between the two meshes. Each side runs
`--repeat` times (default 3), interleaved, and each side's best run is
compared; every run's numbers are printed too.

Usage: open3d_tsdf.py --data DIR --fuse PATH_TO_FUSE_BINARY [--frames N] [--repeat R]
"""
import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np
import open3d as o3d
import open3d.core as o3c

W, H = 640, 480
FX = FY = 570.3422
CX, CY = 319.5, 239.5
MIN_R, MAX_R = 0.5, 3.5
BOUNDS = [-3.0, -2.5, -0.1, 3.0, 2.5, 1.5]  # below the floor so that it can be meshed
# The floor lies a third of a voxel off the sampling lattice: on a lattice
# layer (z = 0) its samples have TSDF values of about 0 whose sign is
# decided by pixel rounding, and the two libraries' meshes of it would
# differ by chance rather than by method.
FLOOR_Z = 0.004


def scene_depth(pose):
    """z-depth image of the analytic room (same shapes as benches/tsdf.rs)."""
    u, v = np.meshgrid(np.arange(W), np.arange(H))
    dc = np.stack([(u - CX) / FX, (v - CY) / FY, np.ones_like(u, dtype=float)], -1)
    n = np.linalg.norm(dc, axis=-1)
    d = (dc / n[..., None]) @ pose[:3, :3].T
    o = pose[:3, 3]
    t = np.full((H, W), np.inf)

    def upd(tt):
        nonlocal t
        tt = np.where(np.isfinite(tt) & (tt > 1e-9), tt, np.inf)
        t = np.minimum(t, tt)

    with np.errstate(divide="ignore", invalid="ignore"):
        for axis, c in [(2, FLOOR_Z), (0, 2.9), (0, -2.9), (1, 2.4), (1, -2.4)]:
            upd((c - o[axis]) / d[..., axis])
        for lo, hi in [((1.0, -0.6, 0.0), (1.4, 0.2, 0.7)),
                       ((0.2, 0.6, 0.0), (0.8, 1.2, 0.3)),
                       ((1.8, 0.3, 0.0), (1.9, 1.6, 1.2))]:
            lo, hi = np.array(lo), np.array(hi)
            a = (lo - o) / d
            b = (hi - o) / d
            t0 = np.minimum(a, b).max(-1)
            t1 = np.maximum(a, b).min(-1)
            upd(np.where(t0 <= t1, t0, np.inf))
        for c, r in [((2.2, -0.8, 0.4), 0.3), ((1.2, 1.0, 0.9), 0.15)]:
            oc = o - np.array(c)
            b = d @ oc
            disc = b * b - (oc @ oc - r * r)
            upd(np.where(disc >= 0, -b - np.sqrt(np.maximum(disc, 0)), np.inf))
    z = t / n
    z[~np.isfinite(z) | (z < MIN_R) | (z > MAX_R)] = 0.0
    return z


def look_at(eye, target):
    eye, target = np.array(eye, float), np.array(target, float)
    z = target - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, [0, 0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, :3] = np.stack([x, y, z], 1)
    T[:3, 3] = eye
    return T


def quat(R):
    w = np.sqrt(max(0.0, 1 + R[0, 0] + R[1, 1] + R[2, 2])) / 2
    x = np.copysign(np.sqrt(max(0.0, 1 + R[0, 0] - R[1, 1] - R[2, 2])) / 2, R[2, 1] - R[1, 2])
    y = np.copysign(np.sqrt(max(0.0, 1 - R[0, 0] + R[1, 1] - R[2, 2])) / 2, R[0, 2] - R[2, 0])
    z = np.copysign(np.sqrt(max(0.0, 1 - R[0, 0] - R[1, 1] + R[2, 2])) / 2, R[1, 0] - R[0, 1])
    return x, y, z, w


def generate(data, frames):
    os.makedirs(os.path.join(data, "depth"), exist_ok=True)
    dl, gl = ["# depth maps"], ["# timestamp tx ty tz qx qy qz qw"]
    for i in range(frames):
        a = -0.9 + 1.8 * i / max(1, frames - 1)
        eye = (-0.5 + 0.3 * np.sin(a), 0.4 * a, 0.5)
        target = (1.5, 1.5 * np.sin(a), 0.3)
        T = look_at(eye, target)
        z = scene_depth(T)
        img = np.round(z * 5000).astype(np.uint16)
        ts = 1.0 + i / 30.0
        name = f"depth/{ts:.6f}.png"
        o3d.io.write_image(os.path.join(data, name), o3d.geometry.Image(img))
        dl.append(f"{ts:.6f} {name}")
        q = quat(T[:3, :3])
        gl.append(f"{ts:.6f} {T[0,3]:.9f} {T[1,3]:.9f} {T[2,3]:.9f} {q[0]:.12f} {q[1]:.12f} {q[2]:.12f} {q[3]:.12f}")
    open(os.path.join(data, "depth.txt"), "w").write("\n".join(dl) + "\n")
    open(os.path.join(data, "groundtruth.txt"), "w").write("\n".join(gl) + "\n")


def read_sequence(data):
    gt = {}
    for line in open(os.path.join(data, "groundtruth.txt")):
        if line.startswith("#") or not line.strip():
            continue
        v = [float(x) for x in line.split()]
        x, y, z, w = v[4:8]
        R = o3d.geometry.get_rotation_matrix_from_quaternion([w, x, y, z])
        T = np.eye(4)
        T[:3, :3] = R
        T[:3, 3] = v[1:4]
        gt[round(v[0], 6)] = T
    seq = []
    for line in open(os.path.join(data, "depth.txt")):
        if line.startswith("#") or not line.strip():
            continue
        ts, name = line.split()
        seq.append((os.path.join(data, name), gt[round(float(ts), 6)]))
    return seq


def run_open3d(seq, vs, trunc_vox):
    dev = o3c.Device("CPU:0")
    K = o3c.Tensor([[FX, 0, CX], [0, FY, CY], [0, 0, 1]], o3c.float64)
    vbg = o3d.t.geometry.VoxelBlockGrid(
        attr_names=("tsdf", "weight"), attr_dtypes=(o3c.float32, o3c.float32),
        attr_channels=((1), (1)), voxel_size=vs, block_resolution=8,
        block_count=120000, device=dev)
    times, depths, extr = [], [], []
    for path, T in seq:
        depth = o3d.t.io.read_image(path).to(dev)
        E = o3c.Tensor(np.linalg.inv(T), o3c.float64)
        t0 = time.perf_counter()
        coords = vbg.compute_unique_block_coordinates(
            depth, K, E, depth_scale=5000.0, depth_max=MAX_R, trunc_voxel_multiplier=trunc_vox)
        vbg.integrate(coords, depth, K, E, depth_scale=5000.0, depth_max=MAX_R,
                      trunc_voxel_multiplier=trunc_vox)
        times.append((time.perf_counter() - t0) * 1e3)
        depths.append(depth)
        extr.append(E)
    rtimes = []
    for depth, E in zip(depths, extr):
        t0 = time.perf_counter()
        coords = vbg.compute_unique_block_coordinates(
            depth, K, E, depth_scale=5000.0, depth_max=MAX_R, trunc_voxel_multiplier=trunc_vox)
        r = vbg.ray_cast(block_coords=coords, intrinsic=K, extrinsic=E, width=W, height=H,
                         render_attributes=["depth"], depth_scale=5000.0, depth_min=MIN_R,
                         depth_max=MAX_R, weight_threshold=1, trunc_voxel_multiplier=trunc_vox,
                         range_map_down_factor=8)
        _ = r["depth"]
        rtimes.append((time.perf_counter() - t0) * 1e3)
    t0 = time.perf_counter()
    # Open3D meshes voxels with weight > weight_threshold: 0.5 keeps every
    # observed voxel (weight >= 1), the rule of nbv-tsdf's mesh.
    mesh = vbg.extract_triangle_mesh(weight_threshold=0.5).to_legacy()
    mesh_ms = (time.perf_counter() - t0) * 1e3
    return float(np.median(times)), float(np.median(rtimes)), mesh, mesh_ms


def surface_distances(points, mesh):
    """Distance of each point to the nearest point of the mesh's surface."""
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.t.geometry.TriangleMesh.from_legacy(mesh))
    q = o3c.Tensor(np.asarray(points, dtype=np.float32))
    return scene.compute_distance(q).numpy().astype(float)


def chamfer(a, b):
    """Chamfer distance of two meshes: each mesh's vertices to the other's
    surface (point-to-triangle, not vertex-to-vertex: surface nets put
    vertices inside lattice cells, marching cubes on lattice edges, so even
    identical surfaces have vertices about 0.7 voxel apart)."""
    d1 = surface_distances(a.vertices, b)
    d2 = surface_distances(b.vertices, a)
    return (float(d1.mean()), float(d2.mean()), float(np.median(d1)), float(np.median(d2)),
            d1, d2)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", required=True)
    ap.add_argument("--fuse", required=True, help="path to the built `fuse` example binary")
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--voxel-size", type=float, default=0.011)
    ap.add_argument("--trunc-voxels", type=float, default=3.0)
    ap.add_argument("--repeat", type=int, default=3,
                    help="runs of each side, interleaved; each side's best run is compared")
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    if not os.path.exists(os.path.join(a.data, "depth.txt")):
        print(f"generating {a.frames} frames in {a.data}", flush=True)
        generate(a.data, a.frames)
    seq = read_sequence(a.data)
    out = a.out or os.path.join(a.data, "out")
    # Open3D samples the TSDF at integer multiples of the voxel size; nbv-tsdf
    # at voxel centres, `bounds.min + (k + 0.5) voxel`. Shift nbv-tsdf's lower
    # bounds so that both use the same lattice: otherwise a plane such as the
    # floor at z = 0 falls on an Open3D lattice layer but between two of
    # nbv-tsdf's, and at grazing angles the layer below it is observed
    # (within the projective truncation) in one map and not in the other,
    # so each mesh has floor the other lacks.
    vs = a.voxel_size
    bounds = [(np.round(b / vs) - 0.5) * vs for b in BOUNDS[:3]] + BOUNDS[3:]
    # Each side runs `--repeat` times, the two interleaved, and each metric
    # is each side's best run (the lowest per-run median): on a small
    # shared machine other processes slow single runs of either side by up
    # to 2x, and the best run is the one least disturbed.
    runs = {"band": [], "full": [], "render": [], "o3_int": [], "o3_ray": [], "mesh": [], "o3_mesh": []}
    rust = {}
    o3_mesh = None
    for r in range(max(1, a.repeat)):
        for mode in ["band", "full"]:
            od = os.path.join(out, f"rust_{mode}")
            cmd = [a.fuse, a.data, "--voxel-size", str(a.voxel_size), "--trunc", str(a.trunc_voxels),
                   "--out", od, "--bounds=" + ",".join(f"{b:.9f}" for b in bounds), "--min-range", str(MIN_R),
                   "--max-range", str(MAX_R), "--render"]
            if mode == "band":
                cmd.append("--band")
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
            rust[mode] = json.load(open(os.path.join(od, "summary.json")))
            runs[mode].append(rust[mode]["ms_per_frame_median"])
        runs["render"].append(rust["full"]["ms_per_render_median"])
        runs["mesh"].append(rust["full"]["ms_mesh"])
        o3_int, o3_ray, o3_mesh, o3_mesh_ms = run_open3d(seq, a.voxel_size, a.trunc_voxels)
        runs["o3_int"].append(o3_int)
        runs["o3_ray"].append(o3_ray)
        runs["o3_mesh"].append(o3_mesh_ms)
    for mode in ["band", "full"]:
        od = os.path.join(out, f"rust_{mode}")
        rust[mode]["mesh"] = o3d.io.read_triangle_mesh(os.path.join(od, "mesh.ply"))
    os.makedirs(out, exist_ok=True)
    o3d.io.write_triangle_mesh(os.path.join(out, "open3d_mesh.ply"), o3_mesh)
    rb, rf = rust["band"], rust["full"]
    best = {k: min(v) for k, v in runs.items()}
    fmt = lambda v: ", ".join(f"{x:.2f}" for x in v)
    print(f"\nframes: {len(seq)} at {W}x{H}, voxel {a.voxel_size} m, truncation {a.trunc_voxels} voxels, "
          f"threads: open3d {o3d.core.cuda.device_count() and 'cuda' or 'cpu'}, rust {rb['threads']}; "
          f"{len(runs['band'])} runs of each side, best run compared")
    print(f"{'':38}{'nbv-tsdf':>12}{'Open3D':>12}{'ratio':>9}  target")
    ratio = best["o3_int"] / best["band"]
    print(f"{'integrate, near-surface band (ms)':38}{best['band']:12.2f}{best['o3_int']:12.2f}{ratio:8.2f}x  >= 2x faster: {'met' if ratio >= 2 else 'MISSED'}")
    r2 = best["full"] / best["o3_int"]
    print(f"{'integrate, full carving (ms)':38}{best['full']:12.2f}{best['o3_int']:12.2f}{r2:8.2f}x  <= 3x Open3D band: {'met' if r2 <= 3 else 'MISSED'}")
    r3 = best["o3_ray"] / best["render"]
    print(f"{'render depth 640x480 (ms)':38}{best['render']:12.2f}{best['o3_ray']:12.2f}{r3:8.2f}x  >= 2x faster: {'met' if r3 >= 2 else 'MISSED'}")
    print(f"{'mesh extraction (ms)':38}{best['mesh']:12.2f}{best['o3_mesh']:12.2f}")
    print(f"every run (ms): band {fmt(runs['band'])} | full {fmt(runs['full'])} | Open3D integrate {fmt(runs['o3_int'])}")
    print(f"               render {fmt(runs['render'])} | Open3D ray_cast {fmt(runs['o3_ray'])}")
    for mode in ["band", "full"]:
        c = chamfer(rust[mode]["mesh"], o3_mesh)
        cm = 0.5 * (c[0] + c[1])
        print(f"Chamfer rust {mode} <-> open3d: mean {c[0]*1e3:.2f} / {c[1]*1e3:.2f} mm "
              f"(median {c[2]*1e3:.2f} / {c[3]*1e3:.2f} mm), symmetric mean {cm/a.voxel_size:.2f} voxels: "
              f"{'met' if cm <= a.voxel_size else 'MISSED'} (<= 1 voxel); within 1 voxel: "
              f"{(c[4] <= a.voxel_size).mean()*100:.1f}% / {(c[5] <= a.voxel_size).mean()*100:.1f}% of vertices")
    print(f"memory: rust band {rb['memory_bytes']/1e6:.1f} MB, full {rf['memory_bytes']/1e6:.1f} MB")


if __name__ == "__main__":
    sys.exit(main())
