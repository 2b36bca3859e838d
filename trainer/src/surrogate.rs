//! `trainer surrogate fit`: the paper's three-layer DEL surrogate, fitted with tch on the load
//! cases of `sim loads-dataset`, exported in the dense-layer blob format so `sim` evaluates it
//! in pure Rust.
//!
//! Inputs (`sim::loads::surrogate::FEATURE_NAMES`, the first 9, 11 or 13): 10-minute sector
//! means of wind speed (left, right, top, bottom), sector TIs, yaw offset (the paper's nine),
//! the farm's ambient wind speed and TI (with `ambient`, the default), and with
//! `sector_asymmetry` the window's spread of the left-right and top-bottom sector
//! differences. Output: blade-root flapwise DEL, kNm. Inputs and target are standardised for
//! training; the standardisation is folded into the first and last layer before export, so
//! the file maps raw inputs to kNm.

use crate::error::{malformed, Error, IoAt, Result};
use std::path::Path;
use tch::nn::{self, Module, OptimizerConfig};
use tch::{Device, Kind, Tensor};
use wakesteer_export::{
    build_blob, paper_header, Activation, ActorSpec, LayerSpec, PolicySpec, Provenance,
};
use wakesteer_sim::loads::surrogate::{
    feature_column_index, AMBIENT_INPUTS, FEATURE_NAMES, PAPER_INPUTS, SURROGATE_INPUTS,
};

/// Fit settings.
#[derive(Clone, Debug)]
pub struct FitConfig {
    /// Hidden width of the two hidden layers.
    pub hidden: i64,
    /// Full-batch Adam epochs.
    pub epochs: usize,
    /// Learning rate.
    pub lr: f64,
    /// Fraction of the turbulence boxes held out (every row of a held-out box is held out,
    /// so the held-out error is on turbulence the network never saw).
    pub holdout: f64,
    /// Seed (split and initialisation).
    pub seed: u64,
    /// Weight each row's squared error by (mean DEL / its DEL)^2, so the fit minimises the
    /// relative error: the reward uses DEL ratios, and a free rotor at 5 m/s matters as much
    /// as a waked one at 15 m/s.
    pub relative_loss: bool,
    /// Adam weight decay (L2 on all parameters).
    pub weight_decay: f64,
    /// Loss weight of rows from the paper's layout (`paper_layout` column), relative to 1
    /// for the other farm rows: the reward is computed there.
    pub paper_weight: f64,
    /// Also feed the farm's ambient wind speed and TI (an 11-input file, the default and
    /// the shipped one); off, the paper's nine inputs (`docs/loads.md` compares them).
    pub ambient: bool,
    /// Also feed the two sector-asymmetry spreads after the ambient inputs (a 13-input
    /// file; needs `ambient`).
    pub sector_asymmetry: bool,
    /// Networks in the ensemble (same data, initialisation seeds `seed..seed + ensemble`);
    /// the estimate is their mean, which averages out much of one fit's variance.
    pub ensemble: usize,
}

impl FitConfig {
    /// Inputs the network reads: the first this many features.
    pub fn n_inputs(&self) -> usize {
        match (self.ambient, self.sector_asymmetry) {
            (_, true) => SURROGATE_INPUTS,
            (true, false) => AMBIENT_INPUTS,
            (false, false) => PAPER_INPUTS,
        }
    }
}

impl Default for FitConfig {
    fn default() -> Self {
        FitConfig {
            hidden: 64,
            epochs: 3000,
            lr: 2e-3,
            holdout: 0.2,
            seed: 1,
            relative_loss: false,
            weight_decay: 0.0,
            paper_weight: 4.0,
            ambient: true,
            sector_asymmetry: false,
            ensemble: 1,
        }
    }
}

/// Held-out quality.
#[derive(Clone, Debug)]
pub struct FitReport {
    /// Training cases.
    pub n_train: usize,
    /// Held-out cases.
    pub n_holdout: usize,
    /// R^2 on the held-out cases.
    pub r2_holdout: f64,
    /// R^2 on the training cases.
    pub r2_train: f64,
    /// Per group ("free", "single-waked", "double-waked", "triple-waked+", or "free" /
    /// "waked" for data without an `upstream` column): (rows, R^2, mean absolute relative
    /// error).
    pub by_group: Vec<(String, usize, f64, f64)>,
    /// Mean absolute relative error on the held-out cases.
    pub mare_holdout: f64,
    /// Held-out box indices.
    pub holdout_boxes: Vec<i64>,
}

struct Data {
    x: Vec<[f32; SURROGATE_INPUTS]>,
    y: Vec<f32>,
    /// Group name per row.
    group: Vec<&'static str>,
    /// Turbulence box per row.
    box_id: Vec<i64>,
    /// Row from the paper's layout.
    paper: Vec<bool>,
    rows: Vec<String>,
}

const GROUPS: [&str; 4] = ["free", "single-waked", "double-waked", "triple-waked+"];

fn read_csv(path: &Path, n_inputs: usize) -> Result<(String, Data)> {
    let text = std::fs::read_to_string(path).at(path)?;
    let mut lines = text.lines();
    let header = lines
        .next()
        .ok_or_else(|| malformed(path, "empty file"))?
        .to_string();
    let cols: Vec<&str> = header.split(',').collect();
    let idx = |name: &str| {
        cols.iter()
            .position(|c| *c == name)
            .ok_or_else(|| malformed(path, format!("no column {name}")))
    };
    let fi: Vec<usize> = FEATURE_NAMES[..n_inputs]
        .iter()
        .map(|f| {
            feature_column_index(&cols, f).ok_or_else(|| malformed(path, format!("no column {f}")))
        })
        .collect::<Result<_, _>>()?;
    let (di, wi, bi) = (idx("del_knm")?, idx("waked")?, idx("box")?);
    let ui = idx("upstream").ok();
    let pi = idx("paper_layout").ok();
    let mut d = Data {
        x: vec![],
        y: vec![],
        group: vec![],
        box_id: vec![],
        paper: vec![],
        rows: vec![],
    };
    for (n, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let v: Vec<&str> = line.split(',').collect();
        let num = |i: usize| {
            v.get(i).and_then(|s| s.parse::<f32>().ok()).ok_or_else(|| {
                malformed(
                    path,
                    format!("line {}: bad value in column {}", n + 2, cols[i]),
                )
            })
        };
        let mut x = [0.0f32; SURROGATE_INPUTS];
        for (k, &i) in fi.iter().enumerate() {
            x[k] = num(i)?;
        }
        d.x.push(x);
        d.y.push(num(di)?);
        d.group.push(match ui {
            Some(u) => GROUPS[(num(u)? as usize).min(3)],
            None if num(wi)? > 0.5 => "waked",
            None => "free",
        });
        d.box_id.push(num(bi)? as i64);
        d.paper.push(match pi {
            Some(p) => num(p)? > 0.5,
            None => false,
        });
        d.rows.push(line.to_string());
    }
    if d.x.len() < 10 {
        return Err(malformed(
            path,
            format!("{} cases, need at least 10", d.x.len()),
        ));
    }
    Ok((header, d))
}

fn r2(pred: &[f64], y: &[f64]) -> f64 {
    let m = y.iter().sum::<f64>() / y.len() as f64;
    let ss_res: f64 = pred.iter().zip(y).map(|(p, t)| (p - t).powi(2)).sum();
    let ss_tot: f64 = y.iter().map(|t| (t - m).powi(2)).sum();
    1.0 - ss_res / ss_tot
}

fn mare(pred: &[f64], y: &[f64]) -> f64 {
    pred.iter()
        .zip(y)
        .map(|(p, t)| ((p - t) / t).abs())
        .sum::<f64>()
        / y.len() as f64
}

fn to_vec(t: &Tensor) -> Vec<f32> {
    let t = t.to_kind(Kind::Float).contiguous().view([-1]);
    let n = t.size()[0] as usize;
    let mut v = vec![0.0f32; n];
    t.copy_data(&mut v, n);
    v
}

/// Fit, report, and write the blob to `out` and the held-out cases with predictions to
/// `holdout_out`.
pub fn fit(
    data: &Path,
    out: &Path,
    holdout_out: Option<&Path>,
    cfg: &FitConfig,
) -> Result<FitReport> {
    if cfg.sector_asymmetry && !cfg.ambient {
        return Err(Error::Fit(
            "the sector-asymmetry inputs come after the ambient ones: fit with ambient inputs"
                .into(),
        ));
    }
    let ni = cfg.n_inputs();
    let (header, d) = read_csv(data, ni)?;
    tch::set_num_threads(1);
    tch::manual_seed(cfg.seed as i64);
    // Deterministic split by turbulence box: a held-out box's rows are all held out.
    let mut boxes: Vec<i64> = d.box_id.clone();
    boxes.sort_unstable();
    boxes.dedup();
    if boxes.len() < 2 {
        return Err(Error::Fit(format!(
            "{}: all rows come from one turbulence box; the held-out split needs at least two",
            data.display()
        )));
    }
    {
        use rand::seq::SliceRandom;
        use rand::SeedableRng;
        boxes.shuffle(&mut rand_chacha::ChaCha8Rng::seed_from_u64(cfg.seed));
    }
    let n_hold_boxes =
        ((boxes.len() as f64 * cfg.holdout).round() as usize).clamp(1, boxes.len() - 1);
    let mut holdout_boxes = boxes[..n_hold_boxes].to_vec();
    holdout_boxes.sort_unstable();
    let hold: Vec<usize> = (0..d.x.len())
        .filter(|&i| holdout_boxes.contains(&d.box_id[i]))
        .collect();
    let train: Vec<usize> = (0..d.x.len())
        .filter(|&i| !holdout_boxes.contains(&d.box_id[i]))
        .collect();
    let (hold, train) = (&hold[..], &train[..]);
    let mut mean = [0.0f64; SURROGATE_INPUTS];
    let mut std = [0.0f64; SURROGATE_INPUTS];
    for &i in train {
        for (m, &x) in mean.iter_mut().zip(&d.x[i][..ni]) {
            *m += x as f64 / train.len() as f64;
        }
    }
    for &i in train {
        for ((s, &m), &x) in std.iter_mut().zip(&mean).zip(&d.x[i][..ni]) {
            *s += (x as f64 - m).powi(2) / train.len() as f64;
        }
    }
    std.iter_mut().for_each(|s| *s = s.sqrt().max(1e-6));
    let y_mean = train.iter().map(|&i| d.y[i] as f64).sum::<f64>() / train.len() as f64;
    let y_std = (train
        .iter()
        .map(|&i| (d.y[i] as f64 - y_mean).powi(2))
        .sum::<f64>()
        / train.len() as f64)
        .sqrt()
        .max(1e-6);
    let xs = &d.x;
    let tensor_x = |idx: &[usize]| {
        let mut flat = Vec::with_capacity(idx.len() * ni);
        for &i in idx {
            for k in 0..ni {
                flat.push(((xs[i][k] as f64 - mean[k]) / std[k]) as f32);
            }
        }
        Tensor::from_slice(&flat).view([idx.len() as i64, ni as i64])
    };
    let xt = tensor_x(train);
    let yt = Tensor::from_slice(
        &train
            .iter()
            .map(|&i| ((d.y[i] as f64 - y_mean) / y_std) as f32)
            .collect::<Vec<_>>(),
    )
    .view([-1, 1]);
    let wt = Tensor::from_slice(
        &train
            .iter()
            .map(|&i| {
                let rel = if cfg.relative_loss {
                    (y_mean / (d.y[i] as f64).max(1.0)).powi(2)
                } else {
                    1.0
                };
                let w = if d.paper[i] { cfg.paper_weight } else { 1.0 };
                (rel * w) as f32
            })
            .collect::<Vec<_>>(),
    )
    .view([-1, 1]);

    // Train the members (same data and split, initialisation seeds seed, seed + 1, ...); each
    // is exported with its standardisation folded in, and the file's estimate is their mean.
    let n_members = cfg.ensemble.max(1);
    let mut actors = Vec::with_capacity(n_members);
    let (mut ph, mut ptr) = (vec![0.0; hold.len()], vec![0.0; train.len()]);
    let mut group_pred: Vec<(String, Vec<usize>, Vec<f64>)> = GROUPS
        .iter()
        .chain(&["waked"])
        .map(|name| {
            let sel: Vec<usize> = hold
                .iter()
                .copied()
                .filter(|&i| d.group[i] == *name)
                .collect();
            (name.to_string(), sel.clone(), vec![0.0; sel.len()])
        })
        .collect();
    for member in 0..n_members {
        tch::manual_seed(cfg.seed as i64 + member as i64);
        let vs = nn::VarStore::new(Device::Cpu);
        let root = vs.root();
        let l1 = nn::linear(&root / "l1", ni as i64, cfg.hidden, Default::default());
        let l2 = nn::linear(&root / "l2", cfg.hidden, cfg.hidden, Default::default());
        let l3 = nn::linear(&root / "l3", cfg.hidden, 1, Default::default());
        let net = |x: &Tensor| l3.forward(&l2.forward(&l1.forward(x).relu()).relu());
        let mut opt = nn::Adam {
            wd: cfg.weight_decay,
            ..Default::default()
        }
        .build(&vs, cfg.lr)?;
        let pb = wakesteer_plot::progress::bar(cfg.epochs as u64, "fit epochs");
        for epoch in 0..cfg.epochs {
            let loss = ((net(&xt) - &yt).square() * &wt).mean(Kind::Float);
            opt.backward_step(&loss);
            if epoch % 100 == 0 {
                pb.set_message(format!(
                    "member {}/{n_members} loss {:.4}",
                    member + 1,
                    loss.double_value(&[])
                ));
            }
            pb.inc(1);
        }
        pb.finish_and_clear();

        let predict = |idx: &[usize]| -> Vec<f64> {
            let p = tch::no_grad(|| net(&tensor_x(idx)));
            to_vec(&p)
                .iter()
                .map(|&v| v as f64 * y_std + y_mean)
                .collect()
        };
        let k = n_members as f64;
        for (acc, p) in ph.iter_mut().zip(predict(hold)) {
            *acc += p / k;
        }
        for (acc, p) in ptr.iter_mut().zip(predict(train)) {
            *acc += p / k;
        }
        for (_, sel, acc) in group_pred.iter_mut() {
            if sel.len() >= 2 {
                for (a, p) in acc.iter_mut().zip(predict(sel)) {
                    *a += p / k;
                }
            }
        }

        // Fold the standardisation into the first and last layers.
        let (w1, b1) = (
            to_vec(&l1.ws),
            to_vec(
                l1.bs
                    .as_ref()
                    .ok_or_else(|| Error::MissingTensor("bias".into()))?,
            ),
        );
        let h = cfg.hidden as usize;
        let mut w1f = vec![0.0f32; h * ni];
        let mut b1f = vec![0.0f32; h];
        for o in 0..h {
            let mut b = b1[o] as f64;
            for k in 0..ni {
                let w = w1[o * ni + k] as f64 / std[k];
                w1f[o * ni + k] = w as f32;
                b -= w * mean[k];
            }
            b1f[o] = b as f32;
        }
        let (w3, b3) = (
            to_vec(&l3.ws),
            to_vec(
                l3.bs
                    .as_ref()
                    .ok_or_else(|| Error::MissingTensor("bias".into()))?,
            ),
        );
        let w3f: Vec<f32> = w3.iter().map(|&w| (w as f64 * y_std) as f32).collect();
        let b3f = vec![(b3[0] as f64 * y_std + y_mean) as f32];
        actors.push(ActorSpec {
            turbine: member as u8,
            layers: vec![
                LayerSpec {
                    inputs: ni,
                    outputs: h,
                    activation: Activation::Relu,
                    weights: w1f,
                    bias: b1f,
                },
                LayerSpec {
                    inputs: h,
                    outputs: h,
                    activation: Activation::Relu,
                    weights: to_vec(&l2.ws),
                    bias: to_vec(
                        l2.bs
                            .as_ref()
                            .ok_or_else(|| Error::MissingTensor("bias".into()))?,
                    ),
                },
                LayerSpec {
                    inputs: h,
                    outputs: 1,
                    activation: Activation::Identity,
                    weights: w3f,
                    bias: b3f,
                },
            ],
        });
    }
    let truth = |idx: &[usize]| idx.iter().map(|&i| d.y[i] as f64).collect::<Vec<_>>();
    let (th, ttr) = (truth(hold), truth(train));
    let by_group = group_pred
        .iter()
        .filter(|(_, sel, _)| sel.len() >= 2)
        .map(|(name, sel, p)| {
            let t = truth(sel);
            (name.clone(), sel.len(), r2(p, &t), mare(p, &t))
        })
        .collect();
    let provenance = Provenance {
        source: wakesteer_export::Source::SurrogateFit,
        config_hash: wakesteer_export::fnv1a64(format!("{cfg:?}").as_bytes()),
        seed: cfg.seed,
        train_steps: cfg.epochs as u64,
        delta_max_pct: None,
    };
    let mut header_blob = paper_header(n_members as u8, 1, provenance);
    header_blob.input_dim = ni as u8;
    header_blob.kind = wakesteer_export::BlobKind::DelSurrogate;
    let spec = PolicySpec {
        header: header_blob,
        actors,
    };
    let blob = build_blob(&spec)?;
    std::fs::write(out, &blob).at(out)?;

    // The exported file, evaluated by sim in pure Rust, must reproduce tch.
    let sur = wakesteer_sim::loads::surrogate::DelSurrogate::open(out)?;
    let mut worst = 0.0f64;
    let mut rows = format!("{header},pred_knm\n");
    for (j, &i) in hold.iter().enumerate() {
        let p = sur.predict(&d.x[i]);
        worst = worst.max((p - ph[j]).abs() / ph[j].abs().max(1.0));
        rows.push_str(&format!("{},{p:.3}\n", d.rows[i]));
    }
    if worst > 1e-3 {
        return Err(Error::Fit(format!(
            "exported surrogate disagrees with tch by {worst:.2e} (relative)"
        )));
    }
    if let Some(p) = holdout_out {
        std::fs::write(p, rows).at(p)?;
    }
    Ok(FitReport {
        n_train: train.len(),
        n_holdout: hold.len(),
        r2_holdout: r2(&ph, &th),
        r2_train: r2(&ptr, &ttr),
        by_group,
        mare_holdout: mare(&ph, &th),
        holdout_boxes,
    })
}
