//! `antipenumbra export`: the scene, its extremal stabbing lines and its
//! swaths as a 3D model (the library's [`antipenumbra::export`]).
//!
//! ```text
//! antipenumbra export SCENE.json -o OUT.glb|OUT.gltf|OUT.obj
//!                     [--depth D] [--behind B] [--line-width W]
//!                     [--strips N] [--buffer embedded|separate]
//! ```
//!
//! The format follows the extension of `-o`: `.glb` (binary glTF 2.0),
//! `.gltf` (JSON glTF 2.0, with the buffer embedded as base64 or, with
//! `--buffer separate`, in `OUT.bin` next to it) or `.obj` (Wavefront OBJ,
//! with its materials in `OUT.mtl` next to it). Any other extension is bad
//! input (exit status 2). A one-line summary goes to standard output.

use std::path::{Path, PathBuf};
use std::time::Instant;

use antipenumbra::export::{gltf, obj, ExportOptions, Model};
use anyhow::Context as _;

use crate::{load_scene, view_cmd, InputError};

/// Arguments of `export`.
#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    /// Scene file, `{"polygons": [[[x, y, z], ...], ...]}` with the light
    /// source first; `-` reads standard input.
    #[arg(value_name = "SCENE.json")]
    pub scene: PathBuf,

    /// Output file: `.glb`, `.gltf` or `.obj`.
    #[arg(short = 'o', long = "output", value_name = "OUT")]
    pub output: PathBuf,

    /// Draw lines and swaths this far beyond the last hole's plane (scene
    /// units; default: twice the scene's extent along its normal).
    #[arg(long, value_name = "D", value_parser = view_cmd::parse_depth)]
    pub depth: Option<f64>,

    /// Start lines and swaths this far before the light's plane (scene units;
    /// default 0).
    #[arg(long, value_name = "B", default_value_t = 0.0, value_parser = parse_distance)]
    pub behind: f64,

    /// Width of the prisms drawn for extremal lines (scene units; default
    /// 0.3% of the scene's size).
    #[arg(long, value_name = "W", value_parser = view_cmd::parse_depth)]
    pub line_width: Option<f64>,

    /// Strips per swath (stabbing lines sampled along each swath, minus one).
    #[arg(long, value_name = "N", default_value_t = 32,
          value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub strips: u32,

    /// Where a `.gltf` file's buffer goes.
    #[arg(long, value_enum, default_value_t = BufferArg::Embedded)]
    pub buffer: BufferArg,
}

/// `--buffer`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BufferArg {
    /// Inside the `.gltf` file, as a base64 data URI.
    Embedded,
    /// In a `.bin` file next to the `.gltf` file.
    Separate,
}

/// Parses a non-negative finite distance.
pub fn parse_distance(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(d) if d >= 0.0 && d.is_finite() => Ok(d),
        _ => Err(format!(
            "{s:?} is not a distance: expected a non-negative number"
        )),
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum OutFormat {
    Glb,
    Gltf,
    Obj,
}

fn out_format(path: &Path) -> Result<OutFormat, InputError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("glb") => Ok(OutFormat::Glb),
        Some("gltf") => Ok(OutFormat::Gltf),
        Some("obj") => Ok(OutFormat::Obj),
        _ => Err(InputError(format!(
            "output file {}: unknown format: the name must end in .glb, .gltf or .obj",
            path.display()
        ))),
    }
}

/// The file next to `path` with extension `ext`, and its name (for URIs).
fn sibling(path: &Path, ext: &str) -> Result<(PathBuf, String), InputError> {
    let side = path.with_extension(ext);
    let name = side
        .file_name()
        .and_then(|n| n.to_str())
        .map(str::to_string)
        .ok_or_else(|| {
            InputError(format!(
                "output file {}: the name must be valid UTF-8",
                path.display()
            ))
        })?;
    Ok((side, name))
}

fn write(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    std::fs::write(path, bytes).with_context(|| format!("cannot write {}", path.display()))
}

/// Runs `export`: writes the files and returns the summary to print.
pub fn run(args: &ExportArgs) -> anyhow::Result<Vec<u8>> {
    let format = out_format(&args.output)?;
    let (name, scene) = load_scene(&args.scene)?;
    let start = Instant::now();
    let computation = antipenumbra::compute(&scene);
    let compute_ms = start.elapsed().as_secs_f64() * 1e3;
    let options = ExportOptions {
        depth: args.depth,
        behind: args.behind,
        line_width: args.line_width,
        strips: args.strips as usize,
        ..ExportOptions::default()
    };
    let start = Instant::now();
    let model = Model::build(&scene, &computation, &options)
        .map_err(|e| InputError(format!("{name}: {e}")))?;
    let mut written: Vec<(PathBuf, usize)> = Vec::new();
    match format {
        OutFormat::Glb => {
            let bytes = gltf::to_glb(&model);
            write(&args.output, &bytes)?;
            written.push((args.output.clone(), bytes.len()));
        }
        OutFormat::Gltf => match args.buffer {
            BufferArg::Embedded => {
                let (text, _) = gltf::to_gltf(&model, gltf::Buffer::Embedded);
                write(&args.output, text.as_bytes())?;
                written.push((args.output.clone(), text.len()));
            }
            BufferArg::Separate => {
                let (bin_path, bin_name) = sibling(&args.output, "bin")?;
                let (text, bin) = gltf::to_gltf(&model, gltf::Buffer::External(&bin_name));
                write(&args.output, text.as_bytes())?;
                write(&bin_path, &bin)?;
                written.push((args.output.clone(), text.len()));
                written.push((bin_path, bin.len()));
            }
        },
        OutFormat::Obj => {
            let (mtl_path, mtl_name) = sibling(&args.output, "mtl")?;
            let (obj_text, mtl_text) = obj::to_obj(&model, &mtl_name);
            write(&args.output, obj_text.as_bytes())?;
            write(&mtl_path, mtl_text.as_bytes())?;
            written.push((args.output.clone(), obj_text.len()));
            written.push((mtl_path, mtl_text.len()));
        }
    }
    let export_ms = start.elapsed().as_secs_f64() * 1e3;
    let (vertices, triangles) = model.counts();
    let count = |f: fn(&antipenumbra::export::PartKind) -> bool| {
        model.parts.iter().filter(|p| f(&p.kind)).count()
    };
    use antipenumbra::export::PartKind as K;
    let files: Vec<String> = written
        .iter()
        .map(|(p, n)| format!("{} ({n} bytes)", p.display()))
        .collect();
    let summary = format!(
        "Exported {name}: {} polygons, {} extremal lines, {} swaths; {vertices} vertices, \
         {triangles} triangles\n  wrote {}\n  compute {compute_ms:.1} ms, export {export_ms:.1} ms\n",
        count(|k| matches!(k, K::Light | K::Hole(_))),
        count(|k| matches!(k, K::Line { .. })),
        count(|k| matches!(k, K::Swath { .. })),
        files.join(", "),
    );
    Ok(summary.into_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_follow_the_extension() {
        assert_eq!(out_format(Path::new("a/b.glb")).unwrap(), OutFormat::Glb);
        assert_eq!(out_format(Path::new("b.GLTF")).unwrap(), OutFormat::Gltf);
        assert_eq!(out_format(Path::new("b.obj")).unwrap(), OutFormat::Obj);
        for bad in ["b.png", "b", "b.glb.txt"] {
            let err = out_format(Path::new(bad)).unwrap_err();
            assert!(err.0.contains(bad), "{err}");
        }
    }

    #[test]
    fn distances_parse() {
        assert_eq!(parse_distance("0"), Ok(0.0));
        assert_eq!(parse_distance("1.5"), Ok(1.5));
        for bad in ["-1", "x", "inf", "NaN"] {
            assert!(parse_distance(bad).is_err(), "{bad}");
        }
    }
}
