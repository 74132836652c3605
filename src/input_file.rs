//! Reading input files a user names (scenes, buffers, images, shader modules, graphs): only
//! regular files are opened, and reads stop at a size limit. A FIFO would block the open
//! forever, and a device such as `/dev/zero` would be read until memory runs out.

use std::io::Read;
use std::path::Path;

/// Largest text file read (graphs, descriptors, WGSL modules, sidecars).
pub const MAX_TEXT_BYTES: u64 = 64 << 20;
/// Largest binary file read (glTF/GLB scenes, buffers, images): a GLB's length is a u32.
pub const MAX_BINARY_BYTES: u64 = 4 << 30;

/// What kind of non-regular file `path` is, for the message.
fn kind_of(file_type: std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if file_type.is_fifo() {
            return "a FIFO";
        }
        if file_type.is_char_device() || file_type.is_block_device() {
            return "a device";
        }
        if file_type.is_socket() {
            return "a socket";
        }
    }
    if file_type.is_dir() {
        "a directory"
    } else {
        "not a file"
    }
}

/// Checks that `path` (after following symlinks) is a regular file of at most `limit` bytes,
/// without opening it; returns its size.
pub fn check_regular(path: &Path, limit: u64) -> std::io::Result<u64> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("it is not a regular file ({})", kind_of(meta.file_type())),
        ));
    }
    if meta.len() > limit {
        return Err(too_large(meta.len(), limit));
    }
    Ok(meta.len())
}

fn too_large(size: u64, limit: u64) -> std::io::Error {
    std::io::Error::new(
        std::io::ErrorKind::InvalidInput,
        format!("it is {size} bytes; the limit is {limit}"),
    )
}

/// Reads a regular file of at most `limit` bytes. The limit also holds while reading, for a
/// file that grows after its size was checked.
pub fn read(path: &Path, limit: u64) -> std::io::Result<Vec<u8>> {
    let size = check_regular(path, limit)?;
    let file = std::fs::File::open(path)?;
    let mut bytes = Vec::with_capacity(usize::try_from(size).unwrap_or(0));
    file.take(limit.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(too_large(bytes.len() as u64, limit));
    }
    Ok(bytes)
}

/// Reads the first `len` bytes of a regular file (all of it when it is shorter): a glTF buffer
/// declares its length, and the bytes past it are never used.
pub fn read_prefix(path: &Path, len: u64) -> std::io::Result<Vec<u8>> {
    let size = check_regular(path, u64::MAX)?;
    let file = std::fs::File::open(path)?;
    let mut bytes = Vec::with_capacity(usize::try_from(size.min(len)).unwrap_or(0));
    file.take(len).read_to_end(&mut bytes)?;
    Ok(bytes)
}

/// Reads a regular UTF-8 text file of at most [`MAX_TEXT_BYTES`].
pub fn read_to_string(path: &Path) -> std::io::Result<String> {
    let bytes = read(path, MAX_TEXT_BYTES)?;
    String::from_utf8(bytes).map_err(|e| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "stream did not contain valid UTF-8 (byte {})",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_directory_is_not_a_regular_file() {
        let dir = tempfile::tempdir().expect("temp dir");
        let e = read(dir.path(), 10).expect_err("a directory is refused");
        assert!(
            e.to_string()
                .contains("is not a regular file (a directory)"),
            "{e}"
        );
    }

    #[test]
    fn a_file_over_the_limit_is_refused() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("f");
        std::fs::write(&path, [0u8; 11]).expect("write");
        let e = read(&path, 10).expect_err("11 bytes over a limit of 10");
        assert!(e.to_string().contains("11 bytes; the limit is 10"), "{e}");
        assert_eq!(read(&path, 11).expect("at the limit").len(), 11);
    }

    #[test]
    fn a_prefix_stops_at_its_length() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("f");
        std::fs::write(&path, [1u8, 2, 3, 4, 5]).expect("write");
        assert_eq!(read_prefix(&path, 3).expect("read"), [1, 2, 3]);
        assert_eq!(read_prefix(&path, 9).expect("read").len(), 5);
    }

    #[cfg(unix)]
    #[test]
    fn a_device_is_refused_without_reading() {
        let e = read(Path::new("/dev/zero"), MAX_BINARY_BYTES).expect_err("a device");
        assert!(
            e.to_string().contains("is not a regular file (a device)"),
            "{e}"
        );
    }
}
