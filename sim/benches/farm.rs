//! criterion: one paper-case farm step (3 turbines, dt 1 s) on a 1024x64x64 box.
use criterion::{criterion_group, criterion_main, Criterion};
use std::sync::Arc;
use wakesteer_sim::pool::BoxSpec;
use wakesteer_sim::{BoxGrid, Farm, FarmConfig, FarmModels};

fn bench(c: &mut Criterion) {
    let spec = BoxSpec {
        grid: BoxGrid {
            nx: 1024,
            ..BoxGrid::paper()
        },
        ..BoxSpec::paper(10.0, 0.05)
    };
    let turb = spec.generate(1).shared();
    let cfg = FarmConfig::paper(6.0);
    let models = Arc::new(FarmModels::new(&cfg, 1));
    let mut farm = Farm::new(cfg, turb, models);
    for _ in 0..300 {
        farm.step();
    }
    c.bench_function("farm_step_paper_case", |b| b.iter(|| farm.step()));
}

criterion_group!(benches, bench);
criterion_main!(benches);
