//! OpenFOAM polyMesh writer (ASCII): `points`, `faces`, `owner`, `neighbour`, `boundary`.
//!
//! The face list is built from the cells (the face map of
//! [`VolumeTopology`](strata_mesh::volume_topology::VolumeTopology), streamed through [`visit_faces`]), so the result follows OpenFOAM's rules whatever order or orientation the
//! stored boundary faces have:
//! - cells keep our global numbering (tets, pyramids, prisms, hexes);
//! - internal faces come first in upper-triangular order (by owner ascending, then neighbour
//!   ascending), with `owner < neighbour` and the vertex order of the owner's outward face, so
//!   the normal points from owner to neighbour;
//! - boundary faces follow, grouped by patch in patch order (one contiguous range per patch,
//!   sorted by owner within a patch), each in its cell's outward order (normal out of the
//!   domain). A boundary face of the cell complex with no tagged boundary face becomes part of
//!   an extra patch `defaultFaces` (type `patch`), written only when needed;
//! - points no cell uses are dropped (the others keep their relative order).
//!
//! Patch types: [`BoundaryKind::Wall`] → `wall` (group `wall`), [`BoundaryKind::Symmetry`] →
//! `symmetryPlane` (group `symmetryPlane`) when all its faces lie in one plane (exactly,
//! [`strata_mesh::plane::plane_of_points`]: OpenFOAM requires a symmetryPlane patch to be
//! planar), `symmetry` (group `symmetry`) otherwise, every other kind → `patch`. Patch names are made valid
//! OpenFOAM words (characters outside `A-Z a-z 0-9 _ . -` become `_`, a name not starting with a
//! letter or `_` gets a `patch_` prefix, duplicates get a `_N` suffix).
//!
//! Refused (an [`IoError::Mesh`]): a mesh without cells, a face used by more than two cells, a
//! tagged boundary face that is an interior face or no cell face at all, a face tagged with two
//! different patches.
//!
//! [`write_polymesh`] is atomic: the five files are written into a temporary sibling directory
//! which is then renamed into place; an existing directory of that name is removed only after
//! the new one is complete.

use std::collections::HashMap;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use strata_mesh::volume_topology::{cell_face_vertices, face_key, visit_faces, CellFace, FaceKey};
use strata_mesh::{BoundaryKind, VolumeMesh};

use crate::fmt::F;
use crate::IoError;

/// One patch of the `boundary` file.
#[derive(Clone, Debug, PartialEq, Eq)]
struct FoamPatch {
    name: String,
    kind: &'static str,
    group: Option<&'static str>,
    start: usize,
    n: usize,
}

/// The face-based mesh, ready to print.
struct PolyMesh {
    /// Old point index of each written point.
    points: Vec<u32>,
    /// Face vertices (new point indices), flat, with `face_off`.
    face_v: Vec<u32>,
    face_off: Vec<usize>,
    owner: Vec<u32>,
    neighbour: Vec<u32>,
    patches: Vec<FoamPatch>,
    n_cells: usize,
}

/// Writes `mesh` as an OpenFOAM polyMesh directory `dir` (e.g. `case/constant/polyMesh`),
/// creating its parent directories. Atomic: on failure nothing is left behind (parent
/// directories created by this call are removed again when empty) and a previous `dir` is
/// untouched. See the [module documentation](self) for the rules.
pub fn write_polymesh(dir: &Path, mesh: &VolumeMesh) -> Result<(), IoError> {
    let name = dir.display().to_string();
    crate::validate(&name, mesh)?;
    let pm = build(mesh).map_err(|msg| IoError::Mesh { file: name.clone(), msg })?;
    let fname = dir
        .file_name()
        .and_then(|s| s.to_str())
        .ok_or_else(|| IoError::Mesh { file: name.clone(), msg: "not a directory name".into() })?;
    let parent = dir.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    // the ancestors this call creates, deepest first
    let mut created: Vec<PathBuf> = Vec::new();
    let mut a = Some(parent);
    while let Some(p) = a {
        if p.as_os_str().is_empty() || p.exists() {
            break;
        }
        created.push(p.to_path_buf());
        a = p.parent();
    }
    let cleanup_parents = |created: &[PathBuf]| {
        for p in created {
            let _ = std::fs::remove_dir(p);
        }
    };
    std::fs::create_dir_all(parent).map_err(|e| {
        cleanup_parents(&created);
        IoError::os(&parent.display().to_string(), e)
    })?;
    let pid = std::process::id();
    let tmp = parent.join(format!(".{fname}.tmp-{pid}"));
    let old = parent.join(format!(".{fname}.old-{pid}"));
    let fail = |e: io::Error| {
        let _ = std::fs::remove_dir_all(&tmp);
        cleanup_parents(&created);
        IoError::os(&name, e)
    };
    let _ = std::fs::remove_dir_all(&tmp);
    write_files(&tmp, mesh, &pm).map_err(fail)?;
    let had_old = std::fs::symlink_metadata(dir).is_ok();
    if had_old {
        let _ = remove_any(&old);
        std::fs::rename(dir, &old).map_err(fail)?;
    }
    if let Err(e) = std::fs::rename(&tmp, dir) {
        if had_old {
            let _ = std::fs::rename(&old, dir);
        }
        return Err(fail(e));
    }
    if had_old {
        let _ = remove_any(&old);
    }
    Ok(())
}

fn remove_any(p: &Path) -> io::Result<()> {
    match std::fs::symlink_metadata(p) {
        Ok(m) if m.is_dir() => std::fs::remove_dir_all(p),
        Ok(_) => std::fs::remove_file(p),
        Err(e) => Err(e),
    }
}

/// True when the final component of `path` ends in `polyMesh` (an OpenFOAM mesh directory).
pub fn is_polymesh_path(path: &Path) -> bool {
    path.file_name().and_then(|s| s.to_str()).is_some_and(|s| s.ends_with("polyMesh"))
}

fn fmt_face(vs: &[strata_mesh::VertexId]) -> String {
    let v: Vec<String> = vs.iter().map(|v| v.0.to_string()).collect();
    format!("({})", v.join(" "))
}

/// Builds the face-based mesh (error message on a mesh OpenFOAM cannot represent).
fn build(mesh: &VolumeMesh) -> Result<PolyMesh, String> {
    let n_cells = mesh.num_cells();
    if n_cells == 0 {
        return Err("no volume cells to write as a polyMesh".into());
    }
    if n_cells > i32::MAX as usize || mesh.points.len() > i32::MAX as usize {
        return Err("too many cells or points for 32-bit OpenFOAM labels".into());
    }
    // tagged boundary faces: key -> (patch, index of the first tag for messages)
    let mut tags: HashMap<FaceKey, (u32, usize)> = HashMap::with_capacity(mesh.num_boundary_faces());
    let bnd = mesh
        .bnd_tris
        .iter()
        .map(|t| &t[..])
        .zip(&mesh.bnd_tri_patch)
        .chain(mesh.bnd_quads.iter().map(|q| &q[..]).zip(&mesh.bnd_quad_patch));
    for (i, (vs, p)) in bnd.enumerate() {
        let k = face_key(vs);
        match tags.get(&k) {
            Some(&(q, _)) if q != p.0 => {
                return Err(format!(
                    "boundary face {} is tagged with two patches ({} and {})",
                    fmt_face(vs),
                    mesh.patches[q as usize].name,
                    mesh.patches[p.idx()].name
                ))
            }
            Some(_) => {}
            None => {
                tags.insert(k, (p.0, i));
            }
        }
    }
    let default_patch = mesh.patches.len() as u32;
    let mut matched = vec![false; mesh.num_boundary_faces()];
    let mut interior: Vec<(u32, u32, FaceKey, CellFace)> = Vec::new();
    let mut boundary: Vec<(u32, u32, FaceKey, CellFace)> = Vec::new();
    let mut err: Option<String> = None;
    visit_faces(mesh, |uses| {
        if err.is_some() {
            return;
        }
        let Some((vs, n)) = cell_face_vertices(mesh, uses[0]) else { return };
        let key = face_key(&vs[..n]);
        let tag = tags.get(&key).copied();
        match uses.len() {
            1 => {
                let g = mesh.global_index(uses[0].cell) as u32;
                let p = match tag {
                    Some((p, i)) => {
                        matched[i] = true;
                        p
                    }
                    None => default_patch,
                };
                boundary.push((p, g, key, uses[0]));
            }
            2 => {
                if tag.is_some() {
                    err = Some(format!(
                        "boundary face {} lies between {} and {} (an internal face; OpenFOAM needs baffles split)",
                        fmt_face(&vs[..n]),
                        uses[0].cell,
                        uses[1].cell
                    ));
                    return;
                }
                let (a, b) = (mesh.global_index(uses[0].cell) as u32, mesh.global_index(uses[1].cell) as u32);
                if a == b {
                    err = Some(format!("{} uses face {} twice", uses[0].cell, fmt_face(&vs[..n])));
                    return;
                }
                // uses come in global cell order: the first is the owner
                interior.push((a.min(b), a.max(b), key, if a < b { uses[0] } else { uses[1] }));
            }
            k => {
                err = Some(format!("face {} is shared by {k} cells ({} ...)", fmt_face(&vs[..n]), uses[0].cell));
            }
        }
    });
    if let Some(e) = err {
        return Err(e);
    }
    let all_bnd = mesh.bnd_tris.iter().map(|t| &t[..]).chain(mesh.bnd_quads.iter().map(|q| &q[..]));
    for vs in all_bnd {
        let (_, first) = tags[&face_key(vs)];
        if !matched[first] {
            return Err(format!("boundary face {} is not a face of any cell", fmt_face(vs)));
        }
    }
    interior.sort_unstable_by_key(|x| (x.0, x.1, x.2));
    boundary.sort_unstable_by_key(|x| (x.0, x.1, x.2));

    // points used by cells, in their original order
    let mut new_id = vec![u32::MAX; mesh.points.len()];
    for c in mesh.cells() {
        for v in mesh.cell_vertices(c) {
            new_id[v.idx()] = 0;
        }
    }
    let mut points = Vec::new();
    for (i, slot) in new_id.iter_mut().enumerate() {
        if *slot == 0 {
            *slot = points.len() as u32;
            points.push(i as u32);
        }
    }

    let n_faces = interior.len() + boundary.len();
    let mut face_v = Vec::with_capacity(4 * n_faces);
    let mut face_off = Vec::with_capacity(n_faces + 1);
    face_off.push(0);
    let mut owner = Vec::with_capacity(n_faces);
    let mut neighbour = Vec::with_capacity(interior.len());
    let mut push_face = |cf: CellFace| {
        if let Some((vs, n)) = cell_face_vertices(mesh, cf) {
            face_v.extend(vs[..n].iter().map(|v| new_id[v.idx()]));
        }
        face_off.push(face_v.len());
    };
    for &(o, nb, _, cf) in &interior {
        push_face(cf);
        owner.push(o);
        neighbour.push(nb);
    }
    for &(_, o, _, cf) in &boundary {
        push_face(cf);
        owner.push(o);
    }

    // patches
    let mut used_names: HashMap<String, usize> = HashMap::new();
    let mut unique = |base: String| -> String {
        let mut name = base.clone();
        let mut k = 1;
        while used_names.contains_key(&name) {
            name = format!("{base}_{k}");
            k += 1;
        }
        used_names.insert(name.clone(), 0);
        name
    };
    // a symmetry patch whose faces lie in one plane (exactly) is a symmetryPlane
    let mut sym_points: Vec<Vec<[f64; 3]>> = vec![Vec::new(); mesh.patches.len()];
    for &(p, _, _, cf) in &boundary {
        let sym = mesh.patches.get(p as usize).is_some_and(|pt| pt.kind == BoundaryKind::Symmetry);
        if let (true, Some((vs, n))) = (sym, cell_face_vertices(mesh, cf)) {
            sym_points[p as usize].extend(vs[..n].iter().map(|v| mesh.points[v.idx()]));
        }
    }
    let planar: Vec<bool> =
        sym_points.iter().map(|pts| !pts.is_empty() && strata_mesh::plane::plane_of_points(pts).is_some()).collect();
    let mut patches = Vec::new();
    let mut start = interior.len();
    let n_patches = mesh.patches.len() + usize::from(boundary.iter().any(|b| b.0 == default_patch));
    let mut bi = 0;
    for p in 0..n_patches {
        let mut n = 0;
        while bi < boundary.len() && boundary[bi].0 == p as u32 {
            n += 1;
            bi += 1;
        }
        let (name, kind, group) = match mesh.patches.get(p) {
            Some(pt) => {
                let (kind, group) = match pt.kind {
                    BoundaryKind::Wall => ("wall", Some("wall")),
                    BoundaryKind::Symmetry if planar.get(p) == Some(&true) => ("symmetryPlane", Some("symmetryPlane")),
                    BoundaryKind::Symmetry => ("symmetry", Some("symmetry")),
                    BoundaryKind::Farfield
                    | BoundaryKind::Inflow
                    | BoundaryKind::Outflow
                    | BoundaryKind::InviscidWall => ("patch", None),
                };
                (foam_word(&pt.name, p), kind, group)
            }
            None => ("defaultFaces".to_string(), "patch", None),
        };
        patches.push(FoamPatch { name: unique(name), kind, group, start, n });
        start += n;
    }
    debug_assert_eq!(bi, boundary.len());
    Ok(PolyMesh { points, face_v, face_off, owner, neighbour, patches, n_cells })
}

/// A valid OpenFOAM word for patch `i` named `s`.
fn foam_word(s: &str, i: usize) -> String {
    let mut w: String =
        s.chars().map(|c| if c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '-') { c } else { '_' }).collect();
    if w.is_empty() {
        w = format!("patch_{i}");
    } else if !w.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_') {
        w = format!("patch_{w}");
    }
    w
}

const BANNER: &str = "\
/*--------------------------------*- C++ -*----------------------------------*\\
  =========                 |
  \\\\      /  F ield         | OpenFOAM: The Open Source CFD Toolbox
   \\\\    /   O peration     |
    \\\\  /    A nd           | Written by strata
     \\\\/     M anipulation  |
\\*---------------------------------------------------------------------------*/
";

const RULE: &str = "// ************************************************************************* //\n";

fn header(w: &mut impl Write, class: &str, object: &str, note: Option<&str>) -> io::Result<()> {
    w.write_all(BANNER.as_bytes())?;
    writeln!(w, "FoamFile\n{{")?;
    writeln!(w, "    version     2.0;")?;
    writeln!(w, "    format      ascii;")?;
    writeln!(w, "    class       {class};")?;
    if let Some(n) = note {
        writeln!(w, "    note        \"{n}\";")?;
    }
    writeln!(w, "    location    \"constant/polyMesh\";")?;
    writeln!(w, "    object      {object};")?;
    writeln!(w, "}}\n{RULE}\n")
}

fn write_one(dir: &Path, file: &str, f: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>) -> io::Result<()> {
    let mut w = BufWriter::with_capacity(1 << 20, File::create(dir.join(file))?);
    f(&mut w)?;
    writeln!(w, "\n{RULE}")?;
    w.flush()?;
    let file = w.into_inner().map_err(|e| e.into_error())?;
    file.sync_all().ok();
    Ok(())
}

fn write_labels(w: &mut impl Write, labels: &[u32]) -> io::Result<()> {
    writeln!(w, "{}\n(", labels.len())?;
    for l in labels {
        writeln!(w, "{l}")?;
    }
    writeln!(w, ")")
}

fn write_files(dir: &Path, mesh: &VolumeMesh, pm: &PolyMesh) -> io::Result<()> {
    std::fs::create_dir(dir)?;
    let n_faces = pm.owner.len();
    let note = format!(
        "nPoints:{}  nCells:{}  nFaces:{}  nInternalFaces:{}",
        pm.points.len(),
        pm.n_cells,
        n_faces,
        pm.neighbour.len()
    );
    write_one(dir, "points", |w| {
        header(w, "vectorField", "points", None)?;
        writeln!(w, "{}\n(", pm.points.len())?;
        for &i in &pm.points {
            let p = mesh.points[i as usize];
            writeln!(w, "({} {} {})", F(p[0]), F(p[1]), F(p[2]))?;
        }
        writeln!(w, ")")
    })?;
    write_one(dir, "faces", |w| {
        header(w, "faceList", "faces", None)?;
        writeln!(w, "{n_faces}\n(")?;
        for f in pm.face_off.windows(2) {
            let vs = &pm.face_v[f[0]..f[1]];
            write!(w, "{}(", vs.len())?;
            for (k, v) in vs.iter().enumerate() {
                if k > 0 {
                    w.write_all(b" ")?;
                }
                write!(w, "{v}")?;
            }
            writeln!(w, ")")?;
        }
        writeln!(w, ")")
    })?;
    write_one(dir, "owner", |w| {
        header(w, "labelList", "owner", Some(&note))?;
        write_labels(w, &pm.owner)
    })?;
    write_one(dir, "neighbour", |w| {
        header(w, "labelList", "neighbour", Some(&note))?;
        write_labels(w, &pm.neighbour)
    })?;
    write_one(dir, "boundary", |w| {
        header(w, "polyBoundaryMesh", "boundary", None)?;
        writeln!(w, "{}\n(", pm.patches.len())?;
        for p in &pm.patches {
            writeln!(w, "    {}\n    {{", p.name)?;
            writeln!(w, "        type            {};", p.kind)?;
            if let Some(g) = p.group {
                writeln!(w, "        inGroups        1({g});")?;
            }
            writeln!(w, "        nFaces          {};", p.n)?;
            writeln!(w, "        startFace       {};", p.start)?;
            writeln!(w, "    }}")?;
        }
        writeln!(w, ")")
    })?;
    // make the directory entries durable before the rename
    if let Ok(d) = File::open(dir) {
        d.sync_all().ok();
    }
    Ok(())
}
