//! Domain decomposition: the communicator interface, the block map from space to ranks, the
//! block graph split by METIS, and the ghost exchange that a decomposed step runs through.
//!
//! The numerics see only [`crate::sph::halo::HaloSync`]; MPI stays behind [`Comm`] (one
//! implementation over rsmpi, one for a single process), so the decomposition logic builds
//! and tests without MPI.

pub mod blocks;
pub mod domain;
mod gather;
pub mod graph;
#[cfg(feature = "mpi")]
pub mod mpi_comm;
pub mod plan;
pub mod rebalance;
pub mod wire;

pub use blocks::BlockMap;
pub use domain::Decomposition;

/// A group of ranks. Every method is collective: all ranks call it in the same order.
pub trait Comm {
    /// This process's rank, 0-based.
    fn rank(&self) -> usize;
    /// Number of ranks.
    fn size(&self) -> usize;
    /// Element-wise maximum over the ranks, in place.
    fn max_f64(&self, v: &mut [f64]);
    /// Element-wise sum over the ranks, in place (summation order: the MPI library's).
    fn sum_f64(&self, v: &mut [f64]);
    /// Element-wise sum of counters over the ranks, in place.
    fn sum_u64(&self, v: &mut [u64]);
    /// Personalised all-to-all: `send[r]` goes to rank `r`; returns what each rank sent here.
    fn exchange(&self, send: &[Vec<u8>]) -> Vec<Vec<u8>>;
    /// Gathers `data` from every rank on rank 0 (`Some` there, `None` elsewhere).
    fn gather(&self, data: &[u8]) -> Option<Vec<Vec<u8>>>;
    /// Rank 0's `data` to every rank.
    fn broadcast(&self, data: &mut Vec<u8>);
}

/// A shared communicator handle for option structs (cloneable, printable as its size).
#[derive(Clone)]
pub struct Ranks(pub std::rc::Rc<dyn Comm>);

impl std::fmt::Debug for Ranks {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Ranks({} of {})", self.0.rank(), self.0.size())
    }
}

/// One process, no messages.
#[derive(Clone, Copy, Debug, Default)]
pub struct SerialComm;

impl Comm for SerialComm {
    fn rank(&self) -> usize {
        0
    }
    fn size(&self) -> usize {
        1
    }
    fn max_f64(&self, _: &mut [f64]) {}
    fn sum_f64(&self, _: &mut [f64]) {}
    fn sum_u64(&self, _: &mut [u64]) {}
    fn exchange(&self, send: &[Vec<u8>]) -> Vec<Vec<u8>> {
        send.to_vec()
    }
    fn gather(&self, data: &[u8]) -> Option<Vec<Vec<u8>>> {
        Some(vec![data.to_vec()])
    }
    fn broadcast(&self, _: &mut Vec<u8>) {}
}

/// Number of ranks this process was started with by `mpirun` (OpenMPI's or a PMI launcher's
/// environment), or `None` when started directly.
pub fn launched_ranks() -> Option<usize> {
    ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"]
        .iter()
        .find_map(|v| std::env::var(v).ok()?.parse().ok())
}
