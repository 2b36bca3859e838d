//! The trainer library's one error type. Every public function returns [`Error`], so a caller
//! can tell a bad config from a full disk from a diverged network without parsing messages;
//! the `trainer` binary adds what it was doing (anyhow) and prints the chain. The
//! environment crate's errors ([`wakesteer_env::Error`]) arrive as the same-named variants
//! here (a bad config is [`Error::Config`] wherever it was found).

use std::path::{Path, PathBuf};
use wakesteer_export::ExportError;
use wakesteer_plot::PlotError;
use wakesteer_runtime::{BlobError, ControllerError};
use wakesteer_sim::loads::check::RowsError;
use wakesteer_sim::loads::surrogate::SurrogateError;
use wakesteer_sim::turbulence_box::BoxError;
use wakesteer_sim::validate::InvalidInput;

use wakesteer_env::EnvError;

/// Why a trainer operation failed.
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
    /// A TOML file (config, study plan, checkpoint state) does not parse or has unknown keys.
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
    /// A file the trainer reads back (checkpoint, replay buffer, metrics, CSV) is malformed.
    #[error("{}: {reason}", path.display())]
    Malformed {
        /// The file or folder.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A checkpoint does not hold a tensor the networks need.
    #[error("checkpoint lacks {0}")]
    MissingTensor(String),
    /// libtorch failed.
    #[error("libtorch: {0}")]
    Torch(#[from] tch::TchError),
    /// The environment refused a step (a non-finite DEL, a controller fault).
    #[error("{at}: {source}")]
    Env {
        /// Where: the training or evaluation step.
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
    /// A recorded surrogate-check rows file is unusable.
    #[error(transparent)]
    Rows(#[from] RowsError),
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
    /// A study folder disagrees with the command (another plan, another orchestrator, failed runs).
    #[error("{0}")]
    Study(String),
    /// A fitted surrogate does not meet its own checks, or its data is unusable.
    #[error("surrogate fit: {0}")]
    Fit(String),
    /// An environment error of a kind the trainer has no variant of its own for.
    #[error(transparent)]
    Environment(wakesteer_env::Error),
}

impl From<wakesteer_env::Error> for Error {
    fn from(e: wakesteer_env::Error) -> Self {
        use wakesteer_env::Error as E;
        match e {
            E::Io { path, source } => Error::Io { path, source },
            E::Toml { path, source } => Error::Toml { path, source },
            E::TomlWrite(e) => Error::TomlWrite(e),
            E::Config(m) => Error::Config(m),
            E::Usage(m) => Error::Usage(m),
            E::Malformed { path, reason } => Error::Malformed { path, reason },
            E::Env { at, source } => Error::Env { at, source },
            E::Box(e) => Error::Box(e),
            E::Surrogate(e) => Error::Surrogate(e),
            E::Input(e) => Error::Input(e),
            E::Plot(e) => Error::Plot(e),
            E::Export(e) => Error::Export(e),
            E::Blob { path, source } => Error::Blob { path, source },
            E::Controller(e) => Error::Controller(e),
            other => Error::Environment(other),
        }
    }
}

/// The trainer's result type.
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

/// Attach the path to a TOML parse error.
pub(crate) fn toml_at(path: &Path) -> impl FnOnce(toml::de::Error) -> Error + '_ {
    move |source| Error::Toml {
        path: Some(path.to_path_buf()),
        source,
    }
}

/// A malformed file.
pub(crate) fn malformed(path: &Path, reason: impl Into<String>) -> Error {
    Error::Malformed {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}
