//! Gmsh MSH 4.1 ASCII import and export.
//!
//! Import reads `$MeshFormat` (4.1, ASCII only), `$PhysicalNames`,
//! `$Entities`, `$Nodes` (entity blocks, sparse tags, the parametric flag) and
//! `$Elements`; other sections (`$Comments`, `$NodeData`, `$Periodic`, ...)
//! are skipped. The z coordinate is dropped (the mesh is planar).
//!
//! * 2D elements become triangles: type 2 (3-node) and type 9 (6-node,
//!   second order: only the three corner nodes are kept — the mesh becomes
//!   linear; mid-side nodes used by nothing else are dropped). Triangles are
//!   turned counter-clockwise if Gmsh wrote them clockwise.
//! * 1D elements become boundary edges: type 1 (2-node) and type 8 (3-node,
//!   corners kept). Point elements (type 15) are ignored; other types are an error.
//! * Regions are the 2D physical groups (by name, or `surface_<tag>` for an
//!   unnamed group, or `entity_<tag>` when the file has no physical groups);
//!   boundaries are the 1D physical groups likewise. Outer edges that the file
//!   leaves untagged are tagged `boundary`, so every [`TriMesh`] invariant holds.
//! * Region kind from the physical name, lower-cased: a name containing
//!   `fluid`, `aqueous`, `vitreous`, `water`, `humor`, `humour`, `canal` or
//!   `chamber` is [`RegionKind::Fluid`]; one containing `rigid`, `sclera` or
//!   `wall` is [`RegionKind::Rigid`]; anything else is [`RegionKind::Solid`].
//!   (A scene may override kinds per region later; see [`region_kind_from_name`].)
//!
//! Export writes one surface entity per region and one curve entity per
//! boundary, each carrying its physical group, all nodes in one block.
//!
//! Errors name the file and the 1-based line.

use super::{BoundaryEdge, BoundaryInfo, MeshError, RegionInfo, RegionKind, TriMesh};
use nalgebra::Point2;
use std::collections::{BTreeMap, HashMap};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The documented rule that gives an imported region its kind from its name.
pub fn region_kind_from_name(name: &str) -> RegionKind {
    let n = name.to_lowercase();
    const FLUID: [&str; 8] = [
        "fluid", "aqueous", "vitreous", "water", "humor", "humour", "canal", "chamber",
    ];
    if FLUID.iter().any(|w| n.contains(w)) {
        RegionKind::Fluid
    } else if ["rigid", "sclera", "wall"].iter().any(|w| n.contains(w)) {
        RegionKind::Rigid
    } else {
        RegionKind::Solid
    }
}

/// Read a Gmsh MSH 4.1 ASCII file.
pub fn read_msh_file(path: &Path) -> Result<TriMesh, MeshError> {
    let text = std::fs::read_to_string(path).map_err(|source| MeshError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    read_msh_str(&text, path)
}

/// Write `mesh` as a Gmsh MSH 4.1 ASCII file.
pub fn write_msh_file(mesh: &TriMesh, path: &Path) -> Result<(), MeshError> {
    std::fs::write(path, write_msh_string(mesh)).map_err(|source| MeshError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Line-oriented token reader that remembers line numbers for messages.
struct Reader<'a> {
    lines: Vec<(usize, &'a str)>,
    pos: usize,
    path: PathBuf,
}

impl<'a> Reader<'a> {
    fn err(&self, line: usize, message: impl Into<String>) -> MeshError {
        MeshError::Gmsh {
            path: self.path.clone(),
            line,
            message: message.into(),
        }
    }

    /// Next non-empty line: (line number, trimmed text).
    fn next(&mut self, what: &str) -> Result<(usize, &'a str), MeshError> {
        while self.pos < self.lines.len() {
            let (n, l) = self.lines[self.pos];
            self.pos += 1;
            if !l.trim().is_empty() {
                return Ok((n, l.trim()));
            }
        }
        let last = self.lines.last().map(|l| l.0).unwrap_or(1);
        Err(self.err(last, format!("unexpected end of file while reading {what}")))
    }

    /// Next line split into at least `min` numbers of type T.
    fn numbers<T: std::str::FromStr>(
        &mut self,
        min: usize,
        what: &str,
    ) -> Result<(usize, Vec<T>), MeshError> {
        let (n, l) = self.next(what)?;
        let mut out = Vec::new();
        for tok in l.split_whitespace() {
            out.push(
                tok.parse::<T>()
                    .map_err(|_| self.err(n, format!("{what}: '{tok}' is not a valid number")))?,
            );
        }
        if out.len() < min {
            return Err(self.err(
                n,
                format!(
                    "{what}: expected at least {min} values, found {}",
                    out.len()
                ),
            ));
        }
        Ok((n, out))
    }

    fn expect_end(&mut self, section: &str) -> Result<(), MeshError> {
        let (n, l) = self.next(&format!("$End{section}"))?;
        if l != format!("$End{section}") {
            return Err(self.err(n, format!("expected $End{section}, found '{l}'")));
        }
        Ok(())
    }
}

#[derive(Default)]
struct Parsed {
    physical_names: HashMap<(u32, i64), String>,
    /// (dim, entity tag) → physical tags.
    entity_physicals: HashMap<(u32, i64), Vec<i64>>,
    nodes: HashMap<u64, Point2<f64>>,
    /// (entity dim, entity tag, corner node tags, line).
    triangles: Vec<(i64, [u64; 3], usize)>,
    lines: Vec<(i64, [u64; 2], usize)>,
    saw_format: bool,
}

/// Parse MSH 4.1 text; `path` is used in messages only.
pub fn read_msh_str(text: &str, path: &Path) -> Result<TriMesh, MeshError> {
    let mut r = Reader {
        lines: text.lines().enumerate().map(|(i, l)| (i + 1, l)).collect(),
        pos: 0,
        path: path.to_path_buf(),
    };
    let mut p = Parsed::default();
    while r.pos < r.lines.len() {
        let (n, l) = match r.next("a section") {
            Ok(x) => x,
            Err(_) => break,
        };
        match l {
            "$MeshFormat" => {
                let (ln, l) = r.next("the format line")?;
                let toks: Vec<&str> = l.split_whitespace().collect();
                if toks.len() < 3 {
                    return Err(r.err(ln, "format line needs: version file-type data-size"));
                }
                if !toks[0].starts_with("4.1") {
                    return Err(r.err(
                        ln,
                        format!(
                            "MSH version {} is not supported: export the mesh as MSH 4.1 \
                             (Gmsh: File > Export, or -format msh41)",
                            toks[0]
                        ),
                    ));
                }
                if toks[1] != "0" {
                    return Err(r.err(
                        ln,
                        "binary MSH is not supported: save as ASCII (Gmsh option Mesh.Binary = 0)",
                    ));
                }
                r.expect_end("MeshFormat")?;
                p.saw_format = true;
            }
            "$PhysicalNames" => parse_physical_names(&mut r, &mut p)?,
            "$Entities" => parse_entities(&mut r, &mut p)?,
            "$Nodes" => parse_nodes(&mut r, &mut p)?,
            "$Elements" => parse_elements(&mut r, &mut p)?,
            s if s.starts_with('$') && !s.starts_with("$End") => {
                // Skip an unknown section.
                let end = format!("$End{}", &s[1..]);
                loop {
                    let (ln, l) = r
                        .next(&end)
                        .map_err(|_| r.err(n, format!("section {s} has no {end}")))?;
                    let _ = ln;
                    if l == end {
                        break;
                    }
                }
            }
            other => {
                return Err(r.err(
                    n,
                    format!("expected a section header ($Name), found '{other}'"),
                ));
            }
        }
    }
    if !p.saw_format {
        return Err(r.err(1, "not a Gmsh file: no $MeshFormat section"));
    }
    assemble(p, &r)
}

fn parse_physical_names(r: &mut Reader, p: &mut Parsed) -> Result<(), MeshError> {
    let (_, count) = r.numbers::<usize>(1, "the number of physical names")?;
    for _ in 0..count[0] {
        let (n, l) = r.next("a physical name")?;
        let mut it = l.splitn(3, char::is_whitespace);
        let dim = it.next().and_then(|t| t.parse::<u32>().ok());
        let tag = it.next().and_then(|t| t.parse::<i64>().ok());
        let name = it.next().map(|s| s.trim().trim_matches('"').to_string());
        match (dim, tag, name) {
            (Some(d), Some(t), Some(name)) if !name.is_empty() => {
                p.physical_names.insert((d, t), name);
            }
            _ => return Err(r.err(n, "physical name line needs: dimension tag \"name\"")),
        }
    }
    r.expect_end("PhysicalNames")
}

fn parse_entities(r: &mut Reader, p: &mut Parsed) -> Result<(), MeshError> {
    let (_, counts) = r.numbers::<usize>(4, "the entity counts")?;
    for (dim, &count) in counts.iter().take(4).enumerate() {
        for _ in 0..count {
            let (n, v) = r.numbers::<f64>(1, "an entity")?;
            // Points: tag x y z nphys phys...; others: tag 6×bbox nphys phys... nbound bound...
            let first = if dim == 0 { 4 } else { 7 };
            if v.len() <= first {
                return Err(r.err(n, format!("entity of dimension {dim}: line too short")));
            }
            let tag = v[0] as i64;
            let announced = v[first];
            // A whole number ≥ 0 that the line holds (a float cast would
            // saturate and the slice end overflow).
            let room = v.len() - first - 1;
            if !(announced >= 0.0 && announced <= room as f64 && announced.fract() == 0.0) {
                return Err(r.err(
                    n,
                    format!(
                        "entity {tag}: {announced} physical tags announced, the line holds {room} values after the count"
                    ),
                ));
            }
            let nphys = announced as usize;
            let phys: Vec<i64> = v[first + 1..first + 1 + nphys]
                .iter()
                .map(|&x| x as i64)
                .collect();
            p.entity_physicals.insert((dim as u32, tag), phys);
        }
    }
    r.expect_end("Entities")
}

fn parse_nodes(r: &mut Reader, p: &mut Parsed) -> Result<(), MeshError> {
    let (_, head) = r.numbers::<u64>(4, "the $Nodes header")?;
    for _ in 0..head[0] {
        let (n, b) = r.numbers::<i64>(4, "a node block header")?;
        let (dim, parametric) = (b[0], b[2]);
        let count = usize::try_from(b[3])
            .map_err(|_| r.err(n, format!("node block announces {} nodes", b[3])))?;
        // Each tag needs a line of its own or a share of one: never reserve
        // more than the file can hold (a huge count is refused at the end).
        let mut tags = Vec::with_capacity(count.min(r.lines.len() - r.pos));
        while tags.len() < count {
            let (_, t) = r.numbers::<u64>(1, "node tags")?;
            tags.extend(t);
        }
        if tags.len() != count {
            return Err(r.err(n, format!("node block announces {count} tags")));
        }
        let per_line = 3 + if parametric == 1 {
            dim.max(0) as usize
        } else {
            0
        };
        for &tag in &tags {
            let (ln, c) = r.numbers::<f64>(3, "node coordinates")?;
            if c.len() != per_line {
                return Err(r.err(
                    ln,
                    format!(
                        "node {tag}: expected {per_line} values (x y z{}), found {}",
                        if per_line > 3 {
                            " and parametric coordinates"
                        } else {
                            ""
                        },
                        c.len()
                    ),
                ));
            }
            if p.nodes.insert(tag, Point2::new(c[0], c[1])).is_some() {
                return Err(r.err(ln, format!("node tag {tag} appears twice")));
            }
        }
    }
    r.expect_end("Nodes")
}

fn parse_elements(r: &mut Reader, p: &mut Parsed) -> Result<(), MeshError> {
    let (_, head) = r.numbers::<u64>(4, "the $Elements header")?;
    for _ in 0..head[0] {
        let (n, b) = r.numbers::<i64>(4, "an element block header")?;
        let (dim, entity, etype) = (b[0], b[1], b[2]);
        let count = usize::try_from(b[3])
            .map_err(|_| r.err(n, format!("element block announces {} elements", b[3])))?;
        let nodes_per = match etype {
            1 => 2,
            2 => 3,
            8 => 3,
            9 => 6,
            15 => 1,
            other => {
                return Err(r.err(
                    n,
                    format!(
                        "element type {other} is not supported (supported: 1 line, 2 triangle, \
                         8 second-order line, 9 second-order triangle, 15 point)"
                    ),
                ));
            }
        };
        for _ in 0..count {
            let (ln, e) = r.numbers::<u64>(1, "an element")?;
            if e.len() != 1 + nodes_per {
                return Err(r.err(
                    ln,
                    format!("element of type {etype} needs a tag and {nodes_per} nodes, found {} values", e.len()),
                ));
            }
            match etype {
                2 | 9 => p.triangles.push((entity, [e[1], e[2], e[3]], ln)),
                1 | 8 => p.lines.push((entity, [e[1], e[2]], ln)),
                _ => {}
            }
        }
        let _ = dim;
    }
    r.expect_end("Elements")
}

fn assemble(p: Parsed, r: &Reader) -> Result<TriMesh, MeshError> {
    let has_physicals =
        !p.entity_physicals.values().all(|v| v.is_empty()) || !p.physical_names.is_empty();
    // Group name of an element on entity (dim, tag).
    let group = |dim: u32, entity: i64| -> Option<String> {
        if !has_physicals {
            return Some(format!("entity_{entity}"));
        }
        let phys = p.entity_physicals.get(&(dim, entity))?;
        let &first = phys.first()?;
        Some(
            p.physical_names
                .get(&(dim, first))
                .cloned()
                .unwrap_or_else(|| {
                    format!(
                        "{}_{}",
                        if dim == 2 { "surface" } else { "curve" },
                        first.abs()
                    )
                }),
        )
    };
    // Nodes used by triangles, numbered in tag order (unused ones, e.g.
    // second-order mid-side nodes, are dropped).
    let mut index: BTreeMap<u64, usize> = BTreeMap::new();
    let mut nodes: Vec<Point2<f64>> = Vec::new();
    {
        let used: std::collections::BTreeSet<u64> = p
            .triangles
            .iter()
            .filter(|(entity, _, _)| group(2, *entity).is_some())
            .flat_map(|(_, tags, _)| tags.iter().copied())
            .collect();
        for tag in used {
            if let Some(&pt) = p.nodes.get(&tag) {
                nodes.push(pt);
                index.insert(tag, nodes.len() - 1);
            }
        }
    }
    let node_of = |index: &mut BTreeMap<u64, usize>,
                   nodes: &mut Vec<Point2<f64>>,
                   tag: u64,
                   line: usize|
     -> Result<usize, MeshError> {
        if let Some(&i) = index.get(&tag) {
            return Ok(i);
        }
        let &pt = p.nodes.get(&tag).ok_or_else(|| {
            r.err(
                line,
                format!("element refers to node {tag}, which is not in $Nodes"),
            )
        })?;
        nodes.push(pt);
        index.insert(tag, nodes.len() - 1);
        Ok(nodes.len() - 1)
    };
    let mut regions: Vec<RegionInfo> = Vec::new();
    let mut triangles = Vec::new();
    let mut triangle_region = Vec::new();
    for &(entity, tags, line) in &p.triangles {
        let Some(name) = group(2, entity) else {
            continue; // elements outside every physical group are not part of the model
        };
        let region = match regions.iter().position(|x| x.name == name) {
            Some(i) => i,
            None => {
                regions.push(RegionInfo {
                    kind: region_kind_from_name(&name),
                    name,
                });
                regions.len() - 1
            }
        };
        let mut t = [0usize; 3];
        for k in 0..3 {
            t[k] = node_of(&mut index, &mut nodes, tags[k], line)?;
        }
        let [a, b, c] = t.map(|i| nodes[i]);
        let area2 = (b - a).perp(&(c - a));
        if area2 == 0.0 {
            return Err(r.err(line, "degenerate triangle (zero area)"));
        }
        if area2 < 0.0 {
            t.swap(1, 2);
        }
        triangles.push(t);
        triangle_region.push(region);
    }
    if triangles.is_empty() {
        return Err(r.err(1, "no triangles in any 2D physical group"));
    }
    let mut boundaries: Vec<BoundaryInfo> = Vec::new();
    let mut boundary_edges = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for &(entity, tags, line) in &p.lines {
        let Some(name) = group(1, entity) else {
            continue;
        };
        let (Some(&u), Some(&v)) = (index.get(&tags[0]), index.get(&tags[1])) else {
            return Err(r.err(line, "boundary line does not lie on the triangles' nodes"));
        };
        let b = match boundaries.iter().position(|x| x.name == name) {
            Some(i) => i,
            None => {
                boundaries.push(BoundaryInfo { name });
                boundaries.len() - 1
            }
        };
        if seen.insert((u.min(v), u.max(v))) {
            boundary_edges.push(BoundaryEdge {
                nodes: [u, v],
                boundary: b,
            });
        }
    }
    // Tag outer edges the file left untagged.
    let mut count: HashMap<(usize, usize), (u32, [usize; 2])> = HashMap::new();
    for t in &triangles {
        for k in 0..3 {
            let (u, v) = (t[k], t[(k + 1) % 3]);
            count.entry((u.min(v), u.max(v))).or_insert((0, [u, v])).0 += 1;
        }
    }
    let mut untagged: Vec<[usize; 2]> = count
        .iter()
        .filter(|(k, (c, _))| *c == 1 && !seen.contains(*k))
        .map(|(_, (_, e))| *e)
        .collect();
    untagged.sort_unstable();
    if !untagged.is_empty() {
        boundaries.push(BoundaryInfo {
            name: "boundary".into(),
        });
        let b = boundaries.len() - 1;
        boundary_edges.extend(
            untagged
                .into_iter()
                .map(|nodes| BoundaryEdge { nodes, boundary: b }),
        );
    }
    let mesh = TriMesh {
        nodes,
        triangles,
        triangle_region,
        regions,
        boundary_edges,
        boundaries,
    };
    mesh.validate().map_err(|e| r.err(1, e.to_string()))?;
    Ok(mesh)
}

/// The mesh as MSH 4.1 ASCII text.
pub fn write_msh_string(mesh: &TriMesh) -> String {
    let mut s = String::with_capacity(64 * (mesh.nodes.len() + mesh.triangles.len()));
    let nr = mesh.regions.len();
    let nb = mesh.boundaries.len();
    s.push_str("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n");
    let _ = writeln!(s, "$PhysicalNames\n{}", nr + nb);
    for (i, r) in mesh.regions.iter().enumerate() {
        let _ = writeln!(s, "2 {} \"{}\"", i + 1, r.name);
    }
    for (i, b) in mesh.boundaries.iter().enumerate() {
        let _ = writeln!(s, "1 {} \"{}\"", nr + i + 1, b.name);
    }
    s.push_str("$EndPhysicalNames\n");
    // Bounding boxes per entity.
    let bbox = |ids: &mut dyn Iterator<Item = usize>| {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for i in ids {
            let p = mesh.nodes[i];
            lo = [lo[0].min(p.x), lo[1].min(p.y)];
            hi = [hi[0].max(p.x), hi[1].max(p.y)];
        }
        if lo[0] > hi[0] {
            (lo, hi) = ([0.0; 2], [0.0; 2]);
        }
        (lo, hi)
    };
    let _ = writeln!(s, "$Entities\n0 {nb} {nr} 0");
    for b in 0..nb {
        let (lo, hi) = bbox(
            &mut mesh
                .boundary_edges
                .iter()
                .filter(|e| e.boundary == b)
                .flat_map(|e| e.nodes),
        );
        let _ = writeln!(
            s,
            "{} {:e} {:e} 0 {:e} {:e} 0 1 {} 0",
            b + 1,
            lo[0],
            lo[1],
            hi[0],
            hi[1],
            nr + b + 1
        );
    }
    for r in 0..nr {
        let (lo, hi) = bbox(
            &mut (0..mesh.triangles.len())
                .filter(|&t| mesh.triangle_region[t] == r)
                .flat_map(|t| mesh.triangles[t]),
        );
        let _ = writeln!(
            s,
            "{} {:e} {:e} 0 {:e} {:e} 0 1 {} 0",
            r + 1,
            lo[0],
            lo[1],
            hi[0],
            hi[1],
            r + 1
        );
    }
    s.push_str("$EndEntities\n");
    let n = mesh.nodes.len();
    let _ = writeln!(s, "$Nodes\n1 {n} 1 {n}\n2 1 0 {n}");
    for i in 0..n {
        let _ = writeln!(s, "{}", i + 1);
    }
    for p in &mesh.nodes {
        // Shortest round-trip formatting keeps coordinates exact.
        let _ = writeln!(s, "{:?} {:?} 0", p.x, p.y);
    }
    s.push_str("$EndNodes\n");
    let blocks = nr + nb;
    let total = mesh.triangles.len() + mesh.boundary_edges.len();
    let _ = writeln!(s, "$Elements\n{blocks} {total} 1 {total}");
    let mut tag = 1;
    for b in 0..nb {
        let edges: Vec<_> = mesh
            .boundary_edges
            .iter()
            .filter(|e| e.boundary == b)
            .collect();
        let _ = writeln!(s, "1 {} 1 {}", b + 1, edges.len());
        for e in edges {
            let _ = writeln!(s, "{tag} {} {}", e.nodes[0] + 1, e.nodes[1] + 1);
            tag += 1;
        }
    }
    for r in 0..nr {
        let tris: Vec<_> = (0..mesh.triangles.len())
            .filter(|&t| mesh.triangle_region[t] == r)
            .collect();
        let _ = writeln!(s, "2 {} 2 {}", r + 1, tris.len());
        for t in tris {
            let [a, b, c] = mesh.triangles[t];
            let _ = writeln!(s, "{tag} {} {} {}", a + 1, b + 1, c + 1);
            tag += 1;
        }
    }
    s.push_str("$EndElements\n");
    s
}

#[cfg(test)]
mod tests;
