//! Movies (`experiments::movie`, `microbot animate`): the frames are the physics, the SVG says
//! what the frames say, the file is bounded in size and the same input gives the same bytes.

use experiments::movie::{Film, Movie, MovieError, MovieOptions};
use microbot_cli::csvio::parse_table;
use microbot_cli::simulate::{self, MediumChoice, SimulateSpec};
use microbot_physics::{Contact, RobotParams, Simulator};

/// The contraction wave (12 steps), `periods` times.
fn wave(periods: usize) -> String {
    let mut t = String::from("a1,a2\n");
    for _ in 0..periods {
        for row in ["-1,0", "1,-1", "0,1"] {
            for _ in 0..4 {
                t.push_str(row);
                t.push('\n');
            }
        }
    }
    t
}

fn spec(medium: MediumChoice) -> SimulateSpec {
    SimulateSpec {
        medium,
        contacts: None,
        radius: None,
        friction: None,
        init: vec![1.0, 1.0],
        noise: None,
        fluid: Default::default(),
    }
}

/// Rows of `microbot simulate`'s output as numbers.
fn simulated(spec: &SimulateSpec, actions: &str) -> Vec<Vec<f64>> {
    let out = simulate::steps_csv(spec, &parse_table(actions, "actions").unwrap()).unwrap();
    out.lines().skip(1).map(|l| l.split(',').map(|c| c.parse().unwrap()).collect()).collect()
}

fn movie(spec: &SimulateSpec, actions: &str, k: usize) -> Movie {
    let film = simulate::film(spec, &parse_table(actions, "actions").unwrap(), "test").unwrap();
    Movie::new(film, MovieOptions { frames_per_step: k, ..MovieOptions::default() }).unwrap()
}

/// At every step's end the frame is exactly the state `microbot simulate` prints; within a
/// step, `K` sub-steps of `Δt/K` with the step's rates reach that state to round-off (the step
/// integration is exact for constant rates), in the fluid, on friction and in a mixed medium.
#[test]
fn frames_are_the_simulation_and_sub_steps_compose_to_the_step() {
    let mixed = SimulateSpec {
        medium: MediumChoice::Mixed,
        contacts: Some(vec![Contact::Fluid, Contact::Substrate, Contact::Both, Contact::Fluid]),
        radius: None,
        friction: Some(vec![0.2, 0.2, 0.3, 1.0]),
        init: vec![0.8, 0.8, 0.8],
        noise: None,
        fluid: Default::default(),
    };
    let mixed_actions = "a1,a2,a3\n1,-1,0.5\n-1,1,0\n0.3,0.3,-1\n1,1,1\n";
    for (spec, actions) in [
        (spec(MediumChoice::Viscous), wave(3)),
        (spec(MediumChoice::Friction), wave(3)),
        (mixed, mixed_actions.to_string()),
    ] {
        let k = 4;
        let m = movie(&spec, &actions, k);
        let rows = simulated(&spec, &actions);
        let n = spec.init.len() + 1;
        assert_eq!(m.frames().len(), (rows.len() - 1) * k + 1);
        for (j, row) in rows.iter().enumerate() {
            let f = &m.frames()[j * k];
            assert_eq!(f.positions, row[1..=n], "{:?} step {j}", spec.medium);
            approx::assert_abs_diff_eq!(f.time, j as f64 * 0.1, epsilon = 1e-12);
        }
        // The sub-steps from each recorded state reach the next one.
        let film = simulate::film(&spec, &parse_table(&actions, "actions").unwrap(), "test").unwrap();
        let sub = RobotParams { dt: 0.1 / k as f64, ..*film.params().params() }.check().unwrap();
        let mut from = film.start().clone();
        for shot in film.shots() {
            let mut sim = Simulator::new(sub, shot.medium.clone(), n).unwrap();
            let mut c = from.clone();
            for _ in 0..k {
                sim.step(&mut c, &shot.rates).unwrap();
            }
            for (a, b) in c.positions().zip(shot.end.positions()) {
                approx::assert_abs_diff_eq!(a, b, epsilon = 1e-9);
            }
            from = shot.end.clone();
        }
    }
}

/// The numbers of a `values="…"` list.
fn values(node: roxmltree::Node<'_, '_>, attr: &str) -> Vec<f64> {
    let a = node
        .children()
        .find(|c| c.has_tag_name("animate") && c.attribute("attributeName") == Some(attr))
        .unwrap_or_else(|| panic!("no <animate> of {attr}"));
    a.attribute("values").unwrap().split(';').map(|v| v.parse().unwrap()).collect()
}

/// The SVG is well-formed XML whose spheres move as the frames do: one circle per sphere (four
/// in the mixed medium, coloured by contact), its `cx` animated through one value per frame,
/// `x · scale` to two decimals; the camera's translation undoes the centroid's when it follows.
#[test]
fn the_svg_animates_the_frames() {
    let actions = wave(10);
    let m = movie(&spec(MediumChoice::Friction), &actions, 3);
    let svg = m.svg();
    let doc = roxmltree::Document::parse(&svg).expect("well-formed XML");
    let circles: Vec<_> = doc.descendants().filter(|n| n.attribute("class") == Some("sphere")).collect();
    assert_eq!(circles.len(), 3);
    let s = m.scale();
    for (i, c) in circles.iter().enumerate() {
        let cx = values(*c, "cx");
        assert_eq!(cx.len(), m.frames().len());
        for (v, f) in cx.iter().zip(m.frames()) {
            assert!((v - f.positions[i] * s).abs() <= 0.005 + 1e-9, "{v} vs {}", f.positions[i] * s);
        }
        assert_eq!(c.attribute("r"), Some("15")); // radius 0.1 at 150 px per arm length
    }
    // The crawl moves 10 × 0.4 = 4 arm lengths: with the chain, 900 px of the 960 px view, more
    // than fits with a margin, so the camera follows the centroid.
    assert!(svg.contains("the camera follows the centroid"));
    let camera = doc.descendants().find(|n| n.has_tag_name("animateTransform")).unwrap();
    let shifts: Vec<f64> =
        camera.attribute("values").unwrap().split(';').map(|v| v.split(',').next().unwrap().parse().unwrap()).collect();
    for (t, f) in shifts.iter().zip(m.frames()) {
        let centroid = f.positions.iter().sum::<f64>() / 3.0;
        assert!((t - (480.0 - centroid * s)).abs() <= 0.005 + 1e-9, "the centroid stays at the view's centre");
    }
    // Four spheres in a mixed medium, each coloured by its contact.
    let mixed = SimulateSpec {
        medium: MediumChoice::Mixed,
        contacts: Some(vec![Contact::Fluid, Contact::Substrate, Contact::Both, Contact::Fluid]),
        radius: Some(0.05),
        friction: None,
        init: vec![0.8, 0.8, 0.8],
        noise: None,
        fluid: Default::default(),
    };
    let m = movie(&mixed, "a1,a2,a3\n1,-1,0.5\n-1,1,0\n", 2);
    let svg = m.svg();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let fills: Vec<&str> = doc
        .descendants()
        .filter(|n| n.attribute("class") == Some("sphere"))
        .map(|n| n.attribute("fill").unwrap())
        .collect();
    // Slate in the fluid, dark sand on the substrate, stone for both: the darker tones of the
    // media's colours in the figures.
    let tone = |c| experiments::plot::hex(experiments::plot::contact_tone(c));
    let expected = [tone(Contact::Fluid), tone(Contact::Substrate), tone(Contact::Both), tone(Contact::Fluid)];
    assert_eq!(fills, expected);
    assert_eq!(fills, ["#475569", "#a16207", "#78716c", "#475569"]);
    assert!(svg.contains("mixed (f,s,b,f)"));
}

/// A still (`--frame K`) is the picture at frame K: the spheres at that frame's positions and
/// nothing animated.
#[test]
fn a_still_shows_its_frame() {
    let actions = wave(2);
    let m = movie(&spec(MediumChoice::Viscous), &actions, 4);
    let k = 37;
    let still = m.still(k).unwrap();
    assert!(!still.contains("<animate"));
    let doc = roxmltree::Document::parse(&still).unwrap();
    let cx: Vec<f64> = doc
        .descendants()
        .filter(|n| n.attribute("class") == Some("sphere"))
        .map(|n| n.attribute("cx").unwrap().parse().unwrap())
        .collect();
    for (v, x) in cx.iter().zip(&m.frames()[k].positions) {
        assert!((v - x * m.scale()).abs() <= 0.005 + 1e-9);
    }
    assert!(m.still(m.frames().len()).is_none());
}

/// 600 steps at the default 4 frames per step stay under 2 MB (about 0.3 MB for three
/// spheres), and the same input gives the same bytes.
#[test]
fn size_is_bounded_and_output_deterministic() {
    let actions = wave(50); // 600 steps
    let a = movie(&spec(MediumChoice::Friction), &actions, 4).svg();
    let b = movie(&spec(MediumChoice::Friction), &actions, 4).svg();
    println!("600 steps, 4 frames per step: {} bytes", a.len());
    assert!(a.len() < 2_000_000, "{} bytes", a.len());
    assert!(a == b, "same input, same bytes");
}

/// Options out of range and an empty film are errors naming the option.
#[test]
fn bad_options_are_named() {
    let film = simulate::film(&spec(MediumChoice::Viscous), &parse_table(&wave(1), "a").unwrap(), "t").unwrap();
    let bad = |opts: MovieOptions| Movie::new(film.clone(), opts).unwrap_err().to_string();
    assert!(bad(MovieOptions { frames_per_step: 0, ..MovieOptions::default() }).starts_with("frames_per_step"));
    assert!(bad(MovieOptions { zoom: f64::NAN, ..MovieOptions::default() }).starts_with("zoom"));
    assert!(bad(MovieOptions { seconds_per_step: 0.0, ..MovieOptions::default() }).starts_with("seconds_per_step"));
    assert!(bad(MovieOptions { width: 10, ..MovieOptions::default() }).starts_with("width"));
    let empty = Film::new(*film.params(), film.start().clone(), "empty");
    assert!(matches!(Movie::new(empty, MovieOptions::default()), Err(MovieError::Empty)));
}

/// A film in mucus and in a flow: its step-end frames are `simulate`'s states, the flow is an
/// animated arrow with its value, and the stresses are shown.
#[test]
fn a_film_in_mucus_draws_the_flow_and_the_stress() {
    let mut s = spec(MediumChoice::Viscoelastic);
    s.fluid = simulate::FluidOptions {
        beta: Some(0.3),
        relaxation_time: Some(0.5),
        substeps: None,
        flow: Some(microbot_physics::Flow::Oscillatory { mean: 0.0, amplitude: 0.05, period: 0.6, phase: 0.0 }),
    };
    let actions = wave(2);
    let m = movie(&s, &actions, 4);
    let rows = simulated(&s, &actions);
    for (j, row) in rows.iter().enumerate() {
        assert_eq!(m.frames()[j * 4].positions, row[1..=3], "step {j}");
    }
    let svg = m.svg();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let arrow = doc.descendants().find(|n| n.attribute("class") == Some("flow")).expect("a flow arrow");
    let x2 = arrow.children().find(|c| c.attribute("attributeName") == Some("x2")).expect("the arrow moves");
    assert!(x2.attribute("values").unwrap().split(';').count() > 2, "the oscillating flow changes the arrow");
    assert!(svg.contains("flow at the centroid: u = "));
    assert!(doc.descendants().filter(|n| n.attribute("class") == Some("stress")).count() > 10);
    assert!(svg.contains("polymer stress σ on the spheres"));
    assert!(svg.contains("#daead6"), "the mucus background");
}
