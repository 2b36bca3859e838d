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
                let mut denom = v.sqrt();
                let _ = denom.g_add_scalar_(Self::EPS * c2_sqrt);
                let _ = denom.g_div_scalar_(scale);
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
