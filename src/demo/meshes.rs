//! Visual meshes for imported robots: STL files (binary and ASCII) parsed into flat triangle
//! lists, kept by file name so that a URDF's `package://…/meshes/link_0.0.STL` finds the file
//! the user dropped as `link_0.0.STL`. GPU-free; the renderer uploads what is here.

use std::collections::HashMap;

use glam::Vec3;

use crate::error::{Error, Result};

/// The most triangles one mesh may have (a bound on memory: 36 bytes each on the GPU).
pub const MAX_TRIANGLES: usize = 2_000_000;

/// A triangle soup: three vertices a triangle, each with the triangle's unit normal.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    /// Positions, in the file's units (three per triangle).
    pub positions: Vec<[f32; 3]>,
    /// The face normal of each vertex's triangle.
    pub normals: Vec<[f32; 3]>,
}

impl TriMesh {
    /// Number of triangles.
    #[must_use]
    pub fn triangles(&self) -> usize {
        self.positions.len() / 3
    }

    fn push(&mut self, v: [Vec3; 3]) {
        // The normal from the vertices (files' stored normals are often zero or stale).
        let n = (v[1] - v[0])
            .cross(v[2] - v[0])
            .try_normalize()
            .unwrap_or(Vec3::Z);
        for p in v {
            self.positions.push(p.to_array());
            self.normals.push(n.to_array());
        }
    }
}

fn mesh_error(file: &str, reason: impl Into<String>) -> Error {
    Error::Mesh {
        at: file.to_string(),
        reason: reason.into(),
    }
}

/// Parses an STL file, binary or ASCII; `file` names it in errors.
pub fn parse_stl(file: &str, bytes: &[u8]) -> Result<TriMesh> {
    let binary_len = |n: usize| 84 + 50 * n;
    let count = (bytes.len() >= 84)
        .then(|| u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize);
    match count {
        // A binary file's size is exactly what its count says, even when its header begins
        // with "solid" (many exporters write that).
        Some(n) if bytes.len() == binary_len(n) => parse_binary(file, bytes, n),
        _ if bytes.trim_ascii_start().starts_with(b"solid") => parse_ascii(file, bytes),
        Some(n) => Err(mesh_error(
            file,
            format!(
                "not an STL file: {} bytes, but a binary STL of {n} triangles has {} and the text does not begin with \"solid\"",
                bytes.len(),
                binary_len(n)
            ),
        )),
        None => Err(mesh_error(
            file,
            format!("not an STL file: {} bytes is shorter than a binary STL header", bytes.len()),
        )),
    }
}

fn parse_binary(file: &str, bytes: &[u8], n: usize) -> Result<TriMesh> {
    if n > MAX_TRIANGLES {
        return Err(mesh_error(
            file,
            format!("{n} triangles, more than the {MAX_TRIANGLES} accepted"),
        ));
    }
    let mut mesh = TriMesh::default();
    for (t, rec) in bytes[84..].chunks_exact(50).enumerate() {
        let f = |i: usize| {
            let o = 12 + 4 * i;
            f32::from_le_bytes([rec[o], rec[o + 1], rec[o + 2], rec[o + 3]])
        };
        let v = [0, 1, 2].map(|k| Vec3::new(f(3 * k), f(3 * k + 1), f(3 * k + 2)));
        if !v.iter().all(|p| p.is_finite()) {
            return Err(mesh_error(
                file,
                format!("triangle {t} has a vertex that is not a finite number"),
            ));
        }
        mesh.push(v);
    }
    Ok(mesh)
}

fn parse_ascii(file: &str, bytes: &[u8]) -> Result<TriMesh> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| mesh_error(file, format!("an ASCII STL must be text: {e}")))?;
    let mut mesh = TriMesh::default();
    let mut corner: Vec<Vec3> = Vec::with_capacity(3);
    for (line_no, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("vertex") => {
                let xyz: Vec<f32> = words.filter_map(|w| w.parse().ok()).collect();
                let [x, y, z] = xyz[..] else {
                    return Err(mesh_error(
                        file,
                        format!("line {}: a vertex needs three numbers", line_no + 1),
                    ));
                };
                let p = Vec3::new(x, y, z);
                if !p.is_finite() {
                    return Err(mesh_error(
                        file,
                        format!("line {}: the vertex is not finite", line_no + 1),
                    ));
                }
                corner.push(p);
            }
            Some("endloop") => {
                if corner.len() != 3 {
                    return Err(mesh_error(
                        file,
                        format!(
                            "line {}: a facet needs 3 vertices, got {}",
                            line_no + 1,
                            corner.len()
                        ),
                    ));
                }
                mesh.push([corner[0], corner[1], corner[2]]);
                corner.clear();
                if mesh.triangles() > MAX_TRIANGLES {
                    return Err(mesh_error(
                        file,
                        format!("more than the {MAX_TRIANGLES} triangles accepted"),
                    ));
                }
            }
            _ => {}
        }
    }
    if mesh.triangles() == 0 {
        return Err(mesh_error(file, "no facet in this ASCII STL"));
    }
    Ok(mesh)
}

/// The key a mesh is found by: its file name without directories, lower case.
#[must_use]
pub fn mesh_key(file: &str) -> String {
    file.rsplit(['/', '\\'])
        .next()
        .unwrap_or(file)
        .to_lowercase()
}

/// The meshes loaded so far, by [`mesh_key`]. Indices never change once given, so the renderer
/// can upload new meshes as they come.
#[derive(Clone, Debug, Default)]
pub struct MeshLibrary {
    keys: HashMap<String, usize>,
    meshes: Vec<TriMesh>,
}

impl MeshLibrary {
    /// Parses and keeps an STL file (a file of the same name replaces the older one); returns
    /// its number of triangles.
    pub fn add(&mut self, file: &str, bytes: &[u8]) -> Result<usize> {
        let mesh = parse_stl(file, bytes)?;
        let n = mesh.triangles();
        // A new index even for a name seen before: indices the renderer uploaded stay valid.
        self.meshes.push(mesh);
        self.keys.insert(mesh_key(file), self.meshes.len() - 1);
        Ok(n)
    }

    /// The index of the mesh a URDF's file name refers to.
    #[must_use]
    pub fn find(&self, file: &str) -> Option<usize> {
        self.keys.get(&mesh_key(file)).copied()
    }

    /// Every mesh, by index.
    #[must_use]
    pub fn meshes(&self) -> &[TriMesh] {
        &self.meshes
    }

    /// Number of distinct file names held.
    #[must_use]
    pub fn len(&self) -> usize {
        self.keys.len()
    }

    /// Whether no mesh is held.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.keys.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn binary(tris: &[[[f32; 3]; 3]], header: &[u8]) -> Vec<u8> {
        let mut out = vec![0u8; 80];
        out[..header.len()].copy_from_slice(header);
        out.extend_from_slice(&(tris.len() as u32).to_le_bytes());
        for t in tris {
            out.extend_from_slice(&[0u8; 12]);
            for v in t {
                for c in v {
                    out.extend_from_slice(&c.to_le_bytes());
                }
            }
            out.extend_from_slice(&[0u8; 2]);
        }
        out
    }

    const TRI: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

    #[test]
    fn binary_and_ascii_give_the_same_triangles() {
        let b = parse_stl("a.stl", &binary(&[TRI, TRI], b"solid but binary")).unwrap();
        let text = "solid t\n facet normal 0 0 0\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n  endloop\n endfacet\nendsolid t\n";
        let a = parse_stl("a.stl", text.as_bytes()).unwrap();
        assert_eq!(b.triangles(), 2);
        assert_eq!(a.triangles(), 1);
        assert_eq!(a.positions[..], b.positions[..3]);
        // The normal from the vertices, not the file's zero.
        assert_eq!(a.normals[0], [0.0, 0.0, 1.0]);
    }

    #[test]
    fn bad_files_are_named_errors() {
        for (bytes, want) in [
            (b"abc".to_vec(), "shorter"),
            (vec![7u8; 200], "not an STL"),
            (b"solid x\n vertex 1 2\n".to_vec(), "three numbers"),
            (b"solid x\nendsolid\n".to_vec(), "no facet"),
        ] {
            let e = parse_stl("hand/link.stl", &bytes).unwrap_err();
            assert_eq!(e.at(), "hand/link.stl");
            assert!(e.to_string().contains(want), "{e}");
        }
        let mut nan = binary(&[TRI], b"");
        nan[84 + 12..84 + 16].copy_from_slice(&f32::NAN.to_le_bytes());
        assert!(parse_stl("n.stl", &nan).is_err());
    }

    #[test]
    fn urdf_names_find_dropped_files() {
        let mut lib = MeshLibrary::default();
        lib.add("link_0.0.STL", &binary(&[TRI], b"")).unwrap();
        assert_eq!(
            lib.find("package://allegro_hand_description/meshes/link_0.0.STL"),
            Some(0)
        );
        assert_eq!(lib.find("meshes\\LINK_0.0.stl"), Some(0));
        assert_eq!(lib.find("link_1.0.STL"), None);
    }
}
