//! Reading input files a user names (scenes, buffers, images, shader modules, graphs): only
//! regular files are opened, and reads stop at a size limit. A FIFO would block the open
//! forever, and a device such as `/dev/zero` would be read until memory runs out.
//!
//! And writing them: atomically, through a sibling temporary file; and resolving the paths a
//! file names inside the folders it may reach (the bottom layer: it uses no other module).

use std::io::Read;
use std::path::{Path, PathBuf};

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

/// Writes `bytes` to `path` through a sibling temporary file and a rename.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let tmp = sibling_temp(path);
    let result = (|| {
        let mut file = std::fs::File::create(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// A temporary path in the same folder (rename is only atomic within one file system).
pub fn sibling_temp(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".to_string());
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

/// Why a path a file names is refused: it is absolute, or it leads out of the folders the
/// file may reach.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PathError {
    #[error("`{rel}` is absolute; use a path inside {}", .base.display())]
    Absolute { rel: String, base: PathBuf },
    #[error("`{rel}` is not a relative path")]
    NotRelative { rel: String },
    #[error("`{rel}` escapes {}", .base.display())]
    Escapes { rel: String, base: PathBuf },
    #[error("`{rel}` is absolute; give a path relative to the graph's folder")]
    AbsoluteBeside { rel: String },
    #[error("`{rel}` escapes the project ({}) and the graph's folder", .project_root.display())]
    EscapesProject { rel: String, project_root: PathBuf },
}

/// Resolves `rel` under `base`, refusing paths that leave it (`../../etc`).
pub fn contained_path(base: &Path, rel: &str) -> Result<PathBuf, PathError> {
    let rel_path = Path::new(rel);
    if rel_path.is_absolute() {
        return Err(PathError::Absolute {
            rel: rel.to_string(),
            base: base.to_path_buf(),
        });
    }
    let mut depth = 0i32;
    for c in rel_path.components() {
        match c {
            std::path::Component::ParentDir => depth -= 1,
            std::path::Component::Normal(_) => depth += 1,
            std::path::Component::CurDir => {}
            _ => {
                return Err(PathError::NotRelative {
                    rel: rel.to_string(),
                });
            }
        }
        if depth < 0 {
            return Err(PathError::Escapes {
                rel: rel.to_string(),
                base: base.to_path_buf(),
            });
        }
    }
    Ok(base.join(rel_path))
}

/// A path relative to `folder` that may lead beside it (`../assets/`) but never out of both
/// `folder` and the project: file textures, which graphs share from `assets/`.
pub fn path_beside(folder: &Path, rel: &str, project_root: &Path) -> Result<PathBuf, PathError> {
    if Path::new(rel).is_absolute() {
        return Err(PathError::AbsoluteBeside {
            rel: rel.to_string(),
        });
    }
    let path = lexical(&folder.join(rel));
    if path.starts_with(lexical(project_root)) || path.starts_with(lexical(folder)) {
        Ok(path)
    } else {
        Err(PathError::EscapesProject {
            rel: rel.to_string(),
            project_root: project_root.to_path_buf(),
        })
    }
}

/// An absolute path with `.` and `..` resolved by name (no file-system access, no symlinks).
fn lexical(path: &Path) -> PathBuf {
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut out = PathBuf::new();
    for c in absolute.components() {
        match c {
            std::path::Component::ParentDir => {
                out.pop();
            }
            std::path::Component::CurDir => {}
            other => out.push(other),
        }
    }
    out
}

/// All files under `dir` with the extension, sorted so that loading is deterministic.
/// Symlinked folders are followed once each: a folder already walked (by its canonical path)
/// is skipped, so a link back to `.` or to an ancestor cannot make the walk endless.
pub fn collect_files(dir: &Path, ext: &str, out: &mut Vec<PathBuf>) {
    let mut walked = std::collections::HashSet::new();
    collect_files_once(dir, ext, out, &mut walked);
}

fn collect_files_once(
    dir: &Path,
    ext: &str,
    out: &mut Vec<PathBuf>,
    walked: &mut std::collections::HashSet<PathBuf>,
) {
    let Ok(canonical) = std::fs::canonicalize(dir) else {
        return;
    };
    if !walked.insert(canonical) {
        return;
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    paths.sort();
    for path in paths {
        if path.is_dir() {
            collect_files_once(&path, ext, out, walked);
        } else if path.extension().is_some_and(|e| e == ext) {
            out.push(path);
        }
    }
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

    #[test]
    fn paths_that_leave_their_folder_are_refused_with_the_path() {
        let base = Path::new("/project/shaders");
        assert_eq!(
            contained_path(base, "util/../../../etc/passwd"),
            Err(PathError::Escapes {
                rel: "util/../../../etc/passwd".to_string(),
                base: base.to_path_buf(),
            })
        );
        assert_eq!(
            contained_path(base, "/etc/passwd")
                .expect_err("absolute")
                .to_string(),
            "`/etc/passwd` is absolute; use a path inside /project/shaders"
        );
        assert_eq!(
            contained_path(base, "util/./blur.wgsl"),
            Ok(base.join("util/./blur.wgsl"))
        );
        let graphs = Path::new("/project/graphs");
        let root = Path::new("/project");
        assert!(path_beside(graphs, "../assets/paper.png", root).is_ok());
        assert_eq!(
            path_beside(graphs, "../../elsewhere.png", root)
                .expect_err("out of the project")
                .to_string(),
            "`../../elsewhere.png` escapes the project (/project) and the graph's folder"
        );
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
