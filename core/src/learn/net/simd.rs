//! x86_64 micro-kernels with explicit AVX2+FMA and AVX-512 intrinsics, and the `cpuid`
//! check that guards them.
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
//! On other architectures the module is empty and [`detect`] is not compiled.
#![allow(unsafe_code)]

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
#[cfg(not(target_arch = "x86_64"))]
#[inline(always)]
pub(super) fn sqrt4(x: &mut [f32; 4]) {
    for v in x {
        *v = libm::sqrtf(*v);
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::super::gemm::Micro;
    use core::arch::x86_64::*;
    use core::sync::atomic::{AtomicU8, Ordering};

    /// The widest vector extension the CPU and OS support.
    #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
    pub enum Level {
        None = 1,
        Avx2 = 2,
        Avx512 = 3,
    }

    static LEVEL: AtomicU8 = AtomicU8::new(0);

    /// Asks the CPU once (then caches): AVX2 and FMA, and AVX-512 F, with the OS saving
    /// the YMM (and ZMM) state.
    pub fn detect() -> Level {
        match LEVEL.load(Ordering::Relaxed) {
            1 => return Level::None,
            2 => return Level::Avx2,
            3 => return Level::Avx512,
            _ => {}
        }
        let level = probe();
        LEVEL.store(level as u8, Ordering::Relaxed);
        level
    }

    fn probe() -> Level {
        // `cpuid` exists on every x86_64 CPU; leaf 7 is only read when the maximum leaf
        // says it exists.
        let l0 = __cpuid(0);
        let l1 = __cpuid(1);
        let l7 = if l0.eax >= 7 { __cpuid_count(7, 0) } else { l1 };
        let max_leaf = l0.eax;
        let osxsave = l1.ecx & (1 << 27) != 0;
        let avx = l1.ecx & (1 << 28) != 0;
        let fma = l1.ecx & (1 << 12) != 0;
        if max_leaf < 7 || !osxsave || !avx || !fma {
            return Level::None;
        }
        // SAFETY: OSXSAVE is set, so `xgetbv` is available and enabled.
        let xcr0 = unsafe { xgetbv0() };
        let ymm = xcr0 & 0b110 == 0b110;
        let zmm = xcr0 & 0b1110_0110 == 0b1110_0110;
        let avx2 = l7.ebx & (1 << 5) != 0;
        let avx512f = l7.ebx & (1 << 16) != 0;
        if ymm && zmm && avx2 && avx512f {
            Level::Avx512
        } else if ymm && avx2 {
            Level::Avx2
        } else {
            Level::None
        }
    }

    #[target_feature(enable = "xsave")]
    unsafe fn xgetbv0() -> u64 {
        // SAFETY: the caller checked OSXSAVE.
        unsafe { _xgetbv(0) }
    }

    /// AVX2+FMA micro-kernel, 6 x 16 (12 accumulators of 8 lanes).
    pub struct Avx2;

    impl Micro for Avx2 {
        const MR: usize = 6;
        const NR: usize = 16;
        #[inline(always)]
        fn run(kc: usize, a: &[f32], b: &[f32], ldb: usize, tile: &mut [f32; 512]) {
            assert!(kc > 0 && a.len() >= kc * 6 && b.len() >= (kc - 1) * ldb + 16);
            // SAFETY: lengths checked above; only constructed after `detect` saw AVX2+FMA.
            unsafe { ukr_avx2(kc, a.as_ptr(), 1, 6, b.as_ptr(), ldb, tile.as_mut_ptr()) }
        }
        #[inline(always)]
        fn run_rows(kc: usize, a: &[f32], lda: usize, b: &[f32], ldb: usize, t: &mut [f32; 512]) {
            assert!(kc > 0 && a.len() >= 5 * lda + kc && b.len() >= (kc - 1) * ldb + 16);
            // SAFETY: as `run`, with A's rows `lda` apart (checked above).
            unsafe { ukr_avx2(kc, a.as_ptr(), lda, 1, b.as_ptr(), ldb, t.as_mut_ptr()) }
        }
    }

    #[target_feature(enable = "avx2,fma")]
    unsafe fn ukr_avx2(
        kc: usize,
        a: *const f32,
        a_rs: usize,
        a_cs: usize,
        b: *const f32,
        ldb: usize,
        t: *mut f32,
    ) {
        unsafe {
            let mut c = [[_mm256_setzero_ps(); 2]; 6];
            for p in 0..kc {
                let b0 = _mm256_loadu_ps(b.add(p * ldb));
                let b1 = _mm256_loadu_ps(b.add(p * ldb + 8));
                for (i, ci) in c.iter_mut().enumerate() {
                    let ai = _mm256_broadcast_ss(&*a.add(p * a_cs + i * a_rs));
                    ci[0] = _mm256_fmadd_ps(ai, b0, ci[0]);
                    ci[1] = _mm256_fmadd_ps(ai, b1, ci[1]);
                }
            }
            for (i, ci) in c.iter().enumerate() {
                _mm256_storeu_ps(t.add(i * 16), ci[0]);
                _mm256_storeu_ps(t.add(i * 16 + 8), ci[1]);
            }
        }
    }

    /// AVX-512 micro-kernel, 8 x 32: 16 accumulators of 16 lanes, two B vectors and
    /// two broadcast registers, in inline assembly. (AVX-512 intrinsics and the
    /// `avx512f` target feature need Rust 1.89; the workspace's MSRV is 1.85, whose
    /// `asm!` is stable. The assembler takes the instructions without a target feature;
    /// `detect` has checked the CPU and OS.) `MR = 8` divides every row count the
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
}
