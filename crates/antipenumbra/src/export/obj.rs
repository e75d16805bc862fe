//! Wavefront OBJ output of a [`Model`], with its material library (MTL).
//!
//! One `o NAME` object per part (the human-readable [`super::part_name`]),
//! `usemtl` with the palette name ([`super::Material::name`]), `v x y z`
//! vertices and `f a b c` triangles (1-based, global indices). The MTL gives
//! each material its diffuse colour (`Kd`), opacity (`d`) and emission
//! (`Ke`). OBJ has no double-sided flag: viewers show both faces unless they
//! cull back faces.

use std::fmt::Write as _;

use super::{Model, MATERIALS};

/// The OBJ text of the model, referring to the material library `mtl_name`
/// (a relative file name, for example `scene.mtl`), and that library's text.
pub fn to_obj(model: &Model, mtl_name: &str) -> (String, String) {
    let mut obj = String::new();
    let (nv, nt) = model.counts();
    let _ = writeln!(obj, "# antipenumbra {}", env!("CARGO_PKG_VERSION"));
    let _ = writeln!(
        obj,
        "# {} parts, {nv} vertices, {nt} triangles",
        model.parts.len()
    );
    let _ = writeln!(obj, "mtllib {mtl_name}");
    let mut base = 1usize;
    for part in &model.parts {
        let _ = writeln!(obj, "o {}", part.name);
        let _ = writeln!(obj, "usemtl {}", MATERIALS[part.material].name);
        for v in &part.positions {
            let _ = writeln!(obj, "v {} {} {}", v[0], v[1], v[2]);
        }
        for t in &part.triangles {
            let _ = writeln!(
                obj,
                "f {} {} {}",
                base + t[0] as usize,
                base + t[1] as usize,
                base + t[2] as usize
            );
        }
        base += part.positions.len();
    }
    let mut mtl = String::new();
    let _ = writeln!(mtl, "# antipenumbra {}", env!("CARGO_PKG_VERSION"));
    for m in model.used_materials() {
        let spec = &MATERIALS[m];
        let [r, g, b, a] = spec.color;
        let [er, eg, eb] = spec.emissive;
        let _ = writeln!(mtl, "newmtl {}", spec.name);
        let _ = writeln!(mtl, "Ka {r} {g} {b}");
        let _ = writeln!(mtl, "Kd {r} {g} {b}");
        let _ = writeln!(mtl, "Ks 0 0 0");
        let _ = writeln!(mtl, "Ke {er} {eg} {eb}");
        let _ = writeln!(mtl, "d {a}");
        let _ = writeln!(mtl, "illum 1");
    }
    (obj, mtl)
}
