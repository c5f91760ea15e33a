//! Real FFTs (the `realfft` crate) and what the audio analyses build on them: the spectrum of
//! a real signal, its inverse, a linear convolution, and a band-pass by masking bins.
//!
//! X_j = sum_{k=0}^{L-1} x_k exp(-2 pi i j k / L), j = 0..L/2; the inverse divides by L.
//!
//! The plans (their twiddle factors, a `sin_cos` each) are kept per thread and length: an
//! audio run transforms the same lengths several times (the convolution's two forward
//! transforms, the bands' spectra), and building a plan of 2^18 points took about as long as
//! running it.

use nalgebra::Complex;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use std::cell::RefCell;
use std::sync::Arc;

thread_local! {
    /// This thread's planner: it keeps every plan it made, by length and direction.
    static PLANNER: RefCell<RealFftPlanner<f64>> = RefCell::new(RealFftPlanner::new());
}

/// The forward plan of `len` points (made once per thread).
fn forward(len: usize) -> Arc<dyn RealToComplex<f64>> {
    PLANNER.with(|p| p.borrow_mut().plan_fft_forward(len))
}

/// The inverse plan of `len` points (made once per thread).
fn inverse(len: usize) -> Arc<dyn ComplexToReal<f64>> {
    PLANNER.with(|p| p.borrow_mut().plan_fft_inverse(len))
}

/// The spectrum of `x` zero-padded to `len` (>= x.len()), bins j = 0..=len/2.
pub fn rfft(x: &[f64], len: usize) -> Vec<Complex<f64>> {
    let fft = forward(len);
    let mut input = fft.make_input_vec();
    input[..x.len()].copy_from_slice(x);
    let mut out = fft.make_output_vec();
    fft.process(&mut input, &mut out)
        .expect("lengths from the plan");
    out
}

/// The real signal of length `len` whose spectrum is `spec` (len/2 + 1 bins); the imaginary
/// parts of the DC bin (and of the Nyquist bin for an even length) are ignored.
pub fn irfft(spec: &[Complex<f64>], len: usize) -> Vec<f64> {
    let fft = inverse(len);
    let mut input = spec.to_vec();
    let mut out = fft.make_output_vec();
    inverse_into(&*fft, &mut input, &mut out, &mut fft.make_scratch_vec());
    out
}

/// The inverse transform of `spec` (its DC and, for an even length, Nyquist bins' imaginary
/// parts set to 0 first) into `out`, divided by the length: [`irfft`]'s conventions, for it
/// and for [`convolve`]'s buffers. `spec` is overwritten.
fn inverse_into(
    fft: &dyn ComplexToReal<f64>,
    spec: &mut [Complex<f64>],
    out: &mut [f64],
    scratch: &mut [Complex<f64>],
) {
    let len = out.len();
    spec[0].im = 0.0;
    if len.is_multiple_of(2) {
        spec[len / 2].im = 0.0;
    }
    fft.process_with_scratch(spec, out, scratch)
        .expect("lengths from the plan");
    out.iter_mut().for_each(|v| *v /= len as f64);
}

/// A fast length for a zero-padded FFT of at least `n` points (a power of two).
pub fn fft_len(n: usize) -> usize {
    n.next_power_of_two().max(2)
}

/// The linear convolution (x * h)_k for k = 0..x.len() + h.len() - 1, by FFT: the same
/// transforms as [`rfft`] and [`irfft`] ([`inverse_into`]), through three buffers of the transform's length and
/// one scratch, each made once (an audio run's sound takes 2^17 points: every fresh buffer is
/// 256 page faults, which cost more here than the transform itself).
pub fn convolve(x: &[f64], h: &[f64]) -> Vec<f64> {
    let n = x.len() + h.len() - 1;
    let len = fft_len(n);
    let (fwd, inv) = (forward(len), inverse(len));
    let mut scratch =
        vec![Complex::new(0.0, 0.0); fwd.get_scratch_len().max(inv.get_scratch_len())];
    let mut signal = fwd.make_input_vec();
    let (mut xs, mut hs) = (fwd.make_output_vec(), fwd.make_output_vec());
    signal[..x.len()].copy_from_slice(x);
    fwd.process_with_scratch(&mut signal, &mut xs, &mut scratch)
        .expect("lengths from the plan");
    signal.fill(0.0);
    signal[..h.len()].copy_from_slice(h);
    fwd.process_with_scratch(&mut signal, &mut hs, &mut scratch)
        .expect("lengths from the plan");
    for (a, b) in xs.iter_mut().zip(&hs) {
        *a *= b;
    }
    drop(hs);
    inverse_into(&*inv, &mut xs, &mut signal, &mut scratch);
    signal.truncate(n);
    signal
}

/// `x` band-passed to \[lo, hi\] Hz (bins outside set to zero; periodic extension, so the
/// signal should start and end near zero, as a faded span does), at `fs`.
pub fn band_pass(x: &[f64], fs: f64, band_hz: [f64; 2]) -> Vec<f64> {
    let len = x.len();
    let mut s = rfft(x, len);
    for (j, c) in s.iter_mut().enumerate() {
        let f = j as f64 * fs / len as f64;
        if f < band_hz[0] || f > band_hz[1] {
            *c = Complex::new(0.0, 0.0);
        }
    }
    irfft(&s, len)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn convolution_by_fft_equals_the_direct_sum() {
        let x: Vec<f64> = (0..37).map(|k| ((k * 7 % 11) as f64) - 5.0).collect();
        let h = [0.5, -1.0, 0.25, 2.0];
        let y = convolve(&x, &h);
        assert_eq!(y.len(), 40);
        for (k, yk) in y.iter().enumerate() {
            let direct: f64 = (0..h.len())
                .filter(|&j| k >= j && k - j < x.len())
                .map(|j| h[j] * x[k - j])
                .sum();
            assert!((yk - direct).abs() < 1e-12, "{k}");
        }
    }

    #[test]
    fn the_band_pass_keeps_a_tone_inside_and_removes_one_outside() {
        let fs = 8000.0;
        let n = 8000;
        let w = |f: f64, k: usize| (2.0 * std::f64::consts::PI * f * k as f64 / fs).sin();
        let x: Vec<f64> = (0..n).map(|k| w(500.0, k) + w(3000.0, k)).collect();
        let y = band_pass(&x, fs, [100.0, 1000.0]);
        for (k, yk) in y.iter().enumerate() {
            assert!((yk - w(500.0, k)).abs() < 1e-9);
        }
    }
}
