//! Rotor-average models: the quadrature points and weights of a rotor-averaged wind speed.

/// Points and weights of a rotor average, (y/R, z/R, weight), weights summing to 1.
pub trait RotorAverage: Send + Sync {
    /// The quadrature points.
    fn points(&self) -> &[(f64, f64, f64)];
}

/// DYNAMIKS' 7-point rule: centre 0.25, six points on a ring at 0.8165 R, 0.125 each.
#[derive(Clone, Debug)]
pub struct SevenPoint {
    pts: [(f64, f64, f64); 7],
}

impl Default for SevenPoint {
    // `c` is the rule's published 4-digit ring coordinate (0.8165 sin 60 deg), not
    // `FRAC_1_SQRT_2` (0.70710678..., different bits): the published value, bit-exact results.
    #[allow(clippy::approx_constant)]
    fn default() -> Self {
        let (a, b, c) = (0.8165, 0.4082, 0.7071);
        SevenPoint {
            pts: [
                (0.0, 0.0, 0.25),
                (a, 0.0, 0.125),
                (-a, 0.0, 0.125),
                (b, c, 0.125),
                (b, -c, 0.125),
                (-b, c, 0.125),
                (-b, -c, 0.125),
            ],
        }
    }
}

impl RotorAverage for SevenPoint {
    fn points(&self) -> &[(f64, f64, f64)] {
        &self.pts
    }
}

/// The hub point alone (the cheapest average; engineering models' "centre point").
#[derive(Clone, Debug)]
pub struct CentrePoint {
    pts: [(f64, f64, f64); 1],
}

impl Default for CentrePoint {
    fn default() -> Self {
        CentrePoint {
            pts: [(0.0, 0.0, 1.0)],
        }
    }
}

impl RotorAverage for CentrePoint {
    fn points(&self) -> &[(f64, f64, f64)] {
        &self.pts
    }
}
