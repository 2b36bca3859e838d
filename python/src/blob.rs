//! Policy blobs from Python: `Policy` (checked by the runtime), `Controller` (the runtime's
//! yaw controller on it) and `export_blob` (torch weights to a blob).

use crate::*;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use std::sync::Arc;
use wakesteer_env::env::header_for;
use wakesteer_export::runtime::{Activation, OBS_DIM};
use wakesteer_export::{build_blob, ActorSpec, AlignedBytes, LayerSpec, PolicySpec, Provenance};

/// A policy blob, checked by the runtime. The policy borrows its bytes, which it owns (as
/// do its controllers): freed when the last of them goes.
#[pyclass(module = "wakesteer._native")]
pub(crate) struct Policy {
    // Declared before `bytes`: dropped first.
    policy: wakesteer_export::runtime::Policy<'static>,
    bytes: Arc<AlignedBytes>,
}

/// `bytes` borrowed for as long as the `Arc` lives: its heap buffer never moves, and every
/// holder of the borrow keeps a clone of the `Arc` and drops the borrow first.
fn extend(bytes: &Arc<AlignedBytes>) -> &'static [u8] {
    let b: &[u8] = bytes.as_bytes();
    // SAFETY: see above; the words vector is never written after construction.
    unsafe { std::slice::from_raw_parts(b.as_ptr(), b.len()) }
}

#[pymethods]
impl Policy {
    /// Read and validate a blob file.
    #[staticmethod]
    fn from_file(path: &str) -> PyResult<Self> {
        let b = std::fs::read(path).map_err(|e| value_err(format!("{path}: {e}")))?;
        Self::from_bytes(&b)
    }

    /// Validate blob bytes.
    #[staticmethod]
    fn from_bytes(bytes: &[u8]) -> PyResult<Self> {
        let owned = Arc::new(AlignedBytes::new(bytes));
        let policy =
            wakesteer_export::runtime::Policy::from_bytes(extend(&owned)).map_err(value_err)?;
        Ok(Policy {
            policy,
            bytes: owned,
        })
    }

    /// Turbines that have an actor.
    #[getter]
    fn turbines(&self) -> Vec<usize> {
        self.policy
            .actors()
            .iter()
            .map(|a| a.turbine as usize)
            .collect()
    }

    /// The blob header's controller settings, as the runtime decoded them (units in the
    /// names): what a host needs to drive the controllers (`control_interval_s`, the yaw
    /// range and rate, the dead band) and to check a farm against the policy (`n_turbines`).
    #[getter]
    fn header<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let h = self.policy.header();
        let d = PyDict::new(py);
        d.set_item("format_version", self.policy.format_version())?;
        let kind = match h.kind {
            wakesteer_export::runtime::BlobKind::YawPolicy => "yaw_policy",
            wakesteer_export::runtime::BlobKind::DelSurrogate => "del_surrogate",
            _ => "unknown",
        };
        d.set_item("kind", kind)?;
        d.set_item("n_turbines", h.n_turbines)?;
        d.set_item("input_dim", h.input_dim)?;
        d.set_item("control_interval_s", h.control_interval_s)?;
        let mode = match h.mode() {
            wakesteer_export::runtime::blob::ActionMode::Setpoint => "setpoint",
            wakesteer_export::runtime::blob::ActionMode::YawChange => "yaw_change",
        };
        d.set_item("action_mode", mode)?;
        d.set_item("yaw_min_deg", h.yaw_min_deg)?;
        d.set_item("yaw_max_deg", h.yaw_max_deg)?;
        d.set_item("yaw_rate_deg_s", h.yaw_rate_deg_s)?;
        d.set_item("yaw_deadband_deg", h.yaw_deadband_deg)?;
        d.set_item("window_len", h.window_len)?;
        d.set_item("ws_valid_min_ms", h.ws_valid_min_ms)?;
        d.set_item("ws_valid_max_ms", h.ws_valid_max_ms)?;
        d.set_item("yaw_valid_abs_max_deg", h.yaw_valid_abs_max_deg)?;
        Ok(d)
    }

    /// The blob's bytes.
    fn to_bytes<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        PyBytes::new(py, self.bytes.as_bytes())
    }

    /// The blob's summary (as `trainer inspect` prints it).
    fn summary(&self) -> String {
        wakesteer_export::summary(&self.policy, self.bytes.as_bytes().len())
    }

    /// The runtime controller of `turbine`.
    fn controller(&self, turbine: u8) -> PyResult<Controller> {
        let c =
            wakesteer_export::runtime::Controller::new(&self.policy, turbine).map_err(value_err)?;
        Ok(Controller {
            inner: c,
            _bytes: self.bytes.clone(),
        })
    }

    /// Pickling: the blob's bytes.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(PyObject, (Bound<'py, PyBytes>,))> {
        let py = slf.py();
        let f = py.get_type::<Policy>().getattr("from_bytes")?.unbind();
        Ok((f, (slf.borrow().to_bytes(py),)))
    }
}

/// The turbine's controller: exactly the code that runs on the Cortex-M4F.
#[pyclass(module = "wakesteer._native")]
pub(crate) struct Controller {
    // Declared before `_bytes`: dropped first.
    pub(crate) inner: wakesteer_export::runtime::Controller<'static>,
    _bytes: Arc<AlignedBytes>,
}

#[pymethods]
impl Controller {
    /// One SCADA sample (wind speed m/s, wind direction deg, current yaw offset deg):
    /// (yaw-offset setpoint deg, status, raw action).
    fn step(&mut self, ws: f32, wd: f32, yaw: f32) -> (f32, String, f32) {
        let c = self.inner.step(&wakesteer_export::runtime::ScadaSample {
            wind_speed_ms: ws,
            wind_direction_deg: wd,
            yaw_offset_deg: yaw,
        });
        (
            c.yaw_offset_deg,
            format!("{:?}", c.status).to_lowercase(),
            c.action,
        )
    }
}

fn activation(name: &str) -> PyResult<Activation> {
    match name {
        "identity" | "linear" => Ok(Activation::Identity),
        "relu" => Ok(Activation::Relu),
        "tanh" => Ok(Activation::Tanh),
        _ => Err(value_err(format!(
            "activation {name:?}: expected relu, tanh or identity"
        ))),
    }
}

/// One layer as Python hands it over: weights (flat, row-major), their shape (rows, cols),
/// bias, activation name.
type PyLayer = (Vec<f32>, (usize, usize), Vec<f32>, String);

/// Write a blob from weights: `actors` is a list of (turbine, layers), each layer a tuple
/// (weights flat row-major, their shape, bias, activation name) with the shape (outputs,
/// inputs) as `torch.nn.Linear` stores it, checked against the layer before (the first takes
/// the observation's 6 inputs) and the bias; every weight finite. The header (controller
/// settings, observation scaling) comes from `config` as the trainer writes it, provenance
/// `Source::External` (trained outside wakesteer).
#[pyfunction]
#[pyo3(signature = (actors, config=None, overrides=None, seed=0, train_steps=0))]
pub(crate) fn export_blob<'py>(
    py: Python<'py>,
    actors: Vec<(u8, Vec<PyLayer>)>,
    config: Option<&str>,
    overrides: Option<&Bound<'_, PyDict>>,
    seed: u64,
    train_steps: u64,
) -> PyResult<Bound<'py, PyBytes>> {
    let cfg = load_config(config, overrides)?;
    let mut specs = Vec::new();
    for (turbine, layers) in actors {
        let mut inputs = OBS_DIM;
        let mut out = Vec::new();
        for (k, (w, (rows, cols), b, act)) in layers.into_iter().enumerate() {
            let at = format!("turbine {turbine}, layer {k}");
            if rows * cols != w.len() {
                return Err(value_err(format!(
                    "{at}: {} weights do not make a {rows} x {cols} matrix",
                    w.len()
                )));
            }
            if cols != inputs || rows != b.len() || b.is_empty() {
                let hint = if rows == inputs && cols == b.len() {
                    " (this is the transpose: weights stored (in, out), as Keras and JAX/flax \
                     store them, need layout=\"in_out\")"
                } else {
                    ""
                };
                return Err(value_err(format!(
                    "{at}: weights of shape ({rows}, {cols}) and {} biases; expected (out, in) = \
                     ({}, {inputs}) for a {inputs} -> {} layer{hint}",
                    b.len(),
                    b.len(),
                    b.len()
                )));
            }
            if let Some(i) = w.iter().chain(&b).position(|x| !x.is_finite()) {
                return Err(value_err(format!(
                    "{at}: parameter {i} is not finite (weights, then biases)"
                )));
            }
            out.push(LayerSpec {
                inputs,
                outputs: rows,
                activation: activation(&act)?,
                weights: w,
                bias: b,
            });
            inputs = rows;
        }
        specs.push(ActorSpec {
            turbine,
            layers: out,
        });
    }
    let provenance = Provenance {
        source: wakesteer_export::Source::External,
        config_hash: 0,
        seed,
        train_steps,
        delta_max_pct: cfg.env.delta_max.pct().map(|d| d as f32),
    };
    let blob = build_blob(&PolicySpec {
        header: header_for(&cfg.env, provenance),
        actors: specs,
    })
    .map_err(value_err)?;
    Ok(PyBytes::new(py, &blob))
}
