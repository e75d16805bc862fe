//! `antipenumbra render`: the exact soft shadow on a receiver plane, with the
//! discontinuity curves (the library's [`antipenumbra::render`]).
//!
//! ```text
//! antipenumbra render SCENE.json --plane X,Y,Z,NX,NY,NZ
//!                     [--extent UMIN,VMIN,UMAX,VMAX] [--size WxH]
//!                     -o FILE.png|FILE.svg [-o ...] [--no-curves]
//! ```
//!
//! * `--plane`: a point of the receiver plane and its normal. The picture is
//!   seen from the side the normal points to; irradiance is received on the
//!   side facing the light. Plane coordinates `(u, v)` are measured from the
//!   point along the library's frame ([`antipenumbra::render::Receiver`]):
//!   for a normal along `+z`, `u` is `+x` and `v` is `+y`.
//! * `--extent`: the rectangle of plane coordinates shown. By default, the box
//!   around where the swaths cross the plane, with a 10% margin, widened to the
//!   image's aspect ratio. Every corner must be strictly beyond the last hole.
//! * `--size`: pixels, `1024x1024` by default.
//! * `-o`: the output files, by extension: `.png` writes the tone-mapped
//!   shadow (sRGB grey, the brightest pixel white, the umbra black) with the
//!   curves drawn over it; `.svg` writes the curves as vector art with the lit
//!   region's outline and a legend. May be repeated.
//! * `--no-curves`: leave the curves out (the PNG is then the bare shadow).
//!
//! Curves: the receiver traces of [`antipenumbra::receiver`] clipped to the
//! extent; for a plane tilted through the scene (which that module does not
//! accept) coarser curves through the swaths' sample lines, as the report
//! says. Penumbral in warm colours (red VE, orange EEE), internal in cool
//! colours (blue VE, cyan EEE); VE solid, EEE dashed, degenerate dotted.
//!
//! A progress bar on standard error follows the rows while standard error is
//! a terminal. Standard output gets a short report. Bad arguments, a plane not
//! beyond the last hole and bad sizes are input errors (exit status 2); an
//! output file that cannot be written exits with status 1, before any
//! rendering is done.

use std::io::{IsTerminal as _, Write as _};
use std::path::{Path, PathBuf};
use std::time::Instant;

use antipenumbra::kernel::predicates::Sign;
use antipenumbra::render::{
    self, curves, outline, raster, svg, Extent, Receiver, RenderSettings, ShadowImage,
};
use antipenumbra::{Scene, SwathClass};
use anyhow::Context as _;

use crate::{load_scene, InputError};

/// Arguments of `render`.
#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// Scene file, `{"polygons": [[[x, y, z], ...], ...]}` with the light
    /// source first; `-` reads standard input.
    #[arg(value_name = "SCENE.json")]
    pub scene: PathBuf,

    /// The receiver plane: a point and a normal, six comma-separated numbers.
    #[arg(long, value_name = "X,Y,Z,NX,NY,NZ", value_parser = parse_plane, allow_hyphen_values = true)]
    pub plane: [f64; 6],

    /// The rectangle of plane coordinates shown (default: around the lit
    /// region, with a margin).
    #[arg(long, value_name = "UMIN,VMIN,UMAX,VMAX", value_parser = parse_extent, allow_hyphen_values = true)]
    pub extent: Option<[f64; 4]>,

    /// Image size in pixels.
    #[arg(long, value_name = "WxH", default_value = "1024x1024", value_parser = parse_size)]
    pub size: (usize, usize),

    /// Output file: `.png` (the shadow with the curves) or `.svg` (the curves
    /// as vector art); may be repeated.
    #[arg(short = 'o', long = "output", value_name = "FILE", required = true)]
    pub output: Vec<PathBuf>,

    /// Do not draw the discontinuity curves.
    #[arg(long)]
    pub no_curves: bool,
}

/// Parses `X,Y,Z,NX,NY,NZ`.
pub fn parse_plane(s: &str) -> Result<[f64; 6], String> {
    let v = numbers(s, 6).ok_or_else(|| {
        format!(
            "{s:?} is not a plane: expected six comma-separated finite numbers X,Y,Z,NX,NY,NZ \
             (a point and a normal), such as 0,0,6,0,0,1"
        )
    })?;
    if v[3..].iter().all(|&c| c == 0.0) {
        return Err(format!(
            "{s:?}: the plane's normal (NX,NY,NZ) must not be zero"
        ));
    }
    Ok(std::array::from_fn(|i| v[i]))
}

/// Parses `UMIN,VMIN,UMAX,VMAX` with `UMIN < UMAX` and `VMIN < VMAX`.
pub fn parse_extent(s: &str) -> Result<[f64; 4], String> {
    let v = numbers(s, 4).ok_or_else(|| {
        format!("{s:?} is not an extent: expected four comma-separated finite numbers UMIN,VMIN,UMAX,VMAX")
    })?;
    if !(v[0] < v[2] && v[1] < v[3]) {
        return Err(format!(
            "{s:?}: the extent needs UMIN < UMAX and VMIN < VMAX"
        ));
    }
    Ok([v[0], v[1], v[2], v[3]])
}

/// Parses `WxH` (each between 1 and [`render::MAX_SIDE`]).
pub fn parse_size(s: &str) -> Result<(usize, usize), String> {
    let bad = || {
        format!(
            "{s:?} is not an image size: expected WxH with whole numbers from 1 to {}, such as 1024x1024",
            render::MAX_SIDE
        )
    };
    let (w, h) = s.trim().split_once(['x', 'X']).ok_or_else(bad)?;
    let w: usize = w.trim().parse().map_err(|_| bad())?;
    let h: usize = h.trim().parse().map_err(|_| bad())?;
    if !(1..=render::MAX_SIDE).contains(&w) || !(1..=render::MAX_SIDE).contains(&h) {
        return Err(bad());
    }
    if w * h > render::MAX_PIXELS {
        return Err(format!(
            "{s:?}: at most {} pixels in all",
            render::MAX_PIXELS
        ));
    }
    Ok((w, h))
}

fn numbers(s: &str, n: usize) -> Option<Vec<f64>> {
    let v: Vec<f64> = s
        .split(',')
        .map(|p| p.trim().parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect::<Option<_>>()?;
    (v.len() == n).then_some(v)
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum OutputKind {
    Png,
    Svg,
}

fn output_kind(path: &Path) -> Result<OutputKind, InputError> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("png") => Ok(OutputKind::Png),
        Some("svg") => Ok(OutputKind::Svg),
        _ => Err(InputError(format!(
            "output {}: unknown kind of file; the name must end in .png or .svg",
            path.display()
        ))),
    }
}

/// Runs `render`: writes the files, returns the report for standard output.
pub fn run(args: &RenderArgs) -> anyhow::Result<Vec<u8>> {
    let outputs: Vec<(PathBuf, OutputKind)> = args
        .output
        .iter()
        .map(|p| output_kind(p).map(|k| (p.clone(), k)))
        .collect::<Result<_, _>>()?;
    let (name, scene) = load_scene(&args.scene)?;
    let [x, y, z, nx, ny, nz] = args.plane;
    let receiver = Receiver::new([x, y, z], [nx, ny, nz]).ok_or_else(|| {
        InputError("--plane: the point and the normal must be finite, the normal nonzero".into())
    })?;
    let last = scene.polygon_count() - 1;
    if scene.plane_side(last, receiver.point) != Sign::Positive {
        return Err(InputError(format!(
            "--plane: the point ({x}, {y}, {z}) is not beyond the last hole: it is not strictly on \
             the forward side of the plane of polygon {last} of {name}"
        ))
        .into());
    }
    let (width, height) = args.size;
    let need_computation = !args.no_curves || args.extent.is_none();
    let computation = need_computation.then(|| antipenumbra::compute(&scene));
    let extent = match args.extent {
        Some([u0, v0, u1, v1]) => Extent {
            min: [u0, v0],
            max: [u1, v1],
        },
        None => render::default_extent(
            &scene,
            computation.as_ref().expect("computed"),
            &receiver,
            width as f64 / height as f64,
        ),
    };
    let settings = RenderSettings {
        receiver,
        extent,
        width,
        height,
        radiance: 1.0,
    };
    render::check_settings(&scene, &settings).map_err(|e| InputError(format!("{name}: {e}")))?;
    // Open every output first, so that an unwritable path fails before the work.
    let mut files = Vec::new();
    for (path, kind) in &outputs {
        let file = std::fs::File::create(path)
            .with_context(|| format!("cannot write output file {}", path.display()))?;
        files.push((path.clone(), *kind, file));
    }

    let progress = if std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new(height as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "rendering {bar:40} {pos}/{len} rows, {elapsed} (ETA {eta})",
        ) {
            bar.set_style(style);
        }
        bar
    } else {
        indicatif::ProgressBar::hidden()
    };
    let start = Instant::now();
    let image = render::render(&scene, &settings, &|| progress.inc(1))
        .map_err(|e| InputError(format!("{name}: {e}")))?;
    progress.finish_and_clear();
    let render_s = start.elapsed().as_secs_f64();

    let (traces, fallback) = match (&computation, args.no_curves) {
        (Some(c), false) => curves::traces_on(&scene, c, &receiver, Some(&extent)),
        _ => (Vec::new(), None),
    };
    let exposure = image.exposure(&scene);
    let mut report = String::new();
    report.push_str(&format!(
        "Rendered {name} on the plane through ({x}, {y}, {z}) with normal ({nx}, {ny}, {nz})\n  \
         {width}x{height} pixels, u in [{}, {}], v in [{}, {}], in {render_s:.2} s ({:.2} µs per pixel)\n  \
         largest irradiance {exposure:.6} (radiance 1; white in the PNG)\n",
        extent.min[0],
        extent.max[0],
        extent.min[1],
        extent.max[1],
        render_s * 1e6 / (width * height) as f64,
    ));
    report.push_str(&region_summary(&image));
    if !args.no_curves {
        let count = |c| traces.iter().filter(|t| t.class == c).count();
        report.push_str(&format!(
            "  curves: {} penumbral, {} internal{}\n",
            count(SwathClass::Penumbral),
            count(SwathClass::Internal),
            match &fallback {
                None => String::new(),
                Some(e) => format!(
                    " (approximate, from the swaths' sample lines: the exact traces need \
                     the whole scene behind the plane: {e})"
                ),
            }
        ));
    }
    for (path, kind, mut file) in files {
        let bytes = match kind {
            OutputKind::Png => png_bytes(&image, &traces, exposure)?,
            OutputKind::Svg => svg_bytes(&scene, &image, &traces, &name),
        };
        file.write_all(&bytes)
            .and_then(|()| file.flush())
            .with_context(|| format!("cannot write output file {}", path.display()))?;
        report.push_str(&format!("  wrote {}\n", path.display()));
    }
    Ok(report.into_bytes())
}

fn region_summary(image: &ShadowImage) -> String {
    use antipenumbra::view::Region;
    let n = image.regions.len() as f64;
    let share = |r: Region| 100.0 * image.regions.iter().filter(|&&x| x == r).count() as f64 / n;
    format!(
        "  pixels: {:.1}% umbra, {:.1}% antipenumbra, {:.1}% antiumbra\n",
        share(Region::Umbra),
        share(Region::Antipenumbra),
        share(Region::Antiumbra)
    )
}

fn png_bytes(
    image: &ShadowImage,
    traces: &[curves::TraceCurve],
    exposure: f64,
) -> anyhow::Result<Vec<u8>> {
    let mut rgb = image.to_rgb(exposure);
    raster::draw_curves(
        &mut rgb,
        image,
        traces,
        svg::line_width(image.width(), image.height()),
    );
    Ok(render::encode_png(image.width(), image.height(), &rgb)?)
}

fn svg_bytes(
    scene: &Scene,
    image: &ShadowImage,
    traces: &[curves::TraceCurve],
    name: &str,
) -> Vec<u8> {
    let loops = outline::lit_outline(scene, image);
    svg::curves_svg(
        image,
        traces,
        &loops,
        &format!("Illumination discontinuities of {name} on a receiver plane"),
    )
    .into_bytes()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arguments_parse() {
        assert_eq!(
            parse_plane("0,0,6,0,0,1"),
            Ok([0.0, 0.0, 6.0, 0.0, 0.0, 1.0])
        );
        assert!(parse_plane("0,0,6,0,0,0").unwrap_err().contains("normal"));
        for bad in ["0,0,6", "a,b,c,d,e,f", "0,0,6,0,0,inf", "1,2,3,4,5,6,7"] {
            assert!(
                parse_plane(bad).unwrap_err().contains("X,Y,Z,NX,NY,NZ"),
                "{bad}"
            );
        }
        assert_eq!(parse_extent("-1,-2,3,4"), Ok([-1.0, -2.0, 3.0, 4.0]));
        assert!(parse_extent("1,0,0,1").unwrap_err().contains("UMIN < UMAX"));
        assert!(parse_extent("1,2,3").is_err());
        assert_eq!(parse_size("1024x768"), Ok((1024, 768)));
        assert_eq!(parse_size("8X8"), Ok((8, 8)));
        for bad in ["0x5", "5x0", "x", "10", "-1x5", "99999x1", "axb"] {
            assert!(parse_size(bad).unwrap_err().contains("WxH"), "{bad}");
        }
        assert!(parse_size("16384x16384").unwrap_err().contains("pixels"));
        assert_eq!(output_kind(Path::new("a/b.PNG")).unwrap(), OutputKind::Png);
        assert_eq!(output_kind(Path::new("c.svg")).unwrap(), OutputKind::Svg);
        assert!(output_kind(Path::new("c.jpg"))
            .unwrap_err()
            .0
            .contains(".png or .svg"));
    }
}
