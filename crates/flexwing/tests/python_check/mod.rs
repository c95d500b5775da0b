//! The Python reference checks' gates: python3 with the reference packages (numpy and scipy;
//! DLR's PanelAero; python-control; pyuff). CI installs them (.ci/run) and a missing install fails
//! there; elsewhere the check is skipped with a note.

use std::process::Command;

/// Whether `python3 -c "import <imports>"` works; panics under CI when it does not, naming
/// `packages` (what .ci/run must install) and `what` (the check that needs them).
fn python_available(imports: &str, packages: &str, what: &str) -> bool {
    let ok = Command::new("python3")
        .args(["-c", &format!("import {imports}")])
        .status()
        .map(|s| s.success())
        .unwrap_or(false);
    if !ok {
        assert!(
            std::env::var("CI").is_err(),
            "CI must install {packages} for {what}"
        );
        eprintln!("skipped: python3 with {packages} not found");
    }
    ok
}

/// Whether the scipy checks can run.
#[allow(dead_code)] // each test binary includes this module and uses its own gates
pub fn scipy_available(what: &str) -> bool {
    python_available("numpy, scipy", "numpy and scipy", what)
}

/// Whether DLR's PanelAero (PyPI `panelaero`, with numpy) is importable.
#[allow(dead_code)]
pub fn panelaero_available(what: &str) -> bool {
    python_available("numpy, panelaero.DLM, panelaero.VLM", "panelaero", what)
}

/// Whether python-control (`import control`) is there for the control checks.
#[allow(dead_code)]
pub fn control_available(what: &str) -> bool {
    python_available("numpy, scipy, control", "python-control", what)
}

/// Whether pyuff (with numpy) is there for the UFF and MAC checks of the correlation.
#[allow(dead_code)]
pub fn pyuff_available(what: &str) -> bool {
    python_available("numpy, pyuff", "pyuff", what)
}

/// Runs `tests/python/<script>` with `args` and asserts it succeeded (its stdout, which holds
/// the measured numbers, is printed under `label` either way; stderr joins a failure message).
#[allow(dead_code)]
pub fn run_check<S: AsRef<std::ffi::OsStr>>(script: &str, args: &[S], label: &str) {
    let path = format!("{}/tests/python/{script}", env!("CARGO_MANIFEST_DIR"));
    let o = Command::new("python3")
        .arg(path)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("python3 {script}: {e}"));
    let text = String::from_utf8_lossy(&o.stdout);
    eprintln!("{label}: {text}");
    assert!(
        o.status.success(),
        "{label}: {text}{}",
        String::from_utf8_lossy(&o.stderr)
    );
}
