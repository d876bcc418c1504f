//! A corpus of malformed mesh files, one per way a file can be broken, each asserting the
//! kind of error and that it names the file (and the line, for text formats). None may
//! panic, hang or allocate what the file cannot hold.

use phong::mesh::LoadOptions;
use phong::{Error, Mesh};
use std::path::{Path, PathBuf};

fn binary_stl(count_claimed: u32, tris: &[[f32; 9]]) -> Vec<u8> {
    let mut out = vec![0u8; 80];
    out.extend(count_claimed.to_le_bytes());
    for t in tris {
        out.extend([0f32; 3].iter().chain(t.iter()).flat_map(|c| c.to_le_bytes()));
        out.extend([0u8; 2]);
    }
    out
}

const TRI: [f32; 9] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];

/// What the error must be.
enum Want {
    Mesh { line: Option<usize>, says: &'static str },
    Empty,
    Io(&'static str),
}

fn corpus() -> Vec<(&'static str, Vec<u8>, Want)> {
    let ply_head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
    vec![
        ("truncated.stl", binary_stl(2, &[TRI, TRI])[..120].to_vec(), Want::Mesh { line: None, says: "need 184 bytes" }),
        ("four_billion.stl", binary_stl(4_000_000_000, &[TRI]), Want::Mesh { line: None, says: "4000000000 triangles" }),
        ("nan.stl", binary_stl(1, &[[0.0, 0.0, 0.0, f32::NAN, 0.0, 0.0, 0.0, 1.0, 0.0]]), Want::Mesh { line: None, says: "not finite" }),
        ("inf.stl", binary_stl(1, &[[0.0, 0.0, 0.0, f32::INFINITY, 0.0, 0.0, 0.0, 1.0, 0.0]]), Want::Mesh { line: None, says: "not finite" }),
        ("garbage.stl", (0..=255u8).cycle().take(1000).collect(), Want::Mesh { line: None, says: "binary STL header" }),
        ("ascii_cut.stl", b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0".to_vec(), Want::Mesh { line: Some(5), says: "expected vertex x y z" }),
        ("lying.ply", ply_head.replace("vertex 3", "vertex 3000000000").into_bytes(), Want::Mesh { line: None, says: "promises" }),
        ("bad_index.ply", format!("{ply_head}0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n").into_bytes(), Want::Mesh { line: None, says: "vertex index 7" }),
        ("nan.ply", format!("{ply_head}0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n").into_bytes(), Want::Mesh { line: Some(11), says: "not a readable PLY" }),
        ("points.ply", b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n".to_vec(), Want::Mesh { line: None, says: "point cloud" }),
        ("index_zero.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n".to_vec(), Want::Mesh { line: Some(4), says: "start at 1" }),
        ("out_of_range.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n".to_vec(), Want::Mesh { line: Some(4), says: "does not exist" }),
        ("negative_out_of_range.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n".to_vec(), Want::Mesh { line: Some(4), says: "does not exist" }),
        ("nan.obj", b"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n".to_vec(), Want::Mesh { line: Some(2), says: "not a finite number" }),
        ("inf.obj", b"v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n".to_vec(), Want::Mesh { line: Some(3), says: "not a finite number" }),
        ("not_utf8.obj", b"v 0 0 0\n\xc3\x28 bad\n".to_vec(), Want::Mesh { line: Some(2), says: "UTF-8" }),
        ("no_faces.obj", b"v 0 0 0\nv 1 0 0\n".to_vec(), Want::Empty),
        ("empty.obj", Vec::new(), Want::Empty),
        ("empty.glb", Vec::new(), Want::Empty),
        ("header_only.glb", b"glTF\x02\x00\x00\x00\x0c\x00\x00\x00".to_vec(), Want::Mesh { line: None, says: "glTF" }),
        ("bad_json.gltf", b"{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [{\"primitives\": [{\"attributes\": {\"POSITION\": 9}}]}]}".to_vec(), Want::Mesh { line: None, says: "glTF" }),
        ("degenerate_only.stl", binary_stl(1, &[[0.0; 9]]), Want::Empty),
    ]
}

fn check(path: &Path, result: phong::Result<Mesh>, want: &Want) {
    let name = path.display().to_string();
    match (result, want) {
        (Err(Error::Mesh { path: p, line, message }), Want::Mesh { line: want_line, says }) => {
            assert_eq!(p, path, "{name}");
            assert_eq!(line, *want_line, "{name}: {message}");
            assert!(message.contains(says), "{name}: '{message}' lacks '{says}'");
        }
        (Err(Error::EmptyMesh { what }), Want::Empty) => assert!(what.contains(&name), "{name}: {what}"),
        (Err(e @ Error::Io { .. }), Want::Io(says)) => {
            let m = e.to_string();
            assert!(m.contains(&name) && m.contains(says), "{name}: {m}");
        }
        (other, _) => panic!("{name}: unexpected {other:?}"),
    }
}

#[test]
fn every_malformed_file_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    for (name, bytes, want) in corpus() {
        let path = dir.path().join(name);
        std::fs::write(&path, &bytes).unwrap();
        check(&path, Mesh::load_file(&path, &LoadOptions::default()), &want);
    }
}

#[test]
fn directories_devices_and_missing_files_are_io_errors() {
    let dir = tempfile::tempdir().unwrap();
    check(dir.path(), Mesh::load_file(dir.path(), &LoadOptions::default()), &Want::Io("directory"));
    let missing = dir.path().join("missing.stl");
    check(&missing, Mesh::load_file(&missing, &LoadOptions::default()), &Want::Io("No such file"));
    let zero = Path::new("/dev/zero");
    if zero.exists() {
        check(zero, Mesh::load_file(zero, &LoadOptions::default()), &Want::Io("not a regular file"));
    }
}

#[cfg(unix)]
#[test]
fn file_names_need_not_be_utf8() {
    use std::os::unix::ffi::OsStrExt;
    let dir = tempfile::tempdir().unwrap();
    let path: PathBuf = dir.path().join(std::ffi::OsStr::from_bytes(b"caf\xe9.obj"));
    std::fs::write(&path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let mesh = Mesh::load_file(&path, &LoadOptions::default()).unwrap();
    assert_eq!(mesh.triangles().len(), 1);
    std::fs::write(&path, "v 0 0 0\nf 1 2 3\n").unwrap();
    let e = Mesh::load_file(&path, &LoadOptions::default()).unwrap_err().to_string();
    assert!(e.contains("caf") && e.contains(":2"), "{e}");
}

#[test]
fn the_triangle_guard_refuses_big_files_before_reading_them() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("many.stl");
    std::fs::write(&path, binary_stl(100, &[TRI; 100])).unwrap();
    let options = LoadOptions { max_triangles: Some(99), ..LoadOptions::default() };
    let e = Mesh::load_file(&path, &options).unwrap_err().to_string();
    assert!(e.contains("100 triangles, over the triangle budget of 99"), "{e}");
}

/// A mesh made by hand is checked as it is made ([`Mesh::new`], [`Mesh::with_colors`],
/// [`Mesh::with_texture`]): each rule of docs/model.md's meshes broken once is an error that
/// names what is wrong, so no frame is handed a mesh it cannot draw.
#[test]
fn meshes_made_by_hand_are_checked_as_they_are_made() {
    use glam::{Vec2, Vec3};
    let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y];
    let n = vec![Vec3::Z; 3];
    let tri = vec![[0, 1, 2]];
    let ok = Mesh::new("ok", p.clone(), n.clone(), tri.clone()).unwrap();
    assert_eq!((ok.positions(), ok.normals(), ok.triangles()), (&p[..], &n[..], &tri[..]));
    let bad = |m: phong::Result<Mesh>| m.unwrap_err().to_string();
    assert!(matches!(Mesh::new("none", p.clone(), n.clone(), Vec::new()), Err(Error::EmptyMesh { .. })));
    let e = bad(Mesh::new("past", p.clone(), n.clone(), vec![[0, 1, 3]]));
    assert!(e.contains("past") && e.contains("[0, 1, 3]") && e.contains("3 vertices"), "{e}");
    let e = bad(Mesh::new("short", p.clone(), n[..2].to_vec(), tri.clone()));
    assert!(e.contains("2 normals for 3 vertices"), "{e}");
    let mut q = p.clone();
    q[1].y = f32::NAN;
    assert!(bad(Mesh::new("nan", q, n.clone(), tri.clone())).contains("vertex 2 is"));
    let mut m = n.clone();
    m[0].z = f32::INFINITY;
    assert!(bad(Mesh::new("inf", p.clone(), m, tri.clone())).contains("normal 1 is"));
    let e = bad(ok.clone().with_colors(vec![Vec3::ONE; 2]));
    assert!(e.contains("2 colours for 3 vertices"), "{e}");
    assert!(bad(ok.clone().with_colors(vec![Vec3::ONE, Vec3::NAN, Vec3::ONE])).contains("colour 2 is"));
    let texture = std::sync::Arc::new(phong::Texture::from_rgb8("t", 1, 1, &[255, 0, 0]).unwrap());
    let e = bad(ok.clone().with_texture(vec![Vec2::ZERO; 4], texture.clone()));
    assert!(e.contains("4 texture coordinates for 3 vertices"), "{e}");
    let e = bad(ok.clone().with_texture(vec![Vec2::ZERO, Vec2::ZERO, Vec2::new(0.0, f32::NAN)], texture.clone()));
    assert!(e.contains("texture coordinate 3 is"), "{e}");
    // And what is right draws: textured, then not.
    let textured = ok.with_texture(vec![Vec2::ZERO; 3], texture).unwrap();
    assert!(textured.textured() && !textured.without_texture().textured());
}
