//! Blocked single-precision matrix multiply over strided views, in the BLIS style: the
//! operands are copied ("packed") block by block into panels that a small register-tiled
//! micro-kernel streams through, so one driver serves every transposition the layers need.
//!
//! `C[m, n] (+)= A[m, k] · B[k, n]`, each operand a [`View`] with its own row and column
//! strides. The packing buffers live in [`GemmScratch`], owned by the caller (the
//! trainer), so nothing is allocated.
//!
//! The micro-kernel is chosen by [`Kernel`]: a portable one the compiler vectorises for
//! any target, and on x86_64 AVX2+FMA and AVX-512 ones (module `simd`) that are
//! only reachable after the CPU has been asked (`cpuid`) whether it has them; on
//! WebAssembly built with `simd128`, a simd128 one.

#[cfg(any(
    target_arch = "x86_64",
    all(target_arch = "wasm32", target_feature = "simd128")
))]
use super::simd;

/// Depth of one packed block (the shared dimension).
pub const KC: usize = 256;
/// Rows of `A` packed at once; a multiple of every kernel's `MR`.
pub const MC: usize = 96;
/// Columns of `B` packed at once; a multiple of every kernel's `NR`.
pub const NC: usize = 960;
/// Largest micro-tile of any kernel (`MR * NR`).
const TILE: usize = 512;

/// Packing buffers of the GEMM driver (about 1.1 MB).
#[derive(Clone)]
pub struct GemmScratch {
    a: [f32; MC * KC], // [MC/MR][KC][MR]
    b: [f32; KC * NC], // [NC/NR][KC][NR]
}

// Zero bytes are empty buffers (`util::in_place`).
crate::zeroable!(impl[] GemmScratch { a, b });

impl GemmScratch {
    /// Zeroed buffers.
    pub const fn new() -> Self {
        GemmScratch {
            a: [0.0; MC * KC],
            b: [0.0; KC * NC],
        }
    }
}

impl Default for GemmScratch {
    fn default() -> Self {
        Self::new()
    }
}

/// A read-only strided matrix: element `(i, j)` is `data[i * rs + j * cs]`.
#[derive(Clone, Copy)]
pub struct View<'a> {
    pub data: &'a [f32],
    pub rs: usize,
    pub cs: usize,
}

impl<'a> View<'a> {
    /// Row-major `[rows, cols]` with leading dimension `ld`.
    pub const fn rows(data: &'a [f32], ld: usize) -> Self {
        View {
            data,
            rs: ld,
            cs: 1,
        }
    }
    /// The transpose of a row-major matrix with leading dimension `ld`.
    pub const fn trans(data: &'a [f32], ld: usize) -> Self {
        View {
            data,
            rs: 1,
            cs: ld,
        }
    }
}

/// Which micro-kernel runs the multiply. Only [`Kernel::portable`] can be asked for by
/// name; the SIMD kernels come from [`Kernel::detect`], which has checked the CPU.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Kernel(Imp);

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Imp {
    Portable,
    #[cfg(target_arch = "x86_64")]
    Avx2,
    #[cfg(target_arch = "x86_64")]
    Avx512,
    #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
    Simd128,
}

impl Kernel {
    /// Plain Rust the compiler vectorises for the build target; runs everywhere.
    pub const fn portable() -> Self {
        Kernel(Imp::Portable)
    }

    /// The fastest kernel this CPU runs (AVX-512, else AVX2+FMA, else portable; simd128
    /// in a WebAssembly build with it). The answer is cached after the first call.
    pub fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            match simd::detect() {
                simd::Level::Avx512 => return Kernel(Imp::Avx512),
                simd::Level::Avx2 => return Kernel(Imp::Avx2),
                simd::Level::None => {}
            }
        }
        #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
        return Kernel(Imp::Simd128);
        #[allow(unreachable_code)]
        Kernel(Imp::Portable)
    }

    /// All kernels available on this CPU, portable first (for tests).
    pub fn available() -> heapless::Vec<Kernel, 3> {
        let mut v = heapless::Vec::new();
        let _ = v.push(Kernel::portable());
        #[cfg(target_arch = "x86_64")]
        {
            let level = simd::detect();
            if level >= simd::Level::Avx2 {
                let _ = v.push(Kernel(Imp::Avx2));
            }
            if level >= simd::Level::Avx512 {
                let _ = v.push(Kernel(Imp::Avx512));
            }
        }
        #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
        let _ = v.push(Kernel(Imp::Simd128));
        v
    }

    /// A short name: `portable`, `avx2`, `avx512` or `simd128`.
    pub const fn name(self) -> &'static str {
        match self.0 {
            Imp::Portable => "portable",
            #[cfg(target_arch = "x86_64")]
            Imp::Avx2 => "avx2",
            #[cfg(target_arch = "x86_64")]
            Imp::Avx512 => "avx512",
            #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
            Imp::Simd128 => "simd128",
        }
    }

    /// `C (+)= A · B` with `C` row stride `rs_c` and column stride `cs_c`; `accumulate`
    /// adds to `C`, otherwise `C` is overwritten.
    #[allow(clippy::too_many_arguments)]
    pub fn gemm(
        self,
        m: usize,
        n: usize,
        k: usize,
        a: View<'_>,
        b: View<'_>,
        c: &mut [f32],
        rs_c: usize,
        cs_c: usize,
        accumulate: bool,
        s: &mut GemmScratch,
    ) {
        match self.0 {
            Imp::Portable => drive::<Portable>(m, n, k, a, b, c, rs_c, cs_c, accumulate, s),
            // Whichever AVX2 shape computes fewer padding rows and columns.
            #[cfg(target_arch = "x86_64")]
            Imp::Avx2 if padded::<simd::Avx2Wide>(m, n) < padded::<simd::Avx2>(m, n) => {
                drive::<simd::Avx2Wide>(m, n, k, a, b, c, rs_c, cs_c, accumulate, s)
            }
            #[cfg(target_arch = "x86_64")]
            Imp::Avx2 => drive::<simd::Avx2>(m, n, k, a, b, c, rs_c, cs_c, accumulate, s),
            #[cfg(target_arch = "x86_64")]
            Imp::Avx512 => drive::<simd::Avx512>(m, n, k, a, b, c, rs_c, cs_c, accumulate, s),
            #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
            Imp::Simd128 => drive::<simd::Simd128>(m, n, k, a, b, c, rs_c, cs_c, accumulate, s),
        }
    }

    /// `y[j] (+)= Σ_k W[j, k] · x[k]` for row-major `W` `[rows, cols]`: the
    /// matrix-vector product of a fully connected layer on one sample.
    pub fn gemv(self, y: &mut [f32], w: &[f32], x: &[f32], rows: usize, cols: usize) {
        let (y, w, x) = (&mut y[..rows], &w[..rows * cols], &x[..cols]);
        match self.0 {
            #[cfg(target_arch = "x86_64")]
            Imp::Avx2 | Imp::Avx512 => simd::gemv_avx2(y, w, x, cols),
            _ => {
                for (yj, row) in y.iter_mut().zip(w.chunks_exact(cols)) {
                    *yj += dot(row, x);
                }
            }
        }
    }
}

/// The elements micro-kernel `K` computes for an `m x n` product, padding included.
#[cfg(target_arch = "x86_64")]
fn padded<K: Micro>(m: usize, n: usize) -> usize {
    m.div_ceil(K::MR) * K::MR * n.div_ceil(K::NR) * K::NR
}

/// Dot product in 8 interleaved lanes (vectorisable without reassociation licence).
fn dot(a: &[f32], b: &[f32]) -> f32 {
    let mut acc = [0.0f32; 8];
    let mut ca = a.chunks_exact(8);
    let mut cb = b.chunks_exact(8);
    for (x, y) in (&mut ca).zip(&mut cb) {
        for l in 0..8 {
            acc[l] += x[l] * y[l];
        }
    }
    let mut s = 0.0;
    for (x, y) in ca.remainder().iter().zip(cb.remainder()) {
        s += x * y;
    }
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7])) + s
}

/// A register-tiled micro-kernel: `tile[MR][NR] = Σ_p a[p][..MR] ⊗ b[p * ldb..][..NR]`
/// over a packed panel `a` `[kc][MR]` and rows of `b` `ldb` apart (a packed panel has
/// `ldb = NR`; a row-major operand is read in place).
pub(super) trait Micro {
    const MR: usize;
    const NR: usize;
    fn run(kc: usize, a: &[f32], b: &[f32], ldb: usize, tile: &mut [f32; TILE]);
    /// Like `run` with `A` read in place: `MR` rows of `kc` floats, `lda` apart.
    fn run_rows(kc: usize, a: &[f32], lda: usize, b: &[f32], ldb: usize, tile: &mut [f32; TILE]);
    /// Optionally, `run` (`lda = None`) or `run_rows` with the full `MR x NR` result added
    /// to (`acc`) or written over row-major `c` directly; `false` if not implemented.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn run_to_c(
        _kc: usize,
        _a: &[f32],
        _lda: Option<usize>,
        _b: &[f32],
        _ldb: usize,
        _c: &mut [f32],
        _ldc: usize,
        _acc: bool,
    ) -> bool {
        false
    }
}

/// The portable micro-kernel, 4 x 8: fits the 16 registers of SSE2 or NEON.
struct Portable;

impl Micro for Portable {
    const MR: usize = 4;
    const NR: usize = 8;
    #[inline(always)]
    fn run(kc: usize, a: &[f32], b: &[f32], ldb: usize, tile: &mut [f32; TILE]) {
        let mut acc = [[0.0f32; 8]; 4];
        for (p, ap) in a.chunks_exact(4).take(kc).enumerate() {
            let bp = &b[p * ldb..p * ldb + 8];
            for i in 0..4 {
                let ai = ap[i];
                for j in 0..8 {
                    acc[i][j] += ai * bp[j];
                }
            }
        }
        for i in 0..4 {
            tile[i * 8..i * 8 + 8].copy_from_slice(&acc[i]);
        }
    }
    #[inline(always)]
    fn run_rows(kc: usize, a: &[f32], lda: usize, b: &[f32], ldb: usize, tile: &mut [f32; TILE]) {
        let mut acc = [[0.0f32; 8]; 4];
        for p in 0..kc {
            let bp = &b[p * ldb..p * ldb + 8];
            for i in 0..4 {
                let ai = a[i * lda + p];
                for j in 0..8 {
                    acc[i][j] += ai * bp[j];
                }
            }
        }
        for i in 0..4 {
            tile[i * 8..i * 8 + 8].copy_from_slice(&acc[i]);
        }
    }
}

#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn drive<K: Micro>(
    m: usize,
    n: usize,
    k: usize,
    a: View<'_>,
    b: View<'_>,
    c: &mut [f32],
    rs_c: usize,
    cs_c: usize,
    accumulate: bool,
    s: &mut GemmScratch,
) {
    if m == 0 || n == 0 {
        return;
    }
    if k == 0 {
        if !accumulate {
            for i in 0..m {
                for j in 0..n {
                    c[i * rs_c + j * cs_c] = 0.0;
                }
            }
        }
        return;
    }
    let mut tile = [0.0f32; TILE];
    // A row-major B is read in place, full NR-wide panels at least; only a ragged last
    // panel is packed (zero-padded).
    let direct = b.cs == 1;
    let direct_a = a.cs == 1;
    let mut jc = 0;
    while jc < n {
        let nc = (n - jc).min(NC);
        let mut pc = 0;
        while pc < k {
            let kc = (k - pc).min(KC);
            let ragged = nc % K::NR;
            if !direct {
                pack_b::<K>(&mut s.b, b, pc, jc, kc, nc);
            } else if ragged != 0 {
                pack_b::<K>(&mut s.b, b, pc, jc + nc - ragged, kc, ragged);
            }
            let acc = accumulate || pc > 0;
            let mut ic = 0;
            while ic < m {
                let mc = (m - ic).min(MC);
                // A with contiguous rows is read in place too (full MR-row panels); only
                // a ragged last panel is packed.
                let a_ragged = mc % K::MR;
                if !direct_a {
                    pack_a::<K>(&mut s.a, a, ic, pc, mc, kc);
                } else if a_ragged != 0 {
                    pack_a::<K>(&mut s.a, a, ic + mc - a_ragged, pc, a_ragged, kc);
                }
                let mut jr = 0;
                while jr < nc {
                    let nr = (nc - jr).min(K::NR);
                    let (bp, ldb) = if !direct {
                        (&s.b[jr * kc..(jr + K::NR) * kc], K::NR)
                    } else if nr < K::NR {
                        (&s.b[..K::NR * kc], K::NR)
                    } else {
                        let origin = pc * b.rs + jc + jr;
                        (&b.data[origin..origin + (kc - 1) * b.rs + K::NR], b.rs)
                    };
                    let mut ir = 0;
                    while ir < mc {
                        let mr = (mc - ir).min(K::MR);
                        let base = (ic + ir) * rs_c + (jc + jr) * cs_c;
                        if cs_c == 1 && mr == K::MR && nr == K::NR {
                            let cc = &mut c[base..base + (K::MR - 1) * rs_c + K::NR];
                            let done = if !direct_a {
                                let ap = &s.a[ir * kc..(ir + K::MR) * kc];
                                K::run_to_c(kc, ap, None, bp, ldb, cc, rs_c, acc)
                            } else {
                                let origin = (ic + ir) * a.rs + pc;
                                let ap = &a.data[origin..origin + (K::MR - 1) * a.rs + kc];
                                K::run_to_c(kc, ap, Some(a.rs), bp, ldb, cc, rs_c, acc)
                            };
                            if done {
                                ir += K::MR;
                                continue;
                            }
                        }
                        if !direct_a {
                            let ap = &s.a[ir * kc..(ir + K::MR) * kc];
                            K::run(kc, ap, bp, ldb, &mut tile);
                        } else if mr < K::MR {
                            K::run(kc, &s.a[..K::MR * kc], bp, ldb, &mut tile);
                        } else {
                            let origin = (ic + ir) * a.rs + pc;
                            let ap = &a.data[origin..origin + (K::MR - 1) * a.rs + kc];
                            K::run_rows(kc, ap, a.rs, bp, ldb, &mut tile);
                        }
                        store::<K>(&tile, c, base, rs_c, cs_c, mr, nr, acc);
                        ir += K::MR;
                    }
                    jr += K::NR;
                }
                ic += MC;
            }
            pc += KC;
        }
        jc += NC;
    }
}

#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn store<K: Micro>(
    tile: &[f32; TILE],
    c: &mut [f32],
    base: usize,
    rs_c: usize,
    cs_c: usize,
    mr: usize,
    nr: usize,
    acc: bool,
) {
    if cs_c == 1 {
        for i in 0..mr {
            let row = &mut c[base + i * rs_c..base + i * rs_c + nr];
            let t = &tile[i * K::NR..i * K::NR + nr];
            if acc {
                for (x, y) in row.iter_mut().zip(t) {
                    *x += y;
                }
            } else {
                row.copy_from_slice(t);
            }
        }
    } else if rs_c == 1 {
        // A transposed C (the fully connected layers' forward): its columns are the
        // contiguous runs.
        for j in 0..nr {
            let col = &mut c[base + j * cs_c..base + j * cs_c + mr];
            for (i, x) in col.iter_mut().enumerate() {
                let t = tile[i * K::NR + j];
                *x = if acc { *x + t } else { t };
            }
        }
    } else {
        for i in 0..mr {
            for j in 0..nr {
                let x = &mut c[base + i * rs_c + j * cs_c];
                let t = tile[i * K::NR + j];
                *x = if acc { *x + t } else { t };
            }
        }
    }
}

/// A panel's row of `full` floats (`out`) from the first `w` of `src`, zero-padded. A
/// full row copies a length known at compile time: a few moves, not a `memcpy` call.
#[inline(always)]
fn copy_padded(out: &mut [f32], src: &[f32], w: usize, full: usize) {
    if w == full {
        out[..full].copy_from_slice(&src[..full]);
    } else {
        out[..w].copy_from_slice(&src[..w]);
        out[w..].fill(0.0);
    }
}

/// Packs `A[ic.., pc..]` (`mc x kc`) into panels of `MR` rows, `[kc][MR]` each, padding
/// the last panel with zeros.
#[inline(never)]
fn pack_a<K: Micro>(dst: &mut [f32], a: View<'_>, ic: usize, pc: usize, mc: usize, kc: usize) {
    let mut ir = 0;
    while ir < mc {
        let mr = (mc - ir).min(K::MR);
        let panel = &mut dst[ir * kc..(ir + K::MR) * kc];
        let origin = (ic + ir) * a.rs + pc * a.cs;
        if a.rs == 1 {
            // Columns of the panel are contiguous in the source (a transposed operand).
            for (p, out) in panel.chunks_exact_mut(K::MR).enumerate() {
                copy_padded(out, &a.data[origin + p * a.cs..], mr, K::MR);
            }
        } else {
            for i in 0..K::MR {
                if i < mr {
                    let row = origin + i * a.rs;
                    for p in 0..kc {
                        panel[p * K::MR + i] = a.data[row + p * a.cs];
                    }
                } else {
                    for p in 0..kc {
                        panel[p * K::MR + i] = 0.0;
                    }
                }
            }
        }
        ir += K::MR;
    }
}

/// Packs `B[pc.., jc..]` (`kc x nc`) into panels of `NR` columns, `[kc][NR]` each.
#[inline(never)]
fn pack_b<K: Micro>(dst: &mut [f32], b: View<'_>, pc: usize, jc: usize, kc: usize, nc: usize) {
    let mut jr = 0;
    while jr < nc {
        let nr = (nc - jr).min(K::NR);
        let panel = &mut dst[jr * kc..(jr + K::NR) * kc];
        let origin = pc * b.rs + (jc + jr) * b.cs;
        if b.cs == 1 {
            for (p, out) in panel.chunks_exact_mut(K::NR).enumerate() {
                copy_padded(out, &b.data[origin + p * b.rs..], nr, K::NR);
            }
        } else {
            for j in 0..K::NR {
                if j < nr {
                    let col = origin + j * b.cs;
                    for p in 0..kc {
                        panel[p * K::NR + j] = b.data[col + p * b.rs];
                    }
                } else {
                    for p in 0..kc {
                        panel[p * K::NR + j] = 0.0;
                    }
                }
            }
        }
        jr += K::NR;
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::boxed::Box;
    use std::vec::Vec;

    fn naive(m: usize, n: usize, k: usize, a: View, b: View) -> Vec<f64> {
        let mut c = std::vec![0.0f64; m * n];
        for i in 0..m {
            for j in 0..n {
                for p in 0..k {
                    c[i * n + j] +=
                        a.data[i * a.rs + p * a.cs] as f64 * b.data[p * b.rs + j * b.cs] as f64;
                }
            }
        }
        c
    }

    /// Uniform floats in [-0.5, 0.5) from a xorshift seeded with `x`.
    fn uniform(mut x: u32) -> impl FnMut() -> f32 {
        move || {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            (x >> 8) as f32 / (1u32 << 24) as f32 - 0.5
        }
    }

    /// `data` `[rows, cols]` row-major as a view, or (`trans`) `[cols, rows]` row-major
    /// read as its transpose.
    fn matrix(data: &[f32], rows: usize, cols: usize, trans: bool) -> View<'_> {
        if trans {
            View::trans(data, rows)
        } else {
            View::rows(data, cols)
        }
    }

    /// The two AVX2 shapes sum every element in the same order, so the choice between
    /// them (by shape) never changes a bit.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn both_avx2_shapes_give_the_same_bits() {
        assert!(
            simd::detect() >= simd::Level::Avx2,
            "this test needs a CPU with AVX2 and FMA"
        );
        let mut s = Box::new(GemmScratch::new());
        let mut rnd = uniform(987);
        for &(m, n, k) in &[(32, 420, 64), (64, 90, 128), (33, 70, 300), (7, 1000, 600)] {
            let a: Vec<f32> = (0..m * k).map(|_| rnd()).collect();
            let b: Vec<f32> = (0..k * n).map(|_| rnd()).collect();
            let c0: Vec<f32> = (0..m * n).map(|_| rnd()).collect();
            for (ta, tb) in [(false, false), (true, false), (false, true), (true, true)] {
                let (av, bv) = (matrix(&a, m, k, ta), matrix(&b, k, n, tb));
                for (rs_c, cs_c) in [(n, 1), (1, m)] {
                    let mut six = c0.clone();
                    let mut four = c0.clone();
                    drive::<simd::Avx2>(m, n, k, av, bv, &mut six, rs_c, cs_c, true, &mut s);
                    drive::<simd::Avx2Wide>(m, n, k, av, bv, &mut four, rs_c, cs_c, true, &mut s);
                    assert!(
                        six.iter()
                            .zip(&four)
                            .all(|(x, y)| x.to_bits() == y.to_bits()),
                        "{m} x {n} x {k}, transposes {ta} {tb}, C strides {rs_c} {cs_c}"
                    );
                }
            }
        }
    }

    #[test]
    fn gemm_matches_naive_all_kernels_and_transposes() {
        let mut s = Box::new(GemmScratch::new());
        let mut rnd = uniform(12345);
        for &(m, n, k) in &[
            (1, 1, 1),
            (7, 13, 5),
            (33, 70, 300),
            (100, 1030, 17),
            (16, 400, 256),
        ] {
            let a: Vec<f32> = (0..m * k).map(|_| rnd()).collect();
            let b: Vec<f32> = (0..k * n).map(|_| rnd()).collect();
            for kern in Kernel::available() {
                for ta in [false, true] {
                    for tb in [false, true] {
                        let (av, bv) = (matrix(&a, m, k, ta), matrix(&b, k, n, tb));
                        let want = naive(m, n, k, av, bv);
                        let mut c = std::vec![1.0f32; m * n];
                        kern.gemm(m, n, k, av, bv, &mut c, n, 1, true, &mut s);
                        for (g, w) in c.iter().zip(&want) {
                            assert!(
                                (*g as f64 - 1.0 - w).abs() < 1e-4,
                                "{} {m} {n} {k}",
                                kern.name()
                            );
                        }
                        // Row-major store, overwrite.
                        let mut co = std::vec![7.0f32; m * n];
                        kern.gemm(m, n, k, av, bv, &mut co, n, 1, false, &mut s);
                        for (g, w) in co.iter().zip(&want) {
                            assert!((*g as f64 - w).abs() < 1e-4, "{} overwrite", kern.name());
                        }
                        // Transposed store, overwrite.
                        let mut ct = std::vec![7.0f32; m * n];
                        kern.gemm(m, n, k, av, bv, &mut ct, 1, m, false, &mut s);
                        for i in 0..m {
                            for j in 0..n {
                                assert!((ct[j * m + i] as f64 - want[i * n + j]).abs() < 1e-4);
                            }
                        }
                    }
                }
                let mut y = std::vec![0.5f32; m];
                let x: Vec<f32> = (0..k).map(|i| b[i * n]).collect();
                kern.gemv(&mut y, &a, &x, m, k);
                let want = naive(m, 1, k, View::rows(&a, k), View::rows(&x, 1));
                for (g, w) in y.iter().zip(&want) {
                    assert!((*g as f64 - 0.5 - w).abs() < 1e-4);
                }
            }
        }
    }
}
