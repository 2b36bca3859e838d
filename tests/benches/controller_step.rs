//! Host timing of `Controller::step` on the paper-sized synthetic policy (6-256-256-1),
//! against a baseline measured in the same run: the same network evaluated row by row with
//! one accumulator per output (the textbook loop), f32, same weights.
//! Run: `cargo bench -p wakesteer-tests --bench controller_step`.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use wakesteer_export::{build_blob, synthetic, AlignedBytes, LayerSpec};
use wakesteer_runtime::{Controller, Policy, ScadaSample};

// The baseline is the textbook indexed loop on purpose: it is what the runtime's kernel is
// measured against, so it stays in that form.
#[allow(clippy::needless_range_loop)]
fn naive_forward(layers: &[LayerSpec], obs: &[f32; 6]) -> f32 {
    let mut x = obs.to_vec();
    for l in layers {
        let mut y = vec![0.0f32; l.outputs];
        for o in 0..l.outputs {
            let mut a = 0.0f32;
            for i in 0..l.inputs {
                a += l.weights[o * l.inputs + i] * x[i];
            }
            let v = a + l.bias[o];
            y[o] = match l.activation {
                wakesteer_export::Activation::Relu => v.max(0.0),
                wakesteer_export::Activation::Tanh => libm::tanhf(v),
                wakesteer_export::Activation::Identity => v,
            };
        }
        x = y;
    }
    x[0]
}

fn bench(c: &mut Criterion) {
    let spec = synthetic::paper_synthetic_policy(1);
    let blob = AlignedBytes::new(&build_blob(&spec).unwrap());
    let policy = Policy::from_bytes(blob.as_bytes()).unwrap();
    let mut ctrl = Controller::new(&policy, 0).unwrap();
    let mut k = 0u32;
    c.bench_function("controller_step_paper_actor", |b| {
        b.iter(|| {
            k = k.wrapping_add(1);
            let s = ScadaSample {
                wind_speed_ms: 10.0 + (k % 13) as f32 * 0.1,
                wind_direction_deg: 270.0,
                yaw_offset_deg: (k % 7) as f32,
            };
            black_box(ctrl.step(black_box(&s)))
        })
    });
    let obs = [0.1f32, 0.2, -0.3, 0.4, 0.0, -0.5];
    c.bench_function("baseline_rowwise_actor", |b| {
        b.iter(|| black_box(naive_forward(&spec.actors[0].layers, black_box(&obs))))
    });
    c.bench_function("policy_from_bytes_paper_blob", |b| {
        b.iter(|| black_box(Policy::from_bytes(black_box(blob.as_bytes())).is_ok()))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
