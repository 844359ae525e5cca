//! Row-major `f32` matrix products on faer's safe API (runtime-selected AVX-512 / AVX2 kernels):
//! the hot path of [`super::host_mlp::HostMlp`], writing into caller-owned buffers, leaving the
//! vector unit clean for the scalar and SSE code that follows.

use faer::{Accum, MatMut, MatRef, Par};

/// Whether an operand enters a product as stored or transposed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Op {
    /// As stored.
    N,
    /// Transposed.
    T,
}

/// `c = op(a) op(b)`, or `c += op(a) op(b)` when `accumulate`, with `par` threads.
///
/// # Shapes
/// `c`: `[m, n]`; `a`: `[m, k]` (`Op::N`) or `[k, m]` (`Op::T`); `b`: `[k, n]` (`Op::N`) or
/// `[n, k]` (`Op::T`); all row-major and contiguous.
#[track_caller]
#[allow(clippy::too_many_arguments)]
pub(crate) fn matmul(
    c: &mut [f32],
    a: &[f32],
    ta: Op,
    b: &[f32],
    tb: Op,
    [m, n, k]: [usize; 3],
    accumulate: bool,
    par: Par,
) {
    assert_eq!(c.len(), m * n, "matmul: c must be m x n");
    assert_eq!(a.len(), m * k, "matmul: a must hold m x k values");
    assert_eq!(b.len(), k * n, "matmul: b must hold k x n values");
    let lhs = match ta {
        Op::N => MatRef::from_row_major_slice(a, m, k),
        Op::T => MatRef::from_row_major_slice(a, k, m).transpose(),
    };
    let rhs = match tb {
        Op::N => MatRef::from_row_major_slice(b, k, n),
        Op::T => MatRef::from_row_major_slice(b, n, k).transpose(),
    };
    let beta = if accumulate { Accum::Add } else { Accum::Replace };
    faer::linalg::matmul::matmul(MatMut::from_row_major_slice_mut(c, m, n), beta, lhs, rhs, 1.0f32, par);
    clear_upper_simd_state();
}

/// `vzeroupper` after faer's kernels: private-gemm-x86's AVX-512 assembly returns with the upper
/// vector state dirty, and every later non-VEX SSE instruction (our own loops, glibc's `expf` /
/// `logf` callers) then runs several times slower (measured: the policy head 294 -> 19 us after a
/// product, 1024 `exp` calls 219 -> 4.6 us). Safe through pulp's feature token (faer re-exports
/// pulp as `faer::traits::pulp`).
#[inline]
fn clear_upper_simd_state() {
    #[cfg(target_arch = "x86_64")]
    if let Some(avx) = faer::traits::pulp::core_arch::x86::Avx::try_new() {
        avx._mm256_zeroupper();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(a: &[f32], ta: Op, b: &[f32], tb: Op, [m, n, k]: [usize; 3]) -> Vec<f32> {
        let at = |i: usize, p: usize| if ta == Op::N { a[i * k + p] } else { a[p * m + i] };
        let bt = |p: usize, j: usize| if tb == Op::N { b[p * n + j] } else { b[j * k + p] };
        let mut c = vec![0.0; m * n];
        for i in 0..m {
            for j in 0..n {
                c[i * n + j] = (0..k).map(|p| at(i, p) * bt(p, j)).sum();
            }
        }
        c
    }

    #[test]
    fn every_layout_matches_the_naive_product() {
        let dims = [5, 3, 4];
        let a: Vec<f32> = (0..20).map(|i| (i as f32 * 0.37).sin()).collect();
        let b: Vec<f32> = (0..12).map(|i| (i as f32 * 0.91).cos()).collect();
        for ta in [Op::N, Op::T] {
            for tb in [Op::N, Op::T] {
                let want = naive(&a, ta, &b, tb, dims);
                let mut c = vec![1.0; 15];
                matmul(&mut c, &a, ta, &b, tb, dims, true, Par::Seq);
                for (x, w) in c.iter().zip(&want) {
                    assert!((x - 1.0 - w).abs() < 1e-5, "{ta:?}{tb:?} accumulate: {x} vs 1 + {w}");
                }
                matmul(&mut c, &a, ta, &b, tb, dims, false, Par::Seq);
                for (x, w) in c.iter().zip(&want) {
                    assert!((x - w).abs() < 1e-5, "{ta:?}{tb:?}: {x} vs {w}");
                }
            }
        }
    }
}
