//! The `gearsweep` binary: everything lives in the library.

fn main() {
    std::process::exit(gearsweep::cli::main());
}
