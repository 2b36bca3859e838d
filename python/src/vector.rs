//! `VectorEnv`: many environments stepped per call on persistent worker threads, each
//! environment claimed by whichever thread is free; and `box_plan`, the boxes a set of
//! reset seeds opens.

use crate::*;
use pyo3::prelude::*;
use pyo3::types::{PyByteArray, PyDict};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{mpsc, Arc, Condvar, Mutex};
use std::time::{Duration, Instant};
use wakesteer_env::config::Config;
use wakesteer_env::env::{FarmEnv, StepResult};
use wakesteer_env::episodes::Episodes;
use wakesteer_export::runtime::OBS_DIM;

/// How long a thread that has run out of work polls for more before it sleeps. Between two
/// vector steps the calling thread spends only tens of microseconds in Python, so a worker
/// that polls that long is already running when the next step arrives instead of waiting to
/// be woken (on a virtual machine the idle virtual CPU has to be woken by the host): 3-4 %
/// more steps per second with two environments on two cores (`docs/python.md`).
const POLL_BEFORE_SLEEP: Duration = Duration::from_micros(500);

/// One vector step: every environment stepped once, claimed one at a time by whichever
/// thread is free (the calling one and the workers), so a worker the OS does not schedule
/// holds up at most the one environment it has claimed, and the calling thread steps the
/// rest itself.
struct Job {
    envs: Arc<Vec<Mutex<FarmEnv>>>,
    actions: Vec<f32>,
    n_agents: usize,
    next: AtomicUsize,
    results: Vec<Mutex<Option<Result<StepResult, String>>>>,
    /// Environments stepped so far (polled by [`Job::wait`]; the lock and condition
    /// variable only serve a waiter that has gone to sleep).
    done: AtomicUsize,
    sleep: Mutex<()>,
    all_done: Condvar,
}

impl Job {
    /// Step environments until none is left unclaimed.
    fn work(&self) {
        loop {
            let i = self.next.fetch_add(1, Ordering::Relaxed);
            if i >= self.envs.len() {
                return;
            }
            let a = &self.actions[i * self.n_agents..(i + 1) * self.n_agents];
            // A panic is caught so that the step's count still completes (no thread waits
            // forever) and reported as this environment's error.
            let r = match self.envs[i].lock() {
                Ok(mut e) => {
                    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| e.step(a))) {
                        Ok(r) => r.map_err(|x| x.to_string()),
                        Err(_) => Err(format!("environment {i}: its step panicked")),
                    }
                }
                Err(_) => Err("an environment's lock is poisoned".to_string()),
            };
            *self.results[i].lock().expect("result slot") = Some(r);
            if self.done.fetch_add(1, Ordering::AcqRel) + 1 == self.envs.len() {
                // Taking the lock orders this notification after a sleeping waiter's last
                // check of `done`, so it cannot be lost.
                let _g = self.sleep.lock().expect("wait lock");
                self.all_done.notify_all();
            }
        }
    }

    fn finished(&self) -> bool {
        self.done.load(Ordering::Acquire) >= self.envs.len()
    }

    /// Wait until every environment has been stepped: poll for [`POLL_BEFORE_SLEEP`], then
    /// sleep until the last one is done.
    fn wait(&self) {
        let start = Instant::now();
        while !self.finished() && start.elapsed() < POLL_BEFORE_SLEEP {
            std::hint::spin_loop();
        }
        let mut g = self.sleep.lock().expect("wait lock");
        while !self.finished() {
            g = self.all_done.wait(g).expect("wait lock");
        }
    }
}

/// A persistent thread that takes part in every vector step.
struct Worker {
    tx: Option<mpsc::Sender<Arc<Job>>>,
    handle: Option<std::thread::JoinHandle<()>>,
}

impl Worker {
    fn spawn(k: usize) -> Self {
        let (tx, rx) = mpsc::channel::<Arc<Job>>();
        let handle = std::thread::Builder::new()
            .name(format!("wakesteer-vec-{k}"))
            .spawn(move || loop {
                // Poll for the next step for a while before sleeping on the channel.
                let start = Instant::now();
                let next = loop {
                    match rx.try_recv() {
                        Ok(job) => break Some(job),
                        Err(mpsc::TryRecvError::Disconnected) => break None,
                        Err(mpsc::TryRecvError::Empty) if start.elapsed() < POLL_BEFORE_SLEEP => {
                            std::hint::spin_loop()
                        }
                        Err(mpsc::TryRecvError::Empty) => break rx.recv().ok(),
                    }
                };
                match next {
                    Some(job) => job.work(),
                    None => return,
                }
            })
            .expect("spawn a worker thread");
        Worker {
            tx: Some(tx),
            handle: Some(handle),
        }
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        self.tx.take();
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

/// `n` environments of one config stepped together (GIL released) by the calling thread and
/// persistent worker threads (one per further core), each taking the next environment not
/// yet stepped. An
/// environment whose episode is truncated starts the next one on the next seed's box at once
/// (its last observation is returned as the final observation).
#[pyclass(module = "wakesteer._native")]
pub(crate) struct VectorEnv {
    cfg: Config,
    episodes: Episodes,
    envs: Arc<Vec<Mutex<FarmEnv>>>,
    workers: Vec<Worker>,
    n: usize,
    next_seed: u64,
    obs: Vec<[f32; OBS_DIM]>,
    boxes: Vec<usize>,
}

#[pymethods]
impl VectorEnv {
    #[new]
    #[pyo3(signature = (n, config=None, overrides=None, seed=0, threads=None))]
    fn new(
        py: Python<'_>,
        n: usize,
        config: Option<&str>,
        overrides: Option<&Bound<'_, PyDict>>,
        seed: u64,
        threads: Option<usize>,
    ) -> PyResult<Self> {
        if n == 0 {
            return Err(value_err("VectorEnv needs n >= 1"));
        }
        let cfg = load_config(config, overrides)?;
        let episodes = Episodes::lazy(&cfg).map_err(value_err)?;
        let threads = threads
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |t| t.get()))
            .clamp(1, n);
        let mut v = VectorEnv {
            cfg,
            episodes,
            envs: Arc::new(Vec::new()),
            workers: Vec::new(),
            n,
            next_seed: seed,
            obs: Vec::new(),
            boxes: Vec::new(),
        };
        let envs = py.allow_threads(|| v.draw_all(seed))?;
        v.distribute(envs, threads);
        Ok(v)
    }

    /// Environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.n
    }

    /// Agents per environment.
    #[getter]
    fn n_agents(&self) -> usize {
        self.cfg.env.n_turbines
    }

    /// Threads stepping (the calling one and the workers).
    #[getter]
    fn threads(&self) -> usize {
        1 + self.workers.len()
    }

    /// The resolved config as TOML.
    #[getter]
    fn config_toml(&self) -> PyResult<String> {
        toml::to_string(&self.cfg).map_err(runtime_err)
    }

    /// Each environment's pool box.
    #[getter]
    fn boxes(&self) -> Vec<usize> {
        self.boxes.clone()
    }

    /// Current observations (f32 bytes, num_envs x n_agents x obs_dim).
    fn observations<'py>(&self, py: Python<'py>) -> Bound<'py, PyByteArray> {
        obs_bytes(py, &self.obs)
    }

    /// New episodes for every environment, on the boxes of seeds `seed, seed + 1, ...`
    /// (the constructor's `seed` continued if None); returns the observations.
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<Bound<'py, PyByteArray>> {
        let seed = seed.unwrap_or(self.next_seed);
        let threads = self.threads();
        let envs = py.allow_threads(|| self.draw_all(seed))?;
        self.workers.clear();
        self.distribute(envs, threads);
        Ok(obs_bytes(py, &self.obs))
    }

    /// Step every environment with its row of `actions` (num_envs x n_agents, row-major):
    /// (observations, rewards, truncated, final observations, infos); a truncated
    /// environment's observation is its next episode's first, and its row of the final
    /// observations the episode's last (other rows: the same as the observations).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: Vec<f64>,
    ) -> PyResult<(
        Bound<'py, PyByteArray>,
        Vec<f64>,
        Vec<bool>,
        Bound<'py, PyByteArray>,
        Bound<'py, PyDict>,
    )> {
        let na = self.cfg.env.n_turbines;
        if actions.len() != na * self.n {
            return Err(value_err(format!(
                "{} actions for {} environments x {na} agents: give an array ({}, {na})",
                actions.len(),
                self.n,
                self.n
            )));
        }
        let mut acts = Vec::with_capacity(actions.len());
        for (i, row) in actions.chunks(na).enumerate() {
            acts.extend(
                prepare_actions(row, na).map_err(|e| value_err(format!("environment {i}: {e}")))?,
            );
        }
        let job = Arc::new(Job {
            envs: self.envs.clone(),
            actions: acts,
            n_agents: na,
            next: AtomicUsize::new(0),
            results: (0..self.n).map(|_| Mutex::new(None)).collect(),
            done: AtomicUsize::new(0),
            sleep: Mutex::new(()),
            all_done: Condvar::new(),
        });
        for w in &self.workers {
            w.tx.as_ref()
                .expect("running")
                .send(job.clone())
                .map_err(|_| runtime_err("a VectorEnv worker thread stopped"))?;
        }
        py.allow_threads(|| {
            job.work();
            job.wait();
        });
        let results: Vec<Result<StepResult, String>> = job
            .results
            .iter()
            .map(|r| {
                r.lock()
                    .expect("result slot")
                    .take()
                    .unwrap_or_else(|| Err("an environment was not stepped".into()))
            })
            .collect();
        let mut final_obs = Vec::with_capacity(self.n * na);
        let (mut rewards, mut truncated) = (Vec::new(), Vec::new());
        let d = PyDict::new(py);
        let (mut fp, mut bp, mut rp, mut rpen, mut delta) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut results_ok = Vec::with_capacity(self.n);
        for r in results {
            results_ok.push(r.map_err(runtime_err)?);
        }
        for (i, r) in results_ok.into_iter().enumerate() {
            rewards.push(r.reward.r_total);
            truncated.push(r.truncated);
            fp.push(r.power_agent_kw);
            bp.push(r.power_baseline_kw);
            rp.push(r.reward.r_power);
            rpen.push(r.reward.r_penalty);
            delta.push(r.reward.delta_pct);
            final_obs.extend_from_slice(&r.obs);
            self.obs[i * na..(i + 1) * na].copy_from_slice(&r.obs);
        }
        for (i, &t) in truncated.iter().enumerate() {
            if t {
                let seed = self.next_seed;
                self.next_seed += 1;
                let k = self.episodes.box_for_seed(seed);
                let episodes = &mut self.episodes;
                let e = py
                    .allow_threads(|| episodes.episode(k))
                    .map_err(runtime_err)?;
                self.obs[i * na..(i + 1) * na].copy_from_slice(&e.observation());
                self.boxes[i] = k;
                self.put(i, e)?;
            }
        }
        d.set_item("farm_power_kw", fp)?;
        d.set_item("baseline_power_kw", bp)?;
        d.set_item("r_power", rp)?;
        d.set_item("r_penalty", rpen)?;
        d.set_item("delta_pct", delta)?;
        d.set_item("box", self.boxes.clone())?;
        Ok((
            obs_bytes(py, &self.obs),
            rewards,
            truncated,
            obs_bytes(py, &final_obs),
            d,
        ))
    }
}

impl VectorEnv {
    /// The episodes of seeds `seed .. seed + n` (sets the observations, boxes and next seed).
    fn draw_all(&mut self, seed: u64) -> PyResult<Vec<FarmEnv>> {
        let mut envs = Vec::with_capacity(self.n);
        self.obs.clear();
        self.boxes.clear();
        for s in seed..seed + self.n as u64 {
            let k = self.episodes.box_for_seed(s);
            let e = self.episodes.episode(k).map_err(runtime_err)?;
            self.obs.extend(e.observation());
            self.boxes.push(k);
            envs.push(e);
        }
        self.next_seed = seed + self.n as u64;
        Ok(envs)
    }

    /// The environments, shared by the calling thread and `threads - 1` workers.
    fn distribute(&mut self, envs: Vec<FarmEnv>, threads: usize) {
        self.envs = Arc::new(envs.into_iter().map(Mutex::new).collect());
        self.workers = (1..threads).map(Worker::spawn).collect();
    }

    /// Put environment `i` in its slot (no step is running: the last one has finished).
    fn put(&mut self, i: usize, e: FarmEnv) -> PyResult<()> {
        *self.envs[i]
            .lock()
            .map_err(|_| runtime_err("an environment's lock is poisoned"))? = e;
        Ok(())
    }
}

/// (bytes of one box, box files needed, those missing, pool size, cache folder).
pub(crate) type BoxPlan = (u64, Vec<String>, Vec<String>, usize, String);

/// The boxes a set of reset seeds opens: (bytes of one box, distinct box files, those not in
/// the cache yet), for the memory and disk estimate before building many environments.
#[pyfunction]
#[pyo3(signature = (seeds, config=None, overrides=None))]
pub(crate) fn box_plan(
    seeds: Vec<u64>,
    config: Option<&str>,
    overrides: Option<&Bound<'_, PyDict>>,
) -> PyResult<BoxPlan> {
    let cfg = load_config(config, overrides)?;
    let episodes = Episodes::lazy(&cfg).map_err(value_err)?;
    let spec = wakesteer_env::episodes::box_spec(&cfg);
    let g = &spec.grid;
    let box_bytes = (g.nx * g.ny * g.nz * 3 * 4) as u64;
    let dir = std::path::Path::new(&cfg.env.box_cache);
    let paths = wakesteer_sim::pool::pool_paths(dir, &spec, cfg.env.box_pool, cfg.env.box_seed);
    let mut ks: Vec<usize> = seeds.iter().map(|&s| episodes.box_for_seed(s)).collect();
    ks.sort_unstable();
    ks.dedup();
    let needed: Vec<String> = ks.iter().map(|&k| paths[k].display().to_string()).collect();
    let missing = ks
        .iter()
        .filter(|&&k| !paths[k].exists())
        .map(|&k| paths[k].display().to_string())
        .collect();
    Ok((
        box_bytes,
        needed,
        missing,
        cfg.env.box_pool,
        cfg.env.box_cache.clone(),
    ))
}
