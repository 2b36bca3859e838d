//! The wake model as a choice of parts, one per kind (deficit, deflection, superposition,
//! added turbulence, rotor average), as PyWake and DYNAMIKS compose theirs. [`WakeModels`]
//! names the choice (serde for configs; the `sim` binary maps its flags onto it) and [`WakeModels::build`] makes
//! the parts; [`crate::FarmModels::from_parts`] takes parts directly for library users.

use super::added_turbulence::{AddedTurbulence, MadsenAddedTurbulence};
use super::deficit::{AinslieDeficit, DeficitModel};
use super::deflection::{DeflectionModel, HillVortex, Jimenez, NoDeflection};
use super::rotor_average::{CentrePoint, RotorAverage, SevenPoint};
use super::superposition::{LinearSum, SquaredSum, Superposition};
use serde::{Deserialize, Serialize};

/// Deficit model.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DeficitKind {
    /// Ainslie eddy-viscosity DWM deficit (Madsen et al. 2010), tabulated per TI.
    #[default]
    Ainslie,
}

/// Deflection (self-induced wake motion) model.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DeflectionKind {
    /// Hill-vortex self-induced motion (the paper's set-up).
    #[default]
    HillVortex,
    /// Jimenez skew-angle deflection.
    Jimenez,
    /// No self-induced motion.
    None,
}

/// Superposition of several wakes' deficits.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SuperpositionKind {
    /// Linear sum (DYNAMIKS' default).
    #[default]
    Linear,
    /// Root of the sum of squares.
    Squared,
}

/// Wake-added turbulence.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AddedTurbulenceKind {
    /// Madsen's deficit and gradient weights on a small-scale isotropic field.
    #[default]
    Madsen,
    /// None.
    None,
}

/// Rotor average of the wind speed a turbine sees.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RotorAverageKind {
    /// DYNAMIKS' 7-point rule.
    #[default]
    SevenPoint,
    /// The hub point only.
    Centre,
}

impl DeficitKind {
    /// Every deficit model.
    pub const ALL: &'static [Self] = &[Self::Ainslie];
}

impl DeflectionKind {
    /// Every deflection model.
    pub const ALL: &'static [Self] = &[Self::HillVortex, Self::Jimenez, Self::None];
}

impl SuperpositionKind {
    /// Every superposition.
    pub const ALL: &'static [Self] = &[Self::Linear, Self::Squared];
}

impl AddedTurbulenceKind {
    /// Every added-turbulence model.
    pub const ALL: &'static [Self] = &[Self::Madsen, Self::None];
}

impl RotorAverageKind {
    /// Every rotor average.
    pub const ALL: &'static [Self] = &[Self::SevenPoint, Self::Centre];
}

/// Which model of each kind a farm uses. The defaults are the paper's set-up; every field
/// is a key of the trainer's `[env.wake]` table and a `sim run` flag (`--deficit`,
/// `--deflection`, `--superposition`, `--added-turbulence`, `--rotor-average`; the binary
/// maps its own clap names onto these).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WakeModels {
    /// Wake deficit model.
    pub deficit: DeficitKind,
    /// Wake deflection model.
    pub deflection: DeflectionKind,
    /// Superposition of wake deficits.
    pub superposition: SuperpositionKind,
    /// Wake-added turbulence.
    pub added_turbulence: AddedTurbulenceKind,
    /// Rotor average.
    pub rotor_average: RotorAverageKind,
}

/// The built parts of a wake model.
pub struct WakeParts {
    /// Deficit.
    pub deficit: Box<dyn DeficitModel>,
    /// Deflection.
    pub deflection: Box<dyn DeflectionModel>,
    /// Superposition.
    pub superposition: Box<dyn Superposition>,
    /// Added turbulence (none: no small-scale field is sampled).
    pub added_turbulence: Option<Box<dyn AddedTurbulence>>,
    /// Rotor average.
    pub rotor_average: Box<dyn RotorAverage>,
}

impl WakeModels {
    /// Build the parts for ambient TI `ti`, tabulating deficits to `x_max_r` rotor radii.
    pub fn build(&self, ti: f64, x_max_r: f64) -> WakeParts {
        WakeParts {
            deficit: match self.deficit {
                DeficitKind::Ainslie => Box::new(AinslieDeficit::new(ti, x_max_r)),
            },
            deflection: match self.deflection {
                DeflectionKind::HillVortex => Box::new(HillVortex),
                DeflectionKind::Jimenez => Box::new(Jimenez::default()),
                DeflectionKind::None => Box::new(NoDeflection),
            },
            superposition: match self.superposition {
                SuperpositionKind::Linear => Box::new(LinearSum),
                SuperpositionKind::Squared => Box::new(SquaredSum),
            },
            added_turbulence: match self.added_turbulence {
                AddedTurbulenceKind::Madsen => Some(Box::new(MadsenAddedTurbulence::default())),
                AddedTurbulenceKind::None => None,
            },
            rotor_average: match self.rotor_average {
                RotorAverageKind::SevenPoint => Box::new(SevenPoint::default()),
                RotorAverageKind::Centre => Box::new(CentrePoint::default()),
            },
        }
    }
}
