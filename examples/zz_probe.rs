use fixray::{Analysis, Format, auto_format_shaded_with};
fn main() {
    let text = std::fs::read_to_string("scenes/lit-bench.toml").unwrap();
    let scene = fixray::parse_scene(&text).unwrap();
    let shading: Format = "i11f21".parse().unwrap();
    let g = auto_format_shaded_with(&scene, Some(shading), |_| ());
    println!("geometry for i11f21 shading: {g}");
    for f in ["i5f11", "i11f21", "i8f8"] {
        let a = Analysis::shaded(&scene, f.parse().unwrap(), shading);
        println!(
            "{f}: correct={} color_bound={:?} path={:?}",
            a.correct(),
            a.color_bound,
            a.path
        );
    }
}
