//! bfloat16 numbers and the one matrix product the mixed-precision network is built on.
//!
//! **bf16** is the top half of an IEEE f32: sign, the same 8-bit exponent, 7 stored
//! mantissa bits (8 significant bits). [`to_bf16`] rounds an f32 to the nearest bf16,
//! ties to even, as PyTorch's `tensor.to(torch.bfloat16)` and `torch.autocast` do; a NaN
//! stays a (quiet) NaN; an f32 whose bf16 would be subnormal becomes a signed zero,
//! because the matrix units (AMX `tdpbf16ps`, AVX-512 `vdpbf16ps`) treat subnormal
//! inputs as zero and every kernel must see the same operands. Every integer 0..=256 is
//! exact in bf16, so the u8 pixels of a state are.
//!
//! **The product.** `C[m, n] (=|+=) Σ_t A_t[m, k] · B_t[k, n]`, a sum of `terms` products
//! sharing the shape: each `A_t` is a row-major bf16 matrix read in place at its own row
//! offset (`lda` elements between rows, which lets a convolution read the same
//! space-to-depth buffer shifted once per kernel group), each `B_t` a bf16 matrix in the
//! *VNNI pair layout* `[k / 2][n][2]` (element `(p, j)` at `(p / 2) * 2n + 2j + p % 2`),
//! which is what AMX and `vdpbf16ps` read, and `C` row-major f32 with `ldc` between rows.
//! `m` and `n` are multiples of 16 and `k` of 32 (callers pad with zeros), so the
//! hardware tiles (16 rows x 32 bf16 of A, 16 pairs x 16 columns of B, 16 x 16 f32 of C)
//! cover every product exactly.
//!
//! Products of two bf16 are exact in f32, so kernels differ only in the order in which
//! they add them (and AMX flushes a subnormal f32 sum to zero): results agree to f32
//! rounding, not bit for bit. The portable kernel ([`Bf16Kernel::portable`]) runs on
//! every target; the others are chosen by [`Bf16Kernel::detect`].

#[cfg(target_arch = "x86_64")]
use super::simd;
use core::sync::atomic::{AtomicBool, Ordering};

static AMX_PERMITTED: AtomicBool = AtomicBool::new(false);

/// The host's word that the OS lets this process use the AMX tile registers (on Linux,
/// after `arch_prctl(ARCH_REQ_XCOMP_PERM, XTILEDATA)` returned 0). Until it is given,
/// [`Bf16Kernel::detect_permitted`] never picks AMX: a tile instruction without the
/// permission kills the process.
pub fn permit_amx(granted: bool) {
    AMX_PERMITTED.store(granted, Ordering::Relaxed);
}

/// Rounds to the nearest bf16 (ties to even); NaN stays NaN; subnormals become zero.
/// Branch-free, so that loops over slices vectorize.
#[inline(always)]
pub fn to_bf16(x: f32) -> u16 {
    let bits = x.to_bits();
    let rounded = bits.wrapping_add(0x7fff + ((bits >> 16) & 1)) >> 16;
    let nan = ((bits >> 16) | 0x0040) & 0xffff;
    let zero = (bits >> 16) & 0x8000;
    let out = if bits & 0x7fff_ffff > 0x7f80_0000 {
        nan
    } else if bits & 0x7f80_0000 == 0 {
        zero
    } else {
        rounded
    };
    out as u16
}

/// The f32 a bf16 stands for (exact).
#[inline(always)]
pub fn from_bf16(h: u16) -> f32 {
    f32::from_bits(u32::from(h) << 16)
}

/// `n` rounded up to a multiple of 16 (rows and columns of a tile).
pub const fn up16(n: usize) -> usize {
    n.div_ceil(16) * 16
}

/// `n` rounded up to a multiple of 32 (the depth of a tile).
pub const fn up32(n: usize) -> usize {
    n.div_ceil(32) * 32
}

/// One term `A_t · B_t` of a product: `a` read from row `a_row` on.
#[derive(Clone, Copy)]
pub struct Term<'a> {
    pub a: &'a [u16],
    pub a_row: usize,
    pub b: &'a [u16],
}

/// Shape of a product: `m x n` outputs, depth `k`, `A` rows `lda` apart, `C` rows `ldc`
/// apart.
#[derive(Clone, Copy, Debug)]
pub struct Shape {
    pub m: usize,
    pub n: usize,
    pub k: usize,
    pub lda: usize,
    pub ldc: usize,
}

/// Which implementation multiplies. Only [`Bf16Kernel::portable`] can be asked for by
/// name; the others come from [`Bf16Kernel::detect`] / [`Bf16Kernel::available`], which
/// have checked the CPU (and, for AMX, the caller's word that the OS allows it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Bf16Kernel(Imp);

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Imp {
    Portable,
    #[cfg(target_arch = "x86_64")]
    Avx2,
    #[cfg(target_arch = "x86_64")]
    Avx512Bf16,
    #[cfg(target_arch = "x86_64")]
    Amx,
}

impl Bf16Kernel {
    pub const fn portable() -> Self {
        Bf16Kernel(Imp::Portable)
    }

    /// The fastest kernel: AMX if the CPU has it and `amx_permitted` (the host obtained
    /// the OS permission, on Linux `arch_prctl(ARCH_REQ_XCOMP_PERM, XTILEDATA)`), else
    /// AVX-512-BF16, else AVX2+FMA (bf16 widened to f32), else portable.
    pub fn detect(amx_permitted: bool) -> Self {
        let all = Self::available(amx_permitted);
        all[all.len() - 1]
    }

    /// [`Bf16Kernel::detect`] with the permission given to [`permit_amx`].
    pub fn detect_permitted() -> Self {
        Self::detect(AMX_PERMITTED.load(Ordering::Relaxed))
    }

    /// Every kernel this CPU runs, slowest (portable) first.
    pub fn available(amx_permitted: bool) -> heapless::Vec<Bf16Kernel, 4> {
        let mut v = heapless::Vec::new();
        let _ = v.push(Bf16Kernel(Imp::Portable));
        #[cfg(target_arch = "x86_64")]
        {
            if simd::detect() >= simd::Level::Avx2 {
                let _ = v.push(Bf16Kernel(Imp::Avx2));
            }
            let caps = simd::bf16_caps();
            if caps.avx512_bf16 {
                let _ = v.push(Bf16Kernel(Imp::Avx512Bf16));
            }
            if caps.amx && amx_permitted {
                let _ = v.push(Bf16Kernel(Imp::Amx));
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = amx_permitted;
        v
    }

    /// Whether the CPU multiplies bf16 itself (AMX, AVX-512-BF16), where bf16 is
    /// faster than f32; the AVX2 and portable kernels widen each operand to f32 first.
    pub const fn in_hardware(self) -> bool {
        match self.0 {
            Imp::Portable => false,
            #[cfg(target_arch = "x86_64")]
            Imp::Avx2 => false,
            #[cfg(target_arch = "x86_64")]
            Imp::Avx512Bf16 | Imp::Amx => true,
        }
    }

    /// `portable`, `avx2`, `avx512bf16` or `amx`.
    pub const fn name(self) -> &'static str {
        match self.0 {
            Imp::Portable => "portable",
            #[cfg(target_arch = "x86_64")]
            Imp::Avx2 => "avx2",
            #[cfg(target_arch = "x86_64")]
            Imp::Avx512Bf16 => "avx512bf16",
            #[cfg(target_arch = "x86_64")]
            Imp::Amx => "amx",
        }
    }

    /// `C (=|+=) Σ_t A_t · B_t` (see the module docs for the layouts).
    pub fn gemm(self, s: Shape, terms: &[Term<'_>], c: &mut [f32], accumulate: bool) {
        check(&s, terms, c);
        match self.0 {
            Imp::Portable => portable(s, terms, c, accumulate),
            #[cfg(target_arch = "x86_64")]
            Imp::Avx2 => simd::gemm_avx2_bf16(s, terms, c, accumulate),
            #[cfg(target_arch = "x86_64")]
            Imp::Avx512Bf16 => simd::gemm_avx512_bf16(s, terms, c, accumulate),
            #[cfg(target_arch = "x86_64")]
            Imp::Amx => simd::gemm_amx(s, terms, c, accumulate),
        }
    }
}

/// The bounds every kernel relies on; a failure is a bug in the caller (shapes come from
/// the layout, never from input).
fn check(s: &Shape, terms: &[Term<'_>], c: &[f32]) {
    assert!(
        s.m.is_multiple_of(16) && s.n.is_multiple_of(16) && s.k.is_multiple_of(32),
        "{s:?}"
    );
    assert!(s.lda >= s.k && s.ldc >= s.n);
    assert!(
        s.m == 0 || c.len() >= (s.m - 1) * s.ldc + s.n,
        "C too short: {s:?}"
    );
    for t in terms {
        assert!(
            s.m == 0 || t.a.len() >= (t.a_row + s.m - 1) * s.lda + s.k,
            "A too short: {s:?}"
        );
        assert!(t.b.len() >= s.k * s.n, "B too short: {s:?}");
    }
}

/// The reference: for each output row, terms in order, depth pairs in order, the two
/// products of a pair added to the running sum one after the other.
fn portable(s: Shape, terms: &[Term<'_>], c: &mut [f32], accumulate: bool) {
    let mut acc = [0.0f32; 64];
    for i in 0..s.m {
        let row = &mut c[i * s.ldc..i * s.ldc + s.n];
        for j0 in (0..s.n).step_by(64) {
            let w = (s.n - j0).min(64);
            let acc = &mut acc[..w];
            if accumulate {
                acc.copy_from_slice(&row[j0..j0 + w]);
            } else {
                acc.fill(0.0);
            }
            for t in terms {
                let a = &t.a[(t.a_row + i) * s.lda..][..s.k];
                for (p2, pair) in a.chunks_exact(2).enumerate() {
                    let (a0, a1) = (from_bf16(pair[0]), from_bf16(pair[1]));
                    if a0 == 0.0 && a1 == 0.0 {
                        continue;
                    }
                    let b = &t.b[p2 * 2 * s.n + 2 * j0..][..2 * w];
                    for (x, bb) in acc.iter_mut().zip(b.chunks_exact(2)) {
                        *x += a0 * from_bf16(bb[0]);
                        *x += a1 * from_bf16(bb[1]);
                    }
                }
            }
            row[j0..j0 + w].copy_from_slice(acc);
        }
    }
}

/// Writes `src` `[rows][k]` (f32, `lds` apart) as VNNI pairs `[k / 2][rows][2]`, i.e. the
/// B operand for a product whose depth runs along `src`'s columns... of its transpose:
/// `dst` holds `B[p][j] = src[j][p]` for `p < k`, `j < rows`, with `n = rows`.
#[inline(never)]
pub fn vnni_from_transposed(dst: &mut [u16], src: &[f32], rows: usize, k: usize, lds: usize) {
    for p2 in 0..k / 2 {
        let out = &mut dst[p2 * 2 * rows..(p2 + 1) * 2 * rows];
        for (j, o) in out.chunks_exact_mut(2).enumerate() {
            o[0] = to_bf16(src[j * lds + 2 * p2]);
            o[1] = to_bf16(src[j * lds + 2 * p2 + 1]);
        }
    }
}

/// Writes `src` `[k][n]` (f32 rows `lds` apart; rows past `rows` read as zero) as VNNI
/// pairs `[k / 2][n][2]`: the B operand `B[p][j] = src[p][j]`.
pub fn vnni_from_rows(dst: &mut [u16], src: &[f32], rows: usize, k: usize, n: usize, lds: usize) {
    for p2 in 0..k / 2 {
        let out = &mut dst[p2 * 2 * n..(p2 + 1) * 2 * n];
        let (r0, r1) = (2 * p2, 2 * p2 + 1);
        match (r0 < rows, r1 < rows) {
            (true, true) => {
                let (a, b) = (&src[r0 * lds..][..n], &src[r1 * lds..][..n]);
                for ((o, x), y) in out.chunks_exact_mut(2).zip(a).zip(b) {
                    o[0] = to_bf16(*x);
                    o[1] = to_bf16(*y);
                }
            }
            (true, false) => {
                for (o, x) in out.chunks_exact_mut(2).zip(&src[r0 * lds..][..n]) {
                    o[0] = to_bf16(*x);
                    o[1] = 0;
                }
            }
            _ => out.fill(0),
        }
    }
}

/// [`vnni_from_rows`] of a matrix already in bf16 (`src` `[k][n]`, rows `n` apart): the
/// rows interleaved in pairs.
pub fn vnni_from_bf16_rows(dst: &mut [u16], src: &[u16], k: usize, n: usize) {
    for (out, pair) in dst[..k * n]
        .chunks_exact_mut(2 * n)
        .zip(src[..k * n].chunks_exact(2 * n))
    {
        let (a, b) = pair.split_at(n);
        for ((o, x), y) in out.chunks_exact_mut(2).zip(a).zip(b) {
            o[0] = *x;
            o[1] = *y;
        }
    }
}

/// `dst[i] = bf16(src[i])` (with the CPU's conversion instruction where it has one:
/// the same bits).
pub fn round_into(dst: &mut [u16], src: &[f32]) {
    #[cfg(target_arch = "x86_64")]
    let done = if simd::bf16_caps().avx512_bf16 {
        simd::round_avx512_bf16(dst, src)
    } else {
        0
    };
    #[cfg(not(target_arch = "x86_64"))]
    let done = 0;
    for (d, s) in dst[done..].iter_mut().zip(&src[done..]) {
        *d = to_bf16(*s);
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::vec::Vec;

    #[test]
    fn rounding_is_to_nearest_even() {
        assert_eq!(to_bf16(1.0), 0x3f80);
        // 1 + 2^-8 is a tie between 1 and 1 + 2^-7: even (1) wins.
        assert_eq!(to_bf16(1.0 + 1.0 / 256.0), 0x3f80);
        // 1 + 3 * 2^-8 is a tie between 1 + 2^-7 and 1 + 2^-6: even wins.
        assert_eq!(to_bf16(1.0 + 3.0 / 256.0), 0x3f82);
        assert_eq!(to_bf16(1.0 + 1.5 / 256.0), 0x3f81);
        assert_eq!(to_bf16(-2.0), 0xc000);
        assert!(from_bf16(to_bf16(f32::NAN)).is_nan());
        assert_eq!(to_bf16(f32::INFINITY), 0x7f80);
        assert_eq!(to_bf16(f32::MAX), 0x7f80, "rounds up to infinity");
        assert_eq!(to_bf16(1e-40), 0, "subnormal flushed");
        assert_eq!(to_bf16(-1e-40), 0x8000);
        for v in 0..=256u32 {
            assert_eq!(
                from_bf16(to_bf16(v as f32)),
                v as f32,
                "integer {v} is exact"
            );
        }
    }

    fn lcg(seed: &mut u64) -> f32 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0
    }

    /// Every kernel against f64 sums of the same bf16 operands.
    #[test]
    fn kernels_match_a_double_precision_reference() {
        let mut seed = 7;
        for &(m, n, k, terms, lda_extra, accumulate) in &[
            (16, 16, 32, 1, 0, false),
            (32, 48, 64, 2, 3, true),
            (48, 32, 96, 4, 0, false),
            (16, 64, 2592, 1, 0, true),
            (64, 16, 128, 3, 1, false),
        ] {
            let lda = k + lda_extra;
            let a_rows = m + 2 * terms;
            let a: Vec<u16> = (0..a_rows * lda).map(|_| to_bf16(lcg(&mut seed))).collect();
            let bs: Vec<Vec<u16>> = (0..terms)
                .map(|_| (0..k * n).map(|_| to_bf16(lcg(&mut seed))).collect())
                .collect();
            let c0: Vec<f32> = (0..m * (n + 1)).map(|_| lcg(&mut seed)).collect();
            let ts: Vec<Term<'_>> = (0..terms)
                .map(|t| Term {
                    a: &a,
                    a_row: 2 * t,
                    b: &bs[t],
                })
                .collect();
            let s = Shape {
                m,
                n,
                k,
                lda,
                ldc: n + 1,
            };
            let mut want = std::vec![0.0f64; m * n];
            let mut bound = std::vec![0.0f64; m * n];
            for i in 0..m {
                for j in 0..n {
                    let mut sum = if accumulate {
                        f64::from(c0[i * (n + 1) + j])
                    } else {
                        0.0
                    };
                    let mut abs = sum.abs();
                    for t in &ts {
                        for p in 0..k {
                            let av = f64::from(from_bf16(a[(t.a_row + i) * lda + p]));
                            let bv = f64::from(from_bf16(t.b[(p / 2) * 2 * n + 2 * j + p % 2]));
                            sum += av * bv;
                            abs += (av * bv).abs();
                        }
                    }
                    want[i * n + j] = sum;
                    bound[i * n + j] = abs;
                }
            }
            for kern in Bf16Kernel::available(crate::learn::net::amx_permitted_in_tests()) {
                let mut c = c0.clone();
                kern.gemm(s, &ts, &mut c, accumulate);
                let terms_k = (terms * k) as f64;
                for i in 0..m {
                    for j in 0..n {
                        let got = f64::from(c[i * (n + 1) + j]);
                        // f32 summation: at most (terms * k + 1) roundings of partial sums
                        // bounded by the sum of absolute values.
                        let tol = (terms_k + 2.0) * f64::from(f32::EPSILON) * bound[i * n + j];
                        let err = (got - want[i * n + j]).abs();
                        assert!(
                            err <= tol,
                            "{} m{m} n{n} k{k}: ({i}, {j}) {got} vs {} (err {err:e} > {tol:e})",
                            kern.name(),
                            want[i * n + j]
                        );
                    }
                    // Padding between rows of C is untouched.
                    assert_eq!(c[i * (n + 1) + n], c0[i * (n + 1) + n]);
                }
            }
        }
    }

    /// The AVX2 kernel adds in the portable kernel's order with exact products, so on
    /// operands without an all-zero pair of A it gives the same bits.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_kernel_gives_the_portable_bits() {
        if super::simd::detect() < super::simd::Level::Avx2 {
            return;
        }
        let mut seed = 11;
        let (m, n, k, lda) = (32, 48, 96, 101);
        let a: Vec<u16> = (0..(m + 1) * lda)
            .map(|_| to_bf16(lcg(&mut seed) + 2.0))
            .collect();
        let bs: Vec<Vec<u16>> = (0..2)
            .map(|_| (0..k * n).map(|_| to_bf16(lcg(&mut seed) * 3.0)).collect())
            .collect();
        let ts = [
            Term {
                a: &a,
                a_row: 0,
                b: &bs[0],
            },
            Term {
                a: &a,
                a_row: 1,
                b: &bs[1],
            },
        ];
        let s = Shape {
            m,
            n,
            k,
            lda,
            ldc: n + 3,
        };
        let c0: Vec<f32> = (0..m * (n + 3)).map(|_| lcg(&mut seed)).collect();
        for accumulate in [false, true] {
            let (mut want, mut got) = (c0.clone(), c0.clone());
            Bf16Kernel(Imp::Portable).gemm(s, &ts, &mut want, accumulate);
            Bf16Kernel(Imp::Avx2).gemm(s, &ts, &mut got, accumulate);
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&got), bits(&want), "accumulate {accumulate}");
        }
    }

    #[test]
    fn the_conversion_instruction_rounds_as_to_bf16() {
        // Ties, NaN, infinities, subnormals, the largest finite value, and a sweep.
        let mut v: Vec<f32> = [
            1.0 + 1.0 / 256.0,
            1.0 + 3.0 / 256.0,
            f32::NAN,
            -f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            1e-40,
            -1e-40,
            f32::MIN_POSITIVE,
            f32::MAX,
            -0.0,
        ]
        .to_vec();
        let mut seed = 3;
        v.extend((0..10_000).map(|_| lcg(&mut seed) * 1e3));
        v.extend((0..10_000u32).map(|i| f32::from_bits(i.wrapping_mul(2_654_435_761))));
        let mut got = std::vec![0u16; v.len()];
        round_into(&mut got, &v);
        for (x, g) in v.iter().zip(&got) {
            let want = to_bf16(*x);
            if x.is_nan() {
                assert!(from_bf16(*g).is_nan());
            } else {
                assert_eq!(*g, want, "{x:e} ({:#010x})", x.to_bits());
            }
        }
    }

    #[test]
    fn vnni_layouts_hold_their_definition() {
        let (rows, k, n) = (5usize, 6usize, 5usize);
        let src: Vec<f32> = (0..rows * 8).map(|i| i as f32).collect();
        let mut d = std::vec![0u16; k * n];
        vnni_from_rows(&mut d, &src, rows, k, n, 8);
        for p in 0..k {
            for j in 0..n {
                let want = if p < rows { (p * 8 + j) as f32 } else { 0.0 };
                assert_eq!(from_bf16(d[(p / 2) * 2 * n + 2 * j + p % 2]), want);
            }
        }
        let full: Vec<f32> = (0..6 * 8).map(|i| i as f32 * 0.37).collect();
        let src16: Vec<u16> = full.iter().map(|&x| to_bf16(x)).collect();
        let mut d16 = std::vec![0u16; 6 * 8];
        vnni_from_bf16_rows(&mut d16, &src16, 6, 8);
        let mut d32 = std::vec![0u16; 6 * 8];
        vnni_from_rows(&mut d32, &full, 6, 6, 8, 8);
        assert_eq!(d16, d32);
        let mut t = std::vec![0u16; 6 * rows];
        vnni_from_transposed(&mut t, &src, rows, 6, 8);
        for p in 0..6 {
            for j in 0..rows {
                assert_eq!(
                    from_bf16(t[(p / 2) * 2 * rows + 2 * j + p % 2]),
                    (j * 8 + p) as f32
                );
            }
        }
    }
}
