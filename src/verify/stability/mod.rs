//! `runup stability`: a matrix of small stiff and extreme cases, each run with the stability
//! monitor, and its outcome: stable within its tolerance (fluid volume within 5 % of the start
//! unless fluid leaves, every value finite), stopped with a named error and a saved last good
//! state, or recovered by halving Δt. A case that ends any other way (a panic, a non-finite
//! value in the output, a tolerance missed without an error) fails the matrix.

pub mod map;
mod map_cell;
pub mod map_md;

use crate::scene::Scene;
use crate::solve::monitor::OnInstability;
use crate::solve::{run_scene, RunOptions};
use std::path::Path;

type Error = Box<dyn std::error::Error + Send + Sync>;

/// One case of the matrix.
struct Case {
    name: String,
    what: String,
    scene: String,
    halve: bool,
    /// Fluid may leave (outlets): no volume bound.
    leaves: bool,
}

/// The outcome of one case.
#[derive(Debug, serde::Serialize)]
pub struct Outcome {
    /// Case name.
    pub name: String,
    /// What it stresses.
    pub what: String,
    /// "stable", "stopped" (named error), "recovered" (halved Δt) or "FAILED".
    pub outcome: String,
    /// Steps, volume change or the error.
    pub detail: String,
    /// Wall time, s.
    pub wall_s: f64,
    /// The `halve-dt` rollbacks the run made (each with the Δt before and after).
    pub halvings: Vec<crate::solve::monitor::Halving>,
}

const DAM: &str = "dim = 2\nspacing = 0.0146\nend_time = 0.3\nprobe_interval = 0.005\n\
    [tank]\nlo = [0.0, 0.0, 0.0]\nhi = [0.584, 0.0, 0.438]\n\
    [[water]]\nlo = [0.0, 0.0, 0.0]\nhi = [0.146, 0.0, 0.292]\n";

fn case(name: &str, what: &str, scene: String) -> Case {
    Case {
        name: name.into(),
        what: what.into(),
        scene,
        halve: false,
        leaves: false,
    }
}

fn tank(d: f64, layers: usize, extra: &str) -> String {
    let h = layers as f64 * d;
    format!(
        "dim = 2\nspacing = {d}\nend_time = 0.3\nprobe_interval = 0.005\n\
         [tank]\nlo = [0.0, 0.0, 0.0]\nhi = [{w}, 0.0, {t}]\n\
         [[water]]\nlo = [0.0, 0.0, 0.0]\nhi = [{w}, 0.0, {h}]\n{extra}",
        w = 20.0 * d,
        t = 1.5 * h
    )
}

fn cases() -> Vec<Case> {
    let mut v = Vec::new();
    for f in [1.0, 2.0, 6.0] {
        v.push(case(
            &format!("dam break, Δt {f}× the limit"),
            "time step past the EISPH limits",
            format!("{DAM}[scheme.dt]\nfactor = {f}\n"),
        ));
    }
    let mut c = case(
        "dam break, Δt 6×, --on-instability halve-dt",
        "roll back and retry",
        format!("{DAM}[scheme.dt]\nfactor = 6.0\n"),
    );
    c.halve = true;
    v.push(c);
    for layers in [10, 40] {
        for a in [0.0, 1e-3, 1e-2, 0.1, 0.3] {
            v.push(case(
                &format!("tank {layers} d deep, α = {a}"),
                "α against its depth limit α_max (alpha_policy = warn: run past it)",
                tank(
                    0.01,
                    layers,
                    &format!("[scheme]\nalpha = {a}\nalpha_policy = \"warn\"\n"),
                ),
            ));
        }
    }
    v.push(case(
        "dam break, viscosity × 1000",
        "stiff viscous term: the viscous Δt limit",
        format!("{DAM}[scheme]\nviscosity = 1e-3\n"),
    ));
    let mut bore = case(
        "bore at Froude 3 onto a wall",
        "violent impact",
        "dim = 2\nspacing = 0.01\nend_time = 0.5\nprobe_interval = 0.005\n\
         [tank]\nlo = [0.0, 0.0, 0.0]\nhi = [1.0, 0.0, 0.4]\n\
         [[water]]\nlo = [0.05, 0.0, 0.0]\nhi = [0.3, 0.0, 0.05]\n\
         [inflow]\nx = 0.05\neta = 0.05\nu = 2.1\n"
            .into(),
    );
    bore.leaves = true;
    v.push(bore);
    v.push(case(
        "3-D column 100 m deep, d = 5 m",
        "deep water at coarse spacing (α and G at depth)",
        "dim = 3\nspacing = 5.0\nend_time = 3.0\nprobe_interval = 0.05\n\
         [tank]\nlo = [0.0, 0.0, 0.0]\nhi = [20.0, 20.0, 110.0]\n\
         [[water]]\nlo = [0.0, 0.0, 0.0]\nhi = [20.0, 20.0, 100.0]\n"
            .into(),
    ));
    v.push(case(
        "thin film on a 45° slope",
        "one to two particles of water running down a steep beach",
        "dim = 2\nspacing = 0.01\nend_time = 0.4\nprobe_interval = 0.005\n\
         [tank]\nlo = [0.0, 0.0, 0.0]\nhi = [0.6, 0.0, 0.6]\n\
         [[slope]]\ntoe = 0.0\ncot = 1.0\n\
         [[water]]\nlo = [0.3, 0.0, 0.3]\nhi = [0.5, 0.0, 0.52]\n"
            .into(),
    ));
    v.push(case(
        "lone droplet",
        "a single fluid particle falling onto the floor",
        "dim = 3\nspacing = 0.01\nend_time = 0.3\nprobe_interval = 0.005\n\
         [tank]\nlo = [0.0, 0.0, 0.0]\nhi = [0.1, 0.1, 0.2]\n\
         [[water]]\nlo = [0.04, 0.04, 0.1]\nhi = [0.05, 0.05, 0.11]\n"
            .into(),
    ));
    let mut out = case(
        "particles leaving through an outlet",
        "fluid leaving the domain, counted",
        format!("{DAM}[[outlet]]\nlo = [0.5, 0.0, 0.0]\nhi = [0.584, 0.0, 0.438]\n"),
    );
    out.leaves = true;
    v.push(out);
    let mut all = case(
        "all fluid drains out",
        "an outlet over the whole column: the run goes on with no fluid",
        format!("{DAM}[[outlet]]\nlo = [0.0, 0.0, 0.0]\nhi = [0.584, 0.0, 0.438]\n"),
    );
    all.leaves = true;
    v.push(all);
    v.push(case(
        "fluid placed overlapping a wall",
        "a water block reaching through the tank's side wall",
        DAM.replace("hi = [0.146, 0.0, 0.292]", "hi = [0.7, 0.0, 0.292]"),
    ));
    v.push(case(
        "domain smaller than the kernel support",
        "4 fluid particles in a 2 × 2 d tank",
        "dim = 2\nspacing = 0.01\nend_time = 0.1\nprobe_interval = 0.005\n\
         [tank]\nlo = [0.0, 0.0, 0.0]\nhi = [0.02, 0.0, 0.04]\n\
         [[water]]\nlo = [0.0, 0.0, 0.0]\nhi = [0.02, 0.0, 0.02]\n"
            .into(),
    ));
    v
}

fn run_one<const D: usize>(
    scene: &Scene,
    opts: &RunOptions,
    leaves: bool,
    halvings: &mut Vec<crate::solve::monitor::Halving>,
) -> Result<String, Error> {
    let r = run_scene::<D>(scene, opts)?;
    halvings.clone_from(&r.halvings);
    if r.sim.time < scene.end_time * (1.0 - 1e-9) {
        return Ok(format!(
            "FAILED: ended at t = {} s before the end time {} s",
            r.sim.time, scene.end_time
        ));
    }
    // Each rollback really ran on at half the step the restored state took at the multiplier
    // before it (dt_before already carries the earlier halvings).
    for h in &r.halvings {
        if h.dt_after.is_nan() || h.dt_after > 0.5 * h.dt_before * (1.0 + 1e-9) {
            return Ok(format!(
                "FAILED: after going back to t = {} s the step was {} s, not ≤ ½ × {} s \
                 (multiplier now {})",
                h.back_to, h.dt_after, h.dt_before, h.dt_scale
            ));
        }
    }
    let s = &r.samples;
    let (v0, v1) = (
        s.first().map_or(0.0, |x| x.volume.volume),
        s.last().map_or(0.0, |x| x.volume.volume),
    );
    let finite = r.sim.ps.pos.iter().flatten().all(|x| x.is_finite())
        && r.sim.ps.p.iter().all(|x| x.is_finite());
    if !finite {
        return Ok("FAILED: non-finite state at the end".into());
    }
    let drift = if v0 > 0.0 { v1 / v0 - 1.0 } else { 0.0 };
    if !leaves && drift.abs() > 0.05 {
        return Ok(format!(
            "FAILED: volume changed {:.1} % (> 5 %)",
            100.0 * drift
        ));
    }
    Ok(format!(
        "{} steps, volume {:+.2} %, {} fluid left, max inside solids before projection {}",
        r.sim.step,
        100.0 * drift,
        r.sim.ps.count(crate::particles::ParticleKind::Fluid),
        r.sim.max_inside
    ))
}

/// Runs the matrix into `out` (stability.md, stability.json, one run folder per case).
pub fn run(out: &Path) -> Result<Vec<Outcome>, Error> {
    std::fs::create_dir_all(out)?;
    let mut res = Vec::new();
    for (k, c) in cases().into_iter().enumerate() {
        let dir = out.join(format!("case{k:02}"));
        let t = std::time::Instant::now();
        let opts = RunOptions {
            out_dir: Some(dir.clone()),
            on_instability: if c.halve {
                OnInstability::HalveDt
            } else {
                OnInstability::Stop
            },
            checkpoint: crate::solve::checkpoint::CheckpointPolicy::NEVER,
            ..Default::default()
        };
        let mut halvings = Vec::new();
        let run =
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| -> Result<String, Error> {
                let scene = Scene::parse_in(&c.scene, out)?;
                scene.validate()?;
                if scene.dim == 2 {
                    run_one::<2>(&scene, &opts, c.leaves, &mut halvings)
                } else {
                    run_one::<3>(&scene, &opts, c.leaves, &mut halvings)
                }
            }));
        let (outcome, detail) = match run {
            Err(_) => ("FAILED".to_string(), "panicked".to_string()),
            Ok(Ok(d)) if d.starts_with("FAILED") => ("FAILED".into(), d),
            Ok(Ok(d)) if halvings.is_empty() => ("stable".into(), d),
            // "recovered" only with the evidence: each rollback's first step after it is at
            // most half the step the restored state took before (a finite one).
            Ok(Ok(d))
                if !halvings.iter().all(|h| {
                    h.dt_after.is_finite() && h.dt_after <= 0.5 * h.dt_before * (1.0 + 1e-9)
                }) =>
            {
                (
                    "FAILED".into(),
                    format!("a rollback did not halve the step ({halvings:?}); {d}"),
                )
            }
            Ok(Ok(d)) => {
                let dts: Vec<String> = halvings
                    .iter()
                    .map(|h| format!("Δt {:.3e} → {:.3e} s", h.dt_before, h.dt_after))
                    .collect();
                let d = format!("{} halving(s) ({}); {d}", halvings.len(), dts.join(", "));
                ("recovered".into(), d)
            }
            Ok(Err(e)) => ("stopped".into(), e.to_string()),
        };
        tracing::info!(case = %c.name, %outcome, "{detail}");
        res.push(Outcome {
            name: c.name,
            what: c.what,
            outcome,
            detail,
            wall_s: t.elapsed().as_secs_f64(),
            halvings,
        });
    }
    let mut md =
        String::from("| case | stresses | outcome | detail | wall (s) |\n|---|---|---|---|---|\n");
    for o in &res {
        md += &format!(
            "| {} | {} | {} | {} | {:.1} |\n",
            o.name,
            o.what,
            o.outcome,
            o.detail.replace('|', "/"),
            o.wall_s
        );
    }
    std::fs::write(out.join("stability.md"), &md)?;
    std::fs::write(
        out.join("stability.json"),
        serde_json::to_string_pretty(&res)?,
    )?;
    Ok(res)
}
