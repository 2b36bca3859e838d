//! Adam with PyTorch's update rule, written out (rather than tch's optimiser) so that its
//! moments and step count can be checkpointed and a resumed run continues bit for bit.
//!
//! The parameters are the agents' stacked tensors (one per layer for all agents, see
//! `sac.rs`), and one step of one tensor is a single pass over its elements, in Rust on
//! the tensors' memory (`fused_step`): PyTorch's single-tensor Adam `m.lerp_(g, 1 - b1)`,
//! `v.lerp_(g^2, 1 - b2)`, `p -= lr / c1 * m / (sqrt(v) / sqrt(c2) + eps)`, written as
//! `p += m / ((sqrt(v) + eps sqrt(c2)) / (-lr sqrt(c2) / c1))` (the same quantity). With
//! libtorch's operators the same step took seven passes and MKL's square root, 16 % of an
//! update's time (`docs/trainer.md`, *Where the time goes*).

use crate::group_kernels::{data_mut, Read};
use crate::omp_team::{on_team, share, torch_threads, Pieces};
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

    /// Back-propagate `loss` to the parameters and update them (the tests' reference; the
    /// update takes its gradients by hand). The gradients come back
    /// as fresh tensors (`torch.autograd.grad`), not accumulated into `.grad`: no pass to
    /// zero them and none to add into them.
    #[cfg(test)]
    pub(crate) fn backward_step(&mut self, loss: &Tensor) {
        let grads = Tensor::run_backward(&[loss], &self.vars, false, false);
        self.step(grads);
    }

    /// One step with the gradients `grads`, one per parameter in the order given to
    /// [`Adam::new`] (an undefined tensor leaves its parameter as it is).
    pub(crate) fn step(&mut self, grads: Vec<Tensor>) {
        self.step_averaging(grads, &mut [], 0.0);
    }

    /// [`Adam::step`], and with `targets` non-empty (one per parameter, same shapes) each
    /// target moved toward its parameter's new value in the same pass, `target <- target +
    /// tau (param - target)` (the Polyak average of SAC's target critics: the same values
    /// as a pass of its own after the step, without reading the parameters again).
    pub(crate) fn step_averaging(&mut self, grads: Vec<Tensor>, targets: &mut [Tensor], tau: f64) {
        assert_eq!(grads.len(), self.vars.len(), "one gradient per parameter");
        assert!(
            targets.is_empty() || targets.len() == self.vars.len(),
            "one target per parameter"
        );
        self.t += 1;
        let c1 = 1.0 - Self::B1.powi(self.t as i32);
        let c2_sqrt = (1.0 - Self::B2.powi(self.t as i32)).sqrt();
        let k = Coefficients {
            one_minus_b1: (1.0 - Self::B1) as f32,
            one_minus_b2: (1.0 - Self::B2) as f32,
            eps_c2: (Self::EPS * c2_sqrt) as f32,
            scale: (-self.lr * c2_sqrt / c1) as f32,
        };
        let tau = tau as f32;
        // Contiguous f32, and kept alive while the slices below read them; `None` for a
        // parameter the loss does not reach.
        let grads: Vec<Option<Read>> = grads
            .iter()
            .map(|g| g.defined().then(|| Read::new(g)))
            .collect();
        let mut targets: Vec<Option<&mut Tensor>> = if targets.is_empty() {
            self.vars.iter().map(|_| None).collect()
        } else {
            targets.iter_mut().map(Some).collect()
        };
        let mut work = Vec::with_capacity(self.vars.len());
        for ((((x, m), v), g), target) in self
            .vars
            .iter_mut()
            .zip(&mut self.m)
            .zip(&mut self.v)
            .zip(&grads)
            .zip(&mut targets)
        {
            // A parameter without a gradient would keep its target unaveraged: SAC's critics
            // all have one.
            assert!(
                g.is_some() || target.is_none(),
                "a target needs its gradient"
            );
            let Some(g) = g else { continue };
            // SAFETY: `x`, `m`, `v` (and the target) are distinct contiguous f32 CPU tensors
            // of one shape (the moments were made with `zeros_like`, the target is the
            // parameter's twin), and nothing else touches their data while the slices live.
            let (x, m, v) = unsafe { (data_mut(x), data_mut(m), data_mut(v)) };
            let target = target.as_mut().map(|t| {
                assert_eq!(t.numel(), x.len(), "a target of its parameter's shape");
                // SAFETY: as above.
                Pieces::new(unsafe { data_mut(t) })
            });
            work.push((
                Pieces::new(x),
                g.data(),
                Pieces::new(m),
                Pieces::new(v),
                target,
            ));
        }
        // Every tensor's elements shared out over libtorch's threads (element-wise: the bits
        // do not depend on the split).
        on_team(torch_threads(), &|t, n| {
            for (x, g, m, v, target) in &work {
                let r = share(g.len(), t, n);
                // SAFETY: each thread updates its own share of each tensor.
                let (x, m, v) =
                    unsafe { (x.range(r.clone()), m.range(r.clone()), v.range(r.clone())) };
                fused_step(x, &g[r.clone()], m, v, &k);
                if let Some(target) = target {
                    // SAFETY: as above; `x` is this thread's share, just stepped (in L1).
                    polyak_toward(unsafe { target.range(r) }, x, tau);
                }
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

/// The step's scalars, in f32 as the element-wise pass uses them.
struct Coefficients {
    one_minus_b1: f32,
    one_minus_b2: f32,
    /// eps sqrt(1 - b2^t).
    eps_c2: f32,
    /// -lr sqrt(1 - b2^t) / (1 - b1^t).
    scale: f32,
}

crate::group_kernels::kernel! {
    /// One Adam step of one parameter tensor, every element in a single pass (libtorch's
    /// operators would take seven passes over the tensors: two `lerp`s, a square, the clamp,
    /// the square root, two scalar operations and `addcdiv`):
    /// `m <- m + (1 - b1)(g - m)`, `v <- v + (1 - b2)(g^2 - v)`,
    /// `x <- x + m / ((sqrt(v) + eps sqrt(c2)) / scale)`. Element-wise, so the result does not
    /// depend on how the elements are split; plain f32 operations in this order, no fused
    /// multiply-add, so the bits are the same wherever the build runs.
    fn fused_step(
        x: &mut [f32],
        g: &[f32],
        m: &mut [f32],
        v: &mut [f32],
        k: &Coefficients,
    ) {
        for (((x, &g), m), v) in x.iter_mut().zip(g).zip(m.iter_mut()).zip(v.iter_mut()) {
            *m = flushed(*m + k.one_minus_b1 * (g - *m));
            *v = flushed(*v + k.one_minus_b2 * (g * g - *v));
            *x += *m / (denominator(*v, k.eps_c2) / k.scale);
        }
    }
}

crate::group_kernels::kernel! {
    /// `t <- t + tau (s - t)`, element by element (the target critics' Polyak average,
    /// `group_kernels::polyak`'s arithmetic).
    fn polyak_toward(t: &mut [f32], s: &[f32], tau: f32) {
        for (t, &s) in t.iter_mut().zip(s) {
            *t += tau * (s - *t);
        }
    }
}

/// `x`, or 0 where `x` is subnormal (below `f32::MIN_POSITIVE` in size). Why: where a
/// gradient is 0 (a ReLU unit that no sample of the batch activates, which is a third of
/// the critics' second layer late in a paper run) the moments decay toward 0 and, in f32,
/// stop short of it: `m + 0.1 (0 - m)` rounds back to `m` once `m` is a few units of the
/// last subnormal place, so `m` stays subnormal for good, and every operation on a
/// subnormal takes a microcode assist on x86. Measured in a paper run at 95,000 steps:
/// Adam's pass 8.9 % of the wall time, 40 % of the products' (`docs/trainer.md`). The value
/// flushed is below 1.2e-38; the parameter step it gives is at most that over eps sqrt(c2)
/// times lr, which vanishes against any parameter above 1e-30, so the parameters keep
/// their bits and only the moments' stuck residues become 0.
#[inline(always)]
fn flushed(x: f32) -> f32 {
    if x.abs() < f32::MIN_POSITIVE {
        0.0
    } else {
        x
    }
}

/// `sqrt(v) + eps_c2`, with the square root taken of max(v, f32::MIN_POSITIVE): square
/// roots of denormals take a slow path on x86 (8x slower on them in MKL here, and Adam's v
/// decays into them where a gradient stays near 0), and the clamp changes no result: the
/// square root of anything below MIN_POSITIVE is below 1.1e-19, which vanishes in f32 when
/// added to eps sqrt(c2) >= 1e-8 sqrt(1 - 0.999) = 3.2e-10. A NaN stays a NaN.
#[inline(always)]
fn denominator(v: f32, eps_c2: f32) -> f32 {
    let v = if v < f32::MIN_POSITIVE {
        f32::MIN_POSITIVE
    } else {
        v
    };
    v.sqrt() + eps_c2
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
        for t in [1, 2, 10, 1000, 1_000_000] {
            let eps_c2 = (Adam::EPS * (1.0f64 - Adam::B2.powi(t)).sqrt()) as f32;
            for &v in &values {
                let plain = v.sqrt() + eps_c2;
                assert_eq!(
                    plain.to_bits(),
                    denominator(v, eps_c2).to_bits(),
                    "v {v:e}, step {t}"
                );
            }
        }
        assert!(denominator(f32::NAN, 1e-9).is_nan());
    }

    /// A gradient that stops (a ReLU unit no sample activates): written out without the
    /// flush, the first moment sticks a few units above 0 in the last subnormal place, with
    /// it the moment reaches 0, and the parameters keep the bits of the unflushed
    /// arithmetic all the way.
    #[test]
    fn moments_stuck_in_subnormals_become_zero_and_the_parameters_keep_their_bits() {
        let mut x = [0.02f32, -1.5, 3e-3, 0.7];
        let mut m = [1e-3f32, -2e-4, 5e-6, 0.0];
        let mut v = [1e-6f32, 4e-8, 1e-10, 0.0];
        let (mut xr, mut mr, mut vr) = (x, m, v);
        let g = [0.0f32; 4];
        for t in 1..=3000 {
            let c1 = 1.0 - Adam::B1.powi(t);
            let c2_sqrt = (1.0 - Adam::B2.powi(t)).sqrt();
            let k = Coefficients {
                one_minus_b1: (1.0 - Adam::B1) as f32,
                one_minus_b2: (1.0 - Adam::B2) as f32,
                eps_c2: (Adam::EPS * c2_sqrt) as f32,
                scale: (-3e-4 * c2_sqrt / c1) as f32,
            };
            fused_step(&mut x, &g, &mut m, &mut v, &k);
            for i in 0..4 {
                mr[i] += k.one_minus_b1 * (g[i] - mr[i]);
                vr[i] += k.one_minus_b2 * (g[i] * g[i] - vr[i]);
                xr[i] += mr[i] / (denominator(vr[i], k.eps_c2) / k.scale);
            }
        }
        assert!(mr[..3].iter().all(|m| m.is_subnormal()), "{mr:?}");
        assert_eq!(m, [0.0; 4]);
        assert_eq!(x.map(f32::to_bits), xr.map(f32::to_bits));
        assert!(v.iter().all(|v| *v == 0.0 || v.is_normal()), "{v:?}");
        // A NaN moment stays NaN (a diverged run is not hidden).
        let mut m = [f32::NAN];
        let k = Coefficients {
            one_minus_b1: 0.1,
            one_minus_b2: 0.001,
            eps_c2: 1e-9,
            scale: -1e-3,
        };
        fused_step(&mut [0.0], &[0.0], &mut m, &mut [0.0], &k);
        assert!(m[0].is_nan());
    }

    /// The fused pass against PyTorch's single-tensor Adam written with libtorch's
    /// operators (`torch.optim.Adam`'s `_single_tensor_adam`, no weight decay, no amsgrad):
    /// the same parameters after 50 steps to within f32 rounding.
    #[test]
    fn the_fused_step_is_pytorchs_adam() {
        tch::manual_seed(7);
        let (lr, shape) = (3e-4, [3i64, 17, 5]);
        let x0 = Tensor::randn(shape, (Kind::Float, tch::Device::Cpu));
        let target = Tensor::randn(shape, (Kind::Float, tch::Device::Cpu));
        let x = x0.copy().set_requires_grad(true);
        let mut opt = Adam::new(vec![("x".into(), x.shallow_clone())], lr);
        let reference = x0.copy().set_requires_grad(true);
        let (m, v) = (reference.zeros_like(), reference.zeros_like());
        for t in 1..=50 {
            // A loss whose gradients span several decades (and reach 0 for some elements).
            let loss = |p: &Tensor| ((p - &target).pow_tensor_scalar(4) * 1e-3).sum(Kind::Float);
            opt.backward_step(&loss(&x));
            let mut r = reference.shallow_clone();
            r.zero_grad();
            loss(&reference).backward();
            tch::no_grad(|| {
                let g = reference.grad();
                let _ = m.shallow_clone().lerp_(&g, 1.0 - Adam::B1);
                let _ = v.shallow_clone().lerp_(&g.square(), 1.0 - Adam::B2);
                let c1 = 1.0 - Adam::B1.powi(t);
                let c2 = 1.0 - Adam::B2.powi(t);
                let denom = v.sqrt() / c2.sqrt() + Adam::EPS;
                let _ = r.addcdiv_(&(&m * (-lr / c1)), &denom);
            });
        }
        let err = (&x - &reference).abs().max().double_value(&[]);
        let size = reference.abs().max().double_value(&[]);
        assert!(
            err <= 1e-6 * size,
            "largest difference {err:e} at size {size}"
        );
        assert!(
            (&x - &x0).abs().max().double_value(&[]) > 1e-3,
            "the parameters moved"
        );
    }
}
