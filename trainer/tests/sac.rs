//! SAC learns a tiny continuous-control task (alone, and as one of several batched agents,
//! with and without cost critics); same seed, same losses bit for bit; the exported actor
//! equals the tch tensors bit for bit and agrees with the runtime within 1e-5.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tch::Tensor;
use wakesteer_export::runtime::Policy;
use wakesteer_export::{build_blob, paper_header, ActorSpec, AlignedBytes, PolicySpec, Provenance};
use wakesteer_trainer::config::SacConfig;
use wakesteer_trainer::replay::{sample_stacked, Transition};
use wakesteer_trainer::sac::{Agents, ReplayBuffer};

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

/// Observation [x, 0, 0, 0, 0, 0] with x uniform in [-1, 1]; agent i's reward
/// -(a - g_i x)^2 with g = 0.6, -0.4, 0.2, ...: the optimum is a = g_i x. With
/// `cost_critics`, a cost a^2 that the multiplier weights by `lambda`, shifting the optimum
/// toward 0. Returns (losses, mean squared error of each deterministic actor against
/// g_i x / (1 + lambda') where lambda' is the effective shrink).
fn run(seed: u64, updates: usize, agents: usize, cost_critics: bool) -> (Vec<f64>, Vec<f64>) {
    tch::set_num_threads(1);
    tch::manual_seed(seed as i64);
    let gain = |i: usize| [0.6f32, -0.4, 0.2, 0.5][i % 4];
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut sac = Agents::new(&small_cfg(), agents, 6, cost_critics).unwrap();
    let mut bufs: Vec<ReplayBuffer> = (0..agents).map(|_| ReplayBuffer::new(10_000, 6)).collect();
    let mut losses = Vec::new();
    let mut x: f32 = rng.gen_range(-1.0..1.0);
    for step in 0..updates + 200 {
        let obs = [x, 0.0, 0.0, 0.0, 0.0, 0.0];
        let acts: Vec<f32> = if step < 200 {
            (0..agents).map(|_| rng.gen_range(-1.0..1.0)).collect()
        } else {
            let o: Vec<f32> = (0..agents).flat_map(|_| obs).collect();
            sac.act(&Tensor::from_slice(&o).view([agents as i64, 1, 6]))
        };
        let nx: f32 = rng.gen_range(-1.0..1.0);
        for (i, (b, &a)) in bufs.iter_mut().zip(&acts).enumerate() {
            let r = -(a - gain(i) * x).powi(2);
            b.push(Transition {
                obs: &obs,
                action: a,
                reward: r,
                cost_before: 0.0,
                cost: a * a,
                next_obs: &[nx, 0.0, 0.0, 0.0, 0.0, 0.0],
                done: false,
            });
        }
        x = nx;
        if step >= 200 {
            let b = sample_stacked(&bufs, 64, cost_critics, false, &mut rng);
            losses.push(sac.update(&b, 1.0).q_loss);
        }
    }
    let xs: Vec<f32> = (0..200).map(|k| -1.0 + 2.0 * k as f32 / 199.0).collect();
    let obs: Vec<f32> = (0..agents)
        .flat_map(|_| xs.iter().flat_map(|&x| [x, 0.0, 0.0, 0.0, 0.0, 0.0]))
        .collect();
    let det = tch::no_grad(|| {
        sac.actors
            .sample(&Tensor::from_slice(&obs).view([agents as i64, 200, 6]))
            .2
    });
    let mut a = vec![0f32; 200 * agents];
    det.contiguous().view([-1]).copy_data(&mut a, 200 * agents);
    let mse = (0..agents)
        .map(|i| {
            xs.iter()
                .zip(&a[i * 200..(i + 1) * 200])
                .map(|(x, a)| ((a - gain(i) * x) as f64).powi(2))
                .sum::<f64>()
                / 200.0
        })
        .collect();
    (losses, mse)
}

#[test]
fn sac_learns_a_tiny_task_and_is_deterministic() {
    let _g = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
    let t0 = std::time::Instant::now();
    let (l1, mse) = run(3, 1500, 1, false);
    // A uniform random policy scores about 0.45; threshold 0.02.
    assert!(mse[0] < 0.02, "deterministic actor MSE {mse:?}");
    eprintln!(
        "tiny task: MSE {mse:?} after 1500 updates in {:.1} s",
        t0.elapsed().as_secs_f64()
    );
    let (l2, _) = run(3, 1500, 1, false);
    let first_diff = l1
        .iter()
        .zip(&l2)
        .position(|(a, b)| a.to_bits() != b.to_bits());
    assert_eq!(first_diff, None, "losses differ from update {first_diff:?}");
    assert_eq!(l1.len(), l2.len());
}

/// Three agents with different optima, batched into one update: each learns its own (the
/// stacked tensors keep the learners independent).
#[test]
fn batched_agents_learn_their_own_tasks() {
    let _g = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
    let (_, mse) = run(5, 1500, 3, false);
    assert!(mse.iter().all(|m| *m < 0.02), "per-agent MSE {mse:?}");
}

/// With a cost a^2 weighted by lambda = 1, the SAC-Lagrangian actor minimises
/// (a - g x)^2 + a^2 in the long run: its action shrinks toward g x / 2, away from g x.
#[test]
fn cost_critics_pull_the_actor_toward_lower_cost() {
    let _g = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
    let (_, free) = run(5, 1500, 1, false);
    let (_, costly) = run(5, 1500, 1, true);
    assert!(
        costly[0] > 5.0 * free[0] && costly[0] > 0.005,
        "the cost did not move the actor: MSE against g x {costly:?} vs free {free:?}"
    );
}

#[test]
fn exported_actor_matches_tch_and_the_runtime() {
    let _g = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
    tch::set_num_threads(1);
    tch::manual_seed(7);
    let sac = Agents::new(&SacConfig::default(), 2, 6, false).unwrap();
    let layers = sac.export_layers(1);
    // Bit-for-bit copy of the tensors: agent 1's first layer, stored [in, out], as [out, in].
    let mut fc1 = vec![0f32; 256 * 6];
    sac.actors.net.layers[0]
        .w
        .select(0, 1)
        .transpose(0, 1)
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
    let obs2: Vec<f32> = obs.iter().chain(&obs).copied().collect();
    let det = tch::no_grad(|| {
        sac.actors
            .sample(&Tensor::from_slice(&obs2).view([2, n as i64, 6]))
            .2
    });
    let mut want = vec![0f32; n];
    det.select(0, 1)
        .contiguous()
        .view([-1])
        .copy_data(&mut want, n);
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
    let sac = Agents::new(&cfg, 3, 6, true).unwrap();
    assert_eq!(sac.alpha(2), 1.0);
    let mut seen = 0;
    for (name, t) in sac.state() {
        let dims = t.size();
        let network = ["actor.", "critic.", "target."]
            .iter()
            .any(|p| name.starts_with(p));
        // Stacked weights [G, in, out] and biases [G, 1, out]; fan-in is the weight's `in`.
        if !(network && dims.len() == 3) {
            continue;
        }
        let fan_in = if name.ends_with(".w") {
            dims[1]
        } else {
            let w = name.trim_end_matches(".b").to_string() + ".w";
            sac.state().iter().find(|(n, _)| *n == w).unwrap().1.size()[1]
        } as f64;
        let bound = 1.0 / fan_in.sqrt();
        let max = t.abs().max().double_value(&[]);
        assert!(
            max <= bound + 1e-7,
            "{name}: max |w| {max} > 1/sqrt({fan_in})"
        );
        if dims[1] * dims[2] >= 256 {
            assert!(
                max > 0.9 * bound,
                "{name}: max |w| {max} far below the bound {bound}"
            );
        }
        seen += 1;
    }
    assert!(seen >= 18, "only {seen} weight and bias tensors checked");
    let fixed = SacConfig {
        autotune: false,
        ..SacConfig::default()
    };
    assert!((Agents::new(&fixed, 1, 6, false).unwrap().alpha(0) - 0.2).abs() < 1e-7);
}

/// libtorch's intra-op thread count is a speed setting only: at the paper's sizes (where
/// its kernels do split work across threads) one and two threads give the same weights bit
/// for bit after a few updates of three agents with cost critics.
#[test]
fn libtorch_threads_do_not_change_the_update() {
    let _g = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
    let run = |threads: i32| -> Vec<u32> {
        tch::set_num_threads(threads);
        tch::manual_seed(1);
        let mut a = Agents::new(&SacConfig::default(), 3, 6, true).unwrap();
        let o = (tch::Kind::Float, tch::Device::Cpu);
        let b = wakesteer_trainer::replay::Batch {
            obs: Tensor::rand([3, 256, 6], o),
            actions: Tensor::rand([3, 256, 1], o) * 2.0 - 1.0,
            rewards: Tensor::rand([3, 256, 1], o),
            costs: Some(Tensor::rand([3, 256, 1], o)),
            next_obs: Tensor::rand([3, 256, 6], o),
            dones: Tensor::zeros([3, 256, 1], o),
            critic_obs: None,
        };
        for _ in 0..6 {
            a.update(&b, 0.3);
        }
        (0..3)
            .flat_map(|i| a.export_layers(i))
            .flat_map(|l| l.weights.into_iter().chain(l.bias).map(f32::to_bits))
            .collect()
    };
    let (one, two) = (run(1), run(2));
    tch::set_num_threads(1);
    let differ = one.iter().zip(&two).filter(|(a, b)| a != b).count();
    assert_eq!(differ, 0, "{differ} of {} weights differ", one.len());
}

#[test]
fn a_warm_start_makes_every_deterministic_action_the_given_setting() {
    let _g = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
    tch::manual_seed(3);
    let mut sac = Agents::new(&small_cfg(), 3, 6, true).unwrap();
    let target = [0.2333, -0.7, 0.0];
    sac.warm_start(&target).unwrap();
    let obs = Tensor::randn([3, 17, 6], (tch::Kind::Float, tch::Device::Cpu)) * 5.0;
    let (_, means) = sac.act_and_mean(&obs);
    for (i, per_env) in means.chunks(17).enumerate() {
        for m in per_env {
            assert!((*m as f64 - target[i]).abs() < 1e-6, "agent {i}: {m}");
        }
    }
    // Settings that no tanh-squashed action reaches, or one per agent missing: refused.
    assert!(sac.warm_start(&[0.1, 1.0, 0.0]).is_err());
    assert!(sac.warm_start(&[0.1, f64::NAN, 0.0]).is_err());
    assert!(sac.warm_start(&[0.1, 0.2]).is_err());
}

/// `ignore_actor_inputs` (`train.actor_observes_yaw = false`): after updates on data whose
/// yaw features vary, the actors' weights on those features are still exactly zero and the
/// exported blob commands the same action whatever yaw the turbine reports, while the other
/// features still move the action.
#[test]
fn actors_that_ignore_their_yaw_stay_blind_to_it_through_training_and_export() {
    let _g = TORCH_RNG.lock().unwrap_or_else(|e| e.into_inner());
    tch::set_num_threads(1);
    tch::manual_seed(4);
    let mut a = Agents::new(&small_cfg(), 2, 6, false).unwrap();
    assert!(
        a.ignore_actor_inputs(&[6]).is_err(),
        "feature 6 of 6 is refused"
    );
    a.ignore_actor_inputs(&wakesteer_trainer::train::YAW_FEATURES)
        .unwrap();
    let o = (tch::Kind::Float, tch::Device::Cpu);
    for _ in 0..6 {
        let obs = Tensor::rand([2, 64, 6], o) * 2.0 - 1.0;
        // The reward depends on the yaw features: an actor that saw them would learn them.
        let rewards = obs.narrow(2, 4, 1).shallow_clone();
        let b = wakesteer_trainer::replay::Batch {
            next_obs: Tensor::rand([2, 64, 6], o) * 2.0 - 1.0,
            obs,
            actions: Tensor::rand([2, 64, 1], o) * 2.0 - 1.0,
            rewards,
            costs: None,
            dones: Tensor::zeros([2, 64, 1], o),
            critic_obs: None,
        };
        a.update(&b, 0.0);
    }
    let actors: Vec<ActorSpec> = (0..2)
        .map(|i| {
            let layers = a.export_layers(i);
            let first = &layers[0];
            for out in 0..first.outputs {
                for f in wakesteer_trainer::train::YAW_FEATURES {
                    assert_eq!(first.weights[out * first.inputs + f as usize], 0.0);
                }
            }
            ActorSpec {
                turbine: i as u8,
                layers,
            }
        })
        .collect();
    let blob = build_blob(&PolicySpec {
        header: paper_header(
            2,
            10,
            Provenance {
                source: wakesteer_export::Source::Trained,
                config_hash: 0,
                seed: 4,
                train_steps: 0,
                delta_max_pct: None,
            },
        ),
        actors,
    })
    .unwrap();
    let blob = AlignedBytes::new(&blob);
    let policy = Policy::from_bytes(blob.as_bytes()).unwrap();
    let act = |x: [f32; 6]| -> Vec<u32> {
        (0..2)
            .map(|i| policy.actor(i).unwrap().forward(&x).to_bits())
            .collect()
    };
    let base = act([0.3, -0.2, 0.1, 0.4, 0.0, 0.0]);
    assert_eq!(base, act([0.3, -0.2, 0.1, 0.4, 0.9, -0.7]));
    assert_eq!(base, act([0.3, -0.2, 0.1, 0.4, -1.0, 1.0]));
    assert_ne!(base, act([-0.8, 0.6, 0.1, 0.4, 0.0, 0.0]));
}
