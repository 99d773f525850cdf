//! The browser viewer in a real browser: a 3-D dam break is solved, meshed (`runup surface`)
//! and assembled (`pipeline/viewer/build.sh`), served by `python3 -m http.server`, and
//! Debian's headless Chromium renders the plan view of its first and last frames. Each
//! screenshot must show the town and the water, and the water where the run's hazard map says
//! the depth was ever above zero; the first frame's water where the dam's column stood.

mod common;
use common::runup;
use std::path::Path;
use std::process::{Child, Command};

const CHROMIUM: &str = "/usr/bin/chromium";
const W: usize = 800;
const H: usize = 400;

/// A 3-D dam break: a column 0.1 m long, 0.12 m high in a tank 0.4 × 0.1 m, for 0.2 s.
fn dam_break(dir: &Path) -> std::path::PathBuf {
    let scene = "dim = 3\nspacing = 0.01\nend_time = 0.2\noutput_interval = 0.1\n\
         [tank]\nlo = [0.0, 0.0, 0.0]\nhi = [0.4, 0.1, 0.2]\n\
         [[obstacle]]\nlo = [0.3, 0.0, 0.0]\nhi = [0.34, 0.04, 0.05]\n\
         [[water]]\nlo = [0.0, 0.0, 0.0]\nhi = [0.1, 0.1, 0.12]\n";
    let path = dir.join("dam.toml");
    std::fs::write(&path, scene).unwrap();
    let run = dir.join("run");
    runup(&["solve", path.to_str().unwrap(), "-o", run.to_str().unwrap()]);
    run
}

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

#[test]
fn the_viewer_draws_the_water_where_the_maps_say_it_went() {
    let tmp = tempfile::tempdir().unwrap();
    let run = dam_break(tmp.path());
    let surf = tmp.path().join("surface");
    runup(&[
        "surface",
        run.to_str().unwrap(),
        "-o",
        surf.to_str().unwrap(),
    ]);
    let b = Command::new("sh")
        .arg("pipeline/viewer/build.sh")
        .arg(tmp.path())
        .output()
        .unwrap();
    assert!(
        b.status.success(),
        "build.sh: {}",
        String::from_utf8_lossy(&b.stderr)
    );
    let (maps, _) = runup::io::hazard_h5::read_run_hazard(&run)
        .unwrap()
        .unwrap();
    let g = &maps.grid;
    let hmax = &maps.fields.iter().find(|f| f.0 == "h").unwrap().1;
    let wet_at = |x: f64, y: f64| {
        let (i, j) = (((x - g.x0) / g.cell).floor(), ((y - g.y0) / g.cell).floor());
        if i < 0.0 || j < 0.0 || i >= g.nx as f64 || j >= g.ny as f64 {
            return None;
        }
        Some(hmax[(g.ny - 1 - j as usize) * g.nx + i as usize] > 0.0)
    };
    let index: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(surf.join("surfaces.json")).unwrap())
            .unwrap();
    let frames = index["snapshots"].as_array().unwrap().len();
    assert!(frames >= 3, "{frames} frames");
    let (mut server, port) = serve(tmp.path());
    // The page's plan: the tank's plan widened to the canvas's aspect, centred, north up.
    let (lo, hi) = ([0.0, 0.0], [0.4, 0.1]);
    let (mut w, mut h) = (hi[0] - lo[0], hi[1] - lo[1]);
    let a = W as f64 / H as f64;
    if w / h < a {
        w = h * a
    } else {
        h = w / a
    }
    let at = |px: usize, py: usize| {
        (
            0.2 + (px as f64 + 0.5 - W as f64 / 2.0) / W as f64 * w,
            0.05 - (py as f64 + 0.5 - H as f64 / 2.0) / H as f64 * h,
        )
    };
    for frame in [0, frames - 1] {
        let url = format!(
            "http://127.0.0.1:{port}/view/index.html?frame={frame}&view=top&bare=1&w={W}&h={H}"
        );
        let px = screenshot(
            &url,
            &tmp.path().join(format!("shot{frame}.png")),
            &tmp.path().join("profile"),
        );
        let water = |c: &[u8; 4]| c[2] as i32 > c[0] as i32 + 30 && c[2] >= c[1];
        let white = |c: &[u8; 4]| c[0] > 245 && c[1] > 245 && c[2] > 245;
        let blank = px.iter().filter(|c| white(c)).count();
        let town = px.iter().filter(|c| !(water(c) || white(c))).count();
        let (mut n, mut over_wet, mut in_column) = (0usize, 0usize, 0usize);
        for (k, c) in px.iter().enumerate() {
            if water(c) {
                let (x, y) = at(k % W, k / W);
                n += 1;
                over_wet += usize::from(wet_at(x, y) == Some(true));
                in_column += usize::from(x < 0.13);
            }
        }
        let share = |m: usize| m as f64 / n.max(1) as f64;
        println!(
            "frame {frame}: {n} water pixels, {:.1} % over wet cells, {:.1} % in the column, {:.1} % blank",
            100.0 * share(over_wet),
            100.0 * share(in_column),
            100.0 * blank as f64 / px.len() as f64
        );
        // The tank's plan fills half the canvas, the rest is the page; the town (ground and
        // the box) shows beside the water, and the water lies where the maps say.
        assert!(
            blank < px.len() * 3 / 4 && n > 2000,
            "a blank frame or no water"
        );
        assert!(
            town > 1000,
            "no town drawn beside the water ({town} pixels)"
        );
        assert!(
            share(over_wet) > 0.95,
            "water drawn over cells the maps call dry"
        );
        if frame == 0 {
            assert!(
                share(in_column) > 0.9,
                "the first frame's water is not the dam's column"
            );
        }
    }
    server.kill().ok();
}
