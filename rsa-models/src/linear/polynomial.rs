//! All monomials of the inputs up to a total degree (the constant included).

use rsa_core::FeatureMap;

/// Monomials `prod_d x_d^{e_d}` for every exponent vector with `sum_d e_d <= degree`, ordered by
/// total degree then lexicographically; the first feature is the constant 1.
#[derive(Debug, Clone, PartialEq)]
pub struct Polynomial {
    input_dim: usize,
    degree: u32,
    /// `output_dim x input_dim` exponents, row-major.
    exponents: Vec<u8>,
}

impl Polynomial {
    /// All monomials of `input_dim` variables up to `degree`.
    pub fn new(input_dim: usize, degree: u32) -> Self {
        let mut exponents = Vec::new();
        let mut e = vec![0u8; input_dim];
        for total in 0..=degree {
            push_with_total(&mut e, 0, total, &mut exponents);
        }
        Self { input_dim, degree, exponents }
    }

    /// Number of monomials `C(input_dim + degree, degree)`.
    pub fn count(input_dim: usize, degree: u32) -> usize {
        let mut c: u128 = 1;
        for k in 1..=u128::from(degree) {
            c = c * (input_dim as u128 + k) / k;
        }
        usize::try_from(c).unwrap_or(usize::MAX)
    }

    /// Highest total degree.
    pub fn degree(&self) -> u32 {
        self.degree
    }
}

fn push_with_total(e: &mut [u8], d: usize, left: u32, out: &mut Vec<u8>) {
    if d + 1 == e.len() {
        e[d] = left as u8;
        out.extend_from_slice(e);
        return;
    }
    if e.is_empty() {
        return;
    }
    for k in (0..=left).rev() {
        e[d] = k as u8;
        push_with_total(e, d + 1, left - k, out);
    }
    e[d] = 0;
}

impl FeatureMap for Polynomial {
    fn input_dim(&self) -> usize {
        self.input_dim
    }
    fn output_dim(&self) -> usize {
        self.exponents.len().checked_div(self.input_dim).unwrap_or(1)
    }
    #[track_caller]
    fn map(&self, inputs: &[f32], out: &mut [f32]) {
        let (i, o) = (self.input_dim, self.output_dim());
        assert!(i > 0, "Polynomial::map: input_dim must be positive");
        assert_eq!(inputs.len() % i, 0, "Polynomial::map: inputs must be n x {i}");
        assert_eq!(out.len(), inputs.len() / i * o, "Polynomial::map: out must be n x {o}");
        for (x, y) in inputs.chunks_exact(i).zip(out.chunks_exact_mut(o)) {
            for (k, yk) in y.iter_mut().enumerate() {
                let e = &self.exponents[k * i..(k + 1) * i];
                *yk = e.iter().zip(x).map(|(&p, &v)| v.powi(i32::from(p))).product();
            }
        }
    }
}
