//! The `mcvar` command line. Every error prints one line and exits with code 2
//! (bad input) or 1 (results could not be written); see `cli`.

mod cli;

fn main() {
    let code = cli::run();
    std::process::exit(code);
}
