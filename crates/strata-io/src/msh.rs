//! Gmsh MSH 2.2 and 4.1, ASCII and binary (reading); ASCII 2.2 and 4.1 (writing).
//!
//! Reading: nodes are resolved by tag globally (tags may be sparse, any order). Triangles and
//! quads become boundary faces whose patch is the element's physical group (its entity's first
//! physical group in 4.1, the first tag in 2.2); faces without a physical group get one patch
//! per geometric entity, named `surface_<tag>`. Patches are ordered by physical tag (entity
//! patches after them) and named from `$PhysicalNames` (dimension 2), `patch_<tag>` otherwise.
//! Tetrahedra, pyramids, prisms and hexahedra are volume cells (Gmsh ordering = ours, see
//! [`crate::ordering`]); points and lines are skipped; higher-order elements are rejected.
//!
//! Writing: all nodes in one entity, one surface entity + physical group per patch (tag =
//! patch id + 1), the volume cells in volume entity 1 with physical group `volume`
//! (tag = number of patches + 1). Boundary faces keep their orientation (normal into the
//! domain).

use std::collections::HashMap;
use std::io::Write;

use strata_mesh::{VertexId, VolumeMesh};

use crate::chunks::write_rows;
use crate::common::{NodeMap, Raw};
use crate::error::{Ctx, IoError, Location};
use crate::fmt::{push_point, push_spaced, push_u64, Num};
use crate::lex::{lossy, Bin, Cursor};
use crate::ordering::{from_file, to_file, GMSH_HEX, GMSH_PRISM, GMSH_PYRAMID, GMSH_TET};
use crate::MshVersion;

/// Key offset for faces whose entity has no physical group.
const ENTITY_KEY: i64 = 1 << 40;
/// Upper bound for counts read from a file (guards allocations).
const MAX_COUNT: usize = 1 << 31;

/// Number of nodes of Gmsh element types 1..=31.
fn nodes_of(t: i64) -> Option<usize> {
    const N: [usize; 31] =
        [2, 3, 4, 4, 8, 6, 5, 3, 6, 9, 10, 27, 18, 14, 1, 8, 20, 15, 13, 9, 10, 12, 15, 15, 21, 4, 5, 6, 20, 35, 56];
    if (1..=31).contains(&t) {
        Some(N[(t - 1) as usize])
    } else {
        None
    }
}

struct Reader<'a> {
    ctx: Ctx<'a>,
    v4: bool,
    binary: bool,
    bin: Bin,
    raw: Raw,
    tags: Vec<i64>,
    map: Option<NodeMap>,
    /// (dim, entity tag) -> first physical tag.
    ent_phys: HashMap<(i64, i64), i64>,
    scratch: Vec<VertexId>,
}

/// Reads a Gmsh MSH file (2.2 or 4.1, ASCII or binary) from memory.
pub fn read_msh_from_bytes(name: &str, data: &[u8]) -> Result<VolumeMesh, IoError> {
    let ctx = Ctx::new(name);
    if data.iter().all(|c| c.is_ascii_whitespace()) {
        return Err(ctx.empty());
    }
    let mut r = Reader {
        ctx,
        v4: true,
        binary: false,
        bin: Bin { big_endian: false },
        raw: Raw::default(),
        tags: Vec::new(),
        map: None,
        ent_phys: HashMap::new(),
        scratch: Vec::with_capacity(8),
    };
    let mut c = Cursor::new(data, ctx);
    let mut seen_format = false;
    while let Some(tok) = c.token() {
        match tok {
            b"$MeshFormat" => {
                r.format(&mut c)?;
                seen_format = true;
            }
            _ if !seen_format => {
                return Err(ctx.syntax(c.at(), format!("expected $MeshFormat, found {:?}", lossy(tok))))
            }
            b"$PhysicalNames" => r.physical_names(&mut c)?,
            b"$Entities" => r.entities(&mut c)?,
            b"$Nodes" => r.nodes(&mut c)?,
            b"$Elements" => r.elements(&mut c)?,
            [b'$', rest @ ..] => {
                let end = [b"$End".as_slice(), rest].concat();
                skip_section(&mut c, &end)?;
            }
            _ => return Err(ctx.syntax(c.at(), format!("expected a $Section, found {:?}", lossy(tok)))),
        }
    }
    if !seen_format {
        return Err(ctx.syntax(Location::Line(1), "missing $MeshFormat"));
    }
    Ok(r.raw.finish("patch_"))
}

fn skip_section(c: &mut Cursor, end: &[u8]) -> Result<(), IoError> {
    let start = c.at();
    let hay = &c.data[c.pos..];
    match hay.windows(end.len()).position(|w| w == end) {
        Some(i) => {
            c.line += hay[..i].iter().filter(|&&b| b == b'\n').count();
            c.pos += i + end.len();
            Ok(())
        }
        None => Err(c.ctx.syntax(start, format!("missing {}", lossy(end)))),
    }
}

impl<'a> Reader<'a> {
    fn end(&self, c: &mut Cursor, kw: &str) -> Result<(), IoError> {
        c.keyword(kw)
    }

    fn format(&mut self, c: &mut Cursor) -> Result<(), IoError> {
        let v = c.expect("MSH version")?;
        let at = c.at();
        self.v4 = match v {
            b"4.1" => true,
            b"2.2" | b"2.1" | b"2" | b"2.0" => false,
            _ => return Err(IoError::UnsupportedVersion { file: self.ctx.f(), at, version: lossy(v) }),
        };
        let ft = c.i64()?;
        let ds = c.i64()?;
        self.binary = ft == 1;
        if ft != 0 && ft != 1 {
            return Err(self.ctx.syntax(c.at(), format!("file-type must be 0 or 1, found {ft}")));
        }
        if ds != 8 {
            return Err(self.ctx.unsupported(c.at(), format!("data-size {ds} (only 8)")));
        }
        if self.binary {
            c.skip_line_end();
            let at = c.byte_at();
            let one = c.bytes(4, "endianness marker")?;
            if (Bin { big_endian: false }).i32(one, 0) == Some(1) {
                self.bin = Bin { big_endian: false };
            } else if (Bin { big_endian: true }).i32(one, 0) == Some(1) {
                self.bin = Bin { big_endian: true };
            } else {
                return Err(self.ctx.syntax(at, "bad endianness marker"));
            }
        }
        self.end(c, "$EndMeshFormat")
    }

    fn physical_names(&mut self, c: &mut Cursor) -> Result<(), IoError> {
        let n = c.count(MAX_COUNT)?;
        for _ in 0..n {
            let dim = c.i64()?;
            let tag = c.i64()?;
            let at = c.at();
            let rest = String::from_utf8_lossy(c.rest_of_line()).trim().to_string();
            let name = rest.strip_prefix('"').and_then(|s| s.strip_suffix('"'));
            let Some(name) = name else {
                return Err(self.ctx.syntax(at, "physical name must be quoted"));
            };
            if dim == 2 {
                self.raw.names.insert(tag, name.to_string());
            }
        }
        self.end(c, "$EndPhysicalNames")
    }

    fn entities(&mut self, c: &mut Cursor) -> Result<(), IoError> {
        if !self.v4 {
            return skip_section(c, b"$EndEntities");
        }
        if self.binary {
            c.skip_line_end();
            let b = self.bin;
            let counts = c.bytes(32, "entity counts")?;
            let n: Vec<u64> = (0..4).map(|i| b.u64(counts, 8 * i).unwrap_or(0)).collect();
            for (dim, &num) in n.iter().enumerate() {
                for _ in 0..num {
                    let at = c.byte_at();
                    let head = c.bytes(4, "entity tag")?;
                    let tag = b.i32(head, 0).unwrap_or(0) as i64;
                    c.bytes(if dim == 0 { 24 } else { 48 }, "entity box")?;
                    let np = b.u64(c.bytes(8, "physical count")?, 0).unwrap_or(0);
                    if np > MAX_COUNT as u64 {
                        return Err(self.ctx.syntax(at, "implausible physical count"));
                    }
                    let phys = c.bytes(4 * np as usize, "physical tags")?;
                    if np > 0 {
                        self.ent_phys.insert((dim as i64, tag), b.i32(phys, 0).unwrap_or(0) as i64);
                    }
                    if dim > 0 {
                        let nb = b.u64(c.bytes(8, "bounding count")?, 0).unwrap_or(0);
                        if nb > MAX_COUNT as u64 {
                            return Err(self.ctx.syntax(at, "implausible bounding count"));
                        }
                        c.bytes(4 * nb as usize, "bounding tags")?;
                    }
                }
            }
        } else {
            let n = [c.count(MAX_COUNT)?, c.count(MAX_COUNT)?, c.count(MAX_COUNT)?, c.count(MAX_COUNT)?];
            for (dim, &num) in n.iter().enumerate() {
                for _ in 0..num {
                    let tag = c.i64()?;
                    for _ in 0..(if dim == 0 { 3 } else { 6 }) {
                        c.f64()?;
                    }
                    let np = c.count(MAX_COUNT)?;
                    for k in 0..np {
                        let p = c.i64()?;
                        if k == 0 {
                            self.ent_phys.insert((dim as i64, tag), p);
                        }
                    }
                    if dim > 0 {
                        let nb = c.count(MAX_COUNT)?;
                        for _ in 0..nb {
                            c.i64()?;
                        }
                    }
                }
            }
        }
        self.end(c, "$EndEntities")
    }

    fn push_point(&mut self, p: [f64; 3], at: Location) -> Result<(), IoError> {
        if !crate::lex::finite3(&p) {
            return Err(self.ctx.nonfinite(at));
        }
        self.raw.mesh.points.push(p);
        Ok(())
    }

    fn nodes(&mut self, c: &mut Cursor) -> Result<(), IoError> {
        let b = self.bin;
        match (self.v4, self.binary) {
            (true, false) => {
                let nblocks = c.count(MAX_COUNT)?;
                let total = c.count(MAX_COUNT)?;
                c.i64()?;
                c.i64()?;
                self.reserve(total, c.remaining() / 8);
                for _ in 0..nblocks {
                    let dim = c.i64()?;
                    c.i64()?;
                    let param = c.i64()?;
                    let n = c.count(MAX_COUNT)?;
                    let first = self.tags.len();
                    for _ in 0..n {
                        self.tags.push(c.i64()?);
                    }
                    let extra = if param == 1 { dim.clamp(0, 3) as usize } else { 0 };
                    for _ in first..first + n {
                        let p = [c.f64()?, c.f64()?, c.f64()?];
                        let at = c.at();
                        for _ in 0..extra {
                            c.f64()?;
                        }
                        self.push_point(p, at)?;
                    }
                }
            }
            (true, true) => {
                c.skip_line_end();
                let h = c.bytes(32, "$Nodes header")?;
                let nblocks = b.u64(h, 0).unwrap_or(0);
                let total = b.u64(h, 8).unwrap_or(0) as usize;
                self.reserve(total, c.remaining() / 32);
                for _ in 0..nblocks {
                    let bh = c.bytes(20, "node block header")?;
                    let dim = b.i32(bh, 0).unwrap_or(0);
                    let param = b.i32(bh, 8).unwrap_or(0);
                    let n = b.u64(bh, 12).unwrap_or(0);
                    if n > (c.remaining() / 8) as u64 {
                        return Err(self.ctx.truncated(c.byte_at(), "node block"));
                    }
                    let n = n as usize;
                    let tb = c.bytes(8 * n, "node tags")?;
                    for i in 0..n {
                        self.tags.push(b.u64(tb, 8 * i).unwrap_or(0) as i64);
                    }
                    let stride = 3 + if param == 1 { dim.clamp(0, 3) as usize } else { 0 };
                    let at0 = c.pos;
                    let xb = c.bytes(8 * stride * n, "node coordinates")?;
                    for i in 0..n {
                        let o = 8 * stride * i;
                        let p = [
                            b.f64(xb, o).unwrap_or(0.0),
                            b.f64(xb, o + 8).unwrap_or(0.0),
                            b.f64(xb, o + 16).unwrap_or(0.0),
                        ];
                        self.push_point(p, Location::Byte((at0 + o) as u64))?;
                    }
                }
            }
            (false, false) => {
                let n = c.count(MAX_COUNT)?;
                self.reserve(n, c.remaining() / 8);
                for _ in 0..n {
                    self.tags.push(c.i64()?);
                    let p = [c.f64()?, c.f64()?, c.f64()?];
                    let at = c.at();
                    self.push_point(p, at)?;
                }
            }
            (false, true) => {
                let n = c.count(MAX_COUNT)?;
                c.skip_line_end();
                self.reserve(n, c.remaining() / 28);
                let at0 = c.pos;
                let xb = c.bytes(28 * n, "nodes")?;
                for i in 0..n {
                    let o = 28 * i;
                    self.tags.push(b.i32(xb, o).unwrap_or(0) as i64);
                    let p = [
                        b.f64(xb, o + 4).unwrap_or(0.0),
                        b.f64(xb, o + 12).unwrap_or(0.0),
                        b.f64(xb, o + 20).unwrap_or(0.0),
                    ];
                    self.push_point(p, Location::Byte((at0 + o) as u64))?;
                }
            }
        }
        self.end(c, "$EndNodes")?;
        match NodeMap::new(&self.tags) {
            Ok(m) => self.map = Some(m),
            Err(t) => return Err(self.ctx.syntax(c.at(), format!("duplicate node tag {t}"))),
        }
        Ok(())
    }

    fn reserve(&mut self, n: usize, plausible: usize) {
        let n = n.min(plausible);
        self.tags.reserve(n);
        self.raw.mesh.points.reserve(n);
    }

    /// Adds one element given its file node tags.
    fn element(&mut self, etype: i64, nodes: &[i64], key: i64, at: Location) -> Result<(), IoError> {
        let Some(map) = &self.map else {
            return Err(self.ctx.syntax(at, "$Elements before $Nodes"));
        };
        self.scratch.clear();
        if matches!(etype, 2..=7) {
            for &t in nodes {
                self.scratch.push(map.get(t).ok_or_else(|| self.ctx.missing(at, t))?);
            }
        }
        let v = &self.scratch;
        let m = &mut self.raw.mesh;
        match etype {
            2 => {
                m.bnd_tris.push([v[0], v[1], v[2]]);
                self.raw.tri_key.push(key);
            }
            3 => {
                m.bnd_quads.push([v[0], v[1], v[2], v[3]]);
                self.raw.quad_key.push(key);
            }
            4 => m.tets.push(from_file(&[v[0], v[1], v[2], v[3]], &GMSH_TET)),
            5 => m.hexes.push(from_file(&[v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]], &GMSH_HEX)),
            6 => m.prisms.push(from_file(&[v[0], v[1], v[2], v[3], v[4], v[5]], &GMSH_PRISM)),
            7 => m.pyramids.push(from_file(&[v[0], v[1], v[2], v[3], v[4]], &GMSH_PYRAMID)),
            1 | 8 | 15 | 26 | 27 | 28 => {}
            _ => return Err(self.ctx.unsupported(at, format!("element type {etype}"))),
        }
        Ok(())
    }

    fn key_for(&mut self, dim: i64, entity: i64, phys: Option<i64>) -> i64 {
        match phys {
            Some(p) if p != 0 => p,
            _ => {
                let k = ENTITY_KEY + entity;
                if dim == 2 {
                    self.raw.names.entry(k).or_insert_with(|| format!("surface_{entity}"));
                }
                k
            }
        }
    }

    fn elements(&mut self, c: &mut Cursor) -> Result<(), IoError> {
        let b = self.bin;
        let mut nodes: Vec<i64> = Vec::with_capacity(64);
        match (self.v4, self.binary) {
            (true, false) => {
                let nblocks = c.count(MAX_COUNT)?;
                for _ in 0..4 - 1 {
                    c.i64()?;
                }
                for _ in 0..nblocks {
                    let dim = c.i64()?;
                    let ent = c.i64()?;
                    let et = c.i64()?;
                    let n = c.count(MAX_COUNT)?;
                    let nn = nodes_of(et).ok_or_else(|| self.ctx.unsupported(c.at(), format!("element type {et}")))?;
                    let phys = self.ent_phys.get(&(dim, ent)).copied();
                    let key = self.key_for(dim, ent, phys);
                    for _ in 0..n {
                        c.i64()?;
                        let at = c.at();
                        nodes.clear();
                        for _ in 0..nn {
                            nodes.push(c.i64()?);
                        }
                        self.element(et, &nodes, key, at)?;
                    }
                }
            }
            (true, true) => {
                c.skip_line_end();
                let h = c.bytes(32, "$Elements header")?;
                let nblocks = b.u64(h, 0).unwrap_or(0);
                for _ in 0..nblocks {
                    let at = c.byte_at();
                    let bh = c.bytes(20, "element block header")?;
                    let dim = b.i32(bh, 0).unwrap_or(0) as i64;
                    let ent = b.i32(bh, 4).unwrap_or(0) as i64;
                    let et = b.i32(bh, 8).unwrap_or(0) as i64;
                    let n = b.u64(bh, 12).unwrap_or(0);
                    let nn = nodes_of(et).ok_or_else(|| self.ctx.unsupported(at, format!("element type {et}")))?;
                    if n > (c.remaining() / (8 * (nn + 1))) as u64 {
                        return Err(self.ctx.truncated(c.byte_at(), "element block"));
                    }
                    let phys = self.ent_phys.get(&(dim, ent)).copied();
                    let key = self.key_for(dim, ent, phys);
                    let at0 = c.pos;
                    let eb = c.bytes(8 * (nn + 1) * n as usize, "elements")?;
                    for i in 0..n as usize {
                        let o = 8 * (nn + 1) * i;
                        nodes.clear();
                        for k in 0..nn {
                            nodes.push(b.u64(eb, o + 8 * (k + 1)).unwrap_or(0) as i64);
                        }
                        self.element(et, &nodes, key, Location::Byte((at0 + o) as u64))?;
                    }
                }
            }
            (false, false) => {
                let n = c.count(MAX_COUNT)?;
                for _ in 0..n {
                    c.i64()?;
                    let at = c.at();
                    let et = c.i64()?;
                    let ntags = c.count(1 << 20)?;
                    let mut phys = None;
                    let mut ent = 0;
                    for k in 0..ntags {
                        let t = c.i64()?;
                        if k == 0 {
                            phys = Some(t);
                        } else if k == 1 {
                            ent = t;
                        }
                    }
                    let nn = nodes_of(et).ok_or_else(|| self.ctx.unsupported(at, format!("element type {et}")))?;
                    nodes.clear();
                    for _ in 0..nn {
                        nodes.push(c.i64()?);
                    }
                    let dim = if matches!(et, 2 | 3) { 2 } else { 3 };
                    let key = self.key_for(dim, ent, phys);
                    self.element(et, &nodes, key, at)?;
                }
            }
            (false, true) => {
                let total = c.count(MAX_COUNT)?;
                c.skip_line_end();
                let mut done = 0usize;
                while done < total {
                    let at = c.byte_at();
                    let h = c.bytes(12, "element block header")?;
                    let et = b.i32(h, 0).unwrap_or(0) as i64;
                    let n = b.i32(h, 4).unwrap_or(0).max(0) as usize;
                    let ntags = b.i32(h, 8).unwrap_or(0).max(0) as usize;
                    let nn = nodes_of(et).ok_or_else(|| self.ctx.unsupported(at, format!("element type {et}")))?;
                    if n == 0 || done + n > total {
                        return Err(self.ctx.syntax(at, "bad binary element block"));
                    }
                    let rec = 4 * (1 + ntags + nn);
                    if n > c.remaining() / rec {
                        return Err(self.ctx.truncated(at, "element block"));
                    }
                    let at0 = c.pos;
                    let eb = c.bytes(rec * n, "elements")?;
                    for i in 0..n {
                        let o = rec * i;
                        let phys = if ntags > 0 { b.i32(eb, o + 4).map(|x| x as i64) } else { None };
                        let ent = if ntags > 1 { b.i32(eb, o + 8).unwrap_or(0) as i64 } else { 0 };
                        nodes.clear();
                        for k in 0..nn {
                            nodes.push(b.i32(eb, o + 4 * (1 + ntags + k)).unwrap_or(0) as i64);
                        }
                        let dim = if matches!(et, 2 | 3) { 2 } else { 3 };
                        let key = self.key_for(dim, ent, phys);
                        self.element(et, &nodes, key, Location::Byte((at0 + o) as u64))?;
                    }
                    done += n;
                }
            }
        }
        self.end(c, "$EndElements")
    }
}

fn quoted(name: &str) -> String {
    name.replace('"', "'")
}

fn bbox<'a>(m: &VolumeMesh, verts: impl Iterator<Item = &'a VertexId>) -> [f64; 6] {
    let mut b = [f64::INFINITY, f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];
    for v in verts {
        let p = m.points[v.idx()];
        for k in 0..3 {
            b[k] = b[k].min(p[k]);
            b[k + 3] = b[k + 3].max(p[k]);
        }
    }
    if b[0] > b[3] {
        [0.0; 6]
    } else {
        b
    }
}

/// Runs of consecutive faces with the same patch: `(patch, start, end)`.
fn runs(patch: &[strata_mesh::PatchId]) -> Vec<(usize, usize, usize)> {
    let mut out = Vec::new();
    let mut s = 0;
    for i in 1..=patch.len() {
        if i == patch.len() || patch[i] != patch[s] {
            if i > s {
                out.push((patch[s].idx(), s, i));
            }
            s = i;
        }
    }
    out
}

/// Writes a mesh as Gmsh MSH (ASCII) of the given version. The node and element lines are
/// formatted in parallel ([`crate::chunks`]); the bytes do not depend on the thread count.
pub fn write_msh<W: Write>(w: &mut W, m: &VolumeMesh, version: MshVersion) -> std::io::Result<()> {
    match version {
        MshVersion::V41 => write_msh41(w, m),
        MshVersion::V22 => write_msh22(w, m),
    }
}

fn physical_names<W: Write>(w: &mut W, m: &VolumeMesh, has_vol: bool) -> std::io::Result<()> {
    writeln!(w, "$PhysicalNames\n{}", m.patches.len() + has_vol as usize)?;
    for (i, p) in m.patches.iter().enumerate() {
        writeln!(w, "2 {} \"{}\"", i + 1, quoted(&p.name))?;
    }
    if has_vol {
        writeln!(w, "3 {} \"volume\"", m.patches.len() + 1)?;
    }
    writeln!(w, "$EndPhysicalNames")
}

fn write_msh41<W: Write>(w: &mut W, m: &VolumeMesh) -> std::io::Result<()> {
    let mut n = Num::new();
    let np = m.patches.len();
    let has_vol = m.num_cells() > 0 || np == 0;
    writeln!(w, "$MeshFormat\n4.1 0 8\n$EndMeshFormat")?;
    physical_names(w, m, has_vol)?;
    // entities
    let mut per_patch: Vec<Vec<VertexId>> = vec![Vec::new(); np];
    for (t, p) in m.bnd_tris.iter().zip(&m.bnd_tri_patch) {
        per_patch[p.idx()].extend_from_slice(t);
    }
    for (q, p) in m.bnd_quads.iter().zip(&m.bnd_quad_patch) {
        per_patch[p.idx()].extend_from_slice(q);
    }
    writeln!(w, "$Entities\n0 0 {} {}", np, has_vol as usize)?;
    for (i, verts) in per_patch.iter().enumerate() {
        let b = bbox(m, verts.iter());
        writeln!(
            w,
            "{} {} {} {} {} {} {} 1 {} 0",
            i + 1,
            n.f(b[0]),
            n.f(b[1]),
            n.f(b[2]),
            n.f(b[3]),
            n.f(b[4]),
            n.f(b[5]),
            i + 1
        )?;
    }
    if has_vol {
        let b = bbox(
            m,
            m.tets
                .iter()
                .flatten()
                .chain(m.pyramids.iter().flatten())
                .chain(m.prisms.iter().flatten())
                .chain(m.hexes.iter().flatten()),
        );
        write!(
            w,
            "1 {} {} {} {} {} {} 1 {} {}",
            n.f(b[0]),
            n.f(b[1]),
            n.f(b[2]),
            n.f(b[3]),
            n.f(b[4]),
            n.f(b[5]),
            np + 1,
            np
        )?;
        for i in 0..np {
            write!(w, " {}", i + 1)?;
        }
        writeln!(w)?;
    }
    writeln!(w, "$EndEntities")?;
    // nodes, all in one entity
    let npts = m.points.len();
    let (edim, etag) = if has_vol { (3, 1) } else { (2, 1) };
    writeln!(w, "$Nodes\n{} {} {} {}", (npts > 0) as usize, npts, npts.min(1), npts)?;
    if npts > 0 {
        writeln!(w, "{edim} {etag} 0 {npts}")?;
        write_rows(w, npts, |b, i| {
            push_u64(b, i as u64 + 1);
            b.push(b'\n');
            Ok(())
        })?;
        write_rows(w, npts, |b, i| {
            push_point(b, &m.points[i])?;
            b.push(b'\n');
            Ok(())
        })?;
    }
    writeln!(w, "$EndNodes")?;
    // elements
    let tri_runs = runs(&m.bnd_tri_patch);
    let quad_runs = runs(&m.bnd_quad_patch);
    let kinds = [!m.tets.is_empty(), !m.pyramids.is_empty(), !m.prisms.is_empty(), !m.hexes.is_empty()];
    let nblocks = tri_runs.len() + quad_runs.len() + kinds.iter().filter(|&&k| k).count();
    let nelem = m.num_boundary_faces() + m.num_cells();
    writeln!(w, "$Elements\n{} {} {} {}", nblocks, nelem, nelem.min(1), nelem)?;
    let mut tag = 1;
    for &(p, s, e) in &tri_runs {
        writeln!(w, "2 {} 2 {}", p + 1, e - s)?;
        tag = elements41(w, &m.bnd_tris[s..e], &[0, 1, 2], tag)?;
    }
    for &(p, s, e) in &quad_runs {
        writeln!(w, "2 {} 3 {}", p + 1, e - s)?;
        tag = elements41(w, &m.bnd_quads[s..e], &[0, 1, 2, 3], tag)?;
    }
    tag = block41(w, 4, &m.tets, &GMSH_TET, tag)?;
    tag = block41(w, 7, &m.pyramids, &GMSH_PYRAMID, tag)?;
    tag = block41(w, 6, &m.prisms, &GMSH_PRISM, tag)?;
    block41(w, 5, &m.hexes, &GMSH_HEX, tag)?;
    writeln!(w, "$EndElements")
}

/// One MSH 4.1 volume element block (entity 1) of type `et`, nothing when `cells` is empty;
/// returns the next element tag.
fn block41<W: Write, const N: usize>(
    w: &mut W,
    et: u32,
    cells: &[[VertexId; N]],
    perm: &[usize; N],
    first: usize,
) -> std::io::Result<usize> {
    if cells.is_empty() {
        return Ok(first);
    }
    writeln!(w, "3 1 {} {}", et, cells.len())?;
    elements41(w, cells, perm, first)
}

/// MSH 4.1 element lines `tag n1 n2 ...` (1-based nodes in the file order `perm`), tags from
/// `first`; returns the next tag.
fn elements41<W: Write, const N: usize>(
    w: &mut W,
    cells: &[[VertexId; N]],
    perm: &[usize; N],
    first: usize,
) -> std::io::Result<usize> {
    write_rows(w, cells.len(), |b, i| {
        push_u64(b, (first + i) as u64);
        push_spaced(b, to_file(&cells[i], perm).iter().map(|v| v.0 as u64 + 1));
        b.push(b'\n');
        Ok(())
    })?;
    Ok(first + cells.len())
}

/// MSH 2.2 element lines `tag et 2 physical elementary n1 n2 ...` (1-based nodes in the file
/// order `perm`; `tags(i)` gives row i's physical and elementary tags), tags from `first`;
/// returns the next tag.
fn elements22<W: Write, const N: usize>(
    w: &mut W,
    et: u32,
    cells: &[[VertexId; N]],
    perm: &[usize; N],
    tags: impl Fn(usize) -> [u64; 2] + Sync,
    first: usize,
) -> std::io::Result<usize> {
    write_rows(w, cells.len(), |b, i| {
        push_u64(b, (first + i) as u64);
        push_spaced(b, [et as u64, 2]);
        push_spaced(b, tags(i));
        push_spaced(b, to_file(&cells[i], perm).iter().map(|v| v.0 as u64 + 1));
        b.push(b'\n');
        Ok(())
    })?;
    Ok(first + cells.len())
}

fn write_msh22<W: Write>(w: &mut W, m: &VolumeMesh) -> std::io::Result<()> {
    let np = m.patches.len();
    let has_vol = m.num_cells() > 0;
    writeln!(w, "$MeshFormat\n2.2 0 8\n$EndMeshFormat")?;
    physical_names(w, m, has_vol)?;
    writeln!(w, "$Nodes\n{}", m.points.len())?;
    write_rows(w, m.points.len(), |b, i| {
        push_u64(b, i as u64 + 1);
        b.push(b' ');
        push_point(b, &m.points[i])?;
        b.push(b'\n');
        Ok(())
    })?;
    writeln!(w, "$EndNodes")?;
    writeln!(w, "$Elements\n{}", m.num_boundary_faces() + m.num_cells())?;
    let (tp, qp) = (&m.bnd_tri_patch, &m.bnd_quad_patch);
    let mut tag = elements22(w, 2, &m.bnd_tris, &[0, 1, 2], |i| [tp[i].0 as u64 + 1; 2], 1)?;
    tag = elements22(w, 3, &m.bnd_quads, &[0, 1, 2, 3], |i| [qp[i].0 as u64 + 1; 2], tag)?;
    let vol = |_: usize| [np as u64 + 1, 1];
    tag = elements22(w, 4, &m.tets, &GMSH_TET, vol, tag)?;
    tag = elements22(w, 7, &m.pyramids, &GMSH_PYRAMID, vol, tag)?;
    tag = elements22(w, 6, &m.prisms, &GMSH_PRISM, vol, tag)?;
    elements22(w, 5, &m.hexes, &GMSH_HEX, vol, tag)?;
    writeln!(w, "$EndElements")
}
