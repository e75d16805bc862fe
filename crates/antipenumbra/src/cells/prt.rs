//! Quake portal files: `PRT1`, `PRT2` and `PRT1-AM` (see the
//! [module documentation](super) for the layout).

use std::fmt::Write as _;

use super::{check_portal, Model, ModelError, ModelErrorKind, Portal, MAX_CELLS};

/// A Quake portal file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PrtFormat {
    /// `PRT1`: leaves are the cells.
    Prt1,
    /// `PRT2`: clusters are the cells, followed by each cluster's leaves.
    Prt2,
    /// `PRT1-AM`: clusters are the cells, followed by each leaf's cluster.
    Prt1Am,
}

impl PrtFormat {
    /// The header line.
    pub fn header(self) -> &'static str {
        match self {
            PrtFormat::Prt1 => "PRT1",
            PrtFormat::Prt2 => "PRT2",
            PrtFormat::Prt1Am => "PRT1-AM",
        }
    }
}

/// The lines of the text, numbered from 1, without `\r` and a leading BOM.
struct Lines<'a> {
    lines: Vec<&'a str>,
    /// The next line to read (0-based index into `lines`).
    next: usize,
}

impl<'a> Lines<'a> {
    fn new(text: &'a str) -> Lines<'a> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let lines = text
            .split('\n')
            .map(|l| l.strip_suffix('\r').unwrap_or(l))
            .collect();
        Lines { lines, next: 0 }
    }

    /// The next non-blank line and its number.
    fn next_line(&mut self) -> Option<(usize, &'a str)> {
        while self.next < self.lines.len() {
            let i = self.next;
            self.next += 1;
            if !self.lines[i].trim().is_empty() {
                return Some((i + 1, self.lines[i]));
            }
        }
        None
    }

    /// The number of the last line (for end-of-file errors), not counting
    /// the empty one after a final newline.
    fn last(&self) -> usize {
        let n = self.lines.len();
        if n > 1 && self.lines[n - 1].is_empty() {
            n - 1
        } else {
            n.max(1)
        }
    }
}

/// Whitespace-separated tokens read across lines (header numbers, leaf lists).
struct Tokens<'a, 'b> {
    lines: &'b mut Lines<'a>,
    current: Vec<&'a str>,
    pos: usize,
    line: usize,
}

impl<'a, 'b> Tokens<'a, 'b> {
    fn new(lines: &'b mut Lines<'a>) -> Tokens<'a, 'b> {
        Tokens {
            lines,
            current: Vec::new(),
            pos: 0,
            line: 0,
        }
    }

    fn next(&mut self) -> Option<(usize, &'a str)> {
        while self.pos >= self.current.len() {
            let (n, l) = self.lines.next_line()?;
            self.current = l.split_whitespace().collect();
            self.pos = 0;
            self.line = n;
        }
        self.pos += 1;
        Some((self.line, self.current[self.pos - 1]))
    }

    /// Fails if the current line has tokens left.
    fn finish_line(&mut self, what: &str) -> Result<(), ModelError> {
        if self.pos < self.current.len() {
            return Err(ModelError::syntax(format!(
                "unexpected {:?} after {what}",
                self.current[self.pos]
            ))
            .at_line(self.line));
        }
        Ok(())
    }

    fn count(&mut self, what: &str) -> Result<(usize, usize), ModelError> {
        let eof = self.lines.last();
        let (line, tok) = self.next().ok_or_else(|| {
            ModelError::syntax(format!("unexpected end of file, expected {what}")).at_line(eof)
        })?;
        let n = tok.parse::<usize>().map_err(|_| {
            ModelError::syntax(format!("expected {what}, found {tok:?}")).at_line(line)
        })?;
        Ok((line, n))
    }
}

/// Reads a count and checks it against a limit (protects allocations).
fn limited(
    tokens: &mut Tokens<'_, '_>,
    what: &str,
    limit: usize,
) -> Result<(usize, usize), ModelError> {
    let (line, n) = tokens.count(what)?;
    if n > limit {
        return Err(ModelError::syntax(format!(
            "{what} is {n}, more than this file can hold or the limit of {MAX_CELLS}"
        ))
        .at_line(line));
    }
    Ok((line, n))
}

pub(super) fn parse(text: &str) -> Result<Model, ModelError> {
    let mut lines = Lines::new(text);
    let (hline, magic) = lines
        .next_line()
        .ok_or_else(|| ModelError::syntax("empty portal file").at_line(1))?;
    let format = match magic.trim() {
        m if m.eq_ignore_ascii_case("PRT1") => PrtFormat::Prt1,
        m if m.eq_ignore_ascii_case("PRT2") => PrtFormat::Prt2,
        m if m.eq_ignore_ascii_case("PRT1-AM") => PrtFormat::Prt1Am,
        m => {
            let shown: String = m.chars().take(40).collect();
            return Err(ModelError::syntax(format!(
                "unknown portal file header {shown:?} (expected PRT1, PRT2 or PRT1-AM)"
            ))
            .at_line(hline));
        }
    };
    // Every leaf of a clustered file needs at least one token (two bytes);
    // every cell at most MAX_CELLS.
    let leaf_limit = (text.len() / 2).min(MAX_CELLS);
    let (cells, numportals, numleafs) = {
        let mut t = Tokens::new(&mut lines);
        let r = match format {
            PrtFormat::Prt1 => {
                let (_, leafs) = limited(&mut t, "the number of leafs", MAX_CELLS)?;
                let (_, portals) = t.count("the number of portals")?;
                (leafs, portals, 0)
            }
            PrtFormat::Prt2 => {
                let (_, leafs) = limited(&mut t, "the number of leafs", leaf_limit)?;
                let (_, clusters) = limited(&mut t, "the number of clusters", leaf_limit)?;
                let (_, portals) = t.count("the number of portals")?;
                (clusters, portals, leafs)
            }
            PrtFormat::Prt1Am => {
                let (_, clusters) = limited(&mut t, "the number of clusters", MAX_CELLS)?;
                let (_, portals) = t.count("the number of portals")?;
                let (_, leafs) = limited(&mut t, "the number of leafs", leaf_limit)?;
                (clusters, portals, leafs)
            }
        };
        t.finish_line("the header")?;
        r
    };
    let mut portals = Vec::with_capacity(numportals.min(text.len() / 16 + 1));
    for i in 0..numportals {
        let (line, l) = lines.next_line().ok_or_else(|| {
            ModelError::syntax(format!(
                "unexpected end of file: the header declares {numportals} portals, found {i}"
            ))
            .at_line(lines.last())
        })?;
        let (pc, polygon) = parse_portal(l).map_err(|e| e.at_line(line).at_portal(i))?;
        check_portal(cells, pc, &polygon).map_err(|e| e.at_line(line).at_portal(i))?;
        portals.push(Portal::new(pc, polygon));
    }
    let mut t = Tokens::new(&mut lines);
    let leaf_to_cell = match format {
        PrtFormat::Prt1 => None,
        PrtFormat::Prt2 => {
            const NONE: usize = usize::MAX;
            let mut map = vec![NONE; numleafs];
            let mut last_line = 0;
            for c in 0..cells {
                loop {
                    let eof = t.lines.last();
                    let (line, tok) = t.next().ok_or_else(|| {
                        ModelError::syntax(format!(
                            "unexpected end of file in the leaf list of cluster {c} (the header declares {cells} clusters)"
                        ))
                        .at_line(eof)
                    })?;
                    last_line = line;
                    if tok == "-1" {
                        break;
                    }
                    let leaf = tok.parse::<usize>().map_err(|_| {
                        ModelError::syntax(format!(
                            "cluster {c}: expected a leaf number or -1, found {tok:?}"
                        ))
                        .at_line(line)
                    })?;
                    if leaf >= numleafs {
                        return Err(ModelError::syntax(format!(
                            "cluster {c}: leaf {leaf} out of range (the header declares {numleafs} leafs)"
                        ))
                        .at_line(line));
                    }
                    if map[leaf] != NONE {
                        return Err(ModelError::syntax(format!(
                            "cluster {c}: leaf {leaf} is already in cluster {}",
                            map[leaf]
                        ))
                        .at_line(line));
                    }
                    map[leaf] = c;
                }
            }
            if let Some(leaf) = map.iter().position(|&c| c == NONE) {
                return Err(ModelError::syntax(format!("leaf {leaf} is in no cluster"))
                    .at_line(last_line.max(1)));
            }
            Some(map)
        }
        PrtFormat::Prt1Am => {
            let mut map = Vec::with_capacity(numleafs);
            for leaf in 0..numleafs {
                let eof = t.lines.last();
                let (line, tok) = t.next().ok_or_else(|| {
                    ModelError::syntax(format!(
                        "unexpected end of file in the cluster of leaf {leaf} (the header declares {numleafs} leafs)"
                    ))
                    .at_line(eof)
                })?;
                let c = tok.parse::<usize>().map_err(|_| {
                    ModelError::syntax(format!(
                        "leaf {leaf}: expected a cluster number, found {tok:?}"
                    ))
                    .at_line(line)
                })?;
                if c >= cells {
                    return Err(ModelError::syntax(format!(
                        "leaf {leaf}: cluster {c} out of range (the header declares {cells} clusters)"
                    ))
                    .at_line(line));
                }
                map.push(c);
            }
            Some(map)
        }
    };
    if let Some((line, tok)) = t.next() {
        let shown: String = tok.chars().take(40).collect();
        return Err(ModelError::syntax(format!(
            "unexpected {shown:?} after the end of the portal file"
        ))
        .at_line(line));
    }
    Model::new(cells, portals, leaf_to_cell)
}

/// Splits a portal line into tokens; `(` and `)` are tokens of their own.
fn portal_tokens(line: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, ch) in line.char_indices() {
        let sep = ch.is_whitespace() || ch == '(' || ch == ')';
        if sep {
            if let Some(s) = start.take() {
                out.push(&line[s..i]);
            }
            if ch == '(' || ch == ')' {
                out.push(&line[i..i + 1]);
            }
        } else if start.is_none() {
            start = Some(i);
        }
    }
    if let Some(s) = start {
        out.push(&line[s..]);
    }
    out
}

/// Parses `numpoints cellA cellB (x y z ) ...`.
fn parse_portal(line: &str) -> Result<([usize; 2], Vec<[f64; 3]>), ModelError> {
    let toks = portal_tokens(line);
    let shown = |t: &str| -> String { t.chars().take(40).collect() };
    let int = |k: usize, what: &str| -> Result<usize, ModelError> {
        let t = toks.get(k).ok_or_else(|| {
            ModelError::syntax(format!("expected {what}, found the end of the line"))
        })?;
        t.parse::<usize>()
            .map_err(|_| ModelError::syntax(format!("expected {what}, found {:?}", shown(t))))
    };
    let n = int(0, "the number of points")?;
    let a = int(1, "the first cell")?;
    let b = int(2, "the second cell")?;
    let mut pts = Vec::with_capacity(n.min(64));
    let mut k = 3;
    while k < toks.len() {
        if toks[k] != "(" {
            if pts.len() >= n {
                return Err(ModelError::syntax(format!(
                    "unexpected {:?} after the {n} points",
                    shown(toks[k])
                )));
            }
            return Err(
                ModelError::syntax(format!("expected '(', found {:?}", shown(toks[k])))
                    .at_point(pts.len()),
            );
        }
        let j = pts.len();
        let mut p = [0.0; 3];
        for (c, slot) in p.iter_mut().enumerate() {
            let t = toks.get(k + 1 + c).copied().unwrap_or("");
            *slot = t.parse::<f64>().map_err(|_| {
                let found = if t.is_empty() {
                    "the end of the line".to_string()
                } else {
                    format!("{:?}", shown(t))
                };
                ModelError::syntax(format!(
                    "expected coordinate {}, found {found}",
                    "xyz".as_bytes()[c] as char
                ))
                .at_point(j)
            })?;
        }
        match toks.get(k + 4) {
            Some(&")") => {}
            Some(t) => {
                return Err(
                    ModelError::syntax(format!("expected ')', found {:?}", shown(t))).at_point(j),
                )
            }
            None => {
                return Err(
                    ModelError::syntax("expected ')', found the end of the line").at_point(j),
                )
            }
        }
        pts.push(p);
        k += 5;
    }
    if pts.len() != n {
        return Err(ModelError::new(ModelErrorKind::PointCount {
            expected: n,
            found: pts.len(),
        }));
    }
    Ok(([a, b], pts))
}

fn write_portal(out: &mut String, p: &Portal) {
    let _ = write!(out, "{} {} {} ", p.polygon.len(), p.cells[0], p.cells[1]);
    for v in &p.polygon {
        let _ = write!(out, "({} {} {} ) ", v[0], v[1], v[2]);
    }
    out.push('\n');
}

pub(super) fn write(model: &Model, format: PrtFormat) -> String {
    let mut out = String::with_capacity(64 + 96 * model.portals.len());
    let identity: Vec<usize>;
    let map: &[usize] = match &model.leaf_to_cell {
        Some(m) => m,
        None => {
            identity = (0..model.cells).collect();
            &identity
        }
    };
    out.push_str(format.header());
    out.push('\n');
    match format {
        PrtFormat::Prt1 => {
            let _ = write!(out, "{}\n{}\n", model.cells, model.portals.len());
        }
        PrtFormat::Prt2 => {
            let _ = write!(
                out,
                "{}\n{}\n{}\n",
                map.len(),
                model.cells,
                model.portals.len()
            );
        }
        PrtFormat::Prt1Am => {
            let _ = write!(
                out,
                "{}\n{}\n{}\n",
                model.cells,
                model.portals.len(),
                map.len()
            );
        }
    }
    for p in &model.portals {
        write_portal(&mut out, p);
    }
    match format {
        PrtFormat::Prt1 => {}
        PrtFormat::Prt2 => {
            let mut lists: Vec<Vec<usize>> = vec![Vec::new(); model.cells];
            for (leaf, &c) in map.iter().enumerate() {
                lists[c].push(leaf);
            }
            for l in lists {
                for leaf in l {
                    let _ = write!(out, "{leaf} ");
                }
                out.push_str("-1\n");
            }
        }
        PrtFormat::Prt1Am => {
            for &c in map {
                let _ = writeln!(out, "{c}");
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const SMALL: &str =
        "PRT1\n3\n2\n4 0 1 (0 0 0 ) (0 1 0 ) (0 1 1 ) (0 0 1 ) \n3 1 2 (1 0 0) (1 1 0) (1 0 1)\n";

    #[test]
    fn parses_prt1() {
        let m = Model::from_prt(SMALL).unwrap();
        assert_eq!(m.cells, 3);
        assert_eq!(m.portals.len(), 2);
        assert!(m.portals[0].convex && m.portals[1].convex);
        assert_eq!(m.neighbors(1), &[(0, 0), (1, 2)]);
        assert_eq!(Model::from_prt(&m.to_prt(PrtFormat::Prt1)).unwrap(), m);
    }

    #[test]
    fn error_messages() {
        let bad = SMALL.replace(
            "3 1 2 (1 0 0) (1 1 0) (1 0 1)",
            "4 1 2 (1 0 0) (1 1 0) (1 0 1)",
        );
        let e = Model::from_prt(&bad).unwrap_err();
        assert_eq!(
            e.to_string(),
            "line 5: portal 1: expected 4 points, found 3"
        );
        let bad = SMALL.replace("(1 1 0)", "(1 x 0)");
        let e = Model::from_prt(&bad).unwrap_err();
        assert_eq!(
            e.to_string(),
            "line 5: portal 1: point 1: expected coordinate y, found \"x\""
        );
        let bad = SMALL.replace("3 1 2", "3 1 3");
        let e = Model::from_prt(&bad).unwrap_err();
        assert_eq!(
            e.to_string(),
            "line 5: portal 1: cell 3 out of range (the model has 3 cells)"
        );
        let bad = SMALL.replace("(1 1 0)", "(1 inf 0)");
        assert_eq!(
            Model::from_prt(&bad).unwrap_err().to_string(),
            "line 5: portal 1: point 1: coordinate is not finite"
        );
        let e =
            Model::from_prt("PRT1\n3\n3\n4 0 1 (0 0 0 ) (0 1 0 ) (0 1 1 ) (0 0 1 )\n").unwrap_err();
        assert_eq!(e.line, Some(4), "{e}");
        let e = Model::from_prt("PRT3\n").unwrap_err();
        assert_eq!(e.line, Some(1));
        let e = Model::from_prt("PRT2\n5\n99999999999999999999\n0\n").unwrap_err();
        assert_eq!(e.line, Some(3), "{e}");
    }

    #[test]
    fn clustered_formats() {
        let prt2 = "PRT2\n4\n2\n1\n3 0 1 (0 0 0 ) (0 1 0 ) (0 1 1 ) \n0 3 -1\n1 2 -1\n";
        let m = Model::from_prt(prt2).unwrap();
        assert_eq!(m.leaf_to_cell, Some(vec![0, 1, 1, 0]));
        assert_eq!(m.to_prt(PrtFormat::Prt2), prt2);
        let am = m.to_prt(PrtFormat::Prt1Am);
        assert_eq!(Model::from_prt(&am).unwrap(), m);
        let missing = "PRT2\n4\n2\n1\n3 0 1 (0 0 0 ) (0 1 0 ) (0 1 1 ) \n0 3 -1\n1 -1\n";
        let e = Model::from_prt(missing).unwrap_err();
        assert_eq!(e.to_string(), "line 7: leaf 2 is in no cluster");
    }
}
