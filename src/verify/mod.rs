//! Verification cases against analytic and experimental references (docs/numerics.md
//! "Verification"). Each case writes `<case>.json` (case, scheme, dim, spacing_m, particles, steps,
//! wall_s, metrics, tolerances, pass) and a PNG plot of the compared quantity against its
//! reference.

mod buchner;
pub mod cases;
pub mod forces;
mod metrics;
pub mod offshore;
pub(crate) mod plot;
mod plot_series;
mod reference;
pub mod report;
pub mod runup;
pub mod solitary;
pub mod spheric;
pub mod stability;
pub use stability::{map as stability_map, map_md as stability_map_md};
pub mod terrain;

pub use cases::Case;
pub use metrics::{front_errors, hydrostatic_errors, FrontErrors, HydroErrors};
pub use reference::{load_series, RefSeries};

use crate::solve::{run_scene, RunOptions, RunResult};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// How to run a case.
#[derive(Clone, Debug)]
pub struct VerifyOptions {
    /// Spacing d, m; default per case.
    pub spacing: Option<f64>,
    /// Where JSON and PNG go; none = nothing written.
    pub out_dir: Option<PathBuf>,
    /// Directory of the reference data (data-samples/ of the repository by default).
    pub data_dir: PathBuf,
    /// Show a progress bar.
    pub progress: bool,
    /// Pressure scheme. Default: EISPH.
    pub scheme: crate::sph::scheme::SchemeKind,
    /// Override of `dt.ma_eff` (EISPH lag limit). Default: the scene's.
    pub dt_ma_eff: Option<f64>,
    /// Override of `alpha_auto_fraction`. Default: the scene's.
    pub alpha_fraction: Option<f64>,
    /// A fixed gravity number G at every depth (`gravity_law = "fixed"`; the stability map's
    /// run-up cells), dimensionless. Default: the scene's law.
    pub dt_gravity_number: Option<f64>,
    /// Jacobi sweeps per step at every depth (the stability map's run-up cells; with
    /// `dt_gravity_number` it also fixes the law's sweeps). Default: the scene's.
    pub sweeps: Option<usize>,
    /// Ranks of a decomposed run (none: serial).
    pub ranks: Option<crate::parallel::Ranks>,
}

impl Default for VerifyOptions {
    fn default() -> Self {
        Self {
            spacing: None,
            out_dir: None,
            data_dir: Path::new(env!("CARGO_MANIFEST_DIR")).join("data-samples"),
            progress: false,
            scheme: crate::sph::scheme::SchemeKind::Eisph,
            dt_ma_eff: None,
            alpha_fraction: None,
            dt_gravity_number: None,
            sweeps: None,
            ranks: None,
        }
    }
}

impl VerifyOptions {
    /// The run options every case uses: nothing written by the run itself (the case writes its
    /// JSON and PNG), this process's ranks.
    pub fn run_options(&self) -> RunOptions {
        RunOptions {
            bands: None,
            census: None,
            out_dir: None,
            progress: self.progress,
            ranks: self.ranks.clone(),
            partition: None,
            rebalance: Default::default(),
            checkpoint: crate::solve::checkpoint::CheckpointPolicy::NEVER,
            resume: None,
            on_instability: Default::default(),
            all_particles: false,
            pair_list_mib: None,
            lanes: None,
            keep_shares: false,
        }
    }
}

/// The JSON record of one verification run.
#[derive(Clone, Debug, Serialize)]
pub struct CaseReport {
    /// Case name.
    pub case: String,
    /// Pressure scheme.
    pub scheme: String,
    /// 2 or 3.
    pub dim: usize,
    /// Particle spacing, m.
    pub spacing_m: f64,
    /// All particles (fluid + wall + dummy).
    pub particles: usize,
    /// Fluid particles.
    pub fluid_particles: usize,
    /// Time steps.
    pub steps: u64,
    /// MPI ranks (1: serial).
    pub ranks: usize,
    /// Wall-clock time of the time loop, s.
    pub wall_s: f64,
    /// Resolved α.
    pub alpha: f64,
    /// How often each Δt limit bound the step.
    pub dt_limits: BTreeMap<String, u64>,
    /// Measured numbers.
    pub metrics: BTreeMap<String, f64>,
    /// Tolerances: each metric named here must be ≤ its tolerance.
    pub tolerances: BTreeMap<String, f64>,
    /// All tolerances met.
    pub pass: bool,
}

type Error = Box<dyn std::error::Error + Send + Sync>;

fn record<const D: usize>(
    case: Case,
    spacing: f64,
    r: &RunResult<D>,
    metrics: BTreeMap<String, f64>,
    tolerances: BTreeMap<String, f64>,
) -> CaseReport {
    let pass = tolerances
        .iter()
        .all(|(k, tol)| metrics.get(k).is_some_and(|v| v.is_finite() && v <= tol));
    CaseReport {
        case: case.name().into(),
        scheme: r.sim.scheme.kind().name().into(),
        dim: D,
        spacing_m: spacing,
        particles: r.particles(),
        fluid_particles: r.counts[0],
        steps: r.sim.step,
        ranks: r.ranks,
        wall_s: r.wall_s,
        alpha: r.sim.scheme.core().alpha,
        dt_limits: r.sim.limit_counts.clone(),
        metrics,
        tolerances,
        pass,
    }
}

/// Runs one case, writes its JSON and PNG when `out_dir` is set, and returns the record.
pub fn run_case(case: Case, opts: &VerifyOptions) -> Result<CaseReport, Error> {
    let d = opts.spacing.unwrap_or(case.default_spacing());
    if !(d > 0.0 && d.is_finite()) {
        return Err(format!("--res must be a spacing > 0 m, got {d}").into());
    }
    if let Some(dir) = &opts.out_dir {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create output directory {}: {e}", dir.display()))?;
    }
    let run_opts = opts.run_options();
    let report = match case {
        Case::Hydrostatic2d => hydro::<2>(case, d, 40, &run_opts, opts)?,
        Case::Hydrostatic3d => hydro::<3>(case, d, 20, &run_opts, opts)?,
        Case::DambreakKo2d => dam::<2>(case, d, &run_opts, opts)?,
        Case::Dambreak3d => dam::<3>(case, d, &run_opts, opts)?,
        Case::DambreakBuchner2d => buchner::run(&VerifyOptions {
            spacing: Some(d),
            ..opts.clone()
        })?,
        Case::Spheric2_3d => spheric::run(d, opts)?,
        Case::SolitaryWave2d => solitary::run(d, opts)?,
        Case::RunupSynolakis2d => runup::run(d, opts)?,
        Case::TerrainStill3d => terrain::still(d, opts)?,
        Case::TerrainSolitary2d => terrain::solitary(opts)?,
        Case::RunupSynolakisDem2d => terrain::synolakis_dem(d, opts)?,
        Case::SeasideOffshore2d => offshore::offshore(d, opts)?,
        Case::LoadsHydrostatic2d => forces::hydrostatic(d, opts)?,
        Case::BoreColumn3d => forces::bore::run(d, opts)?,
        Case::DragSquare2d => forces::drag::run(d, opts)?,
    };
    if let Some(dir) = &opts.out_dir {
        let path = dir.join(format!("{}.json", case.name()));
        std::fs::write(&path, serde_json::to_string_pretty(&report)?)?;
        tracing::info!(path = %path.display(), pass = report.pass, "verification written");
    }
    Ok(report)
}

fn hydro<const D: usize>(
    case: Case,
    d: f64,
    layers: usize,
    run_opts: &RunOptions,
    opts: &VerifyOptions,
) -> Result<CaseReport, Error> {
    let mut scene = cases::hydrostatic(D, d, layers, 1.0);
    scene.scheme.method = opts.scheme;
    let r = run_scene::<D>(&scene, run_opts)?;
    let depth = layers as f64 * d;
    let e = hydrostatic_errors(&r, depth);
    let metrics = BTreeMap::from([
        ("pressure_l2".into(), e.l2),
        ("pressure_l2_end".into(), e.l2_end),
        ("pressure_linf".into(), e.linf),
        ("bottom_pressure_ratio".into(), e.bottom_ratio),
        ("bottom_pressure_error".into(), (e.bottom_ratio - 1.0).abs()),
        ("volume_drift".into(), e.volume_drift),
        ("density_drift".into(), e.density_drift),
        ("spurious_speed_over_sqrt_gh".into(), e.spurious_speed),
        ("particles_inside_wall".into(), r.sim.max_inside as f64),
    ]);
    let tolerances = BTreeMap::from([
        ("pressure_l2".into(), 0.02),
        ("bottom_pressure_error".into(), 0.03),
        ("volume_drift".into(), 0.005),
        ("spurious_speed_over_sqrt_gh".into(), 0.05),
        ("particles_inside_wall".into(), 0.0),
    ]);
    if let Some(dir) = &opts.out_dir {
        plot::hydrostatic(&dir.join(format!("{}.png", case.name())), &r, depth)?;
    }
    Ok(record(case, d, &r, metrics, tolerances))
}

fn dam<const D: usize>(
    case: Case,
    d: f64,
    run_opts: &RunOptions,
    opts: &VerifyOptions,
) -> Result<CaseReport, Error> {
    let l = cases::KO_L;
    let mut scene = cases::dambreak_ko(D, d, 3.0, 0.5 * l);
    scene.scheme.method = opts.scheme;
    if let Some(m) = opts.dt_ma_eff {
        scene.scheme.dt.ma_eff = m;
    }
    if let Some(f) = opts.alpha_fraction {
        scene.scheme.alpha_auto_fraction = f;
    }
    let ko = load_series(
        &opts
            .data_dir
            .join("dambreak/ko1996_experiment_surge_front.txt"),
    )?;
    let mm = load_series(
        &opts
            .data_dir
            .join("dambreak/mm1952_n2_2_a1.125in_surge_front.txt"),
    )?;
    let r = run_scene::<D>(&scene, run_opts)?;
    let tscale = (2.0 * scene.scheme.gravity / l).sqrt();
    let front = cases::ko_front(&r.samples, scene.scheme.gravity, l, d);
    let fk = front_errors(&front, &ko, 3.0);
    let fm = front_errors(&front, &mm, 3.0);
    let v0 = r.samples[0].volume.volume;
    let vdrift = r
        .samples
        .iter()
        .map(|s| (s.volume.volume / v0 - 1.0).abs())
        .fold(0.0, f64::max);
    let vend = r
        .samples
        .last()
        .map_or(f64::NAN, |s| (s.volume.volume / v0 - 1.0).abs());
    let t_end_star = r.sim.time * tscale;
    let mut metrics = BTreeMap::from([
        ("front_rms_ko".into(), fk.rms),
        ("front_max_lead_ko".into(), fk.max_lead),
        ("front_rms_mm".into(), fm.rms),
        ("front_max_lead_mm".into(), fm.max_lead),
        ("volume_drift_max".into(), vdrift),
        ("volume_drift_end".into(), vend),
        ("t_end_star".into(), t_end_star),
        ("t_end_star_shortfall".into(), (3.0 - t_end_star).max(0.0)),
        ("particles_inside_wall".into(), r.sim.max_inside as f64),
    ]);
    metrics.insert(
        "wall_penetration_corrections".into(),
        r.sim.corrections as f64,
    );
    let mut tolerances = BTreeMap::from([
        ("volume_drift_end".into(), 0.01),
        ("t_end_star_shortfall".into(), 1e-9),
    ]);
    // The front RMS: ≤ 0.35 at d = L/20, ≤ 0.30 at d = L/50 (finer than L/35 counts as fine); the
    // 3-D column is held to the same bound as the 2-D one at its spacing.
    let tol = if d <= l / 35.0 { 0.30 } else { 0.35 };
    tolerances.insert("front_rms_ko".into(), tol);
    if let Some(dir) = &opts.out_dir {
        plot::front(
            &dir.join(format!("{}.png", case.name())),
            &front,
            &ko,
            &mm,
            d / l,
            r.sim.scheme.kind().name(),
        )?;
    }
    Ok(record(case, d, &r, metrics, tolerances))
}
