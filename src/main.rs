//! `czm-fit` command line: parse, load, call the library, write results.
use anyhow::Result;
use clap::{Parser, Subcommand};

/// Cohesive-zone parameter identification for adhesive DCB joints.
#[derive(Parser, Debug)]
#[command(name = "czm-fit", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {}

fn main() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {}
}
