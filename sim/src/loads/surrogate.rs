//! The sector-averaged DEL surrogate, evaluated in pure Rust through the runtime's dense-layer
//! evaluator (no tch): inputs are the 10-minute means of the four rotor sectors' wind speed
//! and TI plus the yaw offset; output the 10-minute blade-root flapwise DEL (kNm).
//!
//! The file is a policy-format blob (`docs/blob-format.md`) with `input_dim` 9, one network,
//! provenance source 2. Input standardisation and output scaling are folded into the first
//! and last layers by `trainer surrogate fit`, so evaluation is just the network.

use crate::sensors::SectorInputs;
use std::path::Path;
use wakesteer_export::AlignedBytes;
use wakesteer_runtime::{Activation, ActorView, LayerView, Policy};

/// Inputs: ws left, right, top, bottom (m/s), TI left, right, top, bottom, yaw (deg).
pub const SURROGATE_INPUTS: usize = 9;

/// The inputs' column names in load-case CSV files (`cases::CSV_HEADER`), in input order.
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
];

/// A loaded surrogate: the validated layers, copied out of the blob once, evaluated with the
/// runtime's `LayerView::forward` (the same arithmetic as on the turbine).
#[derive(Debug)]
pub struct DelSurrogate {
    layers: Vec<(usize, usize, Activation, Vec<f32>, Vec<f32>)>,
}

/// The feature vector in the surrogate's input order.
pub fn features(s: &SectorInputs, yaw_deg: f64) -> [f32; SURROGATE_INPUTS] {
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
    ]
}

impl DelSurrogate {
    /// Load and validate a surrogate file.
    pub fn open(path: &Path) -> Result<Self, String> {
        let bytes = AlignedBytes::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
        Self::from_aligned(bytes).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// From blob bytes.
    pub fn from_aligned(bytes: AlignedBytes) -> Result<Self, String> {
        let p = Policy::from_bytes(bytes.as_bytes()).map_err(|e| e.to_string())?;
        if p.header().input_dim as usize != SURROGATE_INPUTS || p.actors().len() != 1 {
            return Err(format!(
                "not a DEL surrogate: input_dim {}, {} networks",
                p.header().input_dim,
                p.actors().len()
            ));
        }
        let layers = p.actors()[0]
            .layers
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
            .collect();
        Ok(DelSurrogate { layers })
    }

    /// DEL estimate, kNm.
    pub fn predict(&self, x: &[f32; SURROGATE_INPUTS]) -> f64 {
        let mut layers: heapless::Vec<LayerView<'_>, { wakesteer_runtime::MAX_LAYERS }> =
            heapless::Vec::new();
        for (inputs, outputs, activation, w, b) in &self.layers {
            let _ = layers.push(LayerView {
                inputs: *inputs,
                outputs: *outputs,
                activation: *activation,
                weights: w,
                bias: b,
            });
        }
        ActorView { turbine: 0, layers }.forward(x) as f64
    }
}
