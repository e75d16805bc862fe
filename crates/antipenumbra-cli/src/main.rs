//! `antipenumbra`: the command-line front end of the `antipenumbra` library.
//!
//! ```text
//! antipenumbra compute SCENE.json [--format text|json]
//! antipenumbra stab    SCENE.json [--format text|json]
//! antipenumbra view    SCENE.json --point X,Y,Z [--points FILE.json] [--format text|json]
//! antipenumbra generate building --rooms N [--floors F] [--seed S] [-o MODEL]
//! antipenumbra receiver SCENE.json --plane X,Y,Z,NX,NY,NZ [--extent U0,V0,U1,V1] [--format text|json]
//! antipenumbra export  SCENE.json -o OUT.glb|OUT.gltf|OUT.obj [--depth D]
//! antipenumbra render   SCENE.json --plane X,Y,Z,NX,NY,NZ [--extent ...] [--size WxH] -o FILE.png|FILE.svg
//! antipenumbra pvs      MODEL(.json|.prt) [--baseline|--might|--compare] [--witnesses] [--shard K/N] [-o PVS.json]
//! antipenumbra pvs merge SHARD.json... [-o PVS.json]
//! antipenumbra region   MODEL --from A --cell B --box X0,Y0,Z0,X1,Y1,Z1 [--from-box ...] | --queries Q.json
//! ```
//!
//! `compute` also reports the antiumbra, clipped to `--depth D` beyond the last
//! hole (default: twice the scene's extent along the last hole's normal); `view`
//! reports what observers see of the light ([`view_cmd`]).
//!
//! `SCENE.json` may be `-` to read the scene from standard input. The scene
//! format is the library's: `{"polygons": [[[x, y, z], ...], ...]}`, the light
//! source first, then the holes in traversal order. The JSON output formats
//! are specified in [`json`].
//!
//! Exit status:
//!
//! * 0: success, including "no line stabs the sequence" and a standard output
//!   closed early by the reader (broken pipe);
//! * 2: bad input: a usage error, an unreadable scene file, malformed JSON or
//!   an invalid scene (the message, on standard error as `error: ...`, names
//!   the file and, where one is at fault, the polygon and vertex);
//! * 1: any other failure (for example, standard output cannot be written).

mod cells_cmd;
mod export_cmd;
mod json;
mod receiver_cmd;
mod region_cmd;
mod render_cmd;
mod text;
mod view_cmd;

use std::io::{self, Read, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context as _;
use clap::{Parser, Subcommand, ValueEnum};

/// Exact visibility through a sequence of convex portals (Teller 1992):
/// the polytope of stabbing lines in Plücker space, its extremal stabbing
/// lines, and the stabbing query.
#[derive(Debug, Parser)]
#[command(name = "antipenumbra", version)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Build the polytope of stabbing lines and list the extremal stabbing
    /// lines (VV, VEE, 4E, degenerate), and the antiumbra.
    Compute(ComputeArgs),
    /// Decide whether any line stabs every polygon in order; print a witness
    /// line or the reason why none exists (exit status 0 either way).
    Stab(SceneArgs),
    /// What observers beyond the last hole see of the light: the visible
    /// polygon, the generator edges bounding it, the visible fraction, and
    /// whether the point is in the umbra, antipenumbra or antiumbra.
    View(view_cmd::ViewArgs),
    // Implemented in `cells_cmd`.
    /// Generate a cell/portal model.
    Generate {
        #[command(subcommand)]
        what: cells_cmd::GenerateCommand,
    },
    // Implemented in `cells_cmd`.
    /// Potentially visible sets of a cell/portal model.
    Pvs(cells_cmd::PvsArgs),
    /// Exact cell-to-region visibility: does a cell (or a box in it) see any
    /// point of a box in another cell?
    Region(region_cmd::RegionArgs),
    /// The traces of every extremal swath on a receiver plane beyond the last
    /// hole: segments (VE) and conic arcs (EEE), penumbral and internal.
    Receiver(receiver_cmd::ReceiverArgs),
    /// Write the polygons, extremal stabbing lines and swaths as a 3D model:
    /// glTF 2.0 (.glb, .gltf) or Wavefront OBJ (.obj + .mtl).
    Export(export_cmd::ExportArgs),
    /// The exact soft shadow on a receiver plane beyond the last hole, with
    /// the illumination discontinuity curves, as PNG and/or SVG.
    Render(render_cmd::RenderArgs),
}

#[derive(Debug, clap::Args)]
struct ComputeArgs {
    #[command(flatten)]
    common: SceneArgs,

    /// Clip the reported antiumbra this far beyond the last hole's plane
    /// (scene units; default: twice the scene's extent along its normal).
    #[arg(long, value_name = "D", value_parser = view_cmd::parse_depth)]
    depth: Option<f64>,
}

impl std::ops::Deref for ComputeArgs {
    type Target = SceneArgs;
    fn deref(&self) -> &SceneArgs {
        &self.common
    }
}

#[derive(Debug, clap::Args)]
struct SceneArgs {
    /// Scene file, `{"polygons": [[[x, y, z], ...], ...]}` with the light
    /// source first; `-` reads standard input.
    #[arg(value_name = "SCENE.json")]
    scene: PathBuf,

    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Format {
    /// A readable report.
    Text,
    /// One JSON document on one line (schema in README.md).
    Json,
}

/// Bad input: exit status 2.
#[derive(Debug)]
struct InputError(String);

impl std::fmt::Display for InputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for InputError {}

/// The global allocator: the exact PVS allocates and frees small vectors
/// (tight sets, rays, bounds) by the million, and glibc's `malloc` took
/// about 6% of its instructions (see ARCHITECTURE.md, Dependencies).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) if is_broken_pipe(&err) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            if err.downcast_ref::<InputError>().is_some() {
                ExitCode::from(2)
            } else {
                ExitCode::from(1)
            }
        }
    }
}

/// Whether the error comes from writing to a reader that went away.
fn is_broken_pipe(err: &anyhow::Error) -> bool {
    err.chain().any(|cause| {
        cause
            .downcast_ref::<io::Error>()
            .is_some_and(|e| e.kind() == io::ErrorKind::BrokenPipe)
    })
}

fn run(cli: Cli) -> anyhow::Result<()> {
    let output = match cli.command {
        Command::Compute(args) => {
            let (name, scene) = load_scene(&args.scene)?;
            let start = Instant::now();
            let result = antipenumbra::compute(&scene);
            let timing_ms = start.elapsed().as_secs_f64() * 1e3;
            let depth = args
                .depth
                .unwrap_or_else(|| view_cmd::default_depth(&scene));
            let antiumbra = antipenumbra::antiumbra::antiumbra(&scene);
            let clipped = antiumbra.clipped(depth);
            match args.format {
                Format::Text => {
                    let mut report = text::compute_report(&name, &scene, &result, timing_ms);
                    report.push_str(&text::antiumbra_report(&scene, &antiumbra, &clipped, depth));
                    report.into_bytes()
                }
                Format::Json => {
                    let mut doc = json::ComputeDoc::new(&scene, &result, timing_ms);
                    doc.antiumbra = Some(json::AntiumbraDoc::new(&antiumbra, &clipped, depth));
                    to_json(&doc)?
                }
            }
        }
        Command::Stab(args) => {
            let (name, scene) = load_scene(&args.scene)?;
            let answer = antipenumbra::stab_query(&scene);
            match args.format {
                Format::Text => text::stab_report(&name, &scene, &answer).into_bytes(),
                Format::Json => to_json(&json::StabDoc::new(&answer))?,
            }
        }
        Command::View(args) => view_cmd::run(&args)?,
        Command::Generate { what } => cells_cmd::generate(what)?,
        Command::Pvs(args) => cells_cmd::pvs(args)?,
        Command::Region(args) => region_cmd::run(args)?,
        Command::Receiver(args) => receiver_cmd::run(&args)?,
        Command::Export(args) => export_cmd::run(&args)?,
        Command::Render(args) => render_cmd::run(&args)?,
    };
    let mut stdout = io::stdout().lock();
    stdout
        .write_all(&output)
        .and_then(|()| stdout.flush())
        .context("cannot write to standard output")?;
    Ok(())
}

/// One JSON document on one line, and a newline.
fn to_json<T: serde::Serialize>(doc: &T) -> anyhow::Result<Vec<u8>> {
    let mut bytes = serde_json::to_vec(doc).context("cannot serialise the output")?;
    bytes.push(b'\n');
    Ok(bytes)
}

/// Reads and validates the scene; returns the name to report it by.
fn load_scene(path: &std::path::Path) -> Result<(String, antipenumbra::Scene), InputError> {
    let (name, text) = if path.as_os_str() == "-" {
        let name = "<stdin>".to_string();
        let mut text = String::new();
        io::stdin()
            .read_to_string(&mut text)
            .map_err(|e| InputError(format!("cannot read the scene from standard input: {e}")))?;
        (name, text)
    } else {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| InputError(format!("cannot read scene file {name}: {e}")))?;
        (name, text)
    };
    let scene =
        antipenumbra::Scene::from_json(&text).map_err(|e| InputError(format!("{name}: {e}")))?;
    Ok((name, scene))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cli_definition_is_valid() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }

    #[test]
    fn format_defaults_to_text() {
        let cli = Cli::try_parse_from(["antipenumbra", "stab", "x.json"]).unwrap();
        match cli.command {
            Command::Stab(args) => assert_eq!(args.format, Format::Text),
            other => panic!("parsed {other:?}"),
        }
        let cli =
            Cli::try_parse_from(["antipenumbra", "compute", "-", "--format", "json"]).unwrap();
        match cli.command {
            Command::Compute(args) => {
                assert_eq!(args.format, Format::Json);
                assert_eq!(args.scene, PathBuf::from("-"));
            }
            other => panic!("parsed {other:?}"),
        }
    }

    #[test]
    fn missing_file_is_an_input_error_naming_it() {
        let err = load_scene(std::path::Path::new("/nonexistent/dir/scene.json")).unwrap_err();
        assert!(err.0.contains("/nonexistent/dir/scene.json"), "{err}");
    }
}
