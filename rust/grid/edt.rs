//! Distance transforms of a binary grid, in cells: the exact Euclidean one (Meijster, Roerdink and
//! Hesselink's separable linear-time algorithm, in integer arithmetic) and the two-pass chamfer mask
//! transforms of the thesis (§8.1) with Euclidean 3×3 and 5×5 masks.
//!
//! Every function takes a row-major `occupied` slice (`true` = obstacle, the feature pixels) of
//! `rows × cols` cells and returns, for every cell, the distance from its centre to the centre of the
//! nearest occupied cell (0 on occupied cells). With no occupied cell at all every distance is
//! `f64::INFINITY`.

use rayon::prelude::*;

use crate::CoreError;

/// Which distance transform [`distance_transform`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DtMethod {
    /// Exact Euclidean distance (Meijster et al.), parallel over columns then rows.
    Exact,
    /// Two-pass chamfer transform, 3×3 mask with local distances 1 and √2 (never below the exact
    /// distance, at most 8.24 % above it).
    Chamfer3,
    /// Two-pass chamfer transform, 5×5 mask with local distances 1, √2 and √5 (never below the
    /// exact distance, at most 2.75 % above it).
    Chamfer5,
}

impl DtMethod {
    /// Parses the names the Python API uses: `exact`, `chamfer3`, `chamfer5`.
    pub fn from_name(name: &str) -> Result<DtMethod, CoreError> {
        match name {
            "exact" => Ok(DtMethod::Exact),
            "chamfer3" => Ok(DtMethod::Chamfer3),
            "chamfer5" => Ok(DtMethod::Chamfer5),
            other => Err(CoreError::InvalidInput(format!(
                "unknown distance transform method {other:?}; expected \"exact\", \"chamfer3\" or \"chamfer5\""
            ))),
        }
    }
}

/// Largest relative overestimate of the 3×3 chamfer (1, √2) against the Euclidean distance:
/// `sqrt(4 - 2√2) - 1`, reached at 22.5°.
pub const CHAMFER3_MAX_RELATIVE_ERROR: f64 = 0.082_392_200_292_393_8;
/// Largest relative overestimate of the 5×5 chamfer (1, √2, √5) against the Euclidean distance:
/// `sqrt(10 - 4√5) - 1`, reached at the direction (1, √5 - 2), between the mask vectors (1, 0) and (2, 1).
pub const CHAMFER5_MAX_RELATIVE_ERROR: f64 = 0.027_486_296_746_015_4;

fn check_shape(occupied: &[bool], rows: usize, cols: usize) -> Result<(), CoreError> {
    if rows.checked_mul(cols) != Some(occupied.len()) {
        return Err(CoreError::Shape(format!(
            "occupancy has {} cells, not rows × cols = {rows} × {cols}",
            occupied.len()
        )));
    }
    // Squared distances of up to (rows + cols)^2 must fit comfortably in i64 and index maths in i64.
    if rows > (1 << 24) || cols > (1 << 24) {
        return Err(CoreError::InvalidInput(format!("grid of {rows} × {cols} cells is too large")));
    }
    Ok(())
}

/// Runs the chosen transform; distances in cells.
pub fn distance_transform(
    occupied: &[bool],
    rows: usize,
    cols: usize,
    method: DtMethod,
) -> Result<Vec<f64>, CoreError> {
    match method {
        DtMethod::Exact => exact_edt(occupied, rows, cols),
        DtMethod::Chamfer3 => chamfer(occupied, rows, cols, Mask::M3),
        DtMethod::Chamfer5 => chamfer(occupied, rows, cols, Mask::M5),
    }
}

/// Exact squared Euclidean distance transform, in cells²; `u64::MAX` everywhere when nothing is occupied.
pub fn exact_edt_squared(occupied: &[bool], rows: usize, cols: usize) -> Result<Vec<u64>, CoreError> {
    check_shape(occupied, rows, cols)?;
    exact_edt_with(occupied, rows, cols, u64::MAX, vec![0u64; rows * cols], |d2| d2 as u64)
}

/// Exact Euclidean distance transform, in cells.
pub fn exact_edt(occupied: &[bool], rows: usize, cols: usize) -> Result<Vec<f64>, CoreError> {
    check_shape(occupied, rows, cols)?;
    exact_edt_with(occupied, rows, cols, f64::INFINITY, vec![0f64; rows * cols], |d2| (d2 as f64).sqrt())
}

/// The exact transform, each squared distance mapped through `map` into `out` (which has `rows × cols`
/// elements; a zeroed allocation from the caller costs no memset), or `none` everywhere when nothing is
/// occupied.
fn exact_edt_with<T, F>(
    occupied: &[bool],
    rows: usize,
    cols: usize,
    none: T,
    mut out: Vec<T>,
    map: F,
) -> Result<Vec<T>, CoreError>
where
    T: Copy + Send + Sync,
    F: Fn(i64) -> T + Sync,
{
    let n = rows * cols;
    if n == 0 {
        return Ok(Vec::new());
    }
    // A column without any occupied cell gets `far` as its vertical distance: far² exceeds every real
    // squared distance in the grid, so such a column never wins a row's minimum while the row sees any
    // column that has an obstacle (and with at least one obstacle, every row does).
    if !occupied.iter().any(|&o| o) {
        out.fill(none);
        return Ok(out);
    }
    let far = (rows + cols) as u32;

    // Phase 1: g[r][c] = vertical distance from (r, c) to the nearest occupied cell in column c.
    // Row-major data, so each thread sweeps down and up a band of whole columns.
    let mut g = vec![0u32; n];
    let threads = rayon::current_num_threads().max(1);
    let band = cols.div_ceil(threads * 4).max(64).min(cols);
    let bands: Vec<(usize, usize)> = (0..cols).step_by(band).map(|c0| (c0, (c0 + band).min(cols))).collect();
    {
        let g_addr = g.as_mut_ptr() as usize;
        bands.par_iter().for_each(|&(c0, c1)| {
            // SAFETY: each band writes only the columns c0..c1 of every row, and bands are disjoint,
            // so no two threads touch the same element; `g` outlives the parallel loop.
            let g = unsafe { std::slice::from_raw_parts_mut(g_addr as *mut u32, n) };
            column_pass(occupied, g, rows, cols, c0, c1, far);
        });
    }

    // Phase 2: along each row, the lower envelope of the parabolas (x - i)^2 + g(i)^2.
    out.par_chunks_mut(cols).zip(g.par_chunks(cols)).for_each_init(
        || (vec![0i64; cols], vec![0u32; cols], vec![0u32; cols]),
        |(f, s, t), (out_row, g_row)| row_pass(g_row, f, s, t, |u, d2| out_row[u] = map(d2)),
    );
    Ok(out)
}

fn column_pass(occupied: &[bool], g: &mut [u32], rows: usize, cols: usize, c0: usize, c1: usize, far: u32) {
    // Downward sweep: distance to the nearest occupied cell at or above.
    for c in c0..c1 {
        g[c] = if occupied[c] { 0 } else { far };
    }
    for r in 1..rows {
        let (prev, cur) = g[(r - 1) * cols..(r + 1) * cols].split_at_mut(cols);
        let occ = &occupied[r * cols + c0..r * cols + c1];
        for ((cur, &prev), &o) in cur[c0..c1].iter_mut().zip(&prev[c0..c1]).zip(occ) {
            *cur = if o { 0 } else { (prev + 1).min(far) };
        }
    }
    // Upward sweep: or below.
    for r in (0..rows.saturating_sub(1)).rev() {
        let (cur, next) = g[r * cols..(r + 2) * cols].split_at_mut(cols);
        for (cur, &next) in cur[c0..c1].iter_mut().zip(&next[c0..c1]) {
            let below = next + 1;
            if below < *cur {
                *cur = below;
            }
        }
    }
}

/// The lower envelope of the parabolas `(x - i)^2 + g(i)^2` along one row (Meijster's second phase), in
/// integers; `emit(x, squared distance)` for every x. `f`, `s`, `t` are scratch of the row's length.
fn row_pass(g: &[u32], f: &mut [i64], s: &mut [u32], t: &mut [u32], mut emit: impl FnMut(usize, i64)) {
    let m = g.len();
    assert!(f.len() >= m && s.len() >= m && t.len() >= m);
    for (f, &g) in f.iter_mut().zip(g) {
        *f = g as i64 * g as i64;
    }
    // SAFETY: every index below is < m (u < m, s[q] and t[q] hold values < m, 0 ≤ q < m), and the
    // slices are at least m long (asserted above).
    unsafe {
        let fv = |i: usize| *f.get_unchecked(i);
        // s[q]: the column whose parabola is the q-th segment of the envelope; t[q]: where that segment starts.
        let mut q: isize = 0;
        *s.get_unchecked_mut(0) = 0;
        *t.get_unchecked_mut(0) = 0;
        for u in 1..m {
            let fu = fv(u);
            let ui = u as i64;
            while q >= 0 {
                let sq = *s.get_unchecked(q as usize) as i64;
                let tq = *t.get_unchecked(q as usize) as i64;
                if (tq - sq) * (tq - sq) + fv(sq as usize) > (tq - ui) * (tq - ui) + fu {
                    q -= 1;
                } else {
                    break;
                }
            }
            if q < 0 {
                q = 0;
                *s.get_unchecked_mut(0) = u as u32;
            } else {
                let sq = *s.get_unchecked(q as usize) as i64;
                // First x at which u's parabola lies strictly below sq's: 1 + floor(separator). The
                // quotient of two integers below 2^53 in f64 is correctly rounded, and a non-integer
                // quotient n/d lies at least 1/d from the nearest integer, far more than an ulp, so the
                // floor is exact (and a floating division is much cheaper than an integer one).
                let num = ui * ui - sq * sq + fu - fv(sq as usize);
                let quot = num as f64 / (2 * (ui - sq)) as f64;
                let trunc = quot as i64; // toward zero; `f64::floor` would be a libm call here
                let w = 1 + trunc - ((trunc as f64) > quot) as i64;
                if w < m as i64 {
                    q += 1;
                    *s.get_unchecked_mut(q as usize) = u as u32;
                    *t.get_unchecked_mut(q as usize) = w as u32;
                }
            }
        }
        for u in (0..m).rev() {
            let sq = *s.get_unchecked(q as usize) as usize;
            let d = u as i64 - sq as i64;
            emit(u, d * d + fv(sq));
            if u == *t.get_unchecked(q as usize) as usize {
                q -= 1;
            }
        }
    }
}

#[derive(Clone, Copy)]
enum Mask {
    M3,
    M5,
}

/// Two-pass chamfer transform (thesis eq. 8.1): a forward pass (left to right, top to bottom) with the
/// half mask of already-visited neighbours, then a backward pass with the mirrored half.
fn chamfer(occupied: &[bool], rows: usize, cols: usize, mask: Mask) -> Result<Vec<f64>, CoreError> {
    check_shape(occupied, rows, cols)?;
    let n = rows * cols;
    let mut v: Vec<f64> = occupied.iter().map(|&o| if o { 0.0 } else { f64::INFINITY }).collect();
    if n == 0 {
        return Ok(v);
    }
    let s2 = std::f64::consts::SQRT_2;
    let s5 = 5f64.sqrt();
    // Offsets (dr, dc, cost) of the forward half mask; the backward half is their negation.
    let half: &[(isize, isize, f64)] = match mask {
        Mask::M3 => &[(0, -1, 1.0), (-1, -1, s2), (-1, 0, 1.0), (-1, 1, s2)],
        Mask::M5 => &[
            (0, -1, 1.0),
            (-1, -1, s2),
            (-1, 0, 1.0),
            (-1, 1, s2),
            (-1, -2, s5),
            (-1, 2, s5),
            (-2, -1, s5),
            (-2, 1, s5),
        ],
    };
    let (rows_i, cols_i) = (rows as isize, cols as isize);
    let relax = |v: &mut [f64], r: isize, c: isize, sign: isize| {
        let i = (r * cols_i + c) as usize;
        let mut best = v[i];
        if best == 0.0 {
            return;
        }
        for &(dr, dc, w) in half {
            let (rr, cc) = (r + sign * dr, c + sign * dc);
            if rr >= 0 && rr < rows_i && cc >= 0 && cc < cols_i {
                let cand = v[(rr * cols_i + cc) as usize] + w;
                if cand < best {
                    best = cand;
                }
            }
        }
        v[i] = best;
    };
    for r in 0..rows_i {
        for c in 0..cols_i {
            relax(&mut v, r, c, 1);
        }
    }
    for r in (0..rows_i).rev() {
        for c in (0..cols_i).rev() {
            relax(&mut v, r, c, -1);
        }
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64Mcg;

    fn brute_force_sq(occ: &[bool], rows: usize, cols: usize) -> Vec<u64> {
        let feats: Vec<(i64, i64)> =
            (0..rows * cols).filter(|&i| occ[i]).map(|i| ((i / cols) as i64, (i % cols) as i64)).collect();
        (0..rows * cols)
            .map(|i| {
                let (r, c) = ((i / cols) as i64, (i % cols) as i64);
                feats.iter().map(|&(fr, fc)| ((r - fr).pow(2) + (c - fc).pow(2)) as u64).min().unwrap_or(u64::MAX)
            })
            .collect()
    }

    fn random_grid(rng: &mut Pcg64Mcg, rows: usize, cols: usize, p: f64) -> Vec<bool> {
        (0..rows * cols).map(|_| rng.random_bool(p)).collect()
    }

    #[test]
    fn exact_matches_brute_force_on_random_grids() {
        let mut rng = Pcg64Mcg::seed_from_u64(3);
        for case in 0..300 {
            let rows = rng.random_range(1..40);
            let cols = rng.random_range(1..40);
            let p = [0.0, 0.002, 0.01, 0.05, 0.3, 0.9, 1.0][case % 7];
            let occ = random_grid(&mut rng, rows, cols, p);
            let got = exact_edt_squared(&occ, rows, cols).unwrap();
            assert_eq!(got, brute_force_sq(&occ, rows, cols), "case {case}: {rows}x{cols} p={p}");
        }
    }

    #[test]
    fn exact_handles_wide_and_tall_grids_in_parallel() {
        let mut rng = Pcg64Mcg::seed_from_u64(5);
        for &(rows, cols) in &[(3, 700), (700, 3), (1, 300), (300, 1), (130, 257)] {
            let occ = random_grid(&mut rng, rows, cols, 0.003);
            assert_eq!(exact_edt_squared(&occ, rows, cols).unwrap(), brute_force_sq(&occ, rows, cols));
        }
    }

    #[test]
    fn empty_and_full_grids() {
        let d = exact_edt(&[false; 12], 3, 4).unwrap();
        assert!(d.iter().all(|x| x.is_infinite()));
        let d = exact_edt(&[true; 12], 3, 4).unwrap();
        assert!(d.iter().all(|&x| x == 0.0));
        assert!(exact_edt(&[], 0, 5).unwrap().is_empty());
        for m in [DtMethod::Chamfer3, DtMethod::Chamfer5] {
            let d = distance_transform(&[false; 12], 3, 4, m).unwrap();
            assert!(d.iter().all(|x| x.is_infinite()));
        }
    }

    #[test]
    fn shape_mismatch_is_an_error() {
        assert!(matches!(exact_edt(&[false; 5], 2, 3), Err(CoreError::Shape(_))));
        assert!(matches!(distance_transform(&[false; 5], 2, 2, DtMethod::Chamfer3), Err(CoreError::Shape(_))));
        assert!(DtMethod::from_name("manhattan").is_err());
    }

    #[test]
    fn chamfer_stays_within_its_bounds() {
        let mut rng = Pcg64Mcg::seed_from_u64(8);
        for case in 0..60 {
            let rows = rng.random_range(1..50);
            let cols = rng.random_range(1..50);
            let occ = random_grid(&mut rng, rows, cols, [0.003, 0.02, 0.2][case % 3]);
            let exact = exact_edt(&occ, rows, cols).unwrap();
            for (m, bound) in
                [(DtMethod::Chamfer3, CHAMFER3_MAX_RELATIVE_ERROR), (DtMethod::Chamfer5, CHAMFER5_MAX_RELATIVE_ERROR)]
            {
                let ch = distance_transform(&occ, rows, cols, m).unwrap();
                for (&e, &c) in exact.iter().zip(&ch) {
                    if e.is_infinite() {
                        assert!(c.is_infinite());
                    } else {
                        assert!(c >= e - 1e-9 && c <= e * (1.0 + bound) + 1e-9, "{m:?}: exact {e} chamfer {c}");
                    }
                }
            }
        }
    }

    #[test]
    fn chamfer_bounds_are_tight() {
        // One obstacle in a big grid: the worst direction shows up, so the stated bounds are not loose.
        let n = 301;
        let mut occ = vec![false; n * n];
        occ[0] = true;
        let exact = exact_edt(&occ, n, n).unwrap();
        for (m, bound) in
            [(DtMethod::Chamfer3, CHAMFER3_MAX_RELATIVE_ERROR), (DtMethod::Chamfer5, CHAMFER5_MAX_RELATIVE_ERROR)]
        {
            let ch = distance_transform(&occ, n, n, m).unwrap();
            let worst = exact.iter().zip(&ch).skip(1).map(|(e, c)| c / e - 1.0).fold(0.0, f64::max);
            assert!(worst <= bound + 1e-12 && worst > bound * 0.98, "{m:?}: worst {worst} bound {bound}");
        }
    }
}
