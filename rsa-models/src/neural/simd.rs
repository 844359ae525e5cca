//! Run-time dispatch of the fused elementwise loops to the widest vector unit.

/// Runs `f` compiled for the widest vector unit found at run time (AVX-512, AVX2, else the
/// baseline), through pulp's safe dispatch: the fused elementwise loops then vectorise 8-16 wide
/// instead of SSE's 4. Element-wise IEEE operations only (no FMA contraction), so the result is
/// bit-identical whichever path runs.
#[inline(always)]
pub(crate) fn simd<R>(f: impl FnOnce() -> R) -> R {
    faer::traits::pulp::Arch::new().dispatch(f)
}
