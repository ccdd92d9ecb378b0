//! Firmware: host unit tests of the portable core, AVR builds, firmware-in-the-loop tests.
//!
//! 1. `make -C firmware/test`: the portable core's unit tests with g++ (AddressSanitizer and
//!    UBSan on), then the MKR Zero board file compiled and run against the API shim.
//! 2. The sketch built for the Uno and the Mega with Debian's arduino-builder, printing flash and
//!    RAM use (`avr-size`).
//! 3. `make -C firmware/sim`: the simavr harness.
//! 4. `tests/tests/fil.rs` against the Uno build on the harness (required here, so a missing
//!    harness is an error rather than a skip), then `tests/tests/flash.rs`: the flasher writing
//!    the Uno build's HEX through Debian's optiboot on the same harness, and
//!    `tests/e2e/flash.fil.mjs`: the page's installer writing the book's firmware through the
//!    Mega's and the old Nano's bootloaders on the harness, over a Web Serial port bridged to it.
//!
//! Everything is built under `firmware/build/` (git-ignored).

use std::path::Path;

use crate::sh;

/// Debian packages the firmware checks need (installed when missing).
const APT_PACKAGES: &[&str] = &[
    "g++",
    "make",
    "gcc-avr",
    "binutils-avr",
    "avr-libc",
    "arduino-core-avr",
    "arduino-builder",
    "simavr",
    "libsimavr-dev",
];

/// What building the AVR images needs (`cargo xtask build` ships them in the site).
const AVR_PACKAGES: &[&str] =
    &["gcc-avr", "binutils-avr", "avr-libc", "arduino-core-avr", "arduino-builder"];

/// (build folder, fully qualified board name, MCU for avr-size).
const AVR_BOARDS: &[(&str, &str, &str)] = &[
    ("uno", "arduino:avr:uno", "atmega328p"),
    ("mega", "arduino:avr:mega:cpu=atmega2560", "atmega2560"),
];

/// Called by `cargo xtask test` and `cargo xtask firmware`.
pub fn test(_args: &[String]) -> Result<(), String> {
    sh::apt_install(APT_PACKAGES)?;
    let root = sh::root();
    let build = root.join("firmware").join("build");

    sh::run("make", &["-C", "firmware/test", "-j2", "run"])?;
    sh::run("make", &["-C", "firmware/test", "mkr"])?;

    build_avr(&root)?;
    for (name, _, mcu) in AVR_BOARDS {
        let elf = build.join(name).join("loopbook.ino.elf");
        sh::run("avr-size", &["-C", &format!("--mcu={mcu}"), &path_str(&elf)?])?;
    }

    sh::run("make", &["-C", "firmware/sim"])?;

    let harness = build.join("sim").join("loopbook-fil");
    let elf = build.join("uno").join("loopbook.ino.elf");
    // Each firmware-in-the-loop run is its own simavr process that keeps to the wall clock and
    // needs about a third of a core: all four at once take as long as the longest (about 12 s)
    // rather than twice that on two test threads.
    sh::run_env(
        &root,
        "cargo",
        &[
            "test",
            "--locked",
            "-p",
            "loopbook-tests",
            "--test",
            "fil",
            "--",
            "--nocapture",
            "--test-threads=4",
        ],
        &[
            ("LOOPBOOK_FIL_REQUIRED", "1"),
            ("LOOPBOOK_FIL_HARNESS", &path_str(&harness)?),
            ("LOOPBOOK_FIL_ELF", &path_str(&elf)?),
        ],
    )?;
    // The flasher against Debian's optiboot on the same harness (a blank board), programming
    // the Uno firmware's HEX.
    sh::run_env(
        &root,
        "cargo",
        &["test", "--locked", "-p", "loopbook-tests", "--test", "flash", "--", "--nocapture"],
        &[("LOOPBOOK_FIL_REQUIRED", "1")],
    )?;
    // The same bootloaders programmed by the page itself, through its Web Serial code.
    crate::web::flash_test(&path_str(&harness)?)
}

/// Builds the sketch for every AVR board into `firmware/build/<board>/` (arduino-builder keeps
/// what it compiled before, so a second build of unchanged sources takes a few seconds).
pub fn build_avr(root: &Path) -> Result<(), String> {
    sh::apt_install(AVR_PACKAGES)?;
    let build = root.join("firmware").join("build");
    for (name, fqbn, _) in AVR_BOARDS {
        build_sketch(root, &build.join(name), fqbn)?;
    }
    Ok(())
}

/// The firmware's version, from `firmware/loopbook/src/core/version.h`.
pub fn version(root: &Path) -> Result<(u8, u8, u8), String> {
    let path = root.join("firmware/loopbook/src/core/version.h");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("could not read {}: {e}", path.display()))?;
    let get = |name: &str| -> Result<u8, String> {
        text.lines()
            .find_map(|l| l.strip_prefix(&format!("#define {name} ")))
            .and_then(|v| v.trim().parse().ok())
            .ok_or_else(|| format!("{} has no `#define {name} <number>`", path.display()))
    };
    Ok((get("LOOPBOOK_FW_MAJOR")?, get("LOOPBOOK_FW_MINOR")?, get("LOOPBOOK_FW_PATCH")?))
}

/// Builds the AVR images and puts them in `out/firmware/` for the page's flasher: one HEX per
/// board, named with the version, and `firmware.json`, which lists each with its board (as
/// the firmware's `DeviceHello` names it), its bootloader, its size and its SHA-256, which the
/// page checks before it writes a byte (`docs/flashing.md`).
pub fn ship(root: &Path, out: &Path) -> Result<usize, String> {
    use sha2::{Digest, Sha256};
    build_avr(root)?;
    let (major, minor, patch) = version(root)?;
    let v = format!("{major}.{minor}.{patch}");
    let dir = out.join("firmware");
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let mut images = Vec::new();
    for (name, _, _) in AVR_BOARDS {
        let hex = root.join("firmware/build").join(name).join("loopbook.ino.hex");
        let bytes =
            std::fs::read(&hex).map_err(|e| format!("could not read {}: {e}", hex.display()))?;
        let file = format!("loopbook-{name}-{v}.hex");
        std::fs::write(dir.join(&file), &bytes)
            .map_err(|e| format!("could not write {file}: {e}"))?;
        let sha: String = Sha256::digest(&bytes).iter().map(|b| format!("{b:02x}")).collect();
        let (board, bootloader) = match *name {
            "mega" => ("Mega", "stk500v2"),
            _ => ("Uno", "stk500v1"),
        };
        images.push(format!(
            "{{\"board\":\"{board}\",\"bootloader\":\"{bootloader}\",\"file\":\"{file}\",\"bytes\":{},\"sha256\":\"{sha}\"}}",
            bytes.len()
        ));
    }
    let json = format!("{{\"version\":\"{v}\",\"images\":[{}]}}\n", images.join(","));
    std::fs::write(dir.join("firmware.json"), json)
        .map_err(|e| format!("could not write firmware.json: {e}"))?;
    Ok(images.len())
}

/// Builds `firmware/loopbook/loopbook.ino` for one board with Debian's Arduino AVR core (offline).
/// `-DDECIMAL_DIG=17` works around gcc-avr 5.4 with core 1.8.7 (see docs/platform-notes.md).
fn build_sketch(root: &Path, out: &Path, fqbn: &str) -> Result<(), String> {
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    sh::run_in(
        root,
        "arduino-builder",
        &[
            // Debian's arduino-builder keeps its global platform.txt (the ctags recipe and the
            // compiler paths) in its own folder, which is read as a hardware folder; the tools
            // (avr-gcc, arduino-ctags) are in /usr/bin. Only paths of the Debian packages above.
            "-hardware",
            "/usr/share/arduino-builder",
            "-hardware",
            "/usr/share/arduino/hardware",
            "-tools",
            "/usr/bin",
            "-fqbn",
            fqbn,
            "-prefs=compiler.cpp.extra_flags=-DDECIMAL_DIG=17",
            "-warnings",
            "more",
            "-build-path",
            &path_str(out)?,
            "firmware/loopbook/loopbook.ino",
        ],
    )
}

fn path_str(p: &Path) -> Result<String, String> {
    p.to_str().map(str::to_owned).ok_or_else(|| format!("path is not UTF-8: {}", p.display()))
}
