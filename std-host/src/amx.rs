//! The operating system's permission to use AMX.
//!
//! Linux keeps the AMX tile registers (8 KiB of state per thread) off until a process
//! asks for them: `arch_prctl(ARCH_REQ_XCOMP_PERM, XTILEDATA)`. A tile instruction before
//! that kills the process, so the core never uses AMX unless told it may
//! ([`dqn_core::learn::net::bf16::permit_amx`]). The permission covers the whole process,
//! threads started later included.

/// Asks for the AMX tile state and tells the core the answer; true when granted (always
/// false off Linux x86_64).
pub fn request() -> bool {
    let granted = ask_os();
    dqn_core::learn::net::bf16::permit_amx(granted);
    granted
}

#[cfg(all(target_os = "linux", target_arch = "x86_64"))]
fn ask_os() -> bool {
    const ARCH_REQ_XCOMP_PERM: libc::c_long = 0x1023;
    const XFEATURE_XTILEDATA: libc::c_long = 18;
    // SAFETY: arch_prctl with ARCH_REQ_XCOMP_PERM only changes this process's
    // permissions and reads no memory; an unsupported request returns an error.
    let ret = unsafe {
        libc::syscall(
            libc::SYS_arch_prctl,
            ARCH_REQ_XCOMP_PERM,
            XFEATURE_XTILEDATA,
        )
    };
    ret == 0
}

#[cfg(not(all(target_os = "linux", target_arch = "x86_64")))]
fn ask_os() -> bool {
    false
}
