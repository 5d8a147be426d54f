//! Excitation cases: terrain profiles along the track (harmonic, ISO 8608 random, half-sine
//! pulse), the wheelbase delays, and the signals of force inputs.
//!
//! A track profile is a function h(x) of the distance x travelled by the reference (front)
//! axle; it is zero for x < 0 (the machine starts on level ground). A terrain input at
//! `position` p sees u(t) = h(v·t − p), so it meets every feature p / v seconds later than
//! the reference axle, and its rate is u̇(t) = v·h'(v·t − p), computed analytically from the
//! same profile (not by differencing). Force inputs get a signal of the case's type:
//! harmonic `a·sin(2π v t / λ)`, random `a·h_f(v t) / (√2 σ)` (an independent ISO profile
//! scaled to RMS a/√2, the RMS of the harmonic signal of amplitude a), pulse `f·a·sin(π (v t − start) / length)` while the reference axle is on the bump (f the pulse's `force_factor`, 1 by default).
//!
//! With `random.right_coherence` ρ > 0 the right track is ρ·h_left + √(1 − ρ²)·h_own:
//! the same expected variance, correlation ρ with the left track, and the difference
//! h_left − h_right (what rolls the bodies) has variance 2(1 − ρ)σ².
//!
//! Sampling: every track is evaluated once on the grid x_k = k·v·Δt; an input whose delay is
//! not a whole number of samples is linearly interpolated between grid points, which is
//! consistent with the piecewise-linear input the simulation assumes.

use std::f64::consts::PI;

use super::rng::Rng;
use crate::analysis::study::CaseKind;
use crate::analysis::study::{ISO_N0, InputRole, Plan, Track};

/// Sampled inputs of one case: `u[k*m + i]` is input i at t_k = k·Δt, `udot` its rate.
#[derive(Clone, Debug)]
pub struct Excitation {
    /// The case.
    pub kind: CaseKind,
    /// Sample interval \[s\].
    pub dt: f64,
    /// Number of samples (t = 0, dt, …).
    pub steps: usize,
    /// Number of inputs.
    pub m: usize,
    /// Inputs u, `steps × m`, row-major.
    pub u: Vec<f64>,
    /// Input rates u̇, `steps × m`, row-major.
    pub udot: Vec<f64>,
}

impl Excitation {
    /// Time of sample `k` \[s\].
    pub fn time(&self, k: usize) -> f64 {
        k as f64 * self.dt
    }

    /// Input `i` at sample `k`.
    pub fn input(&self, k: usize, i: usize) -> f64 {
        self.u[k * self.m + i]
    }

    /// Rate of input `i` at sample `k`.
    pub fn rate(&self, k: usize, i: usize) -> f64 {
        self.udot[k * self.m + i]
    }
}

/// Random-phase ISO 8608 profile: h(x) = Σ a_i cos(2π n_i x + φ_i), with log-spaced bands
/// [e_i, e_{i+1}] between n_min and n_max, n_i the band's geometric centre and
/// a_i = sqrt(2 ∫ Gd(n) dn over the band), so that the profile's variance (over x, for any
/// phases) equals ∫ Gd(n) dn over [n_min, n_max] exactly; phases are uniform from the seed.
#[derive(Clone, Debug)]
pub struct RandomProfile {
    /// Spatial frequency of each cosine \[cycles/m\].
    pub n: Vec<f64>,
    /// Amplitude of each cosine \[m\].
    pub amp: Vec<f64>,
    /// Phase of each cosine \[rad\].
    pub phase: Vec<f64>,
}

/// ∫ Gd(n0)·(n/n0)^(−w) dn from a to b.
pub fn iso_band_power(gd0: f64, w: f64, a: f64, b: f64) -> f64 {
    let c = gd0 * ISO_N0.powf(w);
    if (w - 1.0).abs() < 1e-12 {
        c * (b / a).ln()
    } else {
        c * (b.powf(1.0 - w) - a.powf(1.0 - w)) / (1.0 - w)
    }
}

impl RandomProfile {
    /// Draws the cosines' phases from `rng`; see the struct docs for the amplitudes.
    pub fn new(
        gd0: f64,
        waviness: f64,
        n_min: f64,
        n_max: f64,
        components: usize,
        rng: &mut Rng,
    ) -> Self {
        let ratio = (n_max / n_min).powf(1.0 / components as f64);
        let mut n = Vec::with_capacity(components);
        let mut amp = Vec::with_capacity(components);
        let mut phase = Vec::with_capacity(components);
        for i in 0..components {
            let a = n_min * ratio.powi(i as i32);
            let b = if i + 1 == components {
                n_max
            } else {
                n_min * ratio.powi(i as i32 + 1)
            };
            n.push((a * b).sqrt());
            amp.push((2.0 * iso_band_power(gd0, waviness, a, b)).sqrt());
            phase.push(2.0 * PI * rng.uniform());
        }
        RandomProfile { n, amp, phase }
    }

    /// Variance of the profile (Σ a_i² / 2).
    pub fn variance(&self) -> f64 {
        self.amp.iter().map(|a| a * a / 2.0).sum()
    }

    /// h and dh/dx on the grid x_k = x0 + k·dx, k < len, by rotating each component's phasor
    /// (re-anchored with exact sin/cos every 1024 samples to bound round-off). Components are
    /// processed four at a time so that the independent rotations overlap in the pipeline.
    pub fn sample(&self, x0: f64, dx: f64, len: usize, h: &mut [f64], dh: &mut [f64]) {
        const L: usize = 4;
        h[..len].fill(0.0);
        dh[..len].fill(0.0);
        let nc = self.n.len();
        let mut base = 0;
        while base < nc {
            let lanes = (nc - base).min(L);
            let mut w = [0.0; L];
            let mut a = [0.0; L];
            let mut aw = [0.0; L];
            let mut p = [0.0; L];
            let mut sd = [0.0; L];
            let mut cd = [1.0; L];
            for l in 0..lanes {
                w[l] = 2.0 * PI * self.n[base + l];
                a[l] = self.amp[base + l];
                aw[l] = a[l] * w[l];
                p[l] = self.phase[base + l];
                let (s, c) = (w[l] * dx).sin_cos();
                sd[l] = s;
                cd[l] = c;
            }
            let mut k = 0;
            while k < len {
                let mut s = [0.0; L];
                let mut c = [0.0; L];
                for l in 0..lanes {
                    let (sv, cv) = (w[l] * (x0 + k as f64 * dx) + p[l]).sin_cos();
                    s[l] = sv;
                    c[l] = cv;
                }
                let end = (k + 1024).min(len);
                for j in k..end {
                    let mut hv = 0.0;
                    let mut dv = 0.0;
                    for l in 0..L {
                        hv += a[l] * c[l];
                        dv -= aw[l] * s[l];
                        let (c2, s2) = (c[l] * cd[l] - s[l] * sd[l], s[l] * cd[l] + c[l] * sd[l]);
                        c[l] = c2;
                        s[l] = s2;
                    }
                    h[j] += hv;
                    dh[j] += dv;
                }
                k = end;
            }
            base += L;
        }
    }
}

/// Raised-cosine fade-in over [0, len]: (w, dw/dx) at x ≥ 0.
fn fade(x: f64, len: f64) -> (f64, f64) {
    if len <= 0.0 || x >= len {
        (1.0, 0.0)
    } else {
        let a = PI * x / len;
        (0.5 * (1.0 - a.cos()), 0.5 * PI / len * a.sin())
    }
}

/// Half-sine bump of `height` on [start, start+length]: (h, dh/dx).
pub fn half_sine(x: f64, height: f64, start: f64, length: f64) -> (f64, f64) {
    let s = x - start;
    if (0.0..=length).contains(&s) {
        let a = PI * s / length;
        (height * a.sin(), height * PI / length * a.cos())
    } else {
        (0.0, 0.0)
    }
}

/// The profile of one track (or a unit force signal) on the grid x_k = k·dx: h, dh/dx.
struct Grid {
    h: Vec<f64>,
    dh: Vec<f64>,
}

fn track_grid(plan: &Plan, kind: CaseKind, track: Track, len: usize, dx: f64) -> Grid {
    let mut h = vec![0.0; len];
    let mut dh = vec![0.0; len];
    match kind {
        CaseKind::Harmonic => {
            let hp = &plan.harmonic;
            let k = 2.0 * PI / hp.wavelength;
            let phase = if track == Track::Right {
                hp.right_phase_deg.to_radians()
            } else {
                0.0
            };
            for j in 0..len {
                let x = j as f64 * dx;
                let (w, dw) = fade(x, hp.fade_in);
                let (s, c) = (k * x + phase).sin_cos();
                h[j] = hp.amplitude * s * w;
                dh[j] = hp.amplitude * (k * c * w + s * dw);
            }
        }
        CaseKind::Random => {
            let rp = &plan.random;
            let prof = random_profile(plan, track.index() as u64);
            prof.sample(0.0, dx, len, &mut h, &mut dh);
            let rho = rp.right_coherence;
            if track == Track::Right && rho > 0.0 {
                // right = ρ·left + √(1 − ρ²)·own: the same variance, correlation ρ.
                let (mut hl, mut dhl) = (vec![0.0; len], vec![0.0; len]);
                random_profile(plan, Track::Left.index() as u64)
                    .sample(0.0, dx, len, &mut hl, &mut dhl);
                let own = (1.0 - rho * rho).sqrt();
                for j in 0..len {
                    h[j] = rho * hl[j] + own * h[j];
                    dh[j] = rho * dhl[j] + own * dh[j];
                }
            }
            apply_fade(&mut h, &mut dh, dx, rp.fade_in);
        }
        CaseKind::Pulse => {
            let pp = &plan.pulse;
            let height = pp.height_on(track);
            if height != 0.0 {
                for j in 0..len {
                    let (a, b) = half_sine(j as f64 * dx, height, pp.start, pp.length);
                    h[j] = a;
                    dh[j] = b;
                }
            }
        }
    }
    Grid { h, dh }
}

/// The study's ISO 8608 profile for one random stream (a track, or a force input).
fn random_profile(plan: &Plan, stream: u64) -> RandomProfile {
    let rp = &plan.random;
    let mut rng = Rng::new(rp.seed, stream);
    RandomProfile::new(
        plan.gd0,
        rp.waviness,
        rp.n_min,
        rp.n_max,
        rp.components,
        &mut rng,
    )
}

fn apply_fade(h: &mut [f64], dh: &mut [f64], dx: f64, len: f64) {
    for j in 0..h.len() {
        let (w, dw) = fade(j as f64 * dx, len);
        if w == 1.0 && dw == 0.0 {
            break;
        }
        dh[j] = dh[j] * w + h[j] * dw;
        h[j] *= w;
    }
}

/// Unit-amplitude force signal of the case's type on the same grid (x = v·t).
fn force_grid(plan: &Plan, kind: CaseKind, input: usize, len: usize, dx: f64) -> Grid {
    match kind {
        CaseKind::Harmonic => {
            let hp = &plan.harmonic;
            let k = 2.0 * PI / hp.wavelength;
            let mut h = vec![0.0; len];
            let mut dh = vec![0.0; len];
            for j in 0..len {
                let x = j as f64 * dx;
                let (w, dw) = fade(x, hp.fade_in);
                let (s, c) = (k * x).sin_cos();
                h[j] = s * w;
                dh[j] = k * c * w + s * dw;
            }
            Grid { h, dh }
        }
        CaseKind::Random => {
            let rp = &plan.random;
            let prof = random_profile(plan, 1000 + input as u64);
            let mut h = vec![0.0; len];
            let mut dh = vec![0.0; len];
            prof.sample(0.0, dx, len, &mut h, &mut dh);
            // RMS = 1/√2: the same power as the unit harmonic signal.
            let s = 1.0 / (2.0 * prof.variance()).sqrt();
            h.iter_mut().for_each(|v| *v *= s);
            dh.iter_mut().for_each(|v| *v *= s);
            apply_fade(&mut h, &mut dh, dx, rp.fade_in);
            Grid { h, dh }
        }
        CaseKind::Pulse => {
            let pp = &plan.pulse;
            let mut h = vec![0.0; len];
            let mut dh = vec![0.0; len];
            for j in 0..len {
                let (a, b) = half_sine(j as f64 * dx, pp.force_factor, pp.start, pp.length);
                h[j] = a;
                dh[j] = b;
            }
            Grid { h, dh }
        }
    }
}

/// Value at fractional grid index `s` (zero before the grid starts), linear interpolation.
fn at(grid: &[f64], s: f64) -> f64 {
    if s < 0.0 {
        return 0.0;
    }
    let j = s.floor() as usize;
    let f = s - j as f64;
    let a = grid.get(j).copied().unwrap_or(0.0);
    if f < 1e-9 {
        return a;
    }
    let b = grid.get(j + 1).copied().unwrap_or(a);
    a + f * (b - a)
}

/// Samples every input of a case at t_k = k/rate, k < plan.steps().
pub fn generate(plan: &Plan, kind: CaseKind) -> Excitation {
    generate_steps(plan, kind, plan.steps())
}

/// Like [`generate`] with the number of samples given (e.g. shorter, for tests).
pub fn generate_steps(plan: &Plan, kind: CaseKind, steps: usize) -> Excitation {
    let m = plan.roles.len();
    let dt = plan.dt();
    let dx = plan.speed * dt;
    let mut u = vec![0.0; steps * m];
    let mut udot = vec![0.0; steps * m];
    let mut tracks: [Option<Grid>; 3] = [None, None, None];
    for (i, role) in plan.roles.iter().enumerate() {
        match *role {
            InputRole::Off => {}
            InputRole::Terrain { track, position } => {
                let g = tracks[track.index()]
                    .get_or_insert_with(|| track_grid(plan, kind, track, steps, dx));
                let shift = position / dx;
                let shift = if (shift - shift.round()).abs() < 1e-9 {
                    shift.round()
                } else {
                    shift
                };
                for k in 0..steps {
                    let s = k as f64 - shift;
                    u[k * m + i] = at(&g.h, s);
                    udot[k * m + i] = plan.speed * at(&g.dh, s);
                }
            }
            InputRole::Force { amplitude } => {
                let g = force_grid(plan, kind, i, steps, dx);
                for k in 0..steps {
                    u[k * m + i] = amplitude * g.h[k];
                    udot[k * m + i] = amplitude * plan.speed * g.dh[k];
                }
            }
        }
    }
    Excitation {
        kind,
        dt,
        steps,
        m,
        u,
        udot,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_power_integrates_the_psd() {
        // w = 2: ∫ Gd0 n0² n^-2 dn = Gd0 n0² (1/a − 1/b)
        let p = iso_band_power(256e-6, 2.0, 0.05, 2.83);
        let exact = 256e-6 * 0.01 * (1.0 / 0.05 - 1.0 / 2.83);
        assert!((p - exact).abs() < 1e-15 * exact.max(1.0));
        let p1 = iso_band_power(1.0, 1.0, 1.0, std::f64::consts::E);
        assert!((p1 - 0.1).abs() < 1e-14);
    }

    #[test]
    fn phasor_sampling_matches_direct_evaluation() {
        let mut rng = Rng::new(1, 0);
        let prof = RandomProfile::new(256e-6, 2.0, 0.05, 2.83, 50, &mut rng);
        let len = 5000;
        let dx = 0.001;
        let (mut h, mut dh) = (vec![0.0; len], vec![0.0; len]);
        prof.sample(0.3, dx, len, &mut h, &mut dh);
        for k in [0, 1, 1023, 1024, 2500, 4999] {
            let x = 0.3 + k as f64 * dx;
            let (mut e, mut de) = (0.0, 0.0);
            for i in 0..prof.n.len() {
                let w = 2.0 * PI * prof.n[i];
                e += prof.amp[i] * (w * x + prof.phase[i]).cos();
                de -= prof.amp[i] * w * (w * x + prof.phase[i]).sin();
            }
            assert!((h[k] - e).abs() < 1e-13, "{k}");
            assert!((dh[k] - de).abs() < 1e-12, "{k}");
        }
    }

    #[test]
    fn half_sine_rate_is_the_derivative() {
        let (h0, d0) = half_sine(1.2, 0.05, 1.0, 0.5);
        let eps = 1e-6;
        let (hp, _) = half_sine(1.2 + eps, 0.05, 1.0, 0.5);
        let (hm, _) = half_sine(1.2 - eps, 0.05, 1.0, 0.5);
        assert!(((hp - hm) / (2.0 * eps) - d0).abs() < 1e-7);
        assert!(h0 > 0.0 && h0 <= 0.05);
        assert_eq!(half_sine(0.9, 0.05, 1.0, 0.5), (0.0, 0.0));
    }
}
