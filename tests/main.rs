//! Cross-crate accuracy and end-to-end tests, one binary with a module per topic.

mod ground_truth;
mod load;
mod lut_accuracy;
mod lut_files;
mod physics;
mod primaries;
mod render;
mod shader_twins;
mod stress;
