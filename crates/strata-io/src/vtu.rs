//! VTK XML unstructured grid (`.vtu`) and the cell classification shared with [`crate::vtk`].
//!
//! Reading: `UnstructuredGrid` (and `PolyData` polygons / strips), arrays in `ascii`, inline
//! `binary` (base64, header `UInt32` or `UInt64`, header and data encoded together or
//! separately) or `appended` raw, uncompressed or `vtkZLibDataCompressor` (ParaView's and
//! meshio's default). 3D cells become volume cells (VTK ordering →
//! ours through [`crate::ordering`]); triangles, quads, polygons (fan) and strips become
//! boundary faces whose patch is the cell-data array `patch` (or `CellEntityIds`,
//! `gmsh:physical`), named from the field-data array `patch_names` (UInt8, names each ended by
//! a 0 byte) when present.
//!
//! Writing: points (Float64), the volume cells (tets, pyramids, prisms, hexes in that order),
//! then optionally the boundary faces as triangles / quads; cell data `kind` (Int32: 0 tet,
//! 1 pyramid, 2 prism, 3 hex, 4 boundary triangle, 5 boundary quad) and `patch` (Int32, -1 for
//! volume cells); field data `patch_names`. Binary (the default) = one appended raw block
//! (`<AppendedData encoding="raw">`, `header_type="UInt64"`, one offset per `DataArray`), read by
//! ParaView / VTK and meshio; its chunks are encoded in parallel, the same bytes at any thread
//! count.

use std::io::Write;

use strata_mesh::{PatchId, VertexId, VolumeMesh};

use crate::chunks::write_rows;
use crate::common::Raw;
use crate::error::{Ctx, IoError, Location};
use crate::fmt::Num;
use crate::lex::{lossy, parse_f64, parse_i64, Bin};
use crate::ordering::{from_file, to_file, vtk_type, VTK_HEX, VTK_PYRAMID, VTK_TET, VTK_WEDGE};
use crate::PointField;
use crate::WriteOptions;
use strata_mesh::cell::CellKind;

/// Adds one VTK cell (type `ty`, file vertex list `v`) to `raw`; 2D cells get `key`.
pub(crate) fn add_vtk_cell(
    ctx: Ctx,
    raw: &mut Raw,
    ty: i64,
    v: &[VertexId],
    key: i64,
    at: Location,
) -> Result<(), IoError> {
    let need = |n: usize| -> Result<(), IoError> {
        if v.len() == n {
            Ok(())
        } else {
            Err(ctx.syntax(at, format!("VTK cell type {ty} with {} nodes (expected {n})", v.len())))
        }
    };
    let m = &mut raw.mesh;
    match ty {
        1..=4 => {}
        5 => {
            need(3)?;
            m.bnd_tris.push([v[0], v[1], v[2]]);
            raw.tri_key.push(key);
        }
        6 => {
            for k in 0..v.len().saturating_sub(2) {
                let t = if k % 2 == 0 { [v[k], v[k + 1], v[k + 2]] } else { [v[k + 1], v[k], v[k + 2]] };
                m.bnd_tris.push(t);
                raw.tri_key.push(key);
            }
        }
        7 => {
            for k in 1..v.len().saturating_sub(1) {
                m.bnd_tris.push([v[0], v[k], v[k + 1]]);
                raw.tri_key.push(key);
            }
        }
        9 => {
            need(4)?;
            m.bnd_quads.push([v[0], v[1], v[2], v[3]]);
            raw.quad_key.push(key);
        }
        10 => {
            need(4)?;
            m.tets.push(from_file(&[v[0], v[1], v[2], v[3]], &VTK_TET));
        }
        12 => {
            need(8)?;
            m.hexes.push(from_file(&[v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]], &VTK_HEX));
        }
        13 => {
            need(6)?;
            m.prisms.push(from_file(&[v[0], v[1], v[2], v[3], v[4], v[5]], &VTK_WEDGE));
        }
        14 => {
            need(5)?;
            m.pyramids.push(from_file(&[v[0], v[1], v[2], v[3], v[4]], &VTK_PYRAMID));
        }
        _ => return Err(ctx.unsupported(at, format!("VTK cell type {ty}"))),
    }
    Ok(())
}

/// Splits the `patch_names` bytes (names each ended by 0) into the raw mesh's names.
pub(crate) fn set_patch_names(raw: &mut Raw, bytes: &[i64]) {
    let mut cur = Vec::new();
    let mut k = 0i64;
    for &b in bytes {
        if b == 0 {
            raw.names.insert(k, String::from_utf8_lossy(&cur).into_owned());
            cur.clear();
            k += 1;
        } else {
            cur.push(b.clamp(0, 255) as u8);
        }
    }
}

/// Names of cell-data arrays taken as the patch of 2D cells, in order of preference.
pub(crate) const PATCH_ARRAYS: [&str; 3] = ["patch", "CellEntityIds", "gmsh:physical"];

// ------------------------------------------------------------------ reading

struct Tag<'a> {
    name: &'a [u8],
    attrs: Vec<(&'a [u8], &'a [u8])>,
    closing: bool,
    self_closing: bool,
    /// Byte after `>`.
    end: usize,
    start: usize,
}

impl<'a> Tag<'a> {
    fn attr(&self, k: &str) -> Option<&'a [u8]> {
        self.attrs.iter().find(|(n, _)| *n == k.as_bytes()).map(|(_, v)| *v)
    }
}

/// The next tag at or after `pos` (skips `<?..?>` and comments); `None` at the end.
fn next_tag(d: &[u8], mut pos: usize) -> Option<Tag<'_>> {
    loop {
        let lt = pos + d.get(pos..)?.iter().position(|&c| c == b'<')?;
        if d[lt..].starts_with(b"<!--") {
            let e = d[lt..].windows(3).position(|w| w == b"-->")?;
            pos = lt + e + 3;
            continue;
        }
        if d[lt..].starts_with(b"<?") || d[lt..].starts_with(b"<!") {
            pos = lt + d[lt..].iter().position(|&c| c == b'>')? + 1;
            continue;
        }
        let gt = lt + d[lt..].iter().position(|&c| c == b'>')?;
        let mut body = &d[lt + 1..gt];
        let closing = body.first() == Some(&b'/');
        if closing {
            body = &body[1..];
        }
        let self_closing = body.last() == Some(&b'/');
        if self_closing {
            body = &body[..body.len() - 1];
        }
        let ne = body.iter().position(|c| c.is_ascii_whitespace()).unwrap_or(body.len());
        let name = &body[..ne];
        let mut attrs = Vec::new();
        let mut rest = &body[ne..];
        while let Some(eq) = rest.iter().position(|&c| c == b'=') {
            let key = crate::lex::trim(&rest[..eq]);
            let after = &rest[eq + 1..];
            let q0 = after.iter().position(|&c| c == b'"' || c == b'\'')?;
            let qc = after[q0];
            let q1 = q0 + 1 + after[q0 + 1..].iter().position(|&c| c == qc)?;
            attrs.push((key, &after[q0 + 1..q1]));
            rest = &after[q1 + 1..];
        }
        return Some(Tag { name, attrs, closing, self_closing, end: gt + 1, start: lt });
    }
}

struct ArrayRef<'a> {
    section: Vec<u8>,
    name: Vec<u8>,
    ty: Vec<u8>,
    format: Vec<u8>,
    offset: usize,
    text: &'a [u8],
    at: Location,
}

fn line_of(d: &[u8], pos: usize) -> Location {
    Location::Line(1 + d[..pos.min(d.len())].iter().filter(|&&c| c == b'\n').count())
}

fn b64_val(c: u8) -> Option<u32> {
    Some(match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => return None,
    } as u32)
}

/// Decodes base64, tolerating padding between separately encoded chunks and white space.
pub(crate) fn b64_decode(s: &[u8]) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(s.len() * 3 / 4);
    let mut q = [0u8; 4];
    let mut n = 0;
    for &c in s {
        if c.is_ascii_whitespace() {
            continue;
        }
        q[n] = c;
        n += 1;
        if n == 4 {
            let pad = q.iter().filter(|&&c| c == b'=').count();
            if pad > 2 || q[..4 - pad].contains(&b'=') {
                return None;
            }
            let mut v = 0u32;
            for &c in &q[..4 - pad] {
                v = (v << 6) | b64_val(c)?;
            }
            v <<= 6 * pad as u32;
            let bytes = [(v >> 16) as u8, (v >> 8) as u8, v as u8];
            out.extend_from_slice(&bytes[..3 - pad]);
            n = 0;
        }
    }
    if n != 0 {
        return None;
    }
    Some(out)
}

#[cfg(test)]
fn b64_encode(data: &[u8], out: &mut Vec<u8>) {
    const T: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for ch in data.chunks(3) {
        let b = [ch[0], *ch.get(1).unwrap_or(&0), *ch.get(2).unwrap_or(&0)];
        let v = ((b[0] as u32) << 16) | ((b[1] as u32) << 8) | b[2] as u32;
        for k in 0..4 {
            if k <= ch.len() {
                out.push(T[((v >> (18 - 6 * k)) & 63) as usize]);
            } else {
                out.push(b'=');
            }
        }
    }
}

fn type_size(ty: &[u8]) -> Option<usize> {
    Some(match ty {
        b"Int8" | b"UInt8" => 1,
        b"Int16" | b"UInt16" => 2,
        b"Int32" | b"UInt32" | b"Float32" => 4,
        b"Int64" | b"UInt64" | b"Float64" => 8,
        _ => return None,
    })
}

/// Decodes `n` little/big-endian values of a VTK type as f64.
fn decode_bin(bin: Bin, ty: &[u8], b: &[u8], i: usize) -> Option<f64> {
    let o = i * type_size(ty)?;
    Some(match ty {
        b"Int8" => *b.get(o)? as i8 as f64,
        b"UInt8" => *b.get(o)? as f64,
        b"Int16" => bin.u16(b, o)? as i16 as f64,
        b"UInt16" => bin.u16(b, o)? as f64,
        b"Int32" => bin.i32(b, o)? as f64,
        b"UInt32" => bin.u32(b, o)? as f64,
        b"Int64" => bin.i64(b, o)? as f64,
        b"UInt64" => bin.u64(b, o)? as f64,
        b"Float32" => bin.f32(b, o)? as f64,
        b"Float64" => bin.f64(b, o)?,
        _ => return None,
    })
}

struct Vtu<'a> {
    ctx: Ctx<'a>,
    bin: Bin,
    /// `compressor="vtkZLibDataCompressor"`.
    zlib: bool,
    header64: bool,
    appended: Option<&'a [u8]>,
}

impl<'a> Vtu<'a> {
    /// The values of an array as f64 (integers up to 2^53 are exact).
    fn values(&self, a: &ArrayRef) -> Result<Vec<f64>, IoError> {
        let ctx = self.ctx;
        let ty = a.ty.as_slice();
        let size = type_size(ty).ok_or_else(|| ctx.unsupported(a.at, format!("DataArray type {:?}", lossy(ty))))?;
        let hs = if self.header64 { 8 } else { 4 };
        let decode = |body: &[u8]| -> Result<Vec<f64>, IoError> {
            if !body.len().is_multiple_of(size) {
                return Err(ctx.syntax(
                    a.at,
                    format!("array {:?}: {} bytes is not a whole number of values", lossy(&a.name), body.len()),
                ));
            }
            (0..body.len() / size)
                .map(|i| decode_bin(self.bin, ty, body, i).ok_or_else(|| ctx.truncated(a.at, "value")))
                .collect()
        };
        let hdr = |bytes: &[u8], i: usize| -> Result<usize, IoError> {
            let v =
                if self.header64 { self.bin.u64(bytes, hs * i) } else { self.bin.u32(bytes, hs * i).map(|x| x as u64) };
            let v = v.ok_or_else(|| ctx.truncated(a.at, "binary array header"))?;
            usize::try_from(v).map_err(|_| ctx.syntax(a.at, "binary array header too large"))
        };
        let block = |bytes: &[u8]| -> Result<Vec<f64>, IoError> {
            if !self.zlib {
                let len = hdr(bytes, 0)?;
                if bytes.len().saturating_sub(hs) < len {
                    return Err(ctx.truncated(a.at, format!("binary array {:?}", lossy(&a.name))));
                }
                return decode(&bytes[hs..hs + len]);
            }
            // vtkZLibDataCompressor: [nblocks, block size, last block size, compressed sizes...]
            let nb = hdr(bytes, 0)?;
            if nb > bytes.len() / hs {
                return Err(ctx.truncated(a.at, "compressed array header"));
            }
            let (bs, last) = (hdr(bytes, 1)?, hdr(bytes, 2)?);
            let mut pos = hs * (3 + nb);
            let mut body = Vec::new();
            for k in 0..nb {
                let cs = hdr(bytes, 3 + k)?;
                let chunk =
                    bytes.get(pos..pos.saturating_add(cs)).ok_or_else(|| ctx.truncated(a.at, "compressed block"))?;
                let want = if k + 1 == nb && last != 0 { last } else { bs };
                let out = miniz_oxide::inflate::decompress_to_vec_zlib_with_limit(chunk, want)
                    .map_err(|_| ctx.syntax(a.at, format!("array {:?}: bad zlib block {k}", lossy(&a.name))))?;
                body.extend_from_slice(&out);
                pos += cs;
            }
            decode(&body)
        };
        match a.format.as_slice() {
            b"ascii" => a
                .text
                .split(|c| c.is_ascii_whitespace())
                .filter(|t| !t.is_empty())
                .map(|t| parse_f64(t).ok_or_else(|| ctx.number(a.at, t)))
                .collect(),
            b"binary" => {
                let bytes = b64_decode(a.text).ok_or_else(|| ctx.syntax(a.at, "bad base64"))?;
                block(&bytes)
            }
            b"appended" => {
                let app = self.appended.ok_or_else(|| ctx.syntax(a.at, "appended array without <AppendedData>"))?;
                let s = app.get(a.offset..).ok_or_else(|| ctx.truncated(a.at, "appended offset past the end"))?;
                block(s)
            }
            f => Err(ctx.unsupported(a.at, format!("DataArray format {:?}", lossy(f)))),
        }
    }
}

/// Reads a VTU (or PolyData `.vtp`-style content) from memory.
pub fn read_vtu_from_bytes(name: &str, data: &[u8]) -> Result<VolumeMesh, IoError> {
    let ctx = Ctx::new(name);
    if data.iter().all(|c| c.is_ascii_whitespace()) {
        return Err(ctx.empty());
    }
    let mut v = Vtu { ctx, zlib: false, bin: Bin { big_endian: false }, header64: false, appended: None };
    let mut arrays: Vec<ArrayRef> = Vec::new();
    let mut stack: Vec<Vec<u8>> = Vec::new();
    let mut pos = 0;
    let mut seen_root = false;
    let mut poly = false;
    let mut counts = [0usize; 4]; // verts, lines, strips, polys (PolyData)
    while let Some(t) = next_tag(data, pos) {
        pos = t.end;
        let at = line_of(data, t.start);
        if t.closing {
            stack.pop();
            continue;
        }
        match t.name {
            b"VTKFile" => {
                seen_root = true;
                match t.attr("type") {
                    Some(b"UnstructuredGrid") => {}
                    Some(b"PolyData") => poly = true,
                    other => return Err(ctx.unsupported(at, format!("VTKFile type {:?}", lossy(other.unwrap_or(b""))))),
                }
                match t.attr("compressor") {
                    None | Some(b"") => {}
                    Some(b"vtkZLibDataCompressor") => v.zlib = true,
                    Some(c) => return Err(ctx.unsupported(at, format!("compressor {:?}", lossy(c)))),
                }
                v.bin = Bin { big_endian: t.attr("byte_order") == Some(b"BigEndian") };
                v.header64 = t.attr("header_type") == Some(b"UInt64");
            }
            b"Piece" => {
                for (k, key) in ["NumberOfVerts", "NumberOfLines", "NumberOfStrips", "NumberOfPolys"].iter().enumerate()
                {
                    counts[k] = t.attr(key).and_then(parse_i64).unwrap_or(0).max(0) as usize;
                }
            }
            b"AppendedData" => {
                if t.attr("encoding") != Some(b"raw") {
                    return Err(ctx.unsupported(at, "appended data not raw"));
                }
                let us = data[t.end..]
                    .iter()
                    .position(|&c| c == b'_')
                    .ok_or_else(|| ctx.syntax(at, "AppendedData without '_'"))?;
                v.appended = Some(&data[t.end + us + 1..]);
                break;
            }
            b"DataArray" | b"Array" => {
                let text_end = if t.self_closing {
                    t.end
                } else {
                    t.end + data[t.end..].iter().position(|&c| c == b'<').unwrap_or(data.len() - t.end)
                };
                arrays.push(ArrayRef {
                    section: stack.last().cloned().unwrap_or_default(),
                    name: t.attr("Name").unwrap_or(b"").to_vec(),
                    ty: t.attr("type").unwrap_or(b"").to_vec(),
                    format: t.attr("format").unwrap_or(b"ascii").to_vec(),
                    offset: t.attr("offset").and_then(parse_i64).unwrap_or(0).max(0) as usize,
                    text: &data[t.end..text_end],
                    at,
                });
            }
            _ => {}
        }
        if !t.self_closing {
            stack.push(t.name.to_vec());
        }
    }
    if !seen_root {
        return Err(ctx.syntax(Location::Line(1), "not a VTK XML file (no <VTKFile>)"));
    }
    let find = |sec: &str, name: &str| {
        arrays.iter().find(|a| a.section == sec.as_bytes() && (name.is_empty() || a.name == name.as_bytes()))
    };
    let mut raw = Raw::default();
    let pts_arr = find("Points", "").ok_or_else(|| ctx.syntax(Location::File, "no <Points> array"))?;
    let pts = v.values(pts_arr)?;
    if pts.len() % 3 != 0 {
        return Err(ctx.syntax(pts_arr.at, "points array length not a multiple of 3"));
    }
    for p in pts.chunks_exact(3) {
        let p = [p[0], p[1], p[2]];
        if !crate::lex::finite3(&p) {
            return Err(ctx.nonfinite(pts_arr.at));
        }
        raw.mesh.points.push(p);
    }
    let np = raw.mesh.points.len();
    // patch data and names
    let patch = PATCH_ARRAYS.iter().find_map(|n| find("CellData", n));
    let patch_vals = match patch {
        Some(a) => Some(v.values(a)?),
        None => None,
    };
    if let Some(a) = find("FieldData", "patch_names") {
        let bytes: Vec<i64> = v.values(a)?.into_iter().map(|x| x as i64).collect();
        set_patch_names(&mut raw, &bytes);
    }
    let mut scratch: Vec<VertexId> = Vec::with_capacity(8);
    let mut cell_index = 0usize;
    let sections: Vec<(&str, i64)> =
        if poly { vec![("Verts", 1), ("Lines", 4), ("Polys", 7), ("Strips", 6)] } else { vec![("Cells", 0)] };
    for (sec, fixed_type) in sections {
        let Some(conn_a) = find(sec, "connectivity") else {
            if poly {
                let k = match sec {
                    "Verts" => 0,
                    "Lines" => 1,
                    "Strips" => 2,
                    _ => 3,
                };
                cell_index += counts[k];
            }
            continue;
        };
        let off_a = find(sec, "offsets").ok_or_else(|| ctx.syntax(conn_a.at, format!("{sec} without offsets")))?;
        let conn = v.values(conn_a)?;
        let offs = v.values(off_a)?;
        let types = if fixed_type == 0 {
            let ta = find(sec, "types").ok_or_else(|| ctx.syntax(conn_a.at, "Cells without types"))?;
            v.values(ta)?
        } else {
            vec![fixed_type as f64; offs.len()]
        };
        if types.len() != offs.len() {
            return Err(ctx.syntax(off_a.at, "offsets and types differ in length"));
        }
        let mut start = 0usize;
        for (i, (&o, &ty)) in offs.iter().zip(&types).enumerate() {
            let end = o as usize;
            if o < 0.0 || end < start || end > conn.len() {
                return Err(ctx.syntax(off_a.at, format!("bad offset {o} for cell {i}")));
            }
            scratch.clear();
            for &x in &conn[start..end] {
                if x < 0.0 || x as usize >= np {
                    return Err(ctx.missing(conn_a.at, x as i64));
                }
                scratch.push(VertexId(x as u32));
            }
            let key = patch_vals.as_ref().and_then(|p| p.get(cell_index + i)).copied().unwrap_or(0.0) as i64;
            add_vtk_cell(ctx, &mut raw, ty as i64, &scratch, key.max(0), conn_a.at)?;
            start = end;
        }
        cell_index += offs.len();
    }
    Ok(raw.finish("patch_"))
}

// ------------------------------------------------------------------ writing

/// The cells of a mesh in VTK form: (type, kind code, patch, vertex list in VTK order).
pub(crate) struct VtkCells {
    pub types: Vec<u8>,
    pub kind: Vec<i32>,
    pub patch: Vec<i32>,
    pub conn: Vec<u32>,
    pub offsets: Vec<u64>,
}

pub(crate) fn vtk_cells(m: &VolumeMesh, boundary: bool) -> VtkCells {
    let mut c =
        VtkCells { types: Vec::new(), kind: Vec::new(), patch: Vec::new(), conn: Vec::new(), offsets: Vec::new() };
    let n = m.num_cells() + if boundary { m.num_boundary_faces() } else { 0 };
    c.types.reserve(n);
    c.offsets.reserve(n);
    c.conn.reserve(4 * n);
    fn add<const N: usize>(c: &mut VtkCells, cells: &[[VertexId; N]], perm: &[usize; N], ty: u8, kind: i32) {
        for x in cells {
            c.conn.extend(to_file(x, perm).iter().map(|v| v.0));
            c.offsets.push(c.conn.len() as u64);
            c.types.push(ty);
            c.kind.push(kind);
            c.patch.push(-1);
        }
    }
    add(&mut c, &m.tets, &VTK_TET, vtk_type(CellKind::Tet), 0);
    add(&mut c, &m.pyramids, &VTK_PYRAMID, vtk_type(CellKind::Pyramid), 1);
    add(&mut c, &m.prisms, &VTK_WEDGE, vtk_type(CellKind::Prism), 2);
    add(&mut c, &m.hexes, &VTK_HEX, vtk_type(CellKind::Hex), 3);
    if boundary {
        let s = c.patch.len();
        add(&mut c, &m.bnd_tris, &[0, 1, 2], 5, 4);
        add(&mut c, &m.bnd_quads, &[0, 1, 2, 3], 9, 5);
        for (slot, p) in c.patch[s..].iter_mut().zip(m.bnd_tri_patch.iter().chain(&m.bnd_quad_patch)) {
            *slot = p.0 as i32;
        }
    }
    c
}

/// Patch names as bytes, each ended by 0.
pub(crate) fn patch_name_bytes(m: &VolumeMesh) -> Vec<u8> {
    let mut b = Vec::new();
    for p in &m.patches {
        b.extend(p.name.bytes().filter(|&c| c != 0));
        b.push(0);
    }
    b
}

/// Writes a VTU: appended raw binary when `opts.binary`, ASCII otherwise.
pub fn write_vtu<W: Write>(w: &mut W, m: &VolumeMesh, opts: &WriteOptions) -> std::io::Result<()> {
    write_vtu_with_fields(w, m, opts, &[])
}

/// [`write_vtu`] with integer point fields (`PointData`, one value per point of `m`).
pub fn write_vtu_with_fields<W: Write>(
    w: &mut W,
    m: &VolumeMesh,
    opts: &WriteOptions,
    fields: &[PointField],
) -> std::io::Result<()> {
    let blocks = cell_blocks(m, opts.boundary_faces);
    let ncells: usize = blocks.iter().map(|b| b.n).sum();
    write_head(w, m, ncells)?;
    if opts.binary {
        write_appended_xml(w, m, &blocks, fields)?;
        write_appended_data(w, m, &blocks, fields)
    } else {
        write_ascii_body(w, m, opts, fields)
    }
}

/// The XML declaration, `<VTKFile>`, the field data `patch_names` and `<Piece>`.
fn write_head<W: Write>(w: &mut W, m: &VolumeMesh, ncells: usize) -> std::io::Result<()> {
    let names = patch_name_bytes(m);
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(
        w,
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
    )?;
    writeln!(w, "<UnstructuredGrid>")?;
    if !names.is_empty() {
        writeln!(
            w,
            "<FieldData>\n<DataArray type=\"UInt8\" Name=\"patch_names\" NumberOfTuples=\"{}\" format=\"ascii\">",
            names.len()
        )?;
        let s: Vec<String> = names.iter().map(|b| b.to_string()).collect();
        writeln!(w, "{}\n</DataArray>\n</FieldData>", s.join(" "))?;
    }
    writeln!(w, "<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">", m.points.len(), ncells)
}

/// One run of cells of one kind in the written order: count, vertices per cell, VTK type,
/// `kind` code, and the patch of each (boundary faces) or none (volume cells, patch -1).
struct CellBlock<'a> {
    n: usize,
    nv: usize,
    ty: u8,
    kind: i32,
    patch: Option<&'a [PatchId]>,
}

/// The blocks in the written order: tets, pyramids, prisms, hexes, then (with `boundary`) the
/// boundary triangles and quads. The same order as [`vtk_cells`].
fn cell_blocks(m: &VolumeMesh, boundary: bool) -> Vec<CellBlock<'_>> {
    let cell = |n: usize, nv: usize, k: CellKind, kind: i32| CellBlock { n, nv, ty: vtk_type(k), kind, patch: None };
    let mut b = vec![
        cell(m.tets.len(), 4, CellKind::Tet, 0),
        cell(m.pyramids.len(), 5, CellKind::Pyramid, 1),
        cell(m.prisms.len(), 6, CellKind::Prism, 2),
        cell(m.hexes.len(), 8, CellKind::Hex, 3),
    ];
    if boundary {
        b.push(CellBlock { n: m.bnd_tris.len(), nv: 3, ty: 5, kind: 4, patch: Some(&m.bnd_tri_patch) });
        b.push(CellBlock { n: m.bnd_quads.len(), nv: 4, ty: 9, kind: 5, patch: Some(&m.bnd_quad_patch) });
    }
    b
}

/// Byte sizes of the appended arrays in the written order: points, connectivity, offsets,
/// types, kind, patch, then one per point field.
fn appended_sizes(m: &VolumeMesh, blocks: &[CellBlock], fields: &[PointField]) -> Vec<usize> {
    let ncells: usize = blocks.iter().map(|b| b.n).sum();
    let nconn: usize = blocks.iter().map(|b| b.n * b.nv).sum();
    let mut sizes = vec![24 * m.points.len(), 8 * nconn, 8 * ncells, ncells, 4 * ncells, 4 * ncells];
    sizes.extend(fields.iter().map(|_| 4 * m.points.len()));
    sizes
}

/// The `DataArray` elements pointing into the appended block. Each array there is a UInt64
/// byte count followed by the raw little-endian values (VTK XML format, `header_type="UInt64"`),
/// so an array's offset is the previous one's plus 8 plus its size.
fn write_appended_xml<W: Write>(
    w: &mut W,
    m: &VolumeMesh,
    blocks: &[CellBlock],
    fields: &[PointField],
) -> std::io::Result<()> {
    let sizes = appended_sizes(m, blocks, fields);
    let mut off = vec![0usize; sizes.len()];
    for i in 1..sizes.len() {
        off[i] = off[i - 1] + 8 + sizes[i - 1];
    }
    let da = |ty: &str, name: &str, nc: usize, o: usize| {
        let ncs = if nc > 1 { format!(" NumberOfComponents=\"{nc}\"") } else { String::new() };
        format!("<DataArray type=\"{ty}\" Name=\"{name}\"{ncs} format=\"appended\" offset=\"{o}\"/>")
    };
    writeln!(w, "<Points>\n{}\n</Points>", da("Float64", "Points", 3, off[0]))?;
    writeln!(
        w,
        "<Cells>\n{}\n{}\n{}\n</Cells>",
        da("Int64", "connectivity", 1, off[1]),
        da("Int64", "offsets", 1, off[2]),
        da("UInt8", "types", 1, off[3])
    )?;
    writeln!(w, "<CellData>\n{}\n{}\n</CellData>", da("Int32", "kind", 1, off[4]), da("Int32", "patch", 1, off[5]))?;
    if !fields.is_empty() {
        writeln!(w, "<PointData>")?;
        for (k, f) in fields.iter().enumerate() {
            writeln!(w, "{}", da("Int32", f.name, 1, off[6 + k]))?;
        }
        writeln!(w, "</PointData>")?;
    }
    writeln!(w, "</Piece>\n</UnstructuredGrid>\n<AppendedData encoding=\"raw\">")
}

/// The appended block (`_`, then each array as its UInt64 byte count and its values), encoded
/// chunk by chunk in parallel straight from the mesh arrays ([`crate::chunks`]).
fn write_appended_data<W: Write>(
    w: &mut W,
    m: &VolumeMesh,
    blocks: &[CellBlock],
    fields: &[PointField],
) -> std::io::Result<()> {
    let sizes = appended_sizes(m, blocks, fields);
    let mut size = sizes.iter().map(|&s| (s as u64).to_le_bytes());
    let mut header = |w: &mut W| w.write_all(&size.next().unwrap_or_default());
    w.write_all(b"_")?;
    header(w)?;
    write_rows(w, m.points.len(), |b, i| {
        m.points[i].iter().for_each(|x| b.extend_from_slice(&x.to_le_bytes()));
        Ok(())
    })?;
    header(w)?;
    write_connectivity(w, &m.tets, &VTK_TET)?;
    write_connectivity(w, &m.pyramids, &VTK_PYRAMID)?;
    write_connectivity(w, &m.prisms, &VTK_WEDGE)?;
    write_connectivity(w, &m.hexes, &VTK_HEX)?;
    if blocks.len() > 4 {
        write_connectivity(w, &m.bnd_tris, &[0, 1, 2])?;
        write_connectivity(w, &m.bnd_quads, &[0, 1, 2, 3])?;
    }
    header(w)?;
    let mut end = 0i64;
    for blk in blocks {
        let (start, nv) = (end, blk.nv as i64);
        write_rows(w, blk.n, |b, i| {
            b.extend_from_slice(&(start + (i as i64 + 1) * nv).to_le_bytes());
            Ok(())
        })?;
        end += blk.n as i64 * nv;
    }
    header(w)?;
    for blk in blocks {
        write_rows(w, blk.n, |b, _| {
            b.push(blk.ty);
            Ok(())
        })?;
    }
    header(w)?;
    for blk in blocks {
        write_rows(w, blk.n, |b, _| {
            b.extend_from_slice(&blk.kind.to_le_bytes());
            Ok(())
        })?;
    }
    header(w)?;
    for blk in blocks {
        write_rows(w, blk.n, |b, i| {
            let p = blk.patch.map_or(-1, |p| p[i].0 as i32);
            b.extend_from_slice(&p.to_le_bytes());
            Ok(())
        })?;
    }
    for f in fields {
        header(w)?;
        write_rows(w, f.values.len(), |b, i| {
            b.extend_from_slice(&f.values[i].to_le_bytes());
            Ok(())
        })?;
    }
    writeln!(w, "\n</AppendedData>\n</VTKFile>")
}

/// The connectivity of one kind of cell as Int64 values, in the VTK vertex order `perm`.
fn write_connectivity<W: Write, const N: usize>(
    w: &mut W,
    cells: &[[VertexId; N]],
    perm: &[usize; N],
) -> std::io::Result<()> {
    write_rows(w, cells.len(), |b, i| {
        to_file(&cells[i], perm).iter().for_each(|v| b.extend_from_slice(&(v.0 as i64).to_le_bytes()));
        Ok(())
    })
}

/// Points, cells, cell data and point data as ASCII `DataArray`s, then the closing tags.
fn write_ascii_body<W: Write>(
    w: &mut W,
    m: &VolumeMesh,
    opts: &WriteOptions,
    fields: &[PointField],
) -> std::io::Result<()> {
    let c = vtk_cells(m, opts.boundary_faces);
    let mut n = Num::new();
    writeln!(w, "<Points>\n<DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"ascii\">")?;
    for p in &m.points {
        writeln!(w, "{} {} {}", n.f(p[0]), n.f(p[1]), n.f(p[2]))?;
    }
    writeln!(w, "</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">")?;
    let mut s = 0usize;
    for &o in &c.offsets {
        let row: Vec<String> = c.conn[s..o as usize].iter().map(|v| v.to_string()).collect();
        writeln!(w, "{}", row.join(" "))?;
        s = o as usize;
    }
    writeln!(w, "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">")?;
    ascii_list(w, c.offsets.iter())?;
    writeln!(w, "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">")?;
    ascii_list(w, c.types.iter())?;
    writeln!(w, "</DataArray>\n</Cells>\n<CellData>\n<DataArray type=\"Int32\" Name=\"kind\" format=\"ascii\">")?;
    ascii_list(w, c.kind.iter())?;
    writeln!(w, "</DataArray>\n<DataArray type=\"Int32\" Name=\"patch\" format=\"ascii\">")?;
    ascii_list(w, c.patch.iter())?;
    writeln!(w, "</DataArray>\n</CellData>")?;
    if !fields.is_empty() {
        writeln!(w, "<PointData>")?;
        for f in fields {
            writeln!(w, "<DataArray type=\"Int32\" Name=\"{}\" format=\"ascii\">", f.name)?;
            ascii_list(w, f.values.iter())?;
            writeln!(w, "</DataArray>")?;
        }
        writeln!(w, "</PointData>")?;
    }
    writeln!(w, "</Piece>\n</UnstructuredGrid>\n</VTKFile>")
}

fn ascii_list<W: Write, T: std::fmt::Display>(w: &mut W, it: impl Iterator<Item = T>) -> std::io::Result<()> {
    for (i, x) in it.enumerate() {
        if i % 16 == 15 {
            writeln!(w, "{x}")?;
        } else {
            write!(w, "{x} ")?;
        }
    }
    writeln!(w)
}

/// Writes a point set as an ASCII VTU: one `VTK_VERTEX` cell per point and one `Float64`
/// point-data array per field (each as long as `points`; a shorter one is refused by the
/// caller). For marking nodes (e.g. where boundary layers stopped) in ParaView.
pub fn write_points_vtu<W: Write>(w: &mut W, points: &[[f64; 3]], fields: &[(&str, Vec<f64>)]) -> std::io::Result<()> {
    let n = points.len();
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(
        w,
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
    )?;
    writeln!(w, "<UnstructuredGrid>\n<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">")?;
    writeln!(w, "<PointData>")?;
    for (name, v) in fields {
        writeln!(w, "<DataArray type=\"Float64\" Name=\"{name}\" format=\"ascii\">")?;
        ascii_list(w, v.iter())?;
        writeln!(w, "</DataArray>")?;
    }
    writeln!(w, "</PointData>\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">")?;
    ascii_list(w, points.iter().flatten())?;
    writeln!(w, "</DataArray>\n</Points>\n<Cells>")?;
    writeln!(w, "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">")?;
    ascii_list(w, 0..n)?;
    writeln!(w, "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">")?;
    ascii_list(w, 1..=n)?;
    writeln!(w, "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">")?;
    ascii_list(w, std::iter::repeat_n(1u8, n))?;
    writeln!(w, "</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>")
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn base64_round_trip_and_split_chunks() {
        let data: Vec<u8> = (0..=255u8).collect();
        for n in [0, 1, 2, 3, 4, 5, 100, 256] {
            let mut e = Vec::new();
            b64_encode(&data[..n], &mut e);
            assert_eq!(b64_decode(&e).unwrap(), &data[..n]);
        }
        let (mut a, mut b) = (Vec::new(), Vec::new());
        b64_encode(&data[..4], &mut a);
        b64_encode(&data[4..11], &mut b);
        a.extend_from_slice(&b);
        assert_eq!(b64_decode(&a).unwrap(), &data[..11]);
    }
}
