//! SAC learns a tiny continuous-control task; same seed, same losses bit for bit; the
//! exported actor equals the tch tensors bit for bit and agrees with the runtime within 1e-5.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tch::Tensor;
use wakesteer_export::runtime::Policy;
use wakesteer_export::{build_blob, paper_header, ActorSpec, AlignedBytes, PolicySpec, Provenance};
use wakesteer_trainer::config::SacConfig;
use wakesteer_trainer::sac::{ReplayBuffer, Sac};

/// libtorch's generator is global: tests that seed it must not run at the same time.
static TORCH_RNG: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn small_cfg() -> SacConfig {
    SacConfig {
        hidden: 64,
        batch_size: 64,
        buffer_size: 10_000,
        gamma: 0.5,
        ..SacConfig::default()
    }
}

/// Observation [x, 0, 0, 0, 0, 0] with x uniform in [-1, 1]; reward -(a - 0.6 x)^2; the
/// optimum is a = 0.6 x. Returns (losses, mean squared error of the deterministic actor).
fn run(seed: u64, updates: usize) -> (Vec<f64>, f64) {
    tch::set_num_threads(1);
    tch::manual_seed(seed as i64);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut sac = Sac::new(&small_cfg(), 6).unwrap();
    let mut buf = ReplayBuffer::new(10_000, 6);
    let mut losses = Vec::new();
    let mut x: f32 = rng.gen_range(-1.0..1.0);
    for step in 0..updates + 200 {
        let obs = [x, 0.0, 0.0, 0.0, 0.0, 0.0];
        let a = if step < 200 {
            rng.gen_range(-1.0..1.0)
        } else {
            sac.act(&Tensor::from_slice(&obs).view([1, 6]))[0]
        };
        let r = -(a - 0.6 * x).powi(2);
        let nx: f32 = rng.gen_range(-1.0..1.0);
        buf.push(&obs, a, r, &[nx, 0.0, 0.0, 0.0, 0.0, 0.0], false);
        x = nx;
        if step >= 200 {
            let b = buf.sample(64, &mut rng);
            losses.push(sac.update(&b).q_loss);
        }
    }
    let xs: Vec<f32> = (0..200).map(|k| -1.0 + 2.0 * k as f32 / 199.0).collect();
    let obs: Vec<f32> = xs
        .iter()
        .flat_map(|&x| [x, 0.0, 0.0, 0.0, 0.0, 0.0])
        .collect();
    let det = tch::no_grad(|| sac.actor.sample(&Tensor::from_slice(&obs).view([200, 6])).2);
    let mut a = vec![0f32; 200];
    det.view([-1]).copy_data(&mut a, 200);
    let mse = xs
        .iter()
        .zip(&a)
        .map(|(x, a)| ((a - 0.6 * x) as f64).powi(2))
        .sum::<f64>()
        / 200.0;
    (losses, mse)
}

#[test]
fn sac_learns_a_tiny_task_and_is_deterministic() {
    let _g = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
    let t0 = std::time::Instant::now();
    let (l1, mse) = run(3, 1500);
    // A uniform random policy scores about 0.45; threshold 0.02.
    assert!(mse < 0.02, "deterministic actor MSE {mse}");
    eprintln!(
        "tiny task: MSE {mse:.4} after 1500 updates in {:.1} s",
        t0.elapsed().as_secs_f64()
    );
    let (l2, _) = run(3, 1500);
    let first_diff = l1
        .iter()
        .zip(&l2)
        .position(|(a, b)| a.to_bits() != b.to_bits());
    assert_eq!(first_diff, None, "losses differ from update {first_diff:?}");
    assert_eq!(l1.len(), l2.len());
}

#[test]
fn exported_actor_matches_tch_and_the_runtime() {
    let _g = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
    tch::set_num_threads(1);
    tch::manual_seed(7);
    let sac = Sac::new(&SacConfig::default(), 6).unwrap();
    let layers = sac.export_layers();
    // Bit-for-bit copy of the tensors.
    let mut fc1 = vec![0f32; 256 * 6];
    sac.actor
        .fc1
        .ws
        .contiguous()
        .view([-1])
        .copy_data(&mut fc1, 256 * 6);
    assert_eq!(
        layers[0]
            .weights
            .iter()
            .map(|v| v.to_bits())
            .collect::<Vec<_>>(),
        fc1.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
    let header = paper_header(
        1,
        10,
        Provenance {
            source: wakesteer_export::Source::Trained,
            config_hash: 0,
            seed: 7,
            train_steps: 0,
            delta_max_pct: None,
        },
    );
    let blob = build_blob(&PolicySpec {
        header,
        actors: vec![ActorSpec { turbine: 0, layers }],
    })
    .unwrap();
    let bytes = AlignedBytes::new(&blob);
    let policy = Policy::from_bytes(bytes.as_bytes()).unwrap();
    let actor = policy.actor(0).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let n = 10_000;
    let obs: Vec<f32> = (0..n * 6).map(|_| rng.gen_range(-1.0f32..1.0)).collect();
    let det = tch::no_grad(|| {
        sac.actor
            .sample(&Tensor::from_slice(&obs).view([n as i64, 6]))
            .2
    });
    let mut want = vec![0f32; n];
    det.view([-1]).copy_data(&mut want, n);
    let worst = (0..n)
        .map(|k| (actor.forward(&obs[k * 6..k * 6 + 6]) - want[k]).abs())
        .fold(0.0f32, f32::max);
    eprintln!("runtime vs tch over {n} observations: max |diff| {worst:.2e}");
    assert!(worst <= 1e-5, "{worst}");
}

/// CleanRL parity, pinned: every linear layer starts as PyTorch's `nn.Linear` (weights and
/// bias uniform in +-1/sqrt(fan_in), not tch's Kaiming bound sqrt(6/fan_in)), and a tuned
/// entropy coefficient starts at alpha = 1 (a fixed one is `alpha`).
#[test]
fn initialisation_and_entropy_start_are_cleanrls() {
    let _g = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
    tch::manual_seed(11);
    let cfg = SacConfig::default();
    let sac = Sac::new(&cfg, 6).unwrap();
    assert_eq!(sac.alpha(), 1.0);
    let mut seen = 0;
    for (name, t) in sac.state() {
        let dims = t.size();
        let network = ["actor.", "q.", "target."]
            .iter()
            .any(|p| name.starts_with(p));
        if !(network && name.ends_with("weight") && dims.len() == 2) {
            continue;
        }
        let fan_in = dims[1] as f64;
        let bound = 1.0 / fan_in.sqrt();
        let max = t.abs().max().double_value(&[]);
        assert!(
            max <= bound + 1e-7,
            "{name}: max |w| {max} > 1/sqrt({fan_in})"
        );
        if dims[0] * dims[1] >= 256 {
            assert!(
                max > 0.9 * bound,
                "{name}: max |w| {max} far below the bound {bound}"
            );
        }
        seen += 1;
    }
    assert!(seen >= 10, "only {seen} weight tensors checked");
    let fixed = SacConfig {
        autotune: false,
        ..SacConfig::default()
    };
    assert!((Sac::new(&fixed, 6).unwrap().alpha() - 0.2).abs() < 1e-7);
}
