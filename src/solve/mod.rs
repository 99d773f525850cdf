//! The time loop: sort by cell → Δt → EISPH step → non-finite check → probes → snapshots.

pub mod active;
mod bed_step;
pub mod build;
pub mod dist;
mod forcing_step;
pub mod monitor;
mod next_step;
pub mod outcome;
pub mod particles_check;
pub mod record;
pub mod restart;
pub mod run;

pub use record::{hazard_run, probe_csv, probes, runup_line};
use record::{progress, recorder, sample};
use restart::rollback;
pub use restart::{checkpoint, identity};
pub use run::{run_scene, run_scene_owned, BandReader, Prepared, RunOptions, RunResult};

use crate::neighbour::CellGrid;
use crate::particles::ParticleSet;
use crate::sph::boundary::SolidGeometry;
use crate::sph::build_scheme;
use crate::sph::core::{SphCore, StepReport};
use crate::sph::params::SchemeParams;
use crate::sph::scheme::PressureScheme;
use crate::sph::timestep::{Dt, DtLimit};
use std::collections::BTreeMap;

/// Bytes the step's lists may take in all (over every rank) where the fluid is more than an
/// eighth of the particles (64 MiB): a lab tank or a town's flooded streets list their pairs, a tank of a
/// million particles full of water (~1 GB of lists) searches (docs/decisions.md "Active set").
const PAIR_LIST_BUDGET: usize = 64 << 20;

/// Bytes of lists per fluid particle and lattice neighbour, as [`PAIR_LIST_BUDGET`] counts
/// them: 8 for the pair list at its build peak, 12 for a wall list entry (an upper bound: not
/// every neighbour is a solid).
const PAIR_LIST_BYTES: usize = 20;

/// A run that had to stop.
#[derive(Debug, thiserror::Error)]
pub enum SolveError {
    /// A pressure or velocity became NaN or infinite.
    #[error(
        "non-finite {quantity} at step {step} (t = {time:.6} s) on particle id {particle}; \
         last good state: {last_good}. Remedy: lower dt (dt.ma_eff, or dt.gravity_number with dt.gravity_law = \"fixed\") or alpha"
    )]
    NonFinite {
        /// Step number.
        step: u64,
        /// Simulated time, s.
        time: f64,
        /// Particle id.
        particle: u32,
        /// "pressure" or "velocity".
        quantity: &'static str,
        /// Where the last good state is.
        last_good: String,
    },
    /// A stability monitor bound was crossed ([`monitor`]).
    #[error(
        "unstable at step {step} (t = {time:.6} s): {quantity} = {value:.4e} past its limit \
         {limit:.4e} (Δt {dt:.3e} s, G = g Δt²/d = {g_number:.2e}, Ma_eff = {ma_eff:.3}); last \
         good state: {last_good}. \
         Remedy: {remedy}"
    )]
    Unstable {
        /// Step number.
        step: u64,
        /// Simulated time, s.
        time: f64,
        /// What grew.
        quantity: &'static str,
        /// Its value.
        value: f64,
        /// Its limit.
        limit: f64,
        /// The last step, s.
        dt: f64,
        /// Gravity number of the last step.
        g_number: f64,
        /// Effective Mach number of the EISPH lag, U_max Δt √D (docs/numerics.md "Time step
        /// limits").
        ma_eff: f64,
        /// What to change.
        remedy: &'static str,
        /// Where the last good state is.
        last_good: String,
    },
    /// The ranks together hold another number of particles than at the start (a migration
    /// bug: never expected).
    #[error("step {step}: the ranks hold {got} particles, the run started with {expected}")]
    CountChanged {
        /// Step number.
        step: u64,
        /// Particles owned over all ranks.
        got: u64,
        /// Particles at the start.
        expected: u64,
    },
    /// Output could not be written.
    #[error("output: {0}")]
    Output(String),
    /// The scene holds no fluid and nothing brings any in.
    #[error("{0}")]
    NoFluid(#[from] crate::rasterize::NoFluid),
}

/// The particles a process's steps went over, summed over its steps.
#[derive(Clone, Copy, Debug, Default)]
pub struct StepWork {
    /// Owned fluid particles × steps.
    pub fluid_particle_steps: u64,
    /// Particles in the arrays (owned, ghosts and active solids) × steps.
    pub array_particle_steps: u64,
}

impl StepWork {
    fn add<const D: usize>(&mut self, ps: &ParticleSet<D>, ghost: &[bool]) {
        let fluid = ps
            .kind
            .iter()
            .enumerate()
            .filter(|&(i, k)| !k.is_solid() && !ghost.get(i).copied().unwrap_or(false))
            .count();
        self.fluid_particle_steps += fluid as u64;
        self.array_particle_steps += ps.len() as u64;
    }
}

/// The simulation state of one scene.
pub struct Simulation<const D: usize> {
    /// Particles.
    pub ps: ParticleSet<D>,
    /// Neighbour grid (sorted on `ps` after each step's sort).
    pub grid: CellGrid<D>,
    /// The scheme.
    pub scheme: Box<dyn PressureScheme<D>>,
    /// Solids for non-penetration.
    pub geom: SolidGeometry<D>,
    /// Simulated time, s.
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// Last step and its limit.
    pub last_dt: Option<Dt>,
    /// How often each limit bound the step.
    pub limit_counts: BTreeMap<String, u64>,
    /// Steps taken by this process per count of Jacobi sweeps (the depth law's plan; not kept
    /// in checkpoints: it follows from the state).
    pub sweep_counts: BTreeMap<usize, u64>,
    /// Largest count of particles found inside a solid before projection, over all steps.
    pub max_inside: usize,
    /// Total non-penetration projections.
    pub corrections: u64,
    /// The wavemaker, inflow, sponges and outlets.
    pub forcing: crate::forcing::Forcing<D>,
    /// Fluid particles removed through outlets so far (all ranks).
    pub removed: u64,
    /// This rank's share of a decomposed run; `None` in a serial run.
    pub dist: Option<crate::parallel::Decomposition<D>>,
    /// Multiplier of the limited Δt set by instability retries (1: none).
    pub dt_scale: f64,
    /// Static solids held out of the arrays while no fluid is near them (`None`: every
    /// particle stays; [`Simulation::enable_active_set`]).
    pub active: Option<active::ActiveSet<D>>,
    /// Sums over this process's steps of its owned fluid particles and of the particles in
    /// its arrays (the work of a step; not kept in checkpoints).
    pub work: StepWork,
    /// The loads on the scene's bodies (`None`: not computed; [`Simulation::enable_loads`]).
    pub loads: Option<record::forces::RunLoads<D>>,
    visited: Vec<u64>,
    report: StepReport,
    window: Option<(crate::math::Vector<D>, crate::math::Vector<D>)>,
    /// Bytes the step's lists may take where the fluid is more than an eighth of the
    /// particles; default [`PAIR_LIST_BUDGET`] (64 MiB).
    pair_list_budget: usize,
}

impl<const D: usize> Simulation<D> {
    /// Builds the simulation from particles, geometry and resolved parameters.
    pub fn new(
        ps: ParticleSet<D>,
        geom: SolidGeometry<D>,
        params: SchemeParams,
        spacing: f64,
        alpha: f64,
        depth: f64,
    ) -> Self {
        Self::new_in(ps, geom, params, spacing, alpha, depth, None)
    }

    /// [`Self::new`] with the cell-grid `window` (lo, hi), m, given (a rank that holds part
    /// of the scene takes the whole scene's); `None`: from the particles
    /// ([`crate::parallel::plan::grid_window`]).
    pub fn new_in(
        ps: ParticleSet<D>,
        geom: SolidGeometry<D>,
        params: SchemeParams,
        spacing: f64,
        alpha: f64,
        depth: f64,
        window: Option<(crate::math::Vector<D>, crate::math::Vector<D>)>,
    ) -> Self {
        let core = SphCore::new(params.clone(), spacing, alpha);
        let scheme = build_scheme(params.method, core, depth);
        let mut sim = Self {
            grid: params.cell_grid::<D>(spacing),
            ps,
            scheme,
            geom,
            time: 0.0,
            step: 0,
            last_dt: None,
            limit_counts: BTreeMap::new(),
            sweep_counts: BTreeMap::new(),
            max_inside: 0,
            corrections: 0,
            forcing: Default::default(),
            removed: 0,
            dist: None,
            dt_scale: 1.0,
            active: None,
            work: StepWork::default(),
            loads: None,
            visited: Vec::new(),
            window: None,
            pair_list_budget: PAIR_LIST_BUDGET,
            report: StepReport {
                a_max: 0.0,
                ..Default::default()
            },
        };
        sim.window = Some(window.unwrap_or_else(|| {
            crate::parallel::plan::grid_window(&sim.ps.pos, sim.grid.cell_size())
        }));
        sim.ps.shrink_to_fit();
        sim.sort();
        sim.scheme.core_mut().density(&mut sim.ps, &sim.grid);
        sim
    }

    /// Sorts the particles by cell (by id inside a cell) and rebuilds the grid. The active
    /// set's update comes first, and in a decomposed run migration before it and the ghost
    /// exchange after it.
    pub fn sort(&mut self) {
        let t = std::time::Instant::now();
        self.redistribute();
        let perm = self
            .grid
            .sort_within(&self.ps.pos, Some(&self.ps.id), self.window);
        self.ps.reorder(perm, &mut self.visited);
        if let Some(d) = self.dist.as_mut() {
            d.after_sort(perm, &self.ps, &mut self.scheme.core_mut().ghost);
        }
        self.grid.release_order();
        self.scheme
            .core_mut()
            .phases
            .lap(crate::sph::phases::Phase::Sort, t);
    }

    /// Sets the bytes the step's lists may take where the fluid is more than an eighth of the
    /// particles, over all ranks (each rank its P-th; default 64 MiB; 0: only the eighth rule
    /// lists). The lists change the time of
    /// a step, never its results.
    pub fn set_pair_list_budget(&mut self, bytes: usize) {
        self.pair_list_budget = bytes;
    }

    /// Runs the candidate test on `lanes` (default: the widest set of this CPU). The
    /// results are the same bits on every set (`neighbour/simd.rs`).
    pub fn set_lanes(&mut self, lanes: crate::neighbour::Lanes) {
        self.grid.set_lanes(lanes);
    }

    /// Whether the last step listed its pairs.
    pub fn pair_lists(&self) -> bool {
        self.scheme.core().pair_lists
    }

    /// Lists the neighbours of the owned fluid once for the step's passes (EISPH), where fluid
    /// is at most an eighth of the scene's particles, held-out solids included (a site's
    /// water over its terrain), or where the lists fit in the budget (default
    /// [`PAIR_LIST_BUDGET`]). The lists cost 4 B per pair, ~440 B per fluid particle in 3-D
    /// (twice that while they are built), and the wall lists 12 B per solid–fluid pair: at
    /// most ~55 B per particle of the scene under the first rule, a bounded sum under the
    /// second (a tank full of water at a million particles could not afford them within its
    /// 120 B budget). docs/decisions.md "Active set" and "Performance".
    fn list_pairs(&mut self) {
        let kind = &self.ps.kind;
        let fluid = kind.iter().filter(|k| !k.is_solid()).count();
        let sparse = 8 * fluid <= kind.len() + self.dormant();
        let bytes = fluid * self.scheme.core().lattice_neighbours() * PAIR_LIST_BYTES;
        // The budget is the run's: each of P ranks lists within its P-th, so a decomposed run
        // lists where the serial run would and its ranks add up to the serial run's memory.
        let ranks = self.dist.as_ref().map_or(1, |d| d.comm().size());
        let lists = sparse || bytes <= self.pair_list_budget / ranks;
        self.scheme.core_mut().pair_lists = lists;
        if self.scheme.kind() != crate::sph::scheme::SchemeKind::Eisph {
            return;
        }
        let t = std::time::Instant::now();
        // The f32 copy for the candidate test in lanes: the positions stand still until
        // `forget_pairs` after the step (docs/decisions.md "Performance").
        self.grid.stage(&self.ps.pos);
        if lists {
            let ghost = &self.scheme.core().ghost;
            self.grid.list_pairs(&self.ps.pos, |i| {
                !kind[i].is_solid() && !ghost.get(i).copied().unwrap_or(false)
            });
        }
        // The copy and the lists are the grid's work: timed with the sort.
        let phases = &mut self.scheme.core_mut().phases;
        phases.lap(crate::sph::phases::Phase::Sort, t);
    }

    /// Takes one step no longer than `cap` (s).
    pub fn advance(&mut self, cap: f64) -> Result<StepReport, SolveError> {
        let (dt, sweeps) = self.next_step(cap);
        self.scheme.set_sweeps(sweeps);
        *self.sweep_counts.entry(sweeps).or_default() += 1;
        self.remove_outflow();
        self.sort();
        let paddle_dx = self.forcing_before_step(dt.value);
        self.list_pairs();
        let mut serial = crate::sph::halo::NoHalo;
        let halo: &mut dyn crate::sph::halo::HaloSync<D> = match self.dist.as_mut() {
            Some(d) => d,
            None => &mut serial,
        };
        let mut rep = self
            .scheme
            .step(&mut self.ps, &self.grid, &self.geom, dt.value, halo);
        self.grid.forget_pairs();
        self.add_loads(dt.value);
        self.forcing_after_step(dt.value, paddle_dx);
        self.work.add(&self.ps, &self.scheme.core().ghost);
        self.step += 1;
        self.time += dt.value;
        if let Some((got, expected)) = self.reduce_report(&mut rep) {
            return Err(SolveError::CountChanged {
                step: self.step,
                got,
                expected,
            });
        }
        if let Some((id, pressure)) = self.non_finite_everywhere(rep.non_finite) {
            return Err(SolveError::NonFinite {
                step: self.step,
                time: self.time,
                particle: id,
                quantity: if pressure { "pressure" } else { "velocity" },
                last_good: String::new(),
            });
        }
        if dt.limited_by != DtLimit::Output {
            let key = serde_json::to_value(dt.limited_by)
                .ok()
                .and_then(|v| v.as_str().map(str::to_owned))
                .unwrap_or_default();
            *self.limit_counts.entry(key).or_default() += 1;
            if self.step.is_power_of_two() {
                tracing::debug!(step = self.step, dt = dt.value, limit = ?dt.limited_by, "time step");
            }
        }
        let st = self.scheme.stats();
        if st.total_iterations > 0 && self.step % 100 == 1 {
            tracing::info!(
                step = self.step,
                iterations = st.iterations,
                residual = st.residual,
                "pressure solve"
            );
        }
        self.max_inside = self.max_inside.max(rep.penetration.inside);
        self.corrections += rep.penetration.corrected as u64;
        self.last_dt = Some(dt);
        self.report = rep;
        Ok(rep)
    }
}

#[cfg(test)]
mod list_tests;
