//! Small dense linear algebra on fixed-size arrays, for emitted code: no allocation, no `std`.

/// Solve A x = b in place by Gaussian elimination with partial pivoting: on success `b` holds
/// x and the function returns `true`; it returns `false` (leaving `a` and `b` scrambled) if a
/// pivot is below `1e-13` times the largest entry of A, i.e. A is singular to working precision,
/// or if an entry is not finite.
pub fn solve<const K: usize>(a: &mut [[f64; K]; K], b: &mut [f64; K]) -> bool {
    let mut scale = 0.0f64;
    for row in a.iter() {
        for &x in row {
            if !x.is_finite() {
                return false;
            }
            scale = scale.max(x.abs());
        }
    }
    let tiny = 1e-13 * scale;
    for col in 0..K {
        let mut piv = col;
        for r in col + 1..K {
            if a[r][col].abs() > a[piv][col].abs() {
                piv = r;
            }
        }
        if a[piv][col].abs() <= tiny || a[piv][col].is_nan() {
            return false;
        }
        a.swap(col, piv);
        b.swap(col, piv);
        let (pivot_row, pivot_b) = (a[col], b[col]);
        for (row, br) in a.iter_mut().zip(b.iter_mut()).skip(col + 1) {
            let f = row[col] / pivot_row[col];
            if f != 0.0 {
                for (x, p) in row.iter_mut().zip(pivot_row.iter()).skip(col) {
                    *x -= f * p;
                }
                *br -= f * pivot_b;
            }
        }
    }
    for col in (0..K).rev() {
        let tail: f64 = a[col]
            .iter()
            .zip(b.iter())
            .skip(col + 1)
            .map(|(x, y)| x * y)
            .sum();
        b[col] = (b[col] - tail) / a[col][col];
    }
    b.iter().all(|x| x.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_and_refuses_singular() {
        let mut a = [[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [3.0, 0.0, 1.0]];
        let x = [1.0, -2.0, 0.5];
        let mut b = [0.0; 3];
        for i in 0..3 {
            b[i] = (0..3).map(|j| a[i][j] * x[j]).sum();
        }
        assert!(solve(&mut a, &mut b));
        for i in 0..3 {
            assert!((b[i] - x[i]).abs() < 1e-14);
        }
        let mut s = [[1.0, 2.0], [2.0, 4.0]];
        let mut c = [1.0, 2.0];
        assert!(!solve(&mut s, &mut c));
        let mut n = [[f64::NAN]];
        assert!(!solve(&mut n, &mut [1.0]));
    }
}
