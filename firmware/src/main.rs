//! The bench firmware: renders scenes/bench.toml (with the feature `lit`,
//! the lit bench scenes/lit-bench.toml) once, in the format chosen by a
//! cargo feature, into a target that hashes every pixel, and reports over
//! semihosting:
//!
//! ```text
//! checksum=0xXXXXXXXX pixels=N
//! instructions=N per_pixel=X.Y setup=N
//! stack=N
//! format=F shading=F machine=M scene=FILE silhouette_bound=X color_bound=X
//! calibration_expected=N calibration_measured=N
//! ```
//!
//! The bounds are the build's analysis (pixels and channel levels),
//! truncated to six decimals, and `none` in a baseline build, which makes
//! no guarantee.
//!
//! It exits 0 through semihosting; an error or a panic exits non-zero.
//! With the feature `frame-only` it does only the setup, the frame and the
//! checksum line, so that a counter run over the whole program (QEMU's TCG
//! plugin in `ci.sh`) measures what a user's frame costs.
#![no_std]
#![no_main]
// A frame-only baseline build draws without fixray's setup, which it then
// leaves unused.
#![cfg_attr(all(feature = "frame-only", baseline), allow(dead_code))]

use cortex_m_rt::entry;
#[cfg(not(feature = "frame-only"))]
use cortex_m_rt::exception;
#[cfg(not(feature = "frame-only"))]
use cortex_m_semihosting::debug;
use embedded_graphics_core::geometry::Size;
#[cfg(all(not(feature = "per-pixel"), shaded))]
use fixray::ShadedRefusal;
#[cfg(not(feature = "per-pixel"))]
use fixray::SpanRefusal;
#[cfg(feature = "animated")]
use fixray::{Analysis, Real};
use fixray::{Renderer, Scene, SceneError};
#[cfg(not(feature = "frame-only"))]
use fixray_firmware::BUILD_BOUNDS;
use fixray_firmware::hash::{HashTarget, OutOfOrder};
#[cfg(not(feature = "frame-only"))]
use fixray_firmware::icount::{self, Counter};
use fixray_firmware::report::Line;
use fixray_firmware::{BENCH, CAPACITY, FORMAT_NAME, LIGHTS, Num, SceneData, Shade};
#[cfg(not(feature = "frame-only"))]
use fixray_firmware::{CORE_CLOCK_HZ, MACHINE, SCENE_FILE, SHADING_NAME, stack};

/// Iterations of the calibration loops (2·N instructions each): two
/// lengths, so that a constant offset and a wrong scale both show; long
/// against one tick (at most 62.5 instructions).
#[cfg(not(feature = "frame-only"))]
const CALIBRATION_ITERATIONS: [u32; 2] = [12_345, 1_000_000];

/// Why a run failed.
#[derive(Clone, Copy)]
enum Failure {
    /// The scene does not convert to, or validate in, the format.
    Scene(SceneError),
    /// The analysis refuses the format for this scene (the animated
    /// bench's; the bench's own refusal fails the build).
    #[cfg(feature = "animated")]
    Refused(SceneError),
    /// The span path refuses the scene, in a build that links no other
    /// (build.rs refuses to build the bench so; the animated bench's
    /// moving spheres could still hit it).
    #[cfg(not(feature = "per-pixel"))]
    NotOnSpans(SpanRefusal),
    /// The hashing target saw a pixel out of row-major order.
    Order(OutOfOrder),
    /// The measured setup left no renderer (its closure always runs, so
    /// this is never reported).
    #[cfg(not(feature = "frame-only"))]
    NoSetup,
}

/// What a render produced.
#[cfg(not(feature = "frame-only"))]
struct Frame {
    checksum: u32,
    pixels: u32,
}

#[cfg(not(feature = "frame-only"))]
#[exception]
fn SysTick() {
    icount::on_wrap();
}

#[cfg(not(feature = "frame-only"))]
/// What a run measured.
struct Measured {
    frame: Frame,
    /// Instructions of the draw (every pixel).
    instructions: u64,
    /// Instructions of validation and preparation (the analysis ran at
    /// build time).
    setup: u64,
    /// Peak stack bytes, from the top of the stack, during setup and
    /// during the draw.
    setup_stack: usize,
    render_stack: usize,
    /// Stack bytes of the draw call alone (below the harness' frames).
    draw_stack: usize,
    painted: usize,
}

/// The measured build (feature `frame-only`): setup, one frame and the
/// checksum line, nothing else, so that any instruction counter run over
/// the whole program (QEMU's TCG plugin in `ci.sh`) measures what a user's
/// frame costs: no calibration loops, no stack painting, no SysTick.
#[cfg(feature = "frame-only")]
#[entry]
fn main() -> ! {
    let drawn = frame();
    let mut line = Line::new();
    let success = match drawn {
        Ok((checksum, pixels)) => {
            line.str("checksum=")
                .hex32(checksum)
                .str(" pixels=")
                .dec(pixels.into())
                .print();
            true
        }
        Err(failure) => {
            report_failure(&failure);
            false
        }
    };
    fixray_firmware::exit(success)
}

/// Setup and one frame: the renderer's, or the baseline's from the f64
/// scene (a baseline's setup is that conversion).
#[cfg(feature = "frame-only")]
#[inline(never)]
fn frame() -> Result<(u32, u32), Failure> {
    #[cfg(not(baseline))]
    {
        // Borrowed where it was written: `?` would move the renderer out
        // of the result, a second copy on this frame (4 KB for the lit
        // i32f32 build, which then overran the micro:bit's 16 KiB).
        let prepared = prepare_bench();
        draw(renderer_of(&prepared)?)
    }
    #[cfg(baseline)]
    {
        let scene = BENCH
            .to_scene::<f64, CAPACITY, LIGHTS>()
            .map_err(Failure::Scene)?;
        draw_baseline(&scene)
    }
}

#[cfg(not(feature = "frame-only"))]
#[entry]
fn main() -> ! {
    let painted = stack::paint();
    // SAFETY: the only use of the core peripherals in this program.
    let peripherals = unsafe { cortex_m::Peripherals::steal() };
    let counter = Counter::start(peripherals.SYST, CORE_CLOCK_HZ);

    // The method's check: loops of exactly 2·N instructions.
    let calibration = CALIBRATION_ITERATIONS.map(|n| counter.measure(|| icount::known_loop(n)).1);

    let outcome = run(&counter, painted);
    #[cfg(feature = "animated")]
    let animation = animate(&counter);
    counter.stop();
    let code = match outcome {
        Ok(measured) => {
            report(&measured, calibration);
            #[cfg(feature = "animated")]
            match animation {
                Ok(animated) => report_animation(&animated),
                Err(failure) => {
                    report_failure(&failure);
                    debug::exit(debug::EXIT_FAILURE);
                }
            }
            debug::EXIT_SUCCESS
        }
        Err(failure) => {
            report_failure(&failure);
            debug::EXIT_FAILURE
        }
    };
    debug::exit(code);
    loop {
        cortex_m::asm::wfi();
    }
}

#[cfg(not(feature = "frame-only"))]
/// Setup, then the draw, each measured for instructions and peak stack.
/// Not inlined, so that the report's buffers are not on the stack while
/// the frame renders.
#[inline(never)]
fn run(counter: &Counter, painted: stack::Painted) -> Result<Measured, Failure> {
    // Written in place by the measured closure: returned through
    // `measure`'s tuple, the renderer would be copied twice on this stack
    // (6.7 KB of it for the lit i32f32 build, on a 16 KiB part).
    let mut prepared = None;
    let ((), setup) = counter.measure(|| prepared = Some(prepare_bench()));
    let setup_stack = painted.peak();
    // Borrowed, not moved: a move would copy the renderer on the stack.
    let renderer = renderer_of(prepared.as_ref().ok_or(Failure::NoSetup)?)?;
    // Paint again: the draw's own peak, the prepared renderer held here.
    let repainted = stack::paint();
    #[cfg(not(baseline))]
    let (drawn, instructions) = counter.measure(|| draw(renderer));
    // A baseline draws from the f64 scene, converted before the count starts.
    #[cfg(baseline)]
    let (drawn, instructions) = {
        // The prepared renderer only keeps the setup the same as the others'.
        let _ = renderer;
        let scene = BENCH
            .to_scene::<f64, CAPACITY, LIGHTS>()
            .map_err(Failure::Scene)?;
        counter.measure(|| draw_baseline(&scene))
    };
    let render_stack = repainted.peak();
    let draw_stack = repainted.peak_below_paint();
    let (checksum, pixels) = drawn?;
    Ok(Measured {
        frame: Frame { checksum, pixels },
        instructions,
        setup,
        setup_stack,
        render_stack,
        draw_stack,
        painted: painted.painted().min(repainted.painted()),
    })
}

/// The bench's setup, everything before the pixels: validation and
/// preparation. Its analysis ran at build time ([`BUILD_BOUNDS`]), since
/// nothing at run time changes the scene or the format. Each step is a
/// function of its own, so that their temporaries share stack rather than
/// add up, and each returns the renderer's `Result` type as it is, so that
/// the renderer is written once, in the caller's place.
#[inline(never)]
fn prepare_bench() -> Result<Prepared, Failure> {
    // Borrowed where `validate` wrote it: `?` would move the scene out of
    // the result, a second copy on this frame (328 B for the bench).
    let validated = validate(&BENCH);
    let scene = validated.as_ref().map_err(|failure| *failure)?;
    Ok(prepare_renderer(scene))
}

/// A changing scene's setup (the animated bench's steps): validation,
/// analysis and preparation, all at run time.
#[cfg(feature = "animated")]
#[inline(never)]
fn prepare(data: &SceneData) -> Result<Prepared, Failure> {
    // Borrowed, as in `prepare_bench`.
    let validated = validate(data);
    let scene = validated.as_ref().map_err(|failure| *failure)?;
    analyse(scene)?;
    Ok(prepare_renderer(scene))
}

/// The bench scene in the render's format, validated (with room for the
/// lit bench's lights, or for none).
#[inline(never)]
fn validate(data: &SceneData) -> Result<Scene<Num, CAPACITY, LIGHTS>, Failure> {
    data.to_scene::<Num, CAPACITY, LIGHTS>()
        .map_err(Failure::Scene)
}

/// The analysis: refuses a format the scene does not fit. (Its bounds are
/// the bench's business: the animated bench reports only its cost.)
#[cfg(feature = "animated")]
#[inline(never)]
fn analyse(scene: &Scene<Num, CAPACITY, LIGHTS>) -> Result<(), Failure> {
    match Analysis::new(scene, Num::FORMAT).refusal {
        Some(refusal) => Err(Failure::Refused(refusal)),
        None => Ok(()),
    }
}

/// Why this build's constructor ([`prepare_renderer`]) can refuse the
/// scene: the span path's reason, the shading format's conversion error,
/// or both, as the library returns them.
#[cfg(all(not(feature = "per-pixel"), shaded))]
type Refusal = ShadedRefusal;
#[cfg(all(not(feature = "per-pixel"), not(shaded)))]
type Refusal = SpanRefusal;
#[cfg(feature = "per-pixel")]
type Refusal = SceneError;

/// A prepared renderer, or the constructor's refusal, in the library's own
/// result type: converted into another (`map_err`), the renderer was
/// copied on the setup's stack (2.9 KB for the lit bench on a Cortex-M0).
/// Only a refusal is converted, by [`Failure::from`].
type Prepared = Result<Renderer<Num, CAPACITY, LIGHTS, Shade>, Refusal>;

/// The renderer a setup prepared, borrowed where it was written, or why
/// there is none: the one place a setup's result becomes a renderer.
fn renderer_of(
    prepared: &Result<Prepared, Failure>,
) -> Result<&Renderer<Num, CAPACITY, LIGHTS, Shade>, Failure> {
    match prepared {
        Ok(Ok(renderer)) => Ok(renderer),
        Ok(Err(refusal)) => Err(Failure::from(*refusal)),
        Err(failure) => Err(*failure),
    }
}

impl From<Refusal> for Failure {
    fn from(refusal: Refusal) -> Self {
        #[cfg(all(not(feature = "per-pixel"), shaded))]
        return match refusal {
            ShadedRefusal::Spans(reason) => Failure::NotOnSpans(reason),
            ShadedRefusal::Shading(error) => Failure::Scene(error),
        };
        #[cfg(all(not(feature = "per-pixel"), not(shaded)))]
        return Failure::NotOnSpans(refusal);
        #[cfg(feature = "per-pixel")]
        return Failure::Scene(refusal);
    }
}

/// The eye-relative, rescaled scene, on the span path (a build without
/// the feature `per-pixel` links no other) or on the path the library
/// picks.
#[inline(never)]
fn prepare_renderer(scene: &Scene<Num, CAPACITY, LIGHTS>) -> Prepared {
    // Shaded in another format (`cfg(shaded)`, build.rs), the lights are
    // prepared from a converted copy of the scene; in `Num` itself, from
    // the scene.
    #[cfg(all(not(feature = "per-pixel"), shaded))]
    return Renderer::try_spans_shaded(scene);
    #[cfg(all(not(feature = "per-pixel"), not(shaded)))]
    return Renderer::try_spans(scene);
    #[cfg(all(feature = "per-pixel", shaded))]
    return Renderer::shaded(scene);
    #[cfg(all(feature = "per-pixel", not(shaded)))]
    Ok(Renderer::new(scene))
}

/// The render: every pixel, streamed to the hash.
#[cfg(not(baseline))]
#[inline(never)]
fn draw(renderer: &Renderer<Num, CAPACITY, LIGHTS, Shade>) -> Result<(u32, u32), Failure> {
    let mut target = HashTarget::new(Size::new(BENCH.width, BENCH.height));
    renderer.draw(&mut target).map_err(Failure::Order)?;
    Ok((target.checksum(), target.pixels()))
}

/// A baseline's render: every pixel, streamed to the hash.
#[cfg(baseline)]
#[inline(never)]
fn draw_baseline(scene: &Scene<f64, CAPACITY, LIGHTS>) -> Result<(u32, u32), Failure> {
    #[cfg(feature = "lit_f32")]
    use fixray::baseline::lit_f32 as textbook;
    #[cfg(feature = "lit_f64")]
    use fixray::baseline::lit_f64 as textbook;
    #[cfg(feature = "textbook_f32")]
    use fixray::baseline::textbook_f32 as textbook;
    #[cfg(feature = "textbook_f64")]
    use fixray::baseline::textbook_f64 as textbook;
    #[cfg(feature = "textbook_q16")]
    use fixray::baseline::textbook_q16 as textbook;
    let mut target = HashTarget::new(Size::new(BENCH.width, BENCH.height));
    textbook(scene, &mut target).map_err(Failure::Order)?;
    Ok((target.checksum(), target.pixels()))
}

/// What the animated bench measured: every step's setup and draw.
#[cfg(all(feature = "animated", not(feature = "frame-only")))]
struct Animated {
    /// Instructions of validation, analysis and preparation, all steps.
    setup: u64,
    /// Instructions of the draws, all steps.
    frames: u64,
    /// The last frame's checksum.
    checksum: u32,
}

/// The animated bench (feature `animated`): every step of
/// `BENCH_ANIMATION` validated, analysed, prepared and drawn, as a scene
/// that changes every frame pays its setup every frame.
#[cfg(all(feature = "animated", not(feature = "frame-only")))]
#[inline(never)]
fn animate(counter: &Counter) -> Result<Animated, Failure> {
    let mut animated = Animated {
        setup: 0,
        frames: 0,
        checksum: 0,
    };
    for data in &fixray_firmware::BENCH_ANIMATION {
        let (checksum, setup, frame) = animate_step(counter, data)?;
        animated.checksum = checksum;
        animated.setup += setup;
        animated.frames += frame;
    }
    Ok(animated)
}

/// One step of [`animate`]: its setup and its frame measured, as `run`
/// does, with the renderer written in place (`measure`'s tuple copied it
/// twice) and on a frame of its own (in the loop, the renderer took two
/// slots of `animate`'s frame: 8 KB for the lit i32f32 proof build, past
/// the micro:bit's 16 KiB). Returns the checksum and both counts.
#[cfg(all(feature = "animated", not(feature = "frame-only")))]
#[inline(never)]
fn animate_step(counter: &Counter, data: &SceneData) -> Result<(u32, u64, u64), Failure> {
    let mut prepared = None;
    let ((), setup) = counter.measure(|| prepared = Some(prepare(data)));
    let renderer = renderer_of(prepared.as_ref().ok_or(Failure::NoSetup)?)?;
    let (drawn, frame) = counter.measure(|| draw(renderer));
    Ok((drawn?.0, setup, frame))
}

/// `animation steps=N setup=S frames=F setup_share=X%`: setup's share of
/// the instructions of a changing scene's frames.
#[cfg(all(feature = "animated", not(feature = "frame-only")))]
#[inline(never)]
fn report_animation(a: &Animated) {
    let total = (a.setup + a.frames).max(1);
    let mut line = Line::new();
    line.str("animation steps=")
        .dec(fixray_firmware::ANIMATION_STEPS as u64)
        .str(" setup=")
        .dec(a.setup)
        .str(" frames=")
        .dec(a.frames);
    line.str(" setup_share=")
        .fixed_point(a.setup * 1000 / total, 1)
        .str("% last_checksum=")
        .hex32(a.checksum)
        .print();
}

/// Prints the report lines.
#[cfg(not(feature = "frame-only"))]
#[inline(never)]
fn report(m: &Measured, calibration: [u64; 2]) {
    let mut line = Line::new();
    line.str("checksum=")
        .hex32(m.frame.checksum)
        .str(" pixels=")
        .dec(m.frame.pixels.into())
        .print();
    let tenths = m.instructions.saturating_mul(10) / u64::from(m.frame.pixels.max(1));
    line.str("instructions=")
        .dec(m.instructions)
        .str(" per_pixel=")
        .fixed_point(tenths, 1);
    line.str(" setup=").dec(m.setup).print();
    line.str("stack=")
        .dec(m.setup_stack.max(m.render_stack) as u64)
        .str(" setup_stack=")
        .dec(m.setup_stack as u64);
    line.str(" render_stack=")
        .dec(m.render_stack as u64)
        .str(" draw_stack=")
        .dec(m.draw_stack as u64);
    line.str(" painted=").dec(m.painted as u64);
    line.str(" renderer_bytes=")
        .dec(core::mem::size_of::<Renderer<Num, CAPACITY, LIGHTS, Shade>>() as u64);
    line.str(" scene_bytes=")
        .dec(core::mem::size_of::<Scene<Num, CAPACITY, LIGHTS>>() as u64)
        .print();
    line.str("format=")
        .str(FORMAT_NAME)
        .str(" shading=")
        .str(SHADING_NAME)
        .str(" machine=")
        .str(MACHINE)
        .str(" scene=")
        .str(SCENE_FILE);
    match BUILD_BOUNDS {
        Some([silhouette, color]) => line
            .str(" silhouette_bound=")
            .fixed_point(silhouette, 6)
            .str(" color_bound=")
            .fixed_point(color, 6),
        // A baseline makes no guarantee: it has no bounds to print.
        None => line.str(" silhouette_bound=none color_bound=none"),
    }
    .print();
    for (n, measured) in CALIBRATION_ITERATIONS.iter().zip(calibration) {
        line.str("calibration_expected=")
            .dec(2 * u64::from(*n))
            .str(" calibration_measured=")
            .dec(measured)
            .print();
    }
}

/// Prints what failed.
#[inline(never)]
fn report_failure(failure: &Failure) {
    let mut line = Line::new();
    let (what, kind) = match failure {
        Failure::Scene(e) => (
            "error: the bench scene does not convert to ",
            Some(error_kind(e)),
        ),
        #[cfg(feature = "animated")]
        Failure::Refused(e) => ("error: the analysis refuses ", Some(error_kind(e))),
        #[cfg(not(feature = "per-pixel"))]
        Failure::NotOnSpans(reason) => (
            "error: the span path refuses the scene in ",
            Some(refusal_kind(reason)),
        ),
        Failure::Order(_) => ("error: pixels out of row-major order in ", None),
        #[cfg(not(feature = "frame-only"))]
        Failure::NoSetup => ("error: no setup ran for ", None),
    };
    line.str(what).str(FORMAT_NAME);
    if let Some(kind) = kind {
        line.str(": ").str(kind);
    }
    if let Failure::Order(e) = failure {
        // Coordinates of a frame of at most 16384² are non-negative.
        line.str(": pixel (")
            .dec(e.at.x.max(0) as u64)
            .str(", ")
            .dec(e.at.y.max(0) as u64)
            .str(")");
    }
    line.print();
}

/// Why the span path refuses a scene, in a few words (the library's
/// `Display` writes through `core::fmt`, which the firmware keeps out).
#[cfg(not(feature = "per-pixel"))]
fn refusal_kind(reason: &SpanRefusal) -> &'static str {
    match reason {
        SpanRefusal::NotNarrowFixedPoint => "not fixed point of at most 32 bits",
        SpanRefusal::OffGrid => "a value is off the format's grid",
        SpanRefusal::EyeInSphere { .. } => "the eye is on or inside a sphere",
        SpanRefusal::ProductsTooLarge => "the exact products could overflow",
        SpanRefusal::EmptyGrid => "the grid is empty",
        SpanRefusal::CapacityExceeded => "too many spheres",
    }
}

/// The kind of a scene error. The library's `Display` gives the field and
/// value, but formatting an f64 would pull `core::fmt`'s float code (20 KB
/// of flash, with panic paths) into the firmware.
fn error_kind(error: &SceneError) -> &'static str {
    match error {
        SceneError::CapacityExceeded { .. } => "more spheres than the firmware holds",
        SceneError::NonPositiveRadius { .. } => "a radius rounds to zero or less",
        SceneError::NotFinite { .. } => "a value is not finite",
        SceneError::ColorOutOfRange { .. } => "a colour is outside [0, 1]",
        SceneError::DoesNotFit { .. } => "a value does not fit the format",
        SceneError::NotParallelogram { .. } => "the view plane is not a parallelogram",
        SceneError::DegenerateViewPlane => "the view plane is degenerate",
        SceneError::EyeInViewPlane => "the eye lies in the view plane",
        SceneError::ResolutionOutOfRange { .. } => "the resolution is out of range",
        SceneError::RadiusRoundsToZero { .. } => "a radius rounds to zero",
        // Kinds the library adds later still report something.
        #[allow(unreachable_patterns)]
        _ => "invalid scene",
    }
}

#[cfg(not(feature = "panic-proof"))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    let mut line = Line::new();
    line.str("panic").print();
    fixray_firmware::exit(false)
}

/// The link-time proof: this symbol is defined nowhere, so the firmware
/// links only if the optimizer removed every call to the panic handler,
/// i.e. no panic path is reachable from `main`.
#[cfg(feature = "panic-proof")]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    unsafe extern "C" {
        fn fixray_panic_path_is_reachable() -> !;
    }
    // SAFETY: never runs: the program does not link if this is reachable.
    unsafe { fixray_panic_path_is_reachable() }
}
