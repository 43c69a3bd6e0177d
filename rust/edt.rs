//! Distance transforms of a binary grid, in cells: the exact Euclidean one (the separable linear-time
//! algorithm of Felzenszwalb–Huttenlocher and Meijster et al., entirely in integer arithmetic) and the
//! two-pass chamfer mask transforms of the thesis (§8.1) with Euclidean 3×3 and 5×5 masks.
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
    /// Exact Euclidean distance (separable: vertical distances, then the lower envelope of parabolas
    /// along each row), parallel over blocks of rows.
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
    // The envelope multiplies squared distances (up to (rows + cols)^2) by 2·cols: keep that in i64.
    if rows > (1 << 19) || cols > (1 << 19) {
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
    exact_edt_with(occupied, rows, cols, u64::MAX, |d2| d2 as u64)
}

/// Exact Euclidean distance transform, in cells.
pub fn exact_edt(occupied: &[bool], rows: usize, cols: usize) -> Result<Vec<f64>, CoreError> {
    check_shape(occupied, rows, cols)?;
    exact_edt_with(occupied, rows, cols, f64::INFINITY, f64::sqrt)
}

/// The exact transform, each squared distance mapped through `map`, or `none` everywhere when nothing is
/// occupied.
fn exact_edt_with<T, F>(occupied: &[bool], rows: usize, cols: usize, none: T, map: F) -> Result<Vec<T>, CoreError>
where
    T: Copy + Send + Sync,
    F: Fn(f64) -> T + Sync,
{
    let n = rows * cols;
    if n == 0 {
        return Ok(Vec::new());
    }
    // A column without any occupied cell gets `far` as its vertical distance: far² exceeds every real
    // squared distance in the grid, so such a column never wins a row's minimum while the row sees any
    // column that has an obstacle (and with at least one obstacle, every row does).
    if !occupied.iter().any(|&o| o) {
        return Ok(vec![none; n]);
    }
    let far = (rows + cols) as u32;

    // The grid is cut into blocks of BLOCK rows. Phase 1 (each column's vertical distance g to the
    // nearest occupied cell) needs, at a block's edges, the vertical distances just above and just below
    // it: these come from one scan per block (its first and last occupied row in every column) and a
    // short sequential combination over the blocks. Then every block, in parallel, sweeps down and up its
    // own rows in a cache-resident buffer and runs phase 2 (the lower envelope of parabolas, [`row_pass`]) on
    // each finished row straight away: g never goes through main memory.
    const BLOCK: usize = 32;
    let nblocks = rows.div_ceil(BLOCK);
    let span = |b: usize| (b * BLOCK, ((b + 1) * BLOCK).min(rows));
    const NONE: u32 = u32::MAX;
    // (first, last) occupied row offset within the block per column, NONE when the column is clear there.
    let extremes: Vec<(Vec<u32>, Vec<u32>)> = (0..nblocks)
        .into_par_iter()
        .map(|b| {
            let (r0, r1) = span(b);
            let mut first = vec![NONE; cols];
            let mut last = vec![NONE; cols];
            for r in r0..r1 {
                let off = (r - r0) as u32;
                for (c, &o) in occupied[r * cols..(r + 1) * cols].iter().enumerate() {
                    if o {
                        if first[c] == NONE {
                            first[c] = off;
                        }
                        last[c] = off;
                    }
                }
            }
            (first, last)
        })
        .collect();
    // above[b][c]: vertical distance at row r0 - 1 to the nearest occupied cell at or above it;
    // below[b][c]: at row r1 to the nearest at or below it (`far` beyond the grid or without one).
    let mut above = vec![vec![far; cols]; nblocks];
    let mut below = vec![vec![far; cols]; nblocks];
    for b in 1..nblocks {
        let (r0, r1) = span(b - 1);
        let (prev, cur) = above.split_at_mut(b);
        for c in 0..cols {
            let last = extremes[b - 1].1[c];
            cur[0][c] =
                if last == NONE { (prev[b - 1][c] + (r1 - r0) as u32).min(far) } else { (r1 - 1 - r0) as u32 - last };
        }
    }
    for b in (0..nblocks.saturating_sub(1)).rev() {
        let (r0, r1) = span(b + 1);
        let (cur, next) = below.split_at_mut(b + 1);
        for c in 0..cols {
            let first = extremes[b + 1].0[c];
            cur[b][c] = if first == NONE { (next[0][c] + (r1 - r0) as u32).min(far) } else { first };
        }
    }

    // The output is written once per cell, so it is not initialised first (a 32 MB memset on 2000²).
    let mut out: Vec<T> = Vec::with_capacity(n);
    out.spare_capacity_mut()[..n].par_chunks_mut(BLOCK * cols).enumerate().for_each_init(
        || {
            let row = || vec![0u32; cols];
            let wide = || vec![0i64; cols];
            (vec![0u32; BLOCK * cols], row(), row(), wide(), row(), wide(), wide(), vec![0f64; cols])
        },
        |(down, up, vert, h, v, zn, zd, d2), (b, out_block)| {
            let (r0, r1) = span(b);
            // Down: distance to the nearest occupied cell at or above, in the block's buffer.
            for r in r0..r1 {
                let i = r - r0;
                let (done, rest) = down.split_at_mut(i * cols);
                let prev: &[u32] = if i == 0 { &above[b] } else { &done[(i - 1) * cols..] };
                let occ = &occupied[r * cols..(r + 1) * cols];
                for ((d, &p), &o) in rest[..cols].iter_mut().zip(prev).zip(occ) {
                    *d = if o { 0 } else { (p + 1).min(far) };
                }
            }
            // Up: distance to the nearest occupied cell at or below; the smaller of both is the row's
            // vertical distance, and the row's envelope follows at once.
            up.copy_from_slice(&below[b]);
            for r in (r0..r1).rev() {
                let i = r - r0;
                let occ = &occupied[r * cols..(r + 1) * cols];
                let dn = &down[i * cols..(i + 1) * cols];
                for (((u, v), &o), &d) in up.iter_mut().zip(vert.iter_mut()).zip(occ).zip(dn) {
                    *u = if o { 0 } else { (*u + 1).min(far) };
                    *v = (*u).min(d);
                }
                row_pass(vert, h, v, zn, zd, d2);
                // A separate loop, so that the square roots vectorise.
                for (o, &d) in out_block[i * cols..(i + 1) * cols].iter_mut().zip(d2.iter()) {
                    o.write(map(d));
                }
            }
        },
    );
    // SAFETY: every block's rows are all written, and `row_pass` emits every x of a row exactly once.
    unsafe { out.set_len(n) };
    Ok(out)
}

/// The lower envelope of the parabolas `(x - i)^2 + g(i)^2` along one row (the second phase of the
/// separable algorithms), in integers; writes the squared distance of every x to `out[x]` (exact: below
/// 2^53). Felzenszwalb–Huttenlocher's envelope, but with each breakpoint kept as an exact fraction
/// `zn / zd` and compared by cross-multiplication: no division at all, so the loop-carried chain from one
/// parabola to the next is a few integer multiplications long. `h`, `zn`, `zd`, `v` are scratch of the
/// row's length.
fn row_pass(g: &[u32], h: &mut [i64], v: &mut [u32], zn: &mut [i64], zd: &mut [i64], out: &mut [f64]) {
    let m = g.len();
    assert!(h.len() >= m && v.len() >= m && zn.len() >= m && zd.len() >= m && out.len() >= m);
    // h[i] = g(i)^2 + i^2: the parabola of column i is x^2 - 2·i·x + h[i].
    for (i, (h, &g)) in h.iter_mut().zip(g).enumerate() {
        *h = g as i64 * g as i64 + (i * i) as i64;
    }
    // SAFETY: every index below is < m (k ≤ q < m and k + 1 ≤ top < m, v[k] < m, x < m), and the
    // slices are at least m long (asserted above).
    unsafe {
        let hv = |i: usize| *h.get_unchecked(i);
        // v[0..=k]: the columns whose parabolas form the envelope so far; parabola v[j] is lowest from
        // breakpoint zn[j] / zd[j] (zd > 0) to the next one (j = 0: from minus infinity).
        let mut k = 0usize;
        *v.get_unchecked_mut(0) = 0;
        for q in 1..m {
            let hq = hv(q);
            loop {
                let vk = *v.get_unchecked(k) as usize;
                // Where parabola q crosses parabola v[k]: (h[q] - h[vk]) / (2 (q - vk)).
                let num = hq - hv(vk);
                let den = 2 * (q - vk) as i64;
                // Parabola v[k] never lowest (q beats it from its own breakpoint on): drop it.
                if k > 0 && num * *zd.get_unchecked(k) <= *zn.get_unchecked(k) * den {
                    k -= 1;
                    continue;
                }
                k += 1;
                *v.get_unchecked_mut(k) = q as u32;
                *zn.get_unchecked_mut(k) = num;
                *zd.get_unchecked_mut(k) = den;
                break;
            }
        }
        let top = k;
        k = 0;
        for x in 0..m {
            let xi = x as i64;
            while k < top && *zn.get_unchecked(k + 1) < xi * *zd.get_unchecked(k + 1) {
                k += 1;
            }
            let vk = *v.get_unchecked(k) as i64;
            *out.get_unchecked_mut(x) = (xi * xi - 2 * xi * vk + hv(vk as usize)) as f64;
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
