//! Quadrature: the weights of an interpolatory rule on [0, 1] from its nodes (the moment
//! equations; e.g. Press et al., *Numerical Recipes*, 3rd ed., §4.6).

/// Quadrature weights w_j with Σ_j w_j g(o_j) = ∫₀¹ g for polynomials g of degree < n (the
/// moment equations Σ_j w_j o_j^m = 1/(m+1), solved by Gaussian elimination with pivoting).
pub fn interval_weights(offsets: &[f64]) -> Vec<f64> {
    let n = offsets.len();
    let mut a = vec![vec![0.0; n + 1]; n];
    for (m, row) in a.iter_mut().enumerate() {
        for j in 0..n {
            row[j] = offsets[j].powi(m as i32);
        }
        row[n] = 1.0 / (m as f64 + 1.0);
    }
    for col in 0..n {
        let piv = (col..n).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs())).unwrap_or(col);
        a.swap(col, piv);
        let pivot_row = a[col].clone();
        for (r, row) in a.iter_mut().enumerate() {
            if r != col {
                let f = row[col] / pivot_row[col];
                for (v, pv) in row[col..].iter_mut().zip(&pivot_row[col..]) {
                    *v -= f * pv;
                }
            }
        }
    }
    (0..n).map(|j| a[j][n] / a[j][j]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The six-point interval rule on nodes −2 … 3 is (11, −93, 802, 802, −93, 11)/1440 (the
    /// fourth-order "middle interval" formula), and every rule integrates its polynomials exactly.
    #[test]
    fn interval_weights_are_the_textbook_rule() {
        let w = interval_weights(&[-2.0, -1.0, 0.0, 1.0, 2.0, 3.0]);
        let want = [11.0, -93.0, 802.0, 802.0, -93.0, 11.0].map(|v| v / 1440.0);
        for k in 0..6 {
            assert!((w[k] - want[k]).abs() < 1e-15, "{w:?}");
        }
        // Simpson's rule on nodes 0, ½, 1.
        let s = interval_weights(&[0.0, 0.5, 1.0]);
        for (got, want) in s.iter().zip([1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0]) {
            assert!((got - want).abs() < 1e-15, "{s:?}");
        }
        // exact for degree < n on uneven nodes
        let nodes = [-0.7, 0.1, 0.35, 0.9, 1.6];
        let w = interval_weights(&nodes);
        for m in 0..5 {
            let sum: f64 = w.iter().zip(&nodes).map(|(w, o)| w * o.powi(m)).sum();
            assert!((sum - 1.0 / (m as f64 + 1.0)).abs() < 1e-13, "degree {m}: {sum}");
        }
    }
}
