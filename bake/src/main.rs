//! `thinfilm-bake`: bakes the spectral thin-film reflectance into an EXR lookup table, and
//! evaluates the direct spectral sum or a LUT at given points (`eval`).

mod cli;

fn main() -> std::process::ExitCode {
    match cli::run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("thinfilm-bake: error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
