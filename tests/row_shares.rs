//! The passes that the ranks share over a scene: the row table counted in even runs of rows
//! gives the whole walk's table and offers every particle of the scene (so a census of the
//! box and counts needs no second pass), and runs of rows that each hold about a rank's
//! share of the particles, each started from the fill's carry, offer every particle exactly
//! once with its identifier in the whole scene (the beaches on one of them), so that their
//! digests and block loads add up to the whole scene's; a lab tank's slabs do the same for
//! its tally and loads.

use runup::parallel::plan::Digester;
use runup::particles::ParticleKind;
use runup::scene::Scene;
use std::path::Path;

mod common;

fn site(name: &str, res: f64) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("pipeline/sites")
        .join(name)
        .join("scene.toml");
    runup::rasterize::load(&path, Some(res)).unwrap()
}

/// The whole build's particles: their digest, and their digest and box without identifiers.
fn whole(s: &Scene) -> (String, String, [u64; 3], [u64; 6]) {
    let (mut dg, mut anon) = (Digester::new::<3>(), Digester::new::<3>());
    let mut tally = Tally::default();
    runup::scene::build_particles_where::<3>(s, &mut |x, k, id| {
        dg.add(id, x, k);
        anon.add(0, x, k);
        tally.add(x, k);
        false
    });
    (dg.finish(), anon.finish(), tally.counts, tally.bits())
}

struct Tally {
    counts: [u64; 3],
    lo: [f64; 3],
    hi: [f64; 3],
}

impl Default for Tally {
    fn default() -> Self {
        Self {
            counts: [0; 3],
            lo: [f64::INFINITY; 3],
            hi: [f64::NEG_INFINITY; 3],
        }
    }
}

impl Tally {
    fn add(&mut self, x: &[f64; 3], k: ParticleKind) {
        self.counts[k as usize] += 1;
        for ((l, h), v) in self.lo.iter_mut().zip(&mut self.hi).zip(x) {
            (*l, *h) = (l.min(*v), h.max(*v));
        }
    }

    fn bits(&self) -> [u64; 6] {
        let (l, h) = (self.lo, self.hi);
        [l[0], l[1], l[2], h[0], h[1], h[2]].map(f64::to_bits)
    }
}

#[test]
fn the_row_tables_pass_offers_the_whole_scene_and_row_shares_each_particle_once() {
    // The lattice floor (Merewether), the ground with the fill's carries between rows
    // (merewether-study) and raised blocks (Seaside).
    for (name, res) in [
        ("merewether", 4.0),
        ("merewether-study", 4.0),
        ("seaside", 0.2),
    ] {
        let s = site(name, res);
        let (digest, anon, counts, bits) = whole(&s);
        assert!(counts[1] > 0 && counts[2] > 0, "{name}: {counts:?}");
        // The table counted in even runs of rows, each from the plan and the fill's carry
        // into its first row, as the ranks count it: the whole walk's table, and the same
        // particles (positions and kinds), so the same box and counts; with more runs than
        // rows, some of them empty.
        let table = runup::scene::terrain_table::<3>(&s).unwrap();
        for n in [1, 2, 3, 8, table.rows() + 3] {
            let mut plan = runup::scene::terrain_table_plan::<3>(&s).unwrap();
            let runs = runup::scene::even_runs(plan.rows(), n);
            let starts: Vec<usize> = runs.iter().map(|r| r.start).collect();
            runup::scene::add_fill_carries::<3>(&s, &mut plan, &starts);
            let (mut seen, mut tally) = (Digester::new::<3>(), Tally::default());
            let parts: Vec<_> = runs
                .iter()
                .enumerate()
                .rev()
                .map(|(r, rows)| {
                    runup::scene::count_share::<3>(
                        &s,
                        &plan,
                        rows.clone(),
                        r == 0,
                        &mut |x, k, _| {
                            seen.add(0, x, k);
                            tally.add(x, k);
                            false
                        },
                    )
                    .unwrap()
                })
                .collect();
            let mut counted = plan.clone().counted(parts.clone()).unwrap();
            counted.set_carries(Vec::new());
            assert_eq!(counted, table, "{name}: the table counted in {n} runs");
            assert_eq!(seen.finish(), anon, "{name}: {n} runs' particles");
            assert_eq!((tally.counts, tally.bits()), (counts, bits), "{name}");
            // Runs that miss a row, or count the beaches twice, are refused.
            if n > 1 {
                assert!(plan.clone().counted(parts[1..].to_vec()).is_err());
                let twice = [parts.clone(), parts[..1].to_vec()].concat();
                assert!(plan.clone().counted(twice).is_err());
            }
        }
        assert_eq!(
            u64::from(table.total()),
            counts.iter().sum::<u64>(),
            "{name}"
        );
        let per = table.row_particles();
        let beaches = table.beaches();
        assert_eq!(
            per.iter().sum::<u64>() + u64::from(beaches.end - beaches.start),
            u64::from(table.total()),
            "{name}: the rows' particles"
        );
        for n in [2, 3, 8] {
            let starts = table.shares(n);
            assert_eq!(starts.len(), n, "{name}");
            assert!(starts.windows(2).all(|w| w[0] <= w[1]) && starts[0] == 0);
            // Each run about a share: within the largest row of 1/n of the particles.
            let all: u64 = per.iter().sum();
            let big = *per.iter().max().unwrap();
            let mut t = table.clone();
            runup::scene::add_fill_carries::<3>(&s, &mut t, &starts);
            let mut sum = Digester::new::<3>();
            for r in 0..n {
                let rows = starts[r]..starts.get(r + 1).copied().unwrap_or(t.rows());
                let share: u64 = per[rows.clone()].iter().sum();
                assert!(
                    share <= all / n as u64 + big,
                    "{name}: run {r} of {n} holds {share} of {all}"
                );
                let mut dg = Digester::new::<3>();
                runup::scene::build_rows_where::<3>(&s, &t, rows, &mut |x, k, id| {
                    if r == 0 || !beaches.contains(&id) {
                        dg.add(id, x, k);
                    }
                    false
                });
                sum.merge(&dg);
            }
            assert_eq!(sum.finish(), digest, "{name}: {n} runs of rows");
        }
    }
}

/// A lab tank without a terrain, split into slabs of its lattice along x as the ranks tally
/// it: every particle of the whole build offered once over the slabs (positions and kinds,
/// so the same box and counts), the beaches with the first; a terrain scene has no slabs.
#[test]
fn slabs_of_a_lab_tank_offer_its_particles_once() {
    let lab = |f: &str| {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("pipeline/lab")
            .join(f)
    };
    let s = runup::rasterize::load(&lab("synolakis-slab-3d.toml"), None).unwrap();
    let (_, anon, counts, bits) = whole(&s);
    let nx = (s.tank.hi[0] - s.tank.lo[0]) / s.spacing;
    for n in [1, 2, 3, 8, nx as usize + 9] {
        let (mut seen, mut tally) = (Digester::new::<3>(), Tally::default());
        for part in 0..n {
            let walked = runup::scene::build_share_where::<3>(&s, (part, n), &mut |x, k, _| {
                seen.add(0, x, k);
                tally.add(x, k);
                false
            });
            assert!(walked);
        }
        assert_eq!(seen.finish(), anon, "{n} slabs");
        assert_eq!((tally.counts, tally.bits()), (counts, bits), "{n} slabs");
    }
    let terrain = site("merewether", 8.0);
    assert!(!runup::scene::build_share_where::<3>(
        &terrain,
        (0, 2),
        &mut |_, _, _| false
    ));
}

/// A terrain site on the ground (the fill's carries between runs of rows) on 3 ranks with
/// a partition file: the ranks' digest of the particles, summed over their shares of the
/// rows, is the one `runup partition` wrote from particles.h5, so the file is taken; a
/// partition made at another spacing is refused by name. (That a run on ranks gives the
/// serial bits is `tests/mpi.rs`'s.)
#[test]
fn a_terrain_sites_partition_file_is_checked_by_the_ranks_shares_of_the_rows() {
    use common::{ok, ranks::mpirun};
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let scene =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("pipeline/sites/merewether-study/scene.toml");
    let scene = scene.to_str().unwrap();
    let at = |p: &str| dir.join(p).to_str().unwrap().to_string();
    for res in ["4", "8"] {
        ok(&["rasterize", scene, "--res", res, "-o", &at(res)]);
        let particles = at(&format!("{res}/particles.h5"));
        let part = at(&format!("part{res}.h5"));
        ok(&["partition", &particles, "--parts", "3", "-o", &part]);
    }
    let run = |part: &str, out: &str| {
        let mut c = mpirun(3);
        c.args([
            "solve",
            scene,
            "--res",
            "4",
            "--end-time",
            "0.5",
            "-o",
            &at(out),
        ]);
        c.args(["--partition", &at(part)]).output().unwrap()
    };
    let o = run("part4.h5", "three");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = run("part8.h5", "refused");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success(),
        "a partition of other particles was taken"
    );
    assert!(
        err.contains("part8.h5") && err.contains("made for other particles"),
        "{err}"
    );
}
