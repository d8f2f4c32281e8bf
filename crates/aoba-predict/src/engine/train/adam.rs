//! Adam with per-tensor gradient clipping, computed as burn 0.22's `Adam` and
//! `GradientClipping` compute them: clip each tensor's gradient (norm or value), then
//! `m = b1 m + (1 - b1) g`, `v = b2 v + (1 - b2) g^2`, and
//! `w -= lr * m * c / (sqrt(v) + eps * sqrt(1 - b2^t))` with
//! `c = sqrt(1 - b2^t) / (1 - b1^t)`.

use super::net::Params;

/// Gradient clipping per tensor (the trainer's `GradClip`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Clip {
    /// None.
    None,
    /// Clamp each component to `[-v, v]`.
    Value(f32),
    /// Rescale a tensor whose L2 norm exceeds `v` to norm `v`.
    Norm(f32),
}

/// Adam's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct AdamSettings {
    pub beta1: f32,
    pub beta2: f32,
    pub eps: f32,
    pub clip: Clip,
}

/// The optimizer's moments and step count.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Adam {
    pub m: Vec<f32>,
    pub v: Vec<f32>,
    pub time: u64,
    beta1: f32,
    beta2: f32,
    eps: f32,
    clip: Clip,
}

impl Adam {
    /// A fresh optimizer for `len` parameters.
    pub fn new(s: AdamSettings, len: usize) -> Self {
        Self {
            m: vec![0.0; len],
            v: vec![0.0; len],
            time: 0,
            beta1: s.beta1,
            beta2: s.beta2,
            eps: s.eps,
            clip: s.clip,
        }
    }

    /// One step at learning rate `lr` with gradient `grads` (clipped in place).
    pub fn step(&mut self, params: &mut Params, grads: &mut [f32], lr: f64) {
        for &(o, n) in &params.slots {
            let g = &mut grads[o..o + n];
            match self.clip {
                Clip::None => {}
                Clip::Value(v) => {
                    for x in g.iter_mut() {
                        *x = x.clamp(-v, v);
                    }
                }
                Clip::Norm(max) => {
                    let norm = g
                        .iter()
                        .map(|&x| f64::from(x) * f64::from(x))
                        .sum::<f64>()
                        .sqrt() as f32;
                    let coef = (max / (norm + f32::MIN_POSITIVE)).min(1.0);
                    for x in g.iter_mut() {
                        *x *= coef;
                    }
                }
            }
        }
        self.time += 1;
        let t = self.time.min(i32::MAX as u64) as i32;
        let bc2 = (1.0 - self.beta2.powi(t)).sqrt();
        let factor = bc2 / (1.0 - self.beta1.powi(t));
        let eps = self.eps * bc2;
        let lr = lr as f32;
        let (b1, b2) = (self.beta1, self.beta2);
        for (((w, &g), m), v) in params
            .data
            .iter_mut()
            .zip(grads.iter())
            .zip(self.m.iter_mut())
            .zip(self.v.iter_mut())
        {
            *m = *m * b1 + g * (1.0 - b1);
            *v = *v * b2 + g * g * (1.0 - b2);
            *w -= lr * (*m * factor / (v.sqrt() + eps));
        }
    }

    /// The moments and step count as bytes (little endian: count, then `m`, then `v`).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(8 + 8 * self.m.len());
        out.extend_from_slice(&self.time.to_le_bytes());
        for x in self.m.iter().chain(&self.v) {
            out.extend_from_slice(&x.to_le_bytes());
        }
        out
    }

    /// Restores [`Adam::to_bytes`]'s output; `None` if its length does not fit.
    pub fn from_bytes(s: AdamSettings, len: usize, bytes: &[u8]) -> Option<Self> {
        if bytes.len() != 8 + 8 * len {
            return None;
        }
        let mut a = Self::new(s, len);
        a.time = u64::from_le_bytes(bytes[..8].try_into().ok()?);
        let floats: Vec<f32> = bytes[8..]
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect();
        a.m.copy_from_slice(&floats[..len]);
        a.v.copy_from_slice(&floats[len..]);
        Some(a)
    }
}
