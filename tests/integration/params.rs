//! `gearsweep params --toml`: a complete gearbox file of a preset that reads back as the same
//! gearbox (its spectra equal the preset's), and holds every path `params` lists with a value.

use crate::common::{fresh_path, gearsweep, stderr, stdout};

/// `gearsweep params --toml [--preset NAME]` written to a fresh file named by the test.
fn template(preset: Option<&str>, test: &str) -> std::path::PathBuf {
    let mut args = vec!["params", "--toml"];
    if let Some(p) = preset {
        args.extend(["--preset", p]);
    }
    let o = gearsweep(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let path = fresh_path(
        "params",
        &format!("{test}-{}.toml", preset.unwrap_or("default")),
    );
    std::fs::write(&path, o.stdout).unwrap();
    path
}

/// `spectrum` of a source with extra flags; must succeed.
fn spectrum(source: &[&str], extra: &[&str]) -> String {
    let mut args = vec!["spectrum"];
    args.extend_from_slice(source);
    args.extend_from_slice(extra);
    let o = gearsweep(&args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    stdout(&o)
}

#[test]
fn the_gearbox_template_reads_back_as_its_preset() {
    for (preset, name) in [
        (None, "feki2017-case1"),
        (Some("feki2017-case2"), "feki2017-case2"),
    ] {
        let file = template(preset, "reads-back");
        let f = file.to_str().unwrap();
        for extra in [
            &["--all", "--csv"][..],
            &[
                "--model",
                "lumped",
                "--harmonics",
                "1",
                "--sidebands",
                "3",
                "--intermod",
                "1",
            ],
        ] {
            assert_eq!(
                spectrum(&["--gearbox", f], extra),
                spectrum(&["--preset", name], extra),
                "{name} {extra:?}"
            );
        }
    }
}

#[test]
fn the_gearbox_template_holds_every_parameter_with_a_value_and_a_comment() {
    let text = std::fs::read_to_string(template(None, "complete")).unwrap();
    let tree: toml::Table = text.parse().expect("the template is TOML");
    // The concrete paths of the file's keys.
    fn walk(prefix: &str, t: &toml::Table, out: &mut Vec<String>) {
        for (k, v) in t {
            let path = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            match v {
                toml::Value::Table(sub) => walk(&path, sub, out),
                _ => out.push(path),
            }
        }
    }
    let mut keys = Vec::new();
    walk("", &tree, &mut keys);
    // Every path of the plain table whose default is a value, not an "(absent)" note: the
    // table's columns are path 36, unit 7, type 12 characters wide, then the default.
    let plain = stdout(&gearsweep(&["params"]));
    let expected: Vec<String> = plain
        .lines()
        .skip(1)
        .filter(|l| !l.get(58..).unwrap_or("(").starts_with('('))
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .collect();
    assert!(expected.len() > 100, "{}", expected.len());
    keys.sort();
    // A list the preset leaves to its planet count is a commented-out assignment of its table.
    let mut table = String::new();
    let mut commented = Vec::new();
    for l in text.lines() {
        if let Some(t) = l.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            table = t.to_string();
        } else if let Some((k, _)) = l.strip_prefix("# ").and_then(|l| l.split_once(" = ")) {
            if !k.contains(' ') {
                commented.push(format!("{table}.{k}"));
            }
        }
    }
    let missing: Vec<&String> = expected
        .iter()
        .filter(|p| !keys.contains(p) && !commented.contains(p))
        .collect();
    assert!(missing.is_empty(), "paths without a key: {missing:?}");
    assert!(
        commented.contains(&"stage1.spacing_deg".to_string()),
        "{commented:?}"
    );
    assert!(keys.len() > 100, "{}", keys.len());
    // Each key has its comment line just above it.
    let lines: Vec<&str> = text.lines().collect();
    for (i, l) in lines.iter().enumerate() {
        if !l.starts_with('#') && !l.starts_with('[') && l.contains(" = ") {
            assert!(
                i > 0 && lines[i - 1].starts_with("# "),
                "no comment above {l}"
            );
        }
    }
}

#[test]
fn an_unknown_preset_is_refused_with_the_presets() {
    let o = gearsweep(&["params", "--toml", "--preset", "nosuch"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(e.contains("nosuch") && e.contains("feki2017-case1"), "{e}");
    assert!(o.stdout.is_empty());
}

#[test]
fn a_template_whose_planet_count_is_edited_spaces_the_planets_equally() {
    let text = std::fs::read_to_string(template(None, "planets")).unwrap();
    // Four planets on stage 1 that mount and clear each other: 60/44/148, (Zs + Zr) / 4 = 52,
    // (Zs + Zp) sin(45 deg) = 73.5 > Zp + 2.
    let mut stage1 = false;
    let edited: String = text
        .lines()
        .map(|l| {
            if l.starts_with('[') {
                stage1 = l == "[stage1]";
            }
            match l {
                "planets = 3" if stage1 => "planets = 4".to_string(),
                "ring_teeth = 150" if stage1 => "ring_teeth = 148".to_string(),
                "sun_teeth = 21" if stage1 => "sun_teeth = 60".to_string(),
                "planet_teeth = 64" if stage1 => "planet_teeth = 44".to_string(),
                _ => l.to_string(),
            }
        })
        .map(|l| l + "\n")
        .collect();
    assert_ne!(edited, text);
    let file = fresh_path("params", "four-planets.toml");
    std::fs::write(&file, edited).unwrap();
    let out = spectrum(
        &["--gearbox", file.to_str().unwrap()],
        &["--harmonics", "1"],
    );
    let header = out.lines().find(|l| l.starts_with("# stage 1:")).unwrap();
    assert!(
        header.contains("N = 4, spacing [0.000, 90.000, 180.000, 270.000]"),
        "{header}"
    );
}

/// A gearbox file that lacks many required fields is refused with all of them in one line,
/// and the list is exact: filling in just the listed fields (values from the template) makes
/// the file load, and dropping any one of them again is refused naming that field alone.
#[test]
fn a_gearbox_file_lacking_fields_lists_them_all_at_once() {
    let full: toml::Table = std::fs::read_to_string(template(None, "missing"))
        .unwrap()
        .parse()
        .unwrap();
    let partial = fresh_path("params", "missing-partial.toml");
    std::fs::write(&partial, "[stage1]\nsun_teeth = 21\n").unwrap();
    let o = gearsweep(&["spectrum", "--gearbox", partial.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("params --toml"), "{err}");
    let listed: Vec<String> = err
        .split("required fields: ")
        .nth(1)
        .and_then(|s| s.split(" (").next())
        .unwrap_or_else(|| panic!("no field list: {err}"))
        .split(", ")
        .map(str::to_string)
        .collect();
    assert!(listed.len() > 5, "{listed:?}");
    // The partial file plus exactly the listed paths, each from the complete template.
    let mut filled = toml::Table::new();
    let mut s1 = toml::Table::new();
    s1.insert("sun_teeth".into(), toml::Value::Integer(21));
    filled.insert("stage1".into(), toml::Value::Table(s1));
    let put = |t: &mut toml::Table, path: &str| {
        let keys: Vec<&str> = path.split('.').collect();
        let mut src = &full;
        let mut dst = t;
        for k in &keys[..keys.len() - 1] {
            src = src[*k].as_table().unwrap();
            dst = dst
                .entry(k.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                .as_table_mut()
                .unwrap();
        }
        let last = keys[keys.len() - 1];
        dst.insert(last.to_string(), src[last].clone());
    };
    for p in &listed {
        put(&mut filled, p);
    }
    let ok = fresh_path("params", "missing-filled.toml");
    std::fs::write(&ok, toml::to_string(&filled).unwrap()).unwrap();
    let o = gearsweep(&["spectrum", "--gearbox", ok.to_str().unwrap()]);
    assert!(
        o.status.success(),
        "the listed fields were not all: {}",
        stderr(&o)
    );
    for (i, p) in listed.iter().enumerate() {
        let mut one = toml::Table::new();
        let mut s1 = toml::Table::new();
        s1.insert("sun_teeth".into(), toml::Value::Integer(21));
        one.insert("stage1".into(), toml::Value::Table(s1));
        for q in listed.iter().filter(|q| *q != p) {
            put(&mut one, q);
        }
        let f = fresh_path("params", &format!("missing-one-{i}.toml"));
        std::fs::write(&f, toml::to_string(&one).unwrap()).unwrap();
        let o = gearsweep(&["spectrum", "--gearbox", f.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{p} is not required");
        let err = stderr(&o);
        let field = p.rsplit('.').next().unwrap();
        assert!(
            err.contains(&format!("`{field}`")) && !err.contains("required fields"),
            "{p}: {err}"
        );
    }
}
