//! Pictures of a run: a top-down PNG of the planning maps per NBV and the
//! Fig. 11 curve (unknown POI voxels after each NBV) as SVG.

use nbv_core::{Candidate, FeetPose, GroundMaps, Poi};
use plotters::prelude::*;
use std::path::Path;

/// Errors writing pictures.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum VizError {
    /// The file could not be written.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// PNG encoding failed.
    #[error("PNG encoding of {path} failed: {message}")]
    Png {
        /// The file.
        path: String,
        /// The encoder's message.
        message: String,
    },
    /// SVG drawing failed.
    #[error("SVG drawing of {path} failed: {message}")]
    Svg {
        /// The file.
        path: String,
        /// The drawing backend's message.
        message: String,
    },
}

/// An RGB raster for [`top_down_png`].
struct Raster {
    w: usize,
    h: usize,
    px: Vec<[u8; 3]>,
}

impl Raster {
    fn put(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as usize) < self.w && (y as usize) < self.h {
            self.px[y as usize * self.w + x as usize] = c;
        }
    }
    fn disc(&mut self, x: f64, y: f64, r: f64, c: [u8; 3]) {
        let ri = r.ceil() as i64;
        for dy in -ri..=ri {
            for dx in -ri..=ri {
                if ((dx * dx + dy * dy) as f64) <= r * r {
                    self.put(x.round() as i64 + dx, y.round() as i64 + dy, c);
                }
            }
        }
    }
    fn line(&mut self, a: (f64, f64), b: (f64, f64), c: [u8; 3]) {
        let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as usize).max(1);
        for k in 0..=n {
            let t = k as f64 / n as f64;
            self.put(
                (a.0 + (b.0 - a.0) * t).round() as i64,
                (a.1 + (b.1 - a.1) * t).round() as i64,
                c,
            );
        }
    }
}

/// What to draw over the maps in [`top_down_png`].
#[derive(Debug, Clone, Default)]
pub struct TopDownScene<'a> {
    /// Candidates after FilterPoses (small grey dots at their feet poses).
    pub candidates: &'a [Candidate],
    /// The chosen feet pose (green arrow).
    pub chosen: Option<FeetPose>,
    /// The robot's feet pose at the start of the iteration (blue arrow).
    pub robot: Option<FeetPose>,
    /// Footstep centres of the walk, in order (red / green by leg parity).
    pub footsteps: &'a [(bool, FeetPose)],
    /// The POI (yellow).
    pub poi: Option<Poi>,
}

/// Writes a top-down PNG: M2D^e occupied cells black, M2D cells dark grey,
/// MU light blue, frontier cells blue, free white; then the overlay.
/// `scale` is pixels per map cell (>= 1).
pub fn top_down_png(
    path: &Path,
    maps: &GroundMaps,
    scene: &TopDownScene<'_>,
    scale: usize,
) -> Result<(), VizError> {
    let g = &maps.m2d_e;
    let s = scale.max(1);
    let (w, h) = (g.width * s, g.height * s);
    let mut r = Raster {
        w,
        h,
        px: vec![[255, 255, 255]; w * h],
    };
    for j in 0..g.height {
        for i in 0..g.width {
            let k = g.index(i, j);
            let c = if maps.m2d.data[k] && !maps.mu.data[k] {
                [40, 40, 40]
            } else if maps.mu.data[k] {
                [190, 215, 245]
            } else if g.data[k] {
                [120, 120, 120]
            } else {
                continue;
            };
            for dy in 0..s {
                for dx in 0..s {
                    // Image row 0 is the largest y.
                    r.put((i * s + dx) as i64, ((g.height - 1 - j) * s + dy) as i64, c);
                }
            }
        }
    }
    for &(i, j) in &maps.frontier {
        for dy in 0..s {
            for dx in 0..s {
                r.put(
                    (i * s + dx) as i64,
                    ((g.height - 1 - j) * s + dy) as i64,
                    [30, 90, 220],
                );
            }
        }
    }
    let to_px = |x: f64, y: f64| -> (f64, f64) {
        let u = (x - g.origin.x) / g.cell * s as f64;
        let v = h as f64 - (y - g.origin.y) / g.cell * s as f64;
        (u, v)
    };
    for c in scene.candidates {
        let (u, v) = to_px(c.feet.x, c.feet.y);
        r.disc(u, v, 0.6 * s as f64 / 2.0, [160, 160, 160]);
    }
    let arrow = |r: &mut Raster, p: &FeetPose, col: [u8; 3]| {
        let (u, v) = to_px(p.x, p.y);
        let len = 3.0 * s as f64;
        r.disc(u, v, s as f64 * 0.8, col);
        r.line(
            (u, v),
            (u + len * p.theta.cos(), v - len * p.theta.sin()),
            col,
        );
    };
    for (k, (left, p)) in scene.footsteps.iter().enumerate() {
        let (u, v) = to_px(p.x, p.y);
        let col = if *left { [200, 30, 30] } else { [30, 160, 30] };
        r.disc(u, v, s as f64 * 0.5, col);
        if k > 0 {
            let q = scene.footsteps[k - 1].1;
            let (a, b) = to_px(q.x, q.y);
            r.line((a, b), (u, v), [250, 150, 150]);
        }
    }
    if let Some(p) = &scene.robot {
        arrow(&mut r, p, [20, 60, 200]);
    }
    if let Some(p) = &scene.chosen {
        arrow(&mut r, p, [0, 170, 0]);
    }
    if let Some(poi) = &scene.poi {
        let (u, v) = to_px(poi.center.x, poi.center.y);
        r.disc(u, v, s as f64, [230, 190, 0]);
        let rr = poi.radius / g.cell * s as f64;
        let n = (rr * 8.0).ceil().max(16.0) as usize;
        for k in 0..n {
            let a = k as f64 / n as f64 * std::f64::consts::TAU;
            let b = (k + 1) as f64 / n as f64 * std::f64::consts::TAU;
            r.line(
                (u + rr * a.cos(), v + rr * a.sin()),
                (u + rr * b.cos(), v + rr * b.sin()),
                [230, 190, 0],
            );
        }
    }
    let file = std::fs::File::create(path).map_err(|source| VizError::Io {
        path: path.display().to_string(),
        source,
    })?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w as u32, h as u32);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let png_err = |e: png::EncodingError| VizError::Png {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let mut writer = enc.write_header().map_err(png_err)?;
    let bytes: Vec<u8> = r.px.iter().flatten().copied().collect();
    writer.write_image_data(&bytes).map_err(png_err)?;
    writer.finish().map_err(png_err)
}

/// One curve of the Fig. 11 plot.
#[derive(Debug, Clone)]
pub struct UnknownSeries {
    /// Legend label ("proposed", "standard").
    pub label: String,
    /// Unknown POI voxels after the initial scan (index 0) and after each NBV.
    pub values: Vec<usize>,
    /// Whether each NBV (index >= 1) was a TARGET view (drawn as a diamond).
    pub target: Vec<bool>,
}

/// Writes the Fig. 11 plot: unknown voxels in the POI sphere after each NBV.
pub fn unknown_svg(path: &Path, title: &str, series: &[UnknownSeries]) -> Result<(), VizError> {
    let svg_err = |e: String| VizError::Svg {
        path: path.display().to_string(),
        message: e,
    };
    let root = SVGBackend::new(path, (720, 420)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| svg_err(e.to_string()))?;
    let n = series
        .iter()
        .map(|s| s.values.len())
        .max()
        .unwrap_or(1)
        .max(2);
    let ymax = series
        .iter()
        .flat_map(|s| s.values.iter().copied())
        .max()
        .unwrap_or(1)
        .max(1) as f64
        * 1.1;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(35)
        .y_label_area_size(70)
        .build_cartesian_2d(-0.2f64..(n as f64 - 0.8), 0f64..ymax)
        .map_err(|e| svg_err(e.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("NBV (0 = initial scan)")
        .y_desc("unknown voxels in the POI sphere")
        .draw()
        .map_err(|e| svg_err(e.to_string()))?;
    let colors = [
        RGBColor(200, 60, 20),
        RGBColor(30, 90, 200),
        RGBColor(30, 150, 60),
    ];
    for (k, s) in series.iter().enumerate() {
        let col = colors[k % colors.len()];
        let pts: Vec<(f64, f64)> = s
            .values
            .iter()
            .enumerate()
            .map(|(i, &v)| (i as f64, v as f64))
            .collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), col.stroke_width(2)))
            .map_err(|e| svg_err(e.to_string()))?
            .label(s.label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2)));
        chart
            .draw_series(pts.iter().enumerate().map(|(i, &(x, y))| {
                let diamond = i > 0 && s.target.get(i - 1).copied().unwrap_or(false);
                let style = if diamond {
                    col.filled()
                } else {
                    col.stroke_width(1)
                };
                EmptyElement::at((x, y))
                    + Polygon::new(vec![(0, -6), (6, 0), (0, 6), (-6, 0)], style)
            }))
            .map_err(|e| svg_err(e.to_string()))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| svg_err(e.to_string()))?;
    root.present().map_err(|e| svg_err(e.to_string()))
}
