//! The one place where the network chosen at run time (a [`NetArch`]) becomes the
//! compile-time sizes the core's types are built with.

pub use crate::train::NetArch;

/// Runs `f` on a thread whose stack holds the big network structures (a trainer or a
/// policy is built by value before it is boxed; an unoptimised build puts it on the stack).
pub fn on_big_stack<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    std::thread::scope(|s| {
        std::thread::Builder::new()
            .stack_size(256 << 20)
            .spawn_scoped(s, f)
            .expect("spawning the worker thread")
            .join()
            .unwrap_or_else(|e| std::panic::resume_unwind(e))
    })
}

/// `with_arch!(arch, f(args...))` calls `f::<A, { A::PARAMS }, { A::SCRATCH }>(args...)`
/// for the architecture `A` that `arch` (a [`NetArch`]) names, on a big stack
/// ([`on_big_stack`]).
macro_rules! with_arch {
    ($arch:expr, $f:ident ( $($arg:expr),* $(,)? )) => {{
        use dqn_core::learn::net::{Arch as _, Nature2015, Nips2013};
        $crate::arch::on_big_stack(|| match $arch {
            $crate::arch::NetArch::Nips2013 => {
                $f::<Nips2013, { Nips2013::PARAMS }, { Nips2013::SCRATCH }>($($arg),*)
            }
            $crate::arch::NetArch::Nature2015 => {
                $f::<Nature2015, { Nature2015::PARAMS }, { Nature2015::SCRATCH }>($($arg),*)
            }
        })
    }};
}
pub(crate) use with_arch;
