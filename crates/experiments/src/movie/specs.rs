//! The films of trained agents, and the movies every reproduction writes: after the paper's SI
//! Movies 1–3, the first seed's detecting agent (`cd-s0`) in each training medium, then
//! switching through them all.

use std::path::Path;

use context_detect::Event;

use super::{Film, Movie, MovieOptions};
use crate::ExperimentError;
use crate::agent::{Agent, drive, test_start};
use crate::config::Experiment;
use crate::fsio::write_atomic;
use crate::jobs::{AgentKind, Job};
use crate::world::Schedule;

/// One of the paper's supplementary movies: the first seed's detecting agent (`cd-s0`, loaded
/// from the output folder) acting deterministically, its detector live.
#[derive(Debug, Clone, PartialEq)]
pub struct MovieSpec {
    /// Output file.
    pub file: String,
    /// Title in the picture.
    pub title: String,
    /// The media the agent moves through.
    pub schedule: Schedule,
    /// Action steps.
    pub steps: u64,
    /// Magnification (the fluid gait moves little: see it larger).
    pub zoom: f64,
}

/// The movies of an experiment, after the paper's SI Movies 1–3: the detecting agent in each
/// training medium (200 steps; magnified 1.6× in a fluid), then switching through them all,
/// 200 steps each.
pub fn movies(exp: &Experiment) -> Vec<MovieSpec> {
    let media = exp.training_media();
    let mut out: Vec<MovieSpec> = media
        .iter()
        .enumerate()
        .map(|(k, &m)| {
            let def = &exp.media()[m];
            MovieSpec {
                file: format!("movie{}.svg", k + 1),
                title: format!("Movie {} — the detecting agent (cd-s0), {} (`{}`)", k + 1, def.description, def.name),
                schedule: Schedule::Fixed { medium: m },
                steps: 200,
                zoom: if matches!(def.medium, microbot_physics::Medium::Viscous) { 1.6 } else { 1.0 },
            }
        })
        .collect();
    if media.len() > 1 {
        let names: Vec<&str> = media.iter().map(|&m| exp.media()[m].name.as_str()).collect();
        out.push(MovieSpec {
            file: format!("movie{}.svg", media.len() + 1),
            title: format!("Movie {} — switching: cd-s0 through {}, 200 steps each", media.len() + 1, names.join(", ")),
            schedule: Schedule::Segments { segments: media.iter().map(|&m| (m, 200)).collect() },
            steps: 200 * media.len() as u64 * 2,
            zoom: 1.0,
        });
    }
    out
}

/// A film of a copy of the trained agent acting for `steps` steps of `schedule` (as in
/// [`trace`](crate::agent::trace)): every step's medium, the rates the physics applied, state, acting context and
/// detection.
pub fn agent_film(
    agent: &Agent,
    schedule: Schedule,
    steps: u64,
    exp: &Experiment,
    title: &str,
) -> Result<Film, ExperimentError> {
    use microbot_physics::Medium;
    let detecting = agent.detector().is_some();
    let mut shots = vec![];
    let start = drive(agent, schedule, steps, exp, test_start(exp), |_, d| {
        // An interface is filmed as the mixed medium of each step's contacts.
        let medium = match &exp.media()[d.medium].medium {
            Medium::Interface { coefficients, .. } => {
                Medium::Mixed { contacts: d.contacts.to_vec(), coefficients: coefficients.clone() }
            }
            m => m.clone(),
        };
        let event = match d.event {
            Event::Stay => None,
            Event::Switched { to, .. } => Some(("switch", to)),
            Event::Created { id, .. } => Some(("new", id)),
        };
        let flow = d.flow.cloned();
        shots.push((medium, flow, d.rates.to_vec(), d.chain.clone(), detecting.then_some(d.context), event));
    })?;
    let mut film = Film::new(exp.params(), start, title);
    for (medium, flow, rates, end, context, event) in shots {
        film.push_in_flow(medium, flow, rates, end, context, event)?;
    }
    Ok(film)
}

/// Write the [`movies`] into `dir` (which holds the saved agent `jobs/cd-s0`).
pub fn write_movies(exp: &Experiment, dir: &Path) -> Result<(), ExperimentError> {
    let job = Job::main(AgentKind::ContextDetecting, 0);
    let agent = Agent::load(&job, exp, &dir.join("jobs").join(job.name()))?;
    for m in &movies(exp) {
        let film = agent_film(&agent, m.schedule.clone(), m.steps, exp, &m.title)?;
        let movie = Movie::new(film, MovieOptions { zoom: m.zoom, ..MovieOptions::default() })?;
        write_atomic(&dir.join(&m.file), movie.svg().as_bytes())?;
    }
    Ok(())
}
