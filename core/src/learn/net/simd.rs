//! x86_64 micro-kernels with explicit AVX2+FMA and AVX-512 intrinsics, and the level
//! of them the CPU offers ([`detect`], from [`crate::util::cpu`]).
//!
//! This is the only module of the network with `unsafe`: unaligned vector loads and
//! stores through raw pointers, and calls into `#[target_feature]` functions. Soundness
//! rests on two rules kept here:
//!
//! 1. every pointer access is inside a slice whose length was checked just before
//!    (`assert!` at the top of each entry point, so a wrong length panics instead of
//!    reading out of bounds; the lengths come from the driver, never from input);
//! 2. the `#[target_feature]` functions are only called through [`Avx2`] / [`Avx512`],
//!    which the driver only uses after [`detect`] has seen the features in `cpuid` and
//!    the OS has enabled their register state (`xgetbv`).
//!
//! On other architectures [`detect`] is not compiled; WebAssembly with `simd128` has its
//! own section at the end.
#![allow(unsafe_code)]

#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
pub(super) use wasm_simd::*;
#[cfg(target_arch = "x86_64")]
pub(super) use x86::*;

/// Four correctly rounded square roots in place (`sqrtps`, part of the x86_64 baseline).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(super) fn sqrt4(x: &mut [f32; 4]) {
    use core::arch::x86_64::{_mm_loadu_ps, _mm_sqrt_ps, _mm_storeu_ps};
    // SAFETY: SSE is always enabled on x86_64; the pointers cover exactly the 4 floats
    // of `x`.
    unsafe { _mm_storeu_ps(x.as_mut_ptr(), _mm_sqrt_ps(_mm_loadu_ps(x.as_ptr()))) }
}

/// Four correctly rounded square roots in place.
#[cfg(not(any(
    target_arch = "x86_64",
    all(target_arch = "wasm32", target_feature = "simd128")
)))]
#[inline(always)]
pub(super) fn sqrt4(x: &mut [f32; 4]) {
    for v in x {
        *v = libm::sqrtf(*v);
    }
}

/// Without x86_64 there is no vector transpose: the caller's scalar loop does it.
#[cfg(not(target_arch = "x86_64"))]
pub(super) fn transpose16_u16(_: &mut [u16], _: usize, _: &[u16], _: usize) -> bool {
    false
}

/// Without x86_64 the caller's scalar loop does the first layer's space-to-depth.
#[cfg(not(target_arch = "x86_64"))]
pub(super) fn s2d4_pixels(_: &mut [u16], _: usize, _: usize, _: [&[u8]; 4], _: usize) -> bool {
    false
}

/// One optimizer step compiled for AVX2 where the CPU has it, so that its loops use
/// 8-lane vectors instead of the x86_64 baseline's 4 (the same IEEE operations on each
/// lane: the same bits). False (nothing done) elsewhere.
#[inline(always)]
pub(super) fn optimizer_step_wide(
    o: &super::optim::Optimizer,
    p: &mut [f32],
    g: &[f32],
    m: &mut [f32],
    v: &mut [f32],
    step: u32,
) -> bool {
    #[cfg(target_arch = "x86_64")]
    if x86::detect() >= x86::Level::Avx2 {
        // SAFETY: `detect` saw AVX2 and the OS saving the YMM state.
        unsafe { x86::optimizer_step_avx2(o, p, g, m, v, step) };
        return true;
    }
    let _ = (o, p, g, m, v, step);
    false
}

/// A float buffer as bf16 storage (two per float), so that one caller-owned `[f32]`
/// scratch array holds both kinds of buffers.
pub(super) fn as_bf16_mut(x: &mut [f32]) -> &mut [u16] {
    // SAFETY: u16 has weaker alignment than f32 and every bit pattern is valid for both;
    // the new slice covers exactly the bytes of `x` and borrows it mutably.
    unsafe { core::slice::from_raw_parts_mut(x.as_mut_ptr().cast::<u16>(), 2 * x.len()) }
}

/// Disjoint mutable bands of one slice, each handed to one thread of a
/// [`super::parallel::Parallel`] job: the job is one shared closure, so each thread
/// takes its own band by index, at most once.
pub(super) struct Shares<'a, T> {
    ptr: *mut T,
    bands: [(usize, usize); 16],
    n: usize,
    taken: [core::sync::atomic::AtomicBool; 16],
    _data: core::marker::PhantomData<&'a mut [T]>,
}

// SAFETY: a `Shares` hands each band out at most once (`take` swaps its flag), and the
// bands were checked disjoint and inside the slice, so threads never alias; `T: Send`
// because the bands move to other threads.
unsafe impl<T: Send> Sync for Shares<'_, T> {}

impl<'a, T> Shares<'a, T> {
    /// Most bands (threads) one `Shares` splits into.
    pub const MAX: usize = 16;

    /// Bands `band(0)..band(n - 1)`, which must be ordered, disjoint and inside `data`
    /// (a bug otherwise, so it panics).
    pub fn new(
        data: &'a mut [T],
        band: impl Fn(usize) -> core::ops::Range<usize>,
        n: usize,
    ) -> Self {
        assert!(n <= Self::MAX);
        let mut bands = [(0, 0); 16];
        let mut end = 0;
        for (t, b) in bands.iter_mut().enumerate().take(n) {
            let r = band(t);
            assert!(
                r.start >= end && r.end >= r.start && r.end <= data.len(),
                "bad band {t}"
            );
            *b = (r.start, r.end);
            end = r.end;
        }
        Shares {
            ptr: data.as_mut_ptr(),
            bands,
            n,
            taken: core::array::from_fn(|_| core::sync::atomic::AtomicBool::new(false)),
            _data: core::marker::PhantomData,
        }
    }

    /// Band `t`; panics if `t` is out of range or was taken before.
    pub fn take(&self, t: usize) -> &'a mut [T] {
        assert!(t < self.n, "no band {t}");
        let again = self.taken[t].swap(true, core::sync::atomic::Ordering::AcqRel);
        assert!(!again, "band {t} taken twice");
        let (start, end) = self.bands[t];
        // SAFETY: the band lies inside the borrowed slice and is disjoint from every
        // other band (checked in `new`), and this is its only hand-out (the flag).
        unsafe { core::slice::from_raw_parts_mut(self.ptr.add(start), end - start) }
    }
}

/// Disjoint column bands of one row-major matrix, each written by one thread of a
/// [`super::parallel::Parallel`] job at most once: the columns of a weight gradient that
/// a thread computed for its share of the input channels.
pub(super) struct ColumnShares<'a> {
    ptr: *mut f32,
    rows: usize,
    ld: usize,
    bands: [(usize, usize); 16],
    n: usize,
    taken: [core::sync::atomic::AtomicBool; 16],
    _data: core::marker::PhantomData<&'a mut [f32]>,
}

// SAFETY: as `Shares`: each band is written at most once (`write` swaps its flag), and
// the bands were checked disjoint and inside every row, so threads never alias.
unsafe impl Sync for ColumnShares<'_> {}

impl<'a> ColumnShares<'a> {
    /// Column bands `band(0)..band(n - 1)` of `data` `[rows, ld]`, which must be ordered,
    /// disjoint and inside a row (a bug otherwise, so it panics).
    pub fn new(
        data: &'a mut [f32],
        rows: usize,
        ld: usize,
        band: impl Fn(usize) -> core::ops::Range<usize>,
        n: usize,
    ) -> Self {
        assert!(n <= Shares::<f32>::MAX && rows * ld <= data.len());
        let mut bands = [(0, 0); 16];
        let mut end = 0;
        for (t, b) in bands.iter_mut().enumerate().take(n) {
            let r = band(t);
            assert!(
                r.start >= end && r.end >= r.start && r.end <= ld,
                "bad column band {t}"
            );
            *b = (r.start, r.end);
            end = r.end;
        }
        ColumnShares {
            ptr: data.as_mut_ptr(),
            rows,
            ld,
            bands,
            n,
            taken: core::array::from_fn(|_| core::sync::atomic::AtomicBool::new(false)),
            _data: core::marker::PhantomData,
        }
    }

    /// Copies `src` `[rows, width of band t]` into band `t`'s columns; panics if `t` is
    /// out of range, was written before, or `src` has another size.
    pub fn write(&self, t: usize, src: &[f32]) {
        assert!(t < self.n, "no column band {t}");
        let again = self.taken[t].swap(true, core::sync::atomic::Ordering::AcqRel);
        assert!(!again, "column band {t} written twice");
        let (start, end) = self.bands[t];
        let w = end - start;
        assert_eq!(src.len(), self.rows * w, "column band {t} size");
        for (r, src) in src.chunks_exact(w.max(1)).enumerate().take(self.rows) {
            // SAFETY: row `r < rows` of the borrowed `[rows, ld]` slice, columns
            // `start..end <= ld` (checked in `new`), disjoint from every other band and
            // written only here (the flag); `src` is a different borrow.
            unsafe {
                core::ptr::copy_nonoverlapping(src.as_ptr(), self.ptr.add(r * self.ld + start), w)
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::super::gemm::Micro;
    use core::arch::x86_64::*;

    /// The widest vector extension the CPU and OS support.
    #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
    pub enum Level {
        None = 1,
        Avx2 = 2,
        Avx512 = 3,
    }

    /// The widest of them the CPU and OS support (see [`crate::util::cpu`]).
    pub fn detect() -> Level {
        let f = crate::util::cpu::features();
        if f.avx512f {
            Level::Avx512
        } else if f.avx2_fma {
            Level::Avx2
        } else {
            Level::None
        }
    }

    /// AVX2+FMA micro-kernels of 12 accumulators of 8 lanes: 6 x 16, and 4 x 24 for
    /// the products whose rows (32 or 64 output channels) 6 would not divide. Every
    /// element is the same sum in the same order in both, so they give the same bits.
    pub struct Avx2;
    /// The 4 x 24 shape of [`Avx2`].
    pub struct Avx2Wide;

    macro_rules! avx2_micro {
        ($name:ident, $mr:literal, $nv:literal) => {
            impl Micro for $name {
                const MR: usize = $mr;
                const NR: usize = 8 * $nv;
                #[inline(always)]
                fn run(kc: usize, a: &[f32], b: &[f32], ldb: usize, tile: &mut [f32; 512]) {
                    Self::run_to_c(kc, a, None, b, ldb, tile, Self::NR, false);
                }
                #[inline(always)]
                fn run_rows(
                    kc: usize,
                    a: &[f32],
                    lda: usize,
                    b: &[f32],
                    ldb: usize,
                    tile: &mut [f32; 512],
                ) {
                    Self::run_to_c(kc, a, Some(lda), b, ldb, tile, Self::NR, false);
                }
                #[inline(always)]
                fn run_to_c(
                    kc: usize,
                    a: &[f32],
                    lda: Option<usize>,
                    b: &[f32],
                    ldb: usize,
                    c: &mut [f32],
                    ldc: usize,
                    acc: bool,
                ) -> bool {
                    let (a_rs, a_cs) = match lda {
                        None => (1, Self::MR),
                        Some(lda) => (lda, 1),
                    };
                    assert!(kc > 0 && a.len() > (Self::MR - 1) * a_rs + (kc - 1) * a_cs);
                    assert!(b.len() >= (kc - 1) * ldb + Self::NR);
                    assert!(c.len() >= (Self::MR - 1) * ldc + Self::NR);
                    // SAFETY: lengths checked above; only constructed after `detect` saw
                    // AVX2+FMA.
                    unsafe {
                        ukr_avx2::<$mr, $nv>(
                            kc,
                            a.as_ptr(),
                            a_rs,
                            a_cs,
                            b.as_ptr(),
                            ldb,
                            c.as_mut_ptr(),
                            ldc,
                            acc,
                        );
                    }
                    true
                }
            }
        };
    }
    avx2_micro!(Avx2, 6, 2);
    avx2_micro!(Avx2Wide, 4, 3);

    /// `T[i, 0..8 NV] (+)= Σ_p A[i, p] · B[p, 0..8 NV]` for rows `i` of 0..MR: `A[i, p]`
    /// at `a[i * a_rs + p * a_cs]`, `B[p, ..]` at `b[p * ldb..]`, `T`'s rows `ldt` apart,
    /// added to when `acc` (the sum first, then `T + sum`, as `gemm::store` adds).
    #[allow(clippy::too_many_arguments)]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn ukr_avx2<const MR: usize, const NV: usize>(
        kc: usize,
        a: *const f32,
        a_rs: usize,
        a_cs: usize,
        b: *const f32,
        ldb: usize,
        t: *mut f32,
        ldt: usize,
        acc: bool,
    ) {
        if MR == 4 && NV == 3 {
            // In inline assembly: 12 accumulators, 3 B vectors and a broadcast take all
            // 16 registers, and the compiled intrinsics below spilled an accumulator
            // every step. The same FMAs in the same order.
            // SAFETY: the caller checked that rows 0..4 of A (`a_rs` apart) at columns
            // 0..kc (`a_cs` apart), rows 0..kc of 24 floats of B (`ldb` apart) and rows
            // 0..4 of 24 floats of T (`ldt` apart) are in bounds, and that the CPU has
            // AVX2 and FMA. All vector registers are declared clobbered, the upper
            // halves are cleared at the end (`vzeroupper`), and no stack is touched.
            unsafe {
                core::arch::asm!(
                    "vxorps ymm0, ymm0, ymm0",
                    "vxorps ymm1, ymm1, ymm1",
                    "vxorps ymm2, ymm2, ymm2",
                    "vxorps ymm3, ymm3, ymm3",
                    "vxorps ymm4, ymm4, ymm4",
                    "vxorps ymm5, ymm5, ymm5",
                    "vxorps ymm6, ymm6, ymm6",
                    "vxorps ymm7, ymm7, ymm7",
                    "vxorps ymm8, ymm8, ymm8",
                    "vxorps ymm9, ymm9, ymm9",
                    "vxorps ymm10, ymm10, ymm10",
                    "vxorps ymm11, ymm11, ymm11",
                    "2:",
                    "vmovups ymm12, ymmword ptr [rdx]",
                    "vmovups ymm13, ymmword ptr [rdx + 32]",
                    "vmovups ymm14, ymmword ptr [rdx + 64]",
                    "vbroadcastss ymm15, dword ptr [rsi]",
                    "vfmadd231ps ymm0, ymm15, ymm12",
                    "vfmadd231ps ymm1, ymm15, ymm13",
                    "vfmadd231ps ymm2, ymm15, ymm14",
                    "vbroadcastss ymm15, dword ptr [rsi + {rs}]",
                    "vfmadd231ps ymm3, ymm15, ymm12",
                    "vfmadd231ps ymm4, ymm15, ymm13",
                    "vfmadd231ps ymm5, ymm15, ymm14",
                    "vbroadcastss ymm15, dword ptr [rsi + {rs} * 2]",
                    "vfmadd231ps ymm6, ymm15, ymm12",
                    "vfmadd231ps ymm7, ymm15, ymm13",
                    "vfmadd231ps ymm8, ymm15, ymm14",
                    "vbroadcastss ymm15, dword ptr [rsi + {rs3}]",
                    "vfmadd231ps ymm9, ymm15, ymm12",
                    "vfmadd231ps ymm10, ymm15, ymm13",
                    "vfmadd231ps ymm11, ymm15, ymm14",
                    "add rsi, {cs}",
                    "add rdx, {ldb}",
                    "dec rcx",
                    "jnz 2b",
                    "test {acc:l}, {acc:l}",
                    "jz 3f",
                    "vaddps ymm0, ymm0, ymmword ptr [{t}]",
                    "vaddps ymm1, ymm1, ymmword ptr [{t} + 32]",
                    "vaddps ymm2, ymm2, ymmword ptr [{t} + 64]",
                    "vaddps ymm3, ymm3, ymmword ptr [{t} + {lt}]",
                    "vaddps ymm4, ymm4, ymmword ptr [{t} + {lt} + 32]",
                    "vaddps ymm5, ymm5, ymmword ptr [{t} + {lt} + 64]",
                    "vaddps ymm6, ymm6, ymmword ptr [{t} + {lt} * 2]",
                    "vaddps ymm7, ymm7, ymmword ptr [{t} + {lt} * 2 + 32]",
                    "vaddps ymm8, ymm8, ymmword ptr [{t} + {lt} * 2 + 64]",
                    "vaddps ymm9, ymm9, ymmword ptr [{t} + {lt3}]",
                    "vaddps ymm10, ymm10, ymmword ptr [{t} + {lt3} + 32]",
                    "vaddps ymm11, ymm11, ymmword ptr [{t} + {lt3} + 64]",
                    "3:",
                    "vmovups ymmword ptr [{t}], ymm0",
                    "vmovups ymmword ptr [{t} + 32], ymm1",
                    "vmovups ymmword ptr [{t} + 64], ymm2",
                    "vmovups ymmword ptr [{t} + {lt}], ymm3",
                    "vmovups ymmword ptr [{t} + {lt} + 32], ymm4",
                    "vmovups ymmword ptr [{t} + {lt} + 64], ymm5",
                    "vmovups ymmword ptr [{t} + {lt} * 2], ymm6",
                    "vmovups ymmword ptr [{t} + {lt} * 2 + 32], ymm7",
                    "vmovups ymmword ptr [{t} + {lt} * 2 + 64], ymm8",
                    "vmovups ymmword ptr [{t} + {lt3}], ymm9",
                    "vmovups ymmword ptr [{t} + {lt3} + 32], ymm10",
                    "vmovups ymmword ptr [{t} + {lt3} + 64], ymm11",
                    "vzeroupper",
                    inout("rsi") a => _,
                    inout("rdx") b => _,
                    inout("rcx") kc => _,
                    rs = in(reg) a_rs * 4,
                    rs3 = in(reg) a_rs * 12,
                    cs = in(reg) a_cs * 4,
                    ldb = in(reg) ldb * 4,
                    t = in(reg) t,
                    lt = in(reg) ldt * 4,
                    lt3 = in(reg) ldt * 12,
                    acc = in(reg) u32::from(acc),
                    clobber_abi("C"),
                    options(nostack),
                );
            }
            return;
        }
        unsafe {
            let mut c = [[_mm256_setzero_ps(); NV]; MR];
            for p in 0..kc {
                let mut bv = [_mm256_setzero_ps(); NV];
                for (h, v) in bv.iter_mut().enumerate() {
                    *v = _mm256_loadu_ps(b.add(p * ldb + 8 * h));
                }
                for (i, ci) in c.iter_mut().enumerate() {
                    let ai = _mm256_broadcast_ss(&*a.add(p * a_cs + i * a_rs));
                    for (h, cv) in ci.iter_mut().enumerate() {
                        *cv = _mm256_fmadd_ps(ai, bv[h], *cv);
                    }
                }
            }
            for (i, ci) in c.iter().enumerate() {
                for (h, &v) in ci.iter().enumerate() {
                    let p = t.add(i * ldt + 8 * h);
                    let v = if acc {
                        _mm256_add_ps(_mm256_loadu_ps(p), v)
                    } else {
                        v
                    };
                    _mm256_storeu_ps(p, v);
                }
            }
        }
    }

    /// AVX-512 micro-kernel, 8 x 32: 16 accumulators of 16 lanes, two B vectors and
    /// two broadcast registers, in inline assembly. (Written while the workspace's
    /// MSRV, 1.85, had no AVX-512 intrinsics; the assembler takes the instructions
    /// without a target feature, and `detect` has checked the CPU and OS.) `MR = 8` divides every row count the
    /// network has (channels, batch, patch sizes), so no row of a tile is wasted.
    pub struct Avx512;

    impl Micro for Avx512 {
        const MR: usize = 8;
        const NR: usize = 32;
        #[inline(always)]
        fn run(kc: usize, a: &[f32], b: &[f32], ldb: usize, tile: &mut [f32; 512]) {
            assert!(kc > 0 && a.len() >= kc * 8 && b.len() >= (kc - 1) * ldb + 32);
            debug_assert!(detect() == Level::Avx512);
            // SAFETY: the loop reads kc * 8 floats of `a` and rows 0..kc of 32 floats,
            // `ldb` apart, of `b` (checked above) and writes 8 * 32 <= 512 floats of
            // `tile`. All vector registers are declared clobbered (`clobber_abi`), the
            // upper halves are cleared at the end (`vzeroupper`) so later SSE code pays
            // no transition penalty, and no stack is touched.
            unsafe {
                core::arch::asm!(
                    "vpxord zmm0, zmm0, zmm0",
                    "vpxord zmm1, zmm1, zmm1",
                    "vpxord zmm2, zmm2, zmm2",
                    "vpxord zmm3, zmm3, zmm3",
                    "vpxord zmm4, zmm4, zmm4",
                    "vpxord zmm5, zmm5, zmm5",
                    "vpxord zmm6, zmm6, zmm6",
                    "vpxord zmm7, zmm7, zmm7",
                    "vpxord zmm8, zmm8, zmm8",
                    "vpxord zmm9, zmm9, zmm9",
                    "vpxord zmm10, zmm10, zmm10",
                    "vpxord zmm11, zmm11, zmm11",
                    "vpxord zmm12, zmm12, zmm12",
                    "vpxord zmm13, zmm13, zmm13",
                    "vpxord zmm14, zmm14, zmm14",
                    "vpxord zmm15, zmm15, zmm15",
                    "2:",
                    "vmovups zmm30, zmmword ptr [rdx]",
                    "vmovups zmm31, zmmword ptr [rdx + 64]",
                    "vbroadcastss zmm28, dword ptr [rsi + 0]",
                    "vfmadd231ps zmm0, zmm28, zmm30",
                    "vfmadd231ps zmm1, zmm28, zmm31",
                    "vbroadcastss zmm29, dword ptr [rsi + 4]",
                    "vfmadd231ps zmm2, zmm29, zmm30",
                    "vfmadd231ps zmm3, zmm29, zmm31",
                    "vbroadcastss zmm28, dword ptr [rsi + 8]",
                    "vfmadd231ps zmm4, zmm28, zmm30",
                    "vfmadd231ps zmm5, zmm28, zmm31",
                    "vbroadcastss zmm29, dword ptr [rsi + 12]",
                    "vfmadd231ps zmm6, zmm29, zmm30",
                    "vfmadd231ps zmm7, zmm29, zmm31",
                    "vbroadcastss zmm28, dword ptr [rsi + 16]",
                    "vfmadd231ps zmm8, zmm28, zmm30",
                    "vfmadd231ps zmm9, zmm28, zmm31",
                    "vbroadcastss zmm29, dword ptr [rsi + 20]",
                    "vfmadd231ps zmm10, zmm29, zmm30",
                    "vfmadd231ps zmm11, zmm29, zmm31",
                    "vbroadcastss zmm28, dword ptr [rsi + 24]",
                    "vfmadd231ps zmm12, zmm28, zmm30",
                    "vfmadd231ps zmm13, zmm28, zmm31",
                    "vbroadcastss zmm29, dword ptr [rsi + 28]",
                    "vfmadd231ps zmm14, zmm29, zmm30",
                    "vfmadd231ps zmm15, zmm29, zmm31",
                    "add rsi, 32",
                    "add rdx, r8",
                    "dec rcx",
                    "jnz 2b",
                    "vmovups zmmword ptr [rdi + 0], zmm0",
                    "vmovups zmmword ptr [rdi + 64], zmm1",
                    "vmovups zmmword ptr [rdi + 128], zmm2",
                    "vmovups zmmword ptr [rdi + 192], zmm3",
                    "vmovups zmmword ptr [rdi + 256], zmm4",
                    "vmovups zmmword ptr [rdi + 320], zmm5",
                    "vmovups zmmword ptr [rdi + 384], zmm6",
                    "vmovups zmmword ptr [rdi + 448], zmm7",
                    "vmovups zmmword ptr [rdi + 512], zmm8",
                    "vmovups zmmword ptr [rdi + 576], zmm9",
                    "vmovups zmmword ptr [rdi + 640], zmm10",
                    "vmovups zmmword ptr [rdi + 704], zmm11",
                    "vmovups zmmword ptr [rdi + 768], zmm12",
                    "vmovups zmmword ptr [rdi + 832], zmm13",
                    "vmovups zmmword ptr [rdi + 896], zmm14",
                    "vmovups zmmword ptr [rdi + 960], zmm15",
                    "vzeroupper",
                    inout("rsi") a.as_ptr() => _,
                    inout("rdx") b.as_ptr() => _,
                    inout("rcx") kc => _,
                    in("r8") ldb * 4,
                    in("rdi") tile.as_mut_ptr(),
                    clobber_abi("C"),
                    options(nostack),
                );
            }
        }
        #[inline(always)]
        fn run_rows(kc: usize, a: &[f32], lda: usize, b: &[f32], ldb: usize, t: &mut [f32; 512]) {
            assert!(kc > 0 && a.len() >= 7 * lda + kc && b.len() >= (kc - 1) * ldb + 32);
            debug_assert!(detect() == Level::Avx512);
            // SAFETY: as `run`, with A's 8 rows read in place `lda` apart: rows 0-3 from
            // `rsi`, rows 4-7 from `r10 = rsi + 4 lda`, offsets 0, lda, 2 lda, 3 lda
            // (lengths checked above).
            unsafe {
                core::arch::asm!(
                    "vpxord zmm0, zmm0, zmm0",
                    "vpxord zmm1, zmm1, zmm1",
                    "vpxord zmm2, zmm2, zmm2",
                    "vpxord zmm3, zmm3, zmm3",
                    "vpxord zmm4, zmm4, zmm4",
                    "vpxord zmm5, zmm5, zmm5",
                    "vpxord zmm6, zmm6, zmm6",
                    "vpxord zmm7, zmm7, zmm7",
                    "vpxord zmm8, zmm8, zmm8",
                    "vpxord zmm9, zmm9, zmm9",
                    "vpxord zmm10, zmm10, zmm10",
                    "vpxord zmm11, zmm11, zmm11",
                    "vpxord zmm12, zmm12, zmm12",
                    "vpxord zmm13, zmm13, zmm13",
                    "vpxord zmm14, zmm14, zmm14",
                    "vpxord zmm15, zmm15, zmm15",
                    "2:",
                    "vmovups zmm30, zmmword ptr [rdx]",
                    "vmovups zmm31, zmmword ptr [rdx + 64]",
                    "vbroadcastss zmm28, dword ptr [rsi]",
                    "vfmadd231ps zmm0, zmm28, zmm30",
                    "vfmadd231ps zmm1, zmm28, zmm31",
                    "vbroadcastss zmm29, dword ptr [rsi + r9]",
                    "vfmadd231ps zmm2, zmm29, zmm30",
                    "vfmadd231ps zmm3, zmm29, zmm31",
                    "vbroadcastss zmm28, dword ptr [rsi + r9*2]",
                    "vfmadd231ps zmm4, zmm28, zmm30",
                    "vfmadd231ps zmm5, zmm28, zmm31",
                    "vbroadcastss zmm29, dword ptr [rsi + r11]",
                    "vfmadd231ps zmm6, zmm29, zmm30",
                    "vfmadd231ps zmm7, zmm29, zmm31",
                    "vbroadcastss zmm28, dword ptr [r10]",
                    "vfmadd231ps zmm8, zmm28, zmm30",
                    "vfmadd231ps zmm9, zmm28, zmm31",
                    "vbroadcastss zmm29, dword ptr [r10 + r9]",
                    "vfmadd231ps zmm10, zmm29, zmm30",
                    "vfmadd231ps zmm11, zmm29, zmm31",
                    "vbroadcastss zmm28, dword ptr [r10 + r9*2]",
                    "vfmadd231ps zmm12, zmm28, zmm30",
                    "vfmadd231ps zmm13, zmm28, zmm31",
                    "vbroadcastss zmm29, dword ptr [r10 + r11]",
                    "vfmadd231ps zmm14, zmm29, zmm30",
                    "vfmadd231ps zmm15, zmm29, zmm31",
                    "add rsi, 4",
                    "add r10, 4",
                    "add rdx, r8",
                    "dec rcx",
                    "jnz 2b",
                    "vmovups zmmword ptr [rdi + 0], zmm0",
                    "vmovups zmmword ptr [rdi + 64], zmm1",
                    "vmovups zmmword ptr [rdi + 128], zmm2",
                    "vmovups zmmword ptr [rdi + 192], zmm3",
                    "vmovups zmmword ptr [rdi + 256], zmm4",
                    "vmovups zmmword ptr [rdi + 320], zmm5",
                    "vmovups zmmword ptr [rdi + 384], zmm6",
                    "vmovups zmmword ptr [rdi + 448], zmm7",
                    "vmovups zmmword ptr [rdi + 512], zmm8",
                    "vmovups zmmword ptr [rdi + 576], zmm9",
                    "vmovups zmmword ptr [rdi + 640], zmm10",
                    "vmovups zmmword ptr [rdi + 704], zmm11",
                    "vmovups zmmword ptr [rdi + 768], zmm12",
                    "vmovups zmmword ptr [rdi + 832], zmm13",
                    "vmovups zmmword ptr [rdi + 896], zmm14",
                    "vmovups zmmword ptr [rdi + 960], zmm15",
                    "vzeroupper",
                    inout("rsi") a.as_ptr() => _,
                    inout("r10") a.as_ptr().add(4 * lda) => _,
                    in("r9") lda * 4,
                    in("r11") lda * 12,
                    inout("rdx") b.as_ptr() => _,
                    inout("rcx") kc => _,
                    in("r8") ldb * 4,
                    in("rdi") t.as_mut_ptr(),
                    clobber_abi("C"),
                    options(nostack),
                );
            }
        }
        #[inline(always)]
        fn run_to_c(
            kc: usize,
            a: &[f32],
            lda: Option<usize>,
            b: &[f32],
            ldb: usize,
            c: &mut [f32],
            ldc: usize,
            acc: bool,
        ) -> bool {
            assert!(kc > 0 && b.len() >= (kc - 1) * ldb + 32 && c.len() >= 7 * ldc + 32);
            debug_assert!(detect() == Level::Avx512);
            match lda {
                None => {
                    assert!(a.len() >= kc * 8);
                    // SAFETY: as `run`, but the 8 x 32 result is added to (or written
                    // over) `c`, rows `ldc` apart (length checked above).
                    unsafe {
                        core::arch::asm!(
                        "vpxord zmm0, zmm0, zmm0",
                        "vpxord zmm1, zmm1, zmm1",
                        "vpxord zmm2, zmm2, zmm2",
                        "vpxord zmm3, zmm3, zmm3",
                        "vpxord zmm4, zmm4, zmm4",
                        "vpxord zmm5, zmm5, zmm5",
                        "vpxord zmm6, zmm6, zmm6",
                        "vpxord zmm7, zmm7, zmm7",
                        "vpxord zmm8, zmm8, zmm8",
                        "vpxord zmm9, zmm9, zmm9",
                        "vpxord zmm10, zmm10, zmm10",
                        "vpxord zmm11, zmm11, zmm11",
                        "vpxord zmm12, zmm12, zmm12",
                        "vpxord zmm13, zmm13, zmm13",
                        "vpxord zmm14, zmm14, zmm14",
                        "vpxord zmm15, zmm15, zmm15",
                        "2:",
                        "vmovups zmm30, zmmword ptr [rdx]",
                        "vmovups zmm31, zmmword ptr [rdx + 64]",
                        "vbroadcastss zmm28, dword ptr [rsi + 0]",
                        "vfmadd231ps zmm0, zmm28, zmm30",
                        "vfmadd231ps zmm1, zmm28, zmm31",
                        "vbroadcastss zmm29, dword ptr [rsi + 4]",
                        "vfmadd231ps zmm2, zmm29, zmm30",
                        "vfmadd231ps zmm3, zmm29, zmm31",
                        "vbroadcastss zmm28, dword ptr [rsi + 8]",
                        "vfmadd231ps zmm4, zmm28, zmm30",
                        "vfmadd231ps zmm5, zmm28, zmm31",
                        "vbroadcastss zmm29, dword ptr [rsi + 12]",
                        "vfmadd231ps zmm6, zmm29, zmm30",
                        "vfmadd231ps zmm7, zmm29, zmm31",
                        "vbroadcastss zmm28, dword ptr [rsi + 16]",
                        "vfmadd231ps zmm8, zmm28, zmm30",
                        "vfmadd231ps zmm9, zmm28, zmm31",
                        "vbroadcastss zmm29, dword ptr [rsi + 20]",
                        "vfmadd231ps zmm10, zmm29, zmm30",
                        "vfmadd231ps zmm11, zmm29, zmm31",
                        "vbroadcastss zmm28, dword ptr [rsi + 24]",
                        "vfmadd231ps zmm12, zmm28, zmm30",
                        "vfmadd231ps zmm13, zmm28, zmm31",
                        "vbroadcastss zmm29, dword ptr [rsi + 28]",
                        "vfmadd231ps zmm14, zmm29, zmm30",
                        "vfmadd231ps zmm15, zmm29, zmm31",
                        "add rsi, 32",
                        "add rdx, r8",
                        "dec rcx",
                        "jnz 2b",
                        "test r12, r12",
                        "jz 3f",
                        "vaddps zmm0, zmm0, zmmword ptr [rdi]",
                        "vaddps zmm1, zmm1, zmmword ptr [rdi + 64]",
                        "vmovups zmmword ptr [rdi], zmm0",
                        "vmovups zmmword ptr [rdi + 64], zmm1",
                        "add rdi, r13",
                        "vaddps zmm2, zmm2, zmmword ptr [rdi]",
                        "vaddps zmm3, zmm3, zmmword ptr [rdi + 64]",
                        "vmovups zmmword ptr [rdi], zmm2",
                        "vmovups zmmword ptr [rdi + 64], zmm3",
                        "add rdi, r13",
                        "vaddps zmm4, zmm4, zmmword ptr [rdi]",
                        "vaddps zmm5, zmm5, zmmword ptr [rdi + 64]",
                        "vmovups zmmword ptr [rdi], zmm4",
                        "vmovups zmmword ptr [rdi + 64], zmm5",
                        "add rdi, r13",
                        "vaddps zmm6, zmm6, zmmword ptr [rdi]",
                        "vaddps zmm7, zmm7, zmmword ptr [rdi + 64]",
                        "vmovups zmmword ptr [rdi], zmm6",
                        "vmovups zmmword ptr [rdi + 64], zmm7",
                        "add rdi, r13",
                        "vaddps zmm8, zmm8, zmmword ptr [rdi]",
                        "vaddps zmm9, zmm9, zmmword ptr [rdi + 64]",
                        "vmovups zmmword ptr [rdi], zmm8",
                        "vmovups zmmword ptr [rdi + 64], zmm9",
                        "add rdi, r13",
                        "vaddps zmm10, zmm10, zmmword ptr [rdi]",
                        "vaddps zmm11, zmm11, zmmword ptr [rdi + 64]",
                        "vmovups zmmword ptr [rdi], zmm10",
                        "vmovups zmmword ptr [rdi + 64], zmm11",
                        "add rdi, r13",
                        "vaddps zmm12, zmm12, zmmword ptr [rdi]",
                        "vaddps zmm13, zmm13, zmmword ptr [rdi + 64]",
                        "vmovups zmmword ptr [rdi], zmm12",
                        "vmovups zmmword ptr [rdi + 64], zmm13",
                        "add rdi, r13",
                        "vaddps zmm14, zmm14, zmmword ptr [rdi]",
                        "vaddps zmm15, zmm15, zmmword ptr [rdi + 64]",
                        "vmovups zmmword ptr [rdi], zmm14",
                        "vmovups zmmword ptr [rdi + 64], zmm15",
                        "add rdi, r13",
                        "jmp 4f",
                        "3:",
                        "vmovups zmmword ptr [rdi], zmm0",
                        "vmovups zmmword ptr [rdi + 64], zmm1",
                        "add rdi, r13",
                        "vmovups zmmword ptr [rdi], zmm2",
                        "vmovups zmmword ptr [rdi + 64], zmm3",
                        "add rdi, r13",
                        "vmovups zmmword ptr [rdi], zmm4",
                        "vmovups zmmword ptr [rdi + 64], zmm5",
                        "add rdi, r13",
                        "vmovups zmmword ptr [rdi], zmm6",
                        "vmovups zmmword ptr [rdi + 64], zmm7",
                        "add rdi, r13",
                        "vmovups zmmword ptr [rdi], zmm8",
                        "vmovups zmmword ptr [rdi + 64], zmm9",
                        "add rdi, r13",
                        "vmovups zmmword ptr [rdi], zmm10",
                        "vmovups zmmword ptr [rdi + 64], zmm11",
                        "add rdi, r13",
                        "vmovups zmmword ptr [rdi], zmm12",
                        "vmovups zmmword ptr [rdi + 64], zmm13",
                        "add rdi, r13",
                        "vmovups zmmword ptr [rdi], zmm14",
                        "vmovups zmmword ptr [rdi + 64], zmm15",
                        "add rdi, r13",
                        "4:",
                        "vzeroupper",
                                inout("rsi") a.as_ptr() => _,
                                inout("rdx") b.as_ptr() => _,
                                inout("rcx") kc => _,
                                in("r8") ldb * 4,
                                inout("rdi") c.as_mut_ptr() => _,
                                in("r12") usize::from(acc),
                                in("r13") ldc * 4,
                                clobber_abi("C"),
                                options(nostack),
                            );
                    }
                }
                Some(lda) => {
                    assert!(a.len() >= 7 * lda + kc);
                    // SAFETY: as `run_rows`, with the result going to `c` as above.
                    unsafe {
                        core::arch::asm!(
                        "vpxord zmm0, zmm0, zmm0",
                        "vpxord zmm1, zmm1, zmm1",
                        "vpxord zmm2, zmm2, zmm2",
                        "vpxord zmm3, zmm3, zmm3",
                        "vpxord zmm4, zmm4, zmm4",
                        "vpxord zmm5, zmm5, zmm5",
                        "vpxord zmm6, zmm6, zmm6",
                        "vpxord zmm7, zmm7, zmm7",
                        "vpxord zmm8, zmm8, zmm8",
                        "vpxord zmm9, zmm9, zmm9",
                        "vpxord zmm10, zmm10, zmm10",
                        "vpxord zmm11, zmm11, zmm11",
                        "vpxord zmm12, zmm12, zmm12",
                        "vpxord zmm13, zmm13, zmm13",
                        "vpxord zmm14, zmm14, zmm14",
                        "vpxord zmm15, zmm15, zmm15",
                        "2:",
                        "vmovups zmm30, zmmword ptr [rdx]",
                        "vmovups zmm31, zmmword ptr [rdx + 64]",
                        "vbroadcastss zmm28, dword ptr [rsi]",
                        "vfmadd231ps zmm0, zmm28, zmm30",
                        "vfmadd231ps zmm1, zmm28, zmm31",
                        "vbroadcastss zmm29, dword ptr [rsi + r9]",
                        "vfmadd231ps zmm2, zmm29, zmm30",
                        "vfmadd231ps zmm3, zmm29, zmm31",
                        "vbroadcastss zmm28, dword ptr [rsi + r9*2]",
                        "vfmadd231ps zmm4, zmm28, zmm30",
                        "vfmadd231ps zmm5, zmm28, zmm31",
                        "vbroadcastss zmm29, dword ptr [rsi + r11]",
                        "vfmadd231ps zmm6, zmm29, zmm30",
                        "vfmadd231ps zmm7, zmm29, zmm31",
                        "vbroadcastss zmm28, dword ptr [r10]",
                        "vfmadd231ps zmm8, zmm28, zmm30",
                        "vfmadd231ps zmm9, zmm28, zmm31",
                        "vbroadcastss zmm29, dword ptr [r10 + r9]",
                        "vfmadd231ps zmm10, zmm29, zmm30",
                        "vfmadd231ps zmm11, zmm29, zmm31",
                        "vbroadcastss zmm28, dword ptr [r10 + r9*2]",
                        "vfmadd231ps zmm12, zmm28, zmm30",
                        "vfmadd231ps zmm13, zmm28, zmm31",
                        "vbroadcastss zmm29, dword ptr [r10 + r11]",
                        "vfmadd231ps zmm14, zmm29, zmm30",
                        "vfmadd231ps zmm15, zmm29, zmm31",
                        "add rsi, 4",
                        "add r10, 4",
                        "add rdx, r8",
                        "dec rcx",
                        "jnz 2b",
                        "test r12, r12",
                        "jz 3f",
                        "vaddps zmm0, zmm0, zmmword ptr [rdi]",
                        "vaddps zmm1, zmm1, zmmword ptr [rdi + 64]",
                        "vmovups zmmword ptr [rdi], zmm0",
                        "vmovups zmmword ptr [rdi + 64], zmm1",
                        "add rdi, r13",
                        "vaddps zmm2, zmm2, zmmword ptr [rdi]",
                        "vaddps zmm3, zmm3, zmmword ptr [rdi + 64]",
                        "vmovups zmmword ptr [rdi], zmm2",
                        "vmovups zmmword ptr [rdi + 64], zmm3",
                        "add rdi, r13",
                        "vaddps zmm4, zmm4, zmmword ptr [rdi]",
                        "vaddps zmm5, zmm5, zmmword ptr [rdi + 64]",
                        "vmovups zmmword ptr [rdi], zmm4",
                        "vmovups zmmword ptr [rdi + 64], zmm5",
                        "add rdi, r13",
                        "vaddps zmm6, zmm6, zmmword ptr [rdi]",
                        "vaddps zmm7, zmm7, zmmword ptr [rdi + 64]",
                        "vmovups zmmword ptr [rdi], zmm6",
                        "vmovups zmmword ptr [rdi + 64], zmm7",
                        "add rdi, r13",
                        "vaddps zmm8, zmm8, zmmword ptr [rdi]",
                        "vaddps zmm9, zmm9, zmmword ptr [rdi + 64]",
                        "vmovups zmmword ptr [rdi], zmm8",
                        "vmovups zmmword ptr [rdi + 64], zmm9",
                        "add rdi, r13",
                        "vaddps zmm10, zmm10, zmmword ptr [rdi]",
                        "vaddps zmm11, zmm11, zmmword ptr [rdi + 64]",
                        "vmovups zmmword ptr [rdi], zmm10",
                        "vmovups zmmword ptr [rdi + 64], zmm11",
                        "add rdi, r13",
                        "vaddps zmm12, zmm12, zmmword ptr [rdi]",
                        "vaddps zmm13, zmm13, zmmword ptr [rdi + 64]",
                        "vmovups zmmword ptr [rdi], zmm12",
                        "vmovups zmmword ptr [rdi + 64], zmm13",
                        "add rdi, r13",
                        "vaddps zmm14, zmm14, zmmword ptr [rdi]",
                        "vaddps zmm15, zmm15, zmmword ptr [rdi + 64]",
                        "vmovups zmmword ptr [rdi], zmm14",
                        "vmovups zmmword ptr [rdi + 64], zmm15",
                        "add rdi, r13",
                        "jmp 4f",
                        "3:",
                        "vmovups zmmword ptr [rdi], zmm0",
                        "vmovups zmmword ptr [rdi + 64], zmm1",
                        "add rdi, r13",
                        "vmovups zmmword ptr [rdi], zmm2",
                        "vmovups zmmword ptr [rdi + 64], zmm3",
                        "add rdi, r13",
                        "vmovups zmmword ptr [rdi], zmm4",
                        "vmovups zmmword ptr [rdi + 64], zmm5",
                        "add rdi, r13",
                        "vmovups zmmword ptr [rdi], zmm6",
                        "vmovups zmmword ptr [rdi + 64], zmm7",
                        "add rdi, r13",
                        "vmovups zmmword ptr [rdi], zmm8",
                        "vmovups zmmword ptr [rdi + 64], zmm9",
                        "add rdi, r13",
                        "vmovups zmmword ptr [rdi], zmm10",
                        "vmovups zmmword ptr [rdi + 64], zmm11",
                        "add rdi, r13",
                        "vmovups zmmword ptr [rdi], zmm12",
                        "vmovups zmmword ptr [rdi + 64], zmm13",
                        "add rdi, r13",
                        "vmovups zmmword ptr [rdi], zmm14",
                        "vmovups zmmword ptr [rdi + 64], zmm15",
                        "add rdi, r13",
                        "4:",
                        "vzeroupper",
                                inout("rsi") a.as_ptr() => _,
                                inout("r10") a.as_ptr().add(4 * lda) => _,
                                in("r9") lda * 4,
                                in("r11") lda * 12,
                                inout("rdx") b.as_ptr() => _,
                                inout("rcx") kc => _,
                                in("r8") ldb * 4,
                                inout("rdi") c.as_mut_ptr() => _,
                                in("r12") usize::from(acc),
                                in("r13") ldc * 4,
                                clobber_abi("C"),
                                options(nostack),
                            );
                    }
                }
            }
            true
        }
    }

    /// `dst[c][r] = src[r][c]` for the 16 x 16 block of `u16` at `src` (rows `lds`
    /// apart) into `dst` (rows `ldd` apart), in AVX2 registers: interleaving 16-, 32-
    /// and 64-bit units of row pairs, then swapping 128-bit halves. Returns false (and
    /// writes nothing) without AVX2.
    pub fn transpose16_u16(dst: &mut [u16], ldd: usize, src: &[u16], lds: usize) -> bool {
        if detect() < Level::Avx2 {
            return false;
        }
        assert!(src.len() >= 15 * lds + 16 && dst.len() >= 15 * ldd + 16);
        // SAFETY: the 16 rows of 16 elements read and written lie inside the slices
        // (checked above); AVX2 was seen by `detect`.
        unsafe { transpose16_avx2(dst.as_mut_ptr(), ldd, src.as_ptr(), lds) };
        true
    }

    #[target_feature(enable = "avx2")]
    unsafe fn transpose16_avx2(dst: *mut u16, ldd: usize, src: *const u16, lds: usize) {
        unsafe {
            let mut a = [_mm256_setzero_si256(); 16];
            for (r, v) in a.iter_mut().enumerate() {
                *v = _mm256_loadu_si256(src.add(r * lds).cast());
            }
            // b[2i + h]: rows 2i, 2i + 1 interleaved, elements 4h..4h + 4 of each lane.
            let mut b = [_mm256_setzero_si256(); 16];
            for i in 0..8 {
                b[2 * i] = _mm256_unpacklo_epi16(a[2 * i], a[2 * i + 1]);
                b[2 * i + 1] = _mm256_unpackhi_epi16(a[2 * i], a[2 * i + 1]);
            }
            // c[4j + m]: rows 4j..4j + 4, elements 2m, 2m + 1 of each lane.
            let mut c = [_mm256_setzero_si256(); 16];
            for j in 0..4 {
                for h in 0..2 {
                    let (x, y) = (b[4 * j + h], b[4 * j + 2 + h]);
                    c[4 * j + 2 * h] = _mm256_unpacklo_epi32(x, y);
                    c[4 * j + 2 * h + 1] = _mm256_unpackhi_epi32(x, y);
                }
            }
            // d[8k + e]: rows 8k..8k + 8, element e of the low lane (e + 8 of the high).
            let mut d = [_mm256_setzero_si256(); 16];
            for k in 0..2 {
                for m in 0..4 {
                    let (x, y) = (c[8 * k + m], c[8 * k + 4 + m]);
                    d[8 * k + 2 * m] = _mm256_unpacklo_epi64(x, y);
                    d[8 * k + 2 * m + 1] = _mm256_unpackhi_epi64(x, y);
                }
            }
            for e in 0..8 {
                let lo = _mm256_permute2x128_si256(d[e], d[8 + e], 0x20);
                let hi = _mm256_permute2x128_si256(d[e], d[8 + e], 0x31);
                _mm256_storeu_si256(dst.add(e * ldd).cast(), lo);
                _mm256_storeu_si256(dst.add((e + 8) * ldd).cast(), hi);
            }
        }
    }

    /// The first layer's space-to-depth for stride 4, for one input channel of one row
    /// of output cells: `lines` are the cells' 4 frame lines (`dy` = 0..3), and output
    /// row `x < 4 groups` gets, at `out[x cp + col..][..16]`, pixels `4x..4x + 4` of each
    /// line in turn, as bf16 integers. Per 4 cells: the lines' 4-pixel units transposed
    /// as a 4 x 4 block of u32, then each 16-byte row widened to f32 and its upper
    /// halves kept (exact for integers up to 256). False (nothing written) without AVX2.
    pub fn s2d4_pixels(
        out: &mut [u16],
        cp: usize,
        col: usize,
        lines: [&[u8]; 4],
        groups: usize,
    ) -> bool {
        if detect() < Level::Avx2 {
            return false;
        }
        if groups == 0 {
            return true;
        }
        assert!(out.len() >= (4 * groups - 1) * cp + col + 16);
        assert!(lines.iter().all(|l| l.len() >= 16 * groups));
        // SAFETY: the rows written and the 16-byte units read lie inside the slices
        // (checked above); AVX2 was seen by `detect`.
        unsafe { s2d4_avx2(out.as_mut_ptr(), cp, col, lines.map(<[u8]>::as_ptr), groups) };
        true
    }

    #[target_feature(enable = "avx2")]
    unsafe fn s2d4_avx2(
        out: *mut u16,
        cp: usize,
        col: usize,
        lines: [*const u8; 4],
        groups: usize,
    ) {
        unsafe {
            for g in 0..groups {
                let l0 = _mm_loadu_si128(lines[0].add(16 * g).cast());
                let l1 = _mm_loadu_si128(lines[1].add(16 * g).cast());
                let l2 = _mm_loadu_si128(lines[2].add(16 * g).cast());
                let l3 = _mm_loadu_si128(lines[3].add(16 * g).cast());
                // Units (u32 of 4 pixels) of lines 0, 1 and of lines 2, 3 interleaved, then
                // 64-bit halves paired: cell k holds unit k of lines 0..3.
                let (a, b) = (_mm_unpacklo_epi32(l0, l1), _mm_unpackhi_epi32(l0, l1));
                let (c, d) = (_mm_unpacklo_epi32(l2, l3), _mm_unpackhi_epi32(l2, l3));
                let cells = [
                    _mm_unpacklo_epi64(a, c),
                    _mm_unpackhi_epi64(a, c),
                    _mm_unpacklo_epi64(b, d),
                    _mm_unpackhi_epi64(b, d),
                ];
                for (k, v) in cells.into_iter().enumerate() {
                    let lo = _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(v));
                    let hi = _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(_mm_srli_si128(v, 8)));
                    let lo = _mm256_srli_epi32(_mm256_castps_si256(lo), 16);
                    let hi = _mm256_srli_epi32(_mm256_castps_si256(hi), 16);
                    // packus interleaves the 128-bit lanes: put the 64-bit quarters back.
                    let row = _mm256_permute4x64_epi64(_mm256_packus_epi32(lo, hi), 0xD8);
                    _mm256_storeu_si256(out.add((4 * g + k) * cp + col).cast(), row);
                }
            }
        }
    }

    /// [`super::optimizer_step_wide`]'s AVX2 body: the step's loops inlined here.
    #[target_feature(enable = "avx2")]
    pub(in super::super) unsafe fn optimizer_step_avx2(
        o: &super::super::optim::Optimizer,
        p: &mut [f32],
        g: &[f32],
        m: &mut [f32],
        v: &mut [f32],
        step: u32,
    ) {
        o.step_lanes(p, g, m, v, step)
    }

    /// `y[j] += W[j, :] · x` with AVX2+FMA, four rows at a time. The caller has sliced
    /// `y` to `rows`, `w` to `rows * cols` and `x` to `cols`.
    pub fn gemv_avx2(y: &mut [f32], w: &[f32], x: &[f32], cols: usize) {
        assert!(x.len() == cols && w.len() == y.len() * cols);
        assert!(detect() >= Level::Avx2);
        // SAFETY: lengths checked above, features checked by `detect`.
        unsafe { gemv_avx2_imp(y, w, x, cols) }
    }

    #[target_feature(enable = "avx2,fma")]
    unsafe fn gemv_avx2_imp(y: &mut [f32], w: &[f32], x: &[f32], cols: usize) {
        unsafe {
            let rows = y.len();
            let xp = x.as_ptr();
            let vec_end = cols / 8 * 8;
            let hsum = |v: __m256| {
                let s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
                let s = _mm_add_ps(s, _mm_movehl_ps(s, s));
                let s = _mm_add_ss(s, _mm_shuffle_ps(s, s, 1));
                _mm_cvtss_f32(s)
            };
            let mut j = 0;
            while j + 4 <= rows {
                let r = [0, 1, 2, 3].map(|q| w.as_ptr().add((j + q) * cols));
                let mut acc = [_mm256_setzero_ps(); 4];
                let mut p = 0;
                while p < vec_end {
                    let xv = _mm256_loadu_ps(xp.add(p));
                    for q in 0..4 {
                        acc[q] = _mm256_fmadd_ps(_mm256_loadu_ps(r[q].add(p)), xv, acc[q]);
                    }
                    p += 8;
                }
                for q in 0..4 {
                    let mut s = hsum(acc[q]);
                    for t in vec_end..cols {
                        s += *r[q].add(t) * *xp.add(t);
                    }
                    y[j + q] += s;
                }
                j += 4;
            }
            while j < rows {
                let r = w.as_ptr().add(j * cols);
                let mut acc = _mm256_setzero_ps();
                let mut p = 0;
                while p < vec_end {
                    acc =
                        _mm256_fmadd_ps(_mm256_loadu_ps(r.add(p)), _mm256_loadu_ps(xp.add(p)), acc);
                    p += 8;
                }
                let mut s = hsum(acc);
                for t in vec_end..cols {
                    s += *r.add(t) * *xp.add(t);
                }
                y[j] += s;
                j += 1;
            }
        }
    }

    /// For the core's own tests: asks Linux for the AMX tile state (the host does this
    /// in a real program) and tells whether it was granted.
    #[cfg(all(test, target_os = "linux"))]
    pub fn request_amx_for_tests() -> bool {
        let ret: i64;
        // SAFETY: the `arch_prctl` system call (158) with ARCH_REQ_XCOMP_PERM (0x1023)
        // and XTILEDATA (18) only changes this process's permissions; `syscall`
        // clobbers rcx and r11.
        unsafe {
            core::arch::asm!("syscall", inlateout("rax") 158i64 => ret, in("rdi") 0x1023i64,
                in("rsi") 18i64, lateout("rcx") _, lateout("r11") _, options(nostack));
        }
        ret == 0
    }

    // ---- bf16: detection, the AVX-512-BF16 and AMX kernels of `bf16::Bf16Kernel` ----

    /// What the CPU and OS offer the bf16 product.
    #[derive(Clone, Copy, Debug, Default)]
    pub struct Bf16Caps {
        /// AVX-512 F with ZMM state, and AVX512_BF16 (`vdpbf16ps`).
        pub avx512_bf16: bool,
        /// AMX-TILE and AMX-BF16, with the tile state enabled in XCR0. A Linux process
        /// must still ask for it (`arch_prctl(ARCH_REQ_XCOMP_PERM, XTILEDATA)`) before the
        /// first tile instruction; that is the host's call, passed in as `amx_permitted`.
        pub amx: bool,
    }

    /// From [`crate::util::cpu`].
    pub fn bf16_caps() -> Bf16Caps {
        let f = crate::util::cpu::features();
        Bf16Caps {
            avx512_bf16: f.avx512_bf16,
            amx: f.amx_bf16,
        }
    }

    use super::super::bf16::{Shape, Term};

    /// `dst[i] = bf16(src[i])` with `vcvtneps2bf16`, 16 at a time (round to nearest
    /// even; subnormal inputs become zero and NaN stays NaN, as [`super::super::bf16::to_bf16`]).
    /// Returns how many it converted (a multiple of 16); the caller converts the rest.
    pub fn round_avx512_bf16(dst: &mut [u16], src: &[f32]) -> usize {
        let n = dst.len().min(src.len()) / 16 * 16;
        if n == 0 {
            return 0;
        }
        // SAFETY: only called after `bf16_caps` saw AVX512_BF16 (and AVX-512 F with ZMM
        // state); the loop reads `n` floats of `src` and writes `n` u16 of `dst`, both
        // inside the slices; the registers used are declared clobbered and the upper
        // halves cleared at the end.
        unsafe {
            core::arch::asm!(
                "2:",
                "vmovups zmm0, zmmword ptr [rsi]",
                "vcvtneps2bf16 ymm1, zmm0",
                "vmovdqu16 ymmword ptr [rdi], ymm1",
                "add rsi, 64",
                "add rdi, 32",
                "dec rcx",
                "jnz 2b",
                "vzeroupper",
                inout("rsi") src.as_ptr() => _,
                inout("rdi") dst.as_mut_ptr() => _,
                inout("rcx") n / 16 => _,
                out("zmm0") _,
                out("zmm1") _,
                options(nostack),
            );
        }
        n
    }

    /// The text of one `vdpbf16ps` block: 16 accumulators (C rows `r12` bytes apart from
    /// `rdi`, zeroed when `r13` is 1, else loaded), then `rcx` depth pairs, each loading
    /// the B vectors (`rdx`, rows `r8` bytes apart) and, per row of A, broadcasting the
    /// row's pair into `zmm28` and multiplying it with every B vector; then C stored.
    /// Every instruction comes from the lists: each row names its accumulators with
    /// their byte offset in the C row and B register, and where its A pair is read.
    macro_rules! vdpbf16_block {
        (
            setup: [$($setup:literal),*];
            b: [$($breg:literal @ $boff:literal),+];
            rows: [$( [$($acc:literal : $off:literal : $bv:literal),+] @ $addr:literal ),+];
            step: [$($step:literal),+]
        ) => {
            concat!(
                "mov rax, rdi\n",
                "test r13, r13\n",
                "jz 3f\n",
                $( $( "vpxord ", $acc, ", ", $acc, ", ", $acc, "\n", )+ )+
                "jmp 4f\n",
                "3:\n",
                $( $( "vmovups ", $acc, ", zmmword ptr [rax + ", $off, "]\n", )+ "add rax, r12\n", )+
                "4:\n",
                $( $setup, "\n", )*
                "2:\n",
                $( "vmovdqu16 ", $breg, ", zmmword ptr [rdx + ", $boff, "]\n", )+
                $(
                    "vpbroadcastd zmm28, dword ptr ", $addr, "\n",
                    $( "vdpbf16ps ", $acc, ", zmm28, ", $bv, "\n", )+
                )+
                $( $step, "\n", )+
                "add rdx, r8\n",
                "dec rcx\n",
                "jnz 2b\n",
                "mov rax, rdi\n",
                $( $( "vmovups zmmword ptr [rax + ", $off, "], ", $acc, "\n", )+ "add rax, r12\n", )+
                "vzeroupper\n",
            )
        };
    }

    /// `vdpbf16ps` kernel, 16 accumulators per block so that the multiply-adds' latency
    /// is hidden: 8 rows x 32 columns (two B vectors per pair) where `n` allows, else
    /// 16 rows x 16 columns. Written in `asm!` like the f32 kernels, so that no target
    /// feature (and no newer compiler) is needed.
    pub fn gemm_avx512_bf16(s: Shape, terms: &[Term<'_>], c: &mut [f32], accumulate: bool) {
        let (lda_b, ldb_b, ldc_b) = (2 * s.lda, 4 * s.n, 4 * s.ldc);
        let c = c.as_mut_ptr();
        let wide = s.n.is_multiple_of(32);
        let (rows, cols) = if wide { (8, 32) } else { (16, 16) };
        for i0 in (0..s.m).step_by(rows) {
            for j0 in (0..s.n).step_by(cols) {
                let mut first = !accumulate;
                for t in terms {
                    let a = t.a[(t.a_row + i0) * s.lda..].as_ptr();
                    let b = t.b[2 * j0..].as_ptr();
                    let cp = c.wrapping_add(i0 * s.ldc + j0);
                    // SAFETY: `bf16::Bf16Kernel` selects this kernel only after
                    // `bf16_caps` saw AVX-512 F (with ZMM state) and AVX512_BF16, and
                    // `bf16::check` verified the operands against the shape (m a
                    // multiple of 16, n of 16, or of 32 for the wide blocks): the loop
                    // reads rows i0..i0 + rows of A (k / 2 pairs each, `lda_b` bytes
                    // apart), k / 2 rows of B (`ldb_b` apart) from column j0, and reads
                    // and writes `rows` rows of `cols` floats of C (`ldc_b` apart). All
                    // vector registers are declared clobbered (`clobber_abi`), the upper
                    // halves are cleared at the end, no stack is touched.
                    unsafe {
                        if wide {
                            core::arch::asm!(
                                vdpbf16_block!(
                                    setup: ["lea r10, [rsi + r9*4]", "lea r11, [r9 + r9*2]"];
                                    b: ["zmm30" @ "0", "zmm31" @ "64"];
                                    rows: [
                                        ["zmm0":"0":"zmm30", "zmm1":"64":"zmm31"] @ "[rsi]",
                                        ["zmm2":"0":"zmm30", "zmm3":"64":"zmm31"] @ "[rsi + r9]",
                                        ["zmm4":"0":"zmm30", "zmm5":"64":"zmm31"] @ "[rsi + r9*2]",
                                        ["zmm6":"0":"zmm30", "zmm7":"64":"zmm31"] @ "[rsi + r11]",
                                        ["zmm8":"0":"zmm30", "zmm9":"64":"zmm31"] @ "[r10]",
                                        ["zmm10":"0":"zmm30", "zmm11":"64":"zmm31"] @ "[r10 + r9]",
                                        ["zmm12":"0":"zmm30", "zmm13":"64":"zmm31"] @ "[r10 + r9*2]",
                                        ["zmm14":"0":"zmm30", "zmm15":"64":"zmm31"] @ "[r10 + r11]"
                                    ];
                                    step: ["add rsi, 4", "add r10, 4"]
                                ),
                                inout("rsi") a => _,
                                inout("rdx") b => _,
                                inout("rcx") s.k / 2 => _,
                                in("rdi") cp,
                                in("r8") ldb_b,
                                in("r9") lda_b,
                                in("r12") ldc_b,
                                in("r13") usize::from(first),
                                out("rax") _,
                                out("r10") _,
                                out("r11") _,
                                clobber_abi("C"),
                                options(nostack),
                            );
                        } else {
                            core::arch::asm!(
                                vdpbf16_block!(
                                    setup: [
                                        "lea r10, [rsi + r9*4]",
                                        "lea r14, [rsi + r9*8]",
                                        "lea r15, [r10 + r9*8]",
                                        "lea r11, [r9 + r9*2]"
                                    ];
                                    b: ["zmm30" @ "0"];
                                    rows: [
                                        ["zmm0":"0":"zmm30"] @ "[rsi]",
                                        ["zmm1":"0":"zmm30"] @ "[rsi + r9]",
                                        ["zmm2":"0":"zmm30"] @ "[rsi + r9*2]",
                                        ["zmm3":"0":"zmm30"] @ "[rsi + r11]",
                                        ["zmm4":"0":"zmm30"] @ "[r10]",
                                        ["zmm5":"0":"zmm30"] @ "[r10 + r9]",
                                        ["zmm6":"0":"zmm30"] @ "[r10 + r9*2]",
                                        ["zmm7":"0":"zmm30"] @ "[r10 + r11]",
                                        ["zmm8":"0":"zmm30"] @ "[r14]",
                                        ["zmm9":"0":"zmm30"] @ "[r14 + r9]",
                                        ["zmm10":"0":"zmm30"] @ "[r14 + r9*2]",
                                        ["zmm11":"0":"zmm30"] @ "[r14 + r11]",
                                        ["zmm12":"0":"zmm30"] @ "[r15]",
                                        ["zmm13":"0":"zmm30"] @ "[r15 + r9]",
                                        ["zmm14":"0":"zmm30"] @ "[r15 + r9*2]",
                                        ["zmm15":"0":"zmm30"] @ "[r15 + r11]"
                                    ];
                                    step: ["add rsi, 4", "add r10, 4", "add r14, 4", "add r15, 4"]
                                ),
                                inout("rsi") a => _,
                                inout("rdx") b => _,
                                inout("rcx") s.k / 2 => _,
                                in("rdi") cp,
                                in("r8") ldb_b,
                                in("r9") lda_b,
                                in("r12") ldc_b,
                                in("r13") usize::from(first),
                                out("rax") _,
                                out("r10") _,
                                out("r11") _,
                                out("r14") _,
                                out("r15") _,
                                clobber_abi("C"),
                                options(nostack),
                            );
                        }
                    }
                    first = false;
                }
                if terms.is_empty() && !accumulate {
                    for r in 0..rows {
                        // SAFETY: row i0 + r, columns j0..j0 + cols of C are in bounds.
                        unsafe { core::ptr::write_bytes(c.add((i0 + r) * s.ldc + j0), 0, cols) };
                    }
                }
            }
        }
    }

    /// AVX2+FMA kernel for CPUs without bf16 arithmetic: each bf16 widened to its f32
    /// (a shift or a mask: bf16 is the top half of an f32) and multiplied in f32. Blocks
    /// of 4 rows x 16 columns (8 accumulators); per depth pair the two B vectors of the
    /// block are split into their even- and odd-depth halves, and each row's A pair is
    /// broadcast once and split the same way. The order of the additions is the
    /// portable kernel's (terms, pairs, the even product before the odd one), and a
    /// product of two bf16 is exact in f32, so a fused multiply-add rounds exactly as
    /// the portable kernel's separate multiply and add: the results are its bits, except
    /// where it skips an all-zero pair of A (which can only change the sign of a zero, or
    /// an infinite weight times a zero activation).
    pub fn gemm_avx2_bf16(s: Shape, terms: &[Term<'_>], c: &mut [f32], accumulate: bool) {
        assert!(detect() >= Level::Avx2);
        // SAFETY: AVX2 and FMA were seen by `detect` (asserted above); `bf16::check`
        // verified the operands against the shape, and the kernel stays inside it.
        unsafe { gemm_avx2_bf16_imp(s, terms, c, accumulate) }
    }

    #[target_feature(enable = "avx2,fma")]
    unsafe fn gemm_avx2_bf16_imp(s: Shape, terms: &[Term<'_>], c: &mut [f32], accumulate: bool) {
        // SAFETY (every access below): A rows `t.a_row + i0 .. + 4` hold `s.k` bf16 from
        // their start, B holds `k / 2` pair rows of `2 n` bf16, and C rows `i0 .. i0 + 4`
        // hold `n` floats from `ldc` apart, all checked by `bf16::check`; j0 + 16 <= n.
        unsafe {
            let high = _mm256_set1_epi32(0xffff_0000u32 as i32);
            let cp = c.as_mut_ptr();
            for i0 in (0..s.m).step_by(4) {
                for j0 in (0..s.n).step_by(16) {
                    let mut acc = [[_mm256_setzero_ps(); 2]; 4];
                    if accumulate {
                        for (r, ar) in acc.iter_mut().enumerate() {
                            let row = cp.add((i0 + r) * s.ldc + j0);
                            ar[0] = _mm256_loadu_ps(row);
                            ar[1] = _mm256_loadu_ps(row.add(8));
                        }
                    }
                    for t in terms {
                        let a = t.a.as_ptr().add((t.a_row + i0) * s.lda);
                        let b = t.b.as_ptr().add(2 * j0);
                        for p2 in 0..s.k / 2 {
                            let bp = b.add(p2 * 2 * s.n);
                            let v0 = _mm256_loadu_si256(bp.cast());
                            let v1 = _mm256_loadu_si256(bp.add(16).cast());
                            let b_even = [
                                _mm256_castsi256_ps(_mm256_slli_epi32(v0, 16)),
                                _mm256_castsi256_ps(_mm256_slli_epi32(v1, 16)),
                            ];
                            let b_odd = [
                                _mm256_castsi256_ps(_mm256_and_si256(v0, high)),
                                _mm256_castsi256_ps(_mm256_and_si256(v1, high)),
                            ];
                            for (r, ar) in acc.iter_mut().enumerate() {
                                let pair = a.add(r * s.lda + 2 * p2).cast::<i32>().read_unaligned();
                                let pv = _mm256_set1_epi32(pair);
                                let a_even = _mm256_castsi256_ps(_mm256_slli_epi32(pv, 16));
                                let a_odd = _mm256_castsi256_ps(_mm256_and_si256(pv, high));
                                for q in 0..2 {
                                    ar[q] = _mm256_fmadd_ps(a_even, b_even[q], ar[q]);
                                    ar[q] = _mm256_fmadd_ps(a_odd, b_odd[q], ar[q]);
                                }
                            }
                        }
                    }
                    for (r, ar) in acc.iter().enumerate() {
                        let row = cp.add((i0 + r) * s.ldc + j0);
                        _mm256_storeu_ps(row, ar[0]);
                        _mm256_storeu_ps(row.add(8), ar[1]);
                    }
                }
            }
        }
    }

    /// The tile palette: C in tmm0..tmm3 (2 x 2 tiles of 16 x 16 f32), A in tmm4, tmm5
    /// (16 rows x 32 bf16), B in tmm6, tmm7 (16 pairs x 16 columns x 2 bf16): every tile
    /// 16 rows of 64 bytes.
    #[repr(C, align(64))]
    struct TileConfig([u8; 64]);

    const TILE_CONFIG: TileConfig = {
        let mut cfg = [0u8; 64];
        cfg[0] = 1; // palette 1
        let mut t = 0;
        while t < 8 {
            cfg[16 + 2 * t] = 64; // bytes per row
            cfg[48 + t] = 16; // rows
            t += 1;
        }
        TileConfig(cfg)
    };

    /// One AMX instruction (or a few) on fixed tile registers, as an `asm!` statement.
    /// Tile registers are never used by compiled code, so they keep their contents from
    /// one statement to the next within a product.
    macro_rules! amx {
        ($($insn:expr),+ $(; $($name:ident = $val:expr),*)?) => {
            core::arch::asm!($($insn),+ $(, $($name = in(reg) $val),*)?, options(nostack))
        };
    }

    /// C tile (r, c) of a block, loaded, zeroed or stored; A and B tiles loaded; one
    /// `tdpbf16ps` per (r, c). Generated for every register so that the blocks below
    /// are plain loops.
    macro_rules! tile_ops {
        ($( $t:literal ),*) => {
            #[inline(always)]
            unsafe fn c_load(t: usize, p: *const f32, stride: usize) {
                // SAFETY: the caller passes a tile's worth of rows `stride` bytes apart.
                unsafe { match t { $( $t => amx!(concat!("tileloadd tmm", $t, ", [{p} + {s}*1]"); p = p, s = stride), )* _ => unreachable!() } }
            }
            #[inline(always)]
            unsafe fn c_store(t: usize, p: *mut f32, stride: usize) {
                // SAFETY: as `c_load`.
                unsafe { match t { $( $t => amx!(concat!("tilestored [{p} + {s}*1], tmm", $t); p = p, s = stride), )* _ => unreachable!() } }
            }
            #[inline(always)]
            unsafe fn c_zero(t: usize) {
                // SAFETY: touches only the tile register.
                unsafe { match t { $( $t => amx!(concat!("tilezero tmm", $t)), )* _ => unreachable!() } }
            }
        };
    }
    tile_ops!(0, 1, 2, 3);

    /// Loads A tile `r` (tmm4 + r) and B tile `c` (tmm6 + c).
    #[inline(always)]
    unsafe fn ab_load(
        a: [*const u16; 2],
        lda_bytes: usize,
        b: [*const u16; 2],
        ldb_bytes: usize,
        rows: usize,
        cols: usize,
    ) {
        // SAFETY: the caller passes tiles inside the operands.
        unsafe {
            amx!("tileloadd tmm4, [{p} + {s}*1]"; p = a[0], s = lda_bytes);
            if rows > 1 {
                amx!("tileloadd tmm5, [{p} + {s}*1]"; p = a[1], s = lda_bytes);
            }
            amx!("tileloadd tmm6, [{p} + {s}*1]"; p = b[0], s = ldb_bytes);
            if cols > 1 {
                amx!("tileloadd tmm7, [{p} + {s}*1]"; p = b[1], s = ldb_bytes);
            }
        }
    }

    /// The products of a block of `rows x cols` C tiles (each 1 or 2).
    #[inline(always)]
    unsafe fn dp_tiles(rows: usize, cols: usize) {
        // SAFETY: tile registers only.
        unsafe {
            amx!("tdpbf16ps tmm0, tmm4, tmm6");
            if cols > 1 {
                amx!("tdpbf16ps tmm1, tmm4, tmm7");
            }
            if rows > 1 {
                amx!("tdpbf16ps tmm2, tmm5, tmm6");
                if cols > 1 {
                    amx!("tdpbf16ps tmm3, tmm5, tmm7");
                }
            }
        }
    }

    /// AMX kernel: blocks of 2 x 2 tiles (32 x 32 outputs), 1-tile edges.
    pub fn gemm_amx(s: Shape, terms: &[Term<'_>], c: &mut [f32], accumulate: bool) {
        let c = c.as_mut_ptr();
        // SAFETY: `bf16::Bf16Kernel` only selects this kernel after `bf16_caps` saw AMX
        // and the host said the OS allows this process to use it; `bf16::check`
        // verified every operand's length against the shape, and every tile below lies
        // inside it (m, n multiples of 16, k of 32). The configuration is loaded before
        // the first tile instruction and released after the last.
        unsafe {
            amx!("ldtilecfg [{p}]"; p = TILE_CONFIG.0.as_ptr());
            let (lda_b, ldb_b, ldc_b) = (2 * s.lda, 4 * s.n, 4 * s.ldc);
            let mut i0 = 0;
            while i0 < s.m {
                let rows = ((s.m - i0) / 16).min(2);
                let mut j0 = 0;
                while j0 < s.n {
                    let cols = ((s.n - j0) / 16).min(2);
                    for r in 0..rows {
                        for q in 0..cols {
                            let p = c.add((i0 + 16 * r) * s.ldc + j0 + 16 * q);
                            if accumulate {
                                c_load(2 * r + q, p, ldc_b);
                            } else {
                                c_zero(2 * r + q);
                            }
                        }
                    }
                    for t in terms {
                        let a0 = t.a.as_ptr().add((t.a_row + i0) * s.lda);
                        for k0 in (0..s.k).step_by(32) {
                            let a = [a0.add(k0), a0.wrapping_add(16 * s.lda + k0)];
                            let b0 = t.b.as_ptr().add(k0 * s.n + 2 * j0);
                            ab_load(a, lda_b, [b0, b0.wrapping_add(32)], ldb_b, rows, cols);
                            dp_tiles(rows, cols);
                        }
                    }
                    for r in 0..rows {
                        for q in 0..cols {
                            let p = c.add((i0 + 16 * r) * s.ldc + j0 + 16 * q);
                            c_store(2 * r + q, p, ldc_b);
                        }
                    }
                    j0 += 16 * cols;
                }
                i0 += 16 * rows;
            }
            amx!("tilerelease");
        }
    }
}

/// WebAssembly SIMD (`simd128`, a build-time feature: a module using it does not
/// validate on an engine without it, so there is nothing to detect at run time). The
/// unsafe parts are vector loads and stores through raw pointers, under rule 1 above.
///
/// [`Simd128`] is the portable kernel's 4 x 8 tile with the same order of operations
/// (a product, then a sum, per `p`: WebAssembly has no fused multiply-add), so its
/// results are bit for bit the portable kernel's; it is faster because it broadcasts
/// `A` with one `v128.load32_splat` and adds its tile into `C` directly (`run_to_c`)
/// instead of going through the driver's tile buffer.
#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
mod wasm_simd {
    use super::super::gemm::Micro;
    use core::arch::wasm32::*;

    /// Four correctly rounded square roots in place (`f32x4.sqrt`; `libm::sqrtf` would
    /// compute them in software).
    #[inline(always)]
    pub fn sqrt4(x: &mut [f32; 4]) {
        let r = f32x4_sqrt(f32x4(x[0], x[1], x[2], x[3]));
        *x = [
            f32x4_extract_lane::<0>(r),
            f32x4_extract_lane::<1>(r),
            f32x4_extract_lane::<2>(r),
            f32x4_extract_lane::<3>(r),
        ];
    }

    /// The simd128 micro-kernel, 4 x 8 (8 accumulators of 4 lanes).
    pub struct Simd128;

    impl Micro for Simd128 {
        const MR: usize = 4;
        const NR: usize = 8;
        #[inline(always)]
        fn run(kc: usize, a: &[f32], b: &[f32], ldb: usize, tile: &mut [f32; 512]) {
            assert!(kc > 0 && a.len() >= kc * 4 && b.len() >= (kc - 1) * ldb + 8);
            // SAFETY: lengths checked above; the tile holds 512 >= 32 floats.
            unsafe { to_tile(ukr(kc, a.as_ptr(), 1, 4, b.as_ptr(), ldb), tile) }
        }
        #[inline(always)]
        fn run_rows(kc: usize, a: &[f32], lda: usize, b: &[f32], ldb: usize, t: &mut [f32; 512]) {
            assert!(kc > 0 && a.len() >= 3 * lda + kc && b.len() >= (kc - 1) * ldb + 8);
            // SAFETY: as `run`, with A's rows `lda` apart (checked above).
            unsafe { to_tile(ukr(kc, a.as_ptr(), lda, 1, b.as_ptr(), ldb), t) }
        }
        #[inline(always)]
        fn run_to_c(
            kc: usize,
            a: &[f32],
            lda: Option<usize>,
            b: &[f32],
            ldb: usize,
            c: &mut [f32],
            ldc: usize,
            acc: bool,
        ) -> bool {
            assert!(kc > 0 && b.len() >= (kc - 1) * ldb + 8 && c.len() >= 3 * ldc + 8);
            let (a_rs, a_cs) = match lda {
                None => (1, 4),
                Some(lda) => (lda, 1),
            };
            assert!(a.len() > 3 * a_rs + (kc - 1) * a_cs);
            // SAFETY: the kernel reads rows 0..4 of A (`a_rs` apart) at columns 0..kc
            // (`a_cs` apart) and rows 0..kc of 8 floats of B, `ldb` apart; it adds to or
            // writes rows 0..4 of 8 floats of C, `ldc` apart (all checked above).
            unsafe {
                let t = ukr(kc, a.as_ptr(), a_rs, a_cs, b.as_ptr(), ldb);
                for (i, ti) in t.iter().enumerate() {
                    for (h, &v) in ti.iter().enumerate() {
                        let p = c.as_mut_ptr().add(i * ldc + 4 * h).cast::<v128>();
                        let v = if acc { f32x4_add(v128_load(p), v) } else { v };
                        v128_store(p, v);
                    }
                }
            }
            true
        }
    }

    /// `Σ_p A[i, p] · B[p, 0..8]` for rows `i` of 0..4, `A[i, p]` at `a[i * a_rs + p *
    /// a_cs]`, `B[p, ..]` at `b[p * ldb..]`.
    #[inline(always)]
    unsafe fn ukr(
        kc: usize,
        a: *const f32,
        a_rs: usize,
        a_cs: usize,
        b: *const f32,
        ldb: usize,
    ) -> [[v128; 2]; 4] {
        let mut c = [[f32x4_splat(0.0); 2]; 4];
        for p in 0..kc {
            // SAFETY: the callers checked that these offsets are inside A and B.
            unsafe {
                let b0 = v128_load(b.add(p * ldb).cast::<v128>());
                let b1 = v128_load(b.add(p * ldb + 4).cast::<v128>());
                for (i, ci) in c.iter_mut().enumerate() {
                    let ai = v128_load32_splat(a.add(p * a_cs + i * a_rs).cast::<u32>());
                    ci[0] = f32x4_add(ci[0], f32x4_mul(ai, b0));
                    ci[1] = f32x4_add(ci[1], f32x4_mul(ai, b1));
                }
            }
        }
        c
    }

    /// Writes a kernel's 4 x 8 result into the first 32 floats of `tile`.
    #[inline(always)]
    unsafe fn to_tile(t: [[v128; 2]; 4], tile: &mut [f32; 512]) {
        for (i, ti) in t.iter().enumerate() {
            for (h, &v) in ti.iter().enumerate() {
                // SAFETY: offsets below 32 of a 512-float array.
                unsafe { v128_store(tile.as_mut_ptr().add(i * 8 + 4 * h).cast::<v128>(), v) }
            }
        }
    }
}
