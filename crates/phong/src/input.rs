//! What phong reads, and the limits on it: every file goes through [`read_file`], which
//! reads only regular files and only up to a budget; a model's references (glTF buffers, a
//! scene's meshes) are resolved by [`resolve_reference`], inside the model's folder unless
//! the caller widens it; and the identity of every file read is kept, so that no output of
//! the same run replaces one ([`is_input`]).

use crate::error::{Error, Result};
use std::collections::HashSet;
use std::io::Read;
use std::path::{Component, Path, PathBuf};
use std::sync::{Mutex, PoisonError};

/// The most bytes a mesh or scene file may have unless the caller raises it: large enough
/// for a 40M-triangle binary STL, small enough that a file cannot take a desktop's memory.
pub const DEFAULT_MAX_FILE_BYTES: u64 = 2 << 30;

/// Where a model's references (a glTF file's buffers, a scene file's meshes) may lead.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum References {
    /// Only to files in the model's folder or below it, through no symlink that leaves it:
    /// a thumbnail of an uploaded file can never show `/etc/passwd`.
    #[default]
    Beside,
    /// Also to absolute paths and paths through `..` (`--allow-outside`). URIs with a scheme
    /// (`file:`, `http:`) are still refused.
    Anywhere,
}

/// (device, inode) of the files read in this process.
static READ: Mutex<Option<HashSet<(u64, u64)>>> = Mutex::new(None);

#[cfg(unix)]
fn identity(meta: &std::fs::Metadata) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    Some((meta.dev(), meta.ino()))
}

#[cfg(not(unix))]
fn identity(_: &std::fs::Metadata) -> Option<(u64, u64)> {
    None
}

fn remember(meta: &std::fs::Metadata) {
    if let Some(id) = identity(meta) {
        READ.lock().unwrap_or_else(PoisonError::into_inner).get_or_insert_with(HashSet::new).insert(id);
    }
}

/// The (device, inode) of the file `path` leads to, if it exists (and the platform has them).
#[must_use]
pub fn identity_of(path: &Path) -> Option<(u64, u64)> {
    std::fs::metadata(path).ok().as_ref().and_then(identity)
}

/// An error unless `path` is no file this process has read as input: what every writer
/// checks before it touches `path`.
///
/// # Errors
/// [`Error::Io`] naming `path`, when it is an input.
pub fn refuse_input(path: &Path) -> Result<()> {
    if is_input(path) {
        return Err(Error::io(
            path,
            std::io::Error::other("is an input of this run; phong never writes over its input (name another output)"),
        ));
    }
    Ok(())
}

/// Whether `path` is (or, through a symlink, leads to) a file this process has read as input:
/// the output writer refuses to replace one, by identity, whatever name it goes by.
#[must_use]
pub fn is_input(path: &Path) -> bool {
    let read = READ.lock().unwrap_or_else(PoisonError::into_inner);
    let Some(read) = read.as_ref() else { return false };
    [std::fs::metadata(path), std::fs::symlink_metadata(path)]
        .into_iter()
        .flatten()
        .filter_map(|m| identity(&m))
        .any(|id| read.contains(&id))
}

/// Reads a whole input file: a regular file (not a folder, a device or a pipe, which could
/// block or never end), of at most `max_bytes` bytes.
///
/// # Errors
/// [`Error::Io`] naming `path`.
pub fn read_file(path: &Path, max_bytes: u64) -> Result<Vec<u8>> {
    read_bounded(path, max_bytes, None)
}

/// Reads exactly `len` bytes from the start of `path` (a glTF buffer's declared
/// `byteLength`), whatever the file's size beyond them.
#[cfg_attr(not(feature = "formats"), allow(dead_code))] // (glTF buffers)
pub(crate) fn read_prefix(path: &Path, len: u64, max_bytes: u64) -> Result<Vec<u8>> {
    read_bounded(path, max_bytes, Some(len))
}

fn read_bounded(path: &Path, max_bytes: u64, exactly: Option<u64>) -> Result<Vec<u8>> {
    let input = InputFile::open_checked(path, max_bytes, exactly)?;
    input.read_all(exactly)
}

/// An input file opened for reading, after the checks of [`read_file`] (a regular file,
/// within the budget), for a reader that takes it in pieces rather than whole: a binary STL
/// is welded a block at a time, so its bytes never need to be in memory together.
pub(crate) struct InputFile {
    file: std::fs::File,
    len: u64,
    max_bytes: u64,
    path: PathBuf,
}

impl InputFile {
    /// Opens `path` as [`read_file`] would read it.
    ///
    /// # Errors
    /// As [`read_file`].
    pub(crate) fn open(path: &Path, max_bytes: u64) -> Result<Self> {
        Self::open_checked(path, max_bytes, None)
    }

    fn open_checked(path: &Path, max_bytes: u64, exactly: Option<u64>) -> Result<Self> {
        let fail = |m: String| Error::io(path, std::io::Error::other(m));
        let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
        if meta.is_dir() {
            return Err(fail("is a directory, not a file".into()));
        }
        if !meta.is_file() {
            return Err(fail("is not a regular file (a device, pipe or socket), so it is not read".into()));
        }
        let file = open_nonblocking(path).map_err(|e| Error::io(path, e))?;
        // The path may have changed between the two looks: judge the file that was opened.
        let meta = file.metadata().map_err(|e| Error::io(path, e))?;
        if !meta.is_file() {
            return Err(fail("is not a regular file (a device, pipe or socket), so it is not read".into()));
        }
        let want = exactly.unwrap_or(meta.len());
        if want > max_bytes {
            return Err(fail(format!(
                "{want} bytes, over the file budget of {max_bytes} (raise it with --max-file-size)"
            )));
        }
        remember(&meta);
        Ok(Self { file, len: meta.len(), max_bytes, path: path.to_owned() })
    }

    /// The file's size when it was opened.
    pub(crate) fn len(&self) -> u64 {
        self.len
    }

    /// Its first `n` bytes, or all of it when shorter.
    ///
    /// # Errors
    /// [`Error::Io`] naming the file.
    pub(crate) fn head(&mut self, n: usize) -> Result<Vec<u8>> {
        let mut head = Vec::with_capacity(n.min(usize::try_from(self.len).unwrap_or(n)));
        self.seek_to(0)?;
        (&mut self.file).take(n as u64).read_to_end(&mut head).map_err(|e| Error::io(&self.path, e))?;
        Ok(head)
    }

    /// Fills `buf` from byte `offset` on; a file that has shrunk since it was opened is an
    /// error, not a short read.
    ///
    /// # Errors
    /// [`Error::Io`] naming the file.
    pub(crate) fn read_at(&mut self, offset: u64, buf: &mut [u8]) -> Result<()> {
        self.seek_to(offset)?;
        self.file.read_exact(buf).map_err(|e| {
            let message = if e.kind() == std::io::ErrorKind::UnexpectedEof {
                format!("ended before byte {}: it changed while it was read", offset + buf.len() as u64)
            } else {
                e.to_string()
            };
            Error::io(&self.path, std::io::Error::new(e.kind(), message))
        })
    }

    fn seek_to(&mut self, offset: u64) -> Result<()> {
        use std::io::Seek;
        self.file.seek(std::io::SeekFrom::Start(offset)).map(drop).map_err(|e| Error::io(&self.path, e))
    }

    /// All of it (exactly `exactly` bytes, when given), within the budget.
    ///
    /// # Errors
    /// [`Error::Io`] naming the file; a file grown past the budget since it was opened.
    pub(crate) fn read_all(mut self, exactly: Option<u64>) -> Result<Vec<u8>> {
        let path = self.path.clone();
        let fail = |m: String| Error::io(&path, std::io::Error::other(m));
        let max_bytes = self.max_bytes;
        self.seek_to(0)?;
        // One byte past the budget tells a file that grew (or lied about its size) from one
        // that fits; never more, whatever the file holds.
        let cap = exactly.unwrap_or(max_bytes.saturating_add(1));
        let want = exactly.unwrap_or(self.len);
        let mut bytes = Vec::with_capacity(usize::try_from(want).unwrap_or(0));
        self.file.take(cap).read_to_end(&mut bytes).map_err(|e| Error::io(&path, e))?;
        if exactly.is_none() && bytes.len() as u64 > max_bytes {
            return Err(fail(format!("over the file budget of {max_bytes} bytes (raise it with --max-file-size)")));
        }
        Ok(bytes)
    }
}

/// Opens `path` for reading without waiting: a FIFO swapped in after the check would
/// otherwise block the open until a writer came.
fn open_nonblocking(path: &Path) -> std::io::Result<std::fs::File> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK | libc::O_NOCTTY);
    }
    options.open(path)
}

/// The file that `reference` (as written in the model file `model`: a relative path, or a
/// URI with `%XX` escapes when `uri`) names, checked against `policy`: by default inside the
/// model's folder, after `..` and symlinks are resolved.
///
/// # Errors
/// A message saying why the reference is refused (for the caller to place in its file).
#[cfg_attr(not(any(feature = "formats", feature = "scene-files")), allow(dead_code))] // (references: glTF buffers, scene meshes)
pub(crate) fn resolve_reference(
    model: &Path,
    reference: &str,
    uri: bool,
    policy: References,
) -> std::result::Result<PathBuf, String> {
    let decoded = if uri { percent_decode(reference)? } else { reference.to_owned() };
    let shown = crate::error::quoted(reference);
    if decoded.is_empty() || decoded.contains('\0') {
        return Err(format!("the reference {shown} names no file"));
    }
    if has_scheme(&decoded) {
        return Err(format!("the reference {shown} is a URI with a scheme; only files beside the model are read"));
    }
    let dir = match model.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let relative = Path::new(&decoded);
    let widen = "(--allow-outside reads it)";
    if policy == References::Beside {
        let prefixed = relative.components().any(|c| matches!(c, Component::Prefix(_)));
        if relative.is_absolute() || prefixed || decoded.starts_with(['/', '\\']) {
            return Err(format!("the reference {shown} is an absolute path, outside the model's folder {widen}"));
        }
        // `..` that climbs above the folder, counted before touching the file system.
        let mut depth = 0i32;
        for part in decoded.split(['/', '\\']) {
            match part {
                "" | "." => {}
                ".." => depth -= 1,
                _ => depth += 1,
            }
            if depth < 0 {
                return Err(format!("the reference {shown} leads outside the model's folder {widen}"));
            }
        }
    }
    let file = dir.join(relative);
    if policy == References::Beside {
        // Symlinks are judged where they lead: both sides canonical.
        let root = dir.canonicalize().map_err(|e| format!("the model's folder: {e}"))?;
        let target = file.canonicalize().map_err(|e| format!("{}: {e}", crate::error::shown_path(&file)))?;
        if !target.starts_with(&root) {
            return Err(format!("the reference {shown} leads outside the model's folder, through a symlink {widen}"));
        }
    }
    Ok(file)
}

/// `scheme:` at the start (RFC 3986: a letter, then letters, digits, `+`, `-`, `.`).
#[cfg_attr(not(any(feature = "formats", feature = "scene-files")), allow(dead_code))] // (references: glTF buffers, scene meshes)
fn has_scheme(s: &str) -> bool {
    let Some((scheme, _)) = s.split_once(':') else { return false };
    let mut chars = scheme.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c))
}

/// `%XX` escapes decoded (glTF's URIs are URI-encoded, so `..%2F` is `../`).
#[cfg_attr(not(any(feature = "formats", feature = "scene-files")), allow(dead_code))] // (references: glTF buffers, scene meshes)
fn percent_decode(s: &str) -> std::result::Result<String, String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes.get(i + 1..i + 3).and_then(|h| std::str::from_utf8(h).ok());
            let value = hex.and_then(|h| u8::from_str_radix(h, 16).ok());
            let Some(value) = value else {
                return Err(format!("the reference {} has a bad %-escape", crate::error::quoted(s)));
            };
            out.push(value);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| format!("the reference {} is not UTF-8", crate::error::quoted(s)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn references_stay_in_the_models_folder() {
        let dir = tempfile::tempdir().unwrap();
        let sub = dir.path().join("m");
        std::fs::create_dir_all(sub.join("deep")).unwrap();
        std::fs::write(sub.join("deep/b.bin"), b"x").unwrap();
        std::fs::write(dir.path().join("outside.bin"), b"x").unwrap();
        let model = sub.join("model.gltf");
        let ok = |r: &str| resolve_reference(&model, r, true, References::Beside);
        assert!(ok("deep/b.bin").is_ok());
        assert!(ok("deep/../deep/b.bin").is_ok());
        assert!(ok("deep%2Fb.bin").is_ok());
        for bad in ["../outside.bin", "deep/../../outside.bin", "..%2Foutside.bin", "/etc/passwd", "file:///etc/passwd"]
        {
            assert!(ok(bad).is_err(), "{bad}");
        }
        assert!(ok("http://example.com/b.bin").unwrap_err().contains("scheme"));
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(dir.path().join("outside.bin"), sub.join("link.bin")).unwrap();
            assert!(ok("link.bin").unwrap_err().contains("symlink"));
        }
        let anywhere = resolve_reference(&model, "../outside.bin", true, References::Anywhere);
        assert!(anywhere.is_ok());
    }

    #[test]
    fn only_regular_files_are_read_and_no_more_than_the_budget() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("f");
        std::fs::write(&f, vec![7u8; 100]).unwrap();
        assert_eq!(read_file(&f, 100).unwrap().len(), 100);
        assert!(read_file(&f, 99).unwrap_err().to_string().contains("--max-file-size"));
        assert_eq!(read_prefix(&f, 10, 100).unwrap().len(), 10);
        assert!(read_file(dir.path(), 100).is_err());
        #[cfg(unix)]
        assert!(read_file(Path::new("/dev/zero"), 1 << 20).unwrap_err().to_string().contains("not a regular file"));
        assert!(is_input(&f));
    }
}
