//! The library's one error type: every failure names what was wrong and where (file, line,
//! flag), so the command line can print it as one sentence.

use std::path::PathBuf;

/// Everything that can go wrong while building a scene, rendering or writing an image.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read or written.
    #[error("{}: {cause}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said (in the message, so not also a `source`).
        cause: std::io::Error,
    },
    /// A mesh file is malformed.
    #[error("{}{}: {message}", path.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
    Mesh {
        /// The file.
        path: PathBuf,
        /// The 1-based line, when the format has lines and it is known.
        line: Option<usize>,
        /// What was found and what was expected.
        message: String,
    },
    /// A scene file is malformed.
    #[error("{}: {message}", path.display())]
    Scene {
        /// The file.
        path: PathBuf,
        /// What was found and what was expected (with line and column where known).
        message: String,
    },
    /// A mesh with no triangles to draw.
    #[error("{what}: the mesh has no triangles")]
    EmptyMesh {
        /// The file or built-in name.
        what: String,
    },
    /// A material name that is not in the library.
    #[error("unknown material '{name}'{}", suggest(suggestions))]
    UnknownMaterial {
        /// The name asked for.
        name: String,
        /// The nearest names in the library.
        suggestions: Vec<String>,
    },
    /// A built-in shape that does not exist, or whose parameters are wrong.
    #[error("{0}")]
    Shape(String),
    /// A value (a flag, a field of a scene file) that is out of its range, NaN or infinite.
    #[error("{what}: {message}")]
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

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
