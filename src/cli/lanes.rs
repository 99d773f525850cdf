//! `--lanes`: which instruction set the neighbour search's candidate test runs in.

/// `--lanes`: the candidate test's instruction set.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum LanesArg {
    /// The widest set this CPU runs.
    Auto,
    /// 16 f32 lanes (AVX-512F); the widest the CPU has where it lacks them.
    Avx512,
    /// 8 f32 lanes (AVX2 + FMA); the f64 test where the CPU lacks them.
    Avx2,
    /// The f64 test, one candidate at a time (any CPU).
    Portable,
}

impl LanesArg {
    /// The set asked for (None: the grid's own choice).
    pub fn lanes(self) -> Option<crate::neighbour::Lanes> {
        use crate::neighbour::Lanes;
        match self {
            Self::Auto => None,
            Self::Avx512 => Some(Lanes::Avx512),
            Self::Avx2 => Some(Lanes::Avx2),
            Self::Portable => Some(Lanes::Portable),
        }
    }
}
