//! The wake-model flags of `sim run` (`--deficit`, `--deflection`, `--superposition`,
//! `--added-turbulence`, `--rotor-average`): clap's names for the library's
//! [`WakeModels`] choices, which carry no clap of their own.

use wakesteer_sim::wake::{
    AddedTurbulenceKind, DeficitKind, DeflectionKind, RotorAverageKind, SuperpositionKind,
    WakeModels,
};

/// Deficit model.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Deficit {
    /// Ainslie eddy-viscosity DWM deficit (Madsen et al. 2010), tabulated per TI.
    #[default]
    Ainslie,
}

/// Deflection (self-induced wake motion) model.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Deflection {
    /// Hill-vortex self-induced motion (the paper's set-up).
    #[default]
    #[value(name = "hill", alias = "hill-vortex")]
    HillVortex,
    /// Jimenez skew-angle deflection.
    Jimenez,
    /// No self-induced motion.
    None,
}

/// Superposition of several wakes' deficits.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Superposition {
    /// Linear sum (DYNAMIKS' default).
    #[default]
    Linear,
    /// Root of the sum of squares.
    Squared,
}

/// Wake-added turbulence.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum AddedTurbulence {
    /// Madsen's deficit and gradient weights on a small-scale isotropic field.
    #[default]
    Madsen,
    /// None.
    None,
}

/// Rotor average of the wind speed a turbine sees.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum RotorAverage {
    /// DYNAMIKS' 7-point rule.
    #[default]
    SevenPoint,
    /// The hub point only.
    Centre,
}

/// The wake model's parts, one flag each (defaults: the paper's set-up).
#[derive(Clone, Copy, Debug, Default, clap::Args)]
pub struct WakeArgs {
    /// Wake deficit model.
    #[arg(long, value_enum, default_value_t)]
    pub deficit: Deficit,
    /// Wake deflection model.
    #[arg(long, value_enum, default_value_t)]
    pub deflection: Deflection,
    /// Superposition of wake deficits.
    #[arg(long, value_enum, default_value_t)]
    pub superposition: Superposition,
    /// Wake-added turbulence.
    #[arg(long, value_enum, default_value_t)]
    pub added_turbulence: AddedTurbulence,
    /// Rotor average.
    #[arg(long, value_enum, default_value_t)]
    pub rotor_average: RotorAverage,
}

impl WakeArgs {
    /// The library's choice these flags name.
    pub fn models(&self) -> WakeModels {
        WakeModels {
            deficit: match self.deficit {
                Deficit::Ainslie => DeficitKind::Ainslie,
            },
            deflection: match self.deflection {
                Deflection::HillVortex => DeflectionKind::HillVortex,
                Deflection::Jimenez => DeflectionKind::Jimenez,
                Deflection::None => DeflectionKind::None,
            },
            superposition: match self.superposition {
                Superposition::Linear => SuperpositionKind::Linear,
                Superposition::Squared => SuperpositionKind::Squared,
            },
            added_turbulence: match self.added_turbulence {
                AddedTurbulence::Madsen => AddedTurbulenceKind::Madsen,
                AddedTurbulence::None => AddedTurbulenceKind::None,
            },
            rotor_average: match self.rotor_average {
                RotorAverage::SevenPoint => RotorAverageKind::SevenPoint,
                RotorAverage::Centre => RotorAverageKind::Centre,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The flags' defaults are the library's defaults (the paper's set-up).
    #[test]
    fn default_flags_are_the_default_models() {
        assert_eq!(WakeArgs::default().models(), WakeModels::default());
    }
}
