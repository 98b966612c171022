//! Mesh readers and writers for strata, one module per format, plus the node-ordering tables.
//!
//! Entry points:
//! - [`read_surface`], [`read_volume`], [`read_any`] pick the reader by extension
//!   (`.stl .obj .msh .vtk .vtu .su2 .ugrid .cgns`); the `*_from_bytes` / [`read_any_from_reader`]
//!   variants read memory and take a name for error messages (not CGNS, which the library
//!   reads from a file).
//! - [`write_volume`] and [`write_surface`] (and [`write_surface_vtu`]) pick the writer by
//!   extension and write atomically (temporary file in the same directory, then rename);
//!   [`write_volume_to`] writes to any `Write`. [`write_volume`] to a path whose final component
//!   ends in `polyMesh` (e.g. `case/constant/polyMesh`) writes an OpenFOAM polyMesh directory
//!   ([`foam::write_polymesh`]; temporary sibling directory, then rename). `.cgns` goes to
//!   [`cgns::write_cgns`].
//! - Per-format functions live in [`stl`], [`obj`], [`msh`], [`vtk`], [`vtu`], [`su2`], [`ugrid`],
//!   [`foam`], [`cgns`];
//!   node orderings in [`ordering`]; errors in [`error`].
//!
//! | format | read | write | patches from / to | boundary-face orientation written |
//! |---|---|---|---|---|
//! | STL | ASCII, binary (size-detected) | ASCII, binary | `solid NAME` blocks | as stored (normal into the fluid) |
//! | OBJ | `v`/`f`/`g`/`o` | yes | `g NAME` | as stored |
//! | Gmsh MSH | 2.2, 4.1; ASCII, binary | 4.1, 2.2 ASCII | physical groups + `$PhysicalNames` | as stored |
//! | VTK legacy | ≤4.2 and 5.x, ASCII, BINARY; unstructured grid, polydata | 4.2 | cell data `patch`, field `patch_names` | as stored |
//! | VTU | ascii, base64, appended raw, zlib | appended raw or ascii | cell data `patch`, field `patch_names` | as stored |
//! | SU2 | yes | yes | `MARKER_TAG` | as stored |
//! | AFLR3 UGRID | ASCII, `.b8`, `.lb8` | same | surface ids + `.mapbc` (names, BC codes ↔ kinds) | as stored (into the domain) |
//! | CGNS (feature `cgns`) | what we write (one unstructured zone, fixed-type sections, BCs over faces) | HDF5, via the system libcgns | `BC_t` + `Family_t` per patch (BC type ↔ kind) | as stored |
//! | OpenFOAM polyMesh | no | ASCII directory | `boundary` patches (`wall`, `symmetryPlane` or `symmetry`, `patch`) | rebuilt from the cells (out of the domain, as OpenFOAM requires) |
//!
//! Conventions: surfaces are read and written without flipping (triangle normals point into
//! the fluid, which is outward for a body); boundary faces of volume meshes keep our internal
//! orientation (normal into the mesh) in every format except the OpenFOAM polyMesh, whose faces
//! are rebuilt from the cells in OpenFOAM's order and orientation. Volume cells are converted to and from the
//! reference numbering of [`strata_mesh::cell`] through [`ordering`]. A file with volume cells is
//! a [`MeshFile::Volume`]; a file with only triangles / quads is a [`MeshFile::Surface`].
//!
//! Cargo features: `cgns` links the system CGNS library (Debian `libcgns-dev`) for `.cgns`
//! output and read-back; without it those return [`IoError::CgnsUnavailable`].
//! Floats are written with the shortest representation that parses back to the same bits, so
//! ASCII round trips are exact and output bytes are deterministic.
#![deny(rustdoc::broken_intra_doc_links)]

pub mod cgns;
mod chunks;
mod common;
pub mod error;
mod fmt;
pub mod foam;
mod lex;
pub mod msh;
pub mod obj;
pub mod ordering;
pub mod stl;
pub mod su2;
pub mod ugrid;
pub mod vtk;
pub mod vtu;

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

pub use error::{IoError, Location};
use strata_mesh::{SurfaceMesh, VertexId, VolumeMesh};

/// The content of a mesh file.
#[derive(Clone, Debug, PartialEq)]
pub enum MeshFile {
    /// Only triangles / quads (quads are split into two triangles).
    Surface(SurfaceMesh),
    /// Volume cells, with the boundary faces the file tags.
    Volume(VolumeMesh),
}

impl MeshFile {
    /// The surface: itself, or the tagged boundary faces of a volume mesh (quads split).
    pub fn into_surface(self) -> SurfaceMesh {
        match self {
            MeshFile::Surface(s) => s,
            MeshFile::Volume(v) => common::volume_as_surface(v),
        }
    }
    /// Classifies a volume mesh read from a file.
    pub(crate) fn classify(v: VolumeMesh) -> Self {
        if v.num_cells() > 0 {
            MeshFile::Volume(v)
        } else {
            MeshFile::Surface(common::volume_as_surface(v))
        }
    }
}

/// A file format, chosen by extension.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Format {
    /// `.stl`
    Stl,
    /// `.obj`
    Obj,
    /// `.msh` (Gmsh 2.2 or 4.1, ASCII or binary)
    Msh,
    /// `.vtk` (legacy)
    Vtk,
    /// `.vtu` (XML unstructured grid)
    Vtu,
    /// `.su2`
    Su2,
    /// `.ugrid` (AFLR3, ASCII)
    Ugrid,
    /// `.cgns` (HDF5; needs the `cgns` feature, and a file path rather than memory)
    Cgns,
}

const READ_EXTS: &str = ".stl .obj .msh .vtk .vtu .su2 .ugrid .cgns";

impl Format {
    /// The format of a path's extension (case-insensitive).
    pub fn from_path(path: &Path) -> Result<Format, IoError> {
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
        Ok(match ext.as_str() {
            "stl" => Format::Stl,
            "obj" => Format::Obj,
            "msh" => Format::Msh,
            "vtk" => Format::Vtk,
            "vtu" => Format::Vtu,
            "su2" => Format::Su2,
            "ugrid" => Format::Ugrid,
            "cgns" => Format::Cgns,
            _ => return Err(IoError::UnknownExtension { file: path.display().to_string(), ext, expected: READ_EXTS }),
        })
    }
}

/// CGNS is read and written by the library on a file path, never through memory.
fn cgns_needs_path(name: &str) -> IoError {
    IoError::Unsupported {
        file: name.to_string(),
        at: Location::File,
        what: "CGNS from or to memory (the CGNS library needs a file path)".into(),
    }
}

fn read_file(path: &Path) -> Result<Vec<u8>, IoError> {
    std::fs::read(path).map_err(|e| IoError::os(&path.display().to_string(), e))
}

/// Reads any supported mesh file from memory. `name` appears in error messages. UGRID read
/// this way has no `.mapbc` (patches are named `patch_<id>`); use [`ugrid::read_ugrid_from_bytes`].
pub fn read_any_from_bytes(name: &str, format: Format, data: &[u8]) -> Result<MeshFile, IoError> {
    Ok(match format {
        Format::Stl => MeshFile::Surface(stl::read_stl_from_bytes(name, data)?),
        Format::Obj => MeshFile::Surface(obj::read_obj_from_bytes(name, data)?),
        Format::Msh => MeshFile::classify(msh::read_msh_from_bytes(name, data)?),
        Format::Vtk => MeshFile::classify(vtk::read_vtk_from_bytes(name, data)?),
        Format::Vtu => MeshFile::classify(vtu::read_vtu_from_bytes(name, data)?),
        Format::Su2 => MeshFile::classify(su2::read_su2_from_bytes(name, data)?),
        Format::Ugrid => MeshFile::classify(ugrid::read_ugrid_from_bytes(name, data, None)?),
        Format::Cgns => return Err(cgns_needs_path(name)),
    })
}

/// Reads any supported mesh file from a reader (read to the end first). `name` appears in error
/// messages.
pub fn read_any_from_reader<R: std::io::Read>(name: &str, format: Format, mut r: R) -> Result<MeshFile, IoError> {
    let mut data = Vec::new();
    r.read_to_end(&mut data).map_err(|e| IoError::os(name, e))?;
    read_any_from_bytes(name, format, &data)
}

/// Writes a volume mesh in `format` to any writer (no file system; UGRID without its `.mapbc`,
/// see [`ugrid::write_mapbc`]). `name` appears in error messages. STL and OBJ are surface
/// formats: the boundary faces are written.
pub fn write_volume_to<W: Write>(
    name: &str,
    w: &mut W,
    format: Format,
    mesh: &VolumeMesh,
    opts: &WriteOptions,
) -> Result<(), IoError> {
    validate(name, mesh)?;
    let r = match format {
        Format::Vtu => vtu::write_vtu(w, mesh, opts),
        Format::Vtk => vtk::write_vtk(w, mesh, opts),
        Format::Msh => msh::write_msh(w, mesh, opts.msh_version),
        Format::Su2 => su2::write_su2(w, mesh),
        Format::Ugrid => ugrid::write_ugrid(w, mesh),
        Format::Cgns => return Err(cgns_needs_path(name)),
        Format::Stl | Format::Obj => {
            let s = common::volume_as_surface(mesh.clone());
            match format {
                Format::Obj => obj::write_obj(w, &s),
                _ if opts.binary => stl::write_stl_binary(w, &s),
                _ => stl::write_stl_ascii(w, &s),
            }
        }
    };
    r.map_err(|e| IoError::os(name, e))
}

/// Reads any supported mesh file (format from the extension; for `.ugrid` the `.mapbc` beside
/// it is read when present).
pub fn read_any(path: impl AsRef<Path>) -> Result<MeshFile, IoError> {
    let path = path.as_ref();
    let format = Format::from_path(path)?;
    if format == Format::Cgns {
        return Ok(MeshFile::classify(cgns::read_cgns(path)?));
    }
    let data = read_file(path)?;
    let name = path.display().to_string();
    if format == Format::Ugrid {
        let mapbc = std::fs::read(ugrid::mapbc_path(path)).ok();
        return Ok(MeshFile::classify(ugrid::read_ugrid_from_bytes(&name, &data, mapbc.as_deref())?));
    }
    read_any_from_bytes(&name, format, &data)
}

/// Reads a surface; a volume file gives its tagged boundary faces (quads split).
pub fn read_surface(path: impl AsRef<Path>) -> Result<SurfaceMesh, IoError> {
    read_any(path).map(MeshFile::into_surface)
}

/// [`read_surface`] from memory.
pub fn read_surface_from_bytes(name: &str, format: Format, data: &[u8]) -> Result<SurfaceMesh, IoError> {
    read_any_from_bytes(name, format, data).map(MeshFile::into_surface)
}

fn want_volume(name: &str, f: MeshFile) -> Result<VolumeMesh, IoError> {
    match f {
        MeshFile::Volume(v) => Ok(v),
        MeshFile::Surface(_) => {
            Err(IoError::Mesh { file: name.to_string(), msg: "no volume cells (a surface mesh)".into() })
        }
    }
}

/// Reads a volume mesh; a file without volume cells is an [`IoError::Mesh`].
pub fn read_volume(path: impl AsRef<Path>) -> Result<VolumeMesh, IoError> {
    let path = path.as_ref();
    want_volume(&path.display().to_string(), read_any(path)?)
}

/// [`read_volume`] from memory.
pub fn read_volume_from_bytes(name: &str, format: Format, data: &[u8]) -> Result<VolumeMesh, IoError> {
    want_volume(name, read_any_from_bytes(name, format, data)?)
}

/// Gmsh MSH version written by [`write_volume`] for `.msh`.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Default)]
pub enum MshVersion {
    /// MSH 4.1 ASCII (current Gmsh, meshio).
    #[default]
    V41,
    /// MSH 2.2 ASCII (older readers, e.g. OpenFOAM `gmshToFoam`).
    V22,
}

/// Options of the writers.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct WriteOptions {
    /// MSH version for `.msh`.
    pub msh_version: MshVersion,
    /// Binary output where the format has it: STL binary, VTK legacy `BINARY`, VTU appended raw
    /// (`false`: ASCII STL, VTK and VTU). MSH, SU2 and UGRID are always ASCII.
    pub binary: bool,
    /// VTU / VTK: also write the boundary faces as 2D cells (with cell data `patch`).
    pub boundary_faces: bool,
}

impl Default for WriteOptions {
    fn default() -> Self {
        Self { msh_version: MshVersion::V41, binary: true, boundary_faces: true }
    }
}

impl WriteOptions {
    /// Sets [`WriteOptions::msh_version`].
    pub fn with_msh_version(mut self, v: MshVersion) -> Self {
        self.msh_version = v;
        self
    }
    /// Sets [`WriteOptions::binary`].
    pub fn with_binary(mut self, b: bool) -> Self {
        self.binary = b;
        self
    }
}

/// The first vertex of `rows` that is not below `n`.
fn first_out_of_range<const N: usize>(rows: &[[VertexId; N]], n: usize) -> Option<VertexId> {
    // a branch-free maximum per row first: the whole scan vectorises, and the search for the
    // culprit runs only when there is one
    let bad = |r: &[VertexId; N]| r.iter().fold(0u32, |a, v| a.max(v.0)) as usize >= n;
    rows.iter().find(|r| bad(r)).and_then(|r| r.iter().copied().find(|v| v.idx() >= n))
}

/// Checks that every index is in range before writing.
pub(crate) fn validate(file: &str, m: &VolumeMesh) -> Result<(), IoError> {
    let n = m.points.len();
    let bad = |msg: String| Err(IoError::Mesh { file: file.to_string(), msg });
    let out = first_out_of_range(&m.tets, n)
        .or_else(|| first_out_of_range(&m.pyramids, n))
        .or_else(|| first_out_of_range(&m.prisms, n))
        .or_else(|| first_out_of_range(&m.hexes, n))
        .or_else(|| first_out_of_range(&m.bnd_tris, n))
        .or_else(|| first_out_of_range(&m.bnd_quads, n));
    if let Some(v) = out {
        return bad(format!("vertex {v} out of range ({n} points)"));
    }
    if m.bnd_tri_patch.len() != m.bnd_tris.len() || m.bnd_quad_patch.len() != m.bnd_quads.len() {
        return bad("boundary patch arrays do not match the face arrays".into());
    }
    for p in m.bnd_tri_patch.iter().chain(&m.bnd_quad_patch) {
        if p.idx() >= m.patches.len() {
            return bad(format!("patch {p} out of range ({} patches)", m.patches.len()));
        }
    }
    if let Some(i) = m.points.iter().position(|p| !lex::finite3(p)) {
        return bad(format!("point {i} has a non-finite coordinate"));
    }
    Ok(())
}

/// A complete temporary file beside its destination, not yet renamed.
pub(crate) struct Staged {
    tmp: std::path::PathBuf,
    path: std::path::PathBuf,
}

impl Staged {
    /// Renames the temporary file to its destination.
    pub fn commit(self) -> Result<(), IoError> {
        std::fs::rename(&self.tmp, &self.path).map_err(|e| {
            let _ = std::fs::remove_file(&self.tmp);
            IoError::os(&self.path.display().to_string(), e)
        })
    }
    /// Removes the temporary file.
    pub fn discard(self) {
        let _ = std::fs::remove_file(&self.tmp);
    }
}

/// Runs `f` on a buffered temporary file beside `path` (flushed and synced); on failure the
/// temporary file is removed.
pub(crate) fn stage(
    path: &Path,
    f: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<Staged, IoError> {
    let name = path.display().to_string();
    let fname = path.file_name().and_then(|s| s.to_str()).unwrap_or("out");
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let tmp = dir.join(format!(".{fname}.tmp-{}", std::process::id()));
    let run = || -> std::io::Result<()> {
        let file = File::create(&tmp)?;
        let mut w = BufWriter::with_capacity(1 << 20, file);
        f(&mut w)?;
        w.flush()?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all().ok();
        Ok(())
    };
    match run() {
        Ok(()) => Ok(Staged { tmp, path: path.to_path_buf() }),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(IoError::os(&name, e))
        }
    }
}

/// Writes `path` atomically: [`stage`] then rename; a failure leaves `path` untouched.
pub(crate) fn atomic_write(
    path: &Path,
    f: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<(), IoError> {
    stage(path, f)?.commit()
}

const WRITE_VOLUME_EXTS: &str = ".vtu .vtk .msh .su2 .ugrid .cgns, or a directory ending in polyMesh (OpenFOAM)";
const WRITE_SURFACE_EXTS: &str = ".stl .obj .vtu .vtk .msh";

/// Writes a volume mesh; the extension picks the format (`.vtu .vtk .msh .su2 .ugrid .cgns`; UGRID is
/// binary for `*.b8.ugrid` / `*.lb8.ugrid`, see [`ugrid::encoding_of`]). `.ugrid` also writes
/// the `.mapbc` beside it. A path whose final component ends in `polyMesh` (e.g.
/// `case/constant/polyMesh`) is written as an OpenFOAM polyMesh directory by
/// [`foam::write_polymesh`], creating the parent directories (`opts` does not apply); `.cgns` by
/// [`cgns::write_cgns`] (needs the `cgns` feature; `opts` does not apply). Atomic: a
/// failure leaves no partial output.
pub fn write_volume(path: impl AsRef<Path>, mesh: &VolumeMesh, opts: &WriteOptions) -> Result<(), IoError> {
    write_volume_with_fields(path, mesh, opts, &[])
}

/// An integer field with one value per point of a volume mesh (VTU `PointData`, VTK
/// `POINT_DATA`), e.g. the layers reached at each wall point.
#[derive(Copy, Clone, Debug)]
pub struct PointField<'a> {
    /// Array name: ASCII letters, digits and `_`.
    pub name: &'a str,
    /// One value per point.
    pub values: &'a [i32],
}

/// [`write_volume`] with point fields, which the VTU and VTK writers carry and the other
/// formats (which have no place for them) leave out. A field of the wrong length or with a
/// name other than letters, digits and `_` is refused before anything is written.
pub fn write_volume_with_fields(
    path: impl AsRef<Path>,
    mesh: &VolumeMesh,
    opts: &WriteOptions,
    fields: &[PointField],
) -> Result<(), IoError> {
    let path = path.as_ref();
    let name = path.display().to_string();
    for f in fields {
        let ok_name = !f.name.is_empty() && f.name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !ok_name || f.values.len() != mesh.points.len() {
            let what = format!(
                "point field {:?} with {} values for {} points (names: letters, digits, _)",
                f.name,
                f.values.len(),
                mesh.points.len()
            );
            return Err(IoError::Unsupported { file: name, at: Location::File, what });
        }
    }
    if foam::is_polymesh_path(path) {
        return foam::write_polymesh(path, mesh);
    }
    validate(&name, mesh)?;
    let format = Format::from_path(path).ok();
    match format {
        Some(Format::Vtu) => atomic_write(path, |w| vtu::write_vtu_with_fields(w, mesh, opts, fields)),
        Some(Format::Vtk) => atomic_write(path, |w| vtk::write_vtk_with_fields(w, mesh, opts, fields)),
        Some(Format::Msh) => atomic_write(path, |w| msh::write_msh(w, mesh, opts.msh_version)),
        Some(Format::Su2) => atomic_write(path, |w| su2::write_su2(w, mesh)),
        Some(Format::Cgns) => cgns::write_cgns(path, mesh),
        Some(Format::Ugrid) => {
            // both files are complete before either is renamed
            let mapbc = stage(&ugrid::mapbc_path(path), |w| ugrid::write_mapbc(w, mesh))?;
            let grid = match stage(path, |w| ugrid::write_ugrid_encoded(w, mesh, ugrid::encoding_of(path))) {
                Ok(g) => g,
                Err(e) => {
                    mapbc.discard();
                    return Err(e);
                }
            };
            grid.commit()?;
            mapbc.commit()
        }
        _ => Err(IoError::UnknownExtension {
            file: name,
            ext: path.extension().and_then(|e| e.to_str()).unwrap_or("").to_string(),
            expected: WRITE_VOLUME_EXTS,
        }),
    }
}

/// Checks, before any work, that [`write_volume`] has a writer for `path` in this build: an
/// OpenFOAM polyMesh directory or a volume extension, and for `.cgns` the `cgns` feature.
/// The errors are the ones [`write_volume`] would return ([`IoError::UnknownExtension`],
/// [`IoError::CgnsUnavailable`]); nothing is created.
pub fn check_volume_output(path: impl AsRef<Path>) -> Result<(), IoError> {
    let path = path.as_ref();
    if foam::is_polymesh_path(path) {
        return Ok(());
    }
    let name = path.display().to_string();
    match Format::from_path(path).ok() {
        Some(Format::Cgns) if !cgns::AVAILABLE => Err(IoError::CgnsUnavailable { file: name }),
        Some(Format::Vtu | Format::Vtk | Format::Msh | Format::Su2 | Format::Ugrid | Format::Cgns) => Ok(()),
        _ => Err(IoError::UnknownExtension {
            file: name,
            ext: path.extension().and_then(|e| e.to_str()).unwrap_or("").to_string(),
            expected: WRITE_VOLUME_EXTS,
        }),
    }
}

/// Writes a surface; the extension picks the format (`.stl` binary or ASCII per
/// [`WriteOptions::binary`], `.obj`, `.vtu`, `.vtk`, `.msh`). Atomic.
pub fn write_surface(path: impl AsRef<Path>, surf: &SurfaceMesh, opts: &WriteOptions) -> Result<(), IoError> {
    let path = path.as_ref();
    let name = path.display().to_string();
    let vol = common::surface_as_volume(surf);
    validate(&name, &vol)?;
    match Format::from_path(path).ok() {
        Some(Format::Stl) if opts.binary => atomic_write(path, |w| stl::write_stl_binary(w, surf)),
        Some(Format::Stl) => atomic_write(path, |w| stl::write_stl_ascii(w, surf)),
        Some(Format::Obj) => atomic_write(path, |w| obj::write_obj(w, surf)),
        Some(Format::Vtu) => atomic_write(path, |w| vtu::write_vtu(w, &vol, opts)),
        Some(Format::Vtk) => atomic_write(path, |w| vtk::write_vtk(w, &vol, opts)),
        Some(Format::Msh) => atomic_write(path, |w| msh::write_msh(w, &vol, opts.msh_version)),
        _ => Err(IoError::UnknownExtension {
            file: name,
            ext: path.extension().and_then(|e| e.to_str()).unwrap_or("").to_string(),
            expected: WRITE_SURFACE_EXTS,
        }),
    }
}

/// Writes a point set with per-point fields as an ASCII VTU (one vertex cell per point), for
/// marking nodes in ParaView. Every field must have one value per point. Atomic.
pub fn write_points_vtu(
    path: impl AsRef<Path>,
    points: &[[f64; 3]],
    fields: &[(&str, Vec<f64>)],
) -> Result<(), IoError> {
    let path = path.as_ref();
    let file = path.display().to_string();
    if let Some((name, v)) = fields.iter().find(|(_, v)| v.len() != points.len()) {
        return Err(IoError::Mesh {
            file,
            msg: format!("field {name} has {} values for {} points", v.len(), points.len()),
        });
    }
    if let Some(i) = points.iter().position(|p| p.iter().any(|c| !c.is_finite())) {
        return Err(IoError::Mesh { file, msg: format!("point {i} has a non-finite coordinate") });
    }
    atomic_write(path, |w| vtu::write_points_vtu(w, points, fields))
}

/// Writes a surface as a VTU (triangles with cell data `patch`). Atomic.
pub fn write_surface_vtu(path: impl AsRef<Path>, surf: &SurfaceMesh, opts: &WriteOptions) -> Result<(), IoError> {
    let path = path.as_ref();
    let vol = common::surface_as_volume(surf);
    validate(&path.display().to_string(), &vol)?;
    atomic_write(path, |w| vtu::write_vtu(w, &vol, opts))
}
