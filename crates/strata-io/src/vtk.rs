//! VTK legacy (`.vtk`), ASCII and BINARY (big-endian), `UNSTRUCTURED_GRID` and `POLYDATA`.
//!
//! Reading accepts the classic `CELLS n size` layout (versions ≤ 4.2) and the
//! `OFFSETS`/`CONNECTIVITY` layout of version 5.x; cells are classified as in [`crate::vtu`]
//! (patch from cell data `patch`/`CellEntityIds`/`gmsh:physical` as `SCALARS` or `FIELD`
//! arrays, names from a `patch_names` field array). `POINT_DATA` and later sections are ignored.
//! Writing uses version 4.2 with the same content as [`crate::vtu::write_vtu`].

use std::io::Write;

use strata_mesh::{VertexId, VolumeMesh};

use crate::common::Raw;
use crate::error::{Ctx, IoError, Location};
use crate::fmt::Num;
use crate::lex::{lossy, Bin, Cursor};
use crate::vtu::{add_vtk_cell, patch_name_bytes, set_patch_names, vtk_cells, PATCH_ARRAYS};
use crate::PointField;
use crate::WriteOptions;

const MAX_COUNT: usize = 1 << 31;

fn type_size(ty: &[u8]) -> Option<usize> {
    Some(match ty {
        b"bit" => return None,
        b"unsigned_char" | b"char" => 1,
        b"short" | b"unsigned_short" => 2,
        b"int" | b"unsigned_int" | b"float" | b"vtktypeint32" => 4,
        b"long" | b"unsigned_long" | b"double" | b"vtktypeint64" | b"vtktypeuint64" | b"vtkIdType" => 8,
        _ => return None,
    })
}

struct Rd<'a> {
    c: Cursor<'a>,
    binary: bool,
}

impl<'a> Rd<'a> {
    /// `n` values of type `ty` as f64.
    fn values(&mut self, n: usize, ty: &[u8]) -> Result<Vec<f64>, IoError> {
        let ctx = self.c.ctx;
        if !self.binary {
            let mut v = Vec::with_capacity(n.min(self.c.remaining() / 2 + 1));
            for _ in 0..n {
                v.push(self.c.f64()?);
            }
            return Ok(v);
        }
        let size = type_size(ty).ok_or_else(|| ctx.unsupported(self.c.at(), format!("data type {:?}", lossy(ty))))?;
        self.c.skip_line_end();
        if n > self.c.remaining() / size {
            return Err(ctx.truncated(self.c.byte_at(), format!("{n} binary values")));
        }
        let b = Bin { big_endian: true };
        let bytes = self.c.bytes(n * size, "binary values")?;
        let v = (0..n)
            .map(|i| {
                let o = i * size;
                match ty {
                    b"unsigned_char" => bytes[o] as f64,
                    b"char" => bytes[o] as i8 as f64,
                    b"short" => b.u16(bytes, o).unwrap_or(0) as i16 as f64,
                    b"unsigned_short" => b.u16(bytes, o).unwrap_or(0) as f64,
                    b"int" | b"vtktypeint32" => b.i32(bytes, o).unwrap_or(0) as f64,
                    b"unsigned_int" => b.u32(bytes, o).unwrap_or(0) as f64,
                    b"float" => b.f32(bytes, o).unwrap_or(0.0) as f64,
                    b"double" => b.f64(bytes, o).unwrap_or(0.0),
                    b"vtktypeuint64" | b"unsigned_long" => b.u64(bytes, o).unwrap_or(0) as f64,
                    _ => b.i64(bytes, o).unwrap_or(0) as f64,
                }
            })
            .collect();
        Ok(v)
    }
    fn count(&mut self) -> Result<usize, IoError> {
        self.c.count(MAX_COUNT)
    }
    fn tok(&mut self, what: &str) -> Result<&'a [u8], IoError> {
        self.c.expect(what)
    }
}

/// Reads a legacy VTK file from memory.
pub fn read_vtk_from_bytes(name: &str, data: &[u8]) -> Result<VolumeMesh, IoError> {
    let ctx = Ctx::new(name);
    if data.iter().all(|c| c.is_ascii_whitespace()) {
        return Err(ctx.empty());
    }
    let mut c = Cursor::new(data, ctx);
    let head = c.rest_of_line();
    if !head.starts_with(b"# vtk DataFile") {
        return Err(ctx.syntax(Location::Line(1), "not a legacy VTK file (no '# vtk DataFile' header)"));
    }
    c.rest_of_line(); // title
    let mode = c.expect("ASCII or BINARY")?;
    let binary = match mode {
        b"ASCII" => false,
        b"BINARY" => true,
        _ => return Err(ctx.syntax(c.at(), format!("expected ASCII or BINARY, found {:?}", lossy(mode)))),
    };
    let mut r = Rd { c, binary };
    let mut raw = Raw::default();
    let mut poly = false;
    let mut cells: Vec<(i64, Vec<VertexId>, Location)> = Vec::new();
    let mut patch_vals: Option<Vec<f64>> = None;
    let mut in_cell_data = false;
    let mut pending_types: Option<Vec<f64>> = None;
    let mut conn_sets: Vec<(i64, Vec<f64>, Vec<f64>, Location)> = Vec::new(); // (fixed type or 0, offsets, conn)
    while let Some(kw) = r.c.token() {
        let at = r.c.at();
        match kw {
            b"DATASET" => match r.tok("dataset type")? {
                b"UNSTRUCTURED_GRID" => {}
                b"POLYDATA" => poly = true,
                t => return Err(ctx.unsupported(r.c.at(), format!("DATASET {}", lossy(t)))),
            },
            b"POINTS" => {
                let n = r.count()?;
                let ty = r.tok("point data type")?;
                let v = r.values(3 * n, ty)?;
                for p in v.chunks_exact(3) {
                    let p = [p[0], p[1], p[2]];
                    if !crate::lex::finite3(&p) {
                        return Err(ctx.nonfinite(at));
                    }
                    raw.mesh.points.push(p);
                }
            }
            b"CELLS" | b"POLYGONS" | b"VERTICES" | b"LINES" | b"TRIANGLE_STRIPS" => {
                let fixed = match kw {
                    b"CELLS" => 0,
                    b"POLYGONS" => 7,
                    b"VERTICES" => 1,
                    b"LINES" => 4,
                    _ => 6,
                };
                let n = r.count()?;
                let size = r.count()?;
                // version 5 layout: OFFSETS / CONNECTIVITY follow
                let save = (r.c.pos, r.c.line);
                if r.c.token() == Some(b"OFFSETS") {
                    let ty = r.tok("offset type")?;
                    let offs = r.values(n, ty)?;
                    r.c.keyword("CONNECTIVITY")?;
                    let ty = r.tok("connectivity type")?;
                    let conn = r.values(size, ty)?;
                    conn_sets.push((fixed, offs, conn, at));
                } else {
                    (r.c.pos, r.c.line) = save;
                    let v = r.values(size, b"int")?;
                    let mut offs = vec![0.0];
                    let mut conn = Vec::with_capacity(size);
                    let mut i = 0usize;
                    for _ in 0..n {
                        let k = *v.get(i).ok_or_else(|| ctx.syntax(at, "cell list shorter than announced"))?;
                        if k < 0.0 || i + 1 + k as usize > v.len() {
                            return Err(ctx.syntax(at, "bad cell list"));
                        }
                        conn.extend_from_slice(&v[i + 1..i + 1 + k as usize]);
                        offs.push(conn.len() as f64);
                        i += 1 + k as usize;
                    }
                    conn_sets.push((fixed, offs, conn, at));
                }
            }
            b"CELL_TYPES" => {
                let n = r.count()?;
                pending_types = Some(r.values(n, b"int")?);
            }
            b"CELL_DATA" => {
                r.count()?;
                in_cell_data = true;
            }
            b"POINT_DATA" => break,
            b"SCALARS" => {
                let name = r.tok("array name")?;
                let ty = r.tok("data type")?;
                let save = (r.c.pos, r.c.line);
                let mut ncomp = 1usize;
                match r.c.token() {
                    Some(b"LOOKUP_TABLE") => {
                        r.tok("table name")?;
                    }
                    Some(t) => {
                        ncomp = crate::lex::parse_i64(t)
                            .filter(|&x| (1..=4).contains(&x))
                            .ok_or_else(|| ctx.number(r.c.at(), t))? as usize;
                        r.c.keyword("LOOKUP_TABLE")?;
                        r.tok("table name")?;
                    }
                    None => (r.c.pos, r.c.line) = save,
                }
                let n = scalar_count(&conn_sets);
                let v = r.values(n * ncomp, ty)?;
                if in_cell_data && patch_vals.is_none() && PATCH_ARRAYS.iter().any(|p| p.as_bytes() == name) {
                    patch_vals = Some(v);
                }
            }
            b"FIELD" => {
                r.tok("field name")?;
                let k = r.count()?;
                for _ in 0..k {
                    let name = r.tok("array name")?;
                    let nc = r.count()?;
                    let nt = r.count()?;
                    let ty = r.tok("data type")?;
                    let total = nc
                        .checked_mul(nt)
                        .filter(|&t| t < MAX_COUNT)
                        .ok_or_else(|| ctx.syntax(r.c.at(), "field array too large"))?;
                    let v = r.values(total, ty)?;
                    if name == b"patch_names" {
                        let b: Vec<i64> = v.iter().map(|&x| x as i64).collect();
                        set_patch_names(&mut raw, &b);
                    } else if in_cell_data && patch_vals.is_none() && PATCH_ARRAYS.iter().any(|p| p.as_bytes() == name)
                    {
                        patch_vals = Some(v);
                    }
                }
            }
            b"METADATA" => {
                // skip to the blank line ending the block
                while let Some(l) = r.c.next_line() {
                    if l == b"INFORMATION 0" {
                        break;
                    }
                }
            }
            _ => return Err(ctx.syntax(at, format!("unexpected keyword {:?}", lossy(kw)))),
        }
    }
    let np = raw.mesh.points.len();
    let mut idx = 0usize;
    let _ = poly;
    for (fixed, offs, conn, at) in conn_sets {
        let ncell = offs.len().saturating_sub(1);
        let types: Vec<f64> = if fixed == 0 {
            let t = pending_types.take().ok_or_else(|| ctx.syntax(at, "CELLS without CELL_TYPES"))?;
            if t.len() != ncell {
                return Err(ctx.syntax(at, "CELL_TYPES count differs from CELLS"));
            }
            t
        } else {
            vec![fixed as f64; ncell]
        };
        for i in 0..ncell {
            let (s, e) = (offs[i], offs[i + 1]);
            if s < 0.0 || e < s || e as usize > conn.len() {
                return Err(ctx.syntax(at, format!("bad offsets for cell {i}")));
            }
            let mut vs = Vec::with_capacity((e - s) as usize);
            for &x in &conn[s as usize..e as usize] {
                if x < 0.0 || x as usize >= np {
                    return Err(ctx.missing(at, x as i64));
                }
                vs.push(VertexId(x as u32));
            }
            cells.push((types[i] as i64, vs, at));
        }
        idx += ncell;
    }
    let _ = idx;
    for (i, (ty, vs, at)) in cells.iter().enumerate() {
        let key = patch_vals.as_ref().and_then(|p| p.get(i)).copied().unwrap_or(0.0) as i64;
        add_vtk_cell(ctx, &mut raw, *ty, vs, key.max(0), *at)?;
    }
    Ok(raw.finish("patch_"))
}

fn scalar_count(sets: &[(i64, Vec<f64>, Vec<f64>, Location)]) -> usize {
    sets.iter().map(|s| s.1.len().saturating_sub(1)).sum()
}

/// Writes a legacy VTK (version 4.2) unstructured grid, BINARY when `opts.binary`.
pub fn write_vtk<W: Write>(w: &mut W, m: &VolumeMesh, opts: &WriteOptions) -> std::io::Result<()> {
    write_vtk_with_fields(w, m, opts, &[])
}

/// [`write_vtk`] with integer point fields (`POINT_DATA`, one value per point of `m`).
pub fn write_vtk_with_fields<W: Write>(
    w: &mut W,
    m: &VolumeMesh,
    opts: &WriteOptions,
    fields: &[PointField],
) -> std::io::Result<()> {
    let c = vtk_cells(m, opts.boundary_faces);
    let names = patch_name_bytes(m);
    let b = opts.binary;
    writeln!(
        w,
        "# vtk DataFile Version 4.2\nstrata mesh\n{}\nDATASET UNSTRUCTURED_GRID",
        if b { "BINARY" } else { "ASCII" }
    )?;
    if !names.is_empty() {
        writeln!(w, "FIELD FieldData 1\npatch_names 1 {} unsigned_char", names.len())?;
        if b {
            w.write_all(&names)?;
            writeln!(w)?;
        } else {
            let s: Vec<String> = names.iter().map(|x| x.to_string()).collect();
            writeln!(w, "{}", s.join(" "))?;
        }
    }
    writeln!(w, "POINTS {} double", m.points.len())?;
    let mut n = Num::new();
    if b {
        let mut buf = Vec::with_capacity(24 * m.points.len());
        for p in &m.points {
            for x in p {
                buf.extend_from_slice(&x.to_be_bytes());
            }
        }
        w.write_all(&buf)?;
        writeln!(w)?;
    } else {
        for p in &m.points {
            writeln!(w, "{} {} {}", n.f(p[0]), n.f(p[1]), n.f(p[2]))?;
        }
    }
    let ncells = c.types.len();
    writeln!(w, "CELLS {} {}", ncells, ncells + c.conn.len())?;
    let mut s = 0usize;
    let mut buf = Vec::new();
    for &o in &c.offsets {
        let row = &c.conn[s..o as usize];
        if b {
            buf.extend_from_slice(&(row.len() as i32).to_be_bytes());
            for &v in row {
                buf.extend_from_slice(&(v as i32).to_be_bytes());
            }
        } else {
            let r: Vec<String> = row.iter().map(|v| v.to_string()).collect();
            writeln!(w, "{} {}", row.len(), r.join(" "))?;
        }
        s = o as usize;
    }
    if b {
        w.write_all(&buf)?;
        writeln!(w)?;
    }
    writeln!(w, "CELL_TYPES {ncells}")?;
    let ints = |w: &mut W, vals: &mut dyn Iterator<Item = i32>| -> std::io::Result<()> {
        if b {
            let mut buf = Vec::new();
            for v in vals {
                buf.extend_from_slice(&v.to_be_bytes());
            }
            w.write_all(&buf)?;
        } else {
            for (i, v) in vals.enumerate() {
                write!(w, "{}{}", v, if i % 16 == 15 { "\n" } else { " " })?;
            }
        }
        writeln!(w)
    };
    ints(w, &mut c.types.iter().map(|&t| t as i32))?;
    writeln!(w, "CELL_DATA {ncells}\nSCALARS kind int 1\nLOOKUP_TABLE default")?;
    ints(w, &mut c.kind.iter().copied())?;
    writeln!(w, "SCALARS patch int 1\nLOOKUP_TABLE default")?;
    ints(w, &mut c.patch.iter().copied())?;
    if !fields.is_empty() {
        writeln!(w, "POINT_DATA {}", m.points.len())?;
        for f in fields {
            writeln!(w, "SCALARS {} int 1\nLOOKUP_TABLE default", f.name)?;
            ints(w, &mut f.values.iter().copied())?;
        }
    }
    Ok(())
}
