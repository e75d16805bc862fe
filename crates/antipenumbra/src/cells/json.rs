//! The JSON model format: `{"cells": N, "portals": [{"cells": [a, b],
//! "polygon": [[x, y, z], ...]}, ...], "leaf_to_cell": [...]}`.

use serde::{Deserialize, Serialize};

use super::{check_portal, Model, ModelError, ModelErrorKind, Portal, MAX_CELLS};

#[derive(Deserialize)]
struct JsonModel {
    cells: usize,
    portals: Vec<JsonPortal>,
    #[serde(default)]
    leaf_to_cell: Option<Vec<usize>>,
}

#[derive(Deserialize)]
struct JsonPortal {
    cells: [usize; 2],
    polygon: Vec<[f64; 3]>,
}

#[derive(Serialize)]
struct OutModel<'a> {
    cells: usize,
    portals: Vec<OutPortal<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    leaf_to_cell: Option<&'a [usize]>,
}

#[derive(Serialize)]
struct OutPortal<'a> {
    cells: [usize; 2],
    polygon: &'a [[f64; 3]],
}

pub(super) fn parse(text: &str) -> Result<Model, ModelError> {
    let raw: JsonModel = serde_json::from_str(text).map_err(|e| {
        let msg = e.to_string();
        // serde_json appends " at line L column C"; keep the column only.
        let msg = match msg.rfind(" at line ") {
            Some(i) => {
                let tail = &msg[i + " at line ".len()..];
                match tail.split_once(" column ") {
                    Some((_, col)) => format!("{} (column {col})", &msg[..i]),
                    None => msg[..i].to_string(),
                }
            }
            None => msg,
        };
        let err = ModelError::syntax(msg);
        if e.line() > 0 {
            err.at_line(e.line())
        } else {
            err
        }
    })?;
    if raw.cells > MAX_CELLS {
        return Err(
            ModelError::new(ModelErrorKind::TooManyCells { count: raw.cells })
                .at_line(locate_key(text, "cells").unwrap_or(1)),
        );
    }
    let mut portals = Vec::with_capacity(raw.portals.len());
    for (i, p) in raw.portals.into_iter().enumerate() {
        if let Err(e) = check_portal(raw.cells, p.cells, &p.polygon) {
            let line = locate_portal(text, i, e.point);
            let e = e.at_portal(i);
            return Err(match line {
                Some(l) => e.at_line(l),
                None => e,
            });
        }
        portals.push(Portal::new(p.cells, p.polygon));
    }
    Model::new(raw.cells, portals, raw.leaf_to_cell).map_err(|e| {
        let line = locate_key(text, "leaf_to_cell");
        match line {
            Some(l) => e.at_line(l),
            None => e,
        }
    })
}

pub(super) fn write(model: &Model) -> String {
    let out = OutModel {
        cells: model.cells,
        portals: model
            .portals
            .iter()
            .map(|p| OutPortal {
                cells: p.cells,
                polygon: &p.polygon,
            })
            .collect(),
        leaf_to_cell: model.leaf_to_cell.as_deref(),
    };
    serde_json::to_string(&out).expect("a model serialises")
}

// ---------------------------------------------------------------------------
// Finding the line of a portal or point for error messages (error paths only).

/// A scanner over the structure of a JSON text that reports, for every value,
/// its depth and starting byte. Strings are skipped correctly.
struct Scan<'a> {
    bytes: &'a [u8],
}

impl Scan<'_> {
    fn line_of(&self, at: usize) -> usize {
        1 + self.bytes[..at.min(self.bytes.len())]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
    }

    /// The byte just after a string starting at `i` (which holds `"`).
    fn skip_string(&self, mut i: usize) -> usize {
        i += 1;
        while i < self.bytes.len() {
            match self.bytes[i] {
                b'\\' => i += 2,
                b'"' => return i + 1,
                _ => i += 1,
            }
        }
        self.bytes.len()
    }

    /// The byte offset of the value of top-level key `key`.
    fn top_key(&self, key: &str) -> Option<usize> {
        let mut depth = 0usize;
        let mut i = 0;
        while i < self.bytes.len() {
            match self.bytes[i] {
                b'"' => {
                    let end = self.skip_string(i);
                    if depth == 1
                        && &self.bytes[i + 1..end.saturating_sub(1).max(i + 1)] == key.as_bytes()
                    {
                        let mut j = end;
                        while j < self.bytes.len() && self.bytes[j].is_ascii_whitespace() {
                            j += 1;
                        }
                        if j < self.bytes.len() && self.bytes[j] == b':' {
                            j += 1;
                            while j < self.bytes.len() && self.bytes[j].is_ascii_whitespace() {
                                j += 1;
                            }
                            return Some(j);
                        }
                    }
                    i = end;
                    continue;
                }
                b'{' | b'[' => depth += 1,
                b'}' | b']' => depth = depth.saturating_sub(1),
                _ => {}
            }
            i += 1;
        }
        None
    }

    /// The starting byte of element `index` of the array at `at` (which
    /// holds `[`).
    fn element(&self, at: usize, index: usize) -> Option<usize> {
        if self.bytes.get(at) != Some(&b'[') {
            return None;
        }
        let mut depth = 0usize;
        let mut count = 0usize;
        let mut i = at + 1;
        let mut expecting = true;
        while i < self.bytes.len() {
            let b = self.bytes[i];
            if b.is_ascii_whitespace() {
                i += 1;
                continue;
            }
            if depth == 0 && expecting && b != b']' {
                if count == index {
                    return Some(i);
                }
                count += 1;
                expecting = false;
            }
            match b {
                b'"' => {
                    i = self.skip_string(i);
                    continue;
                }
                b'{' | b'[' => depth += 1,
                b'}' | b']' => {
                    if depth == 0 {
                        return None;
                    }
                    depth -= 1;
                }
                b',' if depth == 0 => expecting = true,
                _ => {}
            }
            i += 1;
        }
        None
    }

    /// The byte offset of the value of key `key` in the object at `at`.
    fn object_key(&self, at: usize, key: &str) -> Option<usize> {
        let sub = Scan {
            bytes: &self.bytes[at..],
        };
        sub.top_key(key).map(|j| j + at)
    }
}

fn locate_key(text: &str, key: &str) -> Option<usize> {
    let s = Scan {
        bytes: text.as_bytes(),
    };
    s.top_key(key).map(|at| s.line_of(at))
}

fn locate_portal(text: &str, portal: usize, point: Option<usize>) -> Option<usize> {
    let s = Scan {
        bytes: text.as_bytes(),
    };
    let arr = s.top_key("portals")?;
    let obj = s.element(arr, portal)?;
    let target = match point {
        Some(j) => s
            .object_key(obj, "polygon")
            .and_then(|poly| s.element(poly, j))
            .unwrap_or(obj),
        None => obj,
    };
    Some(s.line_of(target))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_carry_lines() {
        let text = "{\n\"cells\": 2,\n\"portals\": [\n {\"cells\": [0, 1], \"polygon\": [[0,0,0],[1,0,0],[0,1,0]]},\n {\"cells\": [0, 1],\n  \"polygon\": [[0,0,0],\n   [1,0,0]]}\n]}";
        let e = Model::from_json(text).unwrap_err();
        assert_eq!(e.line, Some(5));
        assert_eq!(e.portal, Some(1));
        assert_eq!(
            e.to_string(),
            "line 5: portal 1: 2 points, at least 3 needed"
        );
        let text = "{\"cells\": 2,\n\"portals\": [\n {\"cells\": [0, 2], \"polygon\": [[0,0,0],[1,0,0],[0,1,0]]}]}";
        let e = Model::from_json(text).unwrap_err();
        assert_eq!(e.line, Some(3), "{e}");
        let text = "{\"cells\": 2,\n\"portals\": [\n {\"cells\": [0, 1], \"polygon\": [[0,0,0],\n[1,0,1e-300],[0,1,0]]}]}";
        let e = Model::from_json(text).unwrap_err();
        assert_eq!(
            (e.line, e.portal, e.point),
            (Some(4), Some(0), Some(1)),
            "{e}"
        );
        let e = Model::from_json("{\"cells\": 2,\n\"portals\": [}").unwrap_err();
        assert_eq!(e.line, Some(2), "{e}");
    }

    #[test]
    fn round_trip() {
        let text = r#"{"cells":3,"portals":[{"cells":[0,1],"polygon":[[0.1,0,0],[1,0,0],[0,1,0]]},{"cells":[2,1],"polygon":[[0,0,1],[1,0,1],[1,1,1],[0,1,1]]}],"leaf_to_cell":[0,0,1,2]}"#;
        let m = Model::from_json(text).unwrap();
        let out = m.to_json();
        assert!(
            out.starts_with(r#"{"cells":3,"portals":[{"cells":[0,1],"polygon":[[0.1,0.0,0.0],"#)
        );
        assert!(out.ends_with(r#""leaf_to_cell":[0,0,1,2]}"#));
        let back = Model::from_json(&out).unwrap();
        assert_eq!(back, m);
        assert_eq!(back.to_json(), out);
    }
}
