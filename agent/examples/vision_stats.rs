use touchline_agent::vision::yuv_image::rgb_to_yuv;
fn pct(v: &mut Vec<f64>, p: &[f64]) -> Vec<i64> {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    p.iter().map(|q| v[((v.len() - 1) as f64 * q) as usize] as i64).collect()
}
fn main() {
    for name in ["00096", "00104", "00122", "00123", "00131", "00133", "00136", "00148"] {
        let rgb = std::fs::read(format!("/tmp/nao/hulks_{name}.rgb")).unwrap();
        let mask = std::fs::read(format!("/tmp/nao/hulks_{name}.mask")).unwrap();
        for (label, col) in
            [("field", [245u8, 41, 5]), ("line", [70, 199, 10]), ("robot", [10, 193, 199]), ("bg", [45, 10, 199])]
        {
            let (mut y, mut u, mut v, mut ang, mut mag) = (vec![], vec![], vec![], vec![], vec![]);
            for i in 0..640 * 480 {
                if mask[3 * i..3 * i + 3] == col {
                    let p = rgb_to_yuv([rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]]);
                    y.push(p[0] as f64);
                    u.push(p[1] as f64);
                    v.push(p[2] as f64);
                    let (cu, cv) = (p[1] as f64 - 128.0, p[2] as f64 - 128.0);
                    ang.push(cv.atan2(cu).to_degrees());
                    mag.push(cu.hypot(cv));
                }
            }
            if y.is_empty() {
                continue;
            }
            let q = [0.02, 0.1, 0.5, 0.9, 0.98];
            println!(
                "{name} {label:6} n={:6} Y{:?} U{:?} V{:?} ang{:?} mag{:?}",
                y.len(),
                pct(&mut y, &q),
                pct(&mut u, &q),
                pct(&mut v, &q),
                pct(&mut ang, &q),
                pct(&mut mag, &q)
            );
        }
    }
}
