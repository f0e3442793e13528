//! The layers import one way. Bottom to top:
//!
//! ```text
//! base (assets, diag, palette, print, stop)  <-  sim  <-  scenario  <-  render | output  <-  run  <-  face
//! ```
//!
//! `sim` is the physics and imports nothing else of the crate; `render`
//! (pixels) and `output` (files) are siblings and import neither each
//! other nor anything above; the run (`pipeline`, `still`, `error`,
//! `interrupt`, `progress`) wires them; the face (`cli`, `main`) alone
//! reads the command line. This test reads every file under `src/` and
//! fails, naming the file, the line and the rule, where a module imports
//! from a layer that is not below its own.

use std::path::{Path, PathBuf};

/// A layer, with its rank: a module may import from lower ranks only
/// (and from its own layer, except across the two siblings of rank 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Layer {
    Assets,
    Sim,
    Scenario,
    Render,
    Output,
    Run,
    Face,
}

impl Layer {
    fn rank(self) -> u8 {
        match self {
            Layer::Assets => 0,
            Layer::Sim => 1,
            Layer::Scenario => 2,
            Layer::Render | Layer::Output => 3,
            Layer::Run => 4,
            Layer::Face => 5,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Layer::Assets => "the base (assets, diag, palette, print, stop)",
            Layer::Sim => "sim (physics)",
            Layer::Scenario => "scenario (data)",
            Layer::Render => "render (pixels)",
            Layer::Output => "output (files)",
            Layer::Run => "the run",
            Layer::Face => "the face",
        }
    }

    /// The layer of a top-level module of the crate, by name.
    fn of_module(module: &str) -> Option<Layer> {
        Some(match module {
            "assets" | "diag" | "palette" | "print" | "stop" => Layer::Assets,
            "sim" => Layer::Sim,
            "scenario" | "replay" => Layer::Scenario,
            "render" => Layer::Render,
            "output" => Layer::Output,
            "pipeline" | "still" | "sweep" | "error" | "interrupt" | "progress" => Layer::Run,
            "cli" => Layer::Face,
            _ => return None,
        })
    }

    /// The layer of a file, by its path relative to `src/`.
    fn of_file(relative: &Path) -> Option<Layer> {
        let first = relative.components().next()?.as_os_str().to_str()?;
        if first == "main.rs" {
            return Some(Layer::Face);
        }
        Layer::of_module(first.strip_suffix(".rs").unwrap_or(first))
    }

    /// May a module of this layer import from `other`?
    fn may_import(self, other: Layer) -> bool {
        other == self || other.rank() < self.rank()
    }
}

const RULE: &str = "a layer imports only from the layers below it: \
    base (assets, diag, palette, print, stop) <- sim <- scenario <- render | output <- run (pipeline, still, error) <- face (cli, main); \
    render and output do not import each other";

/// The crate's top-level modules a line of Rust names, as
/// `crate::NAME`, `crate::{NAME, ...}` or, in `main.rs`, `quadframe::NAME`.
fn imported_modules(line: &str) -> Vec<String> {
    let code = line.split("//").next().unwrap_or("");
    let mut found = Vec::new();
    for prefix in ["crate::", "quadframe::"] {
        let mut rest = code;
        while let Some(at) = rest.find(prefix) {
            let before = rest[..at].chars().next_back();
            rest = &rest[at + prefix.len()..];
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
                continue; // `my_crate::`, not `crate::`
            }
            if let Some(group) = rest.strip_prefix('{') {
                let inner = group.split('}').next().unwrap_or("");
                for item in inner.split(',') {
                    let name: String = item
                        .trim()
                        .chars()
                        .take_while(|c| c.is_alphanumeric() || *c == '_')
                        .collect();
                    if !name.is_empty() {
                        found.push(name);
                    }
                }
            } else {
                let name: String = rest
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !name.is_empty() {
                    found.push(name);
                }
            }
        }
    }
    found
}

/// Every import in `text` (the file `relative` under `src/`) that breaks
/// the rule, as `file:line: message`.
fn violations(relative: &Path, text: &str) -> Vec<String> {
    let Some(layer) = Layer::of_file(relative) else {
        return Vec::new(); // lib.rs declares the modules; it imports none
    };
    let mut found = Vec::new();
    for (number, line) in text.lines().enumerate() {
        let trimmed = line.trim_start();
        if trimmed.starts_with("//") {
            continue; // doc links name other layers without depending on them
        }
        for module in imported_modules(line) {
            let Some(other) = Layer::of_module(&module) else {
                continue;
            };
            if !layer.may_import(other) {
                found.push(format!(
                    "src/{}:{}: {} imports `{module}`, which is {}: {RULE}\n    {}",
                    relative.display(),
                    number + 1,
                    layer.name(),
                    other.name(),
                    line.trim()
                ));
            }
        }
    }
    found
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn every_module_imports_only_from_the_layers_below_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut unknown = Vec::new();
    let mut found = Vec::new();
    for file in &files {
        let relative = file.strip_prefix(&src).unwrap();
        if relative != Path::new("lib.rs") && Layer::of_file(relative).is_none() {
            unknown.push(relative.display().to_string());
        }
        found.extend(violations(
            relative,
            &std::fs::read_to_string(file).unwrap(),
        ));
    }
    assert!(
        unknown.is_empty(),
        "files in no layer (add their module to Layer::of_module): {unknown:?}"
    );
    assert!(
        files.len() > 20,
        "read only {} files under src/",
        files.len()
    );
    assert!(found.is_empty(), "\n{}\n", found.join("\n"));
}

#[test]
fn a_planted_upward_import_is_caught_with_file_line_and_rule() {
    let planted =
        "use std::fmt;\n\nuse crate::{output::OutputError, sim};\nuse crate::cli::Args;\n";
    let found = violations(Path::new("render/scene.rs"), planted);
    assert_eq!(found.len(), 2, "{found:?}");
    assert!(found[0].starts_with("src/render/scene.rs:3: render (pixels) imports `output`"));
    assert!(found[1].starts_with("src/render/scene.rs:4: render (pixels) imports `cli`"));
    assert!(found[1].contains(RULE));
    // The physics imports nothing above it, even in its tests.
    let sim = "    use crate::scenario::Scenario;\n";
    assert_eq!(violations(Path::new("sim/exact.rs"), sim).len(), 1);
    // Downward imports and comments are fine.
    let fine = "use crate::sim::Sample;\n/// See [`crate::cli`].\nuse super::Stage;\n";
    assert!(violations(Path::new("render/scene.rs"), fine).is_empty());
    assert!(violations(Path::new("main.rs"), "quadframe::cli::run(&args)").is_empty());
    assert_eq!(
        violations(Path::new("output/csv.rs"), "crate::render::Frame").len(),
        1
    );
}
