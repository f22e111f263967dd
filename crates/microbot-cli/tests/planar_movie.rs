//! `microbot animate --planar`: the movie of a prescribed gait is `simulate --planar`'s
//! positions, and a saved policy is filmed on its seeded course.

mod common;
use common::microbot;
use experiments::movie::PlaneFilm;
use microbot_physics::planar::PlanarMedium;
use microbot_rl::{Ppo, PpoParams};

/// A bent cycle of the arms and the joint, twice.
const BENT: &str = "a1,a2,w2\n-1,0,0.5\n0,-1,0.5\n1,0,-0.5\n0,1,-0.5\n-1,0,0.5\n0,-1,0.5\n1,0,-0.5\n0,1,-0.5\n";

/// The movie of `--actions` is, byte for byte, the film of the positions `simulate --planar`
/// prints for the same gait (parsed back exactly: they are printed in shortest round-trip form).
#[test]
fn a_planar_gait_is_filmed_where_simulate_puts_it() {
    let gait = ["--planar", "--medium", "friction", "--init", "0.9,1", "--joints", "0.4", "--actions", "-"];
    let (code, csv, err) = microbot(&[&["simulate"], &gait[..]].concat(), BENT);
    assert_eq!(code, 0, "{err}");
    let positions: Vec<Vec<[f64; 2]>> = csv
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').skip(1).take(6).map(|c| c.parse().unwrap()).collect();
            v.chunks(2).map(|p| [p[0], p[1]]).collect()
        })
        .collect();
    assert_eq!(positions.len(), 9);
    let (code, svg, err) = microbot(&[&["animate"], &gait[..], &["--title", "bent", "--width", "500"]].concat(), BENT);
    assert_eq!(code, 0, "{err}");
    let film = PlaneFilm {
        positions,
        radius: 0.1,
        medium: PlanarMedium::Friction { coefficients: vec![1.0; 3] },
        target: None,
        obstacles: (vec![], 1.0),
        title: "bent".into(),
    };
    assert_eq!(svg, film.svg(0.05, 500).unwrap());
    assert!(roxmltree::Document::parse(&svg).is_ok());
}

/// A saved policy (here an untrained one) is driven on the course of its seed: the target is
/// drawn with its success radius, the title says how the course went, the same seed gives the
/// same movie, a shore is drawn as its half-plane, and a policy that reads other numbers than the
/// course gives is refused in one line.
#[test]
fn a_saved_policy_is_filmed_on_its_course() {
    let dir = std::env::temp_dir().join(format!("microbot-planar-movie-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("policy.json");
    Ppo::new(PpoParams::default().check().unwrap(), 6, 3).unwrap().save(&path).unwrap();
    let p = path.to_str().unwrap();
    let course = ["animate", "--planar", "--policy", p, "--distance", "2", "--steps", "40", "--course-seed", "3"];
    let (code, svg, err) = microbot(&[&course[..], &["--medium", "friction"]].concat(), "");
    assert_eq!(code, 0, "{err}");
    assert!(svg.contains("to a target 2 away on the substrate: not reached in 40 steps"), "{svg:.300}");
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let cx = doc.descendants().find(|n| n.attribute("attributeName") == Some("cx")).unwrap();
    assert_eq!(cx.attribute("values").unwrap().split(';').count(), 41, "the start and 40 steps");
    assert!(doc.descendants().any(|n| n.attribute("stroke") == Some("#dc2626") && n.attribute("fill") == Some("none")));
    assert_eq!(microbot(&[&course[..], &["--medium", "friction"]].concat(), "").1, svg);
    let (code, shore, err) = microbot(&[&course[..], &["--shore-at", "0.5"]].concat(), "");
    assert_eq!(code, 0, "{err}");
    assert!(shore.contains("<polygon points=") && shore.contains("across a shore"));
    let far = ["animate", "--planar", "--policy", p, "--distance", "10", "--medium", "friction", "--obstacles", "1"];
    let (code, _, err) = microbot(&far, "");
    assert_eq!(code, 1);
    assert!(err.contains("reads 6 numbers") && err.contains("obstacles add 3") && err.lines().count() == 1, "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Options that have no meaning in the plane are refused by name, in one line.
#[test]
fn planar_movies_refuse_what_they_cannot_draw() {
    for (extra, says) in [
        (vec!["--medium", "friction", "--init", "1,1", "--actions", "-", "--frame", "2"], "one frame per step"),
        (vec!["--medium", "friction", "--init", "1,1", "--actions", "-", "--zoom", "2"], "one frame per step"),
        (vec!["--medium", "friction"], "--actions FILE or --policy FILE"),
        (vec!["--medium", "mixed", "--init", "1,1", "--actions", "-"], "not planar yet"),
    ] {
        let (code, _, err) = microbot(&[&["animate", "--planar"], &extra[..]].concat(), BENT);
        assert_ne!(code, 0, "{extra:?}");
        assert!(err.contains(says) && err.lines().count() == 1, "{extra:?}: {err}");
    }
}
