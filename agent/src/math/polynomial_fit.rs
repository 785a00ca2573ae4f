//! Least-squares polynomial fitting by the normal equations, solved by
//! Gaussian elimination with partial pivoting: the thesis fits polynomials
//! to calibration measurements (§4.3.1.1 for σ(d), §4.3.3.3 for the frontal
//! camera's width→distance relation) and a ballistic path to flying-ball
//! detections (§4.3.3.5).

/// Coefficients `c[0..=degree]` of the polynomial Σ c_k·x^k nearest to the
/// points in the least-squares sense; `None` with too few distinct points.
pub fn fit_polynomial(xs: &[f64], ys: &[f64], degree: usize) -> Option<Vec<f64>> {
    let n = xs.len().min(ys.len());
    let terms = degree + 1;
    if n < terms {
        return None;
    }
    // Scale x to about unit size so that high powers stay well conditioned.
    let scale = xs[..n].iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let scale = if scale > 0.0 { scale } else { 1.0 };
    let mut normal = vec![vec![0.0; terms]; terms];
    let mut rhs = vec![0.0; terms];
    let mut powers = vec![0.0; 2 * terms - 1];
    for k in 0..n {
        let x = xs[k] / scale;
        let mut p = 1.0;
        for slot in powers.iter_mut() {
            *slot = p;
            p *= x;
        }
        for i in 0..terms {
            rhs[i] += powers[i] * ys[k];
            for j in 0..terms {
                normal[i][j] += powers[i + j];
            }
        }
    }
    let scaled = solve(normal, rhs)?;
    Some(scaled.iter().enumerate().map(|(k, c)| c / scale.powi(k as i32)).collect())
}

/// The polynomial Σ c_k·x^k at `x` (Horner).
pub fn eval_polynomial(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, ck| acc * x + ck)
}

/// Solves `a·x = b`; `None` when `a` is singular.
pub fn solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    let magnitude = a.iter().flatten().fold(0.0_f64, |m, v| m.max(v.abs()));
    let tiny = magnitude * 1e-12;
    for col in 0..n {
        let pivot = (col..n).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[pivot][col].abs() <= tiny {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        let (done, rest) = a.split_at_mut(col + 1);
        let pivot_row = &done[col];
        for (offset, row) in rest.iter_mut().enumerate() {
            let factor = row[col] / pivot_row[col];
            for (x, p) in row[col..].iter_mut().zip(&pivot_row[col..]) {
                *x -= factor * p;
            }
            b[col + 1 + offset] -= factor * b[col];
        }
    }
    let mut x = vec![0.0; n];
    for row in (0..n).rev() {
        let rest: f64 = (row + 1..n).map(|k| a[row][k] * x[k]).sum();
        x[row] = (b[row] - rest) / a[row][row];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_an_exact_cubic_at_pixel_scale() {
        let c = [12.0, -0.3, 2.5e-3, -8.0e-6];
        let xs: Vec<f64> = (10..=120).map(|w| w as f64).collect();
        let ys: Vec<f64> = xs.iter().map(|&x| eval_polynomial(&c, x)).collect();
        let fit = fit_polynomial(&xs, &ys, 3).unwrap();
        for (got, want) in fit.iter().zip(c) {
            assert!((got - want).abs() <= 1e-6 * want.abs(), "{fit:?}");
        }
    }

    #[test]
    fn a_line_through_noisy_points_and_degenerate_input() {
        let xs = [0.0, 1.0, 2.0, 3.0];
        let ys = [1.1, 2.9, 5.1, 6.9];
        let fit = fit_polynomial(&xs, &ys, 1).unwrap();
        assert!((fit[1] - 1.96).abs() < 1e-9 && (fit[0] - 1.06).abs() < 1e-9, "{fit:?}");
        assert_eq!(fit_polynomial(&[1.0, 1.0, 1.0], &[0.0, 1.0, 2.0], 1), None);
        assert_eq!(fit_polynomial(&[1.0], &[0.0], 1), None);
    }
}
