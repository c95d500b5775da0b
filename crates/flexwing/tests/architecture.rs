//! The library's module dependencies point one way: each top-level module uses only modules
//! below it in [`LAYERS`] (the pipeline of the crate documentation), so no arrow points up and
//! there are no cycles. Read from the sources: every `crate::<module>` path outside comments
//! and unit tests (`#[cfg(test)]` modules may reach for any reference). The picture this test
//! enforces is printed with `cargo test --test architecture -- --nocapture`.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// Bottom to top. `error`, `limits`, `grid` and `cancel` (the stop token long loops check) are
/// shared by every layer.
const LAYERS: &[&str] = &[
    "error",
    "limits",
    "grid",
    "cancel",
    "model",
    "element",
    "assembly",
    "modal",
    "damping",
    "statespace",
    "frequency",
    "time",
    "control",
    "aero",
    "analysis",
    "sweep",
    "correlation",
    "io",
    "plot",
];

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The top-level module a source file belongs to (`src/aero/strip.rs` → `aero`).
fn module_of(src: &Path, file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src).ok()?;
    let first = rel.components().next()?.as_os_str().to_str()?;
    let name = first.trim_end_matches(".rs");
    (name != "lib").then(|| name.to_string())
}

/// The top-level modules a file's code names as `crate::<module>`: comments and everything
/// from the first `#[cfg(test)]` on are skipped.
fn uses(text: &str) -> BTreeSet<String> {
    let code = text.split("#[cfg(test)]").next().unwrap_or("");
    let mut out = BTreeSet::new();
    for line in code.lines() {
        let line = line.split("//").next().unwrap_or("");
        let mut rest = line;
        while let Some(i) = rest.find("crate::") {
            rest = &rest[i + "crate::".len()..];
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                out.insert(name);
            }
        }
        // `use crate::{a, b}` groups.
        if let Some(i) = line.find("crate::{") {
            for item in line[i + "crate::{".len()..].split([',', '}']) {
                let name: String = item
                    .trim()
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !name.is_empty() {
                    out.insert(name);
                }
            }
        }
    }
    out
}

#[test]
fn module_dependencies_point_down_the_pipeline() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    let rank = |m: &str| LAYERS.iter().position(|l| *l == m);
    let mut edges: BTreeSet<(String, String)> = BTreeSet::new();
    let mut unknown = BTreeSet::new();
    for f in &files {
        let Some(from) = module_of(&src, f) else {
            continue;
        };
        if rank(&from).is_none() {
            unknown.insert(from.clone());
        }
        for to in uses(&std::fs::read_to_string(f).unwrap()) {
            if to != from && rank(&to).is_some() {
                edges.insert((from.clone(), to));
            }
        }
    }
    assert!(
        unknown.is_empty(),
        "modules missing from LAYERS (place them in the pipeline): {unknown:?}"
    );
    let up: Vec<String> = edges
        .iter()
        .filter(|(a, b)| rank(b) > rank(a))
        .map(|(a, b)| format!("{a} → {b}"))
        .collect();
    for l in LAYERS {
        let below: Vec<&str> = edges
            .iter()
            .filter(|(a, _)| a == l)
            .map(|(_, b)| b.as_str())
            .collect();
        println!("{l:>10} → {}", below.join(", "));
    }
    assert!(
        up.is_empty(),
        "dependencies pointing up the pipeline: {up:?}"
    );
}

/// The aerodynamic theory is decided behind the seam: the CLI and the Python package never name
/// it (they pass the case to the library, which asks the theory's capabilities:
/// `AeroTheory::tabulated`, `lifting_surface`, `describe`), and the library names it outside
/// `model/` at most as often as today — a ratchet that only falls, to 0 when the operator
/// factory carries every choice.
#[test]
fn no_theory_is_named_above_the_seam() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let count = |dirs: &[PathBuf], skip: &str| -> Vec<(PathBuf, usize)> {
        let mut files = Vec::new();
        for d in dirs {
            sources(d, &mut files);
        }
        files
            .into_iter()
            .filter(|f| !f.to_string_lossy().contains(skip))
            .filter_map(|f| {
                let n = std::fs::read_to_string(&f)
                    .unwrap()
                    .matches("AeroTheory::")
                    .count();
                (n > 0).then_some((f, n))
            })
            .collect()
    };
    let glue = count(
        &[
            root.join("../flexwing-cli/src"),
            root.join("../flexwing-py/src"),
        ],
        "\u{0}",
    );
    assert!(
        glue.is_empty(),
        "the CLI and Python name a theory: {glue:?}"
    );
    let library = count(&[root.join("src")], "/model/");
    let total: usize = library.iter().map(|(_, n)| n).sum();
    println!("AeroTheory:: outside model/: {total} ({library:?})");
    const RATCHET: usize = 23;
    assert!(
        total <= RATCHET,
        "{total} theory matches outside model/ (ratchet {RATCHET}): ask the theory's capabilities instead: {library:?}"
    );
}
