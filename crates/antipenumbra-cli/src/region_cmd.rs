//! `antipenumbra region`: exact cell-to-region visibility.
//!
//! ```text
//! antipenumbra region MODEL --from A --cell B --box X0,Y0,Z0,X1,Y1,Z1 [--from-box X0,Y0,Z0,X1,Y1,Z1]
//! antipenumbra region MODEL --queries QUERIES.json
//!                     [--prune none|auto|might|baseline] [--lines closed|open] [--threads T]
//!                     [--format text|json] [-o FILE]
//! ```
//!
//! Does cell `A` (or the box `--from-box` in it) see any point of the box
//! `--box` in cell `B`? (See `antipenumbra::cells::region` for the exact
//! definition.) A query file holds many queries: `{"queries": [{"from": A,
//! "cell": B, "box": [x0, y0, z0, x1, y1, z1], "from_box": [...]}, ...]}`
//! (`from_box` optional; a bare list of queries is accepted too). The
//! boxes are `[min x, min y, min z, max x, max y, max z]`.
//!
//! `--lines open` counts only sight lines through the portals' relative
//! interiors, strictly in order, that meet the interior of the box (and
//! of the source box): no grazing contact.
//!
//! `--format json` writes one line: `{"lines": "closed" | "open", "queries": [{"from", "cell", "box",
//! "from_box"?, "visible", "sequences", "witness"?}], "totals": {"queries",
//! "visible", "hidden", "sequences", "bound_seconds", "seconds"}}`, where a
//! witness is `{"portals": [ids in order], "line": [[x, y, z], [x, y, z]],
//! "exact": bool, "entry": E, "exit": E?}` and `E` says how the line meets
//! the box: `"x-min"`, `"x-max"`, `"y-min"`, `"y-max"`, `"z-min"`, `"z-max"`
//! (through that face), `"portal"` (where it crosses the last portal, or
//! for `exit` the first) or `"same-cell"`.

use std::path::PathBuf;

use anyhow::Context as _;
use serde::{Deserialize, Serialize};

use antipenumbra::cells::pvs::Prune;
use antipenumbra::cells::region::{
    region_visibility, Aabb, Contact, RegionAnswer, RegionOptions, RegionQuery, RegionRun,
};

use crate::cells_cmd::{emit, load_model, LinesArg, PruneArg};
use crate::{Format, InputError};

/// Options of `region`.
#[derive(Debug, clap::Args)]
pub struct RegionArgs {
    /// The model: JSON (`.json`) or a Quake portal file (`.prt`); `-` reads
    /// standard input.
    #[arg(value_name = "MODEL")]
    pub model: PathBuf,

    /// The source cell.
    #[arg(long, value_name = "A", requires_all = ["cell", "region"], conflicts_with = "queries")]
    pub from: Option<usize>,

    /// The target cell, which holds the box.
    #[arg(long, value_name = "B", requires = "from")]
    pub cell: Option<usize>,

    /// The target box `X0,Y0,Z0,X1,Y1,Z1` (minimum corner, then maximum).
    #[arg(long = "box", id = "region", value_name = "X0,Y0,Z0,X1,Y1,Z1", value_parser = parse_box, requires = "from")]
    pub region: Option<[f64; 6]>,

    /// A box in the source cell that the line must meet first.
    #[arg(long, value_name = "X0,Y0,Z0,X1,Y1,Z1", value_parser = parse_box, requires = "from")]
    pub from_box: Option<[f64; 6]>,

    /// A JSON file of queries (`-`: standard input is the model's, so a
    /// file is needed).
    #[arg(long, value_name = "QUERIES.json", required_unless_present = "from")]
    pub queries: Option<PathBuf>,

    /// How to bound the walks besides the box itself: `none` (the
    /// default), or first the exact PVS of the target cells, pruned with
    /// `auto`, `might` or the full `baseline` (see `pvs --prune`; pays for
    /// many queries per target cell). The answers are the same.
    #[arg(long, value_enum, default_value_t = PruneArg::None)]
    pub prune: PruneArg,

    /// Which sight lines count: `closed` (through the closed portal
    /// polygons, meeting the closed boxes; grazing counts, the default) or
    /// `open` (through the portals' relative interiors, strictly in order,
    /// meeting the boxes' interiors: what a renderer sees).
    #[arg(long, value_enum, default_value_t = LinesArg::Closed)]
    pub lines: LinesArg,

    /// Worker threads (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,

    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,

    /// Output file (`-`: standard output).
    #[arg(short, long, value_name = "FILE", default_value = "-")]
    pub output: PathBuf,
}

fn parse_box(s: &str) -> Result<[f64; 6], String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 6 {
        return Err(format!(
            "expected X0,Y0,Z0,X1,Y1,Z1 (6 numbers), found {} in {s:?}",
            parts.len()
        ));
    }
    let mut out = [0.0; 6];
    for (o, p) in out.iter_mut().zip(&parts) {
        *o = p
            .trim()
            .parse::<f64>()
            .map_err(|e| format!("{p:?} in {s:?}: {e}"))?;
    }
    Ok(out)
}

fn aabb(b: [f64; 6]) -> Aabb {
    Aabb::new([b[0], b[1], b[2]], [b[3], b[4], b[5]])
}

fn flat(b: &Aabb) -> [f64; 6] {
    [b.min[0], b.min[1], b.min[2], b.max[0], b.max[1], b.max[2]]
}

/// One query of a query file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct QueryDoc {
    from: usize,
    cell: usize,
    #[serde(rename = "box")]
    region: [f64; 6],
    #[serde(default)]
    from_box: Option<[f64; 6]>,
}

fn read_queries(path: &std::path::Path) -> Result<Vec<RegionQuery>, InputError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| InputError(format!("cannot read query file {name}: {e}")))?;
    // Parse as a value first so that errors can name the query.
    let value: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| InputError(format!("{name}: {e}")))?;
    let list = match &value {
        serde_json::Value::Array(v) => v.clone(),
        serde_json::Value::Object(o) => match o.get("queries") {
            Some(serde_json::Value::Array(v)) => v.clone(),
            _ => {
                return Err(InputError(format!(
                    "{name}: expected {{\"queries\": [...]}} or a list of queries"
                )))
            }
        },
        _ => {
            return Err(InputError(format!(
                "{name}: expected {{\"queries\": [...]}} or a list of queries"
            )))
        }
    };
    list.into_iter()
        .enumerate()
        .map(|(i, v)| {
            let q: QueryDoc = serde_json::from_value(v)
                .map_err(|e| InputError(format!("{name}: query {i}: {e}")))?;
            Ok(RegionQuery {
                from: q.from,
                from_box: q.from_box.map(aabb),
                cell: q.cell,
                region: aabb(q.region),
            })
        })
        .collect()
}

#[derive(Serialize)]
struct Doc {
    lines: &'static str,
    queries: Vec<AnswerDoc>,
    totals: TotalsDoc,
}

#[derive(Serialize)]
struct AnswerDoc {
    from: usize,
    cell: usize,
    #[serde(rename = "box")]
    region: [f64; 6],
    #[serde(skip_serializing_if = "Option::is_none")]
    from_box: Option<[f64; 6]>,
    visible: bool,
    sequences: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    witness: Option<WitnessDoc>,
}

#[derive(Serialize)]
struct WitnessDoc {
    portals: Vec<usize>,
    line: [[f64; 3]; 2],
    exact: bool,
    entry: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    exit: Option<&'static str>,
}

#[derive(Serialize)]
struct TotalsDoc {
    queries: usize,
    visible: usize,
    hidden: usize,
    sequences: u64,
    bound_seconds: f64,
    seconds: f64,
}

/// The JSON name of a contact.
fn contact_name(c: Contact) -> &'static str {
    match c {
        Contact::Face(f) => ["x-min", "x-max", "y-min", "y-max", "z-min", "z-max"][f.min(5)],
        Contact::AtPortal => "portal",
        Contact::SameCell => "same-cell",
    }
}

fn doc(queries: &[RegionQuery], run: &RegionRun, lines: LinesArg) -> Doc {
    let answers: Vec<AnswerDoc> = queries
        .iter()
        .zip(&run.answers)
        .map(|(q, a)| AnswerDoc {
            from: q.from,
            cell: q.cell,
            region: flat(&q.region),
            from_box: q.from_box.as_ref().map(flat),
            visible: a.visible,
            sequences: a.sequences,
            witness: a.witness.as_ref().map(|w| WitnessDoc {
                portals: w.portals.clone(),
                line: w.line,
                exact: w.exact,
                entry: contact_name(w.entry),
                exit: w.exit.map(contact_name),
            }),
        })
        .collect();
    let visible = run.answers.iter().filter(|a| a.visible).count();
    Doc {
        lines: lines.lines().name(),
        totals: TotalsDoc {
            queries: queries.len(),
            visible,
            hidden: queries.len() - visible,
            sequences: run.answers.iter().map(|a| a.sequences).sum(),
            bound_seconds: run.bound_seconds,
            seconds: run.seconds,
        },
        queries: answers,
    }
}

fn fmt_box(b: &Aabb) -> String {
    format!(
        "[{}, {}] x [{}, {}] x [{}, {}]",
        b.min[0], b.max[0], b.min[1], b.max[1], b.min[2], b.max[2]
    )
}

fn fmt_pt(p: [f64; 3]) -> String {
    format!("({}, {}, {})", p[0], p[1], p[2])
}

fn text_line(i: usize, q: &RegionQuery, a: &RegionAnswer) -> String {
    let src = match &q.from_box {
        Some(b) => format!("box {} in cell {}", fmt_box(b), q.from),
        None => format!("cell {}", q.from),
    };
    let head = format!(
        "query {i}: {src} -> box {} in cell {}: ",
        fmt_box(&q.region),
        q.cell
    );
    match &a.witness {
        Some(w) if a.visible => {
            let how = match w.entry {
                Contact::Face(_) => format!("entering through face {}", contact_name(w.entry)),
                Contact::AtPortal => "meeting the box at the last portal".to_string(),
                Contact::SameCell => "same cell".to_string(),
            };
            format!(
                "{head}visible through portals {:?} ({} sequences)\n  line {} -> {} ({}), {how}\n",
                w.portals,
                a.sequences,
                fmt_pt(w.line[0]),
                fmt_pt(w.line[1]),
                if w.exact {
                    "checked exactly"
                } else {
                    "approximate"
                }
            )
        }
        _ => format!("{head}hidden ({} sequences)\n", a.sequences),
    }
}

/// Runs `region`; returns what goes to standard output.
pub fn run(args: RegionArgs) -> anyhow::Result<Vec<u8>> {
    if args.threads == Some(0) {
        return Err(InputError("region: --threads must be at least 1".to_string()).into());
    }
    let (name, model) = load_model(&args.model)?;
    let queries = match (&args.queries, args.from) {
        (Some(path), _) => read_queries(path)?,
        (None, Some(from)) => vec![RegionQuery {
            from,
            from_box: args.from_box.map(aabb),
            cell: args.cell.context("--cell is required with --from")?,
            region: aabb(args.region.context("--box is required with --from")?),
        }],
        (None, None) => {
            return Err(InputError("region: give --from/--cell/--box or --queries".into()).into())
        }
    };
    let opts = RegionOptions {
        threads: args.threads,
        prune: match args.prune {
            PruneArg::None => Prune::None,
            PruneArg::Might => Prune::Might,
            PruneArg::Baseline => Prune::Baseline,
            PruneArg::Auto => Prune::Auto,
        },
        lines: args.lines.lines(),
    };
    let run = region_visibility(&model, &queries, &opts)
        .map_err(|e| InputError(format!("{name}: {e}")))?;
    let bytes = match args.format {
        Format::Json => {
            let mut b = serde_json::to_vec(&doc(&queries, &run, args.lines))
                .context("cannot serialise the answers")?;
            b.push(b'\n');
            b
        }
        Format::Text => {
            let mut s = String::new();
            for (i, (q, a)) in queries.iter().zip(&run.answers).enumerate() {
                s.push_str(&text_line(i, q, a));
            }
            let visible = run.answers.iter().filter(|a| a.visible).count();
            s.push_str(&format!(
                "{} queries{}: {visible} visible, {} hidden; {:.3} s ({:.3} s bounding)\n",
                queries.len(),
                match args.lines {
                    LinesArg::Closed => "",
                    LinesArg::Open => " (open lines)",
                },
                queries.len() - visible,
                run.seconds,
                run.bound_seconds
            ));
            s.into_bytes()
        }
    };
    emit(&args.output, bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boxes_parse_and_bad_ones_are_named() {
        assert_eq!(
            parse_box("0,1,2,3,4.5,-6").unwrap(),
            [0.0, 1.0, 2.0, 3.0, 4.5, -6.0]
        );
        assert!(parse_box("0,1,2").unwrap_err().contains("6 numbers"));
        assert!(parse_box("0,1,2,3,x,5").unwrap_err().contains("\"x\""));
    }
}
