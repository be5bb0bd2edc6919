//! The `render` tool's contract (issues 2 and 12): every bad input exits
//! with status 2 and every run-time failure with status 1, each with one
//! line on stderr that names the problem, leaving no output file (an
//! existing one byte-identical); good input writes a PPM or PNG and prints
//! the summary and checksum lines; `--help` lists every option and
//! `--version` prints the version.
//!
//! The example binary is built by this test with the test's own profile
//! (`cargo build --example render`, plus `--release` under
//! `cargo test --release`), so that it is never stale and never missing
//! when only this test is run.
#![cfg(feature = "scene-file")]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use embedded_graphics::pixelcolor::{Rgb565, Rgb888};
use embedded_graphics::prelude::*;
use fixray::{Reference, parse_scene};

/// A valid scene, edited by each bad-input case.
const BASE: &str = "\
width = 8
height = 6
ambient = [1.0, 1.0, 1.0]
[[sphere]]
center = [0.0, 0.0, 3.0]
radius = 1.0
ambient = [0.8, 0.2, 0.4]
";

const SPHERE: &str =
    "[[sphere]]\ncenter = [0.0, 0.0, 3.0]\nradius = 1.0\nambient = [0.8, 0.2, 0.4]\n";

/// The render binary, built once per test run with this test's profile.
fn render_binary() -> &'static Path {
    static BINARY: OnceLock<PathBuf> = OnceLock::new();
    BINARY.get_or_init(|| {
        // This test runs from <target>/<profile>/deps/; the example lands
        // in <target>/<profile>/examples/.
        let exe = std::env::current_exe().expect("current_exe");
        let profile_dir = exe
            .parent()
            .and_then(Path::parent)
            .expect("target/<profile>/deps");
        let profile = profile_dir
            .file_name()
            .and_then(|n| n.to_str())
            .expect("profile name");
        let target_dir = profile_dir.parent().expect("target dir");
        // A --target build adds <triple>/ between the target dir and the profile.
        let (target_dir, triple) = match target_dir.file_name().and_then(|n| n.to_str()) {
            Some(t)
                if t.contains('-')
                    && target_dir
                        .parent()
                        .is_some_and(|p| p.join("CACHEDIR.TAG").exists()) =>
            {
                (
                    target_dir.parent().unwrap_or(target_dir),
                    Some(t.to_owned()),
                )
            }
            _ => (target_dir, None),
        };
        let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
        let mut build = Command::new(cargo);
        build
            .args(["build", "--quiet", "--example", "render", "--manifest-path"])
            .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml"))
            .arg("--target-dir")
            .arg(target_dir);
        match profile {
            "debug" => {}
            "release" => {
                build.arg("--release");
            }
            other => {
                build.args(["--profile", other]);
            }
        }
        if let Some(triple) = &triple {
            build.args(["--target", triple]);
        }
        let status = build.status().expect("run cargo build --example render");
        assert!(status.success(), "cargo build --example render failed");
        let binary = profile_dir
            .join("examples")
            .join(format!("render{}", std::env::consts::EXE_SUFFIX));
        assert!(
            binary.exists(),
            "{} missing after the build",
            binary.display()
        );
        binary
    })
}

/// A scratch directory per case, removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Self {
        let dir =
            std::env::temp_dir().join(format!("fixray-render-cli-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Scratch(dir)
    }

    fn write(&self, name: &str, text: &str) -> PathBuf {
        let path = self.0.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    /// The names in the directory, sorted.
    fn listing(&self) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Fails the test unless `output` exited 0, showing its stderr.
fn assert_succeeded(output: &Output) {
    assert!(
        output.status.success(),
        "exit {:?}; stderr {}",
        output.status.code(),
        String::from_utf8_lossy(&output.stderr)
    );
}

fn run(dir: &Path, args: &[&str]) -> Output {
    Command::new(render_binary())
        .args(args)
        .current_dir(dir)
        // A panic would print a backtrace: the one-line check catches it.
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("run render")
}

/// Runs `render` on `scene` (a file's text, or `None` for a missing file)
/// with `extra` arguments, twice: without an output file and with one in
/// place. Each time it must fail with exactly one stderr line that starts
/// with `render: ` and contains every one of `expected`, and leave the
/// directory as it was.
fn refuses(case: &str, scene: Option<&str>, extra: &[&str], expected: &[&str]) {
    fails(2, case, scene, extra, expected);
}

/// As [`refuses`], with exit status `code`.
fn fails(code: i32, case: &str, scene: Option<&str>, extra: &[&str], expected: &[&str]) {
    for existing in [false, true] {
        let dir = Scratch::new(case);
        if let Some(text) = scene {
            dir.write("scene.toml", text);
        }
        let out = if extra.contains(&"--out") {
            None
        } else {
            Some("out.png")
        };
        let previous = b"an earlier render, which a failed run must keep".as_slice();
        if existing {
            // Both possible output names, so a wrong default is caught too.
            dir.write("out.png", std::str::from_utf8(previous).unwrap());
            dir.write("render.png", std::str::from_utf8(previous).unwrap());
        }
        let before = dir.listing();
        let mut args = vec!["scene.toml"];
        if let Some(out) = out {
            args.extend(["--out", out]);
        }
        args.extend(extra);
        let output = run(&dir.0, &args);
        let stderr = String::from_utf8_lossy(&output.stderr);
        let lines: Vec<&str> = stderr.lines().collect();
        assert!(
            !output.status.success(),
            "{case}: exit 0; stderr {stderr:?}"
        );
        assert_eq!(output.status.code(), Some(code), "{case}: {stderr:?}");
        assert_eq!(lines.len(), 1, "{case}: not one stderr line: {stderr:?}");
        let line = lines[0];
        assert!(line.starts_with("render: "), "{case}: {line:?}");
        for needle in expected {
            assert!(
                line.contains(needle),
                "{case}: {line:?} does not contain {needle:?}"
            );
        }
        assert!(!line.contains("panicked"), "{case}: {line:?}");
        assert_eq!(
            dir.listing(),
            before,
            "{case}: the directory changed (existing output: {existing})"
        );
        if existing {
            for name in ["out.png", "render.png"] {
                assert_eq!(
                    std::fs::read(dir.0.join(name)).unwrap(),
                    previous,
                    "{case}: {name} was modified"
                );
            }
        }
    }
}

/// `BASE` with one substring replaced (which must be present).
fn edit(from: &str, to: &str) -> String {
    assert!(BASE.contains(from), "{from:?}");
    BASE.replacen(from, to, 1)
}

#[test]
fn missing_field() {
    refuses(
        "missing",
        Some(&edit("height = 6\n", "")),
        &[],
        &["scene.toml", "missing field `height`"],
    );
    refuses(
        "missing-radius",
        Some(&edit("radius = 1.0\n", "")),
        &[],
        &["sphere[0]", "missing field `radius`"],
    );
}

#[test]
fn misspelt_field() {
    refuses(
        "misspelt",
        Some(&edit("radius", "radus")),
        &[],
        &["line 6, column 1", "unknown field `radus`"],
    );
}

#[test]
fn wrong_type() {
    let text = edit("radius = 1.0", "radius = \"one\"");
    refuses(
        "type",
        Some(&text),
        &[],
        &[
            "line 6",
            "sphere[0].radius",
            "invalid type: string \"one\", expected a number",
        ],
    );
    refuses(
        "type-width",
        Some(&edit("width = 8", "width = true")),
        &[],
        &["width", "invalid type: boolean"],
    );
}

#[test]
fn vector_of_two_numbers() {
    let text = edit("center = [0.0, 0.0, 3.0]", "center = [0.0, 3.0]");
    refuses(
        "vec2",
        Some(&text),
        &[],
        &[
            "sphere[0].center",
            "invalid length 2, expected an array of 3 numbers",
        ],
    );
    let text = edit(
        "ambient = [1.0, 1.0, 1.0]",
        "ambient = [1.0, 1.0, 1.0, 1.0]",
    );
    refuses("vec4", Some(&text), &[], &["ambient", "invalid length 4"]);
}

#[test]
fn nan() {
    refuses(
        "nan",
        Some(&edit("radius = 1.0", "radius = nan")),
        &[],
        &["sphere[0].radius", "NaN or infinity"],
    );
}

#[test]
fn inf() {
    let text = edit("center = [0.0, 0.0, 3.0]", "center = [0.0, -inf, 3.0]");
    refuses(
        "inf",
        Some(&text),
        &[],
        &["sphere[0].center", "NaN or infinity"],
    );
}

#[test]
fn radius_not_positive() {
    let text = edit("radius = 1.0", "radius = -1");
    refuses(
        "radius-neg",
        Some(&text),
        &[],
        &["sphere[0].radius = -1: a radius must be greater than 0"],
    );
    refuses(
        "radius-zero",
        Some(&edit("radius = 1.0", "radius = 0")),
        &[],
        &["sphere[0].radius = 0"],
    );
}

#[test]
fn colour_outside_unit_interval() {
    let text = edit("ambient = [0.8, 0.2, 0.4]", "ambient = [0.8, 1.5, 0.4]");
    refuses(
        "colour",
        Some(&text),
        &[],
        &["sphere[0].ambient", "1.5", "outside [0, 1]"],
    );
    let text = format!("{BASE}background = [0, 0, -0.1]\n").replace(SPHERE, "") + SPHERE;
    refuses("background", Some(&text), &[], &["background", "-0.1"]);
}

#[test]
fn width_zero_and_over_the_limit() {
    refuses(
        "width0",
        Some(&edit("width = 8", "width = 0")),
        &[],
        &["resolution 0x6", "1..=16384"],
    );
    refuses(
        "width-max",
        Some(&edit("width = 8", "width = 16385")),
        &[],
        &["resolution 16385x6"],
    );
    refuses(
        "height-max",
        Some(&edit("height = 6", "height = 16385")),
        &[],
        &["resolution 8x16385"],
    );
}

#[test]
fn sixty_five_spheres() {
    let text = format!("{BASE}{}", SPHERE.repeat(64));
    refuses("spheres", Some(&text), &[], &["too many spheres", "64"]);
}

/// One `[[light]]`, appended to `BASE` by the light cases.
const LIGHT: &str = "[[light]]\nposition = [4.0, -2.0, 0.5]\nintensity = [0.8, 0.8, 0.8]\n";

#[test]
fn bad_lights_and_diffuse() {
    let lit = |light: &str| format!("{BASE}{light}");
    refuses(
        "light-missing",
        Some(&lit("[[light]]\nposition = [0, 0, 0]\n")),
        &[],
        &["line 8, column 1", "light[0]", "missing field `intensity`"],
    );
    refuses(
        "light-misspelt",
        Some(&lit(&LIGHT.replace("intensity", "intensty"))),
        &[],
        &["light[0].intensty", "unknown field `intensty`"],
    );
    refuses(
        "light-vec2",
        Some(&lit(&LIGHT.replace("[4.0, -2.0, 0.5]", "[4.0, 0.5]"))),
        &[],
        &[
            "light[0].position",
            "invalid length 2, expected an array of 3 numbers",
        ],
    );
    refuses(
        "light-nan",
        Some(&lit(&LIGHT.replace("-2.0", "nan"))),
        &[],
        &["light[0].position: NaN or infinity is not allowed"],
    );
    refuses(
        "light-bright",
        Some(&lit(&format!(
            "{LIGHT}{}",
            LIGHT.replace("[0.8, 0.8, 0.8]", "[0.8, 1.5, 0.8]")
        ))),
        &[],
        &["light[1].intensity: component 1.5 is outside [0, 1]"],
    );
    refuses(
        "lights",
        Some(&lit(&LIGHT.repeat(9))),
        &[],
        &["too many lights", "8"],
    );
    refuses(
        "diffuse",
        Some(&edit(
            "ambient = [0.8, 0.2, 0.4]",
            "ambient = [0.8, 0.2, 0.4]\ndiffuse = [0.8, -0.2, 0.4]",
        )),
        &[],
        &["sphere[0].diffuse: component -0.2 is outside [0, 1]"],
    );
    refuses(
        "diffuse-type",
        Some(&edit(
            "ambient = [0.8, 0.2, 0.4]",
            "ambient = [0.8, 0.2, 0.4]\ndiffuse = 1",
        )),
        &[],
        &["sphere[0].diffuse", "expected an array of 3 numbers"],
    );
}

#[test]
fn non_parallelogram() {
    let camera = "[camera]\neye = [0, 0, -1]\nview_plane = [[-1, 1, 0], [1, 1, 0], [1.2, -1, 0], [-1, -1, 0]]\n";
    refuses(
        "skew",
        Some(&format!("{BASE}{camera}").replace(SPHERE, "")),
        &[],
        &["not a parallelogram"],
    );
}

#[test]
fn eye_in_plane() {
    let camera = "[camera]\neye = [3, 0, 0]\nview_plane = [[-1, 1, 0], [1, 1, 0], [1, -1, 0], [-1, -1, 0]]\n";
    refuses(
        "eye",
        Some(&format!("{BASE}{camera}").replace(SPHERE, "")),
        &[],
        &["camera.eye lies in the plane"],
    );
}

#[test]
fn unknown_format() {
    refuses(
        "format",
        Some(BASE),
        &["--format", "i9f9"],
        &["'i9f9'", "unknown format"],
    );
    refuses(
        "format-case",
        Some(BASE),
        &["--format", "I16F16"],
        &["unknown format"],
    );
}

#[test]
fn value_not_fitting_the_format() {
    let far = edit("center = [0.0, 0.0, 3.0]", "center = [0.0, 0.0, 40000.0]");
    refuses(
        "fit",
        Some(&far),
        &["--format", "i16f16"],
        &[
            "sphere[0].center",
            "40000",
            "i16f16",
            "smallest format that accepts this scene is i17f15",
        ],
    );
    // auto takes a format that holds it, and renders it.
    let dir = Scratch::new("fit-auto");
    dir.write("scene.toml", &far);
    let output = run(&dir.0, &["scene.toml", "--out", "far.ppm"]);
    assert_succeeded(&output);
    assert!(dir.0.join("far.ppm").exists());
}

#[test]
fn missing_file() {
    refuses(
        "nofile",
        None,
        &[],
        &["scene.toml", "cannot read the scene file"],
    );
}

#[test]
fn toml_syntax_error() {
    let text = edit("radius = 1.0", "radius = = 1.0");
    refuses(
        "syntax",
        Some(&text),
        &[],
        &["scene.toml", "line 6, column 10", "TOML syntax error"],
    );
    refuses(
        "syntax-eof",
        Some(&edit("ambient = [1.0, 1.0, 1.0]", "ambient = [1.0, 1.0")),
        &[],
        &["line 4, column 1", "missing comma"],
    );
}

#[test]
fn command_line_misuse() {
    refuses(
        "option",
        Some(BASE),
        &["--colour"],
        &["unexpected argument '--colour'", "--help"],
    );
    refuses(
        "no-value",
        Some(BASE),
        &["--format"],
        &["a value is required for '--format"],
    );
    refuses(
        "no-out",
        Some(BASE),
        &["--out"],
        &["a value is required for '--out"],
    );
    refuses(
        "bad-out",
        Some(BASE),
        &["--out", "x.jpg"],
        &["x.jpg", ".png or .ppm"],
    );
    refuses(
        "twice",
        Some(BASE),
        &["--format", "f32", "--format", "f64"],
        &["'--format <FORMAT>' cannot be used multiple times"],
    );
    refuses("flag-value", Some(BASE), &["--compare=yes"], &["--compare"]);
    refuses(
        "extra",
        Some(BASE),
        &["other.toml"],
        &["unexpected argument 'other.toml'"],
    );
    // No arguments at all.
    let dir = Scratch::new("no-args");
    let output = run(&dir.0, &[]);
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(stderr.lines().count(), 1, "{stderr:?}");
    assert!(
        stderr.starts_with(
            "render: the following required arguments were not provided: <SCENE.toml>"
        ),
        "{stderr:?}"
    );
    assert!(dir.listing().is_empty());
}

#[test]
fn size_overrides_the_resolution() {
    let dir = Scratch::new("size");
    dir.write("scene.toml", BASE);
    let output = run(&dir.0, &["scene.toml", "--size", "5x3", "--out", "a.ppm"]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert_succeeded(&output);
    assert!(stdout.contains(" 5x3 rendered"), "{stdout:?}");
    let (w, h, _) = read_ppm(&std::fs::read(dir.0.join("a.ppm")).unwrap());
    assert_eq!((w, h), (5, 3));
    // The same image as a scene file of that size.
    dir.write(
        "five.toml",
        &edit("width = 8\nheight = 6", "width = 5\nheight = 3"),
    );
    let output = run(&dir.0, &["five.toml", "--out", "b.ppm"]);
    assert_succeeded(&output);
    assert_eq!(
        std::fs::read(dir.0.join("a.ppm")).unwrap(),
        std::fs::read(dir.0.join("b.ppm")).unwrap()
    );
    refuses(
        "size-zero",
        Some(BASE),
        &["--size", "0x3"],
        &["--size 0x3", "1..=16384"],
    );
    refuses(
        "size-over",
        Some(BASE),
        &["--size", "16385x1"],
        &["--size 16385x1", "1..=16384"],
    );
    refuses(
        "size-form",
        Some(BASE),
        &["--size", "5"],
        &["'5'", "WIDTHxHEIGHT"],
    );
    refuses("size-number", Some(BASE), &["--size", "5xq"], &["\"q\""]);
    refuses(
        "shading",
        Some(BASE),
        &["--shading", "i16f16"],
        &["--shading", "f32, f64 or same"],
    );
}

#[test]
fn help_lists_every_option() {
    let dir = Scratch::new("help");
    for flag in ["--help", "-h"] {
        let output = run(&dir.0, &[flag]);
        assert_eq!(output.status.code(), Some(0), "{output:?}");
        assert!(output.stderr.is_empty(), "{output:?}");
        let help = String::from_utf8_lossy(&output.stdout);
        for option in [
            "<SCENE.toml>",
            "--format <FORMAT>",
            "--shading <f32|f64|same>",
            "--out <FILE>",
            "--size <WxH>",
            "--compare",
            "--explain",
            "--checksum",
            "--help",
            "--version",
        ] {
            // A line of its own, with a description after the name.
            let line = help
                .lines()
                .find(|line| {
                    line.trim_start().starts_with(option) || line.contains(&format!(", {option}"))
                })
                .unwrap_or_else(|| panic!("{flag}: no line for {option} in {help}"));
            assert!(
                line.trim().len() > option.len() + 8,
                "{flag}: {option} has no description: {line:?}"
            );
        }
    }
    assert!(dir.listing().is_empty());
}

#[test]
fn version_prints_the_version() {
    let dir = Scratch::new("version");
    for flag in ["--version", "-V"] {
        let output = run(&dir.0, &[flag]);
        assert_eq!(output.status.code(), Some(0), "{output:?}");
        assert_eq!(
            String::from_utf8_lossy(&output.stdout),
            format!("render {}\n", env!("CARGO_PKG_VERSION"))
        );
    }
}

#[test]
fn run_time_failures_exit_1() {
    // The inputs are fine, but the image cannot be written: a missing
    // directory. Existing outputs stay as they were.
    fails(
        1,
        "no-dir",
        Some(BASE),
        &["--out", "missing/out.png"],
        &["missing/out.png", "cannot write the image"],
    );
    // The output name is taken by a directory: the complete image cannot
    // be renamed over it, and the temporary file is removed again.
    let dir = Scratch::new("taken");
    dir.write("scene.toml", BASE);
    std::fs::create_dir(dir.0.join("taken.png")).unwrap();
    dir.write("taken.png/keep", "kept");
    let before = dir.listing();
    let output = run(&dir.0, &["scene.toml", "--out", "taken.png"]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr:?}");
    assert_eq!(stderr.lines().count(), 1, "{stderr:?}");
    assert!(
        stderr.starts_with("render: taken.png: cannot write the image"),
        "{stderr:?}"
    );
    assert_eq!(dir.listing(), before);
    assert_eq!(
        std::fs::read_to_string(dir.0.join("taken.png/keep")).unwrap(),
        "kept"
    );
}

/// Arguments that are not UTF-8 are refused or used as paths, never a panic.
#[cfg(unix)]
#[test]
fn non_utf8_arguments() {
    use std::ffi::OsStr;
    use std::os::unix::ffi::OsStrExt;
    let dir = Scratch::new("non-utf8");
    dir.write("scene.toml", BASE);
    for args in [
        vec![OsStr::from_bytes(b"\xff.toml")],
        vec![
            OsStr::new("scene.toml"),
            OsStr::new("--format"),
            OsStr::from_bytes(b"\xff"),
        ],
        vec![OsStr::new("scene.toml"), OsStr::from_bytes(b"--\xff")],
    ] {
        let output = Command::new(render_binary())
            .args(&args)
            .current_dir(&dir.0)
            .env("RUST_BACKTRACE", "1")
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr:?}");
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr:?}");
        assert!(stderr.starts_with("render: "), "{stderr:?}");
        assert!(!stderr.contains("panicked"), "{stderr:?}");
    }
    // A non-UTF-8 output name is a valid path.
    let out = OsStr::from_bytes(b"\xff.ppm");
    let output = Command::new(render_binary())
        .args([OsStr::new("scene.toml"), OsStr::new("--out"), out])
        .current_dir(&dir.0)
        .output()
        .unwrap();
    assert_succeeded(&output);
    assert!(dir.0.join(out).exists());
}

/// The pixels of a binary P6 file with maxval 255.
fn read_ppm(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    let text = String::from_utf8_lossy(&bytes[..bytes.len().min(64)]).into_owned();
    let mut fields = text.split_ascii_whitespace();
    assert_eq!(fields.next(), Some("P6"));
    let width: u32 = fields.next().unwrap().parse().unwrap();
    let height: u32 = fields.next().unwrap().parse().unwrap();
    assert_eq!(fields.next(), Some("255"));
    let header = format!("P6\n{width} {height}\n255\n");
    assert!(bytes.starts_with(header.as_bytes()), "header {text:?}");
    let data = bytes[header.len()..].to_vec();
    assert_eq!(data.len(), 3 * (width * height) as usize);
    (width, height, data)
}

fn read_png(path: &Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut data = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut data).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    data.truncate(info.buffer_size());
    (info.width, info.height, data)
}

/// FNV-1a over the Rgb565 raw values, little-endian, as the contract says.
fn fnv1a_rgb565(rgb: &[u8]) -> u32 {
    let mut hash: u32 = 0x811c_9dc5;
    for p in rgb.chunks_exact(3) {
        for byte in Rgb565::from(Rgb888::new(p[0], p[1], p[2]))
            .into_storage()
            .to_le_bytes()
        {
            hash = (hash ^ u32::from(byte)).wrapping_mul(0x0100_0193);
        }
    }
    hash
}

fn scene_path(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

#[test]
fn writes_ppm_and_png_of_the_same_image() {
    let dir = Scratch::new("ok");
    let scene = scene_path("bench.toml");
    let ppm = run(
        &dir.0,
        &[
            &scene,
            "--format",
            "f64",
            "--out",
            "bench.ppm",
            "--checksum",
        ],
    );
    assert_succeeded(&ppm);
    assert!(ppm.stderr.is_empty());
    let png = run(&dir.0, &[&scene, "--format", "f64", "--out", "bench.png"]);
    assert_succeeded(&png);
    assert_eq!(
        dir.listing(),
        ["bench.png", "bench.ppm"],
        "no temporary file is left"
    );

    let (w, h, from_ppm) = read_ppm(&std::fs::read(dir.0.join("bench.ppm")).unwrap());
    assert_eq!((w, h), (128, 128));
    assert_eq!(read_png(&dir.0.join("bench.png")), (w, h, from_ppm.clone()));
    // In f64 the render is the reference's image.
    let text = std::fs::read_to_string(&scene).unwrap();
    let parsed = parse_scene(&text).unwrap();
    let reference = Reference::new(&parsed);
    for (i, p) in from_ppm.chunks_exact(3).enumerate() {
        let (row, col) = (i as u32 / w, i as u32 % w);
        let c = reference.color(row, col);
        assert_eq!(p, [c.r(), c.g(), c.b()], "pixel ({row}, {col})");
    }

    let stdout = String::from_utf8(ppm.stdout).unwrap();
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 2, "{stdout}");
    assert!(
        lines[0].starts_with("f64 128x128 rendered in "),
        "{}",
        lines[0]
    );
    // Without --compare the run neither traces nor mentions the reference.
    assert!(lines[0].ends_with(" ms to bench.ppm"), "{}", lines[0]);
    assert_eq!(
        lines[1],
        format!("checksum=0x{:08x} pixels=16384", fnv1a_rgb565(&from_ppm))
    );
}

#[test]
fn checksum_line_matches_the_written_image() {
    let dir = Scratch::new("checksum");
    for format in ["i16f16", "i32f32", "f32", "auto"] {
        let out = format!("{format}.ppm");
        let output = run(
            &dir.0,
            &[
                &scene_path("bench.toml"),
                "--format",
                format,
                "--out",
                &out,
                "--checksum",
            ],
        );
        assert_succeeded(&output);
        let stdout = String::from_utf8(output.stdout).unwrap();
        let last = stdout.lines().last().unwrap();
        let (_, _, rgb) = read_ppm(&std::fs::read(dir.0.join(&out)).unwrap());
        assert_eq!(
            last,
            format!("checksum=0x{:08x} pixels=16384", fnv1a_rgb565(&rgb)),
            "{format}"
        );
        // The shape other scripts parse: ten characters of hex, lowercase.
        let hex = last
            .strip_prefix("checksum=0x")
            .unwrap()
            .split(' ')
            .next()
            .unwrap();
        assert!(
            hex.len() == 8
                && hex
                    .bytes()
                    .all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b)),
            "{last}"
        );
    }
}

#[test]
fn default_output_is_render_png_and_overwrites() {
    let dir = Scratch::new("default");
    dir.write("render.png", "stale");
    let output = run(&dir.0, &[&scene_path("tiny.toml")]);
    assert_succeeded(&output);
    assert_eq!(dir.listing(), ["render.png"]);
    let (w, h, rgb) = read_png(&dir.0.join("render.png"));
    assert_eq!((w, h, rgb.len()), (1, 1, 3));
    // tiny.toml's one ray shows the front sphere, ρa = (1, 0.5, 0).
    assert_eq!(rgb, [255, 128, 0]);
}

#[test]
fn compare_and_explain_report() {
    let dir = Scratch::new("report");
    let output = run(
        &dir.0,
        &[
            &scene_path("demo.toml"),
            "--out",
            "a.png",
            "--compare",
            "--explain",
        ],
    );
    assert_succeeded(&output);
    let stdout = String::from_utf8(output.stdout).unwrap();
    assert!(stdout.starts_with("format auto -> "), "{stdout}");
    // Every cheaper candidate has a verdict: i0f16 is the very first.
    assert!(
        stdout.contains("  i0f16: refused: camera.eye: -1 does not fit"),
        "{stdout}"
    );
    assert!(stdout.contains("pixels show another sphere"), "{stdout}");
    for metric in [
        "wrong sphere, interior      0",
        "wrong sphere, silhouette",
        "largest channel error",
        "PSNR",
    ] {
        assert!(stdout.contains(metric), "{metric}: {stdout}");
    }
    let explicit = run(
        &dir.0,
        &[
            &scene_path("demo.toml"),
            "--out",
            "b.png",
            "--format",
            "i8f8",
            "--explain",
        ],
    );
    let stdout = String::from_utf8(explicit.stdout).unwrap();
    assert!(
        stdout.starts_with("format i8f8 (explicit, exact span path): silhouette error bound "),
        "{stdout}"
    );
    // A per-pixel render says why the span path does not apply.
    let float = run(
        &dir.0,
        &[
            &scene_path("demo.toml"),
            "--out",
            "c.png",
            "--format",
            "f32",
            "--explain",
        ],
    );
    let stdout = String::from_utf8(float.stdout).unwrap();
    assert!(
        stdout.starts_with(
            "format f32 (explicit, per-pixel path, as the format is not fixed point of at most 32 bits): "
        ),
        "{stdout}"
    );
}

#[test]
fn lit_bench_shows_the_shadow_of_sphere_2_on_sphere_0() {
    let dir = Scratch::new("lit");
    let scene = scene_path("lit-bench.toml");
    let output = run(
        &dir.0,
        &[
            &scene,
            "--format",
            "f64",
            "--out",
            "lit.ppm",
            "--checksum",
            "--explain",
        ],
    );
    assert_succeeded(&output);
    let stdout = String::from_utf8(output.stdout).unwrap();
    assert!(stdout.contains("f64 128x128 rendered in "), "{stdout}");
    let (w, h, rgb) = read_ppm(&std::fs::read(dir.0.join("lit.ppm")).unwrap());
    assert_eq!((w, h), (128, 128));
    assert!(
        stdout.ends_with(&format!(
            "checksum=0x{:08x} pixels=16384\n",
            fnv1a_rgb565(&rgb)
        )),
        "{stdout}"
    );
    let parsed = parse_scene(&std::fs::read_to_string(&scene).unwrap()).unwrap();
    assert!(parsed.is_lit());
    let reference = Reference::new(&parsed);
    let pixel = |row: u32, col: u32| {
        let at = 3 * (row * w + col) as usize;
        Rgb888::new(rgb[at], rgb[at + 1], rgb[at + 2])
    };
    // Both on sphere 0 and facing light 0; sphere 2 hides it from the first.
    let (shadowed, lit) = ((72, 74), (72, 70));
    for (row, col) in [shadowed, lit] {
        assert_eq!(reference.trace(row, col), Some(0), "({row}, {col})");
        assert_eq!(pixel(row, col), reference.color(row, col), "({row}, {col})");
    }
    let light_0 = |(row, col)| reference.lighting(row, col).map(|(mask, _)| mask & 1);
    assert_eq!(light_0(shadowed), Some(0), "light 0 is hidden");
    assert_eq!(light_0(lit), Some(1), "light 0 is visible");
    // The shadow is plain to see: light 0 adds over 100 levels of red.
    let (dark, bright) = (pixel(shadowed.0, shadowed.1), pixel(lit.0, lit.1));
    assert!(bright.r() > dark.r() + 100, "{dark:?} against {bright:?}");
    // Turned away from light 1 as well, it keeps the ambient term alone.
    assert_eq!(dark, reference.color_of(Some(0)));
}

/// `auto` on a lit scene shades in f64, behind the span path of the
/// format it picks for that; `--shading same` shades in the format itself,
/// `--shading f32` in f32, and each says so and draws its own frame.
#[test]
fn auto_shades_a_lit_scene_in_f64_and_says_so() {
    let dir = Scratch::new("shading");
    let scene = scene_path("lit-bench.toml");
    let render = |extra: &[&str]| {
        let mut args = vec![
            scene.as_str(),
            "--out",
            "lit.ppm",
            "--checksum",
            "--explain",
        ];
        args.extend_from_slice(extra);
        let output = run(&dir.0, &args);
        assert_succeeded(&output);
        String::from_utf8(output.stdout).unwrap()
    };
    let checksum = |stdout: &str| stdout.lines().last().unwrap().to_owned();
    let auto = render(&[]);
    assert!(
        auto.starts_with("format auto -> i5f27 shaded in f64: the cheapest format whose "),
        "{auto}"
    );
    assert!(
        auto.contains("i5f27 shaded in f64 128x128 rendered in "),
        "{auto}"
    );
    let same = render(&["--shading", "same"]);
    assert!(same.starts_with("format auto -> i5f27: "), "{same}");
    assert!(same.contains("\ni5f27 128x128 rendered in "), "{same}");
    let explicit = render(&["--format", "i5f27"]);
    assert_eq!(checksum(&explicit), checksum(&same));
    let f32_shaded = render(&["--format", "i5f27", "--shading", "f32"]);
    assert!(
        f32_shaded.starts_with("format i5f27 shaded in f32 (explicit, exact span path): "),
        "{f32_shaded}"
    );
    // An unlit scene has nothing to shade: the summary names no shading.
    let unlit = run(
        &dir.0,
        &[
            &scene_path("bench.toml"),
            "--out",
            "bench.ppm",
            "--shading",
            "f32",
        ],
    );
    assert_succeeded(&unlit);
    let unlit = String::from_utf8(unlit.stdout).unwrap();
    assert!(!unlit.contains("shaded"), "{unlit}");
}
