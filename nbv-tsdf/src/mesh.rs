//! Mesh of the fused surface by naive surface nets, optional crop, and a
//! binary PLY writer.
//!
//! The dual grid's cells have the voxel centres as corners. A cell whose 8
//! corners are all observed and whose TSDF changes sign gets one vertex: the
//! mean of the zero crossings on its 12 edges (linear interpolation of `f`).
//! Each lattice edge between two observed voxels of opposite sign emits one
//! quad (two triangles) joining the vertices of the 4 cells around it,
//! oriented so that the normal points from the inside (`f < 0`) to the
//! free side. Unknown voxels never produce surface, so the boundary between
//! observed and unobserved space is not meshed. Blocks are meshed in
//! parallel and concatenated in block order, so the mesh is deterministic.

use crate::error::TsdfError;
use crate::volume::{TsdfVolume, BLOCK_SIDE, HAS_OCCUPIED, NO_BLOCK};
use nbv_core::nalgebra::Point3;
use nbv_core::{Aabb, Sphere};
use rayon::prelude::*;
use std::io::Write;
use std::path::Path;

/// Region a mesh is cropped to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Crop {
    /// Keep what lies inside the sphere.
    Sphere(Sphere),
    /// Keep what lies inside the box.
    Box(Aabb),
}

impl Crop {
    /// Whether a point is kept.
    pub fn contains(&self, p: &Point3<f64>) -> bool {
        match self {
            Crop::Sphere(s) => (p - s.center).norm_squared() <= s.radius * s.radius,
            Crop::Box(b) => b.contains(p),
        }
    }
}

/// A triangle mesh, world coordinates, metres.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub vertices: Vec<[f32; 3]>,
    /// Triangles as vertex indices, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// Writes the mesh as binary little-endian PLY (float x, y, z vertices;
    /// `uchar int` face lists), which MeshLab and CloudCompare open.
    pub fn write_ply(&self, path: impl AsRef<Path>) -> Result<(), TsdfError> {
        let path = path.as_ref();
        let io = |source| TsdfError::Io {
            path: path.to_path_buf(),
            source,
        };
        let file = std::fs::File::create(path).map_err(io)?;
        let mut out = std::io::BufWriter::new(file);
        self.write_ply_to(&mut out).map_err(io)?;
        out.flush().map_err(io)
    }

    /// Writes the binary PLY to any writer.
    pub fn write_ply_to(&self, out: &mut impl Write) -> std::io::Result<()> {
        write!(
            out,
            "ply\nformat binary_little_endian 1.0\ncomment written by nbv-tsdf\n\
             element vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
             element face {}\nproperty list uchar int vertex_indices\nend_header\n",
            self.vertices.len(),
            self.triangles.len()
        )?;
        let mut buf = Vec::with_capacity(self.vertices.len() * 12 + self.triangles.len() * 13);
        for v in &self.vertices {
            for c in v {
                buf.extend_from_slice(&c.to_le_bytes());
            }
        }
        for t in &self.triangles {
            buf.push(3u8);
            for &i in t {
                buf.extend_from_slice(&(i as i32).to_le_bytes());
            }
        }
        out.write_all(&buf)
    }

    /// The mesh restricted to the crop: vertices outside are dropped, and
    /// the triangles that used them.
    pub fn cropped(&self, crop: &Crop) -> Mesh {
        let mut remap = vec![u32::MAX; self.vertices.len()];
        let mut vertices = Vec::new();
        for (i, v) in self.vertices.iter().enumerate() {
            let p = Point3::new(v[0] as f64, v[1] as f64, v[2] as f64);
            if crop.contains(&p) {
                remap[i] = vertices.len() as u32;
                vertices.push(*v);
            }
        }
        let triangles = self
            .triangles
            .iter()
            .filter_map(|t| {
                let m = [
                    remap[t[0] as usize],
                    remap[t[1] as usize],
                    remap[t[2] as usize],
                ];
                (!m.contains(&u32::MAX)).then_some(m)
            })
            .collect();
        Mesh {
            vertices,
            triangles,
        }
    }
}

/// Vertices of one block: (cell index inside the block, position).
type BlockVerts = Vec<(u16, [f32; 3])>;

impl TsdfVolume {
    /// Whether block `b` or one of its +x, +y, +z neighbours holds an
    /// occupied voxel (only then can a cell based in `b` change sign).
    fn may_have_surface(&self, bc: [usize; 3]) -> bool {
        for dz in 0..2 {
            for dy in 0..2 {
                for dx in 0..2 {
                    let c = [bc[0] + dx, bc[1] + dy, bc[2] + dz];
                    if c[0] < self.bdims[0] && c[1] < self.bdims[1] && c[2] < self.bdims[2] {
                        let b = self.block_linear(c[0], c[1], c[2]);
                        if self.summary[b] & HAS_OCCUPIED != 0 {
                            return true;
                        }
                    }
                }
            }
        }
        false
    }

    /// Observed TSDF value at in-grid integer coordinates (`None` unknown or outside).
    #[inline]
    fn f_at(&self, i: usize, j: usize, k: usize) -> Option<f32> {
        if i >= self.dims[0] || j >= self.dims[1] || k >= self.dims[2] {
            return None;
        }
        let v = self.voxel_in_grid(i, j, k);
        (v.weight > 0).then(|| v.value())
    }

    /// Surface-nets vertex of the cell with min corner `(i, j, k)`, if any.
    fn cell_vertex(&self, i: usize, j: usize, k: usize) -> Option<[f32; 3]> {
        let mut f = [0f32; 8];
        for (c, fc) in f.iter_mut().enumerate() {
            *fc = self.f_at(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1))?;
        }
        let neg = f.iter().filter(|&&v| v < 0.0).count();
        if neg == 0 || neg == 8 {
            return None;
        }
        let mut acc = [0f32; 3];
        let mut n = 0u32;
        for a in 0..3 {
            let bit = 1 << a;
            for c in 0..8 {
                if c & bit != 0 {
                    continue;
                }
                let (fa, fb) = (f[c], f[c | bit]);
                if (fa < 0.0) == (fb < 0.0) {
                    continue;
                }
                let s = fa / (fa - fb);
                let mut p = [(c & 1) as f32, ((c >> 1) & 1) as f32, ((c >> 2) & 1) as f32];
                p[a] = s;
                for q in 0..3 {
                    acc[q] += p[q];
                }
                n += 1;
            }
        }
        let vs = self.cfg.voxel_size;
        let base = [i, j, k];
        let mut out = [0f32; 3];
        for a in 0..3 {
            out[a] =
                (self.origin[a] + (base[a] as f64 + 0.5 + (acc[a] / n as f32) as f64) * vs) as f32;
        }
        Some(out)
    }

    /// Mesh of the fused surface (surface nets over observed voxels),
    /// optionally cropped. Parallel over blocks; deterministic.
    pub fn mesh(&self, crop: Option<Crop>) -> Mesh {
        // Pass 1: vertices per allocated block, in block order.
        let mut order: Vec<usize> = self.block_coord.iter().map(|&b| b as usize).collect();
        order.sort_unstable();
        let verts: Vec<BlockVerts> = order
            .par_iter()
            .map(|&b| {
                let bc = self.block_coords(b);
                let mut out = BlockVerts::new();
                if !self.may_have_surface(bc) {
                    return out;
                }
                for z in 0..BLOCK_SIDE {
                    for y in 0..BLOCK_SIDE {
                        for x in 0..BLOCK_SIDE {
                            let (i, j, k) = (
                                bc[0] * BLOCK_SIDE + x,
                                bc[1] * BLOCK_SIDE + y,
                                bc[2] * BLOCK_SIDE + z,
                            );
                            if let Some(p) = self.cell_vertex(i, j, k) {
                                out.push((((z * BLOCK_SIDE + y) * BLOCK_SIDE + x) as u16, p));
                            }
                        }
                    }
                }
                out
            })
            .collect();
        // Global vertex ids: block -> (offset, entry in `verts`).
        let mut block_entry = vec![NO_BLOCK; self.index.len()];
        let mut offsets = Vec::with_capacity(order.len());
        let mut total = 0u32;
        for (e, (&b, v)) in order.iter().zip(&verts).enumerate() {
            block_entry[b] = e as u32;
            offsets.push(total);
            total += v.len() as u32;
        }
        let vertex_id = |i: usize, j: usize, k: usize| -> Option<u32> {
            let (bi, bj, bk) = (i / BLOCK_SIDE, j / BLOCK_SIDE, k / BLOCK_SIDE);
            if bi >= self.bdims[0] || bj >= self.bdims[1] || bk >= self.bdims[2] {
                return None;
            }
            let e = block_entry[self.block_linear(bi, bj, bk)];
            if e == NO_BLOCK {
                return None;
            }
            let cell = (((k % BLOCK_SIDE) * BLOCK_SIDE + j % BLOCK_SIDE) * BLOCK_SIDE
                + i % BLOCK_SIDE) as u16;
            let list = &verts[e as usize];
            list.binary_search_by_key(&cell, |&(c, _)| c)
                .ok()
                .map(|p| offsets[e as usize] + p as u32)
        };
        // Pass 2: quads per block.
        let tris: Vec<Vec<[u32; 3]>> = order
            .par_iter()
            .map(|&b| {
                let bc = self.block_coords(b);
                let mut out = Vec::new();
                let ext = self.block_extent(bc);
                let slot = self.index[b];
                if slot == NO_BLOCK {
                    return out;
                }
                // Only blocks near occupied voxels can hold sign changes.
                let mut near = false;
                for dz in 0..2usize {
                    for dy in 0..2usize {
                        for dx in 0..2usize {
                            for sgn in [0usize, 1] {
                                let c = if sgn == 0 {
                                    [bc[0] + dx, bc[1] + dy, bc[2] + dz]
                                } else {
                                    [
                                        bc[0].wrapping_sub(dx),
                                        bc[1].wrapping_sub(dy),
                                        bc[2].wrapping_sub(dz),
                                    ]
                                };
                                if c[0] < self.bdims[0]
                                    && c[1] < self.bdims[1]
                                    && c[2] < self.bdims[2]
                                    && self.summary[self.block_linear(c[0], c[1], c[2])]
                                        & HAS_OCCUPIED
                                        != 0
                                {
                                    near = true;
                                }
                            }
                        }
                    }
                }
                if !near {
                    return out;
                }
                let block = &self.blocks[slot as usize];
                for z in 0..ext[2] {
                    for y in 0..ext[1] {
                        for x in 0..ext[0] {
                            let v0 = block.get((z * BLOCK_SIDE + y) * BLOCK_SIDE + x);
                            if v0.weight == 0 {
                                continue;
                            }
                            let f0 = v0.value();
                            let (i, j, k) = (
                                bc[0] * BLOCK_SIDE + x,
                                bc[1] * BLOCK_SIDE + y,
                                bc[2] * BLOCK_SIDE + z,
                            );
                            let p = [i, j, k];
                            for a in 0..3 {
                                let mut q = p;
                                q[a] += 1;
                                let Some(f1) = self.f_at(q[0], q[1], q[2]) else {
                                    continue;
                                };
                                if (f0 < 0.0) == (f1 < 0.0) {
                                    continue;
                                }
                                let (a1, a2) = ((a + 1) % 3, (a + 2) % 3);
                                if p[a1] == 0 || p[a2] == 0 {
                                    continue;
                                }
                                let cell = |o1: usize, o2: usize| {
                                    let mut c = p;
                                    c[a1] = c[a1] + o1 - 1;
                                    c[a2] = c[a2] + o2 - 1;
                                    vertex_id(c[0], c[1], c[2])
                                };
                                let (Some(c00), Some(c10), Some(c11), Some(c01)) =
                                    (cell(0, 0), cell(1, 0), cell(1, 1), cell(0, 1))
                                else {
                                    continue;
                                };
                                if f0 < 0.0 {
                                    out.push([c00, c10, c11]);
                                    out.push([c00, c11, c01]);
                                } else {
                                    out.push([c00, c11, c10]);
                                    out.push([c00, c01, c11]);
                                }
                            }
                        }
                    }
                }
                out
            })
            .collect();
        let mut mesh = Mesh {
            vertices: Vec::with_capacity(total as usize),
            triangles: Vec::with_capacity(tris.iter().map(|t| t.len()).sum()),
        };
        for v in verts {
            mesh.vertices.extend(v.into_iter().map(|(_, p)| p));
        }
        for t in tris {
            mesh.triangles.extend(t);
        }
        match crop {
            Some(c) => mesh.cropped(&c),
            None => mesh,
        }
    }
}
