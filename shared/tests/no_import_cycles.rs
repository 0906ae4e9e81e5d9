//! No import cycles among the module files of the workspace's crates.
//!
//! Every crate target of the workspace (read from the Cargo manifests: the
//! members' libraries and binaries, and the root package's `launch/lib.rs`
//! and `launch/main.rs`) is walked file by file; each `.rs` file is a node,
//! named by its module path (`lib.rs`/`main.rs` are the crate root, `a/mod.rs`
//! and `a.rs` are `a`, `a/b.rs` is `a::b`). An edge `m -> n` is a path in
//! `m`'s code that names `n`: `use crate::..`, `use super::..`, `use self::..`
//! (groups such as `use crate::{a, b::c}` give one path per leaf), a `use` or
//! a path in code starting with a child module's name, and `crate::`,
//! `super::`, `self::` or `$crate::` paths in code. Comments, strings and
//! character literals are skipped. A path names the deepest module file it
//! reaches (`crate::transport::Publisher` names `transport`, the facade that
//! re-exports it, not the file defining it). A `mod x;` declaration is no
//! import: a child naming its parent is a cycle only when the parent's file
//! itself uses the child (a re-export, say). Edges between crates, and within
//! one file (inline modules), are not counted.
//!
//! The test fails listing every elementary cycle as module paths, and each
//! edge on them with the place that makes it.
#[path = "no_import_cycles/graph.rs"]
mod graph;
#[path = "no_import_cycles/parse.rs"]
mod parse;

use graph::{MAX_CYCLES, SourceFile, Target, build_graph, find_cycles, report, resolve};
use parse::parse;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

// ---- the workspace on disk ----

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn read_manifest(path: &Path) -> Result<toml::Table, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    text.parse::<toml::Table>()
        .map_err(|e| format!("{}: {e}", path.display()))
}

fn str_at<'a>(table: &'a toml::Table, keys: &[&str]) -> Option<&'a str> {
    let (last, parents) = keys.split_last()?;
    let mut t = table;
    for k in parents {
        t = t.get(*k)?.as_table()?;
    }
    t.get(*last)?.as_str()
}

/// Every package directory of the workspace, the root's included.
fn package_dirs(root: &Path, manifest: &toml::Table) -> Vec<PathBuf> {
    let mut dirs = Vec::new();
    if manifest.contains_key("package") {
        dirs.push(root.to_owned());
    }
    let members = manifest
        .get("workspace")
        .and_then(|w| w.get("members"))
        .and_then(|m| m.as_array())
        .cloned()
        .unwrap_or_default();
    for member in members.iter().filter_map(|m| m.as_str()) {
        match member.strip_suffix("/*") {
            Some(parent) => {
                let mut found: Vec<PathBuf> = std::fs::read_dir(root.join(parent))
                    .into_iter()
                    .flatten()
                    .flatten()
                    .map(|e| e.path())
                    .filter(|p| p.join("Cargo.toml").is_file())
                    .collect();
                found.sort();
                dirs.extend(found);
            }
            None => dirs.push(root.join(member)),
        }
    }
    dirs
}

/// The package's library and binaries: label and root file.
fn targets_of(dir: &Path) -> Result<Vec<(String, PathBuf)>, String> {
    let manifest = read_manifest(&dir.join("Cargo.toml"))?;
    let package = str_at(&manifest, &["package", "name"])
        .ok_or_else(|| format!("{}: no package name", dir.display()))?
        .replace('-', "_");
    let mut targets = Vec::new();
    let lib =
        str_at(&manifest, &["lib", "path"]).map_or_else(|| dir.join("src/lib.rs"), |p| dir.join(p));
    if lib.is_file() {
        let name =
            str_at(&manifest, &["lib", "name"]).map_or(package.clone(), |n| n.replace('-', "_"));
        targets.push((name, lib));
    }
    let bins = manifest
        .get("bin")
        .and_then(|b| b.as_array())
        .cloned()
        .unwrap_or_default();
    for bin in &bins {
        let Some(bin) = bin.as_table() else { continue };
        let name = str_at(bin, &["name"]).unwrap_or(&package).to_owned();
        let path = str_at(bin, &["path"])
            .map_or_else(|| dir.join(format!("src/bin/{name}.rs")), |p| dir.join(p));
        targets.push((format!("{name} (bin)"), path));
    }
    let main = dir.join("src/main.rs");
    if bins.is_empty() && main.is_file() {
        targets.push((format!("{package} (bin)"), main));
    }
    Ok(targets)
}

/// The module path of `rel` (relative to the crate root's directory).
fn module_of(rel: &Path) -> Option<Vec<String>> {
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    let last = parts.pop()?;
    let stem = last.strip_suffix(".rs")?;
    if stem != "mod" {
        parts.push(stem.to_owned());
    }
    Some(parts)
}

fn rs_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            rs_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// A target's files: the root, and the files under its directory whose
/// top-level module the root declares (so `launch/main.rs` and
/// `launch/lib.rs`, side by side, each get their own).
fn load_target(root_dir: &Path, label: String, root_file: &Path) -> Result<Target, String> {
    let dir = root_file
        .parent()
        .ok_or("a root file without a directory")?;
    let read =
        |path: &Path| std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()));
    let display = |path: &Path| {
        path.strip_prefix(root_dir)
            .unwrap_or(path)
            .display()
            .to_string()
    };
    let root_text = read(root_file)?;
    let declared: BTreeSet<String> = parse(&root_text).top_level_mods.into_iter().collect();
    let mut files = vec![SourceFile {
        module: Vec::new(),
        display: display(root_file),
        text: root_text,
    }];
    let mut paths = Vec::new();
    rs_files(dir, &mut paths);
    for path in paths {
        if path == root_file {
            continue;
        }
        let Some(module) = path.strip_prefix(dir).ok().and_then(module_of) else {
            continue;
        };
        if module.first().is_some_and(|top| declared.contains(top)) {
            files.push(SourceFile {
                module,
                display: display(&path),
                text: read(&path)?,
            });
        }
    }
    Ok(Target { label, files })
}

fn workspace_targets() -> Result<Vec<Target>, String> {
    let root = workspace_root();
    let manifest = read_manifest(&root.join("Cargo.toml"))?;
    let mut targets = Vec::new();
    for dir in package_dirs(&root, &manifest) {
        for (label, file) in targets_of(&dir)? {
            targets.push(load_target(&root, label, &file)?);
        }
    }
    Ok(targets)
}

#[test]
fn no_module_import_cycles_in_the_workspace() {
    let targets = workspace_targets().unwrap_or_else(|e| panic!("{e}"));
    let labels: Vec<&str> = targets.iter().map(|t| t.label.as_str()).collect();
    for expected in ["agv_shared", "agv_sim", "agv", "agv (bin)"] {
        assert!(
            labels.contains(&expected),
            "{expected} not found in {labels:?}"
        );
    }
    let files: usize = targets.iter().map(|t| t.files.len()).sum();
    assert!(files > 50, "only {files} files found");
    let graph = build_graph(&targets);
    let (cycles, more) = find_cycles(&graph, MAX_CYCLES);
    assert!(cycles.is_empty(), "{}", report(&graph, &cycles, more));
}

// ---- the checker's own tests ----

/// A target from in-memory files, `(path relative to the root's directory,
/// text)`, the first being the root.
fn synthetic(files: &[(&str, &str)]) -> Vec<Target> {
    let files = files
        .iter()
        .enumerate()
        .filter_map(|(i, (path, text))| {
            let module = if i == 0 {
                Some(Vec::new())
            } else {
                module_of(Path::new(path))
            };
            module.map(|module| SourceFile {
                module,
                display: (*path).to_owned(),
                text: (*text).to_owned(),
            })
        })
        .collect();
    vec![Target {
        label: "k".into(),
        files,
    }]
}

fn cycles_of(files: &[(&str, &str)]) -> Vec<String> {
    let graph = build_graph(&synthetic(files));
    find_cycles(&graph, MAX_CYCLES)
        .0
        .iter()
        .map(|c| c.join(" -> "))
        .collect()
}

#[test]
fn a_two_file_cycle_is_found() {
    let files = [
        ("lib.rs", "mod a;\nmod b;\n"),
        ("a.rs", "use crate::b::B;\npub struct A(B);\n"),
        ("b.rs", "pub struct B;\nfn f() -> crate::a::A { todo!() }\n"),
    ];
    assert_eq!(cycles_of(&files), vec!["k::a -> k::b -> k::a"]);
    let graph = build_graph(&synthetic(&files));
    let (cycles, more) = find_cycles(&graph, MAX_CYCLES);
    let message = report(&graph, &cycles, more);
    assert!(
        message.contains("k::b -> k::a  (b.rs:2: crate::a::A)"),
        "{message}"
    );
    // Without the edge back, nothing.
    let acyclic = [files[0], files[1], ("b.rs", "pub struct B;\n")];
    assert!(cycles_of(&acyclic).is_empty());
}

#[test]
fn every_elementary_cycle_is_listed_once() {
    let files = [
        ("lib.rs", "mod a; mod b; mod c;"),
        ("a.rs", "use crate::b::X; use crate::c::Y;"),
        ("b.rs", "use crate::a::Z; use crate::c::W;"),
        ("c.rs", "use crate::a::V;"),
    ];
    assert_eq!(
        cycles_of(&files),
        vec![
            "k::a -> k::b -> k::a",
            "k::a -> k::b -> k::c -> k::a",
            "k::a -> k::c -> k::a",
        ]
    );
}

#[test]
fn a_child_naming_its_parent_is_a_cycle_only_if_the_parent_uses_it() {
    let declared_only = [
        ("lib.rs", "pub mod m;"),
        (
            "m/mod.rs",
            "mod child;\n#[cfg(test)]\nmod tests;\npub struct Shared;",
        ),
        ("m/child.rs", "use super::Shared;"),
        ("m/tests.rs", "use super::*;"),
    ];
    assert!(cycles_of(&declared_only).is_empty());
    let reexported = [
        ("lib.rs", "pub mod m;"),
        (
            "m/mod.rs",
            "mod child;\npub use child::Thing;\npub struct Shared;",
        ),
        ("m/child.rs", "use super::Shared;\npub struct Thing;"),
    ];
    assert_eq!(cycles_of(&reexported), vec!["k::m -> k::m::child -> k::m"]);
    // The root re-exporting a module that names an item of the root.
    let root = [
        (
            "lib.rs",
            "pub mod m;\npub use self::m::Thing;\npub const C: u8 = 1;",
        ),
        ("m.rs", "pub struct Thing([u8; crate::C as usize]);"),
    ];
    assert_eq!(cycles_of(&root), vec!["k -> k::m -> k"]);
}

#[test]
fn groups_inline_modules_comments_and_literals_are_read_right() {
    let parsed = parse(
        r####"
        // use crate::commented;
        /* use crate::block; /* nested */ crate::still_comment */
        //! crate::doc
        use crate::{a, b::{c, self}, d as e};
        use super::super::f::*;
        pub(in crate::vis) fn g<'a>(x: &'a str) -> char { let _ = "crate::string"; let _ = r#"crate::raw"#; '{' }
        mod inner { use super::h; fn i() { crate::j::K::new(); } }
        impl X { fn k() -> impl Sized + use<> {} }
        use ::other::l;
        $crate::m::n!();
        fn o() { child::p(); std::mem::take(); Self::q(); }
    "####,
    );
    let got: Vec<(Vec<String>, String)> = parsed
        .refs
        .iter()
        .map(|r| (r.scope.clone(), r.path.join("::")))
        .collect();
    let top = |p: &str| (Vec::new(), p.to_owned());
    let inner = |p: &str| (vec!["inner".to_owned()], p.to_owned());
    assert_eq!(
        got,
        vec![
            top("crate::a"),
            top("crate::b::c"),
            top("crate::b"),
            top("crate::d"),
            top("super::super::f"),
            inner("super::h"),
            inner("crate::j::K::new"),
            top("crate::m::n"),
            top("child::p"),
            top("std::mem::take"),
        ]
    );
    assert_eq!(parsed.top_level_mods, vec!["inner"]);
    // Resolution: the deepest module file; a bare name only if it is a
    // child; `super` from an inline module is the file itself.
    let modules: BTreeSet<Vec<String>> = [
        vec![],
        vec!["x".into()],
        vec!["x".into(), "y".into()],
        vec!["x".into(), "child".into()],
    ]
    .into_iter()
    .collect();
    let path = |p: &str| p.split("::").map(str::to_owned).collect::<Vec<_>>();
    let file = path("x::y");
    let at = |scope: &[&str], p: &str| {
        let scope: Vec<String> = scope.iter().map(|s| (*s).to_owned()).collect();
        resolve(&modules, &file, &scope, &path(p)).map(|m| m.join("::"))
    };
    assert_eq!(at(&[], "crate::x::y::Item::new"), Some("x::y".into()));
    assert_eq!(at(&[], "crate::x::child::Item"), Some("x::child".into()));
    assert_eq!(at(&[], "crate::Root"), Some(String::new()));
    assert_eq!(at(&[], "super::child::Item"), Some("x::child".into()));
    assert_eq!(at(&[], "super::super::Root"), Some(String::new()));
    assert_eq!(at(&["tests"], "super::Item"), Some("x::y".into()));
    assert_eq!(at(&[], "std::mem::take"), None);
    assert_eq!(at(&[], "super::super::super::Nowhere"), None);
}
