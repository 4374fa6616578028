//! Piecewise polynomials through knots (splines and sampled trajectories), refit in place.
//!
//! Storage is allocated once by [`Piecewise::new`]; changing a knot and refitting (when an
//! `initial` knot is resolved at activation) and evaluating allocate nothing.

use super::jet::Jet;
use super::reference::Interpolation;

/// Polynomial coefficients stored per segment and component: `c0 + c1 h + … + c5 h⁵`, with `h`
/// the time since the segment's first knot.
const COEFFS: usize = 6;

/// A vector-valued piecewise polynomial through knots at strictly increasing times, held at its
/// end values outside `[t_first, t_last]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Piecewise {
    /// The law joining the knots.
    interpolation: Interpolation,
    /// Number of components.
    dim: usize,
    /// Knot times, strictly increasing, (n).
    times: Vec<f64>,
    /// Knot values, knot-major, (n · dim).
    values: Vec<f64>,
    /// Coefficients, `[(segment · dim + component) · 6 + power]`, ((n − 1) · dim · 6).
    coeffs: Vec<f64>,
    /// Work space of the cubic fit: modified super-diagonal, right-hand side, second
    /// derivatives, (3 n).
    scratch: Vec<f64>,
}

impl Piecewise {
    /// Builds the polynomial through `values` (knot-major, `times.len() · dim` entries) at
    /// `times` (strictly increasing, at least one). The caller validates these sizes.
    pub fn new(
        interpolation: Interpolation,
        times: Vec<f64>,
        values: Vec<f64>,
        dim: usize,
    ) -> Self {
        debug_assert!(!times.is_empty());
        debug_assert_eq!(values.len(), times.len() * dim);
        let segments = times.len().saturating_sub(1);
        let mut piecewise = Piecewise {
            interpolation,
            dim,
            scratch: vec![0.0; 3 * times.len()],
            coeffs: vec![0.0; segments * dim * COEFFS],
            times,
            values,
        };
        piecewise.refit();
        piecewise
    }

    /// Number of components.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Knot times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Replaces the value of knot `knot`; call [`Piecewise::refit`] afterwards.
    pub fn set_knot(&mut self, knot: usize, value: &[f64]) {
        let dim = self.dim;
        self.values[knot * dim..(knot + 1) * dim].copy_from_slice(value);
    }

    /// Recomputes the coefficients from the knots. Allocates nothing.
    pub fn refit(&mut self) {
        for component in 0..self.dim {
            match self.interpolation {
                Interpolation::Linear => self.fit_linear(component),
                Interpolation::MinJerk => self.fit_min_jerk(component),
                Interpolation::Cubic => self.fit_cubic(component),
                Interpolation::Step => self.fit_step(component),
            }
        }
    }

    /// Copies knots and coefficients from a polynomial of the same shape. Allocates nothing.
    pub fn copy_state_from(&mut self, other: &Piecewise) {
        self.values.copy_from_slice(&other.values);
        self.coeffs.copy_from_slice(&other.coeffs);
    }

    fn value(&self, knot: usize, component: usize) -> f64 {
        self.values[knot * self.dim + component]
    }

    fn segment_coeffs(&mut self, segment: usize, component: usize) -> &mut [f64] {
        let at = (segment * self.dim + component) * COEFFS;
        &mut self.coeffs[at..at + COEFFS]
    }

    fn fit_linear(&mut self, component: usize) {
        for segment in 0..self.times.len().saturating_sub(1) {
            let h = self.times[segment + 1] - self.times[segment];
            let y0 = self.value(segment, component);
            let delta = self.value(segment + 1, component) - y0;
            let c = self.segment_coeffs(segment, component);
            c.fill(0.0);
            c[0] = y0;
            c[1] = delta / h;
        }
    }

    fn fit_step(&mut self, component: usize) {
        // y = y_i on [t_i, t_{i+1}): a constant per segment.
        for segment in 0..self.times.len().saturating_sub(1) {
            let y0 = self.value(segment, component);
            let c = self.segment_coeffs(segment, component);
            c.fill(0.0);
            c[0] = y0;
        }
    }

    fn fit_min_jerk(&mut self, component: usize) {
        // y0 + Δ (10u³ − 15u⁴ + 6u⁵), u = h / T (Flash and Hogan 1985).
        for segment in 0..self.times.len().saturating_sub(1) {
            let h = self.times[segment + 1] - self.times[segment];
            let y0 = self.value(segment, component);
            let delta = self.value(segment + 1, component) - y0;
            let h3 = h * h * h;
            let c = self.segment_coeffs(segment, component);
            c.fill(0.0);
            c[0] = y0;
            c[3] = 10.0 * delta / h3;
            c[4] = -15.0 * delta / (h3 * h);
            c[5] = 6.0 * delta / (h3 * h * h);
        }
    }

    fn fit_cubic(&mut self, component: usize) {
        let n = self.times.len();
        if n < 2 {
            return;
        }
        // Clamped cubic spline (zero end slopes): tridiagonal system in the knot second
        // derivatives M, solved by the Thomas algorithm (de Boor, A Practical Guide to
        // Splines 2001, ch. IV; Burden and Faires, Numerical Analysis, Alg. 3.5).
        let (c_prime, rest) = self.scratch.split_at_mut(n);
        let (d_prime, second) = rest.split_at_mut(n);
        let h = |i: usize| self.times[i + 1] - self.times[i];
        let slope = |i: usize| {
            (self.values[(i + 1) * self.dim + component] - self.values[i * self.dim + component])
                / h(i)
        };
        for i in 0..n {
            let (a, b, c, d) = if i == 0 {
                (0.0, 2.0 * h(0), h(0), 6.0 * slope(0))
            } else if i == n - 1 {
                (h(i - 1), 2.0 * h(i - 1), 0.0, -6.0 * slope(i - 1))
            } else {
                (
                    h(i - 1),
                    2.0 * (h(i - 1) + h(i)),
                    h(i),
                    6.0 * (slope(i) - slope(i - 1)),
                )
            };
            let (previous_c, previous_d) = if i == 0 {
                (0.0, 0.0)
            } else {
                (c_prime[i - 1], d_prime[i - 1])
            };
            let m = b - a * previous_c;
            c_prime[i] = c / m;
            d_prime[i] = (d - a * previous_d) / m;
        }
        second[n - 1] = d_prime[n - 1];
        for i in (0..n - 1).rev() {
            second[i] = d_prime[i] - c_prime[i] * second[i + 1];
        }
        for segment in 0..n - 1 {
            let hs = h(segment);
            let y0 = self.values[segment * self.dim + component];
            let (m0, m1) = (second[segment], second[segment + 1]);
            let s = slope(segment);
            let at = (segment * self.dim + component) * COEFFS;
            let c = &mut self.coeffs[at..at + COEFFS];
            c.fill(0.0);
            c[0] = y0;
            c[1] = s - hs * (2.0 * m0 + m1) / 6.0;
            c[2] = m0 / 2.0;
            c[3] = (m1 - m0) / (6.0 * hs);
        }
    }

    /// Value and derivatives of `component` at time `tau`. Allocates nothing.
    pub fn eval(&self, component: usize, tau: f64) -> Jet {
        let n = self.times.len();
        if n == 1 || tau <= self.times[0] {
            return Jet::constant(self.value(0, component));
        }
        if tau >= self.times[n - 1] {
            return Jet::constant(self.value(n - 1, component));
        }
        let segment = (self.times.partition_point(|&t| t <= tau) - 1).min(n - 2);
        let h = tau - self.times[segment];
        let at = (segment * self.dim + component) * COEFFS;
        let c = &self.coeffs[at..at + COEFFS];
        // Horner's scheme for p, p' and p''.
        let mut value = c[5];
        let mut d1 = 5.0 * c[5];
        let mut d2 = 20.0 * c[5];
        for power in (0..5).rev() {
            value = value * h + c[power];
        }
        for power in (1..5).rev() {
            d1 = d1 * h + power as f64 * c[power];
        }
        for power in (2..5).rev() {
            d2 = d2 * h + (power * (power - 1)) as f64 * c[power];
        }
        Jet { value, d1, d2 }
    }
}
