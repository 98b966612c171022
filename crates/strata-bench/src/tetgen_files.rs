//! TetGen's file formats (the documented `.node`, `.smesh`, `.ele` text formats) and its `-V`
//! log. Written from the format description in the TetGen user manual, no TetGen code.
//!
//! Everything is written 0-based (first node index 0); TetGen is run with `-z` so that its
//! output is 0-based too, and the parsers also accept 1-based files (the first index read
//! sets the base).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

/// A `.node` file text for `points` (0-based, no attributes, no markers). Coordinates are
/// written with Rust's shortest round-trip formatting, so TetGen's `strtod` reads back the
/// exact same doubles.
pub fn node_text(points: &[[f64; 3]]) -> String {
    let mut s = String::with_capacity(points.len() * 64 + 32);
    let _ = writeln!(s, "{} 3 0 0", points.len());
    for (i, p) in points.iter().enumerate() {
        let _ = writeln!(s, "{i} {} {} {}", p[0], p[1], p[2]);
    }
    s
}

/// A `.smesh` file text: node list, one triangle facet per row (no markers), the hole list,
/// an empty region list.
pub fn smesh_text(points: &[[f64; 3]], tris: &[[u32; 3]], holes: &[[f64; 3]]) -> String {
    let mut s = String::with_capacity(points.len() * 64 + tris.len() * 32 + 256);
    let _ = writeln!(s, "# part 1: nodes\n{} 3 0 0", points.len());
    for (i, p) in points.iter().enumerate() {
        let _ = writeln!(s, "{i} {} {} {}", p[0], p[1], p[2]);
    }
    let _ = writeln!(s, "# part 2: facets\n{} 0", tris.len());
    for t in tris {
        let _ = writeln!(s, "3 {} {} {}", t[0], t[1], t[2]);
    }
    let _ = writeln!(s, "# part 3: holes\n{}", holes.len());
    for (i, h) in holes.iter().enumerate() {
        let _ = writeln!(s, "{} {} {} {}", i + 1, h[0], h[1], h[2]);
    }
    let _ = writeln!(s, "# part 4: regions\n0");
    s
}

/// A `.mtr` file text (TetGen's `-m` sizing: one size per node, in `.node` order; first line
/// `<number of nodes> 1`). Shortest round-trip formatting, as [`node_text`].
pub fn mtr_text(sizes: &[f64]) -> String {
    let mut s = String::with_capacity(sizes.len() * 24 + 16);
    let _ = writeln!(s, "{} 1", sizes.len());
    for h in sizes {
        let _ = writeln!(s, "{h}");
    }
    s
}

/// Writes `text` to `path`.
pub fn write_text(path: &Path, text: &str) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    f.write_all(text.as_bytes())?;
    f.flush()
}

/// Data lines of a TetGen text file: comments (`#` to end of line) and blank lines dropped.
fn data_lines(text: &str) -> impl Iterator<Item = &str> {
    text.lines().map(|l| l.split('#').next().unwrap_or("").trim()).filter(|l| !l.is_empty())
}

/// Parse error of a TetGen output file.
#[derive(Debug, Clone, PartialEq)]
pub struct ParseError(pub String);

impl std::fmt::Display for ParseError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for ParseError {}

fn err(what: &str, line: usize) -> ParseError {
    ParseError(format!("{what} (data line {line})"))
}

/// Parses a `.node` file: `(points, first_index)`. Attributes and markers are ignored.
pub fn parse_node(text: &str) -> Result<(Vec<[f64; 3]>, u32), ParseError> {
    let mut lines = data_lines(text);
    let head = lines.next().ok_or_else(|| ParseError("empty .node".into()))?;
    let mut h = head.split_ascii_whitespace();
    let n: usize = h.next().and_then(|x| x.parse().ok()).ok_or_else(|| err("bad .node header", 0))?;
    let dim: usize = h.next().and_then(|x| x.parse().ok()).unwrap_or(3);
    if dim != 3 {
        return Err(err("not a 3D .node", 0));
    }
    let mut pts = Vec::with_capacity(n);
    let mut first = 0u32;
    for (k, l) in lines.take(n).enumerate() {
        let mut it = l.split_ascii_whitespace();
        let idx: u32 = it.next().and_then(|x| x.parse().ok()).ok_or_else(|| err("bad node index", k + 1))?;
        if k == 0 {
            first = idx;
        }
        if idx != first + k as u32 {
            return Err(err("node indices not consecutive", k + 1));
        }
        let mut p = [0.0; 3];
        for c in &mut p {
            *c = it.next().and_then(|x| x.parse().ok()).ok_or_else(|| err("bad coordinate", k + 1))?;
        }
        pts.push(p);
    }
    if pts.len() != n {
        return Err(err("truncated .node", pts.len()));
    }
    Ok((pts, first))
}

/// Parses a `.ele` file (4-node tets) into 0-based vertex indices, given the `.node` file's
/// first index.
pub fn parse_ele(text: &str, first_node: u32) -> Result<Vec<[u32; 4]>, ParseError> {
    let mut lines = data_lines(text);
    let head = lines.next().ok_or_else(|| ParseError("empty .ele".into()))?;
    let mut h = head.split_ascii_whitespace();
    let n: usize = h.next().and_then(|x| x.parse().ok()).ok_or_else(|| err("bad .ele header", 0))?;
    let nv: usize = h.next().and_then(|x| x.parse().ok()).unwrap_or(4);
    if nv != 4 {
        return Err(err("only 4-node tets are supported", 0));
    }
    let mut tets = Vec::with_capacity(n);
    for (k, l) in lines.take(n).enumerate() {
        let mut it = l.split_ascii_whitespace().skip(1);
        let mut t = [0u32; 4];
        for v in &mut t {
            let x: u32 = it.next().and_then(|x| x.parse().ok()).ok_or_else(|| err("bad tet vertex", k + 1))?;
            *v = x.checked_sub(first_node).ok_or_else(|| err("tet vertex below first index", k + 1))?;
        }
        tets.push(t);
    }
    if tets.len() != n {
        return Err(err("truncated .ele", tets.len()));
    }
    Ok(tets)
}

/// What TetGen's `-V` log says: every `NAME seconds: T` line (e.g. `Delaunay`, `Output`,
/// `Total running`), and the `Mesh points` / `Mesh tetrahedra` counts.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TetgenLog {
    /// Stage name → seconds, as printed (first occurrence).
    pub seconds: BTreeMap<String, f64>,
    /// `Mesh points:`.
    pub mesh_points: Option<u64>,
    /// `Mesh tetrahedra:`.
    pub mesh_tets: Option<u64>,
}

impl TetgenLog {
    /// Parses the stdout of `tetgen -V`.
    pub fn parse(text: &str) -> Self {
        let mut log = TetgenLog::default();
        for l in text.lines() {
            let l = l.trim();
            if let Some((name, val)) = l.split_once(" seconds:") {
                if let Ok(v) = val.trim().parse::<f64>() {
                    log.seconds.entry(name.trim().to_string()).or_insert(v);
                }
            } else if let Some(v) = l.strip_prefix("Mesh points:") {
                log.mesh_points = v.trim().parse().ok();
            } else if let Some(v) = l.strip_prefix("Mesh tetrahedra:") {
                log.mesh_tets = v.trim().parse().ok();
            }
        }
        log
    }
    /// TetGen's own meshing time: `Total running seconds` minus `Output seconds` (TetGen
    /// starts its clock after reading the input, so neither input parsing nor output writing
    /// is counted).
    pub fn compute_seconds(&self) -> Option<f64> {
        let total = *self.seconds.get("Total running")?;
        Some(total - self.seconds.get("Output").copied().unwrap_or(0.0))
    }
}
