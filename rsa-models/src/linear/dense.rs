//! Dense linear algebra on faer: Gram products, Cholesky and LU solves with typed failures.

use faer::linalg::solvers::Solve;
use faer::{Accum, Mat, MatRef, Par, Side};
use rsa_core::ModelError;

/// Parallelism for the large products (faer's global setting, rayon by default).
pub(crate) fn par() -> Par {
    faer::get_global_parallelism()
}

/// `out = alpha a^T b` (or `out += ...` when `add`) for row-major `a` and `b`.
///
/// # Shapes
/// `a`: `n x p`, `b`: `n x q`, `out`: `p x q` (faer, column-major).
#[allow(clippy::too_many_arguments)]
pub(crate) fn gram(
    a: &[f64],
    b: &[f64],
    n: usize,
    p: usize,
    q: usize,
    alpha: f64,
    add: bool,
    out: &mut Mat<f64>,
) {
    let a = MatRef::from_row_major_slice(a, n, p);
    let b = MatRef::from_row_major_slice(b, n, q);
    let acc = if add { Accum::Add } else { Accum::Replace };
    faer::linalg::matmul::matmul(out.as_mut(), acc, a.transpose(), b, alpha, par());
}

/// The lower triangle (diagonal included) of `out = a^T a` (or `out += ...` when `add`) for a
/// row-major `a`; half the flops of [`gram`]. The strict upper triangle is left untouched.
///
/// # Shapes
/// `a`: `n x p`, `out`: `p x p` (faer, column-major).
pub(crate) fn gram_lower<T: faer::traits::RealField + Copy>(
    a: &[T],
    n: usize,
    p: usize,
    add: bool,
    out: &mut Mat<T>,
) {
    use faer::linalg::matmul::triangular::{BlockStructure, matmul};
    let a = MatRef::from_row_major_slice(a, n, p);
    let acc = if add { Accum::Add } else { Accum::Replace };
    matmul(
        out.as_mut(),
        BlockStructure::TriangularLower,
        acc,
        a.transpose(),
        BlockStructure::Rectangular,
        a,
        BlockStructure::Rectangular,
        T::one_impl(),
        par(),
    );
}

/// Solves `(h + ridge I) X = rhs` for a symmetric positive definite `h` and several right-hand
/// sides by Cholesky, without touching `h`.
pub(crate) fn solve_spd_multi(
    what: &'static str,
    h: &Mat<f64>,
    ridge: f64,
    rhs: &Mat<f64>,
) -> Result<Mat<f64>, ModelError> {
    let d = h.nrows();
    let mut m = h.clone();
    for i in 0..d {
        m[(i, i)] += ridge;
    }
    let singular = || ModelError::Singular { what, dim: d, ridge };
    let llt = m.llt(Side::Lower).map_err(|_| singular())?;
    let mut x = rhs.clone();
    llt.solve_in_place(x.as_mut());
    for j in 0..x.ncols() {
        for i in 0..d {
            if !x[(i, j)].is_finite() {
                return Err(singular());
            }
        }
    }
    Ok(x)
}

/// Solves the symmetric positive definite `(h + ridge I) x = rhs` by Cholesky; `h` is overwritten
/// with `h + ridge I`.
pub(crate) fn solve_spd(
    what: &'static str,
    h: &mut Mat<f64>,
    ridge: f64,
    rhs: &[f64],
) -> Result<Vec<f64>, ModelError> {
    let d = h.nrows();
    for i in 0..d {
        h[(i, i)] += ridge;
    }
    let singular = || ModelError::Singular { what, dim: d, ridge };
    let llt = h.llt(Side::Lower).map_err(|_| singular())?;
    let mut x = Mat::<f64>::from_fn(d, 1, |i, _| rhs[i]);
    llt.solve_in_place(x.as_mut());
    let out: Vec<f64> = (0..d).map(|i| x[(i, 0)]).collect();
    if out.iter().all(|v| v.is_finite()) { Ok(out) } else { Err(singular()) }
}

/// Solves the general `(a + ridge I) x = rhs` by LU with partial pivoting (the LSTD matrix is not
/// symmetric). A non-finite solution or a relative residual above `1e-6` is reported as singular.
pub(crate) fn solve_general(
    what: &'static str,
    a: &Mat<f64>,
    ridge: f64,
    rhs: &[f64],
) -> Result<Vec<f64>, ModelError> {
    let d = a.nrows();
    let mut m = a.clone();
    for i in 0..d {
        m[(i, i)] += ridge;
    }
    let singular = || ModelError::Singular { what, dim: d, ridge };
    let lu = m.partial_piv_lu();
    let mut x = Mat::<f64>::from_fn(d, 1, |i, _| rhs[i]);
    lu.solve_in_place(x.as_mut());
    let out: Vec<f64> = (0..d).map(|i| x[(i, 0)]).collect();
    if !out.iter().all(|v| v.is_finite()) {
        return Err(singular());
    }
    // Residual check: partial-pivot LU does not report rank deficiency by itself.
    let (mut r2, mut b2) = (0.0, 0.0);
    for i in 0..d {
        let mut ax = 0.0;
        for j in 0..d {
            ax += m[(i, j)] * out[j];
        }
        r2 += (ax - rhs[i]) * (ax - rhs[i]);
        b2 += rhs[i] * rhs[i];
    }
    if r2.sqrt() > 1e-6 * (b2.sqrt() + 1e-300) && r2.sqrt() > 1e-12 { Err(singular()) } else { Ok(out) }
}
