//! Property tests: the polytope algorithm against the brute-force oracle.
//!
//! On random generic scenes (`generate::random_scene`, 2–9 polygons with 3–6
//! vertices each) the extremal lines of [`antipenumbra::compute`] must be the
//! brute force's lines ([`antipenumbra::brute`]): the same multiset of tight-edge
//! sets, each line within `1e-6` of its twin (unit Plücker coordinates). Every
//! reported line must stab every closed polygon and meet the edge lines it
//! names; [`antipenumbra::stab`] must find a line exactly when the brute force
//! does; the face lattice must satisfy Euler's relation. On the degenerate
//! doorway scenes only the checks that do not need generic position are made.
//!
//! Scenes on which the brute force is ambiguous are skipped, and fewer than 2%
//! may be. The loops are sized for `cargo test --release`. A failure names the
//! seed and the call that rebuilds the scene.

use antipenumbra::brute::{self, BruteResult};
use antipenumbra::generate::{self, random_scene};
use antipenumbra::plucker::Plucker;
use antipenumbra::polytope::FaceLattice;
use antipenumbra::{compute, stab, Computation, Scene};

mod common;
use common::sub;

/// Normalised side values of named edges must be below this.
const MEET_TOL: f64 = 1e-8;
/// `Scene::stabs_closed` tolerance (relative to the scene's scale).
const STAB_TOL: f64 = 1e-9;
/// Largest coordinate difference between a line and its brute-force twin.
const TWIN_TOL: f64 = 1e-6;
/// At most this many failures are collected before a test gives up.
const MAX_FAILURES: usize = 10;

/// Distance between two lines given by unit-norm Plücker coordinates, up to
/// orientation.
fn line_distance(a: &Plucker, b: &Plucker) -> f64 {
    let (a, b) = (a.normalized(), b.normalized());
    let d = |s: f64| {
        (0..6)
            .map(|i| (a.0[i] - s * b.0[i]).abs())
            .fold(0.0, f64::max)
    };
    d(1.0).min(d(-1.0))
}

/// Checks that need no generic position: every reported line stabs every
/// closed polygon, meets the edges it names, has matching `through` points and
/// unit norm.
fn check_reported_lines(scene: &Scene, comp: &Computation) -> Result<(), String> {
    for (i, l) in comp.extremal_lines.iter().enumerate() {
        let norm = l.plucker.0.iter().map(|v| v * v).sum::<f64>().sqrt();
        if (norm - 1.0).abs() > 1e-12 {
            return Err(format!("line {i} has norm {norm}: {l:?}"));
        }
        if l.edges.len() < 4 || l.edges.windows(2).any(|w| w[0] >= w[1]) {
            return Err(format!("line {i} names edges {:?}", l.edges));
        }
        let [a, b] = l.through;
        if !scene.stabs_closed(a, sub(b, a), STAB_TOL) {
            return Err(format!("line {i} does not stab every polygon: {l:?}"));
        }
        let from_through = Plucker::from_points(a, b).normalized();
        if line_distance(&from_through, &l.plucker) > 1e-9 {
            return Err(format!(
                "line {i}: through points disagree with plucker: {l:?}"
            ));
        }
        let c = brute::check_line(scene, &l.plucker);
        if c.verdict == brute::Verdict::Misses {
            return Err(format!("line {i} misses (brute-force check): {l:?}"));
        }
        for &k in &l.edges {
            if c.sides[k].abs() > MEET_TOL {
                return Err(format!(
                    "line {i} names edge {k} but side = {:e}: {l:?}",
                    c.sides[k]
                ));
            }
        }
    }
    Ok(())
}

/// Same multiset of tight-edge sets, and each line close to its twin.
fn compare_lines(comp: &Computation, br: &BruteResult) -> Result<(), String> {
    let mut ours: Vec<&Vec<usize>> = comp.extremal_lines.iter().map(|l| &l.edges).collect();
    let mut theirs: Vec<&Vec<usize>> = br.lines.iter().map(|l| &l.edges).collect();
    ours.sort();
    theirs.sort();
    if ours != theirs {
        let missing: Vec<_> = theirs.iter().filter(|e| !ours.contains(e)).collect();
        let extra: Vec<_> = ours.iter().filter(|e| !theirs.contains(e)).collect();
        return Err(format!(
            "{} polytope lines vs {} brute-force lines; brute force only: {missing:?}; polytope only: {extra:?}",
            ours.len(),
            theirs.len()
        ));
    }
    let mut used = vec![false; br.lines.len()];
    for (i, l) in comp.extremal_lines.iter().enumerate() {
        let best = br
            .lines
            .iter()
            .enumerate()
            .filter(|(j, b)| !used[*j] && b.edges == l.edges)
            .map(|(j, b)| (j, line_distance(&l.plucker, &b.plucker)))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        match best {
            Some((j, d)) if d <= TWIN_TOL => used[j] = true,
            Some((j, d)) => {
                return Err(format!(
                    "line {i} {:?} is {d:e} from its brute-force twin {:?}",
                    l.plucker, br.lines[j].plucker
                ))
            }
            None => return Err(format!("line {i}: no brute-force twin for {:?}", l.edges)),
        }
    }
    Ok(())
}

/// `Σ_{j<D} (−1)^j f_j = 1 − (−1)^D` for the polytope of dimension
/// `D = f_vector.len()`.
fn check_euler(lattice: &FaceLattice) -> Result<(), String> {
    let f = lattice.f_vector();
    let chi: i64 = f
        .iter()
        .enumerate()
        .map(|(j, &x)| if j % 2 == 0 { x as i64 } else { -(x as i64) })
        .sum();
    let want = if f.len() % 2 == 0 { 0 } else { 2 };
    if chi != want {
        return Err(format!(
            "Euler: f = {f:?}, alternating sum {chi}, expected {want}"
        ));
    }
    Ok(())
}

/// What the full comparison on one scene found.
#[derive(Default)]
struct Tally {
    scenes: usize,
    skipped: usize,
    stabbed: usize,
    lines: usize,
    failures: Vec<String>,
}

impl Tally {
    fn record(&mut self, what: &str, result: Result<(), String>) {
        if let Err(e) = result {
            self.failures.push(format!("{what}: {e}"));
        }
    }

    fn finish(self, name: &str, min_scenes: usize) {
        eprintln!(
            "{name}: {} scenes, {} skipped (brute force ambiguous), {} with stabbing lines, {} extremal lines",
            self.scenes, self.skipped, self.stabbed, self.lines
        );
        assert!(
            self.failures.is_empty(),
            "{} failure(s):\n{}",
            self.failures.len(),
            self.failures.join("\n")
        );
        assert!(self.scenes >= min_scenes, "only {} scenes", self.scenes);
        assert!(
            (self.skipped as f64) < 0.02 * self.scenes as f64,
            "{} of {} scenes skipped",
            self.skipped,
            self.scenes
        );
    }

    /// The full comparison on one generic scene.
    fn generic(&mut self, what: &str, scene: &Scene) {
        self.scenes += 1;
        let br = brute::extremal_lines(scene);
        if !br.is_reliable() {
            self.skipped += 1;
            return;
        }
        let comp = compute(scene);
        self.lines += comp.extremal_lines.len();
        if !br.lines.is_empty() {
            self.stabbed += 1;
        }
        self.record(what, check_reported_lines(scene, &comp));
        self.record(what, compare_lines(&comp, &br));
        self.record(what, check_euler(&comp.lattice));
        let found = stab(scene).is_some();
        if found == br.lines.is_empty() {
            self.record(
                what,
                Err(format!(
                    "stab found a line: {found}; brute force found {} lines",
                    br.lines.len()
                )),
            );
        }
    }
}

/// Scene parameters for a seed: 2–9 polygons, at most 3–6 vertices; both
/// parities of seeds cover every combination.
fn params(seed: u64) -> (usize, usize) {
    (
        2 + ((seed / 2) % 8) as usize,
        3 + ((seed / 16) % 4) as usize,
    )
}

/// Scenes per heavy test: 1000 in release builds (the two tests share the two
/// cores; about 20 s each here), 50 in unoptimised builds.
fn scenes_per_test() -> u64 {
    if cfg!(debug_assertions) {
        50
    } else {
        1000
    }
}

fn random_scenes(name: &str, parity: u64) {
    let start = std::time::Instant::now();
    let mut tally = Tally::default();
    for seed in (0..2 * scenes_per_test()).filter(|s| s % 2 == parity) {
        let (polygons, max_vertices) = params(seed);
        let scene = random_scene(seed, polygons, max_vertices);
        tally.generic(
            &format!("seed {seed}: random_scene({seed}, {polygons}, {max_vertices})"),
            &scene,
        );
        if tally.failures.len() >= MAX_FAILURES {
            break;
        }
    }
    eprintln!("{name}: {:.1?}", start.elapsed());
    tally.finish(name, scenes_per_test() as usize);
}

// Two tests of 1000 scenes each (even and odd seeds) so that they run in
// parallel; each covers 2–9 polygons with at most 3–6 vertices evenly.

#[test]
fn random_scenes_with_even_seeds_match_brute_force() {
    random_scenes("even seeds", 0);
}

#[test]
fn random_scenes_with_odd_seeds_match_brute_force() {
    random_scenes("odd seeds", 1);
}

#[test]
fn hand_made_and_benchmark_scenes_match_brute_force() {
    let mut tally = Tally::default();
    tally.generic("teller_fig16()", &generate::teller_fig16());
    tally.generic("nine_polygons()", &generate::nine_polygons());
    for n in [15, 39] {
        for seed in 0..3 {
            tally.generic(
                &format!("scene_with_edges({seed}, {n})"),
                &generate::scene_with_edges(seed, n),
            );
        }
    }
    assert_eq!(tally.stabbed, tally.scenes);
    tally.finish("hand-made and benchmark scenes", 8);
}

/// The checks that hold in degenerate input too.
fn degenerate(tally: &mut Tally, what: &str, scene: &Scene) {
    tally.scenes += 1;
    let comp = compute(scene);
    tally.lines += comp.extremal_lines.len();
    tally.record(what, check_reported_lines(scene, &comp));
    tally.record(what, check_euler(&comp.lattice));
    let found = stab(scene).is_some();
    match brute::stabs(scene) {
        None => tally.skipped += 1,
        Some(b) => {
            if b {
                tally.stabbed += 1;
            }
            if b != found {
                tally.record(
                    what,
                    Err(format!("stab found a line: {found}; brute force: {b}")),
                );
            }
            // With a stabbing line there is an extremal one.
            if b && comp.extremal_lines.is_empty() {
                tally.record(what, Err("stabbing lines but no extremal line".into()));
            }
        }
    }
}

#[test]
fn doorway_scenes_report_valid_lines_and_agree_on_stabbing() {
    let mut tally = Tally::default();
    for walls in 1..=4 {
        for shift in [0.0, 0.5, 0.875, 1.0, 1.125, 1.5, -0.75, -1.0, 3.0] {
            degenerate(
                &mut tally,
                &format!("doorways_parallel({walls}, {shift})"),
                &generate::doorways_parallel(walls, shift),
            );
        }
    }
    for shift in [-1.0, -0.5, 0.0, 0.25, 0.5, 1.0, 1.5, 2.0, 4.0] {
        degenerate(
            &mut tally,
            &format!("doorways_perpendicular({shift})"),
            &generate::doorways_perpendicular(shift),
        );
    }
    // The brute force resolves every family these scenes produce.
    assert_eq!(tally.skipped, 0);
    tally.finish("doorway scenes", 40);
}

#[test]
fn example_files_validate_and_match_their_generators() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let cases = [
        (
            "fig16-triangle-three-quads.json",
            generate::teller_fig16(),
            15,
        ),
        ("nine-polygons.json", generate::nine_polygons(), 39),
        (
            "doorways-parallel.json",
            generate::doorways_parallel(3, 0.5),
            16,
        ),
        (
            "doorways-perpendicular.json",
            generate::doorways_perpendicular(0.0),
            16,
        ),
    ];
    for (file, scene, n) in cases {
        let path = dir.join(file);
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| {
            panic!(
                "{}: {e} (run `cargo run --example write_examples`)",
                path.display()
            )
        });
        let read = Scene::from_json(&text).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert_eq!(read.polygons(), scene.polygons(), "{file} is out of date");
        assert_eq!(read.edge_count(), n, "{file}");
        assert!(stab(&read).is_some(), "{file} has no stabbing line");
    }
}
