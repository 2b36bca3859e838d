//! The blob's wire records (postcard): the v1 and v2 headers, their provenance, actor and
//! layer records, and their conversion to and from the in-memory [`BlobHeader`].

use super::*;

/// [`Provenance`] on the wire (both versions): the source as its code.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProvenanceWire {
    /// [`Source`] code.
    pub source: u8,
    /// See [`Provenance::config_hash`].
    pub config_hash: u64,
    /// See [`Provenance::seed`].
    pub seed: u64,
    /// See [`Provenance::train_steps`].
    pub train_steps: u64,
    /// See [`Provenance::delta_max_pct`].
    pub delta_max_pct: Option<f32>,
}

/// The format-v1 header on the wire, fields in wire order (see [`BlobHeader`] for each).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct HeaderV1 {
    pub n_turbines: u8,
    pub input_dim: u8,
    pub control_interval_s: f32,
    pub action_mode: u8,
    pub yaw_min_deg: f32,
    pub yaw_max_deg: f32,
    pub yaw_rate_deg_s: f32,
    pub window_len: u16,
    pub obs_ranges: [ObsRange; OBS_DIM],
    pub ws_valid_min_ms: f32,
    pub ws_valid_max_ms: f32,
    pub yaw_valid_abs_max_deg: f32,
    pub provenance: ProvenanceWire,
}

/// The format-v2 header on the wire, fields in wire order: the kind code first, the dead
/// band after the yaw rate, otherwise v1's (see [`BlobHeader`] for each).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct HeaderV2 {
    pub kind: u8,
    pub n_turbines: u8,
    pub input_dim: u8,
    pub control_interval_s: f32,
    pub action_mode: u8,
    pub yaw_min_deg: f32,
    pub yaw_max_deg: f32,
    pub yaw_rate_deg_s: f32,
    pub yaw_deadband_deg: f32,
    pub window_len: u16,
    pub obs_ranges: [ObsRange; OBS_DIM],
    pub ws_valid_min_ms: f32,
    pub ws_valid_max_ms: f32,
    pub yaw_valid_abs_max_deg: f32,
    pub provenance: ProvenanceWire,
}

impl ProvenanceWire {
    fn of(p: &Provenance) -> Self {
        ProvenanceWire {
            source: p.source.code(),
            config_hash: p.config_hash,
            seed: p.seed,
            train_steps: p.train_steps,
            delta_max_pct: p.delta_max_pct,
        }
    }

    fn decode(&self) -> Result<Provenance, BlobError> {
        Ok(Provenance {
            source: Source::from_code(self.source).ok_or(BlobError::UnknownSource(self.source))?,
            config_hash: self.config_hash,
            seed: self.seed,
            train_steps: self.train_steps,
            delta_max_pct: self.delta_max_pct,
        })
    }
}

impl HeaderV2 {
    /// The wire form of `h` (what the writer encodes).
    pub fn of(h: &BlobHeader) -> Self {
        HeaderV2 {
            kind: h.kind.code(),
            n_turbines: h.n_turbines,
            input_dim: h.input_dim,
            control_interval_s: h.control_interval_s,
            action_mode: h.action_mode,
            yaw_min_deg: h.yaw_min_deg,
            yaw_max_deg: h.yaw_max_deg,
            yaw_rate_deg_s: h.yaw_rate_deg_s,
            yaw_deadband_deg: h.yaw_deadband_deg,
            window_len: h.window_len,
            obs_ranges: h.obs_ranges,
            ws_valid_min_ms: h.ws_valid_min_ms,
            ws_valid_max_ms: h.ws_valid_max_ms,
            yaw_valid_abs_max_deg: h.yaw_valid_abs_max_deg,
            provenance: ProvenanceWire::of(&h.provenance),
        }
    }

    /// Typed header; an unknown kind or source code is an error.
    pub fn decode(&self) -> Result<BlobHeader, BlobError> {
        Ok(BlobHeader {
            kind: BlobKind::from_code(self.kind).ok_or(BlobError::UnknownKind(self.kind))?,
            n_turbines: self.n_turbines,
            input_dim: self.input_dim,
            control_interval_s: self.control_interval_s,
            action_mode: self.action_mode,
            yaw_min_deg: self.yaw_min_deg,
            yaw_max_deg: self.yaw_max_deg,
            yaw_rate_deg_s: self.yaw_rate_deg_s,
            yaw_deadband_deg: self.yaw_deadband_deg,
            window_len: self.window_len,
            obs_ranges: self.obs_ranges,
            ws_valid_min_ms: self.ws_valid_min_ms,
            ws_valid_max_ms: self.ws_valid_max_ms,
            yaw_valid_abs_max_deg: self.yaw_valid_abs_max_deg,
            provenance: self.provenance.decode()?,
        })
    }
}

impl HeaderV1 {
    /// The v1 wire form of `h`, if v1 can say it: dead band 0 and the kind a v1 reader
    /// infers from `input_dim` (for compatibility tests; writers emit v2).
    pub fn of(h: &BlobHeader) -> Option<Self> {
        if h.yaw_deadband_deg != 0.0 || BlobKind::infer_v1(h.input_dim) != h.kind {
            return None;
        }
        Some(HeaderV1 {
            n_turbines: h.n_turbines,
            input_dim: h.input_dim,
            control_interval_s: h.control_interval_s,
            action_mode: h.action_mode,
            yaw_min_deg: h.yaw_min_deg,
            yaw_max_deg: h.yaw_max_deg,
            yaw_rate_deg_s: h.yaw_rate_deg_s,
            window_len: h.window_len,
            obs_ranges: h.obs_ranges,
            ws_valid_min_ms: h.ws_valid_min_ms,
            ws_valid_max_ms: h.ws_valid_max_ms,
            yaw_valid_abs_max_deg: h.yaw_valid_abs_max_deg,
            provenance: ProvenanceWire::of(&h.provenance),
        })
    }

    /// Typed header: kind inferred from `input_dim`, dead band 0; an unknown source code is
    /// an error.
    pub fn decode(&self) -> Result<BlobHeader, BlobError> {
        Ok(BlobHeader {
            kind: BlobKind::infer_v1(self.input_dim),
            n_turbines: self.n_turbines,
            input_dim: self.input_dim,
            control_interval_s: self.control_interval_s,
            action_mode: self.action_mode,
            yaw_min_deg: self.yaw_min_deg,
            yaw_max_deg: self.yaw_max_deg,
            yaw_rate_deg_s: self.yaw_rate_deg_s,
            yaw_deadband_deg: 0.0,
            window_len: self.window_len,
            obs_ranges: self.obs_ranges,
            ws_valid_min_ms: self.ws_valid_min_ms,
            ws_valid_max_ms: self.ws_valid_max_ms,
            yaw_valid_abs_max_deg: self.yaw_valid_abs_max_deg,
            provenance: self.provenance.decode()?,
        })
    }
}

/// Per-actor record preceding its layers.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ActorRecord {
    /// Turbine index.
    pub turbine: u8,
    /// Number of layer records that follow.
    pub n_layers: u32,
}

/// One dense layer on the wire.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LayerRecord<'a> {
    /// Inputs of the layer.
    pub inputs: u16,
    /// Outputs of the layer.
    pub outputs: u16,
    /// Wire code of [`Activation`].
    pub activation: u8,
    /// 0-3 zero bytes that align `params` to 4 bytes from the blob start.
    #[serde(borrow)]
    pub pad: &'a [u8],
    /// `outputs x inputs` weights (row-major) then `outputs` biases, f32 little-endian.
    #[serde(borrow)]
    pub params: &'a [u8],
}
