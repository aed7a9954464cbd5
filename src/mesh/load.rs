//! Reading a mesh file into a raw [`Mesh`]: refuse what is not a regular file or is over the size
//! cap before a byte is read, read the bytes, tell the format from them, parse, and check what
//! every format shares (faces exist, indices are in range, coordinates are finite), then turn the
//! mesh z-up. Nothing is repaired here; this only turns bytes into numbers or says why it cannot.

use std::io::Read;
use std::path::Path;

use nalgebra::Point3;
use rayon::prelude::*;

use super::formats::{detect, parse, Format};
use super::{Axis, Mesh, MeshError};

/// The default input cap, MB (`--max-input-mb`): far above any real mesh (a 1.3M-triangle OBJ is
/// 53 MB), low enough that a mistaken multi-gigabyte file is refused instead of exhausting memory.
pub const DEFAULT_MAX_INPUT_MB: u64 = 2048;

/// Reads the mesh file at `path`, refusing files over `max_input_mb` megabytes (10⁶ bytes), and
/// turns it z-up from its format's up axis.
pub fn read_mesh(path: &Path, max_input_mb: u64) -> Result<Mesh, MeshError> {
    read_mesh_z_up(path, max_input_mb, None).map(|(mesh, _)| mesh)
}

/// [`read_mesh`] with the file's up axis given (`None`: its format's), and the up axis it was
/// turned from.
pub fn read_mesh_z_up(path: &Path, max_input_mb: u64, up: Option<Axis>) -> Result<(Mesh, Axis), MeshError> {
    let bytes = read_capped(path, max_input_mb)?;
    let format = detect(&bytes, path);
    let mut mesh = parse_capped(&bytes, format, path, max_input_mb)?;
    let up = up.unwrap_or(format.up());
    up.turn_to_z_up(&mut mesh);
    Ok((mesh, up))
}

/// Parses bytes held in memory, in the file's own axes (not turned z-up); `path` gives the
/// extension (for content that does not settle the format) and the folder of a glTF's external
/// buffers, which count towards the default cap.
pub fn parse_bytes(bytes: &[u8], path: &Path) -> Result<Mesh, MeshError> {
    parse_capped(bytes, detect(bytes, path), path, DEFAULT_MAX_INPUT_MB)
}

/// Parses `bytes` as `format` under the input cap that they and a glTF's buffer files share.
fn parse_capped(bytes: &[u8], format: Format, path: &Path, max_input_mb: u64) -> Result<Mesh, MeshError> {
    let mesh = parse(bytes, format, path, max_input_mb)?;
    check_raw(&mesh)?;
    Ok(mesh)
}

fn read_capped(path: &Path, max_input_mb: u64) -> Result<Vec<u8>, MeshError> {
    let io_error = |e: std::io::Error| match e.kind() {
        std::io::ErrorKind::NotFound => MeshError::NotFound,
        _ => MeshError::Unreadable { reason: e.to_string() },
    };
    // Metadata first: opening a FIFO would block until a writer comes, and a huge file should be
    // refused before it is read.
    let metadata = std::fs::metadata(path).map_err(io_error)?;
    if !metadata.is_file() {
        return Err(MeshError::NotRegular { kind: kind_of(&metadata.file_type()) });
    }
    let limit = max_input_mb.saturating_mul(1_000_000);
    let too_large =
        |bytes: u64| MeshError::TooLarge { megabytes: bytes.div_ceil(1_000_000), limit: max_input_mb };
    if metadata.len() > limit {
        return Err(too_large(metadata.len()));
    }
    let file = std::fs::File::open(path).map_err(io_error)?;
    let length = usize::try_from(metadata.len()).unwrap_or(usize::MAX);
    super::headroom(length, "file's bytes")?;
    let bytes = read_whole(&file, length, limit).map_err(io_error)?;
    if bytes.len() as u64 > limit {
        return Err(too_large(bytes.len() as u64));
    }
    Ok(bytes)
}

/// Bytes per parallel read: big files are read in pieces by all threads at once, which halves
/// the time on two cores (the copy out of the page cache and the first touch of each page are
/// the cost).
const READ_PIECE: usize = 8 << 20;

/// The file's `length` bytes (as its metadata gave them), read in parallel pieces. A file that
/// changed length meanwhile is read again from the start, up to one byte past `limit` (so that
/// a growing file still trips the cap).
#[cfg(unix)]
fn read_whole(file: &std::fs::File, length: usize, limit: u64) -> std::io::Result<Vec<u8>> {
    use std::os::unix::fs::FileExt;
    if length <= READ_PIECE {
        return read_capped_from_start(file, length, limit);
    }
    let mut bytes = vec![0u8; length];
    let read: std::io::Result<()> = bytes
        .par_chunks_mut(READ_PIECE)
        .enumerate()
        .try_for_each(|(k, piece)| file.read_exact_at(piece, (k * READ_PIECE) as u64));
    let unchanged = file.metadata().is_ok_and(|m| m.len() == length as u64);
    match read {
        Ok(()) if unchanged => Ok(bytes),
        Err(e) if e.kind() != std::io::ErrorKind::UnexpectedEof => Err(e),
        _ => read_capped_from_start(file, length, limit),
    }
}

#[cfg(not(unix))]
fn read_whole(file: &std::fs::File, length: usize, limit: u64) -> std::io::Result<Vec<u8>> {
    read_capped_from_start(file, length, limit)
}

/// The file from its start, up to one byte past `limit`.
fn read_capped_from_start(mut file: &std::fs::File, length: usize, limit: u64) -> std::io::Result<Vec<u8>> {
    use std::io::Seek;
    file.seek(std::io::SeekFrom::Start(0))?;
    let mut bytes = Vec::with_capacity(length);
    file.take(limit.saturating_add(1)).read_to_end(&mut bytes)?;
    Ok(bytes)
}

/// What a file that is not regular is, for the message.
pub(crate) fn kind_of(file_type: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if file_type.is_fifo() {
            return "FIFO";
        }
        if file_type.is_socket() {
            return "socket";
        }
        if file_type.is_char_device() || file_type.is_block_device() {
            return "device";
        }
    }
    if file_type.is_dir() {
        "directory"
    } else {
        "special file"
    }
}

/// The checks every format shares: faces exist, every index names a vertex, every coordinate is
/// finite (the first bad vertex is named, 1-based as in the file).
pub(crate) fn check_raw(mesh: &Mesh) -> Result<(), MeshError> {
    // Pieces of this many items, each a plain loop without early exit (which compiles to vector
    // code); the parallel `any` and `position_first` stop early between pieces only.
    const PIECE: usize = 1 << 14;
    if mesh.triangles.is_empty() {
        return Err(MeshError::NoFaces { vertices: mesh.positions.len() });
    }
    let n = mesh.positions.len() as u64;
    let largest = |piece: &[[u32; 3]]| piece.iter().flatten().fold(0, |m, &i| m.max(i));
    if mesh.triangles.par_chunks(PIECE).any(|piece| u64::from(largest(piece)) >= n) {
        return Err(MeshError::IndexOutOfRange);
    }
    let finite = |p: &Point3<f64>| p.x.is_finite() & p.y.is_finite() & p.z.is_finite();
    let all_finite = |piece: &[Point3<f64>]| piece.iter().fold(true, |ok, p| ok & finite(p));
    if let Some(k) = mesh.positions.par_chunks(PIECE).position_first(|piece| !all_finite(piece)) {
        let i =
            (k * PIECE..).zip(&mesh.positions[k * PIECE..]).find(|(_, p)| !finite(p)).map_or(0, |(i, _)| i);
        let p = mesh.positions[i];
        return Err(MeshError::NonFinite { vertex: i + 1, x: p.x, y: p.y, z: p.z });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obj(bytes: &[u8]) -> Result<Mesh, MeshError> {
        parse_bytes(bytes, Path::new("test.obj"))
    }

    #[test]
    fn bad_inputs_have_their_own_errors() {
        assert!(matches!(obj(b"\x7fELF\x02\x01\x00\x00"), Err(MeshError::NotObj { .. })));
        assert!(matches!(obj(b"solid cube\nfacet normal 0 0 1\n"), Err(MeshError::Malformed { .. })));
        assert!(matches!(obj(b""), Err(MeshError::NotObj { .. })));
        assert_eq!(obj(b"v 0 0 0\nv 1 0 0\n"), Err(MeshError::NoFaces { vertices: 2 }));
        assert_eq!(obj(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"), Err(MeshError::IndexOutOfRange));
        let nan = obj(b"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
        assert!(matches!(nan, Err(MeshError::NonFinite { vertex: 2, .. })), "{nan:?}");
    }

    #[test]
    fn the_first_bad_vertex_is_named_past_the_first_piece() {
        let n = 40_000;
        let mut positions = vec![Point3::new(0.0, 0.0, 0.0); n];
        let mut triangles = vec![[0, 1, 2]; n];
        for (k, [x, _, z]) in [(35_000, [f64::NAN, 0.0, 0.0]), (38_000, [0.0, 0.0, f64::INFINITY])] {
            positions[k] = Point3::new(x, 0.0, z);
        }
        assert!(matches!(
            check_raw(&Mesh::new(positions.clone(), triangles.clone())),
            Err(MeshError::NonFinite { vertex: 35_001, .. })
        ));
        triangles[30_000] = [0, n as u32, 1];
        assert_eq!(check_raw(&Mesh::new(positions, triangles)), Err(MeshError::IndexOutOfRange));
    }

    #[test]
    fn big_files_are_read_in_pieces_and_a_changed_length_is_read_again() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("big.bin");
        let bytes: Vec<u8> = (0..2 * READ_PIECE + 12_345).map(|i| (i * 7 % 251) as u8).collect();
        std::fs::write(&path, &bytes).unwrap();
        let file = std::fs::File::open(&path).unwrap();
        assert!(read_whole(&file, bytes.len(), u64::MAX).unwrap() == bytes);
        // As if the file grew or shrank after its metadata was read: the whole file, capped.
        for stale in [bytes.len() - 1000, bytes.len() + 1000] {
            assert!(read_whole(&file, stale, u64::MAX).unwrap() == bytes, "{stale}");
        }
        assert_eq!(read_whole(&file, bytes.len() - 1000, 100).unwrap().len(), 101);
    }

    #[test]
    fn gltf_is_turned_from_y_up_and_any_format_on_request() {
        use crate::mesh::formats::write;
        let dir = tempfile::tempdir().unwrap();
        // A box 1 wide (x), 2 deep (y), 3 high (z), written in each format's own axes.
        let tall = crate::mesh::test_shapes::box_mesh(Point3::origin(), Point3::new(1.0, 2.0, 3.0));
        let extent = |mesh: &Mesh| {
            let (lo, hi) = crate::mesh::bounding_box(&mesh.positions);
            [hi.x - lo.x, hi.y - lo.y, hi.z - lo.z]
        };
        let (glb, off) = (dir.path().join("box.glb"), dir.path().join("box.off"));
        std::fs::write(&glb, write::glb(&tall, None)).unwrap();
        std::fs::write(&off, write::off(&tall)).unwrap();
        // The GLB's y is up: its 2 become the height.
        assert_eq!(extent(&read_mesh(&glb, 10).unwrap()), [1.0, 3.0, 2.0]);
        let (raw, up) = read_mesh_z_up(&glb, 10, Some(Axis::Z)).unwrap();
        assert_eq!((extent(&raw), up), ([1.0, 2.0, 3.0], Axis::Z));
        assert_eq!(read_mesh_z_up(&off, 10, None).unwrap().1, Axis::Z);
        let (x_up, up) = read_mesh_z_up(&off, 10, Some(Axis::X)).unwrap();
        assert_eq!((extent(&x_up), up), ([3.0, 2.0, 1.0], Axis::X));
    }

    #[test]
    fn missing_oversized_and_special_files_are_refused_before_reading() {
        let dir = tempfile::tempdir().unwrap();
        assert_eq!(read_mesh(&dir.path().join("none.obj"), 10), Err(MeshError::NotFound));
        assert_eq!(read_mesh(dir.path(), 10), Err(MeshError::NotRegular { kind: "directory" }));
        let big = dir.path().join("big.obj");
        std::fs::write(&big, vec![b'#'; 2_500_000]).unwrap();
        assert_eq!(read_mesh(&big, 2), Err(MeshError::TooLarge { megabytes: 3, limit: 2 }));
        assert!(matches!(read_mesh(&big, 3), Err(MeshError::NotObj { .. })));
        #[cfg(unix)]
        {
            let fifo = dir.path().join("pipe.obj");
            let made = std::process::Command::new("mkfifo").arg(&fifo).status().expect("mkfifo runs");
            assert!(made.success());
            assert_eq!(read_mesh(&fifo, 10), Err(MeshError::NotRegular { kind: "FIFO" }));
        }
    }
}
