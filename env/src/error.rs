//! The environment crate's one error type. Every public function returns [`Error`], so a
//! caller (the trainer, the Python package) can tell a bad config from a missing file from a
//! refused step without parsing messages.

use std::path::{Path, PathBuf};
use wakesteer_export::ExportError;
use wakesteer_plot::PlotError;
use wakesteer_runtime::{BlobError, ControllerError};
use wakesteer_sim::loads::surrogate::SurrogateError;
use wakesteer_sim::turbulence_box::BoxError;
use wakesteer_sim::validate::InvalidInput;

use crate::env::EnvError;

/// Why an environment, config or evaluation operation failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file or folder could not be read, written or created.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What the file system said.
        source: std::io::Error,
    },
    /// A TOML file (config, evaluation summary) does not parse or has unknown keys.
    #[error("{}: {source}", path.as_ref().map_or("config".into(), |p| p.display().to_string()))]
    Toml {
        /// The file, when one was read.
        path: Option<PathBuf>,
        /// The parser's message (line, column, key).
        source: toml::de::Error,
    },
    /// A value could not be written as TOML.
    #[error("TOML output: {0}")]
    TomlWrite(#[from] toml::ser::Error),
    /// A config value that parses but is not valid; the message names the key and the range.
    #[error("{0}")]
    Config(String),
    /// A command-line value that is not valid; the message names the flag.
    #[error("{0}")]
    Usage(String),
    /// A file read back (a CSV of actions, a summary) is malformed.
    #[error("{}: {reason}", path.display())]
    Malformed {
        /// The file or folder.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// The environment refused a step (a non-finite DEL, a controller fault).
    #[error("{at}: {source}")]
    Env {
        /// Where: the training, rollout or evaluation step.
        at: String,
        /// The environment's error.
        source: EnvError,
    },
    /// A turbulence box could not be generated, read or imported.
    #[error(transparent)]
    Box(#[from] BoxError),
    /// The DEL surrogate file is unusable.
    #[error(transparent)]
    Surrogate(#[from] SurrogateError),
    /// A physically meaningless input (named as in the config).
    #[error(transparent)]
    Input(#[from] InvalidInput),
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// A policy could not be exported.
    #[error(transparent)]
    Export(#[from] ExportError),
    /// A policy blob does not load.
    #[error("{}: {source}", path.display())]
    Blob {
        /// The blob file.
        path: PathBuf,
        /// What the blob reader said.
        source: BlobError,
    },
    /// The runtime refused to build a controller for the blob.
    #[error("controller: {0}")]
    Controller(#[from] ControllerError),
}

impl Error {
    /// A config error from text that came from `source` (a file, or a field of a study
    /// plan): the TOML error names it as its path, a refused value gets it as a prefix.
    pub fn in_config_source(self, source: &Path) -> Self {
        match self {
            Error::Toml { source: e, .. } => Error::Toml {
                path: Some(source.to_path_buf()),
                source: e,
            },
            Error::Config(m) => Error::Config(format!("{}: {m}", source.display())),
            other => other,
        }
    }
}

/// The environment crate's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Attach the path to a file-system error: `std::fs::write(&p, text).at(&p)?`.
pub trait IoAt<T> {
    /// The result with an [`Error::Io`] naming `path`.
    fn at(self, path: &Path) -> Result<T>;
}

impl<T> IoAt<T> for std::io::Result<T> {
    fn at(self, path: &Path) -> Result<T> {
        self.map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })
    }
}
