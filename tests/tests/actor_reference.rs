//! The runtime's f32 actor against an f64 evaluation of the same weights.
//!
//! Bound: |a_f32 - a_f64| <= 2e-6 in action units (the action is in [-1, 1]; 2e-6 of the
//! +-30 deg range is 6e-5 deg). The observed maximum over 10,000 observations is printed.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use wakesteer_export::{build_blob, synthetic, Activation, AlignedBytes, LayerSpec};
use wakesteer_runtime::Policy;

pub const BOUND: f64 = 2e-6;

fn forward_f64(layers: &[LayerSpec], obs: &[f32]) -> f64 {
    let mut x: Vec<f64> = obs.iter().map(|&v| v as f64).collect();
    for l in layers {
        let mut y = vec![0.0f64; l.outputs];
        for (o, yo) in y.iter_mut().enumerate() {
            let mut a = 0.0f64;
            let row = &l.weights[o * l.inputs..(o + 1) * l.inputs];
            for (&w, &xi) in row.iter().zip(&x) {
                a += w as f64 * xi;
            }
            a += l.bias[o] as f64;
            *yo = match l.activation {
                Activation::Identity => a,
                Activation::Relu => a.max(0.0),
                Activation::Tanh => a.tanh(),
            };
        }
        x = y;
    }
    x[0]
}

#[test]
fn f32_actor_agrees_with_f64_reference() {
    let spec = synthetic::paper_synthetic_policy(3);
    let blob = build_blob(&spec).unwrap();
    let a = AlignedBytes::new(&blob);
    let p = Policy::from_bytes(a.as_bytes()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let mut worst = 0.0f64;
    for k in 0..10_000 {
        let t = k % 3;
        let obs: [f32; 6] = std::array::from_fn(|_| rng.gen_range(-1.0f32..1.0));
        let got = p.actor(t as u8).unwrap().forward(&obs) as f64;
        let want = forward_f64(&spec.actors[t].layers, &obs);
        worst = worst.max((got - want).abs());
    }
    eprintln!("max |f32 - f64| over 10000 observations: {worst:.3e} (bound {BOUND:.0e})");
    assert!(worst <= BOUND, "{worst}");
}
