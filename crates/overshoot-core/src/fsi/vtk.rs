//! ParaView output: one ASCII `.vtu` (unstructured grid, linear triangles
//! on the mesh vertices) per [`FieldFrame`] and a `.pvd` collection that
//! lists them with their times. With element stresses
//! ([`super::stress::element_stresses`]) the cells also carry the Cauchy
//! stress (`stress_pa`, a 9-component tensor that ParaView shows as one:
//! `σxx σxy 0 / σxy σyy 0 / 0 0 σzz`, plane strain) and `von_mises_pa`.

use std::fmt::Write;

use super::output::FieldFrame;
use super::stress::ElementStress;
use crate::mesh::TriMesh;

/// The `.vtu` text of one frame: displacement (m), velocity (m/s),
/// pressure perturbation (Pa) at the vertices, region index per triangle,
/// and the triangles' stresses (Pa) when given (one per triangle).
pub fn vtu_string(
    mesh: &TriMesh,
    frame: &FieldFrame,
    stresses: Option<&[ElementStress]>,
) -> String {
    let (np, nc) = (mesh.nodes.len(), mesh.triangles.len());
    let mut s = String::with_capacity(64 * (np + nc));
    let _ = writeln!(s, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        s,
        "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">"
    );
    let _ = writeln!(
        s,
        "<UnstructuredGrid><Piece NumberOfPoints=\"{np}\" NumberOfCells=\"{nc}\">"
    );
    let _ = writeln!(
        s,
        "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">"
    );
    for p in &mesh.nodes {
        let _ = writeln!(s, "{:e} {:e} 0", p.x, p.y);
    }
    let _ = writeln!(s, "</DataArray></Points><Cells>");
    let _ = writeln!(
        s,
        "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">"
    );
    for t in &mesh.triangles {
        let _ = writeln!(s, "{} {} {}", t[0], t[1], t[2]);
    }
    let _ = writeln!(
        s,
        "</DataArray><DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">"
    );
    for k in 0..nc {
        let _ = write!(s, "{} ", 3 * (k + 1));
    }
    let _ = writeln!(
        s,
        "\n</DataArray><DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">"
    );
    for _ in 0..nc {
        s.push_str("5 ");
    }
    let _ = writeln!(
        s,
        "\n</DataArray></Cells><PointData Vectors=\"displacement_m\" Scalars=\"pressure_pa\">"
    );
    for (name, f) in [
        ("displacement_m", &frame.displacement_m),
        ("velocity_m_s", &frame.velocity_m_s),
    ] {
        let _ = writeln!(
            s,
            "<DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"3\" format=\"ascii\">"
        );
        for v in f {
            let _ = writeln!(s, "{:e} {:e} 0", v[0], v[1]);
        }
        let _ = writeln!(s, "</DataArray>");
    }
    let _ = writeln!(
        s,
        "<DataArray type=\"Float64\" Name=\"pressure_pa\" format=\"ascii\">"
    );
    for p in &frame.pressure_pa {
        let _ = writeln!(s, "{p:e}");
    }
    let _ = writeln!(s, "</DataArray></PointData><CellData Scalars=\"region\">");
    let _ = writeln!(
        s,
        "<DataArray type=\"Int32\" Name=\"region\" format=\"ascii\">"
    );
    for r in &mesh.triangle_region {
        let _ = write!(s, "{r} ");
    }
    let _ = writeln!(s, "\n</DataArray>");
    if let Some(st) = stresses.filter(|st| st.len() == nc) {
        let _ = writeln!(
            s,
            "<DataArray type=\"Float64\" Name=\"stress_pa\" NumberOfComponents=\"9\" format=\"ascii\">"
        );
        for e in st {
            let [xx, yy, xy] = e.sigma_pa;
            let _ = writeln!(s, "{xx:e} {xy:e} 0 {xy:e} {yy:e} 0 0 0 {:e}", e.sigma_zz_pa);
        }
        let _ = writeln!(
            s,
            "</DataArray><DataArray type=\"Float64\" Name=\"von_mises_pa\" format=\"ascii\">"
        );
        for e in st {
            let _ = writeln!(s, "{:e}", e.von_mises_pa);
        }
        let _ = writeln!(s, "</DataArray>");
    }
    let _ = writeln!(s, "</CellData></Piece></UnstructuredGrid></VTKFile>");
    s
}

/// The `.pvd` collection text for `(time, file name)` pairs.
pub fn pvd_string(entries: &[(f64, String)]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n",
    );
    for (t, f) in entries {
        let _ = writeln!(s, "<DataSet timestep=\"{t:e}\" part=\"0\" file=\"{f}\"/>");
    }
    s.push_str("</Collection>\n</VTKFile>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fem::test_meshes::unit_square;

    #[test]
    fn stresses_are_written_as_a_tensor_and_von_mises_per_cell() {
        let mesh = unit_square(2);
        let n = mesh.nodes.len();
        let frame = FieldFrame {
            t_s: 0.0,
            globe_angle_rad: 0.0,
            displacement_m: vec![[0.0; 2]; n],
            velocity_m_s: vec![[0.0; 2]; n],
            pressure_pa: vec![0.0; n],
        };
        let plain = vtu_string(&mesh, &frame, None);
        assert!(!plain.contains("stress_pa"));
        let st: Vec<ElementStress> = (0..mesh.triangles.len())
            .map(|t| ElementStress {
                sigma_pa: [1.0, 2.0, t as f64],
                sigma_zz_pa: -3.0,
                von_mises_pa: 4.0,
                pressure_pa: 0.0,
            })
            .collect();
        let s = vtu_string(&mesh, &frame, Some(&st));
        assert!(s.contains("Name=\"stress_pa\" NumberOfComponents=\"9\""));
        assert!(
            s.contains("1e0 1e0 0 1e0 2e0 0 0 0 -3e0"),
            "triangle 1's tensor"
        );
        assert_eq!(s.matches("\n4e0").count(), mesh.triangles.len());
        // a stress list that does not match the mesh is not written
        assert!(!vtu_string(&mesh, &frame, Some(&st[1..])).contains("stress_pa"));
    }
}
