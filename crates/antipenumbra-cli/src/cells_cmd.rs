//! The cell/portal subcommands:
//!
//! ```text
//! antipenumbra generate building --rooms N [--floors F] [--seed S] [-o model.json]
//! antipenumbra pvs MODEL(.json|.prt) --baseline [--threads T] [-o pvs.json]
//! ```
//!
//! `generate building` writes the model as JSON (with informational
//! `"boxes"` and `"kinds"` of the cells) or, with `--format prt1|prt2` or an
//! output name ending in `.prt`, as a Quake portal file.
//!
//! `pvs` writes `{"cells": N, "visible": [[...], ...], "method": "baseline",
//! "totals": {"average": a, "max": m, "pairs": p, "sequences": s, "seconds":
//! t}}` on one line: the sorted cells every cell may see (itself included),
//! the mean and largest set sizes, the number of (cell, visible cell) pairs,
//! the portal sequences followed and the wall-clock time. Without `-o` (or
//! with `-o -`) documents go to standard output; a one-line summary goes to
//! standard error.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context as _;
use clap::{Subcommand, ValueEnum};

use antipenumbra::cells::building::{self, BuildingOptions, PortalKind};
use antipenumbra::cells::pvs::{self, PvsMethod, PvsOptions};
use antipenumbra::cells::{Model, PrtFormat};

use crate::InputError;

/// What `generate` makes.
#[derive(Debug, Subcommand)]
pub enum GenerateCommand {
    /// An axis-aligned building: rooms of varied sizes on floors, doors,
    /// courtyards with windows, stairwells (deterministic for a seed).
    Building(BuildingArgs),
}

/// Options of `generate building`.
#[derive(Debug, clap::Args)]
pub struct BuildingArgs {
    /// The number of rooms (courtyards come on top).
    #[arg(long, default_value_t = 100)]
    pub rooms: usize,

    /// The number of floors.
    #[arg(long, default_value_t = 1)]
    pub floors: usize,

    /// The seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,

    /// Output file (`-`: standard output).
    #[arg(short, long, value_name = "FILE", default_value = "-")]
    pub output: PathBuf,

    /// Output format (default: `prt1` for a `.prt` output name, else `json`).
    #[arg(long, value_enum)]
    pub format: Option<ModelFormat>,
}

/// A model file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ModelFormat {
    /// The JSON model format.
    Json,
    /// A Quake `PRT1` portal file.
    Prt1,
    /// A Quake `PRT2` portal file.
    Prt2,
}

/// Options of `pvs`.
#[derive(Debug, clap::Args)]
pub struct PvsArgs {
    /// The model: JSON (`.json`) or a Quake portal file (`.prt`); `-` reads
    /// standard input (either format, told apart by its first bytes).
    #[arg(value_name = "MODEL")]
    pub model: PathBuf,

    /// Use the conservative Quake-`vis` style baseline.
    #[arg(long)]
    pub baseline: bool,

    /// Worker threads (default: one per core). The result does not depend
    /// on it.
    #[arg(long)]
    pub threads: Option<usize>,

    /// Output file (`-`: standard output).
    #[arg(short, long, value_name = "FILE", default_value = "-")]
    pub output: PathBuf,
}

/// Runs `generate ...`; returns what goes to standard output.
pub fn generate(cmd: GenerateCommand) -> anyhow::Result<Vec<u8>> {
    let GenerateCommand::Building(args) = cmd;
    let start = Instant::now();
    let b = building::generate(&BuildingOptions {
        rooms: args.rooms,
        floors: args.floors,
        seed: args.seed,
    })
    .map_err(|e| InputError(format!("generate building: {e}")))?;
    let format = args.format.unwrap_or_else(|| {
        if has_extension(&args.output, "prt") {
            ModelFormat::Prt1
        } else {
            ModelFormat::Json
        }
    });
    let mut text = match format {
        ModelFormat::Json => b.to_json(),
        ModelFormat::Prt1 => b.model.to_prt(PrtFormat::Prt1),
        ModelFormat::Prt2 => b.model.to_prt(PrtFormat::Prt2),
    };
    if !text.ends_with('\n') {
        text.push('\n');
    }
    let count = |k: PortalKind| b.portal_kinds.iter().filter(|&&x| x == k).count();
    eprintln!(
        "building: {} rooms on {} floors, {} courtyards, {} cells, {} portals ({} doors, {} windows, {} stairwells), {:.3} s",
        b.rooms,
        b.floors,
        b.model.cells - b.rooms,
        b.model.cells,
        b.model.portals.len(),
        count(PortalKind::Door),
        count(PortalKind::Window),
        count(PortalKind::Stairwell),
        start.elapsed().as_secs_f64()
    );
    emit(&args.output, text.into_bytes())
}

/// The output document of `pvs`.
#[derive(serde::Serialize)]
struct PvsDoc<'a> {
    cells: usize,
    visible: &'a [Vec<usize>],
    method: &'static str,
    totals: TotalsDoc,
}

#[derive(serde::Serialize)]
struct TotalsDoc {
    average: f64,
    max: usize,
    pairs: u64,
    sequences: u64,
    seconds: f64,
}

/// The method the options ask for.
fn method(args: &PvsArgs) -> Result<PvsMethod, InputError> {
    if args.baseline {
        Ok(PvsMethod::Baseline)
    } else {
        Err(InputError(
            "pvs: the exact method is not available yet; pass --baseline".to_string(),
        ))
    }
}

/// Runs `pvs ...`; returns what goes to standard output.
pub fn pvs(args: PvsArgs) -> anyhow::Result<Vec<u8>> {
    let method = method(&args)?;
    if args.threads == Some(0) {
        return Err(InputError("pvs: --threads must be at least 1".to_string()).into());
    }
    let (name, model) = load_model(&args.model)?;
    let result = pvs::pvs(
        &model,
        &PvsOptions {
            method,
            threads: args.threads,
        },
    );
    let t = result.totals();
    let doc = PvsDoc {
        cells: model.cells,
        visible: &result.visible,
        method: method.name(),
        totals: TotalsDoc {
            average: t.average,
            max: t.max,
            pairs: t.pairs,
            sequences: t.sequences,
            seconds: t.seconds,
        },
    };
    let mut bytes = serde_json::to_vec(&doc).context("cannot serialise the PVS")?;
    bytes.push(b'\n');
    eprintln!(
        "pvs ({}): {name}: {} cells, {} portals; average {:.2}, max {}, pairs {}, sequences {}, {:.3} s",
        method.name(),
        model.cells,
        model.portals.len(),
        t.average,
        t.max,
        t.pairs,
        t.sequences,
        t.seconds
    );
    emit(&args.output, bytes)
}

/// Reads a model file (or standard input for `-`).
fn load_model(path: &Path) -> Result<(String, Model), InputError> {
    if path.as_os_str() == "-" {
        let mut text = String::new();
        std::io::Read::read_to_string(&mut std::io::stdin(), &mut text)
            .map_err(|e| InputError(format!("cannot read the model from standard input: {e}")))?;
        let model = Model::parse(&text).map_err(|e| InputError(format!("<stdin>: {e}")))?;
        return Ok(("<stdin>".to_string(), model));
    }
    let name = path.display().to_string();
    let model = Model::load(path).map_err(|e| match e.kind {
        antipenumbra::cells::ModelErrorKind::Io(m) => InputError(m),
        _ => InputError(format!("{name}: {e}")),
    })?;
    Ok((name, model))
}

fn has_extension(path: &Path, ext: &str) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case(ext))
}

/// Writes `bytes` to `path`, or returns them for standard output if `path`
/// is `-`.
fn emit(path: &Path, bytes: Vec<u8>) -> anyhow::Result<Vec<u8>> {
    if path.as_os_str() == "-" {
        return Ok(bytes);
    }
    let mut f =
        std::fs::File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
    f.write_all(&bytes)
        .and_then(|()| f.flush())
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(Vec::new())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pvs_requires_a_method_for_now() {
        let args = PvsArgs {
            model: PathBuf::from("x.json"),
            baseline: false,
            threads: None,
            output: PathBuf::from("-"),
        };
        assert!(method(&args).is_err());
        let args = PvsArgs {
            baseline: true,
            ..args
        };
        assert_eq!(method(&args).unwrap(), PvsMethod::Baseline);
    }

    #[test]
    fn generate_then_pvs() {
        let dir = std::env::temp_dir().join(format!("ap-cells-cmd-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let model = dir.join("b.json");
        let out = generate(GenerateCommand::Building(BuildingArgs {
            rooms: 30,
            floors: 2,
            seed: 4,
            output: model.clone(),
            format: None,
        }))
        .unwrap();
        assert!(out.is_empty());
        let prt = dir.join("b.prt");
        generate(GenerateCommand::Building(BuildingArgs {
            rooms: 30,
            floors: 2,
            seed: 4,
            output: prt.clone(),
            format: None,
        }))
        .unwrap();
        let a = Model::load(&model).unwrap();
        let b = Model::load(&prt).unwrap();
        assert_eq!(a, b);
        let bytes = pvs(PvsArgs {
            model: prt.clone(),
            baseline: true,
            threads: Some(2),
            output: PathBuf::from("-"),
        })
        .unwrap();
        let doc: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
        assert_eq!(doc["cells"], a.cells);
        assert_eq!(doc["method"], "baseline");
        assert_eq!(doc["visible"].as_array().unwrap().len(), a.cells);
        for key in ["average", "max", "pairs", "sequences", "seconds"] {
            assert!(doc["totals"][key].is_number(), "{key}");
        }
        let err = pvs(PvsArgs {
            model: dir.join("missing.prt"),
            baseline: true,
            threads: None,
            output: PathBuf::from("-"),
        })
        .unwrap_err();
        assert!(err.downcast_ref::<InputError>().is_some());
        std::fs::remove_dir_all(&dir).ok();
    }
}
