//! The layers import one way, and no modules import each other round a
//! circle. The layers are written once, in the `# Layers` table of
//! `src/lib.rs`'s module doc (top to bottom; groups beside each other on
//! one line, split by `|`, import neither each other). Each layer is a
//! crate of the workspace (`crates/*`), so Cargo refuses an import of a
//! crate that is not a dependency, and crates cannot depend round a
//! circle; this test reads the table, checks that the README's Layout
//! section repeats it, and reads every file under `src/`, `crates/*/src/`
//! and `python/src/`, failing, with the file, the line and the rule, where
//! a module imports from a layer above its own or beside it, and, with the
//! path round it, where modules import each other in a circle (inside one
//! crate, where Cargo does not look).
//!
//! The nodes are the modules of the table: a crate of one module
//! (`crates/sim`) is that module; a crate of several
//! (`crates/formats/src/scenario`) holds one a top-level module each; the
//! root crate holds `cli` and `main`, and `python/src/` is `python`. An
//! import is a path that begins `crate::` (or `$crate::`), the name of a
//! layer crate (`quadframe_sim`, `quadframe_formats::scenario`),
//! `quadframe::` in `src/main.rs` and the Python package's name for the
//! library (`quadframe_core::`) in `python/src/`, with `{ ... }` groups
//! read across lines and nested groups read at their first level. A
//! `#[macro_export]` macro belongs to the module that defines it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Where a module sits: the rank of its line in the table (0 at the
/// bottom) and its group on that line.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Place {
    rank: usize,
    group: usize,
    line: String,
}

/// The layer table: every node's place.
#[derive(Debug, Default)]
struct Layers {
    places: BTreeMap<String, Place>,
    /// The table's lines as written, top to bottom.
    text: Vec<String>,
}

impl Layers {
    /// Read the ```text block under `# Layers` in a module doc (`//! `
    /// lines).
    fn from_doc(lib: &str) -> Result<Layers, String> {
        let doc: Vec<&str> = lib
            .lines()
            .filter_map(|l| l.strip_prefix("//!"))
            .map(|l| l.strip_prefix(' ').unwrap_or(l))
            .collect();
        let heading = doc
            .iter()
            .position(|l| l.trim() == "# Layers")
            .ok_or("no `# Layers` heading in the module doc")?;
        let open = doc[heading..]
            .iter()
            .position(|l| l.trim() == "```text")
            .ok_or("no ```text block under `# Layers`")?
            + heading;
        let close = doc[open + 1..]
            .iter()
            .position(|l| l.trim() == "```")
            .ok_or("the ```text block under `# Layers` is not closed")?
            + open
            + 1;
        let lines: Vec<String> = doc[open + 1..close].iter().map(|l| l.to_string()).collect();
        let mut layers = Layers {
            text: lines.clone(),
            ..Layers::default()
        };
        for (from_top, line) in lines.iter().enumerate() {
            let rank = lines.len() - 1 - from_top;
            let (name, groups) = line
                .split_once(':')
                .ok_or_else(|| format!("a layer line is `name: modules | modules`: {line:?}"))?;
            for (group, members) in groups.split('|').enumerate() {
                for module in members.split_whitespace() {
                    let place = Place {
                        rank,
                        group,
                        line: name.trim().to_string(),
                    };
                    if layers.places.insert(module.to_string(), place).is_some() {
                        return Err(format!("`{module}` is in the layer table twice"));
                    }
                }
            }
        }
        if layers.places.is_empty() {
            return Err("the layer table is empty".to_string());
        }
        Ok(layers)
    }

    /// May `from` import `to`? Its own module, a module of its own group,
    /// or any module of a lower line.
    fn allows(&self, from: &str, to: &str) -> bool {
        match (self.places.get(from), self.places.get(to)) {
            (Some(a), Some(b)) => a.rank > b.rank || (a.rank == b.rank && a.group == b.group),
            _ => true, // unknown names are reported apart
        }
    }

    fn describe(&self, module: &str) -> String {
        match self.places.get(module) {
            Some(p) => format!("`{module}` ({} layer)", p.line),
            None => format!("`{module}`"),
        }
    }
}

const RULE: &str = "a module imports only from its own group and the layers below it \
    (the `# Layers` table in src/lib.rs)";

/// An import of one node by another, where it is written.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
struct Import {
    /// The file, `src/...` or `python/src/...`, and the line (from 1).
    file: String,
    line: usize,
    from: String,
    to: String,
    code: String,
}

impl Import {
    fn at(&self) -> String {
        format!("{}:{}", self.file, self.line)
    }
}

/// A source file: its node, its text and where it is, with the prefix its
/// imports of the library begin with.
struct Source {
    node: String,
    shown: String,
    text: String,
    prefixes: Vec<String>,
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// The text with `//` comments blanked (kept to the same lines), so that
/// doc links to other layers are not imports.
fn without_comments(text: &str) -> String {
    text.lines()
        .map(|l| match l.find("//") {
            Some(at) => &l[..at],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The top-level names each path beginning with `prefix` names, with the
/// byte offset of each: `prefix NAME`, or every first-level item of a
/// `prefix { ... }` group, however many lines it spans.
fn imported_names(code: &str, prefix: &str) -> Vec<(String, usize)> {
    let mut found = Vec::new();
    let mut from = 0;
    while let Some(at) = code[from..].find(prefix).map(|i| i + from) {
        from = at + prefix.len();
        let before = code[..at].chars().next_back();
        if before.is_some_and(is_ident) {
            continue; // `my_crate::`, not `crate::`
        }
        let rest = &code[from..];
        let skipped = rest.len() - rest.trim_start().len();
        let rest = rest.trim_start();
        if let Some(group) = rest.strip_prefix('{') {
            let base = from + skipped + 1;
            let mut depth = 0usize;
            let mut item_start = true;
            for (i, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => item_start = true,
                    c if item_start && is_ident(c) && depth == 0 => {
                        let name: String =
                            group[i..].chars().take_while(|&c| is_ident(c)).collect();
                        found.push((name, base + i));
                        item_start = false;
                    }
                    _ => {}
                }
            }
        } else {
            let name: String = rest.chars().take_while(|&c| is_ident(c)).collect();
            if !name.is_empty() {
                found.push((name, from + skipped));
            }
        }
    }
    found
}

/// The `#[macro_export]` macros a file defines.
fn exported_macros(text: &str) -> Vec<String> {
    let lines: Vec<&str> = text.lines().collect();
    let mut found = Vec::new();
    for pair in lines.windows(2) {
        if pair[0].trim() == "#[macro_export]"
            && let Some(rest) = pair[1].trim().strip_prefix("macro_rules!")
        {
            let name: String = rest.trim().chars().take_while(|&c| is_ident(c)).collect();
            found.push(name);
        }
    }
    found
}

/// Every import between two different nodes in `sources`; names that are
/// neither a node nor a macro (`crate::Result`) are left out.
fn imports(sources: &[Source], nodes: &BTreeSet<String>) -> Vec<Import> {
    let mut owner: BTreeMap<String, String> =
        nodes.iter().map(|n| (n.clone(), n.clone())).collect();
    for source in sources {
        for name in exported_macros(&source.text) {
            owner.insert(name, source.node.clone());
        }
    }
    let mut found = Vec::new();
    for source in sources {
        let code = without_comments(&source.text);
        let mut names: Vec<(String, usize)> = Vec::new();
        for prefix in &source.prefixes {
            names.extend(imported_names(&code, prefix));
        }
        // A crate of one module is imported by its name alone
        // (`use quadframe_sim as sim;`, `quadframe_sim::State`).
        for (krate, node) in one_module_crates(nodes) {
            names.extend(
                word_offsets(&code, &krate)
                    .into_iter()
                    .map(|at| (node.clone(), at)),
            );
        }
        for (name, offset) in names {
            let Some(to) = owner.get(&name) else {
                continue;
            };
            if *to == source.node {
                continue;
            }
            let line = code[..offset].matches('\n').count();
            found.push(Import {
                file: source.shown.clone(),
                line: line + 1,
                from: source.node.clone(),
                to: to.clone(),
                code: source
                    .text
                    .lines()
                    .nth(line)
                    .unwrap_or("")
                    .trim()
                    .to_string(),
            });
        }
    }
    found.sort();
    found
}

/// Every import that goes up or sideways, as `file:line: message`.
fn violations(layers: &Layers, imports: &[Import]) -> Vec<String> {
    imports
        .iter()
        .filter(|i| !layers.allows(&i.from, &i.to))
        .map(|i| {
            format!(
                "{}: {} imports {}: {RULE}\n    {}",
                i.at(),
                layers.describe(&i.from),
                layers.describe(&i.to),
                i.code
            )
        })
        .collect()
}

/// Every circle of imports, each as the shortest path round it from the
/// first module (by name) on it that no circle shown so far passes, with
/// where each step is written.
fn circles(imports: &[Import]) -> Vec<String> {
    let mut edges: BTreeMap<&str, BTreeMap<&str, &Import>> = BTreeMap::new();
    for i in imports {
        edges
            .entry(i.from.as_str())
            .or_default()
            .entry(i.to.as_str())
            .or_insert(i);
    }
    let nodes: BTreeSet<&str> = imports
        .iter()
        .flat_map(|i| [i.from.as_str(), i.to.as_str()])
        .collect();
    let mut found = Vec::new();
    let mut seen: BTreeSet<&str> = BTreeSet::new();
    for &start in &nodes {
        if seen.contains(start) {
            continue;
        }
        // The shortest path back to `start`, breadth first.
        let mut back: BTreeMap<&str, &str> = BTreeMap::new();
        let mut queue = std::collections::VecDeque::from([start]);
        let mut closing = None;
        while let Some(node) = queue.pop_front() {
            for &next in edges.get(node).map(|e| e.keys()).into_iter().flatten() {
                if next == start {
                    closing = Some(node);
                    break;
                }
                if next != start && !back.contains_key(next) {
                    back.insert(next, node);
                    queue.push_back(next);
                }
            }
            if closing.is_some() {
                break;
            }
        }
        let Some(last) = closing else {
            continue;
        };
        let mut path = vec![last];
        while let Some(&prev) = back.get(path[path.len() - 1]) {
            path.push(prev);
        }
        path.reverse(); // start, ..., last
        path.push(start);
        let steps: Vec<String> = path
            .windows(2)
            .map(|w| {
                let i = edges[w[0]][w[1]];
                format!("    {} -> {} at {}: {}", i.from, i.to, i.at(), i.code)
            })
            .collect();
        seen.extend(path.iter().copied());
        found.push(format!(
            "modules import each other in a circle, {}:\n{}",
            path.join(" -> "),
            steps.join("\n")
        ));
    }
    found
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The name `python/Cargo.toml` gives the library (`quadframe-core = {
/// package = "quadframe-run", ... }`), as Rust code spells it.
fn python_library_name(manifest: &str) -> Option<String> {
    manifest.lines().find_map(|l| {
        let (name, spec) = l.split_once('=')?;
        spec.contains("package = \"quadframe-run\"")
            .then(|| name.trim().replace('-', "_"))
    })
}

/// The layer crates that are one module of the table each, as
/// (`quadframe_sim`, `sim`).
fn one_module_crates(nodes: &BTreeSet<String>) -> Vec<(String, String)> {
    nodes
        .iter()
        .map(|n| (format!("quadframe_{n}"), n.clone()))
        .collect()
}

/// The byte offsets where `word` stands as a whole identifier in `code`.
fn word_offsets(code: &str, word: &str) -> Vec<usize> {
    code.match_indices(word)
        .filter(|&(at, _)| {
            let before = code[..at].chars().next_back();
            let after = code[at + word.len()..].chars().next();
            !before.is_some_and(is_ident) && !after.is_some_and(is_ident)
        })
        .map(|(at, _)| at)
        .collect()
}

/// The trees to read: (folder, the crate's name in Rust, the one module it
/// is where it is one), the root crate first.
fn trees(root: &Path, layers: &Layers) -> Vec<(String, Option<String>)> {
    let mut found = vec![("src".to_string(), None)];
    let mut crates: Vec<PathBuf> = std::fs::read_dir(root.join("crates"))
        .map(|d| d.map(|e| e.unwrap().path()).collect())
        .unwrap_or_default();
    crates.sort();
    for dir in crates {
        let name = dir.file_name().unwrap().to_str().unwrap().to_string();
        let whole = layers.places.contains_key(&name).then_some(name.clone());
        found.push((format!("crates/{name}/src"), whole));
    }
    found.push(("python/src".to_string(), Some("python".to_string())));
    found
}

/// Every source file of `trees` (`src/`, `crates/*/src/`, `python/src/`
/// at `root`) with its node, and the files in no node.
fn sources(
    root: &Path,
    layers: &Layers,
    trees: &[(String, Option<String>)],
) -> (Vec<Source>, Vec<String>) {
    let python_prefix = std::fs::read_to_string(root.join("python/Cargo.toml"))
        .ok()
        .and_then(|m| python_library_name(&m))
        .map(|name| format!("{name}::"));
    // The layer crates of several modules, as `quadframe_formats::`.
    let crate_prefixes: Vec<String> = std::iter::once("crate::".to_string())
        .chain(
            trees
                .iter()
                .filter(|(_, whole)| whole.is_none())
                .filter_map(|(tree, _)| tree.strip_prefix("crates/")?.strip_suffix("/src"))
                .map(|name| format!("quadframe_{name}::")),
        )
        .collect();
    let mut found = Vec::new();
    let mut unplaced = Vec::new();
    for (tree, whole) in trees {
        let dir = root.join(tree);
        let mut files = Vec::new();
        rust_files(&dir, &mut files);
        files.sort();
        for file in files {
            let relative = file.strip_prefix(&dir).unwrap();
            let shown = format!("{tree}/{}", relative.display());
            let first = relative.components().next().unwrap();
            let first = first.as_os_str().to_str().unwrap_or("");
            let mut prefixes = crate_prefixes.clone();
            let node = match (tree.as_str(), whole, first) {
                ("python/src", ..) => match &python_prefix {
                    Some(p) => {
                        prefixes.push(p.clone());
                        "python".to_string()
                    }
                    None => {
                        unplaced.push(format!("{shown} (python/Cargo.toml names no library)"));
                        continue;
                    }
                },
                (_, Some(node), _) => node.clone(),
                // A crate of several modules declares them in lib.rs.
                (_, None, "lib.rs") => continue,
                ("src", None, "main.rs") => {
                    prefixes.push("quadframe::".to_string());
                    "main".to_string()
                }
                (_, None, _) => first.trim_end_matches(".rs").to_string(),
            };
            if !layers.places.contains_key(&node) {
                unplaced.push(shown.clone());
            }
            found.push(Source {
                node,
                shown,
                text: std::fs::read_to_string(&file).unwrap(),
                prefixes,
            });
        }
    }
    (found, unplaced)
}

/// Everything wrong with the tree at `root` against the table in its
/// `src/lib.rs`.
fn check(root: &Path) -> Vec<String> {
    let lib = std::fs::read_to_string(root.join("src/lib.rs")).unwrap();
    let layers = match Layers::from_doc(&lib) {
        Ok(l) => l,
        Err(e) => return vec![format!("src/lib.rs: {e}")],
    };
    let trees = trees(root, &layers);
    let (sources, unplaced) = sources(root, &layers, &trees);
    let mut found: Vec<String> = unplaced
        .iter()
        .map(|f| format!("{f}: in no layer: add its module to the `# Layers` table in src/lib.rs"))
        .collect();
    // The modules each crate of several declares.
    for (tree, whole) in &trees {
        if whole.is_some() {
            continue;
        }
        let Ok(lib) = std::fs::read_to_string(root.join(tree).join("lib.rs")) else {
            continue;
        };
        for line in lib.lines() {
            if let Some(name) = line
                .trim()
                .strip_prefix("pub mod ")
                .or(line.trim().strip_prefix("mod "))
            {
                let name = name.trim().trim_end_matches(';');
                if !layers.places.contains_key(name) {
                    found.push(format!(
                        "{tree}/lib.rs: module `{name}` is in no layer of the table"
                    ));
                }
            }
        }
    }
    let nodes: BTreeSet<String> = layers.places.keys().cloned().collect();
    let imports = imports(&sources, &nodes);
    found.extend(violations(&layers, &imports));
    found.extend(circles(&imports));
    found
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn every_module_imports_only_from_the_layers_below_it_and_in_no_circle() {
    let root = root();
    let lib = std::fs::read_to_string(root.join("src/lib.rs")).unwrap();
    let layers = Layers::from_doc(&lib).unwrap();
    let (sources, _) = sources(&root, &layers, &trees(&root, &layers));
    assert!(
        sources.iter().filter(|s| s.node == "python").count() >= 5,
        "python/src/ was not read"
    );
    assert!(sources.len() > 100, "read only {} files", sources.len());
    let found = check(&root);
    assert!(found.is_empty(), "\n{}\n", found.join("\n"));
}

#[test]
fn the_readme_layout_repeats_the_layer_table_of_lib_rs() {
    let root = root();
    let lib = std::fs::read_to_string(root.join("src/lib.rs")).unwrap();
    let table = Layers::from_doc(&lib).unwrap().text.join("\n");
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let layout = readme
        .split("\n## Layout\n")
        .nth(1)
        .expect("README.md has a `## Layout` section");
    let layout = layout.split("\n## ").next().unwrap();
    assert!(
        layout.contains(&format!("```\n{table}\n```")),
        "README.md's Layout section does not repeat the `# Layers` table of src/lib.rs:\n{table}"
    );
}

/// The fake tree of the checker's own tests: a table, and files written
/// into a temporary folder.
fn fake_tree(files: &[(&str, &str)]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let lib = "//! A crate.\n//!\n//! # Layers\n//!\n//! ```text\n\
        //! face:     cli main | python\n\
        //! run:      pipeline error sweep\n\
        //! pictures: render | output\n\
        //! base:     sim diag\n\
        //! ```\n\npub mod cli;\npub mod diag;\npub mod error;\npub mod output;\n\
        pub mod pipeline;\npub mod render;\npub mod sim;\npub mod sweep;\n";
    let manifest = "[dependencies]\nquadframe-core = { package = \"quadframe-run\", path = \"../crates/run\" }\n";
    let mut all = vec![("src/lib.rs", lib), ("python/Cargo.toml", manifest)];
    all.extend_from_slice(files);
    for (path, text) in all {
        let path = dir.path().join(path);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, text).unwrap();
    }
    dir
}

#[test]
fn a_planted_circle_is_caught_with_the_path_round_it() {
    let tree = fake_tree(&[
        // error <- sweep <- error, through a group split over lines.
        (
            "src/error.rs",
            "use std::fmt;\nuse crate::{\n    render::RenderError,\n    sweep::{SweepError, Shard},\n};\n",
        ),
        ("src/sweep/mod.rs", "mod run;\n"),
        (
            "src/sweep/run.rs",
            "// crate::cli is only named here.\nfn f() -> crate::error::Error { todo!() }\n",
        ),
        ("src/pipeline/mod.rs", "use crate::error::Error;\n"),
    ]);
    let found = check(tree.path());
    assert_eq!(found.len(), 1, "{found:#?}");
    assert!(
        found[0].starts_with("modules import each other in a circle, error -> sweep -> error:"),
        "{}",
        found[0]
    );
    assert!(found[0].contains("error -> sweep at src/error.rs:4: sweep::{SweepError, Shard},"));
    assert!(found[0].contains("sweep -> error at src/sweep/run.rs:2:"));
    // Three modules round one circle are shown as one path.
    let tree = fake_tree(&[
        ("src/error.rs", "use crate::pipeline::Plan;\n"),
        ("src/pipeline/mod.rs", "use crate::sweep::Shard;\n"),
        ("src/sweep/mod.rs", "fn f(e: crate::error::Error) {}\n"),
    ]);
    let found = check(tree.path());
    assert_eq!(found.len(), 1, "{found:#?}");
    assert!(found[0].contains("error -> pipeline -> sweep -> error"));
}

#[test]
fn a_planted_upward_import_is_caught_with_file_line_and_rule() {
    let tree = fake_tree(&[
        (
            "src/render/scene.rs",
            "use std::fmt;\n\nuse crate::{\n    output::OutputError,\n    sim,\n};\nuse crate::cli::Args;\n",
        ),
        // Downward imports, comments and macros of a lower layer are fine.
        (
            "src/output/csv.rs",
            "use crate::sim::Sample;\n/// See [`crate::cli`].\nuse super::Stage;\nfn f() { crate::note!(\"x\"); }\n",
        ),
        (
            "src/diag.rs",
            "#[macro_export]\nmacro_rules! note { () => {} }\n",
        ),
        ("src/main.rs", "fn main() { quadframe::cli::run(); }\n"),
        // The physics may not use a macro of the run's layer.
        (
            "src/pipeline/mod.rs",
            "#[macro_export]\nmacro_rules! trace { () => {} }\n",
        ),
        ("src/sim/step.rs", "fn f() { $crate::trace!(); }\n"),
        // The Python package may use the library, never the face.
        (
            "python/src/render.rs",
            "use crate::arrays;\nuse quadframe_core::pipeline::capture;\nuse quadframe_core::cli::{parse_every, parse_msaa};\n",
        ),
        // A module of no layer.
        ("src/stray.rs", "\n"),
    ]);
    let found = check(tree.path());
    assert_eq!(found.len(), 5, "{found:#?}");
    assert!(
        found[0].starts_with("src/stray.rs: in no layer"),
        "{}",
        found[0]
    );
    assert!(
        found[1].starts_with(
            "python/src/render.rs:3: `python` (face layer) imports `cli` (face layer)"
        ),
        "{}",
        found[1]
    );
    assert!(
        found[2].starts_with(
            "src/render/scene.rs:4: `render` (pictures layer) imports `output` (pictures layer)"
        ),
        "{}",
        found[2]
    );
    assert!(found[2].contains(RULE) && found[2].ends_with("output::OutputError,"));
    assert!(found[3].starts_with("src/render/scene.rs:7: `render` (pictures layer) imports `cli`"));
    assert!(found[4].starts_with("src/sim/step.rs:1: `sim` (base layer) imports `pipeline`"));
}

#[test]
fn a_planted_circle_inside_a_layer_crate_and_an_import_across_its_group_are_caught() {
    let tree = fake_tree(&[
        // The run crate holds pipeline, error and sweep: error <- sweep <-
        // error, where Cargo does not look.
        (
            "crates/run/src/lib.rs",
            "pub mod error;\npub mod pipeline;\npub mod sweep;\n",
        ),
        ("crates/run/src/error.rs", "use crate::sweep::Shard;\n"),
        (
            "crates/run/src/sweep/mod.rs",
            "use crate::{error::Error, sim};\n",
        ),
        // A crate of one module is that module: render may use sim...
        ("crates/render/src/lib.rs", "use quadframe_sim as sim;\n"),
        // ... and output, beside render, may not use it.
        ("crates/output/src/lib.rs", "mod png;\n"),
        (
            "crates/output/src/png.rs",
            "\nfn f(_: quadframe_render::Frame) {}\n",
        ),
        ("crates/sim/src/lib.rs", "pub mod state;\n"),
    ]);
    let found = check(tree.path());
    assert_eq!(found.len(), 2, "{found:#?}");
    assert!(
        found[0].starts_with(
            "crates/output/src/png.rs:2: `output` (pictures layer) imports `render` (pictures layer)"
        ),
        "{}",
        found[0]
    );
    assert!(
        found[1].starts_with("modules import each other in a circle, error -> sweep -> error:"),
        "{}",
        found[1]
    );
    assert!(found[1].contains("sweep -> error at crates/run/src/sweep/mod.rs:1:"));
}

#[test]
fn the_table_is_read_as_written() {
    let lib = "//! # Layers\n//!\n//! ```text\n//! top: a b | c\n//! low: d\n//! ```\n";
    let layers = Layers::from_doc(lib).unwrap();
    assert_eq!(layers.text, ["top: a b | c", "low: d"]);
    assert!(layers.allows("a", "b") && layers.allows("a", "d") && layers.allows("c", "d"));
    assert!(!layers.allows("a", "c") && !layers.allows("c", "a") && !layers.allows("d", "a"));
    assert!(
        Layers::from_doc("//! # Layers\n//! ```text\n//! top: a\n//! low: a\n//! ```\n").is_err()
    );
    assert!(Layers::from_doc("//! no table\n").is_err());
}
