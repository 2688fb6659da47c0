use assist_msgs::{fixed_text, text_of, Header, Name, ObjectPoses, Payload, SCHEMA_VERSION};

#[test]
fn names_round_trip_and_truncate_at_character_boundaries() {
    assert_eq!(Name::new("glass").as_str(), Some("glass"));
    assert_eq!(Name::new("").as_str(), Some(""));
    let long = "é".repeat(20); // 40 bytes
    let n = Name::new(&long);
    assert_eq!(n.as_str(), Some("é".repeat(16).as_str()));
    let mut bad = Name::default();
    bad.bytes[0] = 0xff;
    assert_eq!(bad.as_str(), None);
    let t: [u8; 8] = fixed_text("hello world");
    assert_eq!(text_of(&t), "hello wo");
}

#[test]
fn headers_carry_the_schema_version_and_payloads_start_zeroed() {
    let h = Header::new(3, 42);
    assert_eq!((h.schema_version, h.seq, h.stamp_ns), (SCHEMA_VERSION, 3, 42));
    let m = ObjectPoses::zeroed();
    assert_eq!(m.count, 0);
    assert_eq!(
        m.header.schema_version, 0,
        "a zeroed payload has no valid schema version"
    );
}
