//! The bodies of a scene and the body of each standing solid particle, from its position: a
//! standing solid keeps its body, so the lookup needs no per-particle array that would travel
//! with the particles (the loads' pass asks it once per solid: `sph/passes/body_marks.rs`).
//! The paddle, the one body that moves, is told by its solids' ids instead
//! (`sph::loads::MovingBody`).

use crate::math::{from_xyz, Vector};
use crate::scene::Scene;
use crate::sph::loads::BodyIndex;
use serde::{Deserialize, Serialize};

/// What a body is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BodyKind {
    /// One wall of the tank (its side or end beyond one face, or its floor).
    TankWall,
    /// A box obstacle of the scene.
    Obstacle,
    /// A building footprint of the terrain, raised to its height.
    Building,
    /// The box a scene's `[wavemaker]` moves along +x: a piston paddle or a towed body.
    Paddle,
}

/// One body.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Body {
    /// Name: `tank -x` … `tank floor`, `obstacle k` (as in the hazard maps' footprints), or
    /// the building's label.
    pub name: String,
    /// What it is.
    pub kind: BodyKind,
    /// The point moments are taken about, local m (x, y, z): a building's or obstacle's base
    /// centre (footprint centroid at its ground), a wall's centre line at the floor, a
    /// paddle's base centre where it starts.
    pub base: [f64; 3],
    /// The body's plan (x, y), local m: the footprint's outer ring, an obstacle's box, empty
    /// for a tank wall.
    pub ring: Vec<[f64; 2]>,
}

/// The building columns of a terrain: column → building.
#[derive(Debug)]
struct BuildingColumns {
    lo: [f64; 2],
    d: f64,
    nx: usize,
    ny: usize,
    /// Per row of columns, the runs [i0, i1) under one building and its id (1-based): a
    /// grid of the plan would cost every rank 4 B a column.
    runs: crate::scene::BuildingRuns,
    /// Base height of each building (index id − 1), m: solids below it are ground.
    base: Vec<f64>,
}

/// Every body of a scene and the lookup of a solid particle's body.
#[derive(Debug)]
pub struct Bodies<const D: usize> {
    /// The bodies; body id k (1-based) is `list[k − 1]`.
    pub list: Vec<Body>,
    lo: Vector<D>,
    hi: Vector<D>,
    /// The tank floor is a body (no terrain stands in its place).
    floor: bool,
    /// The tank's walls are bodies (a lab tank; a terrain's are only the domain's sides).
    walls: bool,
    obstacles: Vec<(Vector<D>, Vector<D>)>,
    first_obstacle: u32,
    columns: Option<BuildingColumns>,
    first_building: u32,
    /// A raster's raised blocks and the body id of the first.
    raised: Option<(std::sync::Arc<crate::terrain::RaisedBlocks>, u32)>,
    /// The raster row a 2-D scene's profile runs along, m (y = lo_y + d/2).
    y2d: f64,
    /// The body id of the wavemaker's paddle: it moves, so its solids are told by their ids
    /// ([`crate::sph::loads::MovingBody`]), not by this index.
    paddle: Option<u32>,
}

/// A box as a body: its base centre and plan.
fn box_body(name: String, kind: BodyKind, b: &crate::scene::BoxSpec, dim: usize) -> Body {
    let y = if dim == 3 {
        0.5 * (b.lo[1] + b.hi[1])
    } else {
        0.0
    };
    Body {
        name,
        kind,
        base: [0.5 * (b.lo[0] + b.hi[0]), y, b.lo[2]],
        ring: vec![
            [b.lo[0], b.lo[1]],
            [b.hi[0], b.lo[1]],
            [b.hi[0], b.hi[1]],
            [b.lo[0], b.hi[1]],
        ],
    }
}

fn faces(dim: usize) -> Vec<&'static str> {
    if dim == 3 {
        vec!["tank -x", "tank +x", "tank -y", "tank +y", "tank floor"]
    } else {
        vec!["tank -x", "tank +x", "tank floor"]
    }
}

impl<const D: usize> Bodies<D> {
    /// The bodies of a validated scene: the tank's walls and floor (a lab tank's with `loads =
    /// "all"`; otherwise, and over a terrain, where they are the domain's sides, they stay
    /// listed with no load), the obstacles in scene order,
    /// the buildings in footprint order, a raster's raised blocks, then the wavemaker's
    /// paddle (named `paddle`). Plane beaches are not bodies.
    pub fn of(scene: &Scene) -> Self {
        let (lo, hi) = (scene.tank.lo, scene.tank.hi);
        let mid = |k: usize| 0.5 * (lo[k] + hi[k]);
        let mut list: Vec<Body> = faces(D)
            .into_iter()
            .enumerate()
            .map(|(f, name)| {
                let mut base = [mid(0), if D == 3 { mid(1) } else { 0.0 }, lo[2]];
                let axis = if D == 3 { [0, 0, 1, 1] } else { [0, 0, 0, 0] };
                if f + 1 < 2 * D - 1 {
                    let k = axis[f];
                    base[k] = if f % 2 == 0 { lo[k] } else { hi[k] };
                }
                Body {
                    name: name.into(),
                    kind: BodyKind::TankWall,
                    base,
                    ring: Vec::new(),
                }
            })
            .collect();
        let first_obstacle = list.len() as u32 + 1;
        for (k, b) in scene.obstacle.iter().enumerate() {
            list.push(box_body(format!("obstacle {k}"), BodyKind::Obstacle, b, D));
        }
        let first_building = list.len() as u32 + 1;
        let footprints = scene.terrain.as_ref().and_then(|t| t.footprints.as_deref());
        let columns = match footprints.filter(|f| !f.is_empty()) {
            Some(fp) => crate::scene::scene_buildings(scene, D).map(|(nx, ny, runs, roof)| {
                let base: Vec<f64> = fp
                    .iter()
                    .enumerate()
                    .map(|(k, b)| roof.get(k).map_or(f64::NAN, |r| r - b.height))
                    .collect();
                for (b, z) in fp.iter().zip(&base) {
                    let cen =
                        geo::Centroid::centroid(&b.polygon).map_or([0.0; 2], |p| [p.x(), p.y()]);
                    let ring = b.polygon.0.first().map_or(Vec::new(), |p| {
                        p.exterior().points().map(|q| [q.x(), q.y()]).collect()
                    });
                    list.push(Body {
                        name: b.label.clone(),
                        kind: BodyKind::Building,
                        base: [cen[0], cen[1], *z],
                        ring,
                    });
                }
                BuildingColumns {
                    lo: [lo[0], lo[1]],
                    d: scene.spacing,
                    nx,
                    ny,
                    runs,
                    base,
                }
            }),
            None => None,
        };
        let raised = scene
            .terrain
            .as_ref()
            .and_then(|t| t.raised.clone())
            .map(|r| {
                let first = list.len() as u32 + 1;
                for b in &r.blocks {
                    let n = b.ring.len().max(1) as f64;
                    let c = b
                        .ring
                        .iter()
                        .fold([0.0; 2], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n]);
                    list.push(Body {
                        name: b.label.clone(),
                        kind: BodyKind::Building,
                        base: [c[0], c[1], b.base],
                        ring: b.ring.clone(),
                    });
                }
                (r, first)
            });
        let lab = scene.terrain.as_ref().and_then(|t| t.ground()).is_none();
        let paddle = scene.wavemaker.as_ref().map(|w| {
            list.push(box_body("paddle".into(), BodyKind::Paddle, &w.paddle, D));
            list.len() as u32
        });
        Self {
            paddle,
            list,
            raised,
            walls: lab,
            y2d: lo[1] + 0.5 * scene.spacing,
            lo: from_xyz::<D>(lo),
            hi: from_xyz::<D>(hi),
            floor: lab,
            obstacles: scene
                .obstacle
                .iter()
                .map(|b| (from_xyz::<D>(b.lo), from_xyz::<D>(b.hi)))
                .collect(),
            first_obstacle,
            columns,
            first_building,
        }
    }

    /// Whether any solid can belong to a body (false: a lab tank without obstacles whose walls
    /// are not asked for).
    pub fn loadable(&self) -> bool {
        self.walls
            || !self.obstacles.is_empty()
            || self.columns.is_some()
            || self.raised.is_some()
            || self.paddle.is_some()
    }

    /// The body id of the wavemaker's paddle, if the scene has one.
    pub fn paddle(&self) -> Option<u32> {
        self.paddle
    }

    /// The body of id `id` (1-based).
    pub fn get(&self, id: u32) -> Option<&Body> {
        self.list.get((id as usize).checked_sub(1)?)
    }
}

impl<const D: usize> BodyIndex<D> for Bodies<D> {
    fn body_of(&self, x: &Vector<D>) -> u32 {
        for (k, (a, b)) in self.obstacles.iter().enumerate() {
            if (0..D).all(|i| x[i] >= a[i] && x[i] <= b[i]) {
                return self.first_obstacle + k as u32;
            }
        }
        for k in (0..D - 1).filter(|_| self.walls) {
            if x[k] < self.lo[k] {
                return 2 * k as u32 + 1;
            }
            if x[k] > self.hi[k] {
                return 2 * k as u32 + 2;
            }
        }
        if self.floor && x[D - 1] < self.lo[D - 1] {
            return 2 * (D as u32 - 1) + 1;
        }
        if let Some((r, first)) = &self.raised {
            let b = r.at(x[0], if D == 3 { x[1] } else { self.y2d });
            // The solids under a block's base are its ground.
            if b != 0 && x[D - 1] >= r.blocks[b as usize - 1].base - r.grid.0[2] {
                return first + b - 1;
            }
        }
        let Some(c) = &self.columns else { return 0 };
        let fi = (x[0] - c.lo[0]) / c.d;
        let fj = if D == 3 { (x[1] - c.lo[1]) / c.d } else { 0.0 };
        if fi < 0.0 || fj < 0.0 || fi as usize >= c.nx || fj as usize >= c.ny {
            return 0;
        }
        let (row, i) = (&c.runs[fj as usize], fi as u32);
        let run = row.partition_point(|r| r.1 <= i);
        match row.get(run) {
            // The columns' solids under the building's base are its ground.
            Some(&(a, _, b)) if a <= i && x[D - 1] >= c.base[b as usize - 1] - c.d => {
                self.first_building + b - 1
            }
            _ => 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn walls_obstacles_and_floor_are_told_apart() {
        let mut s = Scene {
            dim: 2,
            spacing: 0.1,
            ..Scene::default()
        };
        s.tank.lo = [0.0, 0.0, 0.0];
        s.tank.hi = [2.0, 0.0, 1.0];
        s.obstacle.push(crate::scene::BoxSpec {
            lo: [1.0, 0.0, 0.0],
            hi: [1.2, 0.0, 0.5],
        });
        let b = Bodies::<2>::of(&s);
        let name = |x: [f64; 2]| b.get(b.body_of(&x)).map(|b| b.name.clone());
        assert_eq!(name([-0.05, 0.5]).as_deref(), Some("tank -x"));
        assert_eq!(name([2.05, -0.05]).as_deref(), Some("tank +x"));
        assert_eq!(name([0.5, -0.05]).as_deref(), Some("tank floor"));
        assert_eq!(name([1.05, 0.25]).as_deref(), Some("obstacle 0"));
        assert_eq!(b.body_of(&[0.5, 0.5]), 0);
        assert_eq!(b.get(1).map(|b| b.base), Some([0.0, 0.0, 0.0]));
        assert_eq!(b.get(2).map(|b| b.base), Some([2.0, 0.0, 0.0]));
        assert_eq!(b.get(3).map(|b| b.base), Some([1.0, 0.0, 0.0]));
    }
}
