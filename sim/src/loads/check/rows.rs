//! The check recomputed from recorded rows with another surrogate, without simulating.

use super::*;

/// The check recomputed from recorded rows ([`CheckReport::recorded_rows`]) with `surrogate`:
/// per condition (ws, ti), the mean and worst |Delta surrogate - Delta rainflow| over the
/// settings (pp) and the worst per-turbine mean DEL error (%), from the rows' steps only.
/// Also returns the largest relative difference between `surrogate` and the recorded
/// surrogate column (0 when the rows were made with this file). Lets `trainer surrogate fit`
/// score a new network where the reward uses it without simulating, and the shipped file's
/// test check it against the recorded subset of the table.
pub fn agreement_from_rows(
    text: &str,
    surrogate: &DelSurrogate,
) -> Result<(Vec<ConditionStats>, f64), RowsError> {
    let (stats, _, worst) = agreement_detail_from_rows(text, surrogate)?;
    Ok((stats, worst))
}

/// A recorded rows file (`--rows-out`) that cannot be read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RowsError {
    /// No header line.
    #[error("empty rows file")]
    Empty,
    /// A column the surrogate or the check needs is not in the header.
    #[error("rows file: no column {0}")]
    MissingColumn(String),
    /// A field is missing or not a number.
    #[error("rows file: line {line}: bad column {column}")]
    BadValue {
        /// 1-based line number.
        line: usize,
        /// The column's name.
        column: String,
    },
}

/// One setting's line of [`agreement_detail_from_rows`]: (condition, setting index or -1 for
/// the baseline, Delta rainflow, Delta surrogate, per-turbine mean DEL rainflow, surrogate).
pub type RowsDetail = ((f64, f64), i64, f64, f64, Vec<f64>, Vec<f64>);

/// [`agreement_from_rows`] with the per-setting lines.
pub fn agreement_detail_from_rows(
    text: &str,
    surrogate: &DelSurrogate,
) -> Result<(Vec<ConditionStats>, Vec<RowsDetail>, f64), RowsError> {
    let mut detail = Vec::new();
    use std::collections::BTreeMap;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().ok_or(RowsError::Empty)?.split(',').collect();
    let col = |n: &str| {
        header
            .iter()
            .position(|c| *c == n)
            .ok_or_else(|| RowsError::MissingColumn(n.to_string()))
    };
    let (cw, ct, cb, cs, ctt, ctu) = (
        col("ws_ms")?,
        col("ti")?,
        col("box")?,
        col("setting")?,
        col("t_s")?,
        col("turbine")?,
    );
    let fcols: Vec<usize> = crate::loads::surrogate::FEATURE_NAMES[..surrogate.input_dim()]
        .iter()
        .map(|f| {
            crate::loads::surrogate::feature_column_index(&header, f)
                .ok_or_else(|| RowsError::MissingColumn(f.to_string()))
        })
        .collect::<Result<_, _>>()?;
    let (cps, crf) = (col("del_surrogate")?, col("del_rainflow")?);
    // (ws, ti) bits -> (box, setting, t) -> per turbine (turbine, surrogate, rainflow)
    type Key = (i64, i64, i64);
    type Steps = BTreeMap<Key, Vec<(usize, f64, f64)>>;
    let mut by: BTreeMap<(u64, u64), Steps> = BTreeMap::new();
    let mut worst_file = 0.0f64;
    for (k, l) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let v: Vec<&str> = l.split(',').collect();
        let num = |i: usize| -> Result<f64, RowsError> {
            v.get(i)
                .and_then(|s| s.parse::<f64>().ok())
                .ok_or_else(|| RowsError::BadValue {
                    line: k + 2,
                    column: header[i].to_string(),
                })
        };
        let mut x = [0f32; crate::loads::surrogate::SURROGATE_INPUTS];
        for (j, &c) in fcols.iter().enumerate() {
            x[j] = num(c)? as f32;
        }
        let p = surrogate.predict(&x);
        let rec = num(cps)?;
        worst_file = worst_file.max((p - rec).abs() / rec.abs().max(1.0));
        by.entry((num(cw)?.to_bits(), num(ct)?.to_bits()))
            .or_default()
            .entry((num(cb)? as i64, num(cs)? as i64, num(ctt)? as i64))
            .or_default()
            .push((num(ctu)? as usize, p, num(crf)?));
    }
    let mut out = Vec::new();
    for ((w, t), steps) in &by {
        let per = |key: &Key| -> Option<(Vec<f64>, Vec<f64>)> {
            let r = steps.get(key)?;
            let n = r.iter().map(|x| x.0).max()? + 1;
            let (mut s, mut f) = (vec![0.0; n], vec![0.0; n]);
            for &(i, p, rf) in r {
                s[i] = p;
                f[i] = rf;
            }
            Some((s, f))
        };
        let settings: std::collections::BTreeSet<i64> =
            steps.keys().map(|k| k.1).filter(|&s| s >= 0).collect();
        let mut diffs = Vec::new();
        let mut worst_del = 0.0f64;
        let mut setting_list: Vec<i64> = vec![-1];
        setting_list.extend(settings.iter().copied());
        for &s in &setting_list {
            let (mut d_rf, mut d_su, mut m) = (0.0, 0.0, 0usize);
            let mut del_sum: Vec<(f64, f64)> = Vec::new();
            for key in steps.keys().filter(|k| k.1 == s) {
                let Some((su, rf)) = per(key) else { continue };
                let Some((bsu, brf)) = per(&(key.0, -1, key.2)) else {
                    continue;
                };
                d_rf += delta_pct(&rf, &brf);
                d_su += delta_pct(&su, &bsu);
                m += 1;
                del_sum.resize(su.len(), (0.0, 0.0));
                for i in 0..su.len() {
                    del_sum[i].0 += rf[i];
                    del_sum[i].1 += su[i];
                }
            }
            if m == 0 {
                continue;
            }
            for (a, b) in &del_sum {
                worst_del = worst_del.max((b / a - 1.0).abs());
            }
            let mf = m as f64;
            detail.push((
                (f64::from_bits(*w), f64::from_bits(*t)),
                s,
                d_rf / mf,
                d_su / mf,
                del_sum.iter().map(|x| x.0 / mf).collect(),
                del_sum.iter().map(|x| x.1 / mf).collect(),
            ));
            if s >= 0 {
                diffs.push(((d_su - d_rf) / m as f64).abs());
            }
        }
        out.push((
            (f64::from_bits(*w), f64::from_bits(*t)),
            CheckStats {
                mean_abs_diff_pp: mean(diffs.iter().copied()),
                worst_abs_diff_pp: diffs.iter().cloned().fold(0.0, f64::max),
                worst_del_pct: 100.0 * worst_del,
                noise_pp: f64::NAN,
            },
        ));
    }
    Ok((out, detail, worst_file))
}
