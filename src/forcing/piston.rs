//! Piston wavemaker motion: Goring's (1978) paddle trajectory for a solitary wave of height H
//! on still water of depth d. The paddle follows the water under the target wave,
//! dX/dt = c η(X, t) / (d + η(X, t)), η = H sech²(k (c (t − T0) − X)), k = √(3H / (4d³)),
//! c = √(g (d + H)), started at T0 = acosh(√(1/0.002)) / (k c) (η at the paddle 0.2 % of H at
//! t = 0) and stopped after 2 T0. Integrated once with RK4 on a fine table.

/// A tabulated paddle trajectory X(t), m, with X(0) = 0.
#[derive(Clone, Debug, PartialEq)]
pub struct PaddleMotion {
    dt: f64,
    x: Vec<f64>,
}

impl PaddleMotion {
    /// Goring's solitary-wave paddle for wave height `h` (m) on depth `d` (m), gravity `g`
    /// (m/s²). Panics on non-positive input (the scene validates it first).
    pub fn solitary(h: f64, d: f64, g: f64) -> Self {
        assert!(
            h > 0.0 && d > 0.0 && g > 0.0,
            "solitary paddle: H, d, g > 0"
        );
        let k = (3.0 * h / (4.0 * d * d * d)).sqrt();
        let c = (g * (d + h)).sqrt();
        let t0 = (1.0 / 0.002f64).sqrt().acosh() / (k * c);
        let rate = |t: f64, x: f64| {
            let s = 1.0 / (k * (c * (t - t0) - x)).cosh();
            let eta = h * s * s;
            c * eta / (d + eta)
        };
        let n = 4000;
        let dt = 2.0 * t0 / n as f64;
        let mut xs = Vec::with_capacity(n + 1);
        let mut x = 0.0;
        xs.push(x);
        for i in 0..n {
            let t = i as f64 * dt;
            let k1 = rate(t, x);
            let k2 = rate(t + 0.5 * dt, x + 0.5 * dt * k1);
            let k3 = rate(t + 0.5 * dt, x + 0.5 * dt * k2);
            let k4 = rate(t + dt, x + dt * k3);
            x += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            xs.push(x);
        }
        Self { dt, x: xs }
    }

    /// A recorded displacement: `x[k]` (m) at `t[k]` (s, increasing, from 0), resampled
    /// linearly on a table at the record's shortest interval; X is taken relative to x(0).
    pub fn tabulated(t: &[f64], x: &[f64]) -> Self {
        assert!(
            t.len() >= 2 && t.len() == x.len(),
            "paddle record: two samples or more"
        );
        let dt = t
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
        let end = t[t.len() - 1];
        let n = (end / dt).ceil().max(1.0) as usize;
        let at = |s: f64| {
            let i = t.partition_point(|&v| v <= s).clamp(1, t.len() - 1);
            let w = ((s - t[i - 1]) / (t[i] - t[i - 1])).clamp(0.0, 1.0);
            x[i - 1] + w * (x[i] - x[i - 1])
        };
        let x0 = at(0.0);
        let xs = (0..=n).map(|k| at(k as f64 * dt) - x0).collect();
        Self { dt, x: xs }
    }

    /// Displacement X(t), m (constant after the stroke).
    pub fn position(&self, t: f64) -> f64 {
        if t <= 0.0 {
            return 0.0;
        }
        let f = t / self.dt;
        let i = f.floor() as usize;
        if i + 1 >= self.x.len() {
            return *self.x.last().unwrap_or(&0.0);
        }
        let w = f - i as f64;
        self.x[i] * (1.0 - w) + self.x[i + 1] * w
    }

    /// Total stroke, m.
    pub fn stroke(&self) -> f64 {
        *self.x.last().unwrap_or(&0.0)
    }

    /// Duration of the motion, s.
    pub fn duration(&self) -> f64 {
        self.dt * (self.x.len() - 1) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_recorded_stroke_is_followed_relative_to_its_start() {
        // X = 0.1 + 0.2 t² sampled every 0.1 s (uneven tail), held after the record.
        let t = [0.0, 0.1, 0.2, 0.3, 0.5, 1.0];
        let x: Vec<f64> = t.iter().map(|t| 0.1 + 0.2 * t * t).collect();
        let m = PaddleMotion::tabulated(&t, &x);
        assert_eq!(m.position(0.0), 0.0);
        assert!((m.position(0.2) - 0.2 * 0.04).abs() < 1e-12);
        // Between samples the record is linear: at 0.25 s halfway between 0.2 and 0.3 s.
        assert!((m.position(0.25) - 0.2 * 0.5 * (0.04 + 0.09)).abs() < 1e-12);
        assert!((m.stroke() - 0.2).abs() < 1e-12);
        assert!((m.position(5.0) - 0.2).abs() < 1e-12);
    }

    #[test]
    fn goring_stroke_matches_the_closed_form() {
        // Goring: stroke S = √(16 H d / 3), peak paddle speed c H / (d + H) under the crest.
        let (h, d, g) = (0.04, 0.2, 9.81);
        let m = PaddleMotion::solitary(h, d, g);
        let s = (16.0 * h * d / 3.0).sqrt();
        assert!((m.stroke() / s - 1.0).abs() < 0.01, "{} vs {s}", m.stroke());
        let dt = 1e-3;
        let umax = (0..(m.duration() / dt) as usize)
            .map(|i| (m.position((i + 1) as f64 * dt) - m.position(i as f64 * dt)) / dt)
            .fold(0.0, f64::max);
        let expect = (g * (d + h)).sqrt() * h / (d + h);
        assert!((umax / expect - 1.0).abs() < 0.01, "{umax} vs {expect}");
        assert_eq!(m.position(-1.0), 0.0);
        assert_eq!(m.position(1e3), m.stroke());
    }
}
