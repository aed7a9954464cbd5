//! External tools that some tests drive: Khronos' glTF-Validator and playwright-core (npm),
//! TOPP-RA (PyPI), and Debian's Chromium.
//! A missing tool is installed, not skipped: npm packages into a cache under the target
//! directory, Python packages into a venv there, system packages with apt-get when the tests run
//! as root. A tool that cannot be
//! installed fails the test with what to install.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

/// The validator version the tests pin (the npm package has only pre-release 2.0 builds).
const GLTF_VALIDATOR: &str = "gltf-validator@2.0.0-dev.3.10";

/// The browser driver the tests pin: playwright-core drives the system's Chromium (it downloads
/// no browser of its own).
pub(crate) const PLAYWRIGHT_CORE: &str = "playwright-core@1.65.2";

/// Whether `program` runs (`program --version` exits 0).
fn runs(program: &str) -> bool {
    Command::new(program).arg("--version").output().is_ok_and(|o| o.status.success())
}

fn is_root() -> bool {
    Command::new("id").arg("-u").output().is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

/// Installs Debian `packages` with apt-get, as root only.
pub(crate) fn apt_install(packages: &[&str], why: &str) {
    assert!(
        is_root(),
        "{why}: install {} (apt-get install {}) or run the tests as root",
        packages.join(", "),
        packages.join(" ")
    );
    let update = Command::new("apt-get").arg("update").status().expect("apt-get runs");
    assert!(update.success(), "apt-get update failed");
    let install = Command::new("apt-get")
        .args(["install", "-y"])
        .args(packages)
        .env("DEBIAN_FRONTEND", "noninteractive")
        .status()
        .expect("apt-get runs");
    assert!(install.success(), "apt-get install {} failed", packages.join(" "));
}

/// Node.js and npm, installed when missing.
pub(crate) fn ensure_node() {
    if !(runs("node") && runs("npm")) {
        apt_install(&["nodejs", "npm"], "the glTF validator needs Node.js");
    }
}

/// The cache of npm packages for the tests: `target/tmp/npm` (kept between runs).
fn npm_cache() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("npm")
}

/// `node_modules/<name>` of the npm `package` (`name@version`), installed into its own folder of
/// the cache if missing.
/// Tests run in parallel, within a test binary and across binaries: the first to need the package
/// installs it while holding an exclusive lock on the cache, and the others wait for it, so none
/// reads a package another one's npm is still writing.
pub(crate) fn npm_package(package: &str) -> PathBuf {
    let name = package.rsplit_once('@').map_or(package, |(name, _)| name);
    // A folder per package: npm prunes from its folder whatever another install put there.
    let dir = npm_cache().join(package.replace(['/', '@'], "_"));
    std::fs::create_dir_all(&dir).unwrap();
    let lock = std::fs::File::create(dir.join(".install.lock")).expect("the npm cache's lock file");
    lock.lock().expect("the npm cache's lock");
    let installed = dir.join("node_modules").join(name);
    if !installed.join("package.json").exists() {
        ensure_node();
        let status = Command::new("npm")
            .args(["install", "--no-save", "--no-audit", "--no-fund", "--prefix"])
            .arg(&dir)
            .arg(package)
            .status()
            .expect("npm runs");
        assert!(status.success(), "npm install {package} failed");
    }
    drop(lock);
    installed
}

/// The Python of a venv under the target directory (`target/tmp/venv-<name>`) with the PyPI
/// `packages` (`name==version`) installed, made on first use under a lock as [`npm_package`] is.
pub(crate) fn python_venv(name: &str, packages: &[&str]) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("venv-{name}"));
    std::fs::create_dir_all(&dir).unwrap();
    let lock = std::fs::File::create(dir.with_extension("lock")).expect("the venv's lock file");
    lock.lock().expect("the venv's lock");
    let python = dir.join("bin").join("python");
    let done = dir.join(".installed");
    let wanted = packages.join(" ");
    if std::fs::read_to_string(&done).ok().as_deref() != Some(wanted.as_str()) {
        if !runs("python3") {
            apt_install(&["python3", "python3-venv"], "the test needs Python 3");
        }
        let venv =
            Command::new("python3").args(["-m", "venv", "--clear"]).arg(&dir).status().expect("python3 runs");
        assert!(venv.success(), "python3 -m venv failed (Debian: apt-get install python3-venv)");
        let pip = Command::new(&python)
            .args(["-m", "pip", "install", "--quiet", "--disable-pip-version-check"])
            .args(packages)
            .status()
            .expect("pip runs");
        assert!(pip.success(), "pip install {wanted} failed (it needs PyPI)");
        std::fs::write(&done, &wanted).unwrap();
    }
    drop(lock);
    python
}

/// Khronos' glTF-Validator's report on `glb` (its JSON: `issues.numErrors`, `issues.messages`…).
pub(crate) fn run_gltf_validator(glb: &Path) -> Value {
    let validator = npm_package(GLTF_VALIDATOR);
    let script = "const v = require(process.argv[1]); const fs = require('fs');\
        v.validateBytes(new Uint8Array(fs.readFileSync(process.argv[2])), {maxIssues: 50})\
        .then(r => console.log(JSON.stringify(r)), e => { console.error(e); process.exit(1); });";
    let output =
        Command::new("node").arg("-e").arg(script).arg(&validator).arg(glb).output().expect("node runs");
    assert!(output.status.success(), "the validator failed: {}", String::from_utf8_lossy(&output.stderr));
    serde_json::from_slice(&output.stdout).expect("the validator prints JSON")
}

/// Debian's Chromium, installed when missing.
pub(crate) fn chromium() -> PathBuf {
    for candidate in ["/usr/bin/chromium", "/usr/bin/chromium-browser"] {
        if Path::new(candidate).exists() {
            return candidate.into();
        }
    }
    apt_install(&["chromium"], "the browser test needs Chromium");
    PathBuf::from("/usr/bin/chromium")
}
