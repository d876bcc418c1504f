//! The library's one error type: every failure names what was wrong and where (file, line,
//! flag), so the command line can print it as one sentence.

use std::path::PathBuf;

/// Everything that can go wrong while building a scene, rendering or writing an image.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read or written.
    #[error("{}: {}", shown_path(path), one_line(&cause.to_string()))]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said (in the message, so not also a `source`).
        cause: std::io::Error,
    },
    /// A mesh file is malformed.
    #[error("{}{}: {}", shown_path(path), line.map(|l| format!(":{l}")).unwrap_or_default(), one_line(message))]
    Mesh {
        /// The file.
        path: PathBuf,
        /// The 1-based line, when the format has lines and it is known.
        line: Option<usize>,
        /// What was found and what was expected.
        message: String,
    },
    /// A scene file is malformed.
    #[error("{}: {}", shown_path(path), one_line(message))]
    Scene {
        /// The file.
        path: PathBuf,
        /// What was found and what was expected (with line and column where known).
        message: String,
    },
    /// A mesh with no triangles to draw.
    #[error("{}: the mesh has no triangles", shown(what))]
    EmptyMesh {
        /// The file or built-in name.
        what: String,
    },
    /// A material name that is not in the library.
    #[error("unknown material {}{}", quoted(name), suggest(suggestions))]
    UnknownMaterial {
        /// The name asked for.
        name: String,
        /// The nearest names in the library.
        suggestions: Vec<String>,
    },
    /// A built-in shape that does not exist, or whose parameters are wrong.
    #[error("{}", one_line(.0))]
    Shape(String),
    /// A value (a flag, a field of a scene file) that is out of its range, NaN or infinite.
    #[error("{}: {}", shown(what), one_line(message))]
    Invalid {
        /// The flag or field.
        what: String,
        /// What was found and what was expected.
        message: String,
    },
    /// PNG encoding failed.
    #[error("encoding PNG: {0}")]
    Png(#[from] png::EncodingError),
    /// GIF encoding failed.
    #[cfg(feature = "figures")]
    #[error("encoding GIF: {0}")]
    Gif(#[from] gif::EncodingError),
}

fn suggest(names: &[String]) -> String {
    match names {
        [] => "; `phong materials` lists them".to_owned(),
        [one] => format!("; did you mean '{one}'?"),
        many => format!("; did you mean one of: {}?", many.join(", ")),
    }
}

impl Error {
    /// An [`Error::Invalid`] for the value `what`.
    #[must_use]
    pub fn invalid(what: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Invalid { what: what.into(), message: message.into() }
    }

    pub(crate) fn io(path: impl Into<PathBuf>, cause: std::io::Error) -> Self {
        Self::Io { path: path.into(), cause }
    }
}

/// The longest file name or name a message shows whole; longer ones keep their start and
/// end around an ellipsis, so that a 10 MB name cannot make a 10 MB message.
const NAME_CHARS: usize = 160;

/// The longest piece of a file's own text a message quotes.
const QUOTE_CHARS: usize = 60;

/// The longest message: one line a terminal, a log or a file manager can show.
pub const MESSAGE_CHARS: usize = 600;

/// `s` with control characters escaped (`\n`, `\x1b`), so that a name cannot move the
/// cursor, clear the screen or start a new line on the user's terminal, and cut to at most
/// `max` characters around an ellipsis.
#[must_use]
pub fn bounded(s: &str, max: usize) -> String {
    let mut escaped = String::with_capacity(s.len().min(4 * max));
    // Escaping stops well past the cut, so a huge string costs no more than a short one.
    for (chars, c) in s.chars().enumerate() {
        if chars > 2 * max + 8 {
            escaped.push_str("....");
            break;
        }
        match c {
            '\n' => escaped.push_str("\\n"),
            '\r' => escaped.push_str("\\r"),
            '\t' => escaped.push_str("\\t"),
            c if c.is_control() => escaped.push_str(&format!("\\x{:02x}", u32::from(c))),
            c => escaped.push(c),
        }
    }
    let n = escaped.chars().count();
    if n <= max {
        return escaped;
    }
    let keep = max.saturating_sub(1) / 2;
    let head: String = escaped.chars().take(keep).collect();
    let tail: String = escaped.chars().skip(n - keep).collect();
    format!("{head}…{tail}")
}

/// A name (a mesh's, a flag's) as a message shows it: escaped and bounded.
#[must_use]
pub fn shown(name: &str) -> String {
    bounded(name, NAME_CHARS)
}

/// A path as a message shows it: escaped and bounded.
#[must_use]
pub fn shown_path(path: &std::path::Path) -> String {
    bounded(&path.to_string_lossy(), NAME_CHARS)
}

/// Text from a file, quoted in a message: `'...'`, escaped and bounded.
#[must_use]
pub fn quoted(text: &str) -> String {
    format!("'{}'", bounded(text, QUOTE_CHARS))
}

/// A whole message on one line: lines joined with `; `, control characters escaped, at
/// most [`MESSAGE_CHARS`] characters. (Dependencies' messages can span lines: a PLY
/// header error took 3 to 4.)
#[must_use]
pub fn one_line(message: &str) -> String {
    let joined: Vec<&str> = message.lines().map(str::trim).filter(|l| !l.is_empty()).collect();
    bounded(&joined.join("; "), MESSAGE_CHARS)
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
