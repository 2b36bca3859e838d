//! wakesteer-plot: the figures (PNG through plotters, text in the system's DejaVu Sans) and
//! the progress bar (indicatif) that the simulator, the environment and the trainer share,
//! so none of them carries plotting code of its own. Every figure function takes plain
//! numbers (seconds, kW, deg, kNm) and a path, and returns [`PlotError`].
//!
//! - [`time_series`]: power and yaw per turbine against time, stacked line panels.
//! - [`lines`]: line panels with legends, reference lines and a shaded analysis region.
//! - [`scatter`]: model-against-reference scatter panels.
//! - [`histogram`]: histogram panels.
//! - [`field`]: a heat map of a field on a grid (the flow figure).
//! - [`progress`]: the one progress-bar style of every long job.

pub mod field;
pub mod histogram;
pub mod lines;
pub mod progress;
pub mod scatter;
mod style;
pub mod time_series;

pub use field::{field_png, FieldPanel};
pub use histogram::{histogram_png, HistPanel};
pub use lines::{line_panels_png, LinePanel, NamedLine};
pub use scatter::{scatter_png, ScatterPanel};
pub use style::{colour, register_font, PlotError};
pub use time_series::{panels_png, power_yaw_png, Panel};
