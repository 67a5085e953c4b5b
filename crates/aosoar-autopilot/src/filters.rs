//! Second-order Butterworth low-pass filter, discretised with the bilinear transform and the
//! cut-off prewarped (Oppenheim & Schafer, "Discrete-Time Signal Processing", sec. 7.1), in
//! direct form II transposed. The INDI loops filter the gyro, the measured acceleration and the
//! actuator state with the same filter so that their delays match (Smeur et al., JGCD 2016).

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Butterworth2 {
    b: [f64; 3],
    a: [f64; 2],
    z: [f64; 2],
}

impl Butterworth2 {
    /// Cut-off `cutoff_hz` at sample rate `rate_hz` (cut-off below Nyquist).
    pub fn new(cutoff_hz: f64, rate_hz: f64) -> Self {
        let k = (std::f64::consts::PI * cutoff_hz / rate_hz).tan();
        let sqrt2 = std::f64::consts::SQRT_2;
        let norm = 1.0 / (1.0 + sqrt2 * k + k * k);
        let b0 = k * k * norm;
        Self {
            b: [b0, 2.0 * b0, b0],
            a: [2.0 * (k * k - 1.0) * norm, (1.0 - sqrt2 * k + k * k) * norm],
            z: [0.0; 2],
        }
    }

    /// Start at steady state `value` (as if it had been there forever).
    pub fn reset(&mut self, value: f64) {
        // Steady state of DF-II-T: y = x = value.
        self.z[1] = self.b[2] * value - self.a[1] * value;
        self.z[0] = self.b[1] * value - self.a[0] * value + self.z[1];
    }

    #[inline]
    pub fn update(&mut self, x: f64) -> f64 {
        let y = self.b[0] * x + self.z[0];
        self.z[0] = self.b[1] * x - self.a[0] * y + self.z[1];
        self.z[1] = self.b[2] * x - self.a[1] * y;
        y
    }
}

/// Several channels filtered alike.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FilterBank<const N: usize> {
    #[serde(with = "const_array")]
    filters: [Butterworth2; N],
    #[serde(with = "const_array")]
    pub output: [f64; N],
}

impl<const N: usize> FilterBank<N> {
    pub fn new(cutoff_hz: f64, rate_hz: f64) -> Self {
        Self {
            filters: [Butterworth2::new(cutoff_hz, rate_hz); N],
            output: [0.0; N],
        }
    }

    pub fn reset(&mut self, values: [f64; N]) {
        for (f, v) in self.filters.iter_mut().zip(values) {
            f.reset(v);
        }
        self.output = values;
    }

    #[inline]
    pub fn update(&mut self, x: [f64; N]) -> [f64; N] {
        for ((out, f), xi) in self.output.iter_mut().zip(self.filters.iter_mut()).zip(x) {
            *out = f.update(xi);
        }
        self.output
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gain_at(f_hz: f64) -> f64 {
        let (fc, fs) = (5.0, 500.0);
        let mut filt = Butterworth2::new(fc, fs);
        let n = 20_000;
        let mut peak: f64 = 0.0;
        for i in 0..n {
            let y = filt.update((2.0 * std::f64::consts::PI * f_hz * i as f64 / fs).sin());
            if i > n / 2 {
                peak = peak.max(y.abs());
            }
        }
        peak
    }

    #[test]
    fn unity_dc_gain_and_minus_3_db_at_the_cutoff() {
        let mut f = Butterworth2::new(5.0, 500.0);
        let mut y = 0.0;
        for _ in 0..5000 {
            y = f.update(1.0);
        }
        assert!((y - 1.0).abs() < 1e-12);
        // |H(fc)| = 1/sqrt(2) exactly for the prewarped bilinear Butterworth.
        assert!((gain_at(5.0) - std::f64::consts::FRAC_1_SQRT_2).abs() < 2e-3);
        // -40 dB/decade: at 10 fc the gain is ~1/100.
        assert!(gain_at(50.0) < 0.012);
    }

    #[test]
    fn reset_is_a_steady_state() {
        let mut f = Butterworth2::new(5.0, 500.0);
        f.reset(3.0);
        for _ in 0..10 {
            assert!((f.update(3.0) - 3.0).abs() < 1e-12);
        }
    }
}

/// serde of `[T; N]` for any `N` (serde's own impls stop at 32 and are not generic): a sequence.
mod const_array {
    use serde::{Deserialize, Deserializer, Serialize, Serializer, de::Error};

    pub fn serialize<S: Serializer, T: Serialize, const N: usize>(
        a: &[T; N],
        s: S,
    ) -> Result<S::Ok, S::Error> {
        s.collect_seq(a.iter())
    }

    pub fn deserialize<'de, D: Deserializer<'de>, T: Deserialize<'de>, const N: usize>(
        d: D,
    ) -> Result<[T; N], D::Error> {
        let v = Vec::<T>::deserialize(d)?;
        let len = v.len();
        v.try_into()
            .map_err(|_| D::Error::invalid_length(len, &"as many entries as the filter bank"))
    }
}
