//! Adam with PyTorch's update rule, written out (rather than tch's optimiser) so that its
//! moments and step count can be checkpointed and a resumed run continues bit for bit.

use tch::{nn, Tensor};

/// Adam (PyTorch semantics: bias-corrected moments, eps outside the square root) over a
/// fixed, name-sorted list of variables. Written here rather than tch's optimiser so that its
/// state can be checkpointed and a resumed run continues bit for bit.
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

    pub(crate) fn new(vs: &nn::VarStore, prefix: &str, lr: f64) -> Self {
        let mut named: Vec<(String, Tensor)> = vs.variables().into_iter().collect();
        named.sort_by(|a, b| a.0.cmp(&b.0));
        let m = named.iter().map(|(_, t)| t.zeros_like()).collect();
        let v = named.iter().map(|(_, t)| t.zeros_like()).collect();
        Adam {
            names: named.iter().map(|(n, _)| format!("{prefix}.{n}")).collect(),
            vars: named.into_iter().map(|(_, t)| t).collect(),
            m,
            v,
            t: 0,
            lr,
        }
    }

    pub(crate) fn zero_grad(&mut self) {
        for x in &mut self.vars {
            x.zero_grad();
        }
    }

    /// Zero the gradients, back-propagate `loss`, update.
    pub(crate) fn backward_step(&mut self, loss: &Tensor) {
        self.zero_grad();
        loss.backward();
        self.t += 1;
        let (c1, c2) = (
            1.0 - Self::B1.powi(self.t as i32),
            1.0 - Self::B2.powi(self.t as i32),
        );
        tch::no_grad(|| {
            for ((x, m), v) in self.vars.iter_mut().zip(&mut self.m).zip(&mut self.v) {
                let g = x.grad();
                if !g.defined() {
                    continue;
                }
                let new_m = &*m * Self::B1 + &g * (1.0 - Self::B1);
                let new_v = &*v * Self::B2 + g.square() * (1.0 - Self::B2);
                m.copy_(&new_m);
                v.copy_(&new_v);
                let upd = (&new_m / c1) / ((&new_v / c2).sqrt() + Self::EPS) * self.lr;
                let nx = &*x - upd;
                x.copy_(&nx);
            }
        });
    }

    pub(crate) fn state(&self) -> Vec<(String, Tensor)> {
        let mut out = Vec::new();
        for (i, n) in self.names.iter().enumerate() {
            out.push((format!("adam_m.{n}"), self.m[i].shallow_clone()));
            out.push((format!("adam_v.{n}"), self.v[i].shallow_clone()));
        }
        out
    }
}
