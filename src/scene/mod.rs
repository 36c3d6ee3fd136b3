//! Where the facade's scenes come from: the built-in scene ([`builtin`]), TOML scene files
//! ([`mod@file`]) and glTF 2.0 files ([`gltf`]), each read into a validated
//! [`gnomon_geometry::scene::Scene`], or a [`SceneError`] that says which file, which item
//! and what is wrong.

pub mod animation;
pub mod builtin;
pub mod file;
pub mod gltf;

pub use file::{
    load_animated_scene, load_scene, load_scene_with_warnings, parse_animated_scene, parse_scene,
};

use std::fmt;
use std::path::{Path, PathBuf};

/// Why a scene could not be had.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SceneError {
    /// The file could not be read.
    Read {
        /// The file.
        path: PathBuf,
        /// The system's reason.
        error: String,
    },
    /// The text or bytes are not a scene file of the expected shape: TOML syntax with line
    /// and column, an unknown or missing key; glTF that does not parse.
    Format {
        /// The file, where there is one.
        path: Option<PathBuf>,
        /// The parser's message.
        message: String,
    },
    /// One item whose values make no scene: a mesh whose OBJ is broken, an instance of a
    /// missing mesh, a degenerate light or camera, a bad glTF accessor.
    Item {
        /// The file, where there is one.
        path: Option<PathBuf>,
        /// The item, as the file names it: `mesh 0 ("knot")`, `instance 3`, `light 1`.
        item: String,
        /// What is wrong with it.
        problem: String,
    },
    /// The scene as a whole does not validate.
    Invalid {
        /// The file, where there is one.
        path: Option<PathBuf>,
        /// What is wrong.
        problem: String,
    },
}

impl SceneError {
    /// An item's problem.
    pub fn item(item: impl Into<String>, problem: impl fmt::Display) -> Self {
        Self::Item {
            path: None,
            item: item.into(),
            problem: problem.to_string(),
        }
    }

    /// The same error, of the file `at`.
    #[must_use]
    pub fn in_file(mut self, at: &Path) -> Self {
        match &mut self {
            Self::Read { .. } => {}
            Self::Format { path, .. } | Self::Item { path, .. } | Self::Invalid { path, .. } => {
                *path = Some(at.to_path_buf());
            }
        }
        self
    }
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let file = |f: &mut fmt::Formatter<'_>, path: &Option<PathBuf>| match path {
            Some(p) => write!(f, "{}: ", p.display()),
            None => Ok(()),
        };
        match self {
            Self::Read { path, error } => write!(f, "{}: {error}", path.display()),
            Self::Format { path, message } => {
                file(f, path)?;
                f.write_str(message)
            }
            Self::Item {
                path,
                item,
                problem,
            } => {
                file(f, path)?;
                write!(f, "{item}: {problem}")
            }
            Self::Invalid { path, problem } => {
                file(f, path)?;
                f.write_str(problem)
            }
        }
    }
}

impl std::error::Error for SceneError {}
