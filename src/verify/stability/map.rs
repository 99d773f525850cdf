//! `runup stability --map`: where EISPH holds in the plane of water depth in particles H/d and
//! gravity number G = g Δt²/d (docs/decisions.md "Step limit by depth"). Each cell of the map is
//! a run at a fixed G: a still tank (2-D and 3-D, started hydrostatic, every other Δt limit
//! lifted so G alone sets the step), or a moving case at G as the cap over its CFL and lag
//! limits (a dam-break bore over a dry flat bed, H/d = 1–4; the Synolakis run-up, 10 d
//! offshore). Each cell records the hydrostatic pressure L2, the largest mean interior density
//! drift, the spurious speed over √(gH), the particles found inside solids, the energy drift,
//! the bore front or the run-up, and whether the monitor stopped it.

use crate::particles::ParticleKind;
use crate::scene::{BoxSpec, ProbeSpec, Scene};
use crate::solve::{run_scene, RunOptions, RunResult};
use rayon::prelude::*;

pub use super::map_cell::{Cell, CellAt, CellKind};

/// Depths of the tank cells, in particles.
pub const TANK_DEPTHS: [usize; 9] = [2, 3, 4, 5, 7, 10, 14, 20, 40];
/// Gravity numbers of the map.
pub const GRAVITY_NUMBERS: [f64; 6] = [1e-4, 3e-4, 1e-3, 3e-3, 6e-3, 1e-2];
/// Depths of the bore cells, in particles.
pub const BORE_DEPTHS: [usize; 3] = [1, 2, 4];
/// Offshore depth of the run-up cells, in particles (depth/10, the verification spacing).
pub const RUNUP_DEPTH: usize = 10;
/// Jacobi sweeps per step of the map's cells (each cell is run at each).
pub const SWEEPS: [usize; 3] = [1, 2, 4];

/// A cell is stable when its run reached the end time with no monitor stop and no particle
/// inside a solid, and the large step made it no worse than the small one: each metric within
/// an allowance of the same depth's G = 1e-4 cell (the reference; its errors at that depth are
/// the discretisation's, not the step's), or under a floor. Pressure L2 (non-surface fluid, over
/// ρ0 g H): ≤ max(5 %, ref + 3 %; the reference's own L2 varies by ±2 % with the phase of its
/// ringing, 11 % in the 3-D column 40 d deep). Largest |mean interior ρ/ρ0 − 1|: ≤ max(2 %, ref + 1
/// %). Spurious speed over √(gH): ≤ max(5 %, ref + 2 %). Energy drift over M g H: no more than 2 %
/// above the reference's or above the start, whichever is higher (growth is the instability;
/// a bore at a larger step dissipates less, which is not). Bore front over Ritter's, and the
/// run-up over the run-up law's: within 0.05 of the reference's.
pub const STABLE_L2: (f64, f64) = (0.05, 0.03);
/// (floor, allowance over the reference) of the density drift, see [`STABLE_L2`].
pub const STABLE_DENSITY: (f64, f64) = (0.02, 0.01);
/// (floor, allowance) of the spurious speed, see [`STABLE_L2`].
pub const STABLE_SPEED: (f64, f64) = (0.05, 0.02);
/// Allowance of the energy drift against the reference's, see [`STABLE_L2`].
pub const STABLE_ENERGY: f64 = 0.02;
/// Allowance of the bore front (over Ritter's) and of the run-up (over the run-up law's)
/// against the reference's, see [`STABLE_L2`].
pub const STABLE_FRONT: f64 = 0.05;
/// Physical time of every tank cell, s (10 √(H/g) at H = 40 d = 40 m, 45 at 2 d).
pub const TANK_TIME: f64 = 20.0;
/// G of the reference cells.
pub const REFERENCE_G: f64 = 1e-4;

fn b(lo: [f64; 3], hi: [f64; 3]) -> BoxSpec {
    BoxSpec { lo, hi }
}

/// Spacing of every map cell, m (G, H/d and the Froude number set the physics; ν = 1e-6 m²/s
/// is negligible at this scale, as at a site).
const D: f64 = 1.0;

/// The still tank of a cell: 20 d wide (2-D), 6 d × 6 d (3-D), started hydrostatic, run for
/// [`TANK_TIME`] whatever G (so the cells of one depth compare at one physical time; 630 steps
/// at G = 1e-2, 6,300 at 1e-4).
pub fn tank_scene(dim: usize, layers: usize, g_number: f64) -> Scene {
    let h = layers as f64 * D;
    let (w, wy) = if dim == 2 {
        (20.0 * D, 0.0)
    } else {
        (6.0 * D, 6.0 * D)
    };
    // The verification tank (bottom pressure and L2 probes), narrowed to the map's widths.
    let mut s = crate::verify::cases::hydrostatic(dim, D, layers, TANK_TIME);
    s.probe_interval = Some(TANK_TIME / 50.0);
    s.tank.hi = [w, wy, h + 4.0 * D];
    s.water[0].hi = [w, wy, h];
    if let Some(ProbeSpec::Pressure { at, .. }) = s.probe.first_mut() {
        *at = [0.5 * w, 0.5 * wy, 0.5 * D];
    }
    fix_gravity_number(&mut s, g_number);
    let lifted = 1e9;
    s.scheme.dt.cfl = lifted;
    s.scheme.dt.ma_eff = lifted;
    s.scheme.dt.force = lifted;
    s.scheme.dt.viscous = lifted;
    s
}

/// The bore of a cell (2-D): a block 10 d long and `layers` d deep at the closed end of a flat
/// channel 80 d long, run until the Ritter front (speed 2 √(gH)) would have crossed 50 d.
pub fn bore_scene(layers: usize, g_number: f64) -> Scene {
    let h = layers as f64 * D;
    let end_time = 50.0 * D / (2.0 * (9.81 * h).sqrt());
    let mut s = Scene {
        dim: 2,
        spacing: D,
        end_time,
        output_interval: 0.0,
        probe_interval: Some(end_time / 50.0),
        wall_layers: None,
        tank: b([0.0; 3], [80.0 * D, 0.0, 4.0 * h + 4.0 * D]),
        water: vec![b([0.0; 3], [10.0 * D, 0.0, h])],
        probe: vec![ProbeSpec::Front {
            name: "front".into(),
        }],
        ..Scene::default()
    };
    fix_gravity_number(&mut s, g_number);
    s
}

/// G set to `g_number` at every depth (the map measures the law of
/// [`crate::sph::timestep::GravityLaw::Depth`], so it must not apply it).
fn fix_gravity_number(s: &mut Scene, g_number: f64) {
    s.scheme.dt.gravity_number = g_number;
    s.scheme.dt.gravity_law = crate::sph::timestep::GravityLaw::Fixed;
}

fn energy<const D_: usize>(r: &RunResult<D_>) -> (f64, f64) {
    let ps = &r.sim.ps;
    let core = r.sim.scheme.core();
    let (m, g) = (core.mass, core.params.gravity);
    let (mut e, mut mass) = (0.0, 0.0);
    for i in 0..ps.len() {
        if ps.kind[i] == ParticleKind::Fluid {
            let u2: f64 = ps.vel[i].iter().map(|v| v * v).sum();
            e += m * (0.5 * u2 + g * ps.pos[i][D_ - 1]);
            mass += m;
        }
    }
    (e, mass)
}

/// A run-up cell: the verification case at G = `g_number` everywhere and `sweeps` sweeps.
fn measure_runup(g_number: f64, sweeps: usize) -> Cell {
    let t = std::time::Instant::now();
    let mut cell = Cell {
        kind: CellKind::Runup,
        dim: 2,
        depth_layers: RUNUP_DEPTH,
        sweeps,
        g: g_number,
        ..Cell::default()
    };
    let opts = crate::verify::VerifyOptions {
        dt_gravity_number: Some(g_number),
        sweeps: Some(sweeps),
        ..Default::default()
    };
    match crate::verify::runup::run(crate::verify::runup::DEPTH / RUNUP_DEPTH as f64, &opts) {
        Err(e) => cell.stopped = Some(e.to_string()),
        Ok(r) => {
            cell.steps = r.steps;
            let gb = r.dt_limits.get("gravity-number").copied().unwrap_or(0);
            cell.g_bound = gb as f64 / r.steps.max(1) as f64;
            cell.inside = r.metrics["particles_inside_wall"] as usize;
            cell.runup_ratio = r.metrics["runup_over_depth"] / r.metrics["runup_law_over_depth"];
        }
    }
    cell.wall_s = t.elapsed().as_secs_f64();
    cell
}

fn measure<const D_: usize>(at: CellAt) -> Cell {
    let (kind, layers, g_number) = (at.kind, at.depth, at.g);
    let mut scene = match kind {
        CellKind::Tank => tank_scene(D_, layers, g_number),
        CellKind::Bore => bore_scene(layers, g_number),
        CellKind::Runup => return measure_runup(g_number, at.sweeps),
    };
    scene.scheme.sweeps = at.sweeps;
    let h = layers as f64 * D;
    let t = std::time::Instant::now();
    let mut cell = Cell {
        kind,
        dim: D_,
        depth_layers: layers,
        sweeps: at.sweeps,
        g: g_number,
        ..Cell::default()
    };
    let opts = RunOptions {
        checkpoint: crate::solve::checkpoint::CheckpointPolicy::NEVER,
        ..Default::default()
    };
    match run_scene::<D_>(&scene, &opts) {
        Err(e) => cell.stopped = Some(e.to_string()),
        Ok(r) => {
            let s = &r.samples;
            cell.steps = r.sim.step;
            let gb = r
                .sim
                .limit_counts
                .get("gravity-number")
                .copied()
                .unwrap_or(0);
            cell.g_bound = gb as f64 / r.sim.step.max(1) as f64;
            cell.mean_dt = r.sim.time / r.sim.step.max(1) as f64;
            cell.density_drift = s
                .iter()
                .map(|x| (x.volume.mean_interior_density - 1.0).abs())
                .fold(0.0, f64::max);
            cell.inside = r.sim.max_inside;
            let (e_end, mass) = energy(&r);
            // Start: at rest on the lattice, centres (k + ½) d: E_0 = M g H/2 (tank and bore).
            cell.energy_drift = (e_end - 0.5 * mass * r.sim.scheme.core().params.gravity * h)
                / (mass * r.sim.scheme.core().params.gravity * h);
            if kind == CellKind::Tank {
                let e = crate::verify::metrics::hydrostatic_errors(&r, h);
                cell.pressure_l2 = e.l2;
                cell.spurious_speed = e.spurious_speed;
            } else {
                // Distance the front travelled from the block's face at 10 d, over Ritter's
                // (50 d at the end time, by the scene's construction).
                cell.front_ratio = s.last().map_or(f64::NAN, |x| {
                    (x.probes[0] + 0.5 * D - 10.0 * D) / (50.0 * D)
                });
            }
        }
    }
    cell.wall_s = t.elapsed().as_secs_f64();
    cell
}

/// The verdict of one measured cell against its reference (see [`STABLE_L2`]).
fn judge(c: &mut Cell, r: &Cell) {
    let within = |v: f64, v_ref: f64, (floor, allow): (f64, f64)| {
        v.is_nan() || v <= floor.max(v_ref.max(0.0) + allow)
    };
    let near = |v: f64, v_ref: f64, allow: f64| v.is_nan() || (v - v_ref).abs() <= allow;
    c.stable = c.stopped.is_none()
        && c.inside == 0
        && within(c.pressure_l2, r.pressure_l2, STABLE_L2)
        && within(c.density_drift, r.density_drift, STABLE_DENSITY)
        && within(c.spurious_speed, r.spurious_speed, STABLE_SPEED)
        && (c.energy_drift.is_nan() || c.energy_drift <= r.energy_drift.max(0.0) + STABLE_ENERGY)
        && near(c.front_ratio, r.front_ratio, STABLE_FRONT)
        && near(c.runup_ratio, r.runup_ratio, STABLE_FRONT);
}

/// The cells of the whole map: every case at every G and every count of [`SWEEPS`] (more than
/// one sweep from the second G on: the reference is the one-sweep cell at [`REFERENCE_G`]).
pub fn cells() -> Vec<CellAt> {
    let mut v = Vec::new();
    for sweeps in SWEEPS {
        let gs = if sweeps == 1 {
            &GRAVITY_NUMBERS[..]
        } else {
            &GRAVITY_NUMBERS[1..]
        };
        for dim in [2, 3] {
            for n in TANK_DEPTHS {
                for &g in gs {
                    v.push(CellAt::new(CellKind::Tank, dim, n, g).sweeps(sweeps));
                }
            }
        }
        for n in BORE_DEPTHS {
            for &g in gs {
                v.push(CellAt::new(CellKind::Bore, 2, n, g).sweeps(sweeps));
            }
        }
        for &g in gs {
            v.push(CellAt::new(CellKind::Runup, 2, RUNUP_DEPTH, g).sweeps(sweeps));
        }
    }
    v
}

/// Measures the given cells (in parallel; each run's own passes share the pool) and judges them.
/// Each is judged against its depth's one-sweep G = 1e-4 cell when that is among them (else
/// itself).
pub fn measure_cells(list: &[CellAt]) -> Vec<Cell> {
    let mut out: Vec<Cell> = list
        .par_iter()
        .map(|&at| {
            let c = if at.dim == 2 {
                measure::<2>(at)
            } else {
                measure::<3>(at)
            };
            tracing::info!(
                kind = ?at.kind,
                dim = at.dim,
                depth = at.depth,
                sweeps = at.sweeps,
                g = at.g,
                steps = c.steps,
                l2 = c.pressure_l2,
                density = c.density_drift,
                speed = c.spurious_speed,
                energy = c.energy_drift,
                front = c.front_ratio,
                stopped = c.stopped.is_some(),
                wall_s = c.wall_s,
                "stability map cell"
            );
            c
        })
        .collect();
    judge_all(&mut out);
    out
}

/// Judges every cell against its depth's one-sweep G = 1e-4 cell (today's small step) when that
/// is among them (else itself); `runup stability --map --from` re-judges a stored map with it.
pub fn judge_all(out: &mut [Cell]) {
    let refs: Vec<Cell> = out
        .iter()
        .filter(|c| c.g == REFERENCE_G && c.sweeps == 1)
        .cloned()
        .collect();
    for c in out.iter_mut() {
        let same =
            |r: &&Cell| r.kind == c.kind && r.dim == c.dim && r.depth_layers == c.depth_layers;
        match refs.iter().find(same) {
            Some(r) => judge(c, r),
            None => {
                let r = c.clone();
                judge(c, &r)
            }
        }
    }
}
