//! `antipenumbra view`: what observers beyond the last hole see of the light
//! (the library's [`antipenumbra::view`]), and the `--depth` of the antiumbra
//! that `compute` reports.
//!
//! ```text
//! antipenumbra view SCENE.json --point X,Y,Z [--point X,Y,Z ...]
//!                              [--points FILE.json] [--format text|json]
//! ```
//!
//! `--points FILE.json` reads a JSON array of points, `[[x, y, z], ...]` (`-`
//! reads standard input, unless the scene comes from there). The points given
//! with `--point` come first, then those of the file, numbered from 0 in that
//! order. A point that is not strictly beyond the last hole's plane, or a
//! malformed `--point`, is bad input (exit status 2), and nothing is printed.

use std::io::Read as _;
use std::path::PathBuf;

use antipenumbra::view::{view_from, View};
use antipenumbra::Scene;

use crate::{json, load_scene, text, to_json, Format, InputError};

/// Arguments of `view`.
#[derive(Debug, clap::Args)]
#[command(group(
    clap::ArgGroup::new("observers")
        .required(true)
        .multiple(true)
        .args(["point", "points"])
))]
pub struct ViewArgs {
    /// Scene file, `{"polygons": [[[x, y, z], ...], ...]}` with the light
    /// source first; `-` reads standard input.
    #[arg(value_name = "SCENE.json")]
    pub scene: PathBuf,

    /// An observer, as three comma-separated numbers (may be repeated).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_point, allow_hyphen_values = true)]
    pub point: Vec<[f64; 3]>,

    /// A JSON file holding an array of observers `[[x, y, z], ...]`; `-` reads
    /// standard input.
    #[arg(long, value_name = "FILE.json")]
    pub points: Option<PathBuf>,

    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

/// Parses `X,Y,Z` (finite numbers, spaces allowed around them).
pub fn parse_point(s: &str) -> Result<[f64; 3], String> {
    let bad = || {
        format!("{s:?} is not a point: expected three comma-separated finite numbers X,Y,Z, such as 0.5,0.5,3")
    };
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(bad());
    }
    let mut p = [0.0; 3];
    for (c, part) in p.iter_mut().zip(&parts) {
        *c = part.parse::<f64>().map_err(|_| bad())?;
        if !c.is_finite() {
            return Err(bad());
        }
    }
    Ok(p)
}

/// Parses a positive finite depth.
pub fn parse_depth(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(d) if d > 0.0 && d.is_finite() => Ok(d),
        _ => Err(format!("{s:?} is not a depth: expected a positive number")),
    }
}

/// The default depth of the clipped antiumbra: twice the scene's extent along
/// the last hole's normal.
pub fn default_depth(scene: &Scene) -> f64 {
    antipenumbra::export::default_depth(scene)
}

/// Runs `view`: the bytes to print.
pub fn run(args: &ViewArgs) -> anyhow::Result<Vec<u8>> {
    if args.scene.as_os_str() == "-" && args.points.as_ref().is_some_and(|p| p.as_os_str() == "-") {
        return Err(InputError(
            "the scene and the points cannot both come from standard input".to_string(),
        )
        .into());
    }
    let (name, scene) = load_scene(&args.scene)?;
    let mut points = args.point.clone();
    if let Some(path) = &args.points {
        points.extend(load_points(path)?);
    }
    let views = views(&scene, &points)?;
    Ok(match args.format {
        Format::Text => text::view_report(&name, &scene, &views).into_bytes(),
        Format::Json => to_json(&json::ViewsDoc::new(&views))?,
    })
}

/// The view from every point, or the first bad point.
fn views(scene: &Scene, points: &[[f64; 3]]) -> Result<Vec<View>, InputError> {
    points
        .iter()
        .enumerate()
        .map(|(i, &p)| {
            view_from(scene, p)
                .map_err(|e| InputError(format!("point {i} ({}, {}, {}): {e}", p[0], p[1], p[2])))
        })
        .collect()
}

/// Reads a JSON array of points.
fn load_points(path: &std::path::Path) -> Result<Vec<[f64; 3]>, InputError> {
    let (name, text) = if path.as_os_str() == "-" {
        let mut text = String::new();
        std::io::stdin()
            .read_to_string(&mut text)
            .map_err(|e| InputError(format!("cannot read the points from standard input: {e}")))?;
        ("<stdin>".to_string(), text)
    } else {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| InputError(format!("cannot read points file {name}: {e}")))?;
        (name, text)
    };
    serde_json::from_str::<Vec<[f64; 3]>>(&text).map_err(|e| {
        InputError(format!(
            "{name}: expected a JSON array of points [[x, y, z], ...] ({e})"
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_parse() {
        assert_eq!(parse_point("1,2,3"), Ok([1.0, 2.0, 3.0]));
        assert_eq!(parse_point(" -0.5 , 1e-3,4 "), Ok([-0.5, 1e-3, 4.0]));
        for bad in ["1,2", "1,2,3,4", "a,b,c", "1,,3", "1,2,inf", "1,2,NaN", ""] {
            let err = parse_point(bad).unwrap_err();
            assert!(err.contains("X,Y,Z"), "{err}");
        }
    }

    #[test]
    fn depths_parse() {
        assert_eq!(parse_depth("2.5"), Ok(2.5));
        for bad in ["0", "-1", "inf", "x"] {
            assert!(parse_depth(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn default_depth_is_twice_the_extent() {
        let scene = antipenumbra::generate::doorways_parallel(2, 0.0);
        // Doors at x = 0, 1, 2: extent 2 along the last door's normal.
        assert!((default_depth(&scene) - 4.0).abs() < 1e-12);
    }
}
