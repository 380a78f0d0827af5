//! The `pathregen` command line: a thin layer over the library.

mod cli;

fn main() {
    let args = cli::parse();
    let code = match cli::run(args) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", cli::error_report(&e));
            1
        }
    };
    std::process::exit(code);
}
