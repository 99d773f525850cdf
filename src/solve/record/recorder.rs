//! What a run writes as it goes: probes.csv, snapshots, the run-up line and the gauge rows, and
//! at its end runup_line.csv, hazard.h5 and gauges.csv. Rank 0 writes; every rank takes part
//! in the collective gathers.

use crate::io::snapshots::Snapshots;
use crate::scene::Scene;
use crate::solve::checkpoint::LoopState;
use crate::solve::probe_csv::ProbeCsv;
use crate::solve::record::forces::ForcesCsv;
use crate::solve::runup_line::RunupLine;
use crate::solve::sample::{probe_grounds, take_sample, Sample};
use crate::solve::{Simulation, SolveError};
use crate::Error;
use std::path::Path;

/// The files of a run and the state that feeds them.
pub(in crate::solve) struct Recorder<'a> {
    scene: &'a Scene,
    /// The output folder on rank 0 (`None` on the other ranks and without output).
    out_dir: Option<&'a Path>,
    /// The output folder on every rank (each writes its part of a snapshot there).
    part_dir: Option<&'a Path>,
    /// Whether the run writes output at all (every rank joins the snapshot gather then).
    writes: bool,
    /// The snapshot series.
    pub snaps: Option<Snapshots>,
    csv: Option<ProbeCsv>,
    /// forces.csv (rank 0 with output, where the run computes loads).
    forces: Option<ForcesCsv>,
    /// The bodies of the loads (empty: none).
    bodies: Vec<crate::loads::Body>,
    /// The maximum run-up line, when the scene asks for it.
    pub line: Option<RunupLine>,
    grounds: Vec<f64>,
    gauge_cells: Vec<Option<usize>>,
    probe_dt: f64,
    out_dt: f64,
    eps: f64,
}

impl<'a> Recorder<'a> {
    /// Opens the files of a run that starts (or resumes) from `st`: the snapshot index is
    /// continued, probes.csv is rewritten with the samples kept.
    pub fn open<const D: usize>(
        scene: &'a Scene,
        out_dir: Option<&'a Path>,
        sim: &Simulation<D>,
        st: &mut LoopState,
    ) -> Result<Self, Error> {
        let root = sim.is_root();
        let mine = out_dir.filter(|_| root);
        let gauge_cells = match &st.hazard {
            Some(a) => scene
                .gauge
                .iter()
                .map(|g| a.whole_grid().index(g.at[0], g.at[1]))
                .collect(),
            None => Vec::new(),
        };
        let line = st.runup_line.take().or_else(|| {
            scene
                .runup_line
                .then(|| RunupLine::new(scene.tank.lo[1], scene.tank.hi[1], scene.spacing, D))
        });
        let mut me = Self {
            scene,
            out_dir: mine,
            part_dir: out_dir,
            writes: out_dir.is_some(),
            snaps: None,
            csv: None,
            forces: None,
            bodies: sim
                .loads
                .as_ref()
                .map_or(Vec::new(), |l| l.bodies.list.clone()),
            line,
            grounds: probe_grounds(scene, sim),
            gauge_cells,
            probe_dt: scene.probe_interval(),
            out_dt: if scene.output_interval > 0.0 {
                scene.output_interval
            } else {
                f64::INFINITY
            },
            eps: 1e-12 * scene.end_time,
        };
        me.reopen_files(st)?;
        Ok(me)
    }

    /// Continues the snapshot series and rewrites probes.csv from the samples of `st`.
    fn reopen_files(&mut self, st: &LoopState) -> Result<(), Error> {
        if let Some(dir) = self.part_dir {
            self.snaps = Some(Snapshots::resume(dir, st.snapshots.clone())?);
        }
        if let Some(dir) = self.out_dir {
            let mut c = ProbeCsv::create(&dir.join("probes.csv"), &self.scene.probe)?;
            for s in &st.samples {
                c.write(s)?;
            }
            self.csv = Some(c);
            if !self.bodies.is_empty() {
                let mut f = ForcesCsv::create(dir, &self.bodies)?;
                f.write(&st.forces)?;
                self.forces = Some(f);
            }
        }
        Ok(())
    }

    /// After a rollback to `st`: its run-up line, its snapshots and its samples.
    pub fn reopen(&mut self, st: &mut LoopState) -> Result<(), Error> {
        self.line = st.runup_line.take();
        self.reopen_files(st)
    }

    /// Whether a probe sample is due now.
    pub fn sample_due<const D: usize>(&self, sim: &Simulation<D>, st: &LoopState) -> bool {
        sim.time + self.eps >= st.next_probe
    }

    /// The probes of the current state.
    pub fn sample<const D: usize>(&self, sim: &Simulation<D>) -> Sample {
        take_sample(self.scene, sim, &self.grounds)
    }

    /// The loop state with the snapshots written and the run-up line so far, to go back to.
    pub fn keep(&self, st: &LoopState) -> LoopState {
        let mut ls = st.clone();
        ls.snapshots = self.snaps.as_ref().map_or(vec![], |s| s.written().to_vec());
        ls.runup_line = self.line.clone();
        ls
    }

    /// Records a sample: probes.csv, the run-up line, a gauge row; the next probe time.
    pub fn record<const D: usize>(
        &mut self,
        sim: &Simulation<D>,
        st: &mut LoopState,
        s: Sample,
    ) -> Result<(), Error> {
        if let Some(c) = self.csv.as_mut() {
            c.write(&s)?;
        }
        st.samples.push(s);
        if let Some(l) = self.line.as_mut() {
            l.sample(sim);
        }
        if let (Some(a), false) = (&st.hazard, self.gauge_cells.is_empty()) {
            let mut row = vec![sim.time];
            row.extend(sim.gauge_readings(a, &self.gauge_cells));
            st.gauges.push(row);
        }
        // Probes are sampled at the first step at or past each probe time (with the true
        // time): they never shorten the step.
        while st.next_probe <= sim.time + self.eps {
            st.next_probe += self.probe_dt;
        }
        Ok(())
    }

    /// Closes the loads' window at a sample (collective): its rows to forces.csv and `st`.
    pub fn record_loads<const D: usize>(
        &mut self,
        sim: &mut Simulation<D>,
        st: &mut LoopState,
    ) -> Result<(), Error> {
        let rows = sim.close_load_window();
        if let Some(f) = self.forces.as_mut() {
            f.write(&rows)?;
        }
        st.forces.extend(rows);
        Ok(())
    }

    /// Whether an output time (or the end) is reached.
    pub fn output_due<const D: usize>(
        &self,
        sim: &Simulation<D>,
        st: &LoopState,
        done: bool,
    ) -> bool {
        sim.time + self.eps >= st.next_out || done
    }

    /// Writes a snapshot, rows in id order: one file from a serial run, one part per rank from
    /// a decomposed one (each rank its own particles; rank 0 gathers the counts and writes
    /// the index: collective). Logs the mass budget where water comes in or leaves.
    pub fn output<const D: usize>(
        &mut self,
        sim: &Simulation<D>,
        st: &mut LoopState,
    ) -> Result<(), Error> {
        if let (true, Some(sn)) = (self.writes, self.snaps.as_mut()) {
            let clock = std::time::Instant::now();
            // Rows in id order through a 4 B/particle order over the arrays and the solids
            // held out of them: no copy of the particles.
            let (parts, order) = sim.share_rows();
            match &sim.dist {
                None => sn.write(&parts, Some(&order), sim.time, sim.step)?,
                Some(d) => {
                    sn.write_part(&parts, Some(&order), d.comm().rank(), sim.time, sim.step)?;
                    let counts = d.comm().gather(&(order.len() as u64).to_le_bytes());
                    let parts = counts.map_or(Vec::new(), |c| {
                        c.iter()
                            .map(|b| {
                                u64::from_le_bytes(b[..8].try_into().unwrap_or([0; 8])) as usize
                            })
                            .collect()
                    });
                    sn.record(sim.time, parts, sim.is_root())?;
                }
            }
            tracing::debug!(
                t = sim.time,
                write_s = clock.elapsed().as_secs_f64(),
                "snapshot"
            );
        }
        if sim.forcing.inflow.is_some() || !sim.forcing.outlets.is_empty() {
            // Collective: every rank adds its share.
            let m = sim.mass_budget();
            if sim.is_root() {
                tracing::info!(
                    t = sim.time,
                    in_domain_kg = m.in_domain,
                    outflow_kg = m.outflow,
                    inflow_kg = m.inflow,
                    "mass budget"
                );
            }
        }
        while st.next_out <= sim.time + self.eps {
            st.next_out += self.out_dt;
        }
        Ok(())
    }

    /// The longest step that still stops at the next output time or the end, s.
    pub fn step_cap<const D: usize>(&self, sim: &Simulation<D>, st: &LoopState) -> f64 {
        (st.next_out.min(self.scene.end_time) - sim.time).max(self.eps)
    }

    /// Whether the run reached its end time.
    pub fn at_end<const D: usize>(&self, sim: &Simulation<D>) -> bool {
        sim.time + self.eps >= self.scene.end_time
    }

    /// At the end: runup_line.csv (returned as (y, x, z) rows), hazard.h5 (with `tiles`, each
    /// rank the tile of its own cells, `hazard.pKKKK.h5`) and gauges.csv.
    pub fn finish<const D: usize>(
        &self,
        sim: &Simulation<D>,
        st: &LoopState,
        wall_s: f64,
        tiles: bool,
    ) -> Result<Vec<(f64, f64, f64)>, Error> {
        let mut runup_line = Vec::new();
        if let Some(l) = &self.line {
            let combined = l.combine(sim);
            if let Some(dir) = self.out_dir {
                l.write(&dir.join("runup_line.csv"), &combined)?;
            }
            runup_line = combined
                .iter()
                .enumerate()
                .filter(|(_, r)| r.0.is_finite())
                .map(|(j, r)| (l.y(j), r.0, r.1))
                .collect();
        }
        let scene = self.scene;
        let tile = sim.dist.as_ref().zip(sim.owned_cells()).filter(|_| tiles);
        if let (Some(dir), Some(a), Some((d, owned))) = (self.part_dir, &st.hazard, tile) {
            let name = crate::io::hazard_h5::tile_name(d.comm().rank());
            crate::io::hazard_h5::write_tile(
                &dir.join(name),
                a,
                &crate::solve::hazard_run::scene_maps(scene),
                owned,
            )?;
        }
        if let (Some(dir), Some(a)) = (self.out_dir, &st.hazard) {
            if tile.is_none() {
                crate::io::hazard_h5::write_hazard(
                    &dir.join("hazard.h5"),
                    a,
                    &crate::solve::hazard_run::scene_maps(scene),
                )?;
            }
            tracing::info!(
                updates = a.updates,
                cost_s = a.cost_s,
                share_of_solve = a.cost_s / wall_s.max(1e-9),
                "hazard fields"
            );
            if !scene.gauge.is_empty() {
                let names: Vec<String> = scene.gauge.iter().map(|g| g.name.clone()).collect();
                let path = dir.join("gauges.csv");
                crate::solve::hazard_run::write_gauges(
                    &path,
                    &names,
                    &st.gauges,
                    scene.hazard.clock_offset,
                )
                .map_err(|e| SolveError::Output(format!("{}: {e}", path.display())))?;
            }
        }
        Ok(runup_line)
    }
}
