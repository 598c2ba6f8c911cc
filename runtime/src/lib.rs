pub mod env;
pub fn x() {}
