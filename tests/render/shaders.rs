//! Every shader parses and validates with naga, so a broken shader fails
//! here rather than in a user's run.

#[test]
fn every_shader_validates_with_naga() {
    for (name, source) in quadframe::render::SHADERS {
        let module = naga::front::wgsl::parse_str(source)
            .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::all(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{name}: {e:?}"));
        let entry_points: Vec<_> = module
            .entry_points
            .iter()
            .map(|e| e.name.as_str())
            .collect();
        assert!(
            entry_points.contains(&"vs_main") && entry_points.contains(&"fs_main"),
            "{name}: {entry_points:?}"
        );
    }
}

#[test]
fn the_wgsl_globals_struct_has_the_size_of_the_rust_one() {
    // Symptom: a field added on one side only shifts every uniform after it.
    // Cause: the Globals struct was copied into each shader and the renderer.
    let source = quadframe::render::GLOBALS_WGSL;
    let module = naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|e| panic!("globals.wgsl: {}", e.emit_to_string(source)));
    let span = module
        .types
        .iter()
        .find_map(|(_, ty)| match (&ty.name, &ty.inner) {
            (Some(name), naga::TypeInner::Struct { span, .. }) if name == "Globals" => Some(*span),
            _ => None,
        })
        .expect("globals.wgsl defines struct Globals");
    assert_eq!(
        span as usize,
        std::mem::size_of::<quadframe::render::Globals>(),
        "WGSL Globals and render::Globals differ in size"
    );
    for (name, source) in quadframe::render::SHADERS {
        assert!(
            source.starts_with(quadframe::render::GLOBALS_WGSL),
            "{name}"
        );
        assert_eq!(
            source.matches("struct Globals").count(),
            1,
            "{name} defines Globals again"
        );
    }
}
