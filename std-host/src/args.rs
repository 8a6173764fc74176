//! Value parsers and value types the subcommands' flags share.

use dqn_core::ale::env::Config;
use dqn_core::learn::net::Precision;

/// The game's mode and difficulty (`--mode`, `--difficulty`), as ALE's `setMode` and
/// `setDifficulty`; `std-host games` lists each game's.
#[derive(clap::Args, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GameVariant {
    /// Game mode (ALE's setMode; `std-host games` lists each game's) [default: the
    /// game's default mode].
    #[arg(long)]
    pub mode: Option<u32>,
    /// Difficulty switches (ALE's setDifficulty: bit 0 the left switch, bit 1 the
    /// right; `std-host games` lists each game's) [default: the game's, 0].
    #[arg(long)]
    pub difficulty: Option<u32>,
}

impl GameVariant {
    /// `c` with this mode and difficulty.
    pub fn apply(self, c: Config) -> Config {
        Config {
            mode: self.mode,
            difficulty: self.difficulty,
            ..c
        }
    }
}

/// `--precision`'s help, the same on every command that takes it.
pub const PRECISION_HELP: &str = "Arithmetic of the network's matrix products: f32, or bf16 \
    operands with f32 sums (weights, gradients and optimizer state stay f32) [default: bf16 \
    where the CPU multiplies bf16 in hardware (AMX, AVX-512-BF16), else f32]";

/// Arithmetic of the network's matrix products (`--precision`).
#[derive(
    Clone,
    Copy,
    Debug,
    Default,
    PartialEq,
    Eq,
    clap::ValueEnum,
    serde::Serialize,
    serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum PrecisionArg {
    /// f32 throughout, as PyTorch by default.
    #[default]
    F32,
    /// bf16 operands of every matrix product, f32 sums, f32 weights, gradients and
    /// optimizer state (AMX or AVX-512-BF16 where the CPU has them).
    Bf16,
}

impl PrecisionArg {
    /// `--precision`'s default: bf16 where the CPU multiplies bf16 in hardware (AMX,
    /// when the OS allows it, or AVX-512-BF16), since there it is the faster and has
    /// been shown to learn as well; f32 elsewhere, where the bf16 kernels widen
    /// every operand to f32 and gain nothing.
    pub fn best() -> PrecisionArg {
        use dqn_core::learn::net::bf16::Bf16Kernel;
        if Bf16Kernel::detect_permitted().in_hardware() {
            PrecisionArg::Bf16
        } else {
            PrecisionArg::F32
        }
    }

    /// The precision `arg` names, else [`PrecisionArg::best`].
    pub fn or_best(arg: Option<PrecisionArg>) -> Precision {
        arg.unwrap_or_else(PrecisionArg::best).precision()
    }

    pub const fn precision(self) -> Precision {
        match self {
            PrecisionArg::F32 => Precision::F32,
            PrecisionArg::Bf16 => Precision::Bf16,
        }
    }
}

/// The most no-op frames an episode may start with (`--noop-max`).
pub const MAX_NOOP: u32 = 10_000;

/// A probability or fraction in [0, 1].
pub fn parse_unit(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("{s:?} is not a number"))?;
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{v} is not in [0, 1]"))
    }
}

/// [`parse_unit`] as f32.
pub fn parse_unit_f32(s: &str) -> Result<f32, String> {
    parse_unit(s).map(|v| v as f32)
}
