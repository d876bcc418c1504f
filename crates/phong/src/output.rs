//! The finished picture and its one output format: 8-bit RGB PNG, written atomically (to a
//! temporary file beside the target, renamed over it only once complete).

use crate::error::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, PoisonError};

/// An RGB image, 8 bits per channel, rows top to bottom.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height` pixels of `[r, g, b]`, row-major, top row first.
    pub data: Vec<u8>,
}

impl Image {
    /// The pixel at column `x`, row `y` (row 0 at the top).
    ///
    /// # Panics
    /// When `(x, y)` is outside the image.
    #[must_use]
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        assert!(x < self.width && y < self.height, "pixel ({x}, {y}) outside {}x{}", self.width, self.height);
        let i = 3 * (y as usize * self.width as usize + x as usize);
        [self.data[i], self.data[i + 1], self.data[i + 2]]
    }

    /// Encodes the image as PNG into `out`. Large images use the fastest compression level:
    /// past a megapixel the encoder would otherwise take longer than the render.
    ///
    /// # Errors
    /// [`Error::Png`] when the writer fails.
    pub fn write_png<W: Write>(&self, out: W) -> Result<()> {
        let mut encoder = png::Encoder::new(out, self.width, self.height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let pixels = u64::from(self.width) * u64::from(self.height);
        encoder.set_compression(if pixels > 1 << 20 { png::Compression::Fastest } else { png::Compression::Fast });
        let mut writer = encoder.write_header()?;
        writer.write_image_data(&self.data)?;
        writer.finish()?;
        Ok(())
    }

    /// Writes the image as PNG to `path`, atomically: on any error no file is left at `path`
    /// (and an existing one is untouched).
    ///
    /// # Errors
    /// [`Error::Io`] naming `path`, or [`Error::Png`].
    pub fn save_png(&self, path: &Path) -> Result<()> {
        let mut png_error = None;
        let written = write_atomically(path, |out| {
            self.write_png(out).map_err(|e| {
                let io = std::io::Error::other(e.to_string());
                png_error = Some(e);
                io
            })
        });
        match (written, png_error) {
            (Err(_), Some(e)) => Err(e),
            (result, _) => result,
        }
    }

    /// Decodes an 8-bit RGB or RGBA PNG (alpha dropped), e.g. a reference image.
    ///
    /// # Errors
    /// [`Error::Io`] or [`Error::Invalid`] for other PNG kinds.
    pub fn load_png(path: &Path) -> Result<Self> {
        let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
        let bad = |m: String| Error::invalid(path.display().to_string(), m);
        let mut reader =
            png::Decoder::new(std::io::BufReader::new(file)).read_info().map_err(|e| bad(e.to_string()))?;
        let mut buf = vec![0; reader.output_buffer_size().ok_or_else(|| bad("image too large".into()))?];
        let info = reader.next_frame(&mut buf).map_err(|e| bad(e.to_string()))?;
        let channels = match (info.color_type, info.bit_depth) {
            (png::ColorType::Rgb, png::BitDepth::Eight) => 3,
            (png::ColorType::Rgba, png::BitDepth::Eight) => 4,
            other => return Err(bad(format!("{other:?} PNG; expected 8-bit RGB or RGBA"))),
        };
        let data = buf[..info.buffer_size()].chunks_exact(channels).flat_map(|p| [p[0], p[1], p[2]]).collect();
        Ok(Self { width: info.width, height: info.height, data })
    }
}

/// Writes a file atomically: `write` fills a temporary file beside `path`, which is synced and
/// renamed over `path` only if everything succeeded; on any error nothing is left behind and
/// an existing file is untouched. The file is readable by others (0644), not private as
/// temporary files are created.
///
/// Three cases are not renamed over: a file this process read as input (by identity, so
/// whatever name or link leads to it) is refused; a character device or a FIFO (`/dev/null`,
/// a pipe) is written in place, as standard output is; anything else that is not a regular
/// file (a folder, a block device, a socket) is refused.
///
/// # Errors
/// [`Error::Io`] naming `path` (or [`Error::Invalid`] when its folder does not exist).
pub fn write_atomically(path: &Path, write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) -> Result<()> {
    let refuse = |why: &str| Error::io(path, std::io::Error::other(why.to_owned()));
    crate::input::refuse_input(path)?;
    if let Ok(meta) = std::fs::metadata(path) {
        if meta.is_dir() {
            return Err(refuse("is a folder; name a file to write"));
        }
        if !meta.is_file() {
            #[cfg(unix)]
            {
                use std::os::unix::fs::FileTypeExt;
                let kind = meta.file_type();
                if kind.is_char_device() || kind.is_fifo() {
                    let file = std::fs::OpenOptions::new().write(true).open(path).map_err(|e| Error::io(path, e))?;
                    let mut out = std::io::BufWriter::new(file);
                    write(&mut out).map_err(|e| Error::io(path, e))?;
                    return out.flush().map_err(|e| Error::io(path, e));
                }
            }
            return Err(refuse("is not a regular file, a character device or a pipe; phong writes none other"));
        }
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(Error::invalid(
            path.display().to_string(),
            format!("cannot write: there is no folder {}", dir.display()),
        ));
    }
    // Declared before the file, so dropped after it: the file is never unlisted while it
    // is still there.
    let mut listed = Unfinished(None);
    let mut tmp = {
        let mut unfinished = unfinished();
        let tmp = tempfile::Builder::new().prefix(".phong-").suffix(".tmp").tempfile_in(dir).map_err(|e| {
            Error::io(path, std::io::Error::new(e.kind(), format!("cannot write in {}: {}", dir.display(), e.kind())))
        })?;
        unfinished.push(tmp.path().to_path_buf());
        listed.0 = Some(tmp.path().to_path_buf());
        tmp
    };
    {
        let mut out = std::io::BufWriter::new(tmp.as_file_mut());
        write(&mut out).map_err(|e| Error::io(path, e))?;
        out.flush().map_err(|e| Error::io(path, e))?;
    }
    tmp.as_file().sync_all().map_err(|e| Error::io(path, e))?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file().set_permissions(std::fs::Permissions::from_mode(0o644)).map_err(|e| Error::io(path, e))?;
    }
    tmp.persist(path).map_err(|e| Error::io(path, e.error))?;
    Ok(())
}

/// The files written so far by each [`Sequence`] not yet complete, for
/// [`remove_unfinished_files`].
static PARTIAL: Mutex<Vec<Vec<PathBuf>>> = Mutex::new(Vec::new());

/// An output of several files (a turntable's numbered PNGs): all of them, or none. Each file
/// is written atomically; until [`Sequence::complete`], an error (the guard dropped) or an
/// interruption ([`remove_unfinished_files`]) removes those already written, so that no run
/// leaves 22 of 40 frames behind.
pub struct Sequence {
    slot: usize,
}

impl Sequence {
    /// A sequence with no files yet.
    #[must_use]
    #[expect(clippy::new_without_default, reason = "a sequence registers itself: made on purpose")]
    pub fn new() -> Self {
        let mut partial = PARTIAL.lock().unwrap_or_else(PoisonError::into_inner);
        partial.push(Vec::new());
        Self { slot: partial.len() - 1 }
    }

    /// Writes `image` to `path` as one file of the sequence.
    ///
    /// # Errors
    /// As [`Image::save_png`].
    pub fn save_png(&mut self, image: &Image, path: &Path) -> Result<()> {
        // An input is refused before it is listed: listed, a failed sequence would remove it.
        crate::input::refuse_input(path)?;
        // Listed before the write: a signal between the rename and the listing would leave it.
        PARTIAL.lock().unwrap_or_else(PoisonError::into_inner)[self.slot].push(path.to_owned());
        let written = image.save_png(path);
        if written.is_err() {
            // Not written: whatever is there stays.
            PARTIAL.lock().unwrap_or_else(PoisonError::into_inner)[self.slot].pop();
        }
        written
    }

    /// The sequence is whole: its files stay.
    pub fn complete(self) {
        PARTIAL.lock().unwrap_or_else(PoisonError::into_inner)[self.slot].clear();
    }
}

impl Drop for Sequence {
    fn drop(&mut self) {
        let files = std::mem::take(&mut PARTIAL.lock().unwrap_or_else(PoisonError::into_inner)[self.slot]);
        for path in files {
            let _ = std::fs::remove_file(path);
        }
    }
}

/// The temporary files of the atomic writes in progress, for [`remove_unfinished_files`].
static UNFINISHED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn unfinished() -> MutexGuard<'static, Vec<PathBuf>> {
    UNFINISHED.lock().unwrap_or_else(PoisonError::into_inner)
}

/// A write's temporary file in [`UNFINISHED`], until the write is over (renamed or failed).
struct Unfinished(Option<PathBuf>);

impl Drop for Unfinished {
    fn drop(&mut self) {
        let Some(path) = &self.0 else { return };
        let mut unfinished = unfinished();
        if let Some(i) = unfinished.iter().position(|p| p == path) {
            unfinished.swap_remove(i);
        }
    }
}

/// Deletes the temporary file of every [`write_atomically`] in progress, and stops any other
/// from starting or finishing: for a handler of Ctrl+C or of a termination signal, which
/// then ends the process. (A signal ends it without running destructors, which would leave
/// the temporary files behind.) Writes already renamed into place are complete; the others
/// leave nothing. Never returns control to the writes: call it only just before exiting.
pub fn remove_unfinished_files() {
    let unfinished = unfinished();
    for path in unfinished.iter() {
        // Gone already is fine: that write was just renamed into place, or failed.
        let _ = std::fs::remove_file(path);
    }
    let partial = PARTIAL.lock().unwrap_or_else(PoisonError::into_inner);
    for path in partial.iter().flatten() {
        let _ = std::fs::remove_file(path);
    }
    std::mem::forget(partial);
    // Held until the process ends: no write makes another temporary file, and none that
    // was cut short finishes.
    std::mem::forget(unfinished);
}
/// `image`'s buffer resized to `len` bytes, its old contents kept: for a caller that writes
/// every byte, so a frame of the same size needs no fresh (or zeroed) memory.
pub(crate) fn reuse_buffer(image: &mut Image, len: usize) -> Vec<u8> {
    let mut data = std::mem::take(&mut image.data);
    data.resize(len, 0);
    data
}
