//! `microbot config`: the configuration a command would run, resolved and checked.

/// The arguments of `microbot config`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    experiment: crate::ExperimentArgs,
}

/// `microbot config`: print the resolved configuration (every key, `extends` laid out), after
/// checking it; this is the text a run writes to its folder's `config.toml` (a planar study's
/// too).
pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(planar) = args.experiment.planar()? {
        planar.check()?;
        print!("{}", planar.to_toml());
        return Ok(());
    }
    let cfg = args.experiment.load()?;
    cfg.check()?;
    print!("{}", cfg.to_toml());
    Ok(())
}
