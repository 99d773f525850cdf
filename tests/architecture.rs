//! The layers of ARCHITECTURE.md ("Layers") hold in `src/`: a module uses only the modules of
//! lower layers (its own folder aside), no two folders use each other through any chain, and
//! no source file is longer than 400 lines.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

const REPO: &str = env!("CARGO_MANIFEST_DIR");
const MAX_LINES: usize = 400;

/// The layer of each folder (or top-level file) of `src/`, from the table of ARCHITECTURE.md's
/// "Layers" section: rows `| N | `name` | …`.
fn layers(doc: &str) -> BTreeMap<String, u32> {
    let section = doc
        .split("\n## ")
        .find(|s| s.starts_with("Layers"))
        .expect("ARCHITECTURE.md has a \"## Layers\" section");
    let mut out = BTreeMap::new();
    for row in section.lines().filter(|l| l.starts_with('|')) {
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        let (Some(n), Some(name)) = (cells.get(1), cells.get(2)) else {
            continue;
        };
        if let Ok(n) = n.parse::<u32>() {
            for m in name.split(',') {
                out.insert(m.trim().trim_matches('`').to_string(), n);
            }
        }
    }
    out
}

/// The code of a Rust file without its comments (line, doc and block comments) and string
/// literals, so that a path named in prose or in a message is not an import.
fn code_only(text: &str) -> String {
    let b = text.as_bytes();
    let (mut out, mut i) = (String::with_capacity(text.len()), 0);
    while i < b.len() {
        if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i..].starts_with(b"/*") {
            i += 2;
            while i + 1 < b.len() && !b[i..].starts_with(b"*/") {
                i += 1;
            }
            i += 2;
        } else if b[i] == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            i += 1;
        } else if b[i] == b'\'' && i + 2 < b.len() && (b[i + 2] == b'\'' || b[i + 1] == b'\\') {
            // A char literal ('"', '\n'); lifetimes ('a) are left alone.
            i += if b[i + 1] == b'\\' { 4 } else { 3 };
        } else {
            out.push(b[i] as char);
            i += 1;
        }
    }
    out
}

/// The top-level modules a file's code names through `crate::` (`crate::a::…`,
/// `crate::{a, b::…}`), its own aside.
fn uses(code: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut rest = code;
    while let Some(k) = rest.find("crate::") {
        rest = &rest[k + 7..];
        let names: Vec<&str> = if let Some(group) = rest.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            group[..end].split(',').collect()
        } else {
            vec![rest]
        };
        for n in names {
            let n = n.trim();
            let id: String = n
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if !id.is_empty() && id.chars().next().is_some_and(|c| c.is_lowercase()) {
                out.insert(id);
            }
        }
    }
    out
}

/// The module (folder or top-level file) a path under `src/` belongs to.
fn module_of(rel: &str) -> String {
    let first = rel.split('/').next().unwrap_or(rel);
    first.trim_end_matches(".rs").to_string()
}

/// Every breach of the layers among `files` (path under `src/`, text): an import of an
/// unlisted or higher-or-equal-layer module, a cycle between modules, a file over the limit.
fn breaches(table: &BTreeMap<String, u32>, files: &[(String, String)]) -> Vec<String> {
    let mut found = Vec::new();
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (rel, text) in files {
        let lines = text.lines().count();
        if lines > MAX_LINES {
            found.push(format!("src/{rel}: {lines} lines (at most {MAX_LINES})"));
        }
        let from = module_of(rel);
        if from == "lib" || from == "main" {
            continue;
        }
        let Some(&lf) = table.get(&from) else {
            found.push(format!(
                "src/{rel}: module `{from}` is not in ARCHITECTURE.md's layer table"
            ));
            continue;
        };
        for to in uses(&code_only(text)) {
            if to == from || to == "Error" {
                continue;
            }
            graph.entry(from.clone()).or_default().insert(to.clone());
            match table.get(&to) {
                None => found.push(format!("src/{rel}: uses `{to}`, which has no layer")),
                Some(&lt) if lt >= lf => found.push(format!(
                    "src/{rel}: `{from}` (layer {lf}) uses `{to}` (layer {lt}): imports point down"
                )),
                Some(_) => {}
            }
        }
    }
    // A cycle between modules (a chain of uses back to the start), found by depth-first search.
    fn visit(
        n: &str,
        g: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
        found: &mut Vec<String>,
    ) {
        if let Some(k) = path.iter().position(|p| p == n) {
            found.push(format!("cycle: {} → {n}", path[k..].join(" → ")));
            return;
        }
        if !done.insert(n.to_string()) {
            return;
        }
        path.push(n.to_string());
        for m in g.get(n).into_iter().flatten() {
            visit(m, g, path, done, found);
        }
        path.pop();
    }
    let mut done = BTreeSet::new();
    for n in graph.keys() {
        visit(n, &graph, &mut Vec::new(), &mut done, &mut found);
    }
    found
}

fn sources(dir: &Path, base: &Path, out: &mut Vec<(String, String)>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            sources(&p, base, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            let rel = p.strip_prefix(base).unwrap().to_string_lossy().into_owned();
            out.push((rel, std::fs::read_to_string(&p).unwrap()));
        }
    }
}

#[test]
fn imports_point_down_the_layers_and_no_file_is_too_long() {
    let doc = std::fs::read_to_string(Path::new(REPO).join("ARCHITECTURE.md")).unwrap();
    let table = layers(&doc);
    assert!(table.len() >= 10, "layer table: {table:?}");
    let src = Path::new(REPO).join("src");
    let mut files = Vec::new();
    sources(&src, &src, &mut files);
    let found = breaches(&table, &files);
    assert!(found.is_empty(), "{}", found.join("\n"));
    // Test files are held to the same length.
    let tests = Path::new(REPO).join("tests");
    let mut test_files = Vec::new();
    sources(&tests, &tests, &mut test_files);
    for (rel, text) in test_files {
        let n = text.lines().count();
        assert!(
            n <= MAX_LINES,
            "tests/{rel}: {n} lines (at most {MAX_LINES})"
        );
    }
}

/// The checker itself finds a planted upward import, a planted cycle, an unlisted module and
/// a long file, and ignores paths in comments and strings.
#[test]
fn the_checker_catches_planted_breaches() {
    let table: BTreeMap<String, u32> = [("math", 0), ("sph", 2), ("solve", 9), ("verify", 11)]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
    let f = |rel: &str, text: &str| (rel.to_string(), text.to_string());
    let ok = vec![
        f(
            "sph/a.rs",
            "use crate::math::Vector;\n// crate::solve is named in prose\n",
        ),
        f(
            "sph/b.rs",
            "let s = \"crate::verify\"; use crate::{math, sph::x};",
        ),
        f("solve/a.rs", "use crate::{sph::kernel::Kernel, math};"),
    ];
    assert!(
        breaches(&table, &ok).is_empty(),
        "{:?}",
        breaches(&table, &ok)
    );
    let up = vec![f("sph/a.rs", "fn f() { crate::solve::run(); }")];
    assert!(breaches(&table, &up)[0].contains("imports point down"));
    let grouped = vec![f("sph/a.rs", "use crate::{math, verify::Case};")];
    assert!(breaches(&table, &grouped)[0].contains("`verify`"));
    let unlisted = vec![f("site/a.rs", "use crate::math::Vector;")];
    assert!(breaches(&table, &unlisted)[0].contains("not in ARCHITECTURE.md"));
    // With two folders on one layer using each other, the cycle is named as well.
    let flat: BTreeMap<String, u32> = [("a", 1), ("b", 1)]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
    let cyc = vec![
        f("a/x.rs", "use crate::b::X;"),
        f("b/y.rs", "use crate::a::Y;"),
    ];
    assert!(breaches(&flat, &cyc)
        .iter()
        .any(|m| m.starts_with("cycle: ")));
    let long = vec![f("math.rs", &"x\n".repeat(MAX_LINES + 1))];
    assert!(breaches(&table, &long)[0].contains("lines"));
    assert_eq!(module_of("sph/eisph.rs"), "sph");
    assert_eq!(module_of("math.rs"), "math");
}
