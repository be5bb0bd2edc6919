//! The integration tests, one test binary: each module was its own binary,
//! and each of those compiled and linked the renderer in every format that
//! `with_format` names (117) anew, in release about 4 to 6 minutes of CPU
//! apiece. One binary instantiates each of them once per scene type, and
//! the modules that visit every format share two: `Scene<f64, 8>` and
//! `FileScene`.

mod acceptance;
mod common;
mod lights;
mod numerics;
mod properties;
mod render_cli;
mod scenes;
mod ssd0323_driver;
