//! Least-squares line fitting, shared by the velocity estimators
//! (thesis §4.3.1.2).

/// Slope of the least-squares line through (t, v); `None` when t is constant.
pub fn slope(t: &[f64], v: &[f64]) -> Option<f64> {
    let n = t.len().min(v.len());
    if n < 2 {
        return None;
    }
    let mt = t[..n].iter().sum::<f64>() / n as f64;
    let mv = v[..n].iter().sum::<f64>() / n as f64;
    let (mut num, mut den) = (0.0, 0.0);
    for k in 0..n {
        num += (t[k] - mt) * (v[k] - mv);
        den += (t[k] - mt) * (t[k] - mt);
    }
    (den > 1e-12).then(|| num / den)
}

#[cfg(test)]
mod tests {
    #[test]
    fn slope_of_a_line() {
        assert_eq!(super::slope(&[0.0, 1.0, 2.0], &[1.0, 3.0, 5.0]), Some(2.0));
        assert_eq!(super::slope(&[1.0, 1.0], &[0.0, 1.0]), None);
    }
}
