//! The layers of ARCHITECTURE.md ("Layers") hold in `src/`: a module uses only the modules of
//! lower layers (its own folder aside), no two folders use each other through any chain, no
//! two files either (folder roots aside), no folder holds more than 12 files and no source
//! file is longer than 400 lines.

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
    assert_eq!(module_of("sph/schemes/eisph.rs"), "sph");
    assert_eq!(module_of("math.rs"), "math");
}

/// Most source files a folder of `src/` may hold before it needs rooms of its own.
const MAX_FILES: usize = 12;

/// The file a module path names (`["sph", "core", "Item"]` → `sph/core.rs`): the longest
/// prefix that is a file among `files`; `None` when it is only a folder's `mod.rs` (a folder's
/// root is its namespace: re-exports there are no edge).
fn file_of(path: &[String], files: &BTreeSet<String>) -> Option<String> {
    for k in (1..=path.len()).rev() {
        let p = path[..k].join("/");
        if files.contains(&format!("{p}.rs")) {
            return Some(format!("{p}.rs"));
        }
        if files.contains(&format!("{p}/mod.rs")) {
            return None;
        }
    }
    None
}

/// The module path of a file (`sph/core.rs` → `["sph", "core"]`, `sph/mod.rs` → `["sph"]`).
fn module_path(rel: &str) -> Vec<String> {
    let mut p: Vec<String> = rel
        .trim_end_matches(".rs")
        .split('/')
        .map(String::from)
        .collect();
    if p.last().is_some_and(|l| l == "mod" || l == "lib") {
        p.pop();
    }
    p
}

/// The files of `src/` a file's code names through `crate::`, `super::` and `self::` paths
/// (one level of `{…}` groups), each resolved to the longest prefix that is a file.
fn file_uses(rel: &str, code: &str, files: &BTreeSet<String>) -> BTreeSet<String> {
    let here = module_path(rel);
    let mut out = BTreeSet::new();
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect()
    };
    for start in ["crate::", "super::", "self::"] {
        let mut rest = code;
        while let Some(k) = rest.find(start) {
            let before = rest[..k].chars().last();
            rest = &rest[k..];
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
                rest = &rest[start.len()..];
                continue;
            }
            // The base module, then the segments up to a group or the path's end.
            let mut base = match start {
                "crate::" => Vec::new(),
                "self::" => here.clone(),
                _ => here[..here.len().saturating_sub(1)].to_vec(),
            };
            rest = &rest[start.len()..];
            while let Some(r) = rest.strip_prefix("super::") {
                base.pop();
                rest = r;
            }
            let mut segs = base;
            let mut tail = rest;
            loop {
                let id = ident(tail);
                if id.is_empty() {
                    break;
                }
                segs.push(id.clone());
                tail = &tail[id.len()..];
                match tail.strip_prefix("::") {
                    Some(t) => tail = t,
                    None => break,
                }
            }
            let mut paths = vec![segs.clone()];
            if let Some(group) = tail.strip_prefix('{') {
                let end = group.find('}').unwrap_or(group.len());
                for item in group[..end].split(',') {
                    let mut p = segs.clone();
                    p.extend(item.trim().split("::").map(ident).filter(|s| !s.is_empty()));
                    paths.push(p);
                }
            }
            for p in paths {
                if let Some(f) = file_of(&p, files) {
                    if f != rel {
                        out.insert(f);
                    }
                }
            }
        }
    }
    out
}

/// Import cycles between files (their folder roots aside) and folders with too many files.
fn file_breaches(files: &[(String, String)]) -> Vec<String> {
    let names: BTreeSet<String> = files.iter().map(|(r, _)| r.clone()).collect();
    let mut found = Vec::new();
    let mut per_dir: BTreeMap<String, usize> = BTreeMap::new();
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (rel, text) in files {
        let dir = rel.rsplit_once('/').map_or("", |(d, _)| d).to_string();
        *per_dir.entry(dir).or_default() += 1;
        if rel.ends_with("mod.rs") || rel == "lib.rs" || rel == "main.rs" {
            continue;
        }
        graph.insert(rel.clone(), file_uses(rel, &code_only(text), &names));
    }
    for (dir, n) in per_dir {
        if n > MAX_FILES && !dir.is_empty() {
            found.push(format!(
                "src/{dir}/: {n} files (at most {MAX_FILES}: give it rooms)"
            ));
        }
    }
    let mut done = BTreeSet::new();
    for n in graph.keys() {
        visit(n, &graph, &mut Vec::new(), &mut done, &mut found);
    }
    found
}

/// Depth-first search from `n` over `g`: every chain of uses back to a node on `path` is a
/// cycle, pushed to `found`.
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

#[test]
fn no_file_imports_in_a_circle_and_no_folder_is_crowded() {
    let src = Path::new(REPO).join("src");
    let mut files = Vec::new();
    sources(&src, &src, &mut files);
    let found = file_breaches(&files);
    assert!(found.is_empty(), "{}", found.join("\n"));
    // The checker finds a planted cycle through super:: and crate:: paths, and a crowded folder.
    let f = |rel: &str, text: &str| (rel.to_string(), text.to_string());
    let planted = vec![
        f("a/mod.rs", "pub use x::X;"),
        f("a/x.rs", "use super::y::Y;"),
        f("a/y.rs", "use crate::a::{x::X, z};"),
        f("a/z.rs", "pub struct Z;"),
    ];
    let b = file_breaches(&planted);
    assert!(
        b.iter().any(|m| m.contains("a/x.rs → a/y.rs → a/x.rs")),
        "{b:?}"
    );
    let crowded: Vec<_> = (0..=MAX_FILES)
        .map(|k| f(&format!("c/f{k}.rs"), ""))
        .collect();
    assert!(file_breaches(&crowded)[0].contains("src/c/"));
}
