//! The URDF's meshes for the 3D replay: each `<mesh filename=…>` resolved (relative to the
//! URDF, `file://`, or `package://` under the package directories), read (binary or ASCII
//! STL, or Collada's triangles, polylists and polygons with their scene's node transforms,
//! unit and up axis), and simplified by vertex clustering to at most [`MAX_TRIANGLES`] triangles, so that a
//! robot of a hundred meshes stays a few megabytes in the report. A mesh that does not resolve
//! or does not read is drawn as a box, and the scene says why.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use serde::Serialize;

/// The most triangles a mesh keeps in the report.
pub const MAX_TRIANGLES: usize = 3000;
/// The finest clustering cell (m): vertices closer than this merge.
const FINEST_CELL: f64 = 1e-3;
/// The most triangles a file may declare (a binary STL's count is read before its data).
const MAX_FILE_TRIANGLES: usize = 20_000_000;

/// One mesh, in its file's units before the URDF's scale.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshData {
    /// The file, as the URDF names it.
    pub uri: String,
    /// Vertex positions `x y z`, flattened, rounded to 0.1 mm.
    pub positions: Vec<f64>,
    /// Triangles as three vertex indices each, flattened.
    pub indices: Vec<u32>,
    /// The triangles of the file.
    pub triangles_in_file: usize,
}

/// Why a mesh is drawn as a box.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshProblem {
    /// The file, as the URDF names it.
    pub uri: String,
    /// What went wrong.
    pub problem: String,
}

/// The directories `package://` URIs are looked up in: `SOT_PACKAGE_PATH`, then
/// `ROS_PACKAGE_PATH` (each a `:`-separated list), then the URDF's folder and its ancestors.
pub fn package_dirs(urdf: &Path) -> Vec<PathBuf> {
    let mut dirs = Vec::new();
    for var in ["SOT_PACKAGE_PATH", "ROS_PACKAGE_PATH"] {
        if let Some(value) = std::env::var_os(var) {
            dirs.extend(std::env::split_paths(&value).filter(|p| !p.as_os_str().is_empty()));
        }
    }
    if let Some(folder) = urdf.parent() {
        dirs.extend(folder.ancestors().map(Path::to_path_buf));
    }
    dirs
}

/// The file a URDF's mesh `uri` names, for a URDF at `urdf`: `package://NAME/PATH` is
/// `DIR/NAME/PATH` in the first of `packages` where it exists (`package:///PATH`, as
/// example-robot-data writes, is `DIR/PATH`); `file://PATH` is `PATH`; anything else is
/// relative to the URDF's folder.
pub fn resolve(uri: &str, urdf: &Path, packages: &[PathBuf]) -> Result<PathBuf, String> {
    if let Some(rest) = uri.strip_prefix("package://") {
        let rest = rest.trim_start_matches('/');
        return packages
            .iter()
            .map(|dir| dir.join(rest))
            .find(|path| path.is_file())
            .ok_or_else(|| {
                format!(
                    "`{rest}` is in none of the package directories (set SOT_PACKAGE_PATH or \
                     ROS_PACKAGE_PATH to the folder that holds it)"
                )
            });
    }
    let path = match uri.strip_prefix("file://") {
        Some(path) => PathBuf::from(path),
        None => urdf.parent().unwrap_or(Path::new(".")).join(uri),
    };
    if path.is_file() {
        Ok(path)
    } else {
        Err(format!("no file `{}`", path.display()))
    }
}

/// The triangles of an STL file, binary or ASCII, as nine coordinates each.
pub fn read_stl(bytes: &[u8]) -> Result<Vec<[f32; 9]>, String> {
    // A binary STL is 84 bytes of header and count then 50 bytes a triangle; an ASCII one
    // starts with `solid` (some binary files do too, so the size decides).
    if bytes.len() >= 84 {
        let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if count <= MAX_FILE_TRIANGLES && bytes.len() == 84 + 50 * count {
            let mut triangles = Vec::with_capacity(count);
            for k in 0..count {
                let record = &bytes[84 + 50 * k..84 + 50 * (k + 1)];
                let mut t = [0f32; 9];
                for (i, value) in t.iter_mut().enumerate() {
                    let at = 12 + 4 * i;
                    *value = f32::from_le_bytes([
                        record[at],
                        record[at + 1],
                        record[at + 2],
                        record[at + 3],
                    ]);
                }
                triangles.push(t);
            }
            return Ok(triangles);
        }
    }
    let text = std::str::from_utf8(bytes).map_err(|_| {
        "neither a binary STL (its size does not match its count) nor text".to_string()
    })?;
    if !text.trim_start().starts_with("solid") {
        return Err("neither a binary STL (its size does not match its count) nor an ASCII one (no `solid`)".into());
    }
    let mut triangles = Vec::new();
    let mut vertices: Vec<f32> = Vec::with_capacity(9);
    for (number, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        if words.next() != Some("vertex") {
            continue;
        }
        for _ in 0..3 {
            let value = words
                .next()
                .and_then(|w| w.parse::<f32>().ok())
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("line {}: a vertex needs three numbers", number + 1))?;
            vertices.push(value);
        }
        if vertices.len() == 9 {
            let mut t = [0f32; 9];
            t.copy_from_slice(&vertices);
            triangles.push(t);
            vertices.clear();
        }
    }
    if !vertices.is_empty() {
        return Err("the last facet has fewer than three vertices".into());
    }
    Ok(triangles)
}

/// Merges the vertices of `triangles` on a grid of `cell` (m, in the file's units scaled by
/// `scale`) and drops the triangles that collapse: the vertex clustering of Rossignac and
/// Borrel. Returns the positions (file units) and indices.
fn cluster(triangles: &[[f32; 9]], cell: f64, scale: f64) -> (Vec<f64>, Vec<u32>) {
    let mut ids: HashMap<[i64; 3], u32> = HashMap::new();
    let mut sums: Vec<[f64; 4]> = Vec::new();
    let mut indices = Vec::new();
    let step = cell / scale.max(1e-12);
    for t in triangles {
        let mut corner = [0u32; 3];
        for (k, id) in corner.iter_mut().enumerate() {
            let p = [t[3 * k] as f64, t[3 * k + 1] as f64, t[3 * k + 2] as f64];
            let key = [
                (p[0] / step).floor() as i64,
                (p[1] / step).floor() as i64,
                (p[2] / step).floor() as i64,
            ];
            *id = *ids.entry(key).or_insert_with(|| {
                sums.push([0.0; 4]);
                (sums.len() - 1) as u32
            });
            let s = &mut sums[*id as usize];
            s[0] += p[0];
            s[1] += p[1];
            s[2] += p[2];
            s[3] += 1.0;
        }
        if corner[0] != corner[1] && corner[1] != corner[2] && corner[0] != corner[2] {
            indices.extend(corner);
        }
    }
    let positions = sums
        .iter()
        .flat_map(|s| (0..3).map(move |k| (s[k] / s[3] * 1e4).round() / 1e4))
        .collect();
    (positions, indices)
}

/// The mesh of `triangles` (the URDF's largest scale factor `scale`), clustered on the finest
/// cell that leaves at most [`MAX_TRIANGLES`] triangles.
pub fn simplify(uri: &str, triangles: &[[f32; 9]], scale: f64) -> MeshData {
    let mut cell = FINEST_CELL;
    loop {
        let (positions, indices) = cluster(triangles, cell, scale);
        if indices.len() / 3 <= MAX_TRIANGLES || cell > 1.0 {
            return MeshData {
                uri: uri.to_string(),
                positions,
                indices,
                triangles_in_file: triangles.len(),
            };
        }
        cell *= 1.5;
    }
}

/// A 4 × 4 transform, row-major.
type Transform = [[f64; 4]; 4];

const IDENTITY: Transform = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

fn multiply(a: &Transform, b: &Transform) -> Transform {
    let mut c = [[0.0; 4]; 4];
    for (i, row) in c.iter_mut().enumerate() {
        for (j, value) in row.iter_mut().enumerate() {
            *value = (0..4).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

fn numbers(text: &str, what: &str) -> Result<Vec<f64>, String> {
    text.split_whitespace()
        .map(|w| {
            w.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("{what}: `{w}` is not a number"))
        })
        .collect()
}

/// A node's own transform: its `matrix`, `translate`, `rotate` and `scale` children in order.
fn node_transform(node: roxmltree::Node) -> Result<Transform, String> {
    let mut t = IDENTITY;
    for child in node.children().filter(|c| c.is_element()) {
        let values = || numbers(child.text().unwrap_or(""), child.tag_name().name());
        let m = match child.tag_name().name() {
            "matrix" => {
                let v = values()?;
                if v.len() != 16 {
                    return Err("a `matrix` needs 16 numbers".into());
                }
                let mut m = [[0.0; 4]; 4];
                for (k, x) in v.iter().enumerate() {
                    m[k / 4][k % 4] = *x;
                }
                m
            }
            "translate" => {
                let v = values()?;
                if v.len() != 3 {
                    return Err("a `translate` needs 3 numbers".into());
                }
                let mut m = IDENTITY;
                (0..3).for_each(|k| m[k][3] = v[k]);
                m
            }
            "scale" => {
                let v = values()?;
                if v.len() != 3 {
                    return Err("a `scale` needs 3 numbers".into());
                }
                let mut m = IDENTITY;
                (0..3).for_each(|k| m[k][k] = v[k]);
                m
            }
            "rotate" => {
                let v = values()?;
                if v.len() != 4 {
                    return Err("a `rotate` needs an axis and an angle".into());
                }
                let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                if n == 0.0 {
                    IDENTITY
                } else {
                    let (x, y, z) = (v[0] / n, v[1] / n, v[2] / n);
                    let (s, c) = v[3].to_radians().sin_cos();
                    let d = 1.0 - c;
                    [
                        [c + x * x * d, x * y * d - z * s, x * z * d + y * s, 0.0],
                        [y * x * d + z * s, c + y * y * d, y * z * d - x * s, 0.0],
                        [z * x * d - y * s, z * y * d + x * s, c + z * z * d, 0.0],
                        [0.0, 0.0, 0.0, 1.0],
                    ]
                }
            }
            _ => continue,
        };
        t = multiply(&t, &m);
    }
    Ok(t)
}

/// The triangles of one Collada `geometry`'s `mesh`, in its own coordinates: its `triangles`,
/// `polylist` and `polygons` (fanned), through their `VERTEX` input.
fn collada_geometry(geometry: roxmltree::Node, out: &mut Vec<[f64; 9]>) -> Result<(), String> {
    let Some(mesh) = geometry.children().find(|c| c.has_tag_name("mesh")) else {
        return Ok(());
    };
    let id = |node: roxmltree::Node| node.attribute("id").unwrap_or("").to_string();
    let sources: HashMap<String, Vec<f64>> = mesh
        .children()
        .filter(|c| c.has_tag_name("source"))
        .filter_map(|source| {
            let array = source.children().find(|c| c.has_tag_name("float_array"))?;
            Some(numbers(array.text().unwrap_or(""), "float_array").map(|v| (id(source), v)))
        })
        .collect::<Result<_, _>>()?;
    let vertices: HashMap<String, &Vec<f64>> = mesh
        .children()
        .filter(|c| c.has_tag_name("vertices"))
        .filter_map(|v| {
            let input = v
                .children()
                .find(|c| c.has_tag_name("input") && c.attribute("semantic") == Some("POSITION"))?;
            let source = input.attribute("source")?.trim_start_matches('#');
            Some((id(v), sources.get(source)?))
        })
        .collect();
    for primitive in mesh.children().filter(|c| {
        c.has_tag_name("triangles") || c.has_tag_name("polylist") || c.has_tag_name("polygons")
    }) {
        let inputs: Vec<roxmltree::Node> = primitive
            .children()
            .filter(|c| c.has_tag_name("input"))
            .collect();
        let offset = |input: &roxmltree::Node| {
            input
                .attribute("offset")
                .and_then(|o| o.parse::<usize>().ok())
                .unwrap_or(0)
        };
        let stride = inputs.iter().map(|i| offset(i) + 1).max().unwrap_or(1);
        let Some(vertex) = inputs
            .iter()
            .find(|i| i.attribute("semantic") == Some("VERTEX"))
        else {
            continue;
        };
        let source = vertex
            .attribute("source")
            .unwrap_or("")
            .trim_start_matches('#');
        let positions = vertices
            .get(source)
            .copied()
            .or_else(|| sources.get(source))
            .ok_or_else(|| format!("no positions `{source}`"))?;
        let vertex_offset = offset(vertex);
        let point = |index: f64| -> Result<[f64; 3], String> {
            let k = index as usize;
            if index < 0.0 || 3 * k + 2 >= positions.len() {
                return Err(format!("vertex index {index} out of range"));
            }
            Ok([positions[3 * k], positions[3 * k + 1], positions[3 * k + 2]])
        };
        // Each polygon's vertex count: 3 for `triangles`, `vcount` for a `polylist`, one `p`
        // a polygon for `polygons`.
        let mut polygons: Vec<Vec<f64>> = Vec::new();
        let ps: Vec<Vec<f64>> = primitive
            .children()
            .filter(|c| c.has_tag_name("p"))
            .map(|p| numbers(p.text().unwrap_or(""), "p"))
            .collect::<Result<_, _>>()?;
        if primitive.has_tag_name("polygons") {
            polygons = ps;
        } else {
            let indices: Vec<f64> = ps.into_iter().flatten().collect();
            let counts: Vec<usize> = if primitive.has_tag_name("polylist") {
                let vcount = primitive
                    .children()
                    .find(|c| c.has_tag_name("vcount"))
                    .map(|v| numbers(v.text().unwrap_or(""), "vcount"))
                    .transpose()?
                    .unwrap_or_default();
                vcount.iter().map(|&c| c as usize).collect()
            } else {
                vec![3; indices.len() / (3 * stride)]
            };
            let mut at = 0;
            for count in counts {
                let end = at + count * stride;
                if end > indices.len() {
                    return Err("a polygon's indices run past its `p`".into());
                }
                polygons.push(indices[at..end].to_vec());
                at = end;
            }
        }
        for polygon in polygons {
            let corners: Vec<[f64; 3]> = polygon
                .chunks(stride)
                .filter(|c| c.len() == stride)
                .map(|c| point(c[vertex_offset]))
                .collect::<Result<_, _>>()?;
            for k in 1..corners.len().saturating_sub(1) {
                let (a, b, c) = (corners[0], corners[k], corners[k + 1]);
                out.push([a[0], a[1], a[2], b[0], b[1], b[2], c[0], c[1], c[2]]);
            }
        }
    }
    Ok(())
}

/// The triangles of a Collada file in metres and z up: each geometry its visual scene
/// instantiates, through its nodes' transforms (every geometry once, when the file has no
/// scene), scaled by the asset's `unit` and turned from its `up_axis`.
pub fn read_collada(text: &str) -> Result<Vec<[f32; 9]>, String> {
    let document = roxmltree::Document::parse(text).map_err(|e| format!("not XML: {e}"))?;
    let root = document.root_element();
    if !root.has_tag_name("COLLADA") {
        return Err("not a Collada file (no `COLLADA` root)".into());
    }
    let asset = root.children().find(|c| c.has_tag_name("asset"));
    let unit = asset
        .and_then(|a| a.children().find(|c| c.has_tag_name("unit")))
        .and_then(|u| u.attribute("meter"))
        .and_then(|m| m.parse::<f64>().ok())
        .filter(|m| m.is_finite() && *m > 0.0)
        .unwrap_or(1.0);
    let up = asset
        .and_then(|a| a.children().find(|c| c.has_tag_name("up_axis")))
        .and_then(|u| u.text())
        .unwrap_or("Y_UP")
        .trim()
        .to_string();
    // To z up: Y_UP turns +90° about x, X_UP −90° about y.
    let to_z_up: Transform = match up.as_str() {
        "Z_UP" => IDENTITY,
        "X_UP" => [
            [0.0, 0.0, -1.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ],
        _ => [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, -1.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ],
    };
    let mut base = to_z_up;
    (0..3).for_each(|i| (0..3).for_each(|j| base[i][j] *= unit));
    let geometries: HashMap<&str, roxmltree::Node> = root
        .descendants()
        .filter(|n| n.has_tag_name("geometry"))
        .filter_map(|g| Some((g.attribute("id")?, g)))
        .collect();
    let mut placed: Vec<(Transform, roxmltree::Node)> = Vec::new();
    fn walk<'a, 'i>(
        node: roxmltree::Node<'a, 'i>,
        parent: &Transform,
        geometries: &HashMap<&str, roxmltree::Node<'a, 'i>>,
        placed: &mut Vec<(Transform, roxmltree::Node<'a, 'i>)>,
        depth: usize,
    ) -> Result<(), String> {
        if depth > 64 {
            return Err("nodes nested deeper than 64".into());
        }
        let here = multiply(parent, &node_transform(node)?);
        for child in node.children().filter(|c| c.is_element()) {
            if child.has_tag_name("instance_geometry") {
                let url = child.attribute("url").unwrap_or("").trim_start_matches('#');
                if let Some(g) = geometries.get(url) {
                    placed.push((here, *g));
                }
            } else if child.has_tag_name("node") {
                walk(child, &here, geometries, placed, depth + 1)?;
            }
        }
        Ok(())
    }
    let scene = root.descendants().find(|n| n.has_tag_name("visual_scene"));
    match scene {
        Some(scene) => {
            for node in scene.children().filter(|c| c.has_tag_name("node")) {
                walk(node, &base, &geometries, &mut placed, 0)?;
            }
        }
        None => placed.extend(geometries.values().map(|g| (base, *g))),
    }
    let mut triangles = Vec::new();
    for (transform, geometry) in placed {
        let mut local = Vec::new();
        collada_geometry(geometry, &mut local)?;
        for t in local {
            let mut out = [0f32; 9];
            for k in 0..3 {
                let p = [t[3 * k], t[3 * k + 1], t[3 * k + 2], 1.0];
                for i in 0..3 {
                    out[3 * k + i] = (0..4).map(|j| transform[i][j] * p[j]).sum::<f64>() as f32;
                }
            }
            triangles.push(out);
        }
    }
    Ok(triangles)
}

/// Reads the mesh `uri` of the URDF at `urdf` with the URDF's largest scale factor `scale`.
pub fn load(uri: &str, scale: f64, urdf: &Path, packages: &[PathBuf]) -> Result<MeshData, String> {
    let path = resolve(uri, urdf, packages)?;
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    let named = |e: String| format!("`{}`: {e}", path.display());
    if extension != "stl" && extension != "dae" {
        return Err(named(
            "only STL and Collada meshes are read; this one is drawn as a box".into(),
        ));
    }
    let bytes = std::fs::read(&path).map_err(|e| named(e.to_string()))?;
    let triangles = if extension == "stl" {
        read_stl(&bytes)
    } else {
        std::str::from_utf8(&bytes)
            .map_err(|_| "not UTF-8 text".to_string())
            .and_then(read_collada)
    }
    .map_err(named)?;
    if triangles.is_empty() {
        return Err(format!("`{}` has no triangle", path.display()));
    }
    Ok(simplify(uri, &triangles, scale))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The twelve triangles of the unit cube centred at the origin.
    fn cube() -> Vec<[f32; 9]> {
        let v = |i: usize| -> [f32; 3] {
            [
                if i & 1 == 0 { -0.5 } else { 0.5 },
                if i & 2 == 0 { -0.5 } else { 0.5 },
                if i & 4 == 0 { -0.5 } else { 0.5 },
            ]
        };
        let faces = [
            [0, 1, 3, 2],
            [4, 6, 7, 5],
            [0, 4, 5, 1],
            [2, 3, 7, 6],
            [0, 2, 6, 4],
            [1, 5, 7, 3],
        ];
        let mut triangles = Vec::new();
        for f in faces {
            for t in [[f[0], f[1], f[2]], [f[0], f[2], f[3]]] {
                let mut out = [0f32; 9];
                for (k, &i) in t.iter().enumerate() {
                    out[3 * k..3 * k + 3].copy_from_slice(&v(i));
                }
                triangles.push(out);
            }
        }
        triangles
    }

    fn binary(triangles: &[[f32; 9]]) -> Vec<u8> {
        let mut bytes = vec![b's'; 80];
        bytes.extend((triangles.len() as u32).to_le_bytes());
        for t in triangles {
            bytes.extend([0u8; 12]);
            for x in t {
                bytes.extend(x.to_le_bytes());
            }
            bytes.extend([0u8; 2]);
        }
        bytes
    }

    fn ascii(triangles: &[[f32; 9]]) -> String {
        let mut text = String::from("solid cube\n");
        for t in triangles {
            text.push_str("  facet normal 0 0 0\n    outer loop\n");
            for k in 0..3 {
                text.push_str(&format!(
                    "      vertex {} {} {}\n",
                    t[3 * k],
                    t[3 * k + 1],
                    t[3 * k + 2]
                ));
            }
            text.push_str("    endloop\n  endfacet\n");
        }
        text.push_str("endsolid cube\n");
        text
    }

    #[test]
    fn binary_and_ascii_stl_read_the_same_triangles() {
        let cube = cube();
        assert_eq!(read_stl(&binary(&cube)).unwrap(), cube);
        assert_eq!(read_stl(ascii(&cube).as_bytes()).unwrap(), cube);
    }

    #[test]
    fn broken_stl_files_are_errors_not_panics() {
        let cube = cube();
        let mut short = binary(&cube);
        short.truncate(short.len() - 7);
        assert!(read_stl(&short).is_err());
        assert!(read_stl(b"").is_err());
        let text = ascii(&cube).replacen("vertex 0.5", "vertex x", 1);
        assert!(read_stl(text.as_bytes())
            .unwrap_err()
            .contains("three numbers"));
        let cut = ascii(&cube);
        let cut = &cut[..cut.rfind("vertex").unwrap()];
        assert!(read_stl(cut.as_bytes()).is_err());
    }

    #[test]
    fn a_coarse_mesh_keeps_its_triangles_and_a_fine_one_is_simplified() {
        // The cube: 8 vertices, 12 triangles, kept as they are.
        let mesh = simplify("cube.stl", &cube(), 1.0);
        assert_eq!(mesh.indices.len(), 36);
        assert_eq!(mesh.positions.len(), 24);
        // A 200 x 200 grid of a 1 m square (80,000 triangles) comes down to the budget, and
        // stays a square.
        let n = 200;
        let mut grid = Vec::new();
        for i in 0..n {
            for j in 0..n {
                let (x0, x1) = (i as f32 / n as f32, (i + 1) as f32 / n as f32);
                let (y0, y1) = (j as f32 / n as f32, (j + 1) as f32 / n as f32);
                grid.push([x0, y0, 0.0, x1, y0, 0.0, x1, y1, 0.0]);
                grid.push([x0, y0, 0.0, x1, y1, 0.0, x0, y1, 0.0]);
            }
        }
        let mesh = simplify("grid.stl", &grid, 1.0);
        assert_eq!(mesh.triangles_in_file, 80_000);
        let kept = mesh.indices.len() / 3;
        assert!((1..=MAX_TRIANGLES).contains(&kept), "{kept} triangles");
        let xs: Vec<f64> = mesh.positions.iter().step_by(3).copied().collect();
        let (lo, hi) = xs
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        assert!(lo < 0.05 && hi > 0.95, "the square spans {lo} to {hi}");
    }

    /// A Collada file in centimetres with y up: a unit square as a `polylist` quad (two
    /// triangles) and a `triangles` element of one triangle, placed by a node translated by
    /// (10, 0, 0) cm and scaled by 2.
    const COLLADA: &str = r##"<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit meter="0.01"/><up_axis>Y_UP</up_axis></asset>
  <library_geometries>
    <geometry id="square">
      <mesh>
        <source id="square-positions">
          <float_array id="square-array" count="12">0 0 0  1 0 0  1 1 0  0 1 0</float_array>
        </source>
        <source id="square-normals"><float_array count="3">0 0 1</float_array></source>
        <vertices id="square-vertices"><input semantic="POSITION" source="#square-positions"/></vertices>
        <polylist count="1">
          <input semantic="VERTEX" source="#square-vertices" offset="0"/>
          <input semantic="NORMAL" source="#square-normals" offset="1"/>
          <vcount>4</vcount>
          <p>0 0 1 0 2 0 3 0</p>
        </polylist>
        <triangles count="1">
          <input semantic="VERTEX" source="#square-vertices" offset="0"/>
          <p>0 1 3</p>
        </triangles>
      </mesh>
    </geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="scene">
      <node id="placed"><translate>10 0 0</translate><scale>2 2 2</scale>
        <instance_geometry url="#square"/>
      </node>
    </visual_scene>
  </library_visual_scenes>
</COLLADA>"##;

    #[test]
    fn collada_polylists_and_triangles_are_placed_in_metres_with_z_up() {
        let triangles = read_collada(COLLADA).unwrap();
        assert_eq!(
            triangles.len(),
            3,
            "a quad fanned into two, and one triangle"
        );
        // Vertex 2, (1, 1, 0) in the file: scaled by 2, moved 10 along x, in centimetres,
        // then y up turned to z up: (0.12, 0, 0.02) m.
        let expected = [0.12_f32, 0.0, 0.02];
        let second = &triangles[0][3..6];
        let third = &triangles[0][6..9];
        assert_eq!(second, &[0.12, 0.0, 0.0][..], "vertex 1");
        for k in 0..3 {
            assert!((third[k] - expected[k]).abs() < 1e-6, "{third:?}");
        }
        assert!(read_collada("<notcollada/>").is_err());
        let broken = COLLADA.replace("<p>0 1 3</p>", "<p>0 1 9</p>");
        assert!(read_collada(&broken).unwrap_err().contains("out of range"));
        let short = COLLADA.replace("<vcount>4</vcount>", "<vcount>5</vcount>");
        assert!(read_collada(&short).is_err());
    }

    #[test]
    fn package_uris_resolve_under_the_package_directories() {
        let root = std::env::temp_dir().join(format!("sot-mesh-{}", std::process::id()));
        let meshes = root.join("robot_data").join("meshes");
        std::fs::create_dir_all(&meshes).unwrap();
        std::fs::write(meshes.join("link.stl"), binary(&cube())).unwrap();
        let urdf = root.join("robot_data").join("robot.urdf");
        let packages = package_dirs(&urdf);
        for uri in [
            "package://robot_data/meshes/link.stl",
            "package:///robot_data/meshes/link.stl",
            "meshes/link.stl",
        ] {
            assert_eq!(
                resolve(uri, &urdf, &packages).unwrap(),
                meshes.join("link.stl"),
                "{uri}"
            );
        }
        let missing = resolve("package://other/x.stl", &urdf, &packages).unwrap_err();
        assert!(missing.contains("SOT_PACKAGE_PATH"), "{missing}");
        let mesh = load("meshes/link.stl", 1.0, &urdf, &packages).unwrap();
        assert_eq!(mesh.indices.len(), 36);
        let dae = load("meshes/link.dae", 1.0, &urdf, &packages).unwrap_err();
        assert!(dae.contains("no file"), "{dae}");
        let _ = std::fs::remove_dir_all(&root);
    }
}
