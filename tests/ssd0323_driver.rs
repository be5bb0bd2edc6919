//! The oled firmware's SSD0323 driver, tested on the host against a model
//! of the controller (issue 14). The firmware crate builds for thumb
//! targets only, so this file includes the driver's source, and its
//! `mod tests`, here.

#[path = "../firmware/src/ssd0323.rs"]
#[allow(dead_code)]
mod ssd0323;
