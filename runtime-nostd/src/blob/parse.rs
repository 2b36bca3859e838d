//! The zero-copy, fully validating parser: preamble, CRC, header ranges, actors and layer
//! shapes checked before a [`Policy`] borrows the bytes.

use super::*;

/// A validated policy: header plus actors whose weights borrow the blob bytes.
#[derive(Clone, Debug)]
pub struct Policy<'a> {
    version: u16,
    header: BlobHeader,
    actors: heapless::Vec<ActorView<'a>, MAX_ACTORS>,
}

fn le_u16(b: &[u8], at: usize) -> u16 {
    match b.get(at..at + 2) {
        Some(&[x0, x1]) => u16::from_le_bytes([x0, x1]),
        _ => 0,
    }
}

fn le_u32(b: &[u8], at: usize) -> u32 {
    match b.get(at..at + 4) {
        Some(&[x0, x1, x2, x3]) => u32::from_le_bytes([x0, x1, x2, x3]),
        _ => 0,
    }
}

fn finite_range(lo: f32, hi: f32) -> bool {
    lo.is_finite() && hi.is_finite() && lo < hi
}

fn check_header(h: &BlobHeader) -> Result<(), BlobError> {
    if ActionMode::from_code(h.action_mode).is_none() {
        return Err(BlobError::UnknownActionMode(h.action_mode));
    }
    if h.n_turbines == 0 {
        return Err(BlobError::BadHeader("n_turbines is 0"));
    }
    if h.input_dim == 0 {
        return Err(BlobError::BadHeader("input_dim is 0"));
    }
    if !(h.control_interval_s.is_finite() && h.control_interval_s > 0.0) {
        return Err(BlobError::BadHeader(
            "control_interval_s must be finite and > 0",
        ));
    }
    if !(h.yaw_rate_deg_s.is_finite() && h.yaw_rate_deg_s > 0.0) {
        return Err(BlobError::BadHeader(
            "yaw_rate_deg_s must be finite and > 0",
        ));
    }
    if !finite_range(h.yaw_min_deg, h.yaw_max_deg) {
        return Err(BlobError::BadHeader(
            "need finite yaw_min_deg < yaw_max_deg",
        ));
    }
    if !(h.yaw_deadband_deg.is_finite() && h.yaw_deadband_deg >= 0.0) {
        return Err(BlobError::BadHeader(
            "yaw_deadband_deg must be finite and >= 0",
        ));
    }
    // A band no target change can leave would freeze the yaw drive for good.
    let widest_change = match h.mode() {
        ActionMode::Setpoint => h.yaw_max_deg - h.yaw_min_deg,
        ActionMode::YawChange => h.yaw_rate_deg_s * h.control_interval_s,
    };
    if h.yaw_deadband_deg > 0.0 && h.yaw_deadband_deg >= widest_change {
        return Err(BlobError::BadHeader(
            "yaw_deadband_deg must be below the largest target change (yaw range, or rate x interval in yaw-change mode)",
        ));
    }
    if h.kind == BlobKind::YawPolicy && h.input_dim != POLICY_INPUT_DIM {
        return Err(BlobError::BadHeader(
            "a yaw policy's networks take the 6-feature observation (input_dim 6)",
        ));
    }
    if h.window_len == 0 {
        return Err(BlobError::BadHeader("window_len is 0"));
    }
    if h.window_len as usize > MAX_WINDOW {
        return Err(BlobError::CapacityExceeded {
            what: "window_len",
            value: h.window_len as usize,
            max: MAX_WINDOW,
        });
    }
    if !h.obs_ranges.iter().all(|r| finite_range(r.lo, r.hi)) {
        return Err(BlobError::BadHeader(
            "observation ranges need finite lo < hi",
        ));
    }
    if !finite_range(h.ws_valid_min_ms, h.ws_valid_max_ms) {
        return Err(BlobError::BadHeader(
            "need finite ws_valid_min_ms < ws_valid_max_ms",
        ));
    }
    if !(h.yaw_valid_abs_max_deg.is_finite() && h.yaw_valid_abs_max_deg > 0.0) {
        return Err(BlobError::BadHeader(
            "yaw_valid_abs_max_deg must be finite and > 0",
        ));
    }
    if let Some(d) = h.provenance.delta_max_pct {
        if !d.is_finite() {
            return Err(BlobError::BadHeader("delta_max_pct must be finite"));
        }
    }
    Ok(())
}

impl<'a> Policy<'a> {
    /// Parse and validate a blob in place. Weights are not copied: they stay where `bytes`
    /// lives (flash on the turbine). `bytes` must be 4-byte aligned.
    ///
    /// # Examples
    ///
    /// Anything that is not a valid blob is a typed error, never a panic:
    ///
    /// ```
    /// use wakesteer_runtime::{BlobError, Policy};
    ///
    /// let words = [0u32; 16]; // 4-byte aligned, but not a blob
    /// let bytes: &[u8] = bytemuck::cast_slice(&words);
    /// assert!(matches!(Policy::from_bytes(bytes), Err(BlobError::BadMagic(_))));
    /// assert!(matches!(Policy::from_bytes(&bytes[..3]), Err(BlobError::Truncated { .. })));
    /// ```
    pub fn from_bytes(bytes: &'a [u8]) -> Result<Policy<'a>, BlobError> {
        let got = bytes.len();
        if got < PREAMBLE_LEN + TRAILER_LEN {
            return Err(BlobError::Truncated {
                needed: PREAMBLE_LEN + TRAILER_LEN,
                got,
            });
        }
        let magic = match bytes.get(0..4) {
            Some(&[a, b, c, d]) => [a, b, c, d],
            _ => [0; 4],
        };
        if magic != MAGIC {
            return Err(BlobError::BadMagic(magic));
        }
        let version = le_u16(bytes, 4);
        if version != FORMAT_V1 && version != FORMAT_V2 {
            return Err(BlobError::UnsupportedVersion(version));
        }
        let flags = le_u16(bytes, 6);
        if flags != 0 {
            return Err(BlobError::UnsupportedFlags(flags));
        }
        let total = le_u32(bytes, 8) as usize;
        if total < PREAMBLE_LEN + TRAILER_LEN || got < total {
            return Err(BlobError::Truncated {
                needed: total.max(PREAMBLE_LEN + TRAILER_LEN),
                got,
            });
        }
        if got > total {
            return Err(BlobError::TrailingBytes { extra: got - total });
        }
        let crc_at = total - TRAILER_LEN;
        let stored = le_u32(bytes, crc_at);
        let covered = bytes.get(..crc_at).unwrap_or(&[]);
        let computed = CRC32.checksum(covered);
        if stored != computed {
            return Err(BlobError::ChecksumMismatch { stored, computed });
        }
        let body = covered.get(PREAMBLE_LEN..).unwrap_or(&[]);
        Self::parse_body(version, bytes, body)
    }

    fn parse_body(version: u16, blob: &'a [u8], body: &'a [u8]) -> Result<Policy<'a>, BlobError> {
        let (header, rest) = if version == FORMAT_V1 {
            let (h, rest) =
                postcard::take_from_bytes::<HeaderV1>(body).map_err(BlobError::Decode)?;
            (h.decode()?, rest)
        } else {
            let (h, rest) =
                postcard::take_from_bytes::<HeaderV2>(body).map_err(BlobError::Decode)?;
            (h.decode()?, rest)
        };
        check_header(&header)?;
        let (n_actors, mut rest) =
            postcard::take_from_bytes::<u32>(rest).map_err(BlobError::Decode)?;
        let n_actors = n_actors as usize;
        if n_actors == 0 {
            return Err(BlobError::BadHeader("blob holds no actor"));
        }
        if n_actors > MAX_ACTORS {
            return Err(BlobError::CapacityExceeded {
                what: "actors",
                value: n_actors,
                max: MAX_ACTORS,
            });
        }
        let base = blob.as_ptr() as usize;
        let mut actors: heapless::Vec<ActorView<'a>, MAX_ACTORS> = heapless::Vec::new();
        for ai in 0..n_actors {
            let (rec, r) =
                postcard::take_from_bytes::<ActorRecord>(rest).map_err(BlobError::Decode)?;
            rest = r;
            if rec.turbine >= header.n_turbines {
                return Err(BlobError::UnknownTurbine {
                    turbine: rec.turbine,
                    n_turbines: header.n_turbines,
                });
            }
            if actors.iter().any(|a| a.turbine == rec.turbine) {
                return Err(BlobError::DuplicateTurbine(rec.turbine));
            }
            let n_layers = rec.n_layers as usize;
            if n_layers == 0 {
                return Err(BlobError::InconsistentShape {
                    actor: ai,
                    layer: 0,
                    what: "actor has no layer",
                });
            }
            if n_layers > MAX_LAYERS {
                return Err(BlobError::CapacityExceeded {
                    what: "layers",
                    value: n_layers,
                    max: MAX_LAYERS,
                });
            }
            let mut layers: heapless::Vec<LayerView<'a>, MAX_LAYERS> = heapless::Vec::new();
            let mut expect_inputs = header.input_dim as usize;
            for li in 0..n_layers {
                let (lr, r) = postcard::take_from_bytes::<LayerRecord<'a>>(rest)
                    .map_err(BlobError::Decode)?;
                rest = r;
                let layer = Self::check_layer(base, ai, li, &lr, expect_inputs)?;
                expect_inputs = layer.outputs;
                // Cannot fail: n_layers <= MAX_LAYERS was checked above.
                let _ = layers.push(layer);
            }
            if expect_inputs != 1 {
                return Err(BlobError::InconsistentShape {
                    actor: ai,
                    layer: n_layers - 1,
                    what: "last layer must have exactly 1 output (the yaw action)",
                });
            }
            let _ = actors.push(ActorView {
                turbine: rec.turbine,
                layers,
            });
        }
        if !rest.is_empty() {
            return Err(BlobError::BodyTrailingBytes(rest.len()));
        }
        Ok(Policy {
            version,
            header,
            actors,
        })
    }

    fn check_layer(
        base: usize,
        actor: usize,
        layer: usize,
        lr: &LayerRecord<'a>,
        expect_inputs: usize,
    ) -> Result<LayerView<'a>, BlobError> {
        let activation = match lr.activation {
            0 => Activation::Identity,
            1 => Activation::Relu,
            2 => Activation::Tanh,
            code => return Err(BlobError::UnknownActivation { actor, layer, code }),
        };
        let (inputs, outputs) = (lr.inputs as usize, lr.outputs as usize);
        if inputs > MAX_WIDTH || outputs > MAX_WIDTH {
            return Err(BlobError::CapacityExceeded {
                what: "layer width",
                value: inputs.max(outputs),
                max: MAX_WIDTH,
            });
        }
        if inputs != expect_inputs {
            return Err(BlobError::InconsistentShape {
                actor,
                layer,
                what: "inputs do not match the previous layer's outputs (or 6 observations)",
            });
        }
        if outputs == 0 {
            return Err(BlobError::InconsistentShape {
                actor,
                layer,
                what: "layer has no output",
            });
        }
        if lr.pad.len() > 3 || lr.pad.iter().any(|&b| b != 0) {
            return Err(BlobError::InconsistentShape {
                actor,
                layer,
                what: "padding must be 0-3 zero bytes",
            });
        }
        let n_w = inputs * outputs;
        if lr.params.len() != 4 * (n_w + outputs) {
            return Err(BlobError::InconsistentShape {
                actor,
                layer,
                what: "parameter bytes do not match inputs x outputs + outputs",
            });
        }
        let offset = (lr.params.as_ptr() as usize).wrapping_sub(base);
        let params: &'a [f32] =
            bytemuck::try_cast_slice(lr.params).map_err(|_| BlobError::Misaligned { offset })?;
        if let Some(index) = params.iter().position(|v| !v.is_finite()) {
            return Err(BlobError::NonFiniteWeight {
                actor,
                layer,
                index,
            });
        }
        let (weights, bias) = params.split_at(n_w.min(params.len()));
        Ok(LayerView {
            inputs,
            outputs,
            activation,
            weights,
            bias,
        })
    }

    /// The format version the blob was written in ([`FORMAT_V1`] or [`FORMAT_V2`]).
    pub fn format_version(&self) -> u16 {
        self.version
    }

    /// What the blob is (stored in v2, inferred for v1).
    pub fn kind(&self) -> BlobKind {
        self.header.kind
    }

    /// Controller settings shared by all actors.
    pub fn header(&self) -> &BlobHeader {
        &self.header
    }

    /// All actors, in blob order.
    pub fn actors(&self) -> &[ActorView<'a>] {
        &self.actors
    }

    /// The actor for `turbine`, if the blob has one.
    pub fn actor(&self, turbine: u8) -> Option<&ActorView<'a>> {
        self.actors.iter().find(|a| a.turbine == turbine)
    }
}
