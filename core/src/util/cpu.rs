//! What the CPU offers the vector kernels (the network's and the TIA's), asked once
//! with `cpuid`, then cached. An extension counts only where the OS saves its registers
//! on a context switch, which `xgetbv` tells (XCR0).
//!
//! `unsafe` here is `xgetbv`, which exists once `cpuid` reports OSXSAVE.
#![allow(unsafe_code)]

/// The extensions found, each with the register state the OS saves.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Features {
    /// AVX2 and FMA (YMM state).
    pub avx2_fma: bool,
    /// AVX-512 F, besides AVX2 and FMA (ZMM state).
    pub avx512f: bool,
    /// AVX-512 BW and VBMI, besides F: byte masks and byte permutes.
    pub avx512_vbmi: bool,
    /// AVX512_BF16, besides F (`vdpbf16ps`).
    pub avx512_bf16: bool,
    /// AMX-TILE and AMX-BF16, besides F, with the tile state enabled in XCR0. A Linux
    /// process must still ask for it (`arch_prctl(ARCH_REQ_XCOMP_PERM, XTILEDATA)`)
    /// before the first tile instruction.
    pub amx_bf16: bool,
}

/// The CPU's [`Features`] (none on other architectures than x86_64).
#[inline]
pub fn features() -> Features {
    #[cfg(target_arch = "x86_64")]
    {
        x86::features()
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        Features::default()
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::Features;
    use core::arch::x86_64::{__cpuid, __cpuid_count, _xgetbv};
    use core::sync::atomic::{AtomicU8, Ordering};

    /// The features' bits in declaration order, and `ASKED`.
    static FEATURES: AtomicU8 = AtomicU8::new(0);
    const ASKED: u8 = 0x80;

    #[inline]
    pub fn features() -> Features {
        let mut v = FEATURES.load(Ordering::Relaxed);
        if v & ASKED == 0 {
            let f = probe();
            v = ASKED
                | u8::from(f.avx2_fma)
                | u8::from(f.avx512f) << 1
                | u8::from(f.avx512_vbmi) << 2
                | u8::from(f.avx512_bf16) << 3
                | u8::from(f.amx_bf16) << 4;
            FEATURES.store(v, Ordering::Relaxed);
        }
        Features {
            avx2_fma: v & 1 != 0,
            avx512f: v & 2 != 0,
            avx512_vbmi: v & 4 != 0,
            avx512_bf16: v & 8 != 0,
            amx_bf16: v & 16 != 0,
        }
    }

    #[cold]
    fn probe() -> Features {
        // Leaf 7 is only read when the maximum leaf says it exists.
        let l0 = __cpuid(0);
        let l1 = __cpuid(1);
        let osxsave = l1.ecx & (1 << 27) != 0;
        let avx = l1.ecx & (1 << 28) != 0;
        let fma = l1.ecx & (1 << 12) != 0;
        if l0.eax < 7 || !osxsave || !avx || !fma {
            return Features::default();
        }
        let l7 = __cpuid_count(7, 0);
        let l7_1 = __cpuid_count(7, 1);
        // SAFETY: OSXSAVE is set, so `xgetbv` is available and enabled.
        let xcr0 = unsafe { xgetbv0() };
        let ymm = xcr0 & 0b110 == 0b110;
        let zmm = xcr0 & 0b1110_0110 == 0b1110_0110;
        let tiles = xcr0 & (0b11 << 17) == 0b11 << 17;
        let avx2_fma = ymm && l7.ebx & (1 << 5) != 0;
        let avx512f = avx2_fma && zmm && l7.ebx & (1 << 16) != 0;
        Features {
            avx2_fma,
            avx512f,
            avx512_vbmi: avx512f && l7.ebx & (1 << 30) != 0 && l7.ecx & (1 << 1) != 0,
            avx512_bf16: avx512f && l7_1.eax & (1 << 5) != 0,
            amx_bf16: avx512f && tiles && l7.edx & (1 << 22) != 0 && l7.edx & (1 << 24) != 0,
        }
    }

    #[target_feature(enable = "xsave")]
    unsafe fn xgetbv0() -> u64 {
        // SAFETY: the caller checked OSXSAVE.
        unsafe { _xgetbv(0) }
    }
}
