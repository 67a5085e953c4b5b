//! Banded LU factorisation without pivoting (Golub & Van Loan, *Matrix Computations*, Alg. 4.3.1),
//! for the 9-point stencil of the stream-function solve. Unknowns are ordered row-fastest, so the
//! half-bandwidth is one column of unknowns plus one. The Laplace operator on the boundary-fitted
//! grid is diagonally dominant enough that no pivoting is needed (checked by the solver's tests).

// Index loops mirror the equations' subscripts.
#![allow(clippy::needless_range_loop)]

/// Square matrix of order `n` with `kl` sub- and `ku` super-diagonals, stored row-wise:
/// entry (i, j) lives at `i * (kl + ku + 1) + (j + kl - i)`.
pub struct BandMatrix {
    n: usize,
    kl: usize,
    ku: usize,
    a: Vec<f64>,
}

impl BandMatrix {
    pub fn zeros(n: usize, kl: usize, ku: usize) -> Self {
        Self {
            n,
            kl,
            ku,
            a: vec![0.0; n * (kl + ku + 1)],
        }
    }

    #[inline]
    fn idx(&self, i: usize, j: usize) -> usize {
        debug_assert!(j + self.kl >= i && j <= i + self.ku);
        i * (self.kl + self.ku + 1) + (j + self.kl - i)
    }

    /// `A[i][j] += v`.
    #[inline]
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        let k = self.idx(i, j);
        self.a[k] += v;
    }

    /// Factorise in place (L unit lower, U upper) and solve `A x = b`, overwriting `b` with `x`.
    /// Returns `false` on a zero pivot.
    pub fn factor_solve(&mut self, b: &mut [f64]) -> bool {
        let (n, kl, ku) = (self.n, self.kl, self.ku);
        let w = kl + ku + 1;
        for k in 0..n {
            let piv = self.a[k * w + kl];
            if piv.abs() < 1e-300 || !piv.is_finite() {
                return false;
            }
            let inv = 1.0 / piv;
            let imax = (k + kl).min(n - 1);
            let jmax = (k + ku).min(n - 1);
            for i in k + 1..=imax {
                let ik = i * w + (k + kl - i);
                let l = self.a[ik] * inv;
                if l == 0.0 {
                    continue;
                }
                self.a[ik] = l;
                // Row i minus l times row k, columns k+1..=jmax (both rows share the offset shift).
                let (rk, ri) = (k * w + kl - k, i * w + kl - i);
                for j in k + 1..=jmax {
                    self.a[ri + j] -= l * self.a[rk + j];
                }
                b[i] -= l * b[k];
            }
        }
        for k in (0..n).rev() {
            let rk = k * w + kl - k;
            let jmax = (k + ku).min(n - 1);
            let mut s = b[k];
            for j in k + 1..=jmax {
                s -= self.a[rk + j] * b[j];
            }
            b[k] = s / self.a[rk + k];
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_tridiagonal_poisson_problem() {
        // -x'' = 2 on (0,1), x(0)=x(1)=0 -> x = t(1-t); 2nd-order FD is exact for a quadratic.
        let n = 49;
        let h = 1.0 / (n + 1) as f64;
        let mut m = BandMatrix::zeros(n, 1, 1);
        let mut b = vec![2.0 * h * h; n];
        for i in 0..n {
            m.add(i, i, 2.0);
            if i > 0 {
                m.add(i, i - 1, -1.0);
            }
            if i + 1 < n {
                m.add(i, i + 1, -1.0);
            }
        }
        assert!(m.factor_solve(&mut b));
        for (i, x) in b.iter().enumerate() {
            let t = (i + 1) as f64 * h;
            assert!((x - t * (1.0 - t)).abs() < 1e-12);
        }
    }
}
