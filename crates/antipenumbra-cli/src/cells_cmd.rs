//! The cell/portal subcommands:
//!
//! ```text
//! antipenumbra generate building --rooms N [--floors F] [--seed S] [-o model.json]
//! antipenumbra pvs MODEL(.json|.prt) [--baseline | --might | --compare] [--witnesses] [--compact]
//!                  [--lines closed|open] [--shard K/N] [--threads T] [-o pvs.json]
//! antipenumbra pvs merge SHARD.json... [--compact] [-o pvs.json]
//! ```
//!
//! `generate building` writes the model as JSON (with informational
//! `"boxes"` and `"kinds"` of the cells) or, with `--format prt1|prt2` or an
//! output name ending in `.prt`, as a Quake portal file.
//!
//! `pvs` computes the exact PVS (or, with `--baseline`, the conservative
//! baseline) and writes one line: `{"cells": N, "visible": [[...], ...],
//! "method": "exact", "totals": {"average": a, "max": m, "pairs": p,
//! "sequences": s, "seconds": t}}`: the sorted cells every cell sees (itself
//! included), the mean and largest set sizes, the number of (cell, visible
//! cell) pairs, the portal sequences explored and the wall-clock time.
//! The exact method adds `"lines": "closed"` or `"open"`, the sight-line
//! convention (`--lines`: closed polygons, grazing lines count, the
//! default; or open polygons, only lines through portal interiors).
//! Further fields: `"baseline"` (the baseline's totals, `--compare`),
//! `"witnesses": [{"from", "to", "portals": [ids in order], "line": [[x, y,
//! z], [x, y, z]], "exact": bool}]` for every visible pair `a ≠ b`
//! (`--witnesses`; `exact` tells whether the line was verified exactly),
//! `"visible_delta"` instead of `"visible"` (`--compact`: each list as its
//! first id and then the gaps), and for `--shard K/N` `"shard": [K, N]` and
//! `"sources"`: the cells `c` with `c mod N = K`, whose lists `"visible"`
//! holds in that order. `pvs merge` joins the shards of one run into the
//! document one run writes (timings summed; shards of different methods,
//! conventions or shard counts are refused). Without `-o` (or with `-o -`)
//! documents go to standard output; a one-line summary goes to standard
//! error, with a progress bar while it runs when standard error is a
//! terminal.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context as _;
use clap::{Subcommand, ValueEnum};

use antipenumbra::cells::building::{self, BuildingOptions, PortalKind};
use antipenumbra::cells::pvs::{self, Lines, Prune, PvsMethod, PvsOptions};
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
#[command(args_conflicts_with_subcommands = true)]
pub struct PvsArgs {
    /// `merge`: join shard outputs.
    #[command(subcommand)]
    pub command: Option<PvsCommand>,

    /// The model: JSON (`.json`) or a Quake portal file (`.prt`); `-` reads
    /// standard input (either format, told apart by its first bytes).
    #[arg(value_name = "MODEL")]
    pub model: Option<PathBuf>,

    /// Use the conservative Quake-`vis` style baseline instead of the exact
    /// PVS.
    #[arg(long)]
    pub baseline: bool,

    /// Use the cheap conservative bound `might` (Quake vis's base pass,
    /// decided exactly) instead of the exact PVS.
    #[arg(long, conflicts_with = "baseline")]
    pub might: bool,

    /// Also report the baseline's totals next to the exact ones.
    #[arg(long)]
    pub compare: bool,

    /// Add a witness (portal sequence and line) for every visible pair.
    #[arg(long)]
    pub witnesses: bool,

    /// Write the visible lists delta-encoded (`"visible_delta"`: first id,
    /// then gaps) instead of `"visible"`.
    #[arg(long)]
    pub compact: bool,

    /// Compute only source cells `c` with `c mod N = K` (`K/N`, `0 ≤ K <
    /// N`); join the outputs with `pvs merge`.
    #[arg(long, value_name = "K/N", value_parser = parse_shard)]
    pub shard: Option<(usize, usize)>,

    /// Worker threads (default: one per core). The result does not depend
    /// on it.
    #[arg(long)]
    pub threads: Option<usize>,

    /// How the exact walk is pruned: `auto` (the default: the cheap
    /// per-portal `might` supersets where they hold at most 512 cells,
    /// elsewhere only the exact reach of finished walks), `might` (every
    /// `might` set), `baseline` (the full baseline first, tighter but slow
    /// on real portal files) or `none`. The exact result is the same. The
    /// baseline (`--baseline`) bounds its floods like `auto` unless this is
    /// `might` (every set, as Quake's `vis`: on large buildings far slower,
    /// and its PVS can come out a little smaller).
    #[arg(long, value_enum, default_value_t = PruneArg::Auto)]
    pub prune: PruneArg,

    /// Which sight lines the exact PVS counts: `closed` (lines through the
    /// closed portal polygons; grazing lines along an edge or through a
    /// vertex count, the default) or `open` (only lines through the portals'
    /// relative interiors, strictly in order: every visible pair then has a
    /// full-dimensional set of sight lines, as a renderer sees).
    #[arg(long, value_enum, default_value_t = LinesArg::Closed)]
    pub lines: LinesArg,

    /// Output file (`-`: standard output).
    #[arg(short, long, value_name = "FILE", default_value = "-")]
    pub output: PathBuf,
}

/// The values of `--prune`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PruneArg {
    /// No pruning.
    None,
    /// The baseline's cheap per-portal supersets.
    Might,
    /// The full baseline.
    Baseline,
    /// The cheap per-portal supersets where they are small (at most 512
    /// cells).
    Auto,
}

/// The values of `--lines`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LinesArg {
    /// Closed portal polygons (grazing lines count).
    Closed,
    /// Relative interiors of the portals only.
    Open,
}

impl LinesArg {
    /// The library's convention.
    pub(crate) fn lines(self) -> Lines {
        match self {
            LinesArg::Closed => Lines::Closed,
            LinesArg::Open => Lines::Open,
        }
    }
}

/// Subcommands of `pvs`.
#[derive(Debug, Subcommand)]
pub enum PvsCommand {
    /// Join the outputs of `pvs --shard K/N` runs into the document one run
    /// would write.
    Merge(MergeArgs),
}

/// Options of `pvs merge`.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// The shard outputs.
    #[arg(value_name = "SHARD.json", required = true)]
    pub shards: Vec<PathBuf>,

    /// Write the visible lists delta-encoded.
    #[arg(long)]
    pub compact: bool,

    /// Output file (`-`: standard output).
    #[arg(short, long, value_name = "FILE", default_value = "-")]
    pub output: PathBuf,
}

fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let (k, n) = s
        .split_once('/')
        .ok_or_else(|| format!("expected K/N, found {s:?}"))?;
    let k: usize = k
        .trim()
        .parse()
        .map_err(|e| format!("shard index {k:?}: {e}"))?;
    let n: usize = n
        .trim()
        .parse()
        .map_err(|e| format!("shard count {n:?}: {e}"))?;
    if n == 0 || k >= n {
        return Err(format!("shard {k}/{n}: need 0 <= K < N"));
    }
    Ok((k, n))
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
        "building: {} rooms on {} floor{}, {} courtyard{}, {} cells, {} portals ({} doors, {} windows, {} stairwells), {:.3} s",
        b.rooms,
        b.floors,
        if b.floors == 1 { "" } else { "s" },
        b.model.cells - b.rooms,
        if b.model.cells - b.rooms == 1 { "" } else { "s" },
        b.model.cells,
        b.model.portals.len(),
        count(PortalKind::Door),
        count(PortalKind::Window),
        count(PortalKind::Stairwell),
        start.elapsed().as_secs_f64()
    );
    emit(&args.output, text.into_bytes())
}

/// The output document of `pvs` (and of `pvs merge`).
#[derive(serde::Serialize, serde::Deserialize)]
struct PvsDoc {
    cells: usize,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    visible: Option<Vec<Vec<usize>>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    visible_delta: Option<Vec<Vec<usize>>>,
    method: String,
    /// The sight-line convention of the exact method (`"closed"` when
    /// absent, as written before the field existed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    lines: Option<String>,
    totals: TotalsDoc,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    baseline: Option<TotalsDoc>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    witnesses: Option<Vec<WitnessDoc>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    shard: Option<[usize; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    sources: Option<Vec<usize>>,
}

#[derive(serde::Serialize, serde::Deserialize, Clone, Copy)]
struct TotalsDoc {
    average: f64,
    max: usize,
    pairs: u64,
    sequences: u64,
    seconds: f64,
}

#[derive(serde::Serialize, serde::Deserialize, Clone)]
struct WitnessDoc {
    from: usize,
    to: usize,
    portals: Vec<usize>,
    line: [[f64; 3]; 2],
    exact: bool,
}

fn delta(v: &[usize]) -> Vec<usize> {
    let mut prev = 0;
    v.iter()
        .enumerate()
        .map(|(i, &c)| {
            let d = if i == 0 { c } else { c - prev };
            prev = c;
            d
        })
        .collect()
}

fn undelta(v: &[usize]) -> Vec<usize> {
    let mut acc = 0;
    v.iter()
        .enumerate()
        .map(|(i, &d)| {
            acc = if i == 0 { d } else { acc + d };
            acc
        })
        .collect()
}

fn totals_of(visible: &[Vec<usize>], sequences: u64, seconds: f64) -> TotalsDoc {
    let pairs: u64 = visible.iter().map(|v| v.len() as u64).sum();
    let n = visible.len();
    TotalsDoc {
        average: if n == 0 { 0.0 } else { pairs as f64 / n as f64 },
        max: visible.iter().map(Vec::len).max().unwrap_or(0),
        pairs,
        sequences,
        seconds,
    }
}

/// The method the options ask for.
fn method(args: &PvsArgs) -> PvsMethod {
    if args.baseline {
        PvsMethod::Baseline
    } else if args.might {
        PvsMethod::Might
    } else {
        PvsMethod::Exact
    }
}

/// A progress bar on standard error with an ETA (hidden when standard error
/// is not a terminal).
fn progress_bar(len: u64) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(len),
        indicatif::ProgressDrawTarget::stderr_with_hz(4),
    );
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "pvs {bar:40} {pos}/{len} cells, {elapsed} elapsed, ETA {eta}",
    ) {
        bar.set_style(style);
    }
    bar
}

/// Runs `pvs ...`; returns what goes to standard output.
pub fn pvs(args: PvsArgs) -> anyhow::Result<Vec<u8>> {
    if let Some(PvsCommand::Merge(m)) = args.command {
        return merge(m);
    }
    let method = method(&args);
    if args.threads == Some(0) {
        return Err(InputError("pvs: --threads must be at least 1".to_string()).into());
    }
    let Some(path) = args.model.as_ref() else {
        return Err(InputError("pvs: a MODEL file is required".to_string()).into());
    };
    if method != PvsMethod::Exact
        && (args.witnesses
            || args.shard.is_some()
            || args.compare
            || args.lines != LinesArg::Closed)
    {
        return Err(InputError(
            "pvs: --witnesses, --shard, --compare and --lines open need the exact method (drop --baseline/--might)"
                .to_string(),
        )
        .into());
    }
    let (name, model) = load_model(path)?;
    let opts = PvsOptions {
        method,
        threads: args.threads,
        prune: match args.prune {
            PruneArg::None => Prune::None,
            PruneArg::Might => Prune::Might,
            PruneArg::Baseline => Prune::Baseline,
            PruneArg::Auto => Prune::Auto,
        },
        lines: args.lines.lines(),
    };
    let mut doc;
    if method != PvsMethod::Exact {
        let result = pvs::pvs(&model, &opts);
        let t = result.totals();
        doc = PvsDoc {
            cells: model.cells,
            visible: Some(result.visible),
            visible_delta: None,
            method: method.name().to_string(),
            lines: None,
            totals: TotalsDoc {
                average: t.average,
                max: t.max,
                pairs: t.pairs,
                sequences: t.sequences,
                seconds: t.seconds,
            },
            baseline: None,
            witnesses: None,
            shard: None,
            sources: None,
        };
    } else {
        let sources: Vec<usize> = match args.shard {
            Some((k, n)) => (0..model.cells).filter(|c| c % n == k).collect(),
            None => (0..model.cells).collect(),
        };
        let bar = progress_bar(sources.len() as u64);
        let tick = || bar.inc(1);
        let (exact, base) = pvs::exact_pvs_progress(&model, &opts, &sources, &tick);
        bar.finish_and_clear();
        let totals = totals_of(&exact.visible, exact.sequences_explored, exact.seconds);
        let baseline = if args.compare {
            let b = match base {
                Some(b) => b,
                None => pvs::baseline_pvs(&model, &opts),
            };
            let vis: Vec<Vec<usize>> = sources.iter().map(|&c| b.visible[c].clone()).collect();
            Some(totals_of(&vis, b.sequences_explored, b.seconds))
        } else {
            None
        };
        let witnesses = args.witnesses.then(|| {
            exact
                .witnesses
                .iter()
                .map(|w| WitnessDoc {
                    from: w.from,
                    to: w.to,
                    portals: w.portals.clone(),
                    line: w.line,
                    exact: w.exact,
                })
                .collect()
        });
        doc = PvsDoc {
            cells: model.cells,
            visible: Some(exact.visible),
            visible_delta: None,
            method: method.name().to_string(),
            lines: Some(opts.lines.name().to_string()),
            totals,
            baseline,
            witnesses,
            shard: args.shard.map(|(k, n)| [k, n]),
            sources: args.shard.map(|_| sources),
        };
    }
    if args.compact {
        doc.visible_delta = doc
            .visible
            .take()
            .map(|v| v.iter().map(|l| delta(l)).collect());
    }
    let t = doc.totals;
    let mut line = format!(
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
    if let Some(b) = &doc.baseline {
        line += &format!(
            "; baseline: average {:.2}, max {}, pairs {}, sequences {}, {:.3} s",
            b.average, b.max, b.pairs, b.sequences, b.seconds
        );
    }
    if let Some((k, n)) = args.shard {
        line += &format!(" (shard {k}/{n})");
    }
    if opts.lines == Lines::Open {
        line += " [open lines]";
    }
    eprintln!("{line}");
    let mut bytes = serde_json::to_vec(&doc).context("cannot serialise the PVS")?;
    bytes.push(b'\n');
    emit(&args.output, bytes)
}

/// Runs `pvs merge ...`.
fn merge(args: MergeArgs) -> anyhow::Result<Vec<u8>> {
    let mut docs = Vec::new();
    for p in &args.shards {
        let text = std::fs::read_to_string(p)
            .map_err(|e| InputError(format!("cannot read {}: {e}", p.display())))?;
        let doc: PvsDoc = serde_json::from_str(&text)
            .map_err(|e| InputError(format!("{}: not a pvs output: {e}", p.display())))?;
        docs.push((p.display().to_string(), doc));
    }
    let cells = docs[0].1.cells;
    let count = docs[0].1.shard.map(|s| s[1]);
    let mut visible: Vec<Option<Vec<usize>>> = vec![None; cells];
    let mut witnesses: Vec<Vec<WitnessDoc>> = vec![Vec::new(); cells];
    let mut any_witness = true;
    let mut sequences = 0u64;
    let mut seconds = 0.0f64;
    let mut base: Option<(u64, f64)> = Some((0, 0.0));
    let mut base_vis_pairs = 0u64;
    let mut base_max = 0usize;
    let method = docs[0].1.method.clone();
    // The convention of an exact document ("closed" before the field).
    let lines_of = |d: &PvsDoc| -> Option<String> {
        match &d.lines {
            Some(l) => Some(l.clone()),
            None if d.method == PvsMethod::Exact.name() => Some(Lines::Closed.name().to_string()),
            None => None,
        }
    };
    let lines = lines_of(&docs[0].1);
    for (name, doc) in docs {
        if doc.cells != cells || doc.method != method || doc.shard.map(|s| s[1]) != count {
            return Err(InputError(format!(
                "{name}: a shard of another run (cells, method or shard count differ)"
            ))
            .into());
        }
        if lines_of(&doc) != lines {
            return Err(InputError(format!(
                "{name}: a shard of another run (sight-line convention {} where the first has {})",
                lines_of(&doc).unwrap_or_else(|| "none".to_string()),
                lines.clone().unwrap_or_else(|| "none".to_string())
            ))
            .into());
        }
        let lists = match (doc.visible, doc.visible_delta) {
            (Some(v), _) => v,
            (None, Some(d)) => d.iter().map(|l| undelta(l)).collect(),
            (None, None) => return Err(InputError(format!("{name}: no visible lists")).into()),
        };
        let sources: Vec<usize> = doc.sources.unwrap_or_else(|| (0..cells).collect());
        if sources.len() != lists.len() {
            return Err(InputError(format!(
                "{name}: sources and visible lists differ in length"
            ))
            .into());
        }
        for (&c, l) in sources.iter().zip(lists) {
            if c >= cells || visible[c].is_some() {
                return Err(InputError(format!(
                    "{name}: cell {c} is out of range or in two shards"
                ))
                .into());
            }
            visible[c] = Some(l);
        }
        match doc.witnesses {
            Some(ws) => {
                for w in ws {
                    if w.from < cells {
                        witnesses[w.from].push(w);
                    }
                }
            }
            None => any_witness = false,
        }
        sequences += doc.totals.sequences;
        seconds += doc.totals.seconds;
        match (doc.baseline, base.as_mut()) {
            (Some(b), Some(acc)) => {
                acc.0 = b.sequences;
                acc.1 = b.seconds;
                base_vis_pairs += b.pairs;
                base_max = base_max.max(b.max);
            }
            _ => base = None,
        }
    }
    let missing = (0..cells).filter(|&c| visible[c].is_none()).count();
    if missing > 0 {
        return Err(InputError(format!(
            "pvs merge: {missing} cells have no shard (the first is {})",
            (0..cells).find(|&c| visible[c].is_none()).unwrap_or(0)
        ))
        .into());
    }
    let visible: Vec<Vec<usize>> = visible.into_iter().map(|v| v.unwrap_or_default()).collect();
    let totals = totals_of(&visible, sequences, seconds);
    let baseline = base.map(|(s, t)| TotalsDoc {
        average: if cells == 0 {
            0.0
        } else {
            base_vis_pairs as f64 / cells as f64
        },
        max: base_max,
        pairs: base_vis_pairs,
        sequences: s,
        seconds: t,
    });
    let mut doc = PvsDoc {
        cells,
        visible: Some(visible),
        visible_delta: None,
        method,
        lines,
        totals,
        baseline,
        witnesses: any_witness.then(|| witnesses.into_iter().flatten().collect()),
        shard: None,
        sources: None,
    };
    if args.compact {
        doc.visible_delta = doc
            .visible
            .take()
            .map(|v| v.iter().map(|l| delta(l)).collect());
    }
    let mut bytes = serde_json::to_vec(&doc).context("cannot serialise the PVS")?;
    bytes.push(b'\n');
    emit(&args.output, bytes)
}

/// Reads a model file (or standard input for `-`).
pub(crate) fn load_model(path: &Path) -> Result<(String, Model), InputError> {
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
pub(crate) fn emit(path: &Path, bytes: Vec<u8>) -> anyhow::Result<Vec<u8>> {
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

    fn args(output: PathBuf) -> PvsArgs {
        PvsArgs {
            command: None,
            model: None,
            baseline: false,
            might: false,
            compare: false,
            witnesses: false,
            compact: false,
            shard: None,
            threads: None,
            prune: PruneArg::Might,
            lines: LinesArg::Closed,
            output,
        }
    }

    #[test]
    fn shards_merge_to_one_run() {
        let dir = std::env::temp_dir().join(format!("ap-cells-shard-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let model = dir.join("b.json");
        generate(GenerateCommand::Building(BuildingArgs {
            rooms: 60,
            floors: 2,
            seed: 9,
            output: model.clone(),
            format: None,
        }))
        .unwrap();
        let one = pvs(PvsArgs {
            model: Some(model.clone()),
            witnesses: true,
            compare: true,
            threads: Some(2),
            ..args(dir.join("one.json"))
        });
        assert!(one.unwrap().is_empty());
        let mut parts = Vec::new();
        for k in 0..3 {
            let out = dir.join(format!("part{k}.json"));
            pvs(PvsArgs {
                model: Some(model.clone()),
                witnesses: true,
                compare: true,
                compact: k == 1,
                shard: Some((k, 3)),
                threads: Some(1),
                ..args(out.clone())
            })
            .unwrap();
            parts.push(out);
        }
        let merged = dir.join("merged.json");
        merge(MergeArgs {
            shards: parts.clone(),
            compact: false,
            output: merged.clone(),
        })
        .unwrap();
        let read = |p: &Path| -> serde_json::Value {
            serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
        };
        let (a, b) = (read(&dir.join("one.json")), read(&merged));
        assert_eq!(a["visible"], b["visible"]);
        assert_eq!(a["witnesses"], b["witnesses"]);
        assert_eq!(a["method"], "exact");
        for key in ["average", "max", "pairs"] {
            assert_eq!(a["totals"][key], b["totals"][key], "{key}");
            assert!(a["baseline"][key].is_number(), "{key}");
        }
        // Shards reuse only their own finished walks, so they explore at
        // least as many sequences as one run.
        let seqs = |v: &serde_json::Value| v["totals"]["sequences"].as_u64().unwrap();
        assert!(seqs(&b) >= seqs(&a), "{} < {}", seqs(&b), seqs(&a));
        assert_eq!(a["baseline"]["pairs"], b["baseline"]["pairs"]);
        // A shard missing: an error naming the cells.
        let err = merge(MergeArgs {
            shards: parts[..2].to_vec(),
            compact: false,
            output: PathBuf::from("-"),
        })
        .unwrap_err();
        assert!(err.to_string().contains("no shard"), "{err}");
        assert!(parse_shard("3/3").is_err() && parse_shard("1/4").is_ok());
        assert_eq!(a["lines"], "closed");
        // Open lines: shards merge to the one run, a subset of the closed
        // PVS; shards of different conventions are refused.
        let open_one = dir.join("open.json");
        pvs(PvsArgs {
            model: Some(model.clone()),
            witnesses: true,
            lines: LinesArg::Open,
            ..args(open_one.clone())
        })
        .unwrap();
        let mut open_parts = Vec::new();
        for k in 0..3 {
            let out = dir.join(format!("open{k}.json"));
            pvs(PvsArgs {
                model: Some(model.clone()),
                witnesses: true,
                shard: Some((k, 3)),
                lines: LinesArg::Open,
                ..args(out.clone())
            })
            .unwrap();
            open_parts.push(out);
        }
        let open_merged = dir.join("open_merged.json");
        merge(MergeArgs {
            shards: open_parts.clone(),
            compact: false,
            output: open_merged.clone(),
        })
        .unwrap();
        let (o, om) = (read(&open_one), read(&open_merged));
        assert_eq!(o["lines"], "open");
        assert_eq!(om["lines"], "open");
        assert_eq!(o["visible"], om["visible"]);
        assert_eq!(o["witnesses"], om["witnesses"]);
        let lists = |v: &serde_json::Value| -> Vec<Vec<u64>> {
            serde_json::from_value(v["visible"].clone()).unwrap()
        };
        for (c, (x, y)) in lists(&o).iter().zip(lists(&a)).enumerate() {
            assert!(x.iter().all(|t| y.contains(t)), "cell {c}: open ⊄ closed");
        }
        let mixed = vec![
            parts[0].clone(),
            open_parts[1].clone(),
            open_parts[2].clone(),
        ];
        let err = merge(MergeArgs {
            shards: mixed,
            compact: false,
            output: PathBuf::from("-"),
        })
        .unwrap_err();
        assert!(err.to_string().contains("convention"), "{err}");
        // The baseline has no convention to choose.
        let err = pvs(PvsArgs {
            model: Some(model.clone()),
            baseline: true,
            lines: LinesArg::Open,
            ..args(PathBuf::from("-"))
        })
        .unwrap_err();
        assert!(err.to_string().contains("--lines open"), "{err}");
        std::fs::remove_dir_all(&dir).ok();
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
            model: Some(prt.clone()),
            baseline: true,
            might: false,
            threads: Some(2),
            ..args(PathBuf::from("-"))
        })
        .unwrap();
        let doc: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
        assert_eq!(doc["cells"], a.cells);
        assert_eq!(doc["method"], "baseline");
        assert_eq!(doc["visible"].as_array().unwrap().len(), a.cells);
        for key in ["average", "max", "pairs", "sequences", "seconds"] {
            assert!(doc["totals"][key].is_number(), "{key}");
        }
        // `--might`: a superset of the baseline, cell by cell.
        let bytes = pvs(PvsArgs {
            model: Some(prt.clone()),
            might: true,
            threads: Some(2),
            ..args(PathBuf::from("-"))
        })
        .unwrap();
        let mi: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
        assert_eq!(mi["method"], "might");
        for (m, b) in mi["visible"]
            .as_array()
            .unwrap()
            .iter()
            .zip(doc["visible"].as_array().unwrap())
        {
            let m = m.as_array().unwrap();
            assert!(b.as_array().unwrap().iter().all(|c| m.contains(c)));
        }
        let err = pvs(PvsArgs {
            model: Some(dir.join("missing.prt")),
            ..args(PathBuf::from("-"))
        })
        .unwrap_err();
        assert!(err.downcast_ref::<InputError>().is_some());
        std::fs::remove_dir_all(&dir).ok();
    }
}
