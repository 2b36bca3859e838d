//! Adam with PyTorch's update rule, written out (rather than tch's optimiser) so that its
//! moments and step count can be checkpointed and a resumed run continues bit for bit.
//!
//! The parameters are the agents' stacked tensors (one per layer for all agents, see
//! `sac.rs`), so one step is a handful of in-place element-wise operations per layer, as in
//! PyTorch's single-tensor Adam: `m.lerp_(g, 1 - b1)`, `v.lerp_(g^2, 1 - b2)`, and
//! `p -= lr / c1 * m / (sqrt(v) / sqrt(c2) + eps)`, written as
//! `p += m / ((sqrt(v) + eps sqrt(c2)) / (-lr sqrt(c2) / c1))` (the same quantity, seven
//! passes over the tensors instead of nine).

use tch::Tensor;

/// Adam (PyTorch semantics: bias-corrected moments, eps outside the square root) over a
/// fixed, named list of parameter tensors.
pub struct Adam {
    names: Vec<String>,
    vars: Vec<Tensor>,
    m: Vec<Tensor>,
    v: Vec<Tensor>,
    pub(crate) t: i64,
    lr: f64,
}

impl Adam {
    const B1: f64 = 0.9;
    const B2: f64 = 0.999;
    const EPS: f64 = 1e-8;

    /// Adam over `params` (name, tensor with `requires_grad`), learning rate `lr`.
    pub(crate) fn new(params: Vec<(String, Tensor)>, lr: f64) -> Self {
        let m = params.iter().map(|(_, t)| t.zeros_like()).collect();
        let v = params.iter().map(|(_, t)| t.zeros_like()).collect();
        Adam {
            names: params.iter().map(|(n, _)| n.clone()).collect(),
            vars: params.into_iter().map(|(_, t)| t).collect(),
            m,
            v,
            t: 0,
            lr,
        }
    }

    fn zero_grad(&mut self) {
        for x in &mut self.vars {
            x.zero_grad();
        }
    }

    /// Zero the gradients, back-propagate `loss`, update.
    pub(crate) fn backward_step(&mut self, loss: &Tensor) {
        self.zero_grad();
        loss.backward();
        self.t += 1;
        let c1 = 1.0 - Self::B1.powi(self.t as i32);
        let c2_sqrt = (1.0 - Self::B2.powi(self.t as i32)).sqrt();
        let scale = -self.lr * c2_sqrt / c1;
        tch::no_grad(|| {
            for ((x, m), v) in self.vars.iter_mut().zip(&mut self.m).zip(&mut self.v) {
                let g = x.grad();
                if !g.defined() {
                    continue;
                }
                let _ = m.lerp_(&g, 1.0 - Self::B1);
                let _ = v.lerp_(&g.square(), 1.0 - Self::B2);
                let denom = denominator(v, Self::EPS * c2_sqrt, scale);
                let _ = x.addcdiv_(&*m, &denom);
            }
        });
    }

    /// The moments, named `adam_m.<param>` / `adam_v.<param>`.
    pub(crate) fn state(&self) -> Vec<(String, Tensor)> {
        let mut out = Vec::new();
        for (i, n) in self.names.iter().enumerate() {
            out.push((format!("adam_m.{n}"), self.m[i].shallow_clone()));
            out.push((format!("adam_v.{n}"), self.v[i].shallow_clone()));
        }
        out
    }
}

/// `(sqrt(v) + eps_c2) / scale`, with the square root taken of max(v, f32::MIN_POSITIVE):
/// MKL's sqrt takes a slow path for denormals (8x slower on them here, and Adam's v decays
/// into them where a gradient stays near 0), and the clamp changes no result: the square
/// root of anything below MIN_POSITIVE is below 1.1e-19, which vanishes in f32 when added to
/// eps sqrt(c2) >= 1e-8 sqrt(1 - 0.999) = 3.2e-10.
fn denominator(v: &Tensor, eps_c2: f64, scale: f64) -> Tensor {
    let mut denom = v.clamp_min(f32::MIN_POSITIVE as f64);
    let _ = denom.sqrt_();
    let _ = denom.g_add_scalar_(eps_c2);
    let _ = denom.g_div_scalar_(scale);
    denom
}

#[cfg(test)]
mod tests {
    use super::*;
    use tch::Kind;

    #[test]
    fn clamping_v_before_the_square_root_changes_no_denominator() {
        let mut values = vec![
            0.0f32,
            f32::MIN_POSITIVE,
            1e-45,
            1e-40,
            1e-39,
            1e-30,
            0.25,
            3.0,
        ];
        values.extend((0..2000).map(|i| f32::from_bits(i * 4096 + 1)));
        let v = Tensor::from_slice(&values);
        for t in [1, 2, 10, 1000, 1_000_000] {
            let c2_sqrt = (1.0f64 - Adam::B2.powi(t)).sqrt();
            let eps_c2 = Adam::EPS * c2_sqrt;
            let scale = -1e-3 * c2_sqrt / (1.0 - Adam::B1.powi(t));
            let plain = (v.sqrt() + eps_c2) / scale;
            let clamped = denominator(&v, eps_c2, scale);
            let bits = |x: &Tensor| -> Vec<u32> {
                let mut out = vec![0f32; values.len()];
                x.to_kind(Kind::Float).copy_data(&mut out, values.len());
                out.into_iter().map(f32::to_bits).collect()
            };
            assert_eq!(bits(&plain), bits(&clamped), "step {t}");
        }
    }
}
