//! `objloc config`: the localizer's configuration, to read and to start a file from.

use objloc_localizer::{LocalizerConfig, Preset};
use std::path::PathBuf;

/// The localizer's configuration (TOML, `version = 1`).
///
/// Example: `objloc config show --preset glsor3d-paper > paper.toml`
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Subcommand)]
enum Command {
    /// Print a whole configuration, every key written, to start a file from.
    ///
    /// Example: `objloc config show --preset objloc > my.toml`
    Show {
        /// The preset: objloc, glsor3d-paper, scan, fused.
        #[arg(long, default_value = "objloc", value_parser = super::localize::parse_preset, conflicts_with = "config")]
        preset: Preset,
        /// A configuration file to print with every default filled in.
        #[arg(long)]
        config: Option<PathBuf>,
    },
    /// Check a configuration file: exit 0 when `objloc localize --config` would take it.
    ///
    /// Example: `objloc config check my.toml`
    Check {
        /// The file.
        file: PathBuf,
    },
}

/// Runs the subcommand.
pub fn run(a: &Args) -> anyhow::Result<()> {
    match &a.command {
        Command::Show { preset, config } => {
            let cfg = match config {
                Some(path) => LocalizerConfig::load(path)?,
                None => LocalizerConfig::preset(*preset),
            };
            print!("{}", cfg.to_toml());
        }
        Command::Check { file } => {
            LocalizerConfig::load(file)?;
            super::progress::note(format!("{}: a valid configuration", file.display()));
        }
    }
    Ok(())
}
