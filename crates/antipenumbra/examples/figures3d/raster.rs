//! A small z-buffered triangle rasteriser with a perspective camera, for the
//! figures: flat two-sided Lambert shading, opaque triangles first, then
//! see-through ones blended back to front, rendered at `ss`× the output size
//! and box-filtered down (anti-aliasing).

/// A coloured triangle in world coordinates.
#[derive(Clone, Copy)]
pub struct Tri {
    pub p: [[f64; 3]; 3],
    /// Linear RGBA.
    pub color: [f32; 4],
    /// Emissive triangles are drawn unshaded.
    pub emissive: bool,
}

/// A look-at perspective camera; the zoom and the image centre are chosen
/// by [`render`] so that every triangle fits the image.
pub struct Camera {
    pub eye: [f64; 3],
    pub target: [f64; 3],
    pub up: [f64; 3],
}

pub struct Image {
    pub width: usize,
    pub height: usize,
    /// sRGB, 8 bits per channel.
    pub rgb: Vec<u8>,
}

// Small 3-vector helpers, also used by `main.rs`.

pub fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
pub fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}
pub fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = norm(a);
    [a[0] / n, a[1] / n, a[2] / n]
}

fn to_srgb(x: f32) -> u8 {
    let x = x.clamp(0.0, 1.0);
    let s = if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0 + 0.5) as u8
}

/// Renders the triangles on a white background.
pub fn render(tris: &[Tri], cam: &Camera, size: (usize, usize), ss: usize) -> Image {
    let (width, height) = size;
    let (w, h) = (width * ss, height * ss);
    // camera frame: forward f, right r, up u
    let f = unit(sub(cam.target, cam.eye));
    let r = unit(cross(f, cam.up));
    let u = cross(r, f);
    // fit: the range of the projective coordinates x/z and y/z of every vertex
    let (mut xr, mut yr) = (
        [f64::INFINITY, f64::NEG_INFINITY],
        [f64::INFINITY, f64::NEG_INFINITY],
    );
    for p in tris.iter().flat_map(|t| t.p.iter()) {
        let d = sub(*p, cam.eye);
        let z = dot(d, f);
        if z > 0.0 {
            let (x, y) = (dot(d, r) / z, dot(d, u) / z);
            xr = [xr[0].min(x), xr[1].max(x)];
            yr = [yr[0].min(y), yr[1].max(y)];
        }
    }
    let margin = 0.94;
    let focal = (margin * w as f64 / (xr[1] - xr[0])).min(margin * h as f64 / (yr[1] - yr[0]));
    let (cx, cy) = (0.5 * (xr[0] + xr[1]), 0.5 * (yr[0] + yr[1]));
    // light from above-left of the camera
    let light = unit([
        r[0] * -0.4 + u[0] * 0.6 - f[0] * 0.7,
        r[1] * -0.4 + u[1] * 0.6 - f[1] * 0.7,
        r[2] * -0.4 + u[2] * 0.6 - f[2] * 0.7,
    ]);
    // project: screen x, y (pixels) and view depth z
    let project = |p: [f64; 3]| -> [f64; 3] {
        let d = sub(p, cam.eye);
        let z = dot(d, f);
        [
            0.5 * w as f64 + focal * (dot(d, r) / z - cx),
            0.5 * h as f64 - focal * (dot(d, u) / z - cy),
            z,
        ]
    };
    let mut color = vec![[1.0f32, 1.0, 1.0]; w * h];
    let mut depth = vec![f64::INFINITY; w * h];
    let shade = |t: &Tri| -> [f32; 3] {
        if t.emissive {
            return [t.color[0], t.color[1], t.color[2]];
        }
        let n = unit(cross(sub(t.p[1], t.p[0]), sub(t.p[2], t.p[0])));
        let k = (0.3 + 0.7 * dot(n, light).abs()) as f32;
        [t.color[0] * k, t.color[1] * k, t.color[2] * k]
    };
    let draw = |t: &Tri, blend: bool, color: &mut Vec<[f32; 3]>, depth: &mut Vec<f64>| {
        let q = t.p.map(project);
        if q.iter()
            .any(|v| v[2] <= 1e-6 || !v.iter().all(|x| x.is_finite()))
        {
            return;
        }
        let area =
            (q[1][0] - q[0][0]) * (q[2][1] - q[0][1]) - (q[2][0] - q[0][0]) * (q[1][1] - q[0][1]);
        if area == 0.0 {
            return;
        }
        let c = shade(t);
        let a = t.color[3];
        let x0 = q
            .iter()
            .map(|v| v[0])
            .fold(f64::INFINITY, f64::min)
            .floor()
            .max(0.0) as usize;
        let x1 = q
            .iter()
            .map(|v| v[0])
            .fold(f64::NEG_INFINITY, f64::max)
            .ceil()
            .min(w as f64 - 1.0);
        let y0 = q
            .iter()
            .map(|v| v[1])
            .fold(f64::INFINITY, f64::min)
            .floor()
            .max(0.0) as usize;
        let y1 = q
            .iter()
            .map(|v| v[1])
            .fold(f64::NEG_INFINITY, f64::max)
            .ceil()
            .min(h as f64 - 1.0);
        if x1 < 0.0 || y1 < 0.0 {
            return;
        }
        let (x1, y1) = (x1 as usize, y1 as usize);
        let inv_z = q.map(|v| 1.0 / v[2]);
        for y in y0..=y1 {
            let py = y as f64 + 0.5;
            for x in x0..=x1 {
                let px = x as f64 + 0.5;
                let e = |i: usize, j: usize| {
                    (q[j][0] - q[i][0]) * (py - q[i][1]) - (q[j][1] - q[i][1]) * (px - q[i][0])
                };
                let (b0, b1, b2) = (e(1, 2) / area, e(2, 0) / area, e(0, 1) / area);
                if b0 < 0.0 || b1 < 0.0 || b2 < 0.0 {
                    continue;
                }
                let z = 1.0 / (b0 * inv_z[0] + b1 * inv_z[1] + b2 * inv_z[2]);
                let i = y * w + x;
                if z >= depth[i] {
                    continue;
                }
                if blend {
                    let o = color[i];
                    color[i] = [
                        o[0] * (1.0 - a) + c[0] * a,
                        o[1] * (1.0 - a) + c[1] * a,
                        o[2] * (1.0 - a) + c[2] * a,
                    ];
                } else {
                    color[i] = c;
                    depth[i] = z;
                }
            }
        }
    };
    for t in tris.iter().filter(|t| t.color[3] >= 1.0) {
        draw(t, false, &mut color, &mut depth);
    }
    let mut see_through: Vec<(f64, &Tri)> = tris
        .iter()
        .filter(|t| t.color[3] < 1.0)
        .map(|t| {
            let c = [0, 1, 2].map(|j| (t.p[0][j] + t.p[1][j] + t.p[2][j]) / 3.0);
            (dot(sub(c, cam.eye), f), t)
        })
        .collect();
    see_through.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (_, t) in see_through {
        draw(t, true, &mut color, &mut depth);
    }
    // box filter down to the output size
    let mut rgb = Vec::with_capacity(width * height * 3);
    for y in 0..height {
        for x in 0..width {
            let mut s = [0.0f32; 3];
            for dy in 0..ss {
                for dx in 0..ss {
                    let c = color[(y * ss + dy) * w + x * ss + dx];
                    for k in 0..3 {
                        s[k] += c[k];
                    }
                }
            }
            let n = (ss * ss) as f32;
            rgb.extend(s.map(|v| to_srgb(v / n)));
        }
    }
    Image { width, height, rgb }
}

/// Writes an 8-bit RGB PNG.
pub fn write_png(path: &std::path::Path, img: &Image) -> std::io::Result<()> {
    let file = std::io::BufWriter::new(std::fs::File::create(path)?);
    let mut enc = png::Encoder::new(file, img.width as u32, img.height as u32);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::High);
    let mut writer = enc.write_header().map_err(std::io::Error::other)?;
    writer
        .write_image_data(&img.rgb)
        .map_err(std::io::Error::other)?;
    writer.finish().map_err(std::io::Error::other)
}
