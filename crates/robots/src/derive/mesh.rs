//! Mesh vertices from STL (binary and ASCII) and Wavefront OBJ bytes: all a bounding box needs.

use kinematics::glam::DVec3;
use thiserror::Error;

/// The most vertices read from one mesh (a bounding box needs no more; bigger files are refused
/// rather than read into memory).
pub const MAX_MESH_VERTICES: usize = 4_000_000;

/// Why a mesh could not be read.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum MeshError {
    /// The file name's extension is not one this reader knows.
    #[error("mesh `{file}` is not STL or OBJ (by its extension); convert it to STL or OBJ")]
    UnsupportedFormat {
        /// The file as the URDF names it.
        file: String,
    },
    /// The bytes are not what the extension says.
    #[error("mesh `{file}` is not a valid {format} file: {reason}")]
    Malformed {
        /// The file.
        file: String,
        /// `STL` or `OBJ`.
        format: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// A binary STL shorter (or longer) than its triangle count says.
    #[error("mesh `{file}` is truncated: its header promises {expected} bytes, it has {got}")]
    Truncated {
        /// The file.
        file: String,
        /// Bytes the header implies.
        expected: u64,
        /// Bytes present.
        got: u64,
    },
    /// The mesh holds no vertex.
    #[error("mesh `{file}` has no vertices")]
    Empty {
        /// The file.
        file: String,
    },
    /// The mesh holds more vertices than [`MAX_MESH_VERTICES`].
    #[error("mesh `{file}` has more than {max} vertices")]
    TooLarge {
        /// The file.
        file: String,
        /// The limit.
        max: usize,
    },
}

/// The vertices of a mesh; the format is chosen by `file`'s extension (`.stl`, `.obj`, any case).
///
/// # Errors
/// A [`MeshError`] naming `file`.
pub fn mesh_vertices(file: &str, bytes: &[u8]) -> Result<Vec<DVec3>, MeshError> {
    let lower = file.to_ascii_lowercase();
    let vertices = if lower.ends_with(".stl") {
        stl_vertices(file, bytes)?
    } else if lower.ends_with(".obj") {
        obj_vertices(file, bytes)?
    } else {
        return Err(MeshError::UnsupportedFormat { file: file.into() });
    };
    if vertices.is_empty() {
        return Err(MeshError::Empty { file: file.into() });
    }
    if let Some(bad) = vertices.iter().find(|v| !v.is_finite()) {
        return Err(MeshError::Malformed {
            file: file.into(),
            format: if lower.ends_with(".stl") {
                "STL"
            } else {
                "OBJ"
            },
            reason: format!("a vertex is not finite ({bad})"),
        });
    }
    Ok(vertices)
}

fn malformed(file: &str, format: &'static str, reason: impl Into<String>) -> MeshError {
    MeshError::Malformed {
        file: file.into(),
        format,
        reason: reason.into(),
    }
}

fn stl_vertices(file: &str, bytes: &[u8]) -> Result<Vec<DVec3>, MeshError> {
    let head = bytes.iter().take(512).copied().collect::<Vec<_>>();
    let text_head = String::from_utf8_lossy(&head);
    let looks_ascii = text_head.trim_start().starts_with("solid")
        && std::str::from_utf8(bytes).is_ok_and(|t| t.contains("facet") || t.contains("endsolid"));
    if looks_ascii {
        return ascii_stl(file, bytes);
    }
    if bytes.len() < 84 {
        return Err(MeshError::Truncated {
            file: file.into(),
            expected: 84,
            got: bytes.len() as u64,
        });
    }
    let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]);
    let expected = 84 + 50 * u64::from(count);
    if bytes.len() as u64 != expected {
        return Err(MeshError::Truncated {
            file: file.into(),
            expected,
            got: bytes.len() as u64,
        });
    }
    let count = count as usize;
    if count.saturating_mul(3) > MAX_MESH_VERTICES {
        return Err(MeshError::TooLarge {
            file: file.into(),
            max: MAX_MESH_VERTICES,
        });
    }
    let mut out = Vec::with_capacity(count * 3);
    for t in 0..count {
        let facet = &bytes[84 + 50 * t..84 + 50 * (t + 1)];
        for v in 0..3 {
            let at = 12 + 12 * v;
            let f = |k: usize| {
                let s = at + 4 * k;
                f64::from(f32::from_le_bytes([
                    facet[s],
                    facet[s + 1],
                    facet[s + 2],
                    facet[s + 3],
                ]))
            };
            out.push(DVec3::new(f(0), f(1), f(2)));
        }
    }
    Ok(out)
}

fn ascii_stl(file: &str, bytes: &[u8]) -> Result<Vec<DVec3>, MeshError> {
    let text = std::str::from_utf8(bytes).map_err(|_| malformed(file, "STL", "not UTF-8"))?;
    let mut out = Vec::new();
    let mut ended = false;
    for (n, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("vertex") => {
                let mut xyz = [0.0; 3];
                for value in &mut xyz {
                    *value = words.next().and_then(|w| w.parse().ok()).ok_or_else(|| {
                        malformed(
                            file,
                            "STL",
                            format!("line {}: a vertex needs three numbers", n + 1),
                        )
                    })?;
                }
                if out.len() >= MAX_MESH_VERTICES {
                    return Err(MeshError::TooLarge {
                        file: file.into(),
                        max: MAX_MESH_VERTICES,
                    });
                }
                out.push(DVec3::from_array(xyz));
            }
            Some("endsolid") => ended = true,
            _ => {}
        }
    }
    if !ended {
        return Err(malformed(
            file,
            "STL",
            "no `endsolid`: the file is truncated",
        ));
    }
    Ok(out)
}

fn obj_vertices(file: &str, bytes: &[u8]) -> Result<Vec<DVec3>, MeshError> {
    let text = std::str::from_utf8(bytes).map_err(|_| malformed(file, "OBJ", "not UTF-8 text"))?;
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        if words.next() == Some("v") {
            let mut xyz = [0.0; 3];
            for value in &mut xyz {
                *value = words.next().and_then(|w| w.parse().ok()).ok_or_else(|| {
                    malformed(
                        file,
                        "OBJ",
                        format!("line {}: a vertex needs three numbers", n + 1),
                    )
                })?;
            }
            if out.len() >= MAX_MESH_VERTICES {
                return Err(MeshError::TooLarge {
                    file: file.into(),
                    max: MAX_MESH_VERTICES,
                });
            }
            out.push(DVec3::from_array(xyz));
        }
    }
    Ok(out)
}

/// The triangles of a mesh file, for drawing it: an STL's facets, an OBJ's faces (polygons
/// fanned from their first corner; `f a`, `a/b`, `a//c`, `a/b/c` and negative indices), at
/// most [`MAX_MESH_VERTICES`] corners in all.
///
/// # Errors
/// As [`mesh_vertices`]; an OBJ face naming a vertex the file lacks is
/// [`MeshError::Malformed`].
pub fn mesh_triangles(file: &str, bytes: &[u8]) -> Result<Vec<[DVec3; 3]>, MeshError> {
    let vertices = mesh_vertices(file, bytes)?;
    if !file.to_ascii_lowercase().ends_with(".obj") {
        return Ok(vertices
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect());
    }
    // `mesh_vertices` has checked the text and its vertices; the faces remain.
    let text = std::str::from_utf8(bytes).map_err(|_| malformed(file, "OBJ", "not UTF-8 text"))?;
    let mut out: Vec<[DVec3; 3]> = Vec::new();
    let mut seen = 0usize;
    for (n, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => seen += 1,
            Some("f") => {
                let mut corners = Vec::new();
                for word in words {
                    let index: i64 = word
                        .split('/')
                        .next()
                        .and_then(|i| i.parse().ok())
                        .ok_or_else(|| {
                            malformed(file, "OBJ", format!("line {}: a bad face index", n + 1))
                        })?;
                    let at = match index {
                        i if i > 0 => usize::try_from(i - 1).ok(),
                        i if i < 0 => seen.checked_sub(usize::try_from(-i).unwrap_or(usize::MAX)),
                        _ => None,
                    };
                    let vertex = at.and_then(|k| vertices.get(k)).ok_or_else(|| {
                        malformed(
                            file,
                            "OBJ",
                            format!("line {}: face index {index} names no vertex", n + 1),
                        )
                    })?;
                    corners.push(*vertex);
                }
                for k in 1..corners.len().saturating_sub(1) {
                    if 3 * (out.len() + 1) > MAX_MESH_VERTICES {
                        return Err(MeshError::TooLarge {
                            file: file.into(),
                            max: MAX_MESH_VERTICES,
                        });
                    }
                    out.push([corners[0], corners[k], corners[k + 1]]);
                }
            }
            _ => {}
        }
    }
    Ok(out)
}

/// A binary STL of triangles (for tests and the test robots' generated meshes).
pub fn binary_stl(triangles: &[[DVec3; 3]]) -> Vec<u8> {
    let mut out = vec![0u8; 80];
    out[..22].copy_from_slice(b"reachlab generated STL");
    out.extend_from_slice(&(triangles.len() as u32).to_le_bytes());
    for t in triangles {
        let normal = (t[1] - t[0]).cross(t[2] - t[0]).normalize_or_zero();
        for v in std::iter::once(normal).chain(t.iter().copied()) {
            for c in v.to_array() {
                out.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&[0, 0]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri() -> [DVec3; 3] {
        [DVec3::ZERO, DVec3::X, DVec3::new(0.0, 1.0, 2.0)]
    }

    #[test]
    fn triangles_of_stl_facets_and_obj_faces() {
        let stl = mesh_triangles("a.stl", &binary_stl(&[tri(), tri()])).unwrap();
        assert_eq!(stl.len(), 2);
        assert_eq!(stl[0][1], DVec3::X);
        let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1/1/1 2//2 3 4\nf -1 -2 -3\n";
        let t = mesh_triangles("a.obj", obj.as_bytes()).unwrap();
        assert_eq!(t.len(), 3, "a quad fanned in two, and a triangle");
        assert_eq!(t[1], [DVec3::ZERO, DVec3::new(1.0, 1.0, 0.0), DVec3::Y]);
        assert_eq!(t[2][0], DVec3::Y);
        assert!(mesh_triangles("a.obj", b"v 0 0 0\nf 1 2 3\n").is_err());
    }

    #[test]
    fn binary_round_trip_and_truncation() {
        let bytes = binary_stl(&[tri(), tri()]);
        let v = mesh_vertices("a.STL", &bytes).unwrap();
        assert_eq!(v.len(), 6);
        assert_eq!(v[2], DVec3::new(0.0, 1.0, 2.0));
        let e = mesh_vertices("a.stl", &bytes[..bytes.len() - 7]).unwrap_err();
        assert!(matches!(e, MeshError::Truncated { .. }), "{e}");
        assert!(e.to_string().contains("a.stl"));
    }

    #[test]
    fn ascii_stl_and_obj() {
        let stl = "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid x\n";
        assert_eq!(mesh_vertices("m.stl", stl.as_bytes()).unwrap().len(), 3);
        let cut = &stl[..stl.find("endloop").unwrap()];
        assert!(mesh_vertices("m.stl", cut.as_bytes()).is_err());
        let obj = "# cube\nv 0 0 0\nv 1 2 3\nvn 0 0 1\nf 1 2 1\n";
        assert_eq!(
            mesh_vertices("m.obj", obj.as_bytes()).unwrap()[1],
            DVec3::new(1.0, 2.0, 3.0)
        );
        assert!(matches!(
            mesh_vertices("m.dae", b"<COLLADA/>"),
            Err(MeshError::UnsupportedFormat { .. })
        ));
        assert!(matches!(
            mesh_vertices("m.obj", b"f 1 2 3\n"),
            Err(MeshError::Empty { .. })
        ));
    }
}
