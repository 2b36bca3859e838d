//! `wakesteer._native`: the Rust side of the Python package. It binds the environment crate
//! (`wakesteer-env`: the same `Episodes` and `FarmEnv` the trainer steps, so the same seed
//! gives the same bits), the runtime's `Controller`, and blob export; the Python modules
//! `wakesteer.env` and `wakesteer.gym` turn these into PettingZoo and Gymnasium
//! environments. No libtorch and no trainer in its dependencies (`cargo tree`).
//!
//! - `config`: run configs and keyword overrides; `env`: `Env`; `vector`: `VectorEnv` and
//!   `box_plan`; `blob`: `Policy`, `Controller`, `export_blob`.
//!
//! Actions and episodes follow the environment's rules (`wakesteer_env::actions`): one
//! finite action per agent (finite values outside [-1, 1] clamped), boxes from the pool, no
//! step before a reset or after a truncation. Observations cross as little-endian f32 bytes
//! in a `bytearray` (`numpy.frombuffer` reads them writable, without a further copy);
//! stepping releases the GIL, and `VectorEnv` steps its environments on persistent worker
//! threads.

mod blob;
mod config;
mod env;
mod vector;

pub(crate) use blob::*;
pub(crate) use config::*;
pub(crate) use env::*;
pub(crate) use vector::*;

use pyo3::prelude::*;
use wakesteer_export::runtime::OBS_DIM;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Env>()?;
    m.add_class::<VectorEnv>()?;
    m.add_class::<Policy>()?;
    m.add_class::<Controller>()?;
    m.add_function(wrap_pyfunction!(export_blob, m)?)?;
    m.add_function(wrap_pyfunction!(box_plan, m)?)?;
    m.add("OBS_DIM", OBS_DIM)?;
    Ok(())
}
