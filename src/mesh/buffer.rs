//! Mesh-sized memory is asked for, not assumed: a file with hundreds of millions of triangles
//! must become that object's error row ("not enough memory for …"), not an abort of the whole
//! batch. Each stage whose buffers grow with the mesh (parsing, weld to cut, the robot) first
//! asks for its whole measured peak with [`headroom`]; that is the guarantee, since many of its
//! buffers are inside crates or in functions that cannot fail. Where a function can fail anyway,
//! its buffers go through [`buffer`], which reserves with `try_reserve_exact` and names what it
//! was for.

use super::MeshError;

/// An empty vector with room for `len` items, or [`MeshError::OutOfMemory`] naming `what`.
pub(crate) fn buffer<T>(len: usize, what: &'static str) -> Result<Vec<T>, MeshError> {
    let mut v = Vec::new();
    v.try_reserve_exact(len)
        .map_err(|_| MeshError::OutOfMemory { what, bytes: len.saturating_mul(std::mem::size_of::<T>()) })?;
    Ok(v)
}

/// `len` copies of `value`, reserved as [`buffer`] does.
pub(crate) fn filled<T: Clone>(len: usize, value: T, what: &'static str) -> Result<Vec<T>, MeshError> {
    let mut v = buffer(len, what)?;
    v.resize(len, value);
    Ok(v)
}

/// Room for `bytes` more, asked for before a stage whose many buffers (some inside crates) could
/// not each be asked for: reserved at once and given back, so a machine without that much memory
/// refuses here, with [`MeshError::OutOfMemory`] naming `what`, rather than abort, or be
/// killed, half way through. The stage's callers size it from its measured peak.
pub(crate) fn headroom(bytes: usize, what: &'static str) -> Result<(), MeshError> {
    buffer::<u8>(bytes, what).map(drop)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_impossible_buffer_is_an_error_not_an_abort() {
        let err = buffer::<[u64; 4]>(usize::MAX / 64, "vertex keys").unwrap_err();
        assert!(matches!(err, MeshError::OutOfMemory { what: "vertex keys", .. }), "{err:?}");
        assert!(err.to_string().contains("vertex keys"), "{err}");
        assert_eq!(filled(3, 7u8, "x").unwrap(), vec![7, 7, 7]);
    }
}
