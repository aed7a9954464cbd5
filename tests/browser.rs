//! `report.html` in a real browser: Debian's Chromium, headless, WebGL through SwiftShader, driven
//! by playwright-core, loads the report of the exported bunny from `file://`. The page must log
//! nothing to the console (only Chromium's own GPU notes are allowed), its 3D view must show the
//! halves' colours, the views held at two times of the motion (`?t=10&paused`, `?t=15&paused`)
//! must differ, and so must the view held at 10 s and the one playing from there
//! (`browser/shots.js`; each shot is taken once the view has drawn, in real time: `--screenshot`'s
//! virtual time does not always run the viewer's start-up, which left a view blank on a fresh
//! machine). With `browser/inspect.js`, each view must open on the cut (the halves'
//! box over a quarter of the view, the cut face showing), hold its slider at a paused time and
//! count the skipped targets in its legend, and the results table must fit a 1280 px window.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::tools::chromium;
use common::{cutsim, object};

/// An RGB screenshot.
struct Shot {
    width: usize,
    height: usize,
    rgb: Vec<u8>,
}

impl Shot {
    fn read(path: &Path) -> Self {
        let file = std::io::Cursor::new(std::fs::read(path).expect("a screenshot"));
        let mut decoder = png::Decoder::new(file);
        decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
        let mut reader = decoder.read_info().expect("a PNG");
        let mut buffer = vec![0; reader.output_buffer_size().expect("a sane size")];
        let info = reader.next_frame(&mut buffer).expect("PNG pixels");
        let channels = info.color_type.samples();
        let (width, height) = (info.width as usize, info.height as usize);
        let rgb =
            buffer[..width * height * channels].chunks(channels).flat_map(|p| [p[0], p[1], p[2]]).collect();
        Self { width, height, rgb }
    }

    fn pixel(&self, x: usize, y: usize) -> [u8; 3] {
        let i = 3 * (y * self.width + x);
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }

    /// The 3D view: the rows and columns in which the viewer's clear colour (247, 247, 245, ±1)
    /// fills long runs (the colour also occurs in single pixels of anti-aliased text).
    fn canvas(&self) -> Option<(usize, usize, usize, usize)> {
        let clear = |[r, g, b]: [u8; 3]| r.abs_diff(247) <= 1 && g.abs_diff(247) <= 1 && b.abs_diff(245) <= 1;
        let rows: Vec<usize> = (0..self.height)
            .filter(|&y| (0..self.width).filter(|&x| clear(self.pixel(x, y))).count() > 300)
            .collect();
        let columns: Vec<usize> = (0..self.width)
            .filter(|&x| rows.iter().filter(|&&y| clear(self.pixel(x, y))).count() > 200)
            .collect();
        Some((*columns.first()?, *rows.first()?, *columns.last()?, *rows.last()?))
    }

    /// Writes the pixels of `area` as a PNG (the README's picture is one of these).
    fn write_crop(&self, area: (usize, usize, usize, usize), path: &Path) {
        let (x0, y0, x1, y1) = area;
        let rgb: Vec<u8> = (y0..=y1).flat_map(|y| (x0..=x1).flat_map(move |x| self.pixel(x, y))).collect();
        let file = std::fs::File::create(path).expect("the artefact folder is writable");
        let mut encoder =
            png::Encoder::new(std::io::BufWriter::new(file), (x1 - x0 + 1) as u32, (y1 - y0 + 1) as u32);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.write_header().and_then(|mut w| w.write_image_data(&rgb)).expect("a PNG is written");
    }

    fn count(&self, area: (usize, usize, usize, usize), like: impl Fn([u8; 3]) -> bool) -> usize {
        let (x0, y0, x1, y1) = area;
        (y0..=y1)
            .flat_map(|y| (x0..=x1).map(move |x| (x, y)))
            .filter(|&(x, y)| like(self.pixel(x, y)))
            .count()
    }
}

/// The half above the plane is blue (0.25, 0.50, 0.90) under any light: blue well above red and green.
fn like_above([r, g, b]: [u8; 3]) -> bool {
    let (r, g, b) = (r as f64, g as f64, b as f64);
    b > 60.0 && b > 1.25 * g && g > 1.4 * r
}

/// The half below is orange (0.95, 0.60, 0.15): red over green over blue, in those proportions.
fn like_below([r, g, b]: [u8; 3]) -> bool {
    let (r, g, b) = (r as f64, g as f64, b as f64);
    r > 60.0 && g > 0.45 * r && g < 0.8 * r && b < 0.35 * r
}

/// Held by each test while it drives Chromium: two software-rendered browsers at once on a small
/// machine leave a headless screenshot's page half loaded (a scene of a megabyte or more).
static ONE_BROWSER: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Where the screenshots stay after the run, for a look when the test fails.
fn artefacts() -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("browser");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn the_report_shows_the_bunny_scene_and_its_motion_in_chromium() {
    let _browser = ONE_BROWSER.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let (export, results) = (dir.path().join("export"), dir.path().join("results"));
    cutsim()
        .args(["eval", "-q", "--export"])
        .arg(&export)
        .arg("--out")
        .arg(&results)
        .arg(object("bunny.obj"))
        .assert()
        .success();
    let page = results.join("report.html");
    let out = artefacts();
    // Held at 10 s and at 15 s of the motion (the needle cutting, the arm beside the bunny in
    // this view; at home the upper arm hides it), then playing from 10 s, shot 1.5 s after it drew.
    let seen = shots(
        &page,
        &out,
        &["?t=10&paused=bunny-10s.png", "?t=15&paused=bunny-15s.png", "?t=10=bunny-playing.png", "1500"],
    );
    let (at10, at15, playing) = (
        Shot::read(&out.join("bunny-10s.png")),
        Shot::read(&out.join("bunny-15s.png")),
        Shot::read(&out.join("bunny-playing.png")),
    );
    let view = at10.canvas().expect("the 3D view is on the screenshot");
    let (x0, y0, x1, y1) = view;
    assert!(x1 - x0 > 600 && y1 - y0 > 400, "the 3D view is only {view:?}");
    let (above, below) = (at10.count(view, like_above), at10.count(view, like_below));
    assert!(above > 300 && below > 300, "the halves hardly show: {above} blue and {below} orange pixels");
    at10.write_crop(view, &out.join("bunny-view.png"));
    let differing = |other: &Shot| {
        (y0..=y1)
            .flat_map(|y| (x0..=x1).map(move |x| (x, y)))
            .filter(|&(x, y)| at10.pixel(x, y) != other.pixel(x, y))
            .count()
    };
    let scrubbed = differing(&at15);
    assert!(scrubbed > 200, "the frames at 10 s and 15 s differ in only {scrubbed} pixels");
    let played = differing(&playing);
    assert!(played > 200, "playing from 10 s changed only {played} pixels: the motion does not advance");
    assert_eq!(seen["console"], serde_json::json!([]), "the page logged to the console");
}

/// The cut face is magenta (0.85, 0.10, 0.45): red well over blue, green low.
fn like_cut_face([r, g, b]: [u8; 3]) -> bool {
    let (r, g, b) = (r as f64, g as f64, b as f64);
    r > 60.0 && g < 0.3 * r && b > 0.3 * r && b < 0.75 * r
}

/// The share of the shot that the box around the halves' pixels covers (the 0.5 % of pixels
/// furthest out on each side left out, so a stray pixel does not stretch it), and how many pixels
/// of the cut face show.
fn halves_box_share(shot: &Shot) -> (f64, usize) {
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    let mut cut_face = 0;
    for y in 0..shot.height {
        for x in 0..shot.width {
            let p = shot.pixel(x, y);
            if like_cut_face(p) {
                cut_face += 1;
            }
            if like_above(p) || like_below(p) || like_cut_face(p) {
                xs.push(x);
                ys.push(y);
            }
        }
    }
    if xs.len() < 100 {
        return (0.0, cut_face);
    }
    xs.sort_unstable();
    ys.sort_unstable();
    let at = |v: &[usize], q: f64| v[((v.len() - 1) as f64 * q) as usize] as f64;
    let width = at(&xs, 0.995) - at(&xs, 0.005) + 1.0;
    let height = at(&ys, 0.995) - at(&ys, 0.005) + 1.0;
    (width * height / (shot.width * shot.height) as f64, cut_face)
}

/// Runs `tests/browser/shots.js` on `page` with `specs` (`QUERY=FILE [WAIT_MS]`, files in `out`)
/// and returns what it printed.
fn shots(page: &Path, out: &Path, specs: &[&str]) -> serde_json::Value {
    playwright("shots.js", page, out, specs)
}

/// Runs `tests/browser/inspect.js` on `page` and returns what it printed.
fn inspect(page: &Path, out: &Path) -> serde_json::Value {
    playwright("inspect.js", page, out, &[])
}

/// `node tests/browser/SCRIPT PLAYWRIGHT_DIR CHROMIUM PAGE_URL OUT ARGS...`: the JSON it prints.
fn playwright(script: &str, page: &Path, out: &Path, args: &[&str]) -> serde_json::Value {
    let playwright = common::tools::npm_package(common::tools::PLAYWRIGHT_CORE);
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/browser").join(script);
    let output = Command::new("node")
        .arg(path)
        .arg(&playwright)
        .arg(chromium())
        .arg(format!("file://{}", page.display()))
        .arg(out)
        .args(args)
        .output()
        .expect("node runs");
    assert!(
        output.status.success(),
        "{script}: the page could not be driven: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).unwrap_or_else(|e| panic!("{script} prints JSON: {e}"))
}

/// `cutsim eval -q --export DIR/export --out DIR/results ARGS`, which may fail on some objects.
fn eval_exported(dir: &Path, args: &[std::ffi::OsString]) -> PathBuf {
    let results = dir.join("results");
    cutsim()
        .args(["eval", "-q", "--export"])
        .arg(dir.join("export"))
        .arg("--out")
        .arg(&results)
        .args(args)
        .output()
        .expect("cutsim runs");
    results
}

/// Each view of `seen` (inspect.js on the report of `rows`) opens on the cut: the halves' box over
/// a quarter of it, the cut face showing, the slider at the paused 3 s, a smaller object in the
/// whole cell, and the legend counting the skipped targets as the row does.
fn assert_views_open_on_the_cut(seen: &serde_json::Value, rows: &[serde_json::Value]) {
    assert_eq!(seen["console"], serde_json::json!([]), "the page logged problems");
    for scene in seen["scenes"].as_array().expect("a list of views") {
        let name = scene["object"].as_str().unwrap();
        let shot = Shot::read(Path::new(scene["objectShot"].as_str().unwrap()));
        let (share, cut_face) = halves_box_share(&shot);
        eprintln!(
            "{name}: the halves' box covers {:.1} % of the view, {cut_face} pixels of cut face",
            100.0 * share
        );
        assert!(
            share >= 0.25,
            "{name}: the halves' box covers {:.1} % of the view at first load",
            100.0 * share
        );
        assert!(cut_face > 500, "{name}: only {cut_face} pixels of the cut face show at first load");
        // Paused at 3 s: the slider there too (to within its step), and the clock.
        let (slider, step) = (scene["slider"].as_f64().unwrap(), scene["step"].as_f64().unwrap());
        assert!((slider - 3.0).abs() <= step, "{name}: the slider is at {slider} s, paused at 3 s");
        assert!(scene["clock"].as_str().unwrap().starts_with("3.00 / "), "{scene}");
        // The whole cell: the robot in view, so the halves take a smaller share.
        let (cell_share, _) = halves_box_share(&Shot::read(Path::new(scene["cellShot"].as_str().unwrap())));
        assert!(cell_share < share / 2.0, "{name}: whole cell {cell_share:.3} vs object {share:.3}");
        assert_eq!(scene["button"], "object");
        // The legend counts the skipped targets by reason family, as the row does.
        let row = common::row(rows, name);
        let mut listed = 0;
        for entry in scene["legend"].as_array().unwrap().iter().filter_map(|e| e.as_str()) {
            if let Some(rest) = entry.strip_prefix("skipped: ") {
                let (family, count) = rest.split_once(" (").expect("skipped: FAMILY (N)");
                let count: u64 = count.trim_end_matches(')').parse().expect("a count");
                assert_eq!(count, row[format!("skipped_{family}")].as_u64().unwrap(), "{name}: {entry}");
                listed += count;
            }
        }
        assert_eq!(listed, row["skipped_targets"].as_u64().unwrap(), "{name}: {:?}", scene["legend"]);
    }
}

#[test]
fn each_view_opens_on_the_cut_the_slider_follows_a_paused_time_and_the_table_fits_1280_px() {
    let _browser = ONE_BROWSER.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    // Three shapes (a scan, a long bent tube, an object with a notch), and a file that fails.
    let mut args: Vec<std::ffi::OsString> =
        ["bunny.obj", "banana.obj", "u_shape.obj"].map(|name| object(name).into()).into();
    args.push(common::fixture("empty.obj").into());
    let results = eval_exported(&dir.path().join("fixed"), &args);
    let out = artefacts().join("inspect");
    std::fs::create_dir_all(&out).unwrap();
    let seen = inspect(&results.join("report.html"), &out);
    let rows = common::rows(&results);
    assert_eq!(seen["scenes"].as_array().map(Vec::len), Some(3), "{seen}");
    assert_views_open_on_the_cut(&seen, &rows);
    // A positioner that tilts and turns the object: the view is carried with it.
    let tilted = eval_exported(
        &dir.path().join("tilted"),
        &[object("cylinder_rod.obj").into(), "--positioner".into(), "tilt-turn".into()],
    );
    let out_tilted = artefacts().join("inspect-tilted");
    std::fs::create_dir_all(&out_tilted).unwrap();
    let seen_tilted = inspect(&tilted.join("report.html"), &out_tilted);
    assert_eq!(seen_tilted["scenes"].as_array().map(Vec::len), Some(1), "{seen_tilted}");
    assert_views_open_on_the_cut(&seen_tilted, &common::rows(&tilted));

    let table = &seen["table"];
    assert!(
        table["pageScrollWidth"].as_f64() <= table["pageWidth"].as_f64(),
        "the page scrolls sideways: {table}"
    );
    assert_eq!(table["tableScrolls"], true, "{table}");
    let left = |key: &str| table[key].as_f64().unwrap();
    assert!(
        (left("objectLeftAfter") - left("objectLeftBefore")).abs() <= 1.0,
        "the object column moved: {table}"
    );
    let headers = |key: &str| -> Vec<String> {
        table[key].as_array().unwrap().iter().map(|h| h.as_str().unwrap().to_string()).collect()
    };
    assert!(headers("headers").contains(&"feasible [%]".to_string()), "{table}");
    let after = headers("headersAfterHiding");
    assert_eq!(after.len() + 1, headers("headers").len(), "{table}");
    assert!(!after.contains(&"feasible [%]".to_string()), "{table}");
    let error = &table["error"];
    let full = common::row(&rows, "empty")["error"].as_str().unwrap().to_string();
    assert_eq!(error["title"], full.as_str(), "the whole error on hover");
    assert!(
        !error["shown"].as_str().unwrap().is_empty() && error["shown"].as_str().unwrap().len() <= full.len()
    );
}
