//! Small dense linear algebra on stack buffers: the LM normal equations and singular values.

// Index loops read like the textbook factorisations they implement (rows, columns and pivots of
// the same matrices); `!(d > 0.0)` is deliberate: it also rejects a NaN pivot.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

use crate::MAX_DOF;

/// Scratch space for the LM normal equations, reused across iterations so the solver never
/// clears more than the `n × n` block it uses.
pub(crate) struct NormalEquations {
    a: [[f64; MAX_DOF]; MAX_DOF],
    b: [f64; MAX_DOF],
}

impl NormalEquations {
    pub(crate) fn new() -> Self {
        Self {
            a: [[0.0; MAX_DOF]; MAX_DOF],
            b: [0.0; MAX_DOF],
        }
    }

    /// Solves `(JᵀJ + λI) x = Jᵀe` for the `n` columns of `j` (each `[f64; 6]`) by an `LDLᵀ`
    /// factorisation.
    /// `λ > 0` keeps the matrix positive definite. Returns `None` if the factorisation breaks
    /// down (only possible with non-finite input).
    ///
    /// Chains of up to 8 joints take a version compiled for their exact size (the loops unroll
    /// and lose their bounds checks: the LM solve is a third of an IK call otherwise); the
    /// arithmetic is the same, in the same order, so the results are bit-identical.
    pub(crate) fn solve(
        &mut self,
        j: &[[f64; 6]],
        e: &[f64; 6],
        lambda: f64,
        x: &mut [f64; MAX_DOF],
    ) -> Option<()> {
        macro_rules! fixed {
            ($($n:literal)*) => {
                match j.len() {
                    $($n => {
                        let j: &[[f64; 6]; $n] = j.try_into().ok()?;
                        let solution = solve_fixed::<$n>(j, e, lambda)?;
                        x[..$n].copy_from_slice(&solution);
                        return Some(());
                    })*
                    _ => {}
                }
            };
        }
        fixed!(1 2 3 4 5 6 7 8);
        self.solve_any(j, e, lambda, x)
    }

    fn solve_any(
        &mut self,
        j: &[[f64; 6]],
        e: &[f64; 6],
        lambda: f64,
        x: &mut [f64; MAX_DOF],
    ) -> Option<()> {
        let n = j.len();
        let (a, b) = (&mut self.a, &mut self.b);
        for r in 0..n {
            for c in 0..=r {
                let mut s = 0.0;
                for k in 0..6 {
                    s += j[r][k] * j[c][k];
                }
                a[r][c] = s;
            }
            a[r][r] += lambda;
            let mut s = 0.0;
            for k in 0..6 {
                s += j[r][k] * e[k];
            }
            b[r] = s;
        }
        let mut inv_d = [0.0f64; MAX_DOF];
        // A = L D Lᵀ in place: L (unit) below the diagonal, D on it.
        for c in 0..n {
            let mut d = a[c][c];
            for k in 0..c {
                d -= a[c][k] * a[c][k] * a[k][k];
            }
            if !(d > 0.0) {
                return None;
            }
            a[c][c] = d;
            inv_d[c] = 1.0 / d;
            for r in c + 1..n {
                let mut s = a[r][c];
                for k in 0..c {
                    s -= a[r][k] * a[c][k] * a[k][k];
                }
                a[r][c] = s * inv_d[c];
            }
        }
        // L y = b; z = D⁻¹ y; Lᵀ x = z.
        for r in 0..n {
            let mut s = b[r];
            for k in 0..r {
                s -= a[r][k] * x[k];
            }
            x[r] = s;
        }
        for r in 0..n {
            x[r] *= inv_d[r];
        }
        for r in (0..n).rev() {
            let mut s = x[r];
            for k in r + 1..n {
                s -= a[k][r] * x[k];
            }
            x[r] = s;
        }
        Some(())
    }
}

/// [`NormalEquations::solve`] for exactly `N` joints: the same arithmetic as the general
/// version, in the same order.
fn solve_fixed<const N: usize>(j: &[[f64; 6]; N], e: &[f64; 6], lambda: f64) -> Option<[f64; N]> {
    let mut a = [[0.0f64; N]; N];
    let mut b = [0.0f64; N];
    // JᵀJ a row at a time with one accumulator per column: every entry still sums over k in
    // ascending order from 0 (so the bits equal the general version's), but the columns are
    // independent and vectorise.
    for r in 0..N {
        let mut row = [0.0f64; N];
        for k in 0..6 {
            let jr = j[r][k];
            for (acc, jc) in row.iter_mut().zip(j) {
                *acc += jr * jc[k];
            }
        }
        a[r][..=r].copy_from_slice(&row[..=r]);
        a[r][r] += lambda;
        let mut s = 0.0;
        for k in 0..6 {
            s += j[r][k] * e[k];
        }
        b[r] = s;
    }
    // LDLᵀ: one division per column, no square roots (the factorisation's dependency chain of
    // divisions and roots was most of an LM update's time).
    let mut inv_d = [0.0f64; N];
    for c in 0..N {
        let mut d = a[c][c];
        for k in 0..c {
            d -= a[c][k] * a[c][k] * a[k][k];
        }
        if !(d > 0.0) {
            return None;
        }
        a[c][c] = d;
        inv_d[c] = 1.0 / d;
        for r in c + 1..N {
            let mut s = a[r][c];
            for k in 0..c {
                s -= a[r][k] * a[c][k] * a[k][k];
            }
            a[r][c] = s * inv_d[c];
        }
    }
    let mut x = [0.0f64; N];
    for r in 0..N {
        let mut s = b[r];
        for k in 0..r {
            s -= a[r][k] * x[k];
        }
        x[r] = s;
    }
    for r in 0..N {
        x[r] *= inv_d[r];
    }
    for r in (0..N).rev() {
        let mut s = x[r];
        for k in r + 1..N {
            s -= a[k][r] * x[k];
        }
        x[r] = s;
    }
    Some(x)
}

/// Lower-triangular Cholesky factor of the leading `n × n` block, in place. `false` when the
/// block is not (numerically) positive definite.
fn cholesky_in_place(a: &mut [[f64; MAX_DOF]; MAX_DOF], n: usize) -> bool {
    for c in 0..n {
        let mut d = a[c][c];
        for k in 0..c {
            d -= a[c][k] * a[c][k];
        }
        if !(d > 0.0) {
            return false;
        }
        let d = d.sqrt();
        a[c][c] = d;
        for r in c + 1..n {
            let mut s = a[r][c];
            for k in 0..c {
                s -= a[r][k] * a[c][k];
            }
            a[r][c] = s / d;
        }
    }
    true
}

/// Whether the smallest singular value of a `6 × n` matrix (columns `columns`) is at most
/// `threshold`.
///
/// A cheap certificate settles almost every call: with `G` the smaller Gram matrix (`JᵀJ` or
/// `JJᵀ`, `k × k`), `σ_min² = λ_min(G) ≥ det G / tr(G)^(k−1)`, and `det G` comes from a
/// Cholesky factorisation. When that bound clears the threshold by far more than the
/// factorisation's round-off, the answer is "no"; otherwise the singular values are computed
/// exactly ([`singular_values`]).
pub fn min_singular_value_at_most(columns: &[[f64; 6]], threshold: f64) -> bool {
    let n = columns.len();
    if n == 0 {
        return true;
    }
    let k = n.min(6);
    let mut g = [[0.0f64; MAX_DOF]; MAX_DOF];
    for r in 0..k {
        for c in 0..=r {
            let mut s = 0.0;
            if n <= 6 {
                for i in 0..6 {
                    s += columns[r][i] * columns[c][i];
                }
            } else {
                for col in columns {
                    s += col[r] * col[c];
                }
            }
            g[r][c] = s;
        }
    }
    let trace: f64 = (0..k).map(|i| g[i][i]).sum();
    if cholesky_in_place(&mut g, k) && trace.is_finite() {
        let det: f64 = (0..k).map(|i| g[i][i] * g[i][i]).product();
        let lambda_bound = det / trace.powi(k as i32 - 1);
        // Round-off of the factorisation perturbs eigenvalues by about k·ε·tr(G).
        let noise = 1e3 * k as f64 * f64::EPSILON * trace;
        if lambda_bound > threshold * threshold && lambda_bound > noise {
            return false;
        }
    }
    singular_values(columns, 6)
        .last()
        .is_none_or(|&s| s <= threshold)
}

/// Singular values of a `rows × cols` matrix given column by column (`columns[c][r]`), by
/// one-sided Jacobi rotations (accurate for small singular values). Returns `min(rows, cols)`
/// values in descending order. At most 6 rows and [`MAX_DOF`] columns.
pub fn singular_values(columns: &[[f64; 6]], rows: usize) -> Vec<f64> {
    let cols = columns.len();
    let rows = rows.min(6);
    // Orthogonalise the columns of the matrix with fewer columns (A or Aᵀ): their norms are the
    // singular values and there are exactly min(rows, cols) of them.
    let (k, len) = if cols <= rows {
        (cols, rows)
    } else {
        (rows, cols)
    };
    let mut m = [[0.0f64; MAX_DOF]; MAX_DOF];
    for (c, column) in columns.iter().enumerate() {
        for r in 0..rows {
            if cols <= rows {
                m[c][r] = column[r];
            } else {
                m[r][c] = column[r];
            }
        }
    }
    for _sweep in 0..60 {
        let mut rotated = false;
        for p in 0..k {
            for q in p + 1..k {
                let (mut alpha, mut beta, mut gamma) = (0.0, 0.0, 0.0);
                for i in 0..len {
                    alpha += m[p][i] * m[p][i];
                    beta += m[q][i] * m[q][i];
                    gamma += m[p][i] * m[q][i];
                }
                if gamma == 0.0 || gamma.abs() <= f64::EPSILON * (alpha * beta).sqrt() {
                    continue;
                }
                rotated = true;
                let zeta = (beta - alpha) / (2.0 * gamma);
                let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                let c = 1.0 / (1.0 + t * t).sqrt();
                let s = c * t;
                for i in 0..len {
                    let (x, y) = (m[p][i], m[q][i]);
                    m[p][i] = c * x - s * y;
                    m[q][i] = s * x + c * y;
                }
            }
        }
        if !rotated {
            break;
        }
    }
    let mut values: Vec<f64> = (0..k)
        .map(|c| m[c][..len].iter().map(|v| v * v).sum::<f64>().sqrt())
        .collect();
    values.sort_by(|a, b| b.total_cmp(a));
    values
}

#[cfg(test)]
mod tests {
    use super::*;
    use wasm_bindgen_test::wasm_bindgen_test;

    #[wasm_bindgen_test(unsupported = test)]
    fn solve_matches_a_hand_example() {
        // J = I (first 3 columns of 6x6 identity), λ = 1: (I + I) x = e → x = e / 2.
        let j = [
            [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
        ];
        let e = [2.0, 4.0, 6.0, 1.0, 1.0, 1.0];
        let mut x = [0.0; MAX_DOF];
        NormalEquations::new().solve(&j, &e, 1.0, &mut x).unwrap();
        for (got, want) in x[..3].iter().zip([1.0, 2.0, 3.0]) {
            assert!((got - want).abs() < 1e-15, "{got} vs {want}");
        }
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn fixed_size_solves_equal_the_general_one_bit_for_bit() {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut ne = NormalEquations::new();
        for n in 1..=9 {
            for _ in 0..200 {
                let j: Vec<[f64; 6]> = (0..n).map(|_| core::array::from_fn(|_| next())).collect();
                let e: [f64; 6] = core::array::from_fn(|_| next());
                let lambda = 1e-4 + next().abs();
                let (mut fixed, mut any) = ([0.0; MAX_DOF], [0.0; MAX_DOF]);
                ne.solve(&j, &e, lambda, &mut fixed).unwrap();
                ne.solve_any(&j, &e, lambda, &mut any).unwrap();
                assert_eq!(fixed.map(f64::to_bits), any.map(f64::to_bits), "n = {n}");
            }
        }
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn singular_values_of_a_diagonal_and_a_rank_deficient_matrix() {
        let cols = [
            [3.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, 2.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        ];
        assert_eq!(singular_values(&cols, 6), vec![3.0, 2.0, 0.0]);
        // 6 × 7: seven columns, six singular values.
        let mut wide = [[0.0; 6]; 7];
        for (c, col) in wide.iter_mut().enumerate().take(6) {
            col[c] = (c + 1) as f64;
        }
        wide[6] = [1.0, 1.0, 0.0, 0.0, 0.0, 0.0];
        let s = singular_values(&wide, 6);
        assert_eq!(s.len(), 6);
        assert!(s.iter().all(|&v| v > 0.5));
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn the_singularity_certificate_agrees_with_the_singular_values() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for n in [3usize, 4, 6, 7] {
            for trial in 0..2000 {
                let mut cols: Vec<[f64; 6]> =
                    (0..n).map(|_| core::array::from_fn(|_| next())).collect();
                // Make some of them (nearly) rank deficient.
                if trial % 3 == 0 {
                    let scale = [0.0, 1e-12, 1e-9, 1e-6][trial % 4];
                    let (a, b) = (cols[0], cols[1 % n]);
                    cols[n - 1] =
                        core::array::from_fn(|i| 0.3 * a[i] - 0.7 * b[i] + scale * next());
                }
                for threshold in [1e-10, 1e-8] {
                    let exact = singular_values(&cols, 6)
                        .last()
                        .is_none_or(|&s| s <= threshold);
                    assert_eq!(
                        min_singular_value_at_most(&cols, threshold),
                        exact,
                        "n {n} trial {trial}"
                    );
                }
            }
        }
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn tiny_singular_values_are_resolved() {
        // Two columns at an angle of 1e-12: σ_min ≈ 1e-12 · |a|.
        let a = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let b = [1.0, 1e-12, 0.0, 0.0, 0.0, 0.0];
        let s = singular_values(&[a, b], 6);
        assert!((s[1] - 1e-12 / 2f64.sqrt()).abs() < 1e-20, "{s:?}");
    }
}
