//! The architecture's one home on the host: the network chosen at run time ([`NetArch`],
//! the `--arch` flag and `config.json`'s `arch`) and the one place where it becomes the
//! compile-time sizes the core's types are built with (`with_arch!`).

use clap::ValueEnum;
use dqn_core::learn::net::ArchKind;
use serde::{Deserialize, Serialize};

use crate::train::Preset;

/// The network.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum NetArch {
    /// conv 16x8x8/4, conv 32x4x4/2, fc 256.
    Nips2013,
    /// conv 32x8x8/4, conv 64x4x4/2, conv 64x3x3/1, fc 512.
    Nature2015,
}

impl NetArch {
    pub fn name(self) -> &'static str {
        ArchKind::from(self).name()
    }

    /// The preset of the paper that defined this network.
    pub fn preset(self) -> Preset {
        match self {
            NetArch::Nips2013 => Preset::Nips2013,
            NetArch::Nature2015 => Preset::Nature2015,
        }
    }
}

impl From<NetArch> for ArchKind {
    fn from(a: NetArch) -> ArchKind {
        match a {
            NetArch::Nips2013 => ArchKind::Nips2013,
            NetArch::Nature2015 => ArchKind::Nature2015,
        }
    }
}

impl From<ArchKind> for NetArch {
    fn from(a: ArchKind) -> NetArch {
        match a {
            ArchKind::Nips2013 => NetArch::Nips2013,
            ArchKind::Nature2015 => NetArch::Nature2015,
        }
    }
}

/// `with_arch!(arch, f(args...))` calls `f::<A, { A::PARAMS }, { A::SCRATCH }>(args...)`
/// for the architecture `A` that `arch` (a [`NetArch`]) names. The big structures `f`
/// builds go straight to the heap (`dqn_core::util::in_place::boxed`), so any stack
/// will do.
macro_rules! with_arch {
    ($arch:expr, $f:ident ( $($arg:expr),* $(,)? )) => {{
        use dqn_core::learn::net::{Arch as _, Nature2015, Nips2013};
        match $arch {
            $crate::arch::NetArch::Nips2013 => {
                $f::<Nips2013, { Nips2013::PARAMS }, { Nips2013::SCRATCH }>($($arg),*)
            }
            $crate::arch::NetArch::Nature2015 => {
                $f::<Nature2015, { Nature2015::PARAMS }, { Nature2015::SCRATCH }>($($arg),*)
            }
        }
    }};
}
pub(crate) use with_arch;
