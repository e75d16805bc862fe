//! Regenerates the example scene files in the workspace's `examples/` folder
//! from [`antipenumbra::generate`]:
//!
//! ```text
//! cargo run -p antipenumbra --example write_examples
//! ```
//!
//! The test `example_files_validate_and_match_their_generators` (in
//! `tests/brute_vs_polytope.rs`) checks that the files are up to date.

use std::path::Path;

use antipenumbra::generate;

fn main() -> std::io::Result<()> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    std::fs::create_dir_all(&dir)?;
    let dir = dir.canonicalize()?;
    let files = [
        ("fig16-triangle-three-quads.json", generate::teller_fig16()),
        ("nine-polygons.json", generate::nine_polygons()),
        (
            "doorways-parallel.json",
            generate::doorways_parallel(3, 0.5),
        ),
        (
            "doorways-perpendicular.json",
            generate::doorways_perpendicular(0.0),
        ),
    ];
    for (name, scene) in files {
        let path = dir.join(name);
        std::fs::write(&path, scene.to_json())?;
        println!(
            "{}: {} polygons, {} edges",
            path.display(),
            scene.polygon_count(),
            scene.edge_count()
        );
    }
    Ok(())
}
