//! The sector-averaged DEL surrogate, evaluated in pure Rust through the runtime's dense-layer
//! evaluator (no tch): inputs are the 10-minute means of the four rotor sectors' wind speed
//! and TI plus the yaw offset (the paper's nine), the farm's ambient wind speed and TI (two
//! more, the shipped file's), and the window's spread of the left-right and top-bottom
//! sector differences (two more, tried; `docs/loads.md` says why); output the 10-minute
//! blade-root flapwise DEL (kNm).
//!
//! The file is a policy-format blob (`docs/blob-format.md`) whose `input_dim` (9, 11 or 13)
//! says how many of the features, in order, it reads; one network or an ensemble of several
//! whose estimates are averaged, provenance source 2. Input standardisation and output scaling are folded into the first
//! and last layers by `trainer surrogate fit`, so evaluation is just the network.

use crate::sensors::SectorInputs;
use std::path::{Path, PathBuf};
use wakesteer_export::AlignedBytes;
use wakesteer_runtime::{Activation, ActorView, BlobError, BlobKind, LayerView, Policy};

/// Inputs: ws left, right, top, bottom (m/s), TI left, right, top, bottom, yaw (deg), the
/// farm's ambient (free-stream) hub-height wind speed (m/s) and TI, and the std of
/// (left - right) and of (top - bottom) sector-mean wind speed (m/s).
pub const SURROGATE_INPUTS: usize = 13;
/// The paper's inputs: the first nine features. A 9-input surrogate file is still accepted.
pub const PAPER_INPUTS: usize = 9;
/// The paper's inputs and the ambient conditions: the first eleven features (the shipped
/// file). Why: a rotor's sector means and TIs alone do not tell a double-waked rotor in 5 %
/// ambient TI from a single-waked one in 12 %, whose DELs differ (`docs/loads.md`).
pub const AMBIENT_INPUTS: usize = 11;
/// The inputs' column names in load-case CSV files (`farm_cases::FARM_CSV_HEADER`; the
/// ambient conditions are its `ws_ms` and `ti` columns, see [`feature_columns`]) and in
/// `sim surrogate-check --rows-out`, in input order.
pub const FEATURE_NAMES: [&str; SURROGATE_INPUTS] = [
    "ws_left",
    "ws_right",
    "ws_top",
    "ws_bottom",
    "ti_left",
    "ti_right",
    "ti_top",
    "ti_bottom",
    "yaw_deg",
    "ambient_ws_ms",
    "ambient_ti",
    "asym_lr_std",
    "asym_tb_std",
];

/// Column names a CSV file may give feature `name` under, first choice first: the load-case
/// files name the ambient conditions `ws_ms` and `ti` (the case's inflow).
pub fn feature_columns(name: &str) -> &'static [&'static str] {
    match name {
        "ambient_ws_ms" => &["ambient_ws_ms", "ws_ms"],
        "ambient_ti" => &["ambient_ti", "ti"],
        _ => match FEATURE_NAMES.iter().position(|f| *f == name) {
            Some(k) => std::slice::from_ref(&FEATURE_NAMES[k]),
            None => &[],
        },
    }
}

/// Where feature `name` is in a CSV `header`: the first of its [`feature_columns`] present.
pub fn feature_column_index(header: &[&str], name: &str) -> Option<usize> {
    feature_columns(name)
        .iter()
        .find_map(|c| header.iter().position(|h| h == c))
}

/// One network's layers: (inputs, outputs, activation, weights, bias).
type Layers = Vec<(usize, usize, Activation, Vec<f32>, Vec<f32>)>;

/// A loaded surrogate: the validated layers of each ensemble member, copied out of the blob
/// once, evaluated with the runtime's `LayerView::forward` (the same arithmetic as on the
/// turbine); the estimate is the members' mean.
#[derive(Debug)]
pub struct DelSurrogate {
    input_dim: usize,
    members: Vec<Layers>,
}

/// The feature vector in the surrogate's input order; `ambient` is the farm's free-stream
/// (wind speed m/s, TI).
pub fn features(s: &SectorInputs, yaw_deg: f64, ambient: (f64, f64)) -> [f32; SURROGATE_INPUTS] {
    [
        s.ws_ms[0] as f32,
        s.ws_ms[1] as f32,
        s.ws_ms[2] as f32,
        s.ws_ms[3] as f32,
        s.ti[0] as f32,
        s.ti[1] as f32,
        s.ti[2] as f32,
        s.ti[3] as f32,
        yaw_deg as f32,
        ambient.0 as f32,
        ambient.1 as f32,
        s.asym_std_ms[0] as f32,
        s.asym_std_ms[1] as f32,
    ]
}

/// Why a surrogate file could not be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SurrogateError {
    /// The file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the file system said.
        source: std::io::Error,
    },
    /// The bytes are not a valid blob.
    #[error("{}{source}", display_prefix(path))]
    Blob {
        /// The file, when read from one.
        path: Option<PathBuf>,
        /// What the blob reader said.
        source: BlobError,
    },
    /// A valid blob, but not a DEL surrogate's shape.
    #[error("{}not a DEL surrogate: {reason}", display_prefix(path))]
    NotASurrogate {
        /// The file, when read from one.
        path: Option<PathBuf>,
        /// Which dimension is wrong.
        reason: String,
    },
}

fn display_prefix(path: &Option<PathBuf>) -> String {
    path.as_ref()
        .map(|p| format!("{}: ", p.display()))
        .unwrap_or_default()
}

impl DelSurrogate {
    /// Load and validate a surrogate file.
    pub fn open(path: &Path) -> Result<Self, SurrogateError> {
        let bytes = AlignedBytes::read(path).map_err(|source| SurrogateError::Io {
            path: path.into(),
            source,
        })?;
        Self::from_aligned(bytes).map_err(|e| match e {
            SurrogateError::Blob { source, .. } => SurrogateError::Blob {
                path: Some(path.into()),
                source,
            },
            SurrogateError::NotASurrogate { reason, .. } => SurrogateError::NotASurrogate {
                path: Some(path.into()),
                reason,
            },
            other => other,
        })
    }

    /// From blob bytes.
    pub fn from_aligned(bytes: AlignedBytes) -> Result<Self, SurrogateError> {
        let p = Policy::from_bytes(bytes.as_bytes())
            .map_err(|source| SurrogateError::Blob { path: None, source })?;
        if p.kind() != BlobKind::DelSurrogate {
            return Err(SurrogateError::NotASurrogate {
                path: None,
                reason: format!("the blob is a {:?}", p.kind()),
            });
        }
        let input_dim = p.header().input_dim as usize;
        let outputs_one = p
            .actors()
            .iter()
            .all(|a| a.layers.last().is_some_and(|l| l.outputs == 1));
        if ![PAPER_INPUTS, AMBIENT_INPUTS, SURROGATE_INPUTS].contains(&input_dim)
            || p.actors().is_empty()
            || !outputs_one
        {
            return Err(SurrogateError::NotASurrogate {
                path: None,
                reason: format!(
                    "input_dim {} (want {PAPER_INPUTS}, {AMBIENT_INPUTS} or {SURROGATE_INPUTS}), {} networks (want at least one, each with one output)",
                    p.header().input_dim,
                    p.actors().len()
                ),
            });
        }
        let members = p
            .actors()
            .iter()
            .map(|a| {
                a.layers
                    .iter()
                    .map(|l| {
                        (
                            l.inputs,
                            l.outputs,
                            l.activation,
                            l.weights.to_vec(),
                            l.bias.to_vec(),
                        )
                    })
                    .collect()
            })
            .collect();
        Ok(DelSurrogate { input_dim, members })
    }

    /// Inputs the file's network reads: the first `input_dim()` features.
    pub fn input_dim(&self) -> usize {
        self.input_dim
    }

    /// Networks in the ensemble.
    pub fn members(&self) -> usize {
        self.members.len()
    }

    /// DEL estimate, kNm: the mean of the members' estimates.
    pub fn predict(&self, x: &[f32; SURROGATE_INPUTS]) -> f64 {
        let mut sum = 0.0;
        for net in &self.members {
            let mut layers: heapless::Vec<LayerView<'_>, { wakesteer_runtime::MAX_LAYERS }> =
                heapless::Vec::new();
            for (inputs, outputs, activation, w, b) in net {
                let _ = layers.push(LayerView {
                    inputs: *inputs,
                    outputs: *outputs,
                    activation: *activation,
                    weights: w,
                    bias: b,
                });
            }
            sum += ActorView { turbine: 0, layers }.forward(&x[..self.input_dim]) as f64;
        }
        sum / self.members.len() as f64
    }
}
