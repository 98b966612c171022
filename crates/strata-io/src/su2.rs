//! SU2 native mesh (`.su2`), 3D.
//!
//! Elements use VTK type ids and VTK node ordering ([`crate::ordering::SU2_PRISM`] etc.);
//! indices are 0-based. One `MARKER_TAG` per patch lists that patch's boundary triangles (5)
//! and quads (9) in their stored orientation, normal into the domain (SU2 itself orients
//! boundary normals from the adjacent element, so either orientation is accepted). Reading
//! gives patches in marker order; faces come grouped by marker. The patch kinds go into `%`
//! comment lines at the top as SU2 configuration markers (`% MARKER_SYM= ( symmetry )`).

use std::io::Write;

use strata_mesh::{PatchId, VertexId, VolumeMesh};

use crate::chunks::write_rows;
use crate::error::{Ctx, IoError, Location};
use crate::fmt::{push_point, push_spaced, push_u64};
use crate::lex::{lossy, parse_f64, parse_i64, Cursor};
use crate::ordering::{from_file, to_file, vtk_type, SU2_HEX, SU2_PRISM, SU2_PYRAMID, SU2_TET};
use strata_mesh::cell::CellKind;

const MAX_COUNT: usize = 1 << 31;

/// Splits `KEY= value` (also `KEY=value`); `None` when the line has no `=`.
fn key_value(line: &[u8]) -> Option<(&[u8], &[u8])> {
    let i = line.iter().position(|&b| b == b'=')?;
    Some((crate::lex::trim(&line[..i]), crate::lex::trim(&line[i + 1..])))
}

fn strip_comment(line: &[u8]) -> &[u8] {
    match line.iter().position(|&b| b == b'%') {
        Some(i) => crate::lex::trim(&line[..i]),
        None => line,
    }
}

struct Lines<'a> {
    c: Cursor<'a>,
}

impl<'a> Lines<'a> {
    fn next(&mut self) -> Option<(&'a [u8], Location)> {
        loop {
            let l = self.c.next_line()?;
            let at = Location::Line(self.c.tok_line);
            let l = strip_comment(l);
            if !l.is_empty() {
                return Some((l, at));
            }
        }
    }
    fn need(&mut self, what: &str) -> Result<(&'a [u8], Location), IoError> {
        let line = self.c.line;
        self.next()
            .ok_or_else(|| self.c.ctx.syntax(Location::Line(line), format!("unexpected end of file, expected {what}")))
    }
}

fn ints(ctx: Ctx, line: &[u8], at: Location, out: &mut Vec<i64>) -> Result<(), IoError> {
    out.clear();
    for t in line.split(|b| b.is_ascii_whitespace()).filter(|t| !t.is_empty()) {
        out.push(parse_i64(t).ok_or_else(|| ctx.number(at, t))?);
    }
    Ok(())
}

fn count(ctx: Ctx, v: &[u8], at: Location) -> Result<usize, IoError> {
    let first = v.split(|b| b.is_ascii_whitespace()).next().unwrap_or(v);
    match parse_i64(first) {
        Some(n) if n >= 0 && (n as usize) < MAX_COUNT => Ok(n as usize),
        _ => Err(ctx.number(at, v)),
    }
}

/// Reads an SU2 mesh from memory.
pub fn read_su2_from_bytes(name: &str, data: &[u8]) -> Result<VolumeMesh, IoError> {
    let ctx = Ctx::new(name);
    if data.iter().all(|c| c.is_ascii_whitespace()) {
        return Err(ctx.empty());
    }
    let mut l = Lines { c: Cursor::new(data, ctx) };
    let mut m = VolumeMesh::default();
    let mut buf: Vec<i64> = Vec::with_capacity(10);
    let mut max_ref: (i64, Location) = (-1, Location::File);
    let check = |v: i64, at: Location, max_ref: &mut (i64, Location)| -> Result<VertexId, IoError> {
        if v < 0 || v > u32::MAX as i64 - 1 {
            return Err(ctx.missing(at, v));
        }
        if v > max_ref.0 {
            *max_ref = (v, at);
        }
        Ok(VertexId(v as u32))
    };
    let mut npoin: Option<usize> = None;
    while let Some((line, at)) = l.next() {
        let Some((key, val)) = key_value(line) else {
            return Err(ctx.syntax(at, format!("expected KEYWORD= value, found {:?}", lossy(line))));
        };
        match key {
            b"NDIME" if count(ctx, val, at)? != 3 => return Err(ctx.unsupported(at, "NDIME other than 3")),
            b"NELEM" => {
                let n = count(ctx, val, at)?;
                for _ in 0..n {
                    let (el, at) = l.need("an element")?;
                    ints(ctx, el, at, &mut buf)?;
                    let nn = match buf.first() {
                        Some(10) => 4,
                        Some(14) => 5,
                        Some(13) => 6,
                        Some(12) => 8,
                        Some(&t) => return Err(ctx.unsupported(at, format!("SU2 volume element type {t}"))),
                        None => 0,
                    };
                    if buf.len() < nn + 1 {
                        return Err(ctx.syntax(at, "element with too few nodes"));
                    }
                    let mut v = [VertexId(0); 8];
                    for k in 0..nn {
                        v[k] = check(buf[k + 1], at, &mut max_ref)?;
                    }
                    match nn {
                        4 => m.tets.push(from_file(&[v[0], v[1], v[2], v[3]], &SU2_TET)),
                        5 => m.pyramids.push(from_file(&[v[0], v[1], v[2], v[3], v[4]], &SU2_PYRAMID)),
                        6 => m.prisms.push(from_file(&[v[0], v[1], v[2], v[3], v[4], v[5]], &SU2_PRISM)),
                        _ => m.hexes.push(from_file(&v, &SU2_HEX)),
                    }
                }
            }
            b"NPOIN" => {
                let n = count(ctx, val, at)?;
                npoin = Some(n);
                m.points.reserve(n.min(data.len() / 8));
                for _ in 0..n {
                    let (pl, at) = l.need("a point")?;
                    let mut it = pl.split(|b| b.is_ascii_whitespace()).filter(|t| !t.is_empty());
                    let mut p = [0.0; 3];
                    for x in p.iter_mut() {
                        let t = it.next().ok_or_else(|| ctx.syntax(at, "point with fewer than 3 coordinates"))?;
                        *x = parse_f64(t).ok_or_else(|| ctx.number(at, t))?;
                        if !x.is_finite() {
                            return Err(ctx.nonfinite(at));
                        }
                    }
                    m.points.push(p);
                }
            }
            b"NMARK" => {
                let n = count(ctx, val, at)?;
                for _ in 0..n {
                    let (tl, at) = l.need("MARKER_TAG")?;
                    let name = match key_value(tl) {
                        Some((b"MARKER_TAG", v)) => String::from_utf8_lossy(v).into_owned(),
                        _ => return Err(ctx.syntax(at, "expected MARKER_TAG=")),
                    };
                    let patch = PatchId::from_idx(m.patches.len());
                    m.patches.push(strata_mesh::Patch::new(name, Default::default()));
                    let (el, at) = l.need("MARKER_ELEMS")?;
                    let ne = match key_value(el) {
                        Some((b"MARKER_ELEMS", v)) => count(ctx, v, at)?,
                        _ => return Err(ctx.syntax(at, "expected MARKER_ELEMS=")),
                    };
                    for _ in 0..ne {
                        let (fl, at) = l.need("a marker element")?;
                        ints(ctx, fl, at, &mut buf)?;
                        match (buf.first(), buf.len()) {
                            (Some(5), n) if n >= 4 => {
                                let t = [
                                    check(buf[1], at, &mut max_ref)?,
                                    check(buf[2], at, &mut max_ref)?,
                                    check(buf[3], at, &mut max_ref)?,
                                ];
                                m.bnd_tris.push(t);
                                m.bnd_tri_patch.push(patch);
                            }
                            (Some(9), n) if n >= 5 => {
                                let mut q = [VertexId(0); 4];
                                for k in 0..4 {
                                    q[k] = check(buf[k + 1], at, &mut max_ref)?;
                                }
                                m.bnd_quads.push(q);
                                m.bnd_quad_patch.push(patch);
                            }
                            (Some(3), _) => {}
                            _ => return Err(ctx.unsupported(at, "marker element (expected 5 or 9)")),
                        }
                    }
                }
            }
            _ => {} // other keywords (e.g. NZONE, IZONE) are ignored
        }
    }
    let np = npoin.unwrap_or(0) as i64;
    if max_ref.0 >= np {
        return Err(ctx.missing(max_ref.1, max_ref.0));
    }
    Ok(m)
}

/// The SU2 configuration lines of the patches' kinds, as `%` comments at the top of the file
/// (an SU2 mesh has marker names only; its configuration file gives their conditions):
/// `MARKER_SYM` for symmetry, `MARKER_FAR` for farfield, `MARKER_EULER` for inviscid walls,
/// `MARKER_HEATFLUX` (adiabatic) for walls, `MARKER_INLET` / `MARKER_OUTLET` names for inflow
/// and outflow (their values are the user's).
fn write_marker_kinds<W: Write>(w: &mut W, m: &VolumeMesh) -> std::io::Result<()> {
    use strata_mesh::BoundaryKind as K;
    let names = |k: K| m.patches.iter().filter(|p| p.kind == k).map(|p| p.name.as_str()).collect::<Vec<_>>();
    writeln!(w, "% strata: patch kinds as SU2 configuration markers")?;
    for (key, kind) in [
        ("MARKER_HEATFLUX", K::Wall),
        ("MARKER_SYM", K::Symmetry),
        ("MARKER_FAR", K::Farfield),
        ("MARKER_EULER", K::InviscidWall),
        ("MARKER_INLET", K::Inflow),
        ("MARKER_OUTLET", K::Outflow),
    ] {
        let l = names(kind);
        if l.is_empty() {
            continue;
        }
        let l: Vec<String> = if kind == K::Wall {
            l.iter().map(|n| format!("{n}, 0.0")).collect()
        } else {
            l.iter().map(|n| n.to_string()).collect()
        };
        writeln!(w, "% {key}= ( {} )", l.join(", "))?;
    }
    Ok(())
}

/// Writes an SU2 mesh (ASCII, `NDIME= 3`), the patch kinds as configuration markers in
/// comments first (`MARKER_SYM`, `MARKER_FAR`, ... with the names of the patches of each kind).
/// The element, point and marker lines are formatted in parallel ([`crate::chunks`]); the bytes
/// do not depend on the thread count.
pub fn write_su2<W: Write>(w: &mut W, m: &VolumeMesh) -> std::io::Result<()> {
    write_marker_kinds(w, m)?;
    writeln!(w, "NDIME= 3\nNELEM= {}", m.num_cells())?;
    let mut first = 0;
    first = write_elements(w, vtk_type(CellKind::Tet), &m.tets, &SU2_TET, first)?;
    first = write_elements(w, vtk_type(CellKind::Pyramid), &m.pyramids, &SU2_PYRAMID, first)?;
    first = write_elements(w, vtk_type(CellKind::Prism), &m.prisms, &SU2_PRISM, first)?;
    write_elements(w, vtk_type(CellKind::Hex), &m.hexes, &SU2_HEX, first)?;
    writeln!(w, "NPOIN= {}", m.points.len())?;
    write_rows(w, m.points.len(), |b, i| {
        push_point(b, &m.points[i])?;
        push_spaced(b, [i as u64]);
        b.push(b'\n');
        Ok(())
    })?;
    write_markers(w, m)
}

/// Element lines `type v0 v1 ... index`, the index counting on from `first`; returns the next
/// index.
fn write_elements<W: Write, const N: usize>(
    w: &mut W,
    t: u8,
    cells: &[[VertexId; N]],
    perm: &[usize; N],
    first: usize,
) -> std::io::Result<usize> {
    write_rows(w, cells.len(), |b, i| {
        push_u64(b, t as u64);
        push_spaced(b, to_file(&cells[i], perm).iter().map(|v| v.0 as u64));
        push_spaced(b, [(first + i) as u64]);
        b.push(b'\n');
        Ok(())
    })?;
    Ok(first + cells.len())
}

/// `NMARK` and one `MARKER_TAG` block per patch: its triangles (5), then its quads (9).
fn write_markers<W: Write>(w: &mut W, m: &VolumeMesh) -> std::io::Result<()> {
    writeln!(w, "NMARK= {}", m.patches.len())?;
    let np = m.patches.len();
    let mut tris: Vec<Vec<usize>> = vec![Vec::new(); np];
    let mut quads: Vec<Vec<usize>> = vec![Vec::new(); np];
    for (i, p) in m.bnd_tri_patch.iter().enumerate() {
        tris[p.idx()].push(i);
    }
    for (i, p) in m.bnd_quad_patch.iter().enumerate() {
        quads[p.idx()].push(i);
    }
    for (pi, patch) in m.patches.iter().enumerate() {
        writeln!(w, "MARKER_TAG= {}", patch.name)?;
        writeln!(w, "MARKER_ELEMS= {}", tris[pi].len() + quads[pi].len())?;
        write_rows(w, tris[pi].len(), |b, k| {
            b.push(b'5');
            push_spaced(b, m.bnd_tris[tris[pi][k]].iter().map(|v| v.0 as u64));
            b.push(b'\n');
            Ok(())
        })?;
        write_rows(w, quads[pi].len(), |b, k| {
            b.push(b'9');
            push_spaced(b, m.bnd_quads[quads[pi][k]].iter().map(|v| v.0 as u64));
            b.push(b'\n');
            Ok(())
        })?;
    }
    Ok(())
}

#[cfg(test)]
mod marker_tests {
    use super::*;
    use strata_mesh::{BoundaryKind, Patch};

    /// The patch kinds are written as SU2 configuration markers in comments, which the reader
    /// skips: a symmetry patch is named in `MARKER_SYM`.
    #[test]
    fn patch_kinds_are_written_as_configuration_markers() {
        let mut m = strata_mesh::shapes::prism_block([1, 1, 1], [0.0; 3], [1.0; 3]);
        m.patches.push(Patch::new("root", BoundaryKind::Symmetry));
        m.patches.push(Patch::new("far", BoundaryKind::Farfield));
        m.bnd_tri_patch[0] = strata_mesh::PatchId(1);
        m.bnd_quad_patch[0] = strata_mesh::PatchId(2);
        let mut out = Vec::new();
        write_su2(&mut out, &m).unwrap();
        let text = String::from_utf8(out.clone()).unwrap();
        assert!(text.starts_with("% strata: patch kinds"), "{text}");
        assert!(text.contains("% MARKER_SYM= ( root )\n"));
        assert!(text.contains("% MARKER_FAR= ( far )\n"));
        assert!(text.contains("% MARKER_HEATFLUX= ( wall, 0.0 )\n"));
        let back = crate::read_volume_from_bytes("m.su2", crate::Format::Su2, &out).unwrap();
        assert_eq!(back.num_cells(), m.num_cells());
    }
}
