//! The core's layers import only downwards: `util` <- `emu` <- `ale` <- `learn`. A path
//! into a higher layer (`crate::ale` from the emulator, `crate::learn` from the ALE
//! layer, ...) anywhere in a layer's sources, code or doc link, fails this test with the
//! file and line.

use dqn_tests::workspace_root;
use std::path::{Path, PathBuf};

/// Each layer and the layers it must not name.
const RULES: &[(&str, &[&str])] = &[
    ("util", &["emu", "ale", "learn"]),
    ("emu", &["ale", "learn"]),
    ("ale", &["learn"]),
];

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn layers_import_only_downwards() {
    let src = workspace_root().join("core/src");
    let mut violations = Vec::new();
    let mut checked = 0;
    for (layer, forbidden) in RULES {
        let mut files = Vec::new();
        sources(&src.join(layer), &mut files);
        assert!(!files.is_empty(), "no sources under core/src/{layer}");
        for file in files {
            checked += 1;
            let text = std::fs::read_to_string(&file).unwrap();
            for (n, line) in text.lines().enumerate() {
                for higher in *forbidden {
                    if line.contains(&format!("crate::{higher}::"))
                        || line.contains(&format!("crate::{higher}}}"))
                        || line.contains(&format!("crate::{higher}`"))
                        || line.contains(&format!("crate::{higher};"))
                    {
                        violations.push(format!(
                            "{}:{}: the {layer} layer names crate::{higher}: {}",
                            file.strip_prefix(&src).unwrap().display(),
                            n + 1,
                            line.trim()
                        ));
                    }
                }
            }
        }
    }
    assert!(checked > 20, "only {checked} files found");
    assert!(violations.is_empty(), "{}", violations.join("\n"));
}
