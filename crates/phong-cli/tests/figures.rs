//! Sheets, turntables, terms, anti-aliasing and sRGB from the command line, checked by decoding
//! what was written: every cell of a sheet is the render `phong render` makes with the same
//! settings, at the place the layout gives; animations have the frames and delays asked for.

use phong::figure::{Labels, SheetLayout, Style};
use phong::Image;
use std::path::Path;
use std::process::{Command, Output};

fn phong(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_phong")).current_dir(dir).args(args).output().unwrap()
}

fn ok(dir: &Path, args: &[&str]) {
    let o = phong(dir, args);
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
}

fn fails(dir: &Path, args: &[&str], says: &str) {
    let o = phong(dir, args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
    assert!(err.contains(says), "{args:?}: '{err}' should say '{says}'");
    assert_eq!(err.lines().count(), 1, "{err}");
}

fn crop(img: &Image, x: u32, y: u32, w: u32, h: u32) -> Image {
    let mut data = Vec::new();
    for row in y..y + h {
        let start = 3 * (row * img.width + x) as usize;
        data.extend_from_slice(&img.data[start..start + 3 * w as usize]);
    }
    Image { width: w, height: h, data }
}

/// The sheet is as big as the layout says, each cell is exactly the corresponding render, and
/// each label inks its band.
#[test]
fn a_sheet_is_the_renders_in_their_places_with_labels() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(
        d,
        &[
            "sheet",
            "--rows",
            "material=gold,ruby",
            "--cols",
            "shading",
            "--size",
            "64x48",
            "-o",
            "s.png",
            "--lang",
            "es",
        ],
    );
    let sheet = Image::load_png(&d.join("s.png")).unwrap();
    let labels = Labels {
        title: "Materiales × modelos de sombreado — teapot".into(),
        rows: vec!["Oro".into(), "Rubí".into()],
        cols: vec!["Plano".into(), "Gouraud".into(), "Phong".into()],
        captions: vec![],
    };
    let style = Style::for_cells(48);
    let layout = SheetLayout::fit(2, 3, 64, 48, 8, &labels, &style);
    assert_eq!((sheet.width, sheet.height), layout.size());
    for (r, material) in ["gold", "ruby"].iter().enumerate() {
        for (c, shading) in ["flat", "gouraud", "phong"].iter().enumerate() {
            let name = format!("{material}-{shading}.png");
            ok(d, &["render", "--material", material, "--shading", shading, "--size", "64x48", "-o", &name]);
            let cell = layout.cell(r as u32, c as u32);
            let expect = Image::load_png(&d.join(&name)).unwrap();
            assert!(crop(&sheet, cell.x as u32, cell.y as u32, 64, 48) == expect, "cell {r},{c} is not {name}");
        }
    }
    let ink = |area: phong::figure::Rect| {
        (area.y..area.y + area.h as i32)
            .flat_map(|y| (area.x..area.x + area.w as i32).map(move |x| (x, y)))
            .filter(|&(x, y)| sheet.pixel(x as u32, y as u32) != style.background)
            .count()
    };
    assert!(ink(layout.title()) > 100);
    for c in 0..3 {
        assert!(ink(layout.col_label(c)) > 20, "column label {c}");
    }
    for r in 0..2 {
        assert!(ink(layout.row_label(r)) > 20, "row label {r}");
    }
    // Between the cells, paper only.
    let gap = layout.cell(0, 1);
    assert!((gap.y..gap.y + 48).all(|y| sheet.pixel(gap.x as u32 - 4, y as u32) == style.background));
}

#[test]
fn sheets_refuse_bad_axes() {
    let d = tempfile::tempdir().unwrap();
    fails(d.path(), &["sheet", "--rows", "colour"], "not an axis");
    fails(d.path(), &["sheet", "--rows", "shading", "--cols", "shading"], "two different axes");
    fails(d.path(), &["sheet", "--rows", "material=unobtanium"], "unknown material");
    fails(d.path(), &["sheet", "--rows", "light=1,2,3"], "X:Y:Z");
    assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 0);
}

#[test]
fn the_material_swatch_sheet_has_a_cell_per_material() {
    let d = tempfile::tempdir().unwrap();
    ok(d.path(), &["materials", "--sheet", "m.png", "--lecture", "--cell", "48"]);
    let img = Image::load_png(&d.path().join("m.png")).unwrap();
    // 12 materials, six to a row: two rows; each cell 48 wide with gaps of 4.
    assert!(img.width > 6 * 48 + 5 * 4 && img.width < 6 * 48 + 5 * 4 + 40, "{}", img.width);
    assert!(img.height > 2 * 48 && img.height < 2 * 48 + 120, "{}", img.height);
}

/// An animated PNG: as many frames as asked, each 1/fps s, the first one the unturned render.
#[test]
fn an_apng_turntable_has_its_frames_and_timing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(d, &["turntable", "cube", "--frames", "5", "--fps", "10", "--size", "40x30", "-o", "spin.png"]);
    ok(d, &["render", "cube", "--size", "40x30", "-o", "still.png"]);
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(d.join("spin.png")).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let actl = reader.info().animation_control().copied().unwrap();
    assert_eq!((actl.num_frames, actl.num_plays), (5, 0));
    let mut frames = Vec::new();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    for _ in 0..5 {
        let info = reader.next_frame(&mut buf).unwrap();
        let fc = reader.info().frame_control().copied().unwrap();
        assert_eq!((fc.delay_num, fc.delay_den), (1, 10));
        frames.push(buf[..info.buffer_size()].to_vec());
    }
    assert_eq!(frames[0], Image::load_png(&d.join("still.png")).unwrap().data);
    assert_ne!(frames[1], frames[0], "the camera turns");
}

/// A GIF: the frame count, the delay in hundredths, looping; a numbered sequence otherwise.
#[test]
fn gif_and_sequence_turntables() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(
        d,
        &[
            "turntable",
            "sphere:16x8",
            "--frames",
            "4",
            "--fps",
            "25",
            "--size",
            "32x32",
            "-o",
            "spin.gif",
            "--orbit",
            "light",
        ],
    );
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options.read_info(std::fs::File::open(d.join("spin.gif")).unwrap()).unwrap();
    let mut delays = Vec::new();
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        assert_eq!((frame.width, frame.height), (32, 32));
        delays.push(frame.delay);
    }
    assert_eq!(delays, [4, 4, 4, 4]);
    assert_eq!(decoder.repeat(), gif::Repeat::Infinite);
    ok(d, &["turntable", "torus:8x6", "--frames", "3", "--size", "16x16", "-o", "seq/f%03d.png"]);
    for i in 0..3 {
        assert!(d.join(format!("seq/f{i:03}.png")).exists());
    }
    assert!(!d.join("seq/f003.png").exists());
    fails(d, &["turntable", "-o", "spin.mp4"], ".gif");
    fails(d, &["turntable", "--fps", "24", "--frames", "2", "-o", "nofolder/x.gif"], "no folder");
}

/// `--terms ambient` is La Ka alone; `--srgb` brightens mid-tones; `--aa 4` smooths edges
/// (more distinct colours); bad sample counts are refused.
#[test]
fn terms_srgb_and_aa_on_render() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(d, &["render", "sphere", "--terms", "ambient", "--material", "ruby", "--size", "32x32", "-o", "a.png"]);
    let a = Image::load_png(&d.join("a.png")).unwrap();
    // Ruby's Ka = (0.18, 0.01, 0.01): round(255 Ka) = (46, 3, 3).
    assert_eq!(a.pixel(16, 16), [46, 3, 3]);
    ok(d, &["render", "cube", "--size", "48x48", "-o", "plain.png"]);
    ok(d, &["render", "cube", "--size", "48x48", "-o", "srgb.png", "--srgb"]);
    ok(d, &["render", "cube", "--size", "48x48", "-o", "aa.png", "--aa", "4", "--eye", "1.7,1.3,2.2"]);
    ok(d, &["render", "cube", "--size", "48x48", "-o", "noaa.png", "--eye", "1.7,1.3,2.2"]);
    let (plain, srgb, aa) =
        ["plain", "srgb", "aa"].map(|n| Image::load_png(&d.join(format!("{n}.png"))).unwrap()).into();
    assert!(srgb.data.iter().zip(&plain.data).all(|(s, p)| s >= p));
    assert!(srgb.data.iter().zip(&plain.data).filter(|(s, p)| s > p).count() > 1000);
    let distinct = |i: &Image| i.data.chunks_exact(3).collect::<std::collections::HashSet<_>>().len();
    let noaa = Image::load_png(&d.join("noaa.png")).unwrap();
    assert!(2 * distinct(&aa) > 3 * distinct(&noaa), "{} vs {}", distinct(&aa), distinct(&noaa));
    fails(d, &["render", "cube", "--aa", "3", "-o", "x.png"], "square grid");
    // A flag's own value is clap's to refuse (exit 2, with a usage hint).
    let o = phong(d, &["render", "cube", "--terms", "glow", "-o", "x.png"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("'glow' is not a term"));
    assert!(!d.join("x.png").exists());
}
