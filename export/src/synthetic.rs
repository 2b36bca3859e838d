//! Seeded random actors of the paper's size (6-256-256-1), for exercising the embedded half
//! before anything is trained. Initialisation follows PyTorch's `nn.Linear` default:
//! weights and biases uniform in +-1/sqrt(fan_in).

use crate::{paper_header, ActorSpec, LayerSpec, PolicySpec, Provenance, Source};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use wakesteer_runtime::Activation;

/// Default sliding-window length, control steps (30 x 10 s = 5 minutes).
pub const DEFAULT_WINDOW_LEN: u16 = 30;

/// One dense layer with PyTorch-default random init.
pub fn random_layer(
    rng: &mut impl Rng,
    inputs: usize,
    outputs: usize,
    activation: Activation,
) -> LayerSpec {
    let bound = 1.0 / (inputs as f32).sqrt();
    let weights = (0..inputs * outputs)
        .map(|_| rng.gen_range(-bound..bound))
        .collect();
    let bias = (0..outputs).map(|_| rng.gen_range(-bound..bound)).collect();
    LayerSpec {
        inputs,
        outputs,
        activation,
        weights,
        bias,
    }
}

/// An actor with the given hidden widths (ReLU) and a tanh output.
pub fn random_actor(rng: &mut impl Rng, turbine: u8, hidden: &[usize]) -> ActorSpec {
    let mut layers = Vec::new();
    let mut inputs = wakesteer_runtime::OBS_DIM;
    for &h in hidden {
        layers.push(random_layer(rng, inputs, h, Activation::Relu));
        inputs = h;
    }
    layers.push(random_layer(rng, inputs, 1, Activation::Tanh));
    ActorSpec { turbine, layers }
}

/// `n_turbines` random actors with hidden layers `hidden`, paper controller settings.
pub fn synthetic_policy(seed: u64, n_turbines: u8, hidden: &[usize]) -> PolicySpec {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let provenance = Provenance {
        source: Source::Synthetic,
        config_hash: 0,
        seed,
        train_steps: 0,
        delta_max_pct: None,
    };
    PolicySpec {
        header: paper_header(n_turbines, DEFAULT_WINDOW_LEN, provenance),
        actors: (0..n_turbines)
            .map(|t| random_actor(&mut rng, t, hidden))
            .collect(),
    }
}

/// The paper's case: three actors, 6-256-256-1.
pub fn paper_synthetic_policy(seed: u64) -> PolicySpec {
    synthetic_policy(seed, 3, &[256, 256])
}
