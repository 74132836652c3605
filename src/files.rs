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

/// Why `path` cannot be opened as a regular file, in words for a message ("does not exist",
/// "is not a regular file (a directory)"); `None` when it is one. A missing file and a folder
/// named by mistake call for different fixes, so they are not both "does not exist".
pub fn not_a_regular_file(path: &Path) -> Option<String> {
    match std::fs::metadata(path) {
        Ok(meta) if meta.is_file() => None,
        Ok(meta) => Some(format!(
            "is not a regular file ({})",
            kind_of(meta.file_type())
        )),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Some("does not exist".to_string()),
        Err(e) => Some(format!("cannot be read: {e}")),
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

/// Reads a regular UTF-8 text file of at most [`MAX_TEXT_BYTES`]. A leading byte-order mark
/// (which some Windows editors write) is dropped: RON and WGSL parsers would take it for the
/// first token. Bytes that are not UTF-8 are refused with their byte offset, line and column
/// (NUL bytes are UTF-8: each parser refuses them at their line and column).
pub fn read_to_string(path: &Path) -> std::io::Result<String> {
    let bytes = read(path, MAX_TEXT_BYTES)?;
    text_of(bytes)
}

/// The UTF-8 byte-order mark.
const BOM: &[u8] = b"\xEF\xBB\xBF";

/// The text of a file's bytes (see [`read_to_string`]); offsets count from the file's start.
fn text_of(mut bytes: Vec<u8>) -> std::io::Result<String> {
    let skipped = if bytes.starts_with(BOM) { BOM.len() } else { 0 };
    let body = &bytes[skipped..];
    let bad = |offset: usize, what: &str| {
        let before = &body[..offset];
        let line = before.iter().filter(|b| **b == b'\n').count() + 1;
        let line_start = before
            .iter()
            .rposition(|b| *b == b'\n')
            .map_or(0, |i| i + 1);
        // Columns count characters, as the parsers' line:column messages do.
        let col = String::from_utf8_lossy(&before[line_start..])
            .chars()
            .count()
            + 1;
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "{what} at byte {} (line {line}, column {col}); this is not a UTF-8 text file",
                offset + skipped
            ),
        )
    };
    if let Err(e) = std::str::from_utf8(body) {
        return Err(bad(e.valid_up_to(), "invalid UTF-8"));
    }
    bytes.drain(..skipped);
    String::from_utf8(bytes).map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidData, e))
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

/// A temporary path in the same folder (rename is only atomic within one file system). The
/// path is noted among the temporary files in flight, which an interrupt removes
/// ([`remove_temporary_files`]); it names this process, so nothing else owns a file there.
pub fn sibling_temp(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".to_string());
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    let mut in_flight = TEMPORARY_FILES
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    if !in_flight.contains(&tmp) {
        in_flight.push(tmp.clone());
    }
    tmp
}

/// Every temporary path [`sibling_temp`] gave out: a write renames its file away or removes
/// it, so an entry whose file is gone is harmless, and an entry whose file is there is a write
/// cut short. One entry per output path, so a long `--frames` run holds one per frame.
static TEMPORARY_FILES: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

/// Removes the temporary files of writes in progress (called on SIGINT/SIGTERM, just before the
/// process exits): an interrupted write leaves neither a partial image nor its temporary file,
/// and the previous file at the output path stays as it was. Returns how many were removed.
pub fn remove_temporary_files() -> usize {
    let in_flight = TEMPORARY_FILES
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    in_flight
        .iter()
        .filter(|tmp| std::fs::remove_file(tmp).is_ok())
        .count()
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
    /// The name stays inside, but a symbolic link on the way leads out: the file is not read
    /// (a shader's error message would print its first line).
    #[error("`{rel}` leads through a symbolic link to {}, outside {}", .target.display(), .base.display())]
    LinkEscapes {
        rel: String,
        target: PathBuf,
        base: PathBuf,
    },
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
    let path = base.join(rel_path);
    refuse_links_out(&path, rel, base, &[base])?;
    Ok(path)
}

/// Refuses `path` when its real location (every symbolic link resolved) lies outside all of
/// `folders` (resolved too: a project reached through a link is still the project). A path
/// that does not exist yet is resolved as far as it exists. A device, FIFO or socket is let
/// through: the reader refuses it by its kind without opening it, which says more.
fn refuse_links_out(
    path: &Path,
    rel: &str,
    shown_base: &Path,
    folders: &[&Path],
) -> Result<(), PathError> {
    let target = real_path(path);
    if folders.iter().any(|f| target.starts_with(real_path(f))) {
        return Ok(());
    }
    if std::fs::metadata(&target).is_ok_and(|m| !m.is_file() && !m.is_dir()) {
        return Ok(());
    }
    Err(PathError::LinkEscapes {
        rel: rel.to_string(),
        target,
        base: shown_base.to_path_buf(),
    })
}

/// Where a symbolic link takes `path` (a file found by walking `folder`) when that is outside
/// `folder`, by the rule of [`contained_path`]; `None` when it stays inside.
pub fn link_out_of(path: &Path, folder: &Path) -> Option<PathBuf> {
    match refuse_links_out(path, "", folder, &[folder]) {
        Err(PathError::LinkEscapes { target, .. }) => Some(target),
        _ => None,
    }
}

/// Where `path` really is: the longest part of it that exists, canonicalized (links
/// resolved), and the rest, which holds no link since it does not exist, by name.
fn real_path(path: &Path) -> PathBuf {
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let parts: Vec<_> = absolute.components().collect();
    for existing in (1..=parts.len()).rev() {
        let prefix: PathBuf = parts[..existing].iter().collect();
        if let Ok(mut real) = std::fs::canonicalize(&prefix) {
            real.extend(&parts[existing..]);
            return lexical(&real);
        }
    }
    lexical(&absolute)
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
    if !(path.starts_with(lexical(project_root)) || path.starts_with(lexical(folder))) {
        return Err(PathError::EscapesProject {
            rel: rel.to_string(),
            project_root: project_root.to_path_buf(),
        });
    }
    refuse_links_out(&path, rel, project_root, &[project_root, folder])?;
    Ok(path)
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

    #[test]
    fn a_byte_order_mark_is_dropped_and_bad_bytes_are_located() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("g.ron");
        std::fs::write(&path, b"\xEF\xBB\xBFGraph()").expect("write");
        assert_eq!(read_to_string(&path).expect("BOM accepted"), "Graph()");
        // `é` is two bytes and one column: the stray 0xFF is byte 3 + 6 = 9 (BOM, `a\n`, `b`,
        // `é`, `c`), line 2, column 4.
        std::fs::write(&path, b"\xEF\xBB\xBFa\nb\xC3\xA9c\xFF").expect("write");
        let e = read_to_string(&path).expect_err("0xFF is not UTF-8");
        assert_eq!(
            e.to_string(),
            "invalid UTF-8 at byte 9 (line 2, column 4); this is not a UTF-8 text file"
        );
    }

    #[test]
    fn what_is_not_a_regular_file_is_named() {
        let dir = tempfile::tempdir().expect("temp dir");
        assert_eq!(
            not_a_regular_file(dir.path()).as_deref(),
            Some("is not a regular file (a directory)")
        );
        assert_eq!(
            not_a_regular_file(&dir.path().join("missing")).as_deref(),
            Some("does not exist")
        );
        let file = dir.path().join("f");
        std::fs::write(&file, "x").expect("write");
        assert_eq!(not_a_regular_file(&file), None);
    }

    #[cfg(unix)]
    #[test]
    fn links_that_lead_out_are_refused_and_links_inside_are_followed() {
        use std::os::unix::fs::symlink;
        let dir = tempfile::tempdir().expect("temp dir");
        let outside = dir.path().join("secret.txt");
        std::fs::write(&outside, "secret").expect("write");
        let project = dir.path().join("project");
        let shaders = project.join("shaders");
        std::fs::create_dir_all(shaders.join("util")).expect("mkdir");
        std::fs::write(shaders.join("util/blur.wgsl"), "").expect("write");
        symlink(&outside, shaders.join("leak.wgsl")).expect("symlink");
        symlink(dir.path(), shaders.join("up")).expect("symlink");
        symlink("util/blur.wgsl", shaders.join("alias.wgsl")).expect("symlink");
        let real_secret = std::fs::canonicalize(&outside).expect("real");
        for rel in ["leak.wgsl", "up/secret.txt"] {
            assert_eq!(
                contained_path(&shaders, rel),
                Err(PathError::LinkEscapes {
                    rel: rel.to_string(),
                    target: real_secret.clone(),
                    base: shaders.clone(),
                })
            );
        }
        // Not there yet: resolved as far as it exists (through `up`, out of the folder).
        assert!(matches!(
            contained_path(&shaders, "up/new.wgsl"),
            Err(PathError::LinkEscapes { .. })
        ));
        assert_eq!(
            contained_path(&shaders, "alias.wgsl"),
            Ok(shaders.join("alias.wgsl"))
        );
        assert_eq!(
            link_out_of(&shaders.join("leak.wgsl"), &shaders),
            Some(real_secret.clone())
        );
        assert_eq!(link_out_of(&shaders.join("alias.wgsl"), &shaders), None);
        let graphs = project.join("graphs");
        std::fs::create_dir_all(&graphs).expect("mkdir");
        symlink(&outside, graphs.join("paper.png")).expect("symlink");
        let e = path_beside(&graphs, "paper.png", &project).expect_err("leads out");
        assert!(
            e.to_string().contains("leads through a symbolic link to"),
            "{e}"
        );
        // A device is let through, for the reader to refuse by its kind.
        symlink("/dev/zero", graphs.join("zero.bin")).expect("symlink");
        assert!(contained_path(&graphs, "zero.bin").is_ok());
    }

    #[test]
    fn an_interrupted_write_leaves_no_temporary_file() {
        let dir = tempfile::tempdir().expect("temp dir");
        let out = dir.path().join("out.png");
        std::fs::write(&out, "previous").expect("write");
        let tmp = sibling_temp(&out);
        std::fs::write(&tmp, "half an image").expect("write");
        assert!(remove_temporary_files() >= 1);
        assert!(!tmp.exists());
        assert_eq!(std::fs::read_to_string(&out).expect("read"), "previous");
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
