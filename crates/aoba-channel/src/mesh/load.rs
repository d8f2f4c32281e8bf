//! Loading a mesh scene: the plan of the scene file, then every shape's
//! mesh file read, placed by its `to_world` and checked in parallel
//! (rayon), then the shapes joined in document order, so the result (and
//! the error reported first, that of the earliest bad shape) does not
//! depend on the thread count.

use super::mitsuba::{plan, ShapePlan, Source};
use super::triangle_mesh::{check_triangles, check_vertices, TriangleMesh};
use crate::error::{ChannelError, Result};
use crate::limits::{
    MAX_MESH_FILE_BYTES, MAX_MESH_TOTAL_BYTES, MAX_MESH_TRIANGLES, MAX_MESH_VERTICES,
    MAX_SCENE_XML_BYTES,
};
use crate::mesh::model::{MeshScene, MeshTriangle};
use rayon::prelude::*;
use std::path::Path;

impl MeshScene {
    /// Load a Mitsuba 3 scene file as Sionna RT 2.2 reads it, validated.
    ///
    /// Accepted:
    /// - `<shape type="ply">` and `type="obj"` with `<string name="filename">`
    ///   relative to the file's folder (PLY ascii or binary, either byte
    ///   order; `x`, `y`, `z` float or double, other vertex properties
    ///   skipped; faces `vertex_indices` or `vertex_index`, polygons split
    ///   into fans), `rectangle` (`[-1, 1]^2` at `z = 0`) and `cube`
    ///   (`[-1, 1]^3`), each with an optional `<transform name="to_world">`
    ///   of `translate`, `scale`, `rotate` (axis, degrees) and `matrix`
    ///   (16 values, row-major) steps, each multiplying from the left.
    /// - `<bsdf type="itu-radio-material">` with `type` and `thickness`
    ///   (default [`crate::SIONNA_DEFAULT_THICKNESS_M`]),
    ///   `<bsdf type="radio-material">` with `relative_permittivity`,
    ///   `conductivity` and `thickness`, and, converted as Sionna does, a
    ///   bsdf of any type (e.g. Blender's `twosided`) with id
    ///   `mat-itu_<type>` or `itu_<type>`; at the top level or inside a
    ///   shape, or by `<ref id=".." name="bsdf"/>`. `scattering_coefficient`
    ///   must be 0; colours are ignored.
    /// - Object names as Sionna's: the shape id without a leading `mesh-`;
    ///   without an id, the mesh file's stem, or `no-name-<k>` for the k-th
    ///   rectangle or cube without one.
    /// - `face_normals`, `flip_normals`, `flip_tex_coords`, `<emitter>`s and
    ///   the top-level `integrator`, `sensor`, `emitter`, `film`, `sampler`,
    ///   `rfilter` are ignored.
    ///
    /// Refused, with an error naming the file and the element (shape id,
    /// line): malformed XML or a DTD; `$parameters`, `<default>`,
    /// `<include>` or any other element; unknown shape types, properties or
    /// attributes; a shape without a material or with two; a bsdf that is
    /// not a radio material or has no id; an unknown ITU type; a missing,
    /// cut or malformed mesh file; a header whose counts the file cannot
    /// hold; non-finite coordinates or beyond
    /// [`crate::limits::MAX_COORDINATE_M`]; out-of-range indices;
    /// degenerate triangles (none of Sionna's own scenes has one, so they
    /// are refused rather than dropped); duplicate ids or object names;
    /// more than the mesh limits of [`crate::limits`] (file sizes, shapes,
    /// triangles, vertices).
    pub fn from_file(path: &Path) -> Result<MeshScene> {
        let bytes = read_capped(path, MAX_SCENE_XML_BYTES)?;
        let origin = path.display().to_string();
        let text = String::from_utf8(bytes).map_err(|e| ChannelError::Format {
            path: origin.clone(),
            message: format!("not UTF-8 text: {}", e.utf8_error()),
        })?;
        let dir = path.parent().unwrap_or(Path::new(""));
        Self::from_xml_str(&text, dir, &origin)
    }

    /// Load a scene from the text of its file; mesh file names are relative
    /// to `dir` and `origin` names the file in errors (and, its stem, the
    /// scene).
    pub fn from_xml_str(text: &str, dir: &Path, origin: &str) -> Result<MeshScene> {
        let plan = plan(text, origin, dir)?;

        // Sizes first, so that the meshes read together stay bounded.
        let sizes: Vec<Result<u64>> = plan.shapes.par_iter().map(file_size).collect();
        let mut total = 0u64;
        for (s, size) in plan.shapes.iter().zip(sizes) {
            total += size?;
            if total > MAX_MESH_TOTAL_BYTES {
                return Err(ChannelError::Format {
                    path: origin.to_string(),
                    message: format!(
                        "{}: the mesh files so far take {total} bytes, more than the limit of \
                         {MAX_MESH_TOTAL_BYTES} for a scene",
                        s.label
                    ),
                });
            }
        }
        let meshes: Vec<Result<TriangleMesh>> = plan.shapes.par_iter().map(load_shape).collect();

        let name = Path::new(origin)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| origin.to_string());
        let mut scene = MeshScene {
            name,
            origin: origin.to_string(),
            vertices: Vec::new(),
            triangles: Vec::new(),
            objects: Vec::with_capacity(plan.shapes.len()),
            materials: plan.materials,
        };
        for (object, (s, mesh)) in plan.shapes.iter().zip(meshes).enumerate() {
            let mesh = mesh?;
            let base = scene.vertices.len();
            if base + mesh.vertices.len() > MAX_MESH_VERTICES
                || scene.triangles.len() + mesh.triangles.len() > MAX_MESH_TRIANGLES
            {
                return Err(ChannelError::Format {
                    path: origin.to_string(),
                    message: format!(
                        "{}: with this shape the scene has more than the limit of \
                         {MAX_MESH_TRIANGLES} triangles or {MAX_MESH_VERTICES} vertices",
                        s.label
                    ),
                });
            }
            scene.vertices.extend_from_slice(&mesh.vertices);
            scene
                .triangles
                .extend(mesh.triangles.iter().map(|t| MeshTriangle {
                    v: t.map(|k| k + base as u32),
                    object: object as u32,
                    material: s.material,
                }));
            scene.objects.push(s.name.clone());
        }
        scene.validate()?;
        Ok(scene)
    }
}

/// The size of a shape's mesh file (0 for a rectangle or cube), checked.
fn file_size(s: &ShapePlan) -> Result<u64> {
    let (Source::Ply(path) | Source::Obj(path)) = &s.source else {
        return Ok(0);
    };
    let meta = std::fs::metadata(path)
        .map_err(|e| shape_error(s, path, format!("cannot read it: {e}")))?;
    if !meta.is_file() {
        return Err(shape_error(s, path, "not a file".to_string()));
    }
    if meta.len() > MAX_MESH_FILE_BYTES {
        return Err(shape_error(
            s,
            path,
            format!(
                "{} bytes, more than the limit of {MAX_MESH_FILE_BYTES} for a mesh file",
                meta.len()
            ),
        ));
    }
    Ok(meta.len())
}

/// A shape's triangles in scene coordinates, checked.
fn load_shape(s: &ShapePlan) -> Result<TriangleMesh> {
    let (mut mesh, file) = match &s.source {
        Source::Rectangle => (TriangleMesh::rectangle(), None),
        Source::Cube => (TriangleMesh::cube(), None),
        Source::Ply(path) | Source::Obj(path) => {
            let bytes = read_capped(path, MAX_MESH_FILE_BYTES).map_err(|e| match e {
                ChannelError::Io { error, .. } => {
                    shape_error(s, path, format!("cannot read it: {error}"))
                }
                ChannelError::Format { message, .. } => shape_error(s, path, message),
                other => other,
            })?;
            let parsed = match &s.source {
                Source::Ply(_) => super::ply::read_ply(&bytes),
                _ => super::obj::read_obj(&bytes),
            };
            (parsed.map_err(|m| shape_error(s, path, m))?, Some(path))
        }
    };
    if !s.to_world.is_identity() {
        for v in &mut mesh.vertices {
            *v = s.to_world.apply(*v);
        }
    }
    let checked = check_vertices(&mesh.vertices)
        .and_then(|()| check_triangles(&mesh.vertices, &mesh.triangles));
    if let Err(m) = checked {
        return Err(match file {
            Some(path) => shape_error(s, path, m),
            None => ChannelError::Format {
                path: s.label.clone(),
                message: m,
            },
        });
    }
    Ok(mesh)
}

/// An error in the mesh file `path` of shape `s`.
fn shape_error(s: &ShapePlan, path: &Path, message: String) -> ChannelError {
    ChannelError::Format {
        path: path.display().to_string(),
        message: format!("{}: {message}", s.label),
    }
}

/// The bytes of `path`, refused beyond `cap` bytes (checked on the size
/// and again while reading, in case the file grows): [`crate::limits::read_capped`].
fn read_capped(path: &Path, cap: u64) -> Result<Vec<u8>> {
    crate::limits::read_capped(path, cap, "scene or mesh file").map_err(|error| {
        if error.kind() == std::io::ErrorKind::FileTooLarge {
            ChannelError::Format {
                path: path.display().to_string(),
                message: error.to_string(),
            }
        } else {
            ChannelError::Io {
                path: path.to_path_buf(),
                error,
            }
        }
    })
}
