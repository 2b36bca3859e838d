//! Training checkpoints (`runs/<name>/checkpoint/`): every learner's tensors and Adam state,
//! the replay buffers (raw f32), the ChaCha8 state and the step counters; what a killed run
//! needs to continue bit for bit (`docs/trainer.md`).

use crate::error::{malformed, toml_at, IoAt, Result};
use crate::sac::{ReplayBuffer, Sac};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::Path;

/// Write the learners, buffers, RNG and counters to `dir` (via `dir.tmp`, renamed when
/// complete, so a kill never leaves half a checkpoint).
pub fn save(
    dir: &Path,
    learners: &[Sac],
    buffers: &[ReplayBuffer],
    rng: &ChaCha8Rng,
    global_step: usize,
    vector_step: usize,
) -> Result<()> {
    let tmp = dir.with_extension("tmp");
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).at(&tmp)?;
    let mut state = format!("global_step = {global_step}\nvector_step = {vector_step}\n");
    let seed: Vec<String> = rng.get_seed().iter().map(|b| b.to_string()).collect();
    state.push_str(&format!(
        "rng_seed = [{}]\nrng_stream = {}\nrng_word_pos = \"{}\"\n",
        seed.join(", "),
        rng.get_stream(),
        rng.get_word_pos()
    ));
    for (i, (l, b)) in learners.iter().zip(buffers).enumerate() {
        let named = l.state();
        tch::Tensor::save_multi(&named, tmp.join(format!("agent{i}.ot")))?;
        let buf = tmp.join(format!("buffer{i}.bin"));
        b.save(&buf).at(&buf)?;
        let c = l.counters();
        state.push_str(&format!(
            "counters_{i} = [{}, {}, {}, {}]\n",
            c[0], c[1], c[2], c[3]
        ));
    }
    std::fs::write(tmp.join("state.toml"), state).at(&tmp)?;
    // Replace the previous checkpoint only once the new one is complete.
    let _ = std::fs::remove_dir_all(dir);
    std::fs::rename(&tmp, dir).at(dir)
}

/// Restore what [`save`] wrote into `learners` and `buffers`; returns the RNG and the
/// (global, vector) step counters.
pub fn load(
    dir: &Path,
    learners: &mut [Sac],
    buffers: &mut [ReplayBuffer],
) -> Result<(ChaCha8Rng, usize, usize)> {
    let state = dir.join("state.toml");
    let text = std::fs::read_to_string(&state).at(&state)?;
    let v: toml::Value = toml::from_str(&text).map_err(toml_at(&state))?;
    let int = |k: &str| {
        v.get(k)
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
    rng.set_stream(int("rng_stream")? as u64);
    let pos: u128 = v
        .get("rng_word_pos")
        .and_then(|x| x.as_str())
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| malformed(&state, "bad rng_word_pos"))?;
    rng.set_word_pos(pos);
    for (i, (l, b)) in learners.iter_mut().zip(buffers.iter_mut()).enumerate() {
        let saved = tch::Tensor::load_multi(dir.join(format!("agent{i}.ot")))?;
        let c = v
            .get(&format!("counters_{i}"))
            .and_then(|x| x.as_array())
            .ok_or_else(|| malformed(&state, format!("no counters_{i}")))?;
        let c: Vec<i64> = c.iter().map(|x| x.as_integer().unwrap_or(0)).collect();
        l.restore(&saved, [c[0], c[1], c[2], c[3]])?;
        b.load(&dir.join(format!("buffer{i}.bin")))?;
    }
    Ok((
        rng,
        int("global_step")? as usize,
        int("vector_step")? as usize,
    ))
}
