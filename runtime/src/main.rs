//! `thinfilm-render`: renders soap bubbles to PNG or EXR, headless, on the GPU or the CPU.

mod cli;

fn main() -> std::process::ExitCode {
    match cli::run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("thinfilm-render: error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
