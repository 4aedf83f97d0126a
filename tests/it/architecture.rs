//! ARCHITECTURE.md's table of edges between the folders of `src/` is the code's: every `crate::`
//! path outside comments and test modules, folder to folder, is one row of the table, and the
//! table has no row the code lacks. The binary (`src/cli/`) uses the library as any crate does,
//! and never its `physics`, `numerics` or `dynamics` items: it asks the plans; its functions stay
//! under 60 lines and its files import each other without a circle.

use std::collections::BTreeSet;
use std::path::Path;

/// The `.rs` files under `dir`, recursively.
fn rust_files(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            files.extend(rust_files(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            files.push(path);
        }
    }
    files
}

/// The code of a file that ships: without its test module (at the end, after `#[cfg(test)]`)
/// and without comment lines.
fn shipped_lines(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .take_while(|l| l.trim() != "#[cfg(test)]")
        .filter(|l| !l.trim_start().starts_with("//"))
        .map(str::to_string)
        .collect()
}

/// The top-level names after each `prefix` in `line` (`crate::physics::…` → `physics`).
fn paths_after(line: &str, prefix: &str) -> Vec<String> {
    line.match_indices(prefix)
        .map(|(i, _)| {
            line[i + prefix.len()..].chars().take_while(|c| c.is_ascii_lowercase() || *c == '_').collect::<String>()
        })
        .filter(|name| !name.is_empty())
        .collect()
}

/// Every edge `from → to` between the library's folders, from the code.
fn code_edges(src: &Path) -> BTreeSet<String> {
    let mut edges = BTreeSet::new();
    for entry in std::fs::read_dir(src).unwrap() {
        let dir = entry.unwrap().path();
        let from = dir.file_name().unwrap().to_string_lossy().to_string();
        if !dir.is_dir() || from == "cli" {
            continue;
        }
        for file in rust_files(&dir) {
            for line in shipped_lines(&file) {
                for to in paths_after(&line, "crate::") {
                    if to != from {
                        edges.insert(format!("{from} → {to}"));
                    }
                }
            }
        }
    }
    edges
}

/// Every edge the table of ARCHITECTURE.md lists (a row may name several: `` `a → b`, `a → c` ``).
fn documented_edges(architecture: &str) -> BTreeSet<String> {
    let table = architecture.split("## Edges between folders").nth(1).expect("an edges section");
    let table = table.split("\n## ").next().unwrap();
    let mut edges = BTreeSet::new();
    for row in table.lines().filter(|l| l.starts_with("| `")) {
        let first_cell = row.split('|').nth(1).unwrap();
        for edge in first_cell.split(',') {
            edges.insert(edge.trim().trim_matches('`').to_string());
        }
    }
    edges
}

#[test]
fn the_architecture_table_lists_exactly_the_code_s_edges() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let code = code_edges(&root.join("src"));
    let documented = documented_edges(&std::fs::read_to_string(root.join("ARCHITECTURE.md")).unwrap());
    let missing: Vec<_> = code.difference(&documented).collect();
    let stale: Vec<_> = documented.difference(&code).collect();
    assert!(
        missing.is_empty() && stale.is_empty(),
        "ARCHITECTURE.md's edges differ from the code's use lines:\n  in the code, not the table: {missing:?}\n  \
         in the table, not the code: {stale:?}"
    );
    // The table is not empty by accident: the physics stands on the numerics.
    assert!(code.contains("physics → numerics"));
    assert_no_circle(&code, "folders");
}

/// Peels off the nodes that use no remaining node (edges `a → b`) until none is left; a
/// remainder that cannot be peeled is a circle.
fn assert_no_circle(edges: &BTreeSet<String>, what: &str) {
    let pairs: Vec<(&str, &str)> = edges.iter().map(|e| e.split_once(" → ").unwrap()).collect();
    let mut left: BTreeSet<&str> = pairs.iter().flat_map(|&(a, b)| [a, b]).collect();
    while !left.is_empty() {
        let leaves: Vec<&str> =
            left.iter().copied().filter(|f| !pairs.iter().any(|(a, b)| a == f && left.contains(b))).collect();
        assert!(!leaves.is_empty(), "the {what} {left:?} import each other in a circle");
        for f in &leaves {
            left.remove(f);
        }
    }
}

#[test]
fn the_command_line_asks_the_plans_not_the_physics() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for file in rust_files(&root.join("src/cli")) {
        for (number, line) in shipped_lines(&file).iter().enumerate() {
            for item in paths_after(line, "stratotether::") {
                assert!(
                    !["physics", "numerics", "dynamics"].contains(&item.as_str()),
                    "{}: `stratotether::{item}` in the command line (line {} of its shipped code): ask a plan",
                    file.display(),
                    number + 1
                );
            }
        }
    }
}

/// The command line stays thin: no function in `src/cli/` is over 60 lines (from its `fn` line
/// to its closing brace), and its files use each other without a circle.
#[test]
fn the_command_line_is_thin_and_its_files_import_no_circle() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut edges = BTreeSet::new();
    let mut functions = 0;
    for file in rust_files(&root.join("src/cli")) {
        let from = file.file_stem().unwrap().to_string_lossy().to_string();
        let lines = shipped_lines(&file);
        for line in &lines {
            for prefix in ["super::", "crate::cli::"] {
                for to in paths_after(line, prefix) {
                    if to != from && root.join("src/cli").join(format!("{to}.rs")).exists() {
                        edges.insert(format!("{from} → {to}"));
                    }
                }
            }
        }
        for (start, line) in lines.iter().enumerate() {
            let code = line.trim_start();
            let head = code.trim_start_matches("pub(crate) ").trim_start_matches("pub ").trim_start_matches("const ");
            if !head.starts_with("fn ") || code.ends_with(';') {
                continue;
            }
            let indent = &line[..line.len() - code.len()];
            let end = lines[start..].iter().position(|l| *l == format!("{indent}}}")).expect("a closing brace");
            functions += 1;
            assert!(
                end < 60,
                "{}: `{}` is {} lines (over 60): move its work into a plan or split it",
                file.display(),
                head.split('(').next().unwrap(),
                end + 1
            );
        }
    }
    assert!(functions > 50, "the scan found only {functions} functions in src/cli");
    assert!(edges.contains("launch → common"), "the scan found the files' edges: {edges:?}");
    assert_no_circle(&edges, "files of src/cli");
}
