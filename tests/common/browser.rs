//! The browser viewer's harness: a run folder meshed (`runup surface`) and assembled
//! (`pipeline/viewer/build.sh`), served by `python3 -m http.server` on the loopback, and its
//! plan view rendered by Debian's headless Chromium with the slider stepped to a frame.

use std::path::Path;
use std::process::{Child, Command};

pub const CHROMIUM: &str = "/usr/bin/chromium";
pub const W: usize = 800;
pub const H: usize = 400;

/// `python3 -m http.server` on a free port of the loopback, serving `dir`.
fn serve(dir: &Path) -> (Child, u16) {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let child = Command::new("python3")
        .args([
            "-m",
            "http.server",
            "--bind",
            "127.0.0.1",
            &port.to_string(),
            "-d",
        ])
        .arg(dir)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("python3 for the page's server");
    for _ in 0..100 {
        if std::net::TcpStream::connect(("127.0.0.1", port)).is_ok() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    (child, port)
}

/// Chromium's screenshot of `url` (RGBA rows, W × H).
fn screenshot(url: &str, out: &Path, profile: &Path) -> Vec<[u8; 4]> {
    assert!(
        Path::new(CHROMIUM).exists(),
        "{CHROMIUM} missing: `make deps` installs Debian's chromium"
    );
    let o = Command::new(CHROMIUM)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--virtual-time-budget=20000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--window-size={W},{H}"))
        .arg(format!("--screenshot={}", out.display()))
        .arg(url)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "chromium: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let dec = png::Decoder::new(std::fs::File::open(out).unwrap());
    let mut r = dec.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).unwrap();
    assert_eq!((info.width as usize, info.height as usize), (W, H));
    let ch = info.color_type.samples();
    buf.chunks_exact(ch)
        .map(|c| [c[0], c[1], c[2], *c.get(3).unwrap_or(&255)])
        .collect()
}

/// What a plan-view screenshot shows: pixels of water, of the town, blank.
pub struct Plan {
    /// Local (x, y) of every water pixel, m.
    pub water: Vec<(f64, f64)>,
    /// Pixels of the town (ground, buildings).
    pub town: usize,
    /// White pixels (the page around the tank).
    pub blank: usize,
    /// All pixels.
    pub pixels: usize,
}

/// Meshes the run folder `root/run` into `root/surface`, assembles `root/view` and renders the
/// plan of `frame` (the slider stepped there) on a server of its own.
pub fn plan_of(root: &Path, frames: &[usize]) -> (serde_json::Value, Vec<Plan>) {
    let (run, surf) = (root.join("run"), root.join("surface"));
    super::ok(&[
        "surface",
        run.to_str().unwrap(),
        "-o",
        surf.to_str().unwrap(),
    ]);
    let b = Command::new("sh")
        .arg("pipeline/viewer/build.sh")
        .arg(root)
        .output()
        .unwrap();
    assert!(
        b.status.success(),
        "build.sh: {}",
        String::from_utf8_lossy(&b.stderr)
    );
    let index: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(surf.join("surfaces.json")).unwrap())
            .unwrap();
    let n = index["snapshots"].as_array().unwrap().len();
    let (lo, hi) = (&index["bounds"]["lo"], &index["bounds"]["hi"]);
    let (lo, hi) = (
        [lo[0].as_f64().unwrap(), lo[1].as_f64().unwrap()],
        [hi[0].as_f64().unwrap(), hi[1].as_f64().unwrap()],
    );
    // The page's plan: the tank's plan widened to the canvas's aspect, centred, north up.
    let (mut w, mut h) = (hi[0] - lo[0], hi[1] - lo[1]);
    let a = W as f64 / H as f64;
    if w / h < a {
        w = h * a
    } else {
        h = w / a
    }
    let c = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
    let at = |px: usize, py: usize| {
        (
            c[0] + (px as f64 + 0.5 - W as f64 / 2.0) / W as f64 * w,
            c[1] - (py as f64 + 0.5 - H as f64 / 2.0) / H as f64 * h,
        )
    };
    let (mut server, port) = serve(root);
    let mut out = Vec::new();
    for &f in frames {
        let f = f.min(n - 1);
        let url = format!(
            "http://127.0.0.1:{port}/view/index.html?frame={f}&view=top&bare=1&w={W}&h={H}"
        );
        let px = screenshot(
            &url,
            &root.join(format!("shot{f}.png")),
            &root.join("profile"),
        );
        let water = |c: &[u8; 4]| c[2] as i32 > c[0] as i32 + 30 && c[2] >= c[1];
        let white = |c: &[u8; 4]| c[0] > 245 && c[1] > 245 && c[2] > 245;
        out.push(Plan {
            water: (0..px.len())
                .filter(|&k| water(&px[k]))
                .map(|k| at(k % W, k / W))
                .collect(),
            town: px.iter().filter(|c| !(water(c) || white(c))).count(),
            blank: px.iter().filter(|c| white(c)).count(),
            pixels: px.len(),
        });
    }
    server.kill().ok();
    (index, out)
}

/// The share of `plan`'s water over cells that `run`'s hazard map calls wet (h max > 0).
pub fn over_wet(run: &Path, plan: &Plan) -> f64 {
    let (maps, _) = runup::io::hazard_h5::read_run_hazard(run).unwrap().unwrap();
    let g = &maps.grid;
    let hmax = &maps.fields.iter().find(|f| f.0 == "h").unwrap().1;
    let wet = plan
        .water
        .iter()
        .filter(|&&(x, y)| {
            let (i, j) = (((x - g.x0) / g.cell).floor(), ((y - g.y0) / g.cell).floor());
            i >= 0.0
                && j >= 0.0
                && i < g.nx as f64
                && j < g.ny as f64
                && hmax[(g.ny - 1 - j as usize) * g.nx + i as usize] > 0.0
        })
        .count();
    wet as f64 / plan.water.len().max(1) as f64
}

/// A frame shows a town and water, and is not blank.
pub fn drawn(p: &Plan, what: &str) {
    println!(
        "{what}: {} water pixels, {} town, {:.1} % blank",
        p.water.len(),
        p.town,
        100.0 * p.blank as f64 / p.pixels as f64
    );
    assert!(
        p.blank < p.pixels * 3 / 4 && p.water.len() > 2000,
        "{what}: a blank frame or no water"
    );
    assert!(p.town > 1000, "{what}: no town drawn beside the water");
}
