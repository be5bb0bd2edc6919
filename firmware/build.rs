//! Build script: puts the machine's `memory.x` on the linker path and turns
//! `scenes/bench.toml` (with the feature `lit`, `scenes/lit-bench.toml`)
//! into Rust constants plus the number type `Num` selected by a cargo
//! feature (`auto`: the format `fixray::auto_format` picks for the scene).

use std::env;
use std::fmt::Write as _;
use std::fs;
use std::path::PathBuf;

use fixray::{Analysis, Format, RenderPath, Scene, auto_format, auto_format_shaded_with};

/// Sphere capacity of the firmware's scene: the RAM budget is stated for
/// eight spheres.
const CAPACITY: usize = 8;

/// The features that name a format, and the format each names.
const FORMAT_FEATURES: [(&str, &str); 6] = [
    ("F32", "f32"),
    ("F64", "f64"),
    ("I8F8", "i8f8"),
    ("I16F16", "i16f16"),
    ("I12F20", "i12f20"),
    ("I32F32", "i32f32"),
];

fn main() -> Result<(), String> {
    let out = PathBuf::from(env::var("OUT_DIR").map_err(|e| e.to_string())?);
    let target = env::var("TARGET").map_err(|e| e.to_string())?;
    let manifest = PathBuf::from(env::var("CARGO_MANIFEST_DIR").map_err(|e| e.to_string())?);

    // The QEMU machine each target runs on, its memory map and its core
    // clock (SysTick's processor clock source, in Hz).
    let (memory, machine, clock_hz) = if target.starts_with("thumbv6m") {
        ("memory-microbit.x", "microbit", 16_000_000u32)
    } else if target.starts_with("thumbv7m-") {
        lm3s6965_machine()
    } else {
        ("memory-mps2-an386.x", "mps2-an386", 25_000_000u32)
    };
    fs::copy(manifest.join(memory), out.join("memory.x")).map_err(|e| format!("{memory}: {e}"))?;
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed={memory}");

    // The lit bench of issue 13 with `lit`; its lights are compiled in and
    // `LIGHTS` is their number, so an unlit build keeps a scene type with
    // room for none (`Scene<Num, CAPACITY>`) and none of the shading code.
    let lit = env::var_os("CARGO_FEATURE_LIT").is_some();
    let scene_file = if lit {
        "scenes/lit-bench.toml"
    } else {
        "scenes/bench.toml"
    };
    let scene_path = manifest.join("..").join(scene_file);
    println!("cargo:rerun-if-changed={}", scene_path.display());
    let scene = fixray::load_scene(&scene_path).map_err(|e| e.to_string())?;
    if scene.spheres().len() > CAPACITY {
        return Err(format!(
            "{}: {} spheres, the firmware holds {CAPACITY}",
            scene_path.display(),
            scene.spheres().len()
        ));
    }
    let lights = if lit { scene.lights().len() } else { 0 };
    if lit && !scene.is_lit() {
        return Err(format!("{scene_file}: the lit bench lights nothing"));
    }
    // `cfg(baseline)`: a baseline draws instead of the renderer.
    println!("cargo::rustc-check-cfg=cfg(baseline)");
    let baseline = baseline_name();
    if let Some(name) = baseline {
        println!("cargo::rustc-cfg=baseline");
        // The ambient-only loops would draw a lit scene unlit, the lit ones
        // an unlit scene with nothing to shade: neither is a fair anchor.
        if lit != name.starts_with("lit_") {
            return Err(format!(
                "{name} draws {}: enable `lit` only with lit_f32 or lit_f64",
                if lit {
                    "the unlit bench"
                } else {
                    "the lit bench"
                }
            ));
        }
    }

    let (format, shading) = selected_format(&scene, &target)?;
    let analysis = build_analysis(&scene, format, shading)?;
    // `cfg(shaded)`: lit pixels are shaded in another format than `Num`
    // (`Renderer::try_spans_shaded`); without it the renderer is the
    // format's own (`Renderer::try_spans`), which converts no scene copy
    // for its lights.
    println!("cargo::rustc-check-cfg=cfg(shaded)");
    if shading != format {
        println!("cargo::rustc-cfg=shaded");
    }
    check_build_path(&analysis, scene_file)?;
    let mut code = String::new();
    let w = |code: &mut String, s: String| code.push_str(&s);
    w(
        &mut code,
        format!(
            "/// The render's number format.\npub type Num = {};\n",
            rust_type(format)?
        ),
    );
    w(
        &mut code,
        format!(
            "/// The name of [`Num`]'s format, or of the baseline drawn instead.\npub const FORMAT_NAME: &str = \"{}\";\n",
            baseline.unwrap_or(&format.to_string())
        ),
    );
    w(
        &mut code,
        format!(
            "/// The format lit pixels are shaded in: [`Num`], or `f32` on a core with a\n\
             /// single-precision FPU where `auto` finds its colour bound under one level.\n\
             pub type Shade = {};\n\
             /// The name of [`Shade`]'s format, or `none` for a baseline (its own\n\
             /// arithmetic shades).\npub const SHADING_NAME: &str = \"{}\";\n",
            rust_type(shading)?,
            if baseline.is_some() {
                "none".to_string()
            } else {
                shading.to_string()
            }
        ),
    );
    w(
        &mut code,
        format!("/// The QEMU machine of this target.\npub const MACHINE: &str = \"{machine}\";\n"),
    );
    w(
        &mut code,
        format!(
            "/// SysTick's processor clock on that machine, in Hz.\npub const CORE_CLOCK_HZ: u32 = {clock_hz};\n"
        ),
    );
    w(
        &mut code,
        format!("/// Sphere capacity of the scene.\npub const CAPACITY: usize = {CAPACITY};\n"),
    );
    w(
        &mut code,
        format!(
            "/// Light capacity of the scene: the lit bench's lights, 0 unlit.\npub const LIGHTS: usize = {lights};\n\
             /// The scene file compiled in.\npub const SCENE_FILE: &str = \"{scene_file}\";\n"
        ),
    );
    bounds_constant(&mut code, &analysis, baseline.is_none());
    scene_constant(&mut code, "BENCH", scene_file, &scene);
    animation_constant(&mut code, &scene);
    fs::write(out.join("bench_scene.rs"), code).map_err(|e| e.to_string())?;
    write_oled_scene(&manifest, &out)
}

/// The analysis the firmware would make of the bench scene at run time,
/// made here instead (its scene and format are fixed at build time). It is
/// the library's analysis of the scene file in `format`, the one that
/// `auto_format` checks each candidate with and `Prepared::new` (the host
/// tools') reports: the rounding of the file's inputs into `format` is part
/// of its bounds, and its refusal is `Scene::to_format`'s, which the
/// firmware's conversion would meet. A refusal is the build's error.
///
/// Not a `FormatVisitor`: the build script is compiled anew for every set
/// of the firmware's features, and a visitor would instantiate the
/// analysis in all 117 formats each time (25 s of the script's 26 s).
fn build_analysis<const N: usize, const L: usize>(
    scene: &Scene<f64, N, L>,
    format: Format,
    shading: Format,
) -> Result<Analysis, String> {
    let analysis = Analysis::shaded(scene, format, shading);
    match analysis.refusal {
        Some(refusal) => Err(format!("the analysis refuses {format}: {refusal}")),
        None => Ok(analysis),
    }
}

/// Without the feature `per-pixel` the firmware links only the span path
/// (`Renderer::try_spans`): the build fails, naming the reason, if that
/// path refuses the scene in the format, rather than the firmware at run
/// time.
fn check_build_path(analysis: &Analysis, scene_file: &str) -> Result<(), String> {
    let per_pixel = env::var_os("CARGO_FEATURE_PER_PIXEL").is_some();
    match analysis.path {
        RenderPath::PerPixel { reason } if !per_pixel => Err(format!(
            "the span path refuses {scene_file} in {} ({reason}): enable the feature `per-pixel`",
            analysis.format
        )),
        _ => Ok(()),
    }
}

/// Appends `BUILD_BOUNDS`: the build's analysis' silhouette and colour
/// bounds in millionths (`as` saturates: an unbounded one prints as
/// `u64::MAX`), or `None` in a baseline build (`guaranteed` false): a
/// baseline draws in its own arithmetic, which no analysis bounds, so it
/// must not print the bounds of the format the script analysed.
fn bounds_constant(code: &mut String, analysis: &Analysis, guaranteed: bool) {
    let bounds = if guaranteed {
        format!(
            "Some([{}, {}])",
            (analysis.silhouette_bound * 1e6) as u64,
            (analysis.color_bound * 1e6) as u64
        )
    } else {
        "None".into()
    };
    let _ = writeln!(
        code,
        "/// The bench scene's bounds in [`Num`]'s format, analysed by build.rs, in millionths:\n\
         /// silhouette (pixels) and colour (channel levels of lit pixels); `None` in a baseline build.\n\
         pub const BUILD_BOUNDS: Option<[u64; 2]> = {bounds};"
    );
}

/// The baseline feature enabled, if any.
fn baseline_name() -> Option<&'static str> {
    [
        "textbook_f32",
        "textbook_f64",
        "textbook_q16",
        "lit_f32",
        "lit_f64",
    ]
    .into_iter()
    .find(|name| env::var_os(format!("CARGO_FEATURE_{}", name.to_uppercase())).is_some())
}

/// The format named by the enabled feature, and the format lit pixels
/// are shaded in: the format itself, but for `auto` on a core with a
/// single-precision FPU (`thumbv7em-none-eabihf`), where hard-float `f32`
/// shading costs a fraction of fixed point's, and `auto` asks the analysis
/// for the cheapest format whose colours shaded in `f32` are correct, if
/// there is one. Otherwise `auto` asks it for the cheapest format correct
/// in its own arithmetic (for a lit scene, its colour bound too).
fn selected_format<const N: usize, const L: usize>(
    scene: &Scene<f64, N, L>,
    target: &str,
) -> Result<(Format, Format), String> {
    let enabled = |name: &str| env::var_os(format!("CARGO_FEATURE_{name}")).is_some();
    let mut chosen: Vec<(Format, Format)> = Vec::new();
    for (feature, name) in FORMAT_FEATURES {
        if enabled(feature) {
            let format = name.parse().map_err(|e| format!("{name}: {e}"))?;
            chosen.push((format, format));
        }
    }
    if enabled("AUTO") {
        let fpu = target.ends_with("eabihf");
        // `auto_format_shaded_with` falls back to f64 when no candidate is
        // correct: then the format's own shading is the choice.
        let f32_shaded = (fpu && scene.is_lit())
            .then(|| auto_format_shaded_with(scene, Some(Format::F32), |_| ()))
            .filter(|&format| Analysis::shaded(scene, format, Format::F32).correct());
        chosen.push(match f32_shaded {
            Some(format) => (format, Format::F32),
            None => {
                let format = auto_format(scene);
                (format, format)
            }
        });
    }
    match chosen.as_slice() {
        [] => {
            let format = Format::of::<fixray::fixed::types::I16F16>();
            Ok((format, format))
        }
        [one] => Ok(*one),
        _ => Err(format!("enable one format feature, not {}", chosen.len())),
    }
}

/// The Rust type that implements `format` (every `Format` names one).
fn rust_type(format: Format) -> Result<String, String> {
    Ok(match format.frac_bits() {
        None if format == Format::F32 => "f32".into(),
        None => "f64".into(),
        Some(frac) => format!(
            "fixray::fixed::FixedI{}<fixray::fixed::types::extra::U{frac}>",
            format.bits()
        ),
    })
}

/// The oled firmware's machine (issue 14): QEMU's LM3S6965EVB, its memory
/// map, and its core clock. QEMU's Stellaris system control derives the
/// clock from RCC's reset value: SYSDIV = 15, so 200 MHz / 16 = 12.5 MHz
/// (80 ns per tick; `oled-ci.sh` checks it against a calibration loop).
fn lm3s6965_machine() -> (&'static str, &'static str, u32) {
    ("memory-lm3s6965.x", "lm3s6965evb", 12_500_000)
}

/// Writes `oled_scene.rs`: `scenes/oled.toml` as [`SceneData`] constants
/// (`OLED`), and `OledNum`, the format `fixray::auto_format` picks for it,
/// whatever format feature the bench build enables.
fn write_oled_scene(manifest: &std::path::Path, out: &std::path::Path) -> Result<(), String> {
    let path = manifest.join("..").join("scenes").join("oled.toml");
    println!("cargo:rerun-if-changed={}", path.display());
    let scene = fixray::load_scene(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    if scene.spheres().len() > CAPACITY {
        return Err(format!("{}: more than {CAPACITY} spheres", path.display()));
    }
    let format = auto_format(&scene);
    let mut code = format!(
        "/// The format `auto_format` picks for scenes/oled.toml.\npub type OledNum = {};\n\
         /// The name of [`OledNum`]'s format.\npub const OLED_FORMAT_NAME: &str = \"{format}\";\n",
        rust_type(format)?,
    );
    scene_constant(&mut code, "OLED", "scenes/oled.toml", &scene);
    fs::write(out.join("oled_scene.rs"), code).map_err(|e| e.to_string())
}

/// Appends `pub const NAME: SceneData = …` for `scene`, read from `file`,
/// with its f64 values printed exactly (`{:?}` round-trips).
fn scene_constant<const N: usize, const L: usize>(
    code: &mut String,
    name: &str,
    file: &str,
    scene: &Scene<f64, N, L>,
) {
    let value = scene_value(scene, |_| [0.0; 3]);
    let _ = writeln!(
        code,
        "/// The scene of {file} (f64 values printed exactly).\npub const {name}: SceneData = {value};"
    );
}

/// Steps of the animated bench: one frame each.
const ANIMATION_STEPS: usize = 8;
/// How far each sphere of the animated bench moves from its place: a
/// circle of this radius, so 0.15 units a step, about 2.4 pixels at the
/// near spheres' depth (and under one at the far one's).
const ANIMATION_RADIUS: f64 = 0.2;

/// Appends `BENCH_ANIMATION`: the bench scene with every sphere moved on a
/// circle around its place in the x-y plane, one step per frame, each
/// sphere a step out of phase with the last.
fn animation_constant<const N: usize, const L: usize>(code: &mut String, scene: &Scene<f64, N, L>) {
    let steps: Vec<String> = (0..ANIMATION_STEPS)
        .map(|step| {
            scene_value(scene, |sphere| {
                let angle =
                    core::f64::consts::TAU * (step + sphere) as f64 / ANIMATION_STEPS as f64;
                [
                    ANIMATION_RADIUS * angle.cos(),
                    ANIMATION_RADIUS * angle.sin(),
                    0.0,
                ]
            })
        })
        .collect();
    let _ = writeln!(
        code,
        "/// The number of frames of [`BENCH_ANIMATION`].\npub const ANIMATION_STEPS: usize = {ANIMATION_STEPS};\n\
         /// The bench scene with its spheres moving on small circles, a frame per step.\n\
         pub const BENCH_ANIMATION: [SceneData; {ANIMATION_STEPS}] = [{}];",
        steps.join(", ")
    );
}

/// `scene` as a `SceneData` expression, sphere `k` moved by `offset(k)`
/// (the lights stay).
fn scene_value<const N: usize, const L: usize>(
    scene: &Scene<f64, N, L>,
    offset: impl Fn(usize) -> [f64; 3],
) -> String {
    let camera = scene.camera();
    let v = |p: fixray::Vec3<f64>| format!("[{:?}, {:?}, {:?}]", p.x, p.y, p.z);
    let c = |p: [f64; 3]| format!("[{:?}, {:?}, {:?}]", p[0], p[1], p[2]);
    let mut value = format!(
        "SceneData {{\n    width: {},\n    height: {},\n    eye: {},\n    view_plane: [{}],\n    ambient: {},\n    background: {},\n    spheres: &[\n",
        camera.width(),
        camera.height(),
        v(camera.eye()),
        camera.view_plane().map(v).join(", "),
        c(scene.ambient()),
        c(scene.background()),
    );
    for (k, s) in scene.spheres().iter().enumerate() {
        let q = s.center();
        let d = offset(k);
        let _ = writeln!(
            value,
            "        SphereData {{ center: {}, radius: {:?}, ambient: {}, diffuse: {} }},",
            c([q.x + d[0], q.y + d[1], q.z + d[2]]),
            s.radius(),
            c(s.ambient()),
            c(s.diffuse())
        );
    }
    value.push_str("    ],\n    lights: &[\n");
    for light in scene.lights() {
        let _ = writeln!(
            value,
            "        LightData {{ position: {}, intensity: {} }},",
            v(light.position()),
            c(light.intensity())
        );
    }
    value.push_str("    ],\n}");
    value
}
