//! VTU export: a ParaView/VTK XML unstructured grid (ASCII) of the
//! triangles, with cell data `region` (index into the region table, listed
//! in a `region_names` field), `quality` (1 − equiangular skew) and point
//! coordinates in metres (z = 0).

use super::{MeshError, TriMesh, quality::element_quality};
use std::fmt::Write as _;
use std::path::Path;

/// VTK cell type of a linear triangle.
const VTK_TRIANGLE: u8 = 5;

/// The mesh as VTU XML text.
pub fn write_vtu_string(mesh: &TriMesh) -> String {
    let n = mesh.nodes.len();
    let m = mesh.triangles.len();
    let mut s = String::with_capacity(48 * (n + m) + 1024);
    s.push_str("<?xml version=\"1.0\"?>\n");
    s.push_str("<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<UnstructuredGrid>\n");
    // Region names as field data (one string per line of a comment, plus an index table).
    s.push_str("<FieldData>\n");
    let names: Vec<String> = mesh
        .regions
        .iter()
        .map(|r| r.name.replace(['<', '>', '&', '"'], "_"))
        .collect();
    let _ = writeln!(
        s,
        "<Array type=\"String\" Name=\"region_names\" NumberOfTuples=\"{}\" format=\"ascii\">",
        names.len()
    );
    for name in &names {
        // VTK ASCII strings: bytes as integers, each string NUL-terminated.
        let bytes: Vec<String> = name.bytes().chain([0u8]).map(|b| b.to_string()).collect();
        let _ = writeln!(s, "{}", bytes.join(" "));
    }
    s.push_str("</Array>\n</FieldData>\n");
    let _ = writeln!(s, "<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{m}\">");
    s.push_str(
        "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n",
    );
    for p in &mesh.nodes {
        let _ = writeln!(s, "{:?} {:?} 0", p.x, p.y);
    }
    s.push_str("</DataArray>\n</Points>\n<Cells>\n");
    s.push_str("<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for [a, b, c] in &mesh.triangles {
        let _ = writeln!(s, "{a} {b} {c}");
    }
    s.push_str("</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for i in 0..m {
        let _ = write!(
            s,
            "{}{}",
            3 * (i + 1),
            if i % 16 == 15 { '\n' } else { ' ' }
        );
    }
    s.push_str("\n</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
    for i in 0..m {
        let _ = write!(s, "{VTK_TRIANGLE}{}", if i % 32 == 31 { '\n' } else { ' ' });
    }
    s.push_str("\n</DataArray>\n</Cells>\n<CellData Scalars=\"region\">\n");
    s.push_str("<DataArray type=\"Int32\" Name=\"region\" format=\"ascii\">\n");
    for (i, r) in mesh.triangle_region.iter().enumerate() {
        let _ = write!(s, "{r}{}", if i % 32 == 31 { '\n' } else { ' ' });
    }
    s.push_str("\n</DataArray>\n<DataArray type=\"Float64\" Name=\"quality\" format=\"ascii\">\n");
    for (i, q) in element_quality(mesh).iter().enumerate() {
        let _ = write!(s, "{q:.6}{}", if i % 16 == 15 { '\n' } else { ' ' });
    }
    s.push_str("\n</DataArray>\n</CellData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    s
}

/// Write `mesh` as a `.vtu` file.
pub fn write_vtu_file(mesh: &TriMesh, path: &Path) -> Result<(), MeshError> {
    std::fs::write(path, write_vtu_string(mesh)).map_err(|source| MeshError::Io {
        path: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{BoundaryInfo, RegionInfo, RegionKind};
    use nalgebra::Point2;

    #[test]
    fn writes_points_cells_regions_and_quality() {
        let mesh = TriMesh {
            nodes: vec![
                Point2::new(0.0, 0.0),
                Point2::new(1.0, 0.0),
                Point2::new(0.0, 1.0),
                Point2::new(1.0, 1.0),
            ],
            triangles: vec![[0, 1, 2], [1, 3, 2]],
            triangle_region: vec![0, 1],
            regions: vec![
                RegionInfo {
                    name: "lens".into(),
                    kind: RegionKind::Solid,
                },
                RegionInfo {
                    name: "aqueous".into(),
                    kind: RegionKind::Fluid,
                },
            ],
            boundary_edges: vec![],
            boundaries: vec![BoundaryInfo {
                name: "wall".into(),
            }],
        };
        let x = write_vtu_string(&mesh);
        assert!(x.contains("NumberOfPoints=\"4\" NumberOfCells=\"2\""));
        assert!(x.contains("0 1 2\n1 3 2\n"));
        assert!(x.contains("Name=\"region\"") && x.contains("\n0 1 \n"));
        // Right isosceles triangles: quality 0.75.
        assert!(x.contains("0.750000 0.750000"));
        // "lens" as NUL-terminated bytes.
        assert!(x.contains("108 101 110 115 0"));
        // Well-formed enough: every opened DataArray is closed.
        assert_eq!(
            x.matches("<DataArray").count(),
            x.matches("</DataArray>").count()
        );
    }
}
