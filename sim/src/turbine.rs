//! Siemens SWT-2.3-93: power and thrust curves, power and thrust in yaw, and the yaw actuator.
//!
//! Curves from `data/swt23_curves.csv` (PyWake's Lillgrund example data), linearly
//! interpolated. In yaw the rotor sees the rotor-normal wind: P = P_tab(U cos(yaw)) and
//! Ct = Ct_tab(U cos(yaw)) cos^2(yaw), which reproduces PyWake's yawed-turbine tables.

/// Rotor diameter, m.
pub const ROTOR_DIAMETER_M: f64 = 93.0;
/// Hub height, m (Lillgrund).
pub const HUB_HEIGHT_M: f64 = 65.0;
/// Rated power, kW.
pub const RATED_POWER_KW: f64 = 2300.0;

const CURVES_CSV: &str = include_str!("../data/swt23_curves.csv");

/// Power and thrust-coefficient table against hub wind speed.
#[derive(Clone, Debug)]
pub struct TurbineCurves {
    ws: Vec<f64>,
    power_kw: Vec<f64>,
    ct: Vec<f64>,
}

impl Default for TurbineCurves {
    fn default() -> Self {
        Self::swt23()
    }
}

impl TurbineCurves {
    /// The SWT-2.3-93 table shipped with wakesteer.
    pub fn swt23() -> Self {
        let mut c = TurbineCurves {
            ws: vec![],
            power_kw: vec![],
            ct: vec![],
        };
        for line in CURVES_CSV.lines().skip(1).filter(|l| !l.trim().is_empty()) {
            let f: Vec<f64> = line
                .split(',')
                .map(|x| x.trim().parse().expect("curve table"))
                .collect();
            c.ws.push(f[0]);
            c.power_kw.push(f[1]);
            c.ct.push(f[2]);
        }
        c
    }

    fn interp(&self, table: &[f64], u: f64) -> f64 {
        let ws = &self.ws;
        // `None`: `u` is NaN (exactly the cases where `!(u >= ws[0])` holds but not `u < ws[0]`).
        let below = matches!(u.partial_cmp(&ws[0]), None | Some(std::cmp::Ordering::Less));
        if below || u > ws[ws.len() - 1] {
            return 0.0; // below cut-in (or NaN) and above cut-out
        }
        let i = ws.partition_point(|&w| w <= u).clamp(1, ws.len() - 1);
        let t = (u - ws[i - 1]) / (ws[i] - ws[i - 1]);
        table[i - 1] + t * (table[i] - table[i - 1])
    }

    /// Power at rotor-effective wind `u_ms` and yaw offset `yaw_deg`, kW.
    pub fn power_kw(&self, u_ms: f64, yaw_deg: f64) -> f64 {
        self.interp(&self.power_kw, u_ms * yaw_deg.to_radians().cos())
    }

    /// Thrust coefficient in yaw (rotor-normal table value times cos^2(yaw)).
    pub fn ct(&self, u_ms: f64, yaw_deg: f64) -> f64 {
        let c = yaw_deg.to_radians().cos();
        self.interp(&self.ct, u_ms * c) * c * c
    }
}

/// Yaw drive: follows a yaw-offset setpoint at a limited rate inside a range.
#[derive(Clone, Debug)]
pub struct YawActuator {
    /// Current yaw offset, deg.
    pub yaw_deg: f64,
    /// Setpoint, deg.
    pub setpoint_deg: f64,
    /// Rate limit, deg/s (paper: 0.25).
    pub rate_deg_s: f64,
    /// Range, deg (paper: +-30).
    pub min_deg: f64,
    /// Range, deg.
    pub max_deg: f64,
}

impl Default for YawActuator {
    fn default() -> Self {
        YawActuator {
            yaw_deg: 0.0,
            setpoint_deg: 0.0,
            rate_deg_s: 0.25,
            min_deg: -30.0,
            max_deg: 30.0,
        }
    }
}

impl YawActuator {
    /// Set a new setpoint (clamped into the range; NaN keeps the old one).
    pub fn command(&mut self, setpoint_deg: f64) {
        if setpoint_deg.is_finite() {
            self.setpoint_deg = setpoint_deg.clamp(self.min_deg, self.max_deg);
        }
    }

    /// Advance `dt_s`: move toward the setpoint by at most rate x dt.
    pub fn step(&mut self, dt_s: f64) {
        let max = self.rate_deg_s * dt_s;
        let d = (self.setpoint_deg - self.yaw_deg).clamp(-max, max);
        self.yaw_deg = (self.yaw_deg + d).clamp(self.min_deg, self.max_deg);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_table_values_in_yaw() {
        let c = TurbineCurves::swt23();
        for (yaw, p, ct) in [
            (0.0, 1767.00, 0.7900),
            (10.0, 1697.27, 0.7780),
            (20.0, 1490.19, 0.7402),
            (30.0, 1171.42, 0.6500),
        ] {
            assert!((c.power_kw(10.0, yaw) - p).abs() < 0.01, "P({yaw})");
            assert!((c.ct(10.0, yaw) - ct).abs() < 1e-4, "Ct({yaw})");
        }
        assert_eq!(c.power_kw(2.0, 0.0), 0.0);
        assert_eq!(c.power_kw(26.0, 0.0), 0.0);
    }

    #[test]
    fn actuator_never_exceeds_rate_or_range() {
        let mut a = YawActuator::default();
        a.command(100.0);
        let mut prev = a.yaw_deg;
        for _ in 0..200 {
            a.step(1.0);
            assert!((a.yaw_deg - prev).abs() <= 0.25 + 1e-12);
            assert!(a.yaw_deg <= 30.0);
            prev = a.yaw_deg;
        }
        assert_eq!(a.yaw_deg, 30.0);
    }
}
