//! `sim bench`: simulated seconds per CPU-second for the paper case (one farm, and agents'
//! farm + baseline farm in lock-step), and the Mann box generation time, measured with the
//! thread's CPU clock in one run, and set against a *recorded* cost of the reference Python
//! solver (DYNAMIKS 0.0.7, one thread, reading powers every step: 0.035-0.044 CPU-s per
//! simulated second on a machine of this kind, issue 11). It is not measured in this run, and
//! the printout says so; running DYNAMIKS side by side is issue 11's work.

use crate::pool::BoxSpec;
use crate::{Farm, FarmConfig, FarmModels};
use std::sync::Arc;

/// CPU time of the calling thread, s.
pub fn thread_cpu_s() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes into the timespec we pass.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// Recorded reference solver cost, CPU-s per simulated second (DYNAMIKS 0.0.7, paper case,
/// dt = 1 s, one thread, powers read every step), lowest and highest of the runs recorded.
/// The earlier 0.12 came from the validation runs' wall clock and overstated the ratio ~3x.
pub const REFERENCE_CPU_S_PER_SIM_S: (f64, f64) = (0.035, 0.044);

/// Run the benchmark and print a report; with a surrogate, also time one DEL evaluation
/// (the sector features of one turbine through the 9-64-64-1 network).
pub fn run(
    duration_s: f64,
    box_gen: bool,
    surrogate: Option<&crate::loads::surrogate::DelSurrogate>,
) {
    let spec = BoxSpec::paper(10.0, 0.05);
    let t0 = thread_cpu_s();
    let w0 = std::time::Instant::now();
    let turb = if box_gen {
        spec.generate(1)
    } else {
        BoxSpec {
            grid: crate::BoxGrid {
                nx: 1024,
                ..spec.grid
            },
            ..spec
        }
        .generate(1)
    };
    let gen_cpu = thread_cpu_s() - t0;
    let gen_wall = w0.elapsed().as_secs_f64();
    let turb = turb.shared();
    let cfg = FarmConfig::paper(6.0);
    let models = Arc::new(FarmModels::new(&cfg, 1));
    let steps = (duration_s / cfg.dt_s) as usize;

    let mut farm = Farm::new(cfg.clone(), turb.clone(), models.clone());
    farm.set_yaw_setpoints(&[20.0, 0.0, 0.0]);
    let t0 = thread_cpu_s();
    for _ in 0..steps {
        farm.step();
    }
    let one = (thread_cpu_s() - t0) / duration_s;

    let mut agents = Farm::new(cfg.clone(), turb.clone(), models.clone());
    let mut baseline = Farm::new(cfg, turb, models);
    agents.set_yaw_setpoints(&[20.0, 10.0, 0.0]);
    let t0 = thread_cpu_s();
    for _ in 0..steps {
        agents.step();
        baseline.step();
    }
    let two = (thread_cpu_s() - t0) / duration_s;

    println!("sim bench (paper case: 3 x SWT-2.3-93, 6D, 10 m/s, TI 5 %, dt 1 s, {duration_s} s simulated)");
    if box_gen {
        println!("  Mann box 4096x64x64 generation: {gen_cpu:.2} CPU-s on the main thread, {gen_wall:.2} s wall (FFTs on 3 threads)");
    }
    let (lo, hi) = REFERENCE_CPU_S_PER_SIM_S;
    println!("  one farm:                  {:>8.1} us CPU per simulated second  ({:.0}-{:.0}x faster than DYNAMIKS' recorded {lo}-{hi} CPU-s/s; not measured in this run)", one * 1e6, lo / one, hi / one);
    println!(
        "  agents' + baseline farm:   {:>8.1} us CPU per simulated second  ({:.0}-{:.0}x against one DYNAMIKS farm)",
        two * 1e6,
        lo / two,
        hi / two
    );
    println!(
        "  simulated seconds per CPU-second: one farm {:.0}, two farms {:.0}",
        1.0 / one,
        1.0 / two
    );
    if let Some(s) = surrogate {
        let n = 100_000;
        let x = agents.surrogate_features(1);
        let t0 = thread_cpu_s();
        let mut acc = 0.0;
        for k in 0..n {
            let mut xi = x;
            xi[8] = (k % 60) as f32 - 30.0;
            acc += s.predict(std::hint::black_box(&xi));
        }
        let per = (thread_cpu_s() - t0) / n as f64;
        std::hint::black_box(acc);
        println!(
            "  DEL surrogate evaluation:  {:>8.2} us CPU per turbine and call",
            per * 1e6
        );
    }
}

/// One line of [`scaling`]: a layout's cost per simulated second.
#[derive(Clone, Debug)]
pub struct ScalingRow {
    /// The layout as given (`row3`, `grid3x3`, `lillgrund`, a CSV path).
    pub layout: String,
    /// Turbines.
    pub n_turbines: usize,
    /// CPU seconds of one thread per simulated second (one farm, powers and sensors every
    /// step, yaw offsets of 10 deg everywhere, so that wakes are deflected).
    pub cpu_s_per_sim_s: f64,
    /// Wake crossings evaluated per step (source-rotor pairs that reach a rotor).
    pub wakes_per_step: f64,
}

impl ScalingRow {
    /// CPU per simulated second and turbine.
    pub fn per_turbine(&self) -> f64 {
        self.cpu_s_per_sim_s / self.n_turbines as f64
    }
}

/// Cost of one farm per simulated second for each layout (wind from `wd_deg`), each
/// measured on the calling thread's CPU clock after a spin-up of `spin_up_s` (so that every
/// wake has reached the last rotor) over `duration_s` simulated seconds, on the paper's box.
pub fn scaling(
    layouts: &[String],
    wd_deg: f64,
    spin_up_s: f64,
    duration_s: f64,
    sector_sensors: bool,
    turb: std::sync::Arc<crate::TurbulenceBox>,
) -> Result<Vec<ScalingRow>, crate::validate::InvalidInput> {
    let mut rows = Vec::new();
    for name in layouts {
        let fixed = crate::layout::load("--layout", name)?;
        let mut cfg = FarmConfig::paper(6.0);
        cfg.turbines_xy_m = crate::layout::to_wind_frame(&fixed, wd_deg);
        cfg.wd_deg = wd_deg;
        cfg.sector_sensors = sector_sensors;
        let n = cfg.turbines_xy_m.len();
        let models = Arc::new(FarmModels::new(&cfg, 1));
        let mut farm = Farm::new(cfg.clone(), turb.clone(), models);
        farm.set_yaw_setpoints(&vec![10.0; n]);
        for _ in 0..(spin_up_s / cfg.dt_s) as usize {
            farm.step();
        }
        let steps = ((duration_s / cfg.dt_s) as usize).max(1);
        let mut wakes = 0usize;
        let t0 = thread_cpu_s();
        for _ in 0..steps {
            farm.step();
        }
        let cpu = (thread_cpu_s() - t0) / (steps as f64 * cfg.dt_s);
        let mut buf = Vec::new();
        for i in 0..n {
            farm.rotor_wakes(i, &mut buf);
            wakes += buf.len();
        }
        rows.push(ScalingRow {
            layout: name.clone(),
            n_turbines: n,
            cpu_s_per_sim_s: cpu,
            wakes_per_step: wakes as f64,
        });
    }
    Ok(rows)
}

/// The scaling table as Markdown: each layout with the sector sensors (the trainer's farms)
/// and without (`sim run` without a surrogate), per-turbine cost relative to the first row.
pub fn scaling_markdown(with_sensors: &[ScalingRow], without: &[ScalingRow]) -> String {
    let base = |rows: &[ScalingRow]| rows.first().map_or(1.0, ScalingRow::per_turbine);
    let (b1, b0) = (base(with_sensors), base(without));
    let mut s = String::from(
        "| layout | turbines | wakes reaching a rotor | with sensors: us CPU per simulated s | per turbine (vs first) | x real time | without sensors: us CPU per simulated s | per turbine (vs first) | x real time |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for (r, q) in with_sensors.iter().zip(without) {
        s.push_str(&format!(
            "| {} | {} | {:.0} | {:.0} | {:.1} ({:.2}x) | {:.0}x | {:.0} | {:.1} ({:.2}x) | {:.0}x |\n",
            r.layout,
            r.n_turbines,
            r.wakes_per_step,
            r.cpu_s_per_sim_s * 1e6,
            r.per_turbine() * 1e6,
            r.per_turbine() / b1,
            1.0 / r.cpu_s_per_sim_s,
            q.cpu_s_per_sim_s * 1e6,
            q.per_turbine() * 1e6,
            q.per_turbine() / b0,
            1.0 / q.cpu_s_per_sim_s
        ));
    }
    s
}
