//! AFLR3 UGRID, ASCII (`.ugrid`) and C-binary (`.b8.ugrid` big-endian, `.lb8.ugrid`
//! little-endian; int32 + float64, no record marks), with its `.mapbc` boundary-condition file.
//!
//! Layout (1-based node indices):
//! `nnodes ntri nquad ntet npyr nprism nhex`, coordinates, triangles, quads, one surface id per
//! boundary face (triangles then quads), tets, pyramids, prisms, hexes. Node orderings are in
//! [`crate::ordering`] (`UGRID_*`). Patch `i` is written with surface id `i + 1`. Boundary
//! faces keep our orientation, normal pointing into the computational domain (out of a body),
//! the usual orientation of AFLR3 input surfaces; AFLR3 accepts either orientation per
//! closed surface.
//!
//! The `.mapbc` file beside the grid (`case.ugrid` → `case.mapbc`) has the patch count, then
//! one `id bc_code name` line per patch. Codes (FUN3D): wall 4000, inviscid wall 3000, farfield
//! 5000, symmetry 6661/6662/6663 (x/y/z plane, picked from the patch's face normals; 6662 when
//! not axis-aligned), inflow 7011, outflow 7012. Reading maps codes back to kinds.

use std::io::Write;
use std::path::{Path, PathBuf};

use strata_mesh::{BoundaryKind, VertexId, VolumeMesh};

use crate::chunks::write_rows;
use crate::common::Raw;
use crate::error::{Ctx, IoError, Location};
use crate::fmt::{push_point, push_spaced, push_u64};
use crate::lex::Cursor;
use crate::ordering::{from_file, to_file, UGRID_HEX, UGRID_PRISM, UGRID_PYRAMID, UGRID_TET};

const MAX_COUNT: usize = 1 << 31;

/// The `.mapbc` path beside a `.ugrid` path (`a/case.ugrid` → `a/case.mapbc`; a `.b8`/`.lb8`
/// infix is dropped too).
pub fn mapbc_path(path: &Path) -> PathBuf {
    let mut stem = path.with_extension("");
    for infix in ["b8", "lb8", "r8", "lr8"] {
        if stem.extension().and_then(|e| e.to_str()) == Some(infix) {
            stem = stem.with_extension("");
        }
    }
    stem.with_extension("mapbc")
}

fn kind_of_code(code: i64) -> BoundaryKind {
    match code {
        3000 => BoundaryKind::InviscidWall,
        5000 | 5050 | 5051 | 5052 => BoundaryKind::Farfield,
        6660..=6663 => BoundaryKind::Symmetry,
        7011 | 7100 => BoundaryKind::Inflow,
        7012 | 7031 => BoundaryKind::Outflow,
        _ => BoundaryKind::Wall,
    }
}

/// How a UGRID file stores its numbers (AFLR3 names: `.ugrid`, `.b8.ugrid`, `.lb8.ugrid`).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum UgridEncoding {
    /// ASCII text.
    Ascii,
    /// C-binary stream, big-endian, int32 and float64 (`.b8.ugrid`).
    BigEndian,
    /// C-binary stream, little-endian, int32 and float64 (`.lb8.ugrid`).
    LittleEndian,
}

/// The encoding named by a path: `*.lb8.ugrid` little-endian, `*.b8.ugrid` big-endian, ASCII
/// otherwise.
pub fn encoding_of(path: &Path) -> UgridEncoding {
    let name = path.file_name().and_then(|s| s.to_str()).unwrap_or("").to_ascii_lowercase();
    if name.ends_with(".lb8.ugrid") {
        UgridEncoding::LittleEndian
    } else if name.ends_with(".b8.ugrid") {
        UgridEncoding::BigEndian
    } else {
        UgridEncoding::Ascii
    }
}

/// A stream of UGRID numbers, ASCII or binary.
trait Src {
    fn int(&mut self) -> Result<i64, IoError>;
    fn real(&mut self) -> Result<f64, IoError>;
    fn at(&self) -> Location;
}

impl Src for Cursor<'_> {
    fn int(&mut self) -> Result<i64, IoError> {
        self.i64()
    }
    fn real(&mut self) -> Result<f64, IoError> {
        self.f64()
    }
    fn at(&self) -> Location {
        Cursor::at(self)
    }
}

struct BinSrc<'a> {
    ctx: Ctx<'a>,
    data: &'a [u8],
    pos: usize,
    bin: crate::lex::Bin,
}

impl Src for BinSrc<'_> {
    fn int(&mut self) -> Result<i64, IoError> {
        let v = self.bin.i32(self.data, self.pos).ok_or_else(|| self.ctx.truncated(self.at(), "int32"))?;
        self.pos += 4;
        Ok(v as i64)
    }
    fn real(&mut self) -> Result<f64, IoError> {
        let v = self.bin.f64(self.data, self.pos).ok_or_else(|| self.ctx.truncated(self.at(), "float64"))?;
        self.pos += 8;
        Ok(v)
    }
    fn at(&self) -> Location {
        Location::Byte(self.pos as u64)
    }
}

/// Size in bytes of a binary UGRID with these counts.
fn binary_size(n: &[i64; 7]) -> Option<u128> {
    if n.iter().any(|&x| x < 0) {
        return None;
    }
    let n: Vec<u128> = n.iter().map(|&x| x as u128).collect();
    Some(28 + 24 * n[0] + 16 * n[1] + 20 * n[2] + 16 * n[3] + 20 * n[4] + 24 * n[5] + 32 * n[6])
}

/// Reads a UGRID (ASCII, or binary `.b8`/`.lb8` detected from the content) from memory, with
/// the content of its `.mapbc` if available.
pub fn read_ugrid_from_bytes(name: &str, data: &[u8], mapbc: Option<&[u8]>) -> Result<VolumeMesh, IoError> {
    let ctx = Ctx::new(name);
    if data.iter().all(|c| c.is_ascii_whitespace()) {
        return Err(ctx.empty());
    }
    let mut raw = if data.iter().take(64).any(|&c| c == 0 || c > 127) {
        let header = |big| -> Option<[i64; 7]> {
            let b = crate::lex::Bin { big_endian: big };
            let mut n = [0i64; 7];
            for (k, x) in n.iter_mut().enumerate() {
                *x = b.i32(data, 4 * k)? as i64;
            }
            Some(n)
        };
        let fits = |big| header(big).and_then(|n| binary_size(&n)).is_some_and(|s| s <= data.len() as u128);
        let big = if fits(true) {
            true
        } else if fits(false) {
            false
        } else {
            return Err(ctx.truncated(Location::Byte(0), "binary UGRID: counts exceed the file size"));
        };
        let mut src = BinSrc { ctx, data, pos: 0, bin: crate::lex::Bin { big_endian: big } };
        read_body(ctx, &mut src, data.len())?
    } else {
        let mut c = Cursor::new(data, ctx);
        read_body(ctx, &mut c, data.len())?
    };
    if let Some(mb) = mapbc {
        let mname = format!("{name} (.mapbc)");
        let mctx = Ctx::new(&mname);
        let mut c = Cursor::new(mb, mctx);
        let k = c.count(MAX_COUNT)?;
        c.rest_of_line();
        for _ in 0..k {
            let Some(line) = c.next_line() else {
                return Err(mctx.syntax(Location::Line(c.line), "unexpected end of .mapbc"));
            };
            let at = Location::Line(c.tok_line);
            let mut it = line.split(|b| b.is_ascii_whitespace()).filter(|t| !t.is_empty());
            let id = it.next().and_then(crate::lex::parse_i64).ok_or_else(|| mctx.syntax(at, "bad mapbc id"))?;
            let code = it.next().and_then(crate::lex::parse_i64).ok_or_else(|| mctx.syntax(at, "bad mapbc code"))?;
            let name: Vec<String> = it.map(|t| String::from_utf8_lossy(t).into_owned()).collect();
            if !name.is_empty() {
                raw.names.insert(id, name.join(" "));
            }
            raw.kinds.insert(id, kind_of_code(code));
        }
    }
    Ok(raw.finish("patch_"))
}

/// Counts, coordinates, faces, surface ids and cells (everything but the `.mapbc`).
fn read_body(ctx: Ctx, c: &mut dyn Src, len: usize) -> Result<Raw, IoError> {
    let mut n = [0usize; 7];
    for x in n.iter_mut() {
        let v = c.int()?;
        if !(0..MAX_COUNT as i64).contains(&v) {
            return Err(ctx.syntax(c.at(), format!("implausible count {v}")));
        }
        *x = v as usize;
    }
    let [nn, ntri, nquad, ntet, npyr, npri, nhex] = n;
    // each value needs at least 2 bytes ("1 " or 4 binary bytes): reject counts the file cannot hold
    let need = 3 * nn + 4 * ntri + 5 * nquad + 4 * ntet + 5 * npyr + 6 * npri + 8 * nhex;
    if need > len {
        return Err(ctx.syntax(c.at(), "counts exceed the file size"));
    }
    let mut raw = Raw::default();
    let m = &mut raw.mesh;
    m.points.reserve(nn);
    for _ in 0..nn {
        let p = [c.real()?, c.real()?, c.real()?];
        if !crate::lex::finite3(&p) {
            return Err(ctx.nonfinite(c.at()));
        }
        m.points.push(p);
    }
    fn read<const N: usize>(ctx: Ctx, c: &mut dyn Src, nn: usize) -> Result<[VertexId; N], IoError> {
        let mut a = [VertexId(0); N];
        for x in a.iter_mut() {
            let v = c.int()?;
            if v < 1 || v > nn as i64 {
                return Err(ctx.missing(c.at(), v));
            }
            *x = VertexId(v as u32 - 1);
        }
        Ok(a)
    }
    for _ in 0..ntri {
        m.bnd_tris.push(read::<3>(ctx, c, nn)?);
    }
    for _ in 0..nquad {
        m.bnd_quads.push(read::<4>(ctx, c, nn)?);
    }
    for _ in 0..ntri {
        raw.tri_key.push(c.int()?);
    }
    for _ in 0..nquad {
        raw.quad_key.push(c.int()?);
    }
    let m = &mut raw.mesh;
    for _ in 0..ntet {
        m.tets.push(from_file(&read::<4>(ctx, c, nn)?, &UGRID_TET));
    }
    for _ in 0..npyr {
        m.pyramids.push(from_file(&read::<5>(ctx, c, nn)?, &UGRID_PYRAMID));
    }
    for _ in 0..npri {
        m.prisms.push(from_file(&read::<6>(ctx, c, nn)?, &UGRID_PRISM));
    }
    for _ in 0..nhex {
        m.hexes.push(from_file(&read::<8>(ctx, c, nn)?, &UGRID_HEX));
    }
    Ok(raw)
}

/// The mapbc code of each patch.
fn codes(m: &VolumeMesh) -> Vec<u32> {
    let mut normal_sum = vec![[0.0f64; 3]; m.patches.len()];
    let mut axis_ok = vec![[true; 3]; m.patches.len()];
    let mut add = |p: usize, pts: &[[f64; 3]]| {
        let a = pts[0];
        let nrm = strata_mesh::geom::cross(strata_mesh::geom::sub(pts[1], a), strata_mesh::geom::sub(pts[2], a));
        let len = strata_mesh::geom::norm(nrm);
        for k in 0..3 {
            normal_sum[p][k] += nrm[k];
            if len > 0.0 && nrm[k].abs() < 0.999 * len {
                axis_ok[p][k] = false;
            }
        }
    };
    for (t, p) in m.bnd_tris.iter().zip(&m.bnd_tri_patch) {
        add(p.idx(), &[m.points[t[0].idx()], m.points[t[1].idx()], m.points[t[2].idx()]]);
    }
    for (q, p) in m.bnd_quads.iter().zip(&m.bnd_quad_patch) {
        add(p.idx(), &[m.points[q[0].idx()], m.points[q[1].idx()], m.points[q[2].idx()]]);
    }
    m.patches
        .iter()
        .enumerate()
        .map(|(i, p)| match p.kind {
            BoundaryKind::Wall => 4000,
            BoundaryKind::InviscidWall => 3000,
            BoundaryKind::Farfield => 5000,
            BoundaryKind::Inflow => 7011,
            BoundaryKind::Outflow => 7012,
            BoundaryKind::Symmetry => match axis_ok[i].iter().position(|&b| b) {
                Some(k) if normal_sum[i][k] != 0.0 => 6661 + k as u32,
                _ => 6662,
            },
        })
        .collect()
}

/// Writes the `.mapbc` of a mesh.
pub fn write_mapbc<W: Write>(w: &mut W, m: &VolumeMesh) -> std::io::Result<()> {
    writeln!(w, "{}", m.patches.len())?;
    for (i, (p, code)) in m.patches.iter().zip(codes(m)).enumerate() {
        let name: String = p.name.chars().map(|c| if c.is_whitespace() { '_' } else { c }).collect();
        writeln!(w, "{} {} {}", i + 1, code, name)?;
    }
    Ok(())
}

/// Writes a UGRID in the given encoding.
pub fn write_ugrid_encoded<W: Write>(w: &mut W, m: &VolumeMesh, enc: UgridEncoding) -> std::io::Result<()> {
    let big = match enc {
        UgridEncoding::Ascii => return write_ugrid(w, m),
        UgridEncoding::BigEndian => true,
        UgridEncoding::LittleEndian => false,
    };
    let mut buf: Vec<u8> = Vec::with_capacity(1 << 16);
    let flush = |buf: &mut Vec<u8>, w: &mut W, force: bool| -> std::io::Result<()> {
        if force || buf.len() > 1 << 15 {
            w.write_all(buf)?;
            buf.clear();
        }
        Ok(())
    };
    let int = |buf: &mut Vec<u8>, x: u32| {
        buf.extend_from_slice(&if big { (x as i32).to_be_bytes() } else { (x as i32).to_le_bytes() })
    };
    for x in [
        m.points.len(),
        m.bnd_tris.len(),
        m.bnd_quads.len(),
        m.tets.len(),
        m.pyramids.len(),
        m.prisms.len(),
        m.hexes.len(),
    ] {
        int(&mut buf, x as u32);
    }
    for p in &m.points {
        for x in p {
            buf.extend_from_slice(&if big { x.to_be_bytes() } else { x.to_le_bytes() });
        }
        flush(&mut buf, w, false)?;
    }
    fn rows<const N: usize>(
        buf: &mut Vec<u8>,
        rs: &[[VertexId; N]],
        perm: &[usize; N],
        int: &dyn Fn(&mut Vec<u8>, u32),
        out: &mut dyn FnMut(&mut Vec<u8>) -> std::io::Result<()>,
    ) -> std::io::Result<()> {
        for r in rs {
            for v in to_file(r, perm) {
                int(buf, v.0 + 1);
            }
            out(buf)?;
        }
        Ok(())
    }
    let mut out = |b: &mut Vec<u8>| flush(b, w, false);
    rows(&mut buf, &m.bnd_tris, &[0, 1, 2], &int, &mut out)?;
    rows(&mut buf, &m.bnd_quads, &[0, 1, 2, 3], &int, &mut out)?;
    for p in m.bnd_tri_patch.iter().chain(&m.bnd_quad_patch) {
        int(&mut buf, p.0 + 1);
    }
    rows(&mut buf, &m.tets, &UGRID_TET, &int, &mut out)?;
    rows(&mut buf, &m.pyramids, &UGRID_PYRAMID, &int, &mut out)?;
    rows(&mut buf, &m.prisms, &UGRID_PRISM, &int, &mut out)?;
    rows(&mut buf, &m.hexes, &UGRID_HEX, &int, &mut out)?;
    flush(&mut buf, w, true)
}

/// Writes an ASCII UGRID. The point and element lines are formatted in parallel
/// ([`crate::chunks`]); the bytes do not depend on the thread count.
pub fn write_ugrid<W: Write>(w: &mut W, m: &VolumeMesh) -> std::io::Result<()> {
    writeln!(
        w,
        "{} {} {} {} {} {} {}",
        m.points.len(),
        m.bnd_tris.len(),
        m.bnd_quads.len(),
        m.tets.len(),
        m.pyramids.len(),
        m.prisms.len(),
        m.hexes.len()
    )?;
    write_rows(w, m.points.len(), |b, i| {
        push_point(b, &m.points[i])?;
        b.push(b'\n');
        Ok(())
    })?;
    fn rows<W: Write, const N: usize>(w: &mut W, rs: &[[VertexId; N]], perm: &[usize; N]) -> std::io::Result<()> {
        write_rows(w, rs.len(), |b, i| {
            let f = to_file(&rs[i], perm);
            push_u64(b, f[0].0 as u64 + 1);
            push_spaced(b, f[1..].iter().map(|v| v.0 as u64 + 1));
            b.push(b'\n');
            Ok(())
        })
    }
    rows(w, &m.bnd_tris, &[0, 1, 2])?;
    rows(w, &m.bnd_quads, &[0, 1, 2, 3])?;
    let (tp, qp) = (&m.bnd_tri_patch, &m.bnd_quad_patch);
    write_rows(w, tp.len() + qp.len(), |b, i| {
        let p = if i < tp.len() { tp[i] } else { qp[i - tp.len()] };
        push_u64(b, p.0 as u64 + 1);
        b.push(b'\n');
        Ok(())
    })?;
    rows(w, &m.tets, &UGRID_TET)?;
    rows(w, &m.pyramids, &UGRID_PYRAMID)?;
    rows(w, &m.prisms, &UGRID_PRISM)?;
    rows(w, &m.hexes, &UGRID_HEX)
}
