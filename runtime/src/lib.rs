//! thinfilm's runtime: a headless renderer of soap bubbles as thin spherical films, shaded from
//! the baked LUT (or the direct spectral sum) and a prefiltered HDR environment, on the GPU through
//! wgpu or on the CPU as the reference. `MODEL.md` beside this crate describes how a frame is made.

pub mod adapter;
pub mod bvh;
pub mod camera;
pub mod compute;
pub mod crossing;
pub mod display;
pub mod env;
pub mod film;
pub mod frame;
pub mod gpu;
pub mod ground_truth;
pub mod image_error;
pub mod image_scenes;
pub mod layout;
pub mod metadata;
pub mod noise;
pub mod polarisation;
pub mod prepare;
pub mod render;
pub mod reuse;
pub mod scene;
pub mod self_check;
pub mod tiles;
pub mod trace;
