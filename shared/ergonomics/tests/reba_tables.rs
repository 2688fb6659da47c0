//! Every cell of Tables A, B and C against an independent copy of the published tables: the arrays
//! of `ergonomics-metrics` 0.4.3 (PyPI), dumped to `fixtures/reba_tables_ergonomics_metrics.json`.
//! Only that package's tables are used; its scoring logic is known to be wrong.

use assist_ergonomics::reba::{table_a, table_b, table_c, TABLE_A, TABLE_B, TABLE_C};
use serde::Deserialize;

/// The fixture's layout: `table_a[neck-1][trunk-1][legs-1]` (not ours, which is trunk-major),
/// `table_b[upper_arm-1][lower_arm-1][wrist-1]`, `table_c[score_a-1][score_b-1]`.
#[derive(Deserialize)]
struct Fixture {
    source: String,
    table_a: Vec<Vec<Vec<u8>>>,
    table_b: Vec<Vec<Vec<u8>>>,
    table_c: Vec<Vec<u8>>,
}

fn fixture() -> Fixture {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/reba_tables_ergonomics_metrics.json"
    );
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn fixture_names_its_source() {
    assert!(fixture().source.starts_with("ergonomics-metrics 0.4.3"));
}

#[test]
fn table_a_matches_every_cell() {
    let f = fixture();
    assert_eq!(f.table_a.len(), 3);
    let mut cells = 0;
    for neck in 1..=3u8 {
        assert_eq!(f.table_a[usize::from(neck - 1)].len(), 5);
        for trunk in 1..=5u8 {
            let row = &f.table_a[usize::from(neck - 1)][usize::from(trunk - 1)];
            assert_eq!(row.len(), 4);
            for legs in 1..=4u8 {
                let expected = row[usize::from(legs - 1)];
                assert_eq!(
                    table_a(trunk, neck, legs),
                    expected,
                    "trunk {trunk} neck {neck} legs {legs}"
                );
                assert_eq!(
                    TABLE_A[usize::from(trunk - 1)][usize::from(neck - 1)][usize::from(legs - 1)],
                    expected
                );
                cells += 1;
            }
        }
    }
    assert_eq!(cells, 60);
}

#[test]
fn table_b_matches_every_cell() {
    let f = fixture();
    assert_eq!(f.table_b.len(), 6);
    let mut cells = 0;
    for ua in 1..=6u8 {
        assert_eq!(f.table_b[usize::from(ua - 1)].len(), 2);
        for la in 1..=2u8 {
            let row = &f.table_b[usize::from(ua - 1)][usize::from(la - 1)];
            assert_eq!(row.len(), 3);
            for wrist in 1..=3u8 {
                let expected = row[usize::from(wrist - 1)];
                assert_eq!(
                    table_b(ua, la, wrist),
                    expected,
                    "upper arm {ua} lower arm {la} wrist {wrist}"
                );
                assert_eq!(
                    TABLE_B[usize::from(ua - 1)][usize::from(la - 1)][usize::from(wrist - 1)],
                    expected
                );
                cells += 1;
            }
        }
    }
    assert_eq!(cells, 36);
}

#[test]
fn table_c_matches_every_cell() {
    let f = fixture();
    assert_eq!(f.table_c.len(), 12);
    let mut cells = 0;
    for a in 1..=12u8 {
        let row = &f.table_c[usize::from(a - 1)];
        assert_eq!(row.len(), 12);
        for b in 1..=12u8 {
            let expected = row[usize::from(b - 1)];
            assert_eq!(table_c(a, b), expected, "score A {a} score B {b}");
            assert_eq!(TABLE_C[usize::from(a - 1)][usize::from(b - 1)], expected);
            cells += 1;
        }
    }
    assert_eq!(cells, 144);
}

/// The worse side is the one with the higher Score B; that is the higher Table C only because
/// every row of Table C is non-decreasing in Score B.
#[test]
fn table_c_is_monotone_in_both_scores() {
    for a in 1..=12u8 {
        for b in 1..=12u8 {
            if b < 12 {
                assert!(table_c(a, b) <= table_c(a, b + 1), "A {a} B {b}");
            }
            if a < 12 {
                assert!(table_c(a, b) <= table_c(a + 1, b), "A {a} B {b}");
            }
        }
    }
}

#[test]
fn out_of_range_scores_are_clamped_not_panicking() {
    assert_eq!(table_a(0, 0, 0), 1);
    assert_eq!(table_a(255, 255, 255), 9);
    assert_eq!(table_b(0, 9, 9), table_b(1, 2, 3));
    assert_eq!(table_c(0, 200), table_c(1, 12));
}
