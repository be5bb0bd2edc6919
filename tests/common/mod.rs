//! What the integration tests share.

use fixray::{Real, Renderer, Scene, SpanRefusal};

/// The renderer of `scene` in this build of the library: [`Renderer::new`]
/// (any path) with the feature `per-pixel`, a default one; without it
/// (`cargo test --no-default-features`, a span-only firmware's library)
/// the span path's, or its refusal. The tests of every format skip a
/// refused one there; a test of one scene on the span path unwraps it.
pub fn renderer<S: Real, const N: usize, const L: usize>(
    scene: &Scene<S, N, L>,
) -> Result<Renderer<S, N, L>, SpanRefusal> {
    #[cfg(feature = "per-pixel")]
    return Ok(Renderer::new(scene));
    #[cfg(not(feature = "per-pixel"))]
    Renderer::try_spans(scene)
}

/// [`renderer`], with the lit pixels shaded in `H` ([`Renderer::shaded`]):
/// `None` where this build cannot make it.
pub fn shaded_renderer<S: Real, const N: usize, const L: usize, H: Real>(
    scene: &Scene<S, N, L>,
) -> Option<Renderer<S, N, L, H>> {
    #[cfg(feature = "per-pixel")]
    return Renderer::shaded(scene).ok();
    #[cfg(not(feature = "per-pixel"))]
    Renderer::try_spans_shaded(scene).ok()
}
