//! The still water connected to a plan's edge, found a row at a time ([`connected_runs`]).

/// The runs [i0, i1) of each row of an `nx` × `ny` plan whose columns are wet (`wet(j)`, row
/// by row from the south) and 4-connected through wet columns to a column on the plan's
/// edge: the flood fill from the edge, found a row at a time with a union–find of each row's
/// runs (Hoshen & Kopelman 1976), holding the runs and not a grid.
pub fn connected_runs(
    nx: usize,
    ny: usize,
    mut wet: impl FnMut(usize) -> Vec<bool>,
) -> Vec<Vec<(usize, usize)>> {
    let mut parent: Vec<u32> = Vec::new();
    let mut edge: Vec<bool> = Vec::new();
    fn find(parent: &mut [u32], mut a: u32) -> u32 {
        while parent[a as usize] != a {
            let up = parent[parent[a as usize] as usize];
            parent[a as usize] = up;
            a = up;
        }
        a
    }
    let mut rows: Vec<Vec<(usize, usize, u32)>> = Vec::with_capacity(ny);
    for j in 0..ny {
        let w = wet(j);
        let mut runs = Vec::new();
        let mut i = 0;
        while i < nx {
            if !w[i] {
                i += 1;
                continue;
            }
            let a = i;
            while i < nx && w[i] {
                i += 1;
            }
            let label = parent.len() as u32;
            parent.push(label);
            edge.push(j == 0 || j + 1 == ny || a == 0 || i == nx);
            runs.push((a, i, label));
        }
        if let Some(prev) = rows.last() {
            // Runs of the row below that share a column are one region.
            let mut k = 0;
            for &(a, b, l) in &runs {
                while k < prev.len() && prev[k].1 <= a {
                    k += 1;
                }
                let mut m = k;
                while m < prev.len() && prev[m].0 < b {
                    let (ra, rb) = (find(&mut parent, l), find(&mut parent, prev[m].2));
                    if ra != rb {
                        let e = edge[ra as usize] || edge[rb as usize];
                        parent[rb as usize] = ra;
                        edge[ra as usize] = e;
                    }
                    m += 1;
                }
            }
        }
        rows.push(runs);
    }
    rows.into_iter()
        .map(|runs| {
            runs.into_iter()
                .filter(|&(_, _, l)| {
                    let r = find(&mut parent, l);
                    edge[r as usize]
                })
                .map(|(a, b, _)| (a, b))
                .collect()
        })
        .collect()
}
