//! Property tests for the laws of the qualitative algebra.
#![allow(clippy::unwrap_used)]

use proptest::prelude::*;
use qcm_algebra::{
    Condition, Domain, Interval, OperatingRegion, Sign, SignSet, TruthTable, check_partition,
};

fn sign() -> impl Strategy<Value = Sign> {
    prop::sample::select(Sign::ALL.to_vec())
}

/// Numbers with zero drawn often, so the ZERO sign is exercised.
fn number() -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.0), -1e6f64..1e6, -1.0f64..1.0]
}

fn sign_set() -> impl Strategy<Value = SignSet> {
    prop::collection::vec(sign(), 1..=3).prop_map(|v| v.into_iter().collect())
}

proptest! {
    #[test]
    fn sign_of_a_product_is_the_product_of_signs(a in number(), b in number()) {
        prop_assert_eq!(Sign::of(a * b), Sign::of(a) * Sign::of(b));
    }

    #[test]
    fn qualitative_addition_is_sound(a in number(), b in number()) {
        prop_assert!((Sign::of(a) + Sign::of(b)).contains(Sign::of(a + b)));
    }

    #[test]
    fn negation_is_an_involution_and_flips_the_number(a in number()) {
        prop_assert_eq!(-(-Sign::of(a)), Sign::of(a));
        prop_assert_eq!(-Sign::of(a), Sign::of(-a));
    }

    #[test]
    fn addition_and_multiplication_commute_and_associate(a in sign_set(), b in sign_set(), c in sign_set()) {
        prop_assert_eq!(a + b, b + a);
        prop_assert_eq!(a * b, b * a);
        prop_assert_eq!((a + b) + c, a + (b + c));
        prop_assert_eq!((a * b) * c, a * (b * c));
        prop_assert_eq!(a + SignSet::from(Sign::Zero), a);
        prop_assert_eq!(a * SignSet::from(Sign::Plus), a);
    }

    #[test]
    fn multiplication_distributes_into_a_superset(a in sign_set(), b in sign_set(), c in sign_set()) {
        // Qualitative arithmetic is an over-approximation: a*(b+c) may be less precise, never wrong.
        let left = a * (b + c);
        let right = a * b + a * c;
        prop_assert_eq!(left.union(right), right);
    }

    #[test]
    fn deadband_sign_agrees_with_the_number_outside_the_band(x in -10.0f64..10.0, band in 0.0f64..1.0) {
        let s = Sign::of_with_deadband(x, band);
        if x.abs() > band { prop_assert_eq!(s, Sign::of(x)); } else { prop_assert_eq!(s, Sign::Zero); }
    }

    #[test]
    fn inverse_returns_exactly_the_rows_that_yield_the_sign(
        outputs in prop::collection::vec(prop::option::of(sign_set()), 9),
        desired in sign(),
    ) {
        let mut table = TruthTable::new(2).unwrap();
        let rows: Vec<Vec<Sign>> = Sign::ALL.iter().flat_map(|a| Sign::ALL.iter().map(move |b| vec![*a, *b])).collect();
        for (row, out) in rows.iter().zip(&outputs) {
            if let Some(out) = out { table.set(row, *out).unwrap(); }
        }
        let inverse = table.inverse(desired);
        for row in &rows {
            let yields = table.eval(row) == Some(SignSet::from(desired));
            prop_assert_eq!(inverse.contains(row), yields);
        }
        prop_assert_eq!(table.can_yield(desired), !inverse.is_empty());
        prop_assert_eq!(table.missing().len(), outputs.iter().filter(|o| o.is_none()).count());
    }

    #[test]
    fn regions_cut_at_sorted_landmarks_form_a_partition(mut marks in prop::collection::vec(-179.0f64..179.0, 0..6)) {
        marks.sort_by(f64::total_cmp);
        marks.dedup();
        let mut bounds = vec![-180.0];
        bounds.extend(marks);
        bounds.push(180.0);
        let regions: Vec<OperatingRegion<&str>> = bounds.windows(2).map(|w| OperatingRegion {
            conditions: vec![("x", Condition::InRange(Interval::new(w[0], w[1]).unwrap()))],
        }).collect();
        let domain = |_: &&str| Domain::Continuous(Interval::new(-180.0, 180.0).unwrap());
        prop_assert!(check_partition(&regions, domain).is_empty());
        if regions.len() > 1 {
            prop_assert_eq!(check_partition(&regions[1..], domain).len(), 1);
        }
    }
}
