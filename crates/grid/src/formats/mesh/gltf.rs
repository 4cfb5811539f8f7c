//! glTF 2.0 (`.gltf` with its buffers, or binary `.glb`) through the `gltf` crate: every
//! triangle primitive of every mesh instance in the default scene (or every scene when none is
//! the default), placed by its node's world transform. Points and lines have no surface and are
//! left out. Buffers are the GLB's binary chunk, a file beside the `.gltf`, or a base64 `data:`
//! URI; images are never loaded.

use std::path::Path;

use gltf::mesh::Mode;
use nalgebra::{Matrix4, Point3};

use super::{MAX_MESH_ELEMENTS, MeshError, TriangleMesh, malformed};
use crate::{GridError, Result};

/// Refuses a binary glTF whose header length is shorter than the header or longer than the
/// file, before the `gltf` crate sees it: it allocates `length − 12` bytes unchecked (a
/// subtraction overflow for a length under 12, found by the `load_glb` fuzz target; up to 4 GB
/// for a 20-byte file otherwise). Text glTF passes unchanged.
fn check_glb_length(path: &Path, file: &mut std::fs::File) -> Result<()> {
    use std::io::{Read, Seek, SeekFrom};
    let io = |source| GridError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file_len = file.metadata().map_err(io)?.len();
    let mut header = Vec::with_capacity(12);
    let have = file.take(12).read_to_end(&mut header).map_err(io)?;
    file.seek(SeekFrom::Start(0)).map_err(io)?;
    if have < 4 || &header[..4] != b"glTF" {
        return Ok(());
    }
    if have < 12 {
        return Err(malformed(
            path,
            format!("a {file_len}-byte file cannot hold the 12-byte GLB header"),
        ));
    }
    let length = u64::from(u32::from_le_bytes([
        header[8], header[9], header[10], header[11],
    ]));
    if !(12..=file_len).contains(&length) {
        return Err(malformed(
            path,
            format!(
                "the GLB header declares {length} bytes, the file has {file_len} (and the header alone 12)"
            ),
        ));
    }
    Ok(())
}

/// The vertices and triangles of the glTF or GLB file `path`, in the world frame of its scene.
pub(super) fn read(path: &Path) -> Result<TriangleMesh> {
    let mut file = super::open(path)?;
    check_glb_length(path, &mut file)?;
    let mut gltf = gltf::Gltf::from_reader(std::io::BufReader::new(file))
        .map_err(|e| malformed(path, format!("invalid glTF: {e}")))?;
    let blob = gltf.blob.take();
    let buffers = load_buffers(path, &gltf, blob)?;
    for accessor in gltf.accessors() {
        let count = accessor.count() as u64;
        if count > MAX_MESH_ELEMENTS {
            return Err(MeshError::TooLarge {
                path: path.display().to_string(),
                what: "glTF accessor element",
                count,
                max: MAX_MESH_ELEMENTS,
            }
            .into());
        }
    }
    let mut mesh = TriangleMesh::default();
    let scenes: Vec<gltf::Scene<'_>> = match gltf.default_scene() {
        Some(s) => vec![s],
        None => gltf.scenes().collect(),
    };
    if scenes.is_empty() {
        // No scene graph: every mesh as it is.
        for m in gltf.meshes() {
            add_mesh(path, &mut mesh, &m, &Matrix4::identity(), &buffers)?;
        }
    }
    let mut stack: Vec<(gltf::Node<'_>, Matrix4<f64>)> = Vec::new();
    for scene in &scenes {
        stack.extend(scene.nodes().map(|n| (n, Matrix4::identity())));
    }
    // glTF forbids cycles, but a malformed file may have them: bound the walk.
    let mut visits = 0usize;
    while let Some((node, parent)) = stack.pop() {
        visits += 1;
        if visits > 1 << 24 {
            return Err(malformed(
                path,
                "the node hierarchy has a cycle or is absurdly deep",
            ));
        }
        let local = Matrix4::from_fn(|r, c| f64::from(node.transform().matrix()[c][r]));
        let world = parent * local;
        if let Some(m) = node.mesh() {
            add_mesh(path, &mut mesh, &m, &world, &buffers)?;
        }
        stack.extend(node.children().map(|c| (c, world)));
    }
    Ok(mesh)
}

/// Appends the triangles of every primitive of `m`, transformed by `world`.
fn add_mesh(
    path: &Path,
    out: &mut TriangleMesh,
    m: &gltf::Mesh<'_>,
    world: &Matrix4<f64>,
    buffers: &[Vec<u8>],
) -> Result<()> {
    for (pi, primitive) in m.primitives().enumerate() {
        let mode = primitive.mode();
        if !matches!(
            mode,
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
        ) {
            continue;
        }
        let what = || format!("mesh {} primitive {pi}", m.index());
        let reader = primitive.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
        let positions = reader
            .read_positions()
            .ok_or_else(|| malformed(path, format!("{} has no readable POSITION", what())))?;
        let base = out.vertices.len();
        for p in positions {
            let q = world.transform_point(&Point3::new(
                f64::from(p[0]),
                f64::from(p[1]),
                f64::from(p[2]),
            ));
            out.vertices.push([q.x, q.y, q.z]);
        }
        let count = out.vertices.len() - base;
        let indices: Vec<u32> = match reader.read_indices() {
            Some(i) => i.into_u32().collect(),
            None => (0..count as u32).collect(),
        };
        let mut push = |face: [u32; 3]| -> Result<()> {
            if let Some(&index) = face.iter().find(|&&v| v as usize >= count) {
                return Err(GridError::from(MeshError::FaceIndex {
                    path: path.display().to_string(),
                    face: out.faces.len(),
                    index: u64::from(index),
                    vertices: count,
                }));
            }
            let shift = |v: u32| {
                u32::try_from(base + v as usize)
                    .map_err(|_| malformed(path, "more than 2^32 vertices in all primitives"))
            };
            out.faces
                .push([shift(face[0])?, shift(face[1])?, shift(face[2])?]);
            Ok(())
        };
        match mode {
            Mode::Triangles => {
                for t in indices.chunks_exact(3) {
                    push([t[0], t[1], t[2]])?;
                }
            }
            Mode::TriangleStrip => {
                for (n, t) in indices.windows(3).enumerate() {
                    // Every other triangle of a strip is wound the other way round.
                    push(if n % 2 == 0 {
                        [t[0], t[1], t[2]]
                    } else {
                        [t[1], t[0], t[2]]
                    })?;
                }
            }
            _ => {
                for t in indices.windows(2).skip(1) {
                    push([indices[0], t[0], t[1]])?;
                }
            }
        }
    }
    Ok(())
}

/// The bytes of every buffer of the document, by index.
fn load_buffers(path: &Path, gltf: &gltf::Gltf, mut blob: Option<Vec<u8>>) -> Result<Vec<Vec<u8>>> {
    let mut out = Vec::new();
    for buffer in gltf.buffers() {
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => blob.take().ok_or_else(|| {
                malformed(
                    path,
                    "a buffer refers to the GLB binary chunk, which is missing",
                )
            })?,
            gltf::buffer::Source::Uri(uri) => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    let (_, payload) = rest
                        .split_once(";base64,")
                        .ok_or_else(|| malformed(path, "a buffer's data URI is not base64"))?;
                    decode_base64(payload)
                        .ok_or_else(|| malformed(path, "a buffer's data URI is not valid base64"))?
                } else {
                    let file = path.parent().unwrap_or(Path::new(".")).join(uri);
                    std::fs::read(&file).map_err(|source| GridError::Io { path: file, source })?
                }
            }
        };
        if data.len() < buffer.length() {
            return Err(malformed(
                path,
                format!(
                    "buffer {} has {} bytes but declares {}",
                    buffer.index(),
                    data.len(),
                    buffer.length()
                ),
            ));
        }
        out.push(data);
    }
    Ok(out)
}

/// The bytes of standard base64 text (padding optional), or `None` for any other character.
fn decode_base64(text: &str) -> Option<Vec<u8>> {
    let value = |c: u8| -> Option<u32> {
        Some(match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => return None,
        } as u32)
    };
    let digits = text.trim_end_matches('=').as_bytes();
    let mut out = Vec::with_capacity(digits.len() * 3 / 4);
    for chunk in digits.chunks(4) {
        let mut acc = 0u32;
        for (k, &c) in chunk.iter().enumerate() {
            acc |= value(c)? << (18 - 6 * k);
        }
        let bytes = acc.to_be_bytes();
        match chunk.len() {
            4 => out.extend_from_slice(&bytes[1..4]),
            3 => out.extend_from_slice(&bytes[1..3]),
            2 => out.push(bytes[1]),
            _ => return None,
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::{decode_base64, read};

    #[test]
    fn base64_round_trips() {
        assert_eq!(decode_base64("aGVsbG8gd29ybGQ=").unwrap(), b"hello world");
        assert_eq!(decode_base64("AAECAwQ").unwrap(), vec![0, 1, 2, 3, 4]);
        assert_eq!(decode_base64("").unwrap(), Vec::<u8>::new());
        assert!(decode_base64("a!b=").is_none());
        assert!(decode_base64("A").is_none());
    }

    /// The `load_glb` fuzz target's input: a GLB header declaring fewer bytes than the header
    /// itself (the `gltf` crate subtracted 12 unchecked); and one declaring 4 GB in 20 bytes.
    #[test]
    fn glb_lengths_outside_the_file_are_refused_before_the_gltf_crate() {
        for length in [0u32, 11, 4_000_000_000] {
            let mut data = b"glTF".to_vec();
            data.extend(2u32.to_le_bytes());
            data.extend(length.to_le_bytes());
            data.extend([0u8; 8]);
            let path = std::env::temp_dir().join(format!(
                "dastar-glb-length-{length}-{}.glb",
                std::process::id()
            ));
            std::fs::write(&path, &data).unwrap();
            let err = read(&path).unwrap_err();
            std::fs::remove_file(&path).ok();
            assert!(err.to_string().contains("GLB header declares"), "{err}");
        }
    }
}
