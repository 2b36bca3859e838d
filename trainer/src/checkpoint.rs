//! Training checkpoints (`runs/<name>/checkpoint/`): the learners' tensors and Adam state,
//! the replay buffers (raw f32), the ChaCha8 state, the step counters and the Lagrange
//! multiplier; what a killed run needs to continue bit for bit (`docs/trainer.md`).

use crate::error::{malformed, toml_at, IoAt, Result};
use crate::sac::Counters;
use crate::train::Learning;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::Path;

/// Write the training state to `dir` (via `dir.tmp`, renamed when complete, so a kill never
/// leaves half a checkpoint).
pub fn save(dir: &Path, l: &Learning) -> Result<()> {
    let tmp = dir.with_extension("tmp");
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).at(&tmp)?;
    let mut state = format!(
        "global_step = {}\nvector_step = {}\n",
        l.global_step, l.vector_step
    );
    let seed: Vec<String> = l.rng.get_seed().iter().map(|b| b.to_string()).collect();
    state.push_str(&format!(
        "rng_seed = [{}]\nrng_stream = {}\nrng_word_pos = \"{}\"\n",
        seed.join(", "),
        l.rng.get_stream(),
        l.rng.get_word_pos()
    ));
    tch::Tensor::save_multi(&l.agents.state(), tmp.join("agents.ot"))?;
    let c = l.agents.counters();
    state.push_str(&format!(
        "[counters]\nactor_steps = {}\ncritic_steps = {}\nalpha_steps = {}\nupdates = {}\n",
        c.actor_steps, c.critic_steps, c.alpha_steps, c.updates
    ));
    // f64 as their bits (exact), in hex text.
    let m = &l.multiplier;
    state.push_str(&format!(
        "[multiplier]\nlambda = \"{:016x}\"\nintegral = \"{:016x}\"\nprev_cost = \"{:016x}\"\n",
        m.lambda.to_bits(),
        m.integral.to_bits(),
        m.prev_cost.to_bits()
    ));
    if let Some(j) = m.cost_ema {
        state.push_str(&format!("cost_ema = \"{:016x}\"\n", j.to_bits()));
    }
    if let Some((best, step)) = l.probe.best {
        state.push_str(&format!(
            "[best_probe]\npower = \"{:016x}\"\ncost = \"{:016x}\"\nstep = {step}\n",
            best.power.to_bits(),
            best.cost.to_bits()
        ));
    }
    for (i, b) in l.buffers.iter().enumerate() {
        let buf = tmp.join(format!("buffer{i}.bin"));
        b.save(&buf).at(&buf)?;
    }
    std::fs::write(tmp.join("state.toml"), state).at(&tmp)?;
    // Replace the previous checkpoint only once the new one is complete.
    let _ = std::fs::remove_dir_all(dir);
    std::fs::rename(&tmp, dir).at(dir)
}

/// Restore what [`save`] wrote into `l` (whose learners and buffers have the run's shapes).
pub fn load(dir: &Path, l: &mut Learning) -> Result<()> {
    let state = dir.join("state.toml");
    let text = std::fs::read_to_string(&state).at(&state)?;
    let v: toml::Value = toml::from_str(&text).map_err(toml_at(&state))?;
    let int = |t: &toml::Value, k: &str| {
        t.get(k)
            .and_then(|x| x.as_integer())
            .ok_or_else(|| malformed(&state, format!("no {k}")))
    };
    let seed_vals = v
        .get("rng_seed")
        .and_then(|x| x.as_array())
        .ok_or_else(|| malformed(&state, "no rng_seed"))?;
    let mut seed = [0u8; 32];
    for (s, x) in seed.iter_mut().zip(seed_vals) {
        *s = x.as_integer().unwrap_or(0) as u8;
    }
    let mut rng = ChaCha8Rng::from_seed(seed);
    rng.set_stream(int(&v, "rng_stream")? as u64);
    let pos: u128 = v
        .get("rng_word_pos")
        .and_then(|x| x.as_str())
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| malformed(&state, "bad rng_word_pos"))?;
    rng.set_word_pos(pos);
    let section = |k: &str| {
        v.get(k).ok_or_else(|| {
            malformed(
                &state,
                format!("no [{k}] (a checkpoint of an older build: start the run again)"),
            )
        })
    };
    let c = section("counters")?;
    let counters = Counters {
        actor_steps: int(c, "actor_steps")?,
        critic_steps: int(c, "critic_steps")?,
        alpha_steps: int(c, "alpha_steps")?,
        updates: int(c, "updates")?,
    };
    let m = section("multiplier")?;
    let bits = |k: &str| -> Result<Option<f64>> {
        match m.get(k) {
            None => Ok(None),
            Some(x) => x
                .as_str()
                .and_then(|s| u64::from_str_radix(s, 16).ok())
                .map(|b| Some(f64::from_bits(b)))
                .ok_or_else(|| malformed(&state, format!("bad multiplier.{k}"))),
        }
    };
    let need = |k: &str| bits(k)?.ok_or_else(|| malformed(&state, format!("no multiplier.{k}")));
    l.multiplier.lambda = need("lambda")?;
    l.multiplier.integral = need("integral")?;
    l.multiplier.prev_cost = need("prev_cost")?;
    l.multiplier.cost_ema = bits("cost_ema")?;
    l.probe.best = match v.get("best_probe") {
        None => None,
        Some(b) => {
            let hex = |k: &str| {
                b.get(k)
                    .and_then(|x| x.as_str())
                    .and_then(|s| u64::from_str_radix(s, 16).ok())
                    .map(f64::from_bits)
                    .ok_or_else(|| malformed(&state, format!("bad best_probe.{k}")))
            };
            let score = crate::best_probe::ProbeScore {
                power: hex("power")?,
                cost: hex("cost")?,
            };
            Some((score, int(b, "step")? as usize))
        }
    };
    let saved = tch::Tensor::load_multi(dir.join("agents.ot"))?;
    l.agents.restore(&saved, counters)?;
    for (i, b) in l.buffers.iter_mut().enumerate() {
        b.load(&dir.join(format!("buffer{i}.bin")))?;
    }
    l.rng = rng;
    l.global_step = int(&v, "global_step")? as usize;
    l.vector_step = int(&v, "vector_step")? as usize;
    Ok(())
}
