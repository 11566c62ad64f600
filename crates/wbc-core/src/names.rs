//! Suggestions for misspelt frame and joint names ("did you mean 'L_FOOT'?").

/// Levenshtein distance between `a` and `b`, counted in characters.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let sub = diag + usize::from(ca != cb);
            diag = row[j + 1];
            row[j + 1] = sub.min(diag + 1).min(row[j] + 1);
        }
    }
    row[b.len()]
}

/// The candidates nearest to `name` (at most three, best first), among those
/// within a third of its length: farther ones would mislead more than help.
pub fn closest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Vec<&'a str> {
    let limit = (name.chars().count() / 3).max(2);
    let lower = name.to_lowercase();
    let mut scored: Vec<(usize, &str)> = candidates
        .into_iter()
        .map(|c| (edit_distance(&lower, &c.to_lowercase()), c))
        .filter(|&(d, _)| d <= limit)
        .collect();
    scored.sort();
    scored.dedup();
    scored.into_iter().take(3).map(|(_, c)| c).collect()
}

/// `"; did you mean 'A'?"` (or `'A' or 'B'`) for the closest candidates, empty
/// when none is close: the tail of every unknown-name message.
pub fn did_you_mean<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> String {
    let near = closest(name, candidates);
    match near.split_last() {
        None => String::new(),
        Some((last, [])) => format!("; did you mean '{last}'?"),
        Some((last, rest)) => {
            let rest: Vec<String> = rest.iter().map(|c| format!("'{c}'")).collect();
            format!("; did you mean {} or '{last}'?", rest.join(", "))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_counts_edits() {
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("L_FOOT", "L_FOOT"), 0);
        assert_eq!(edit_distance("L_FOOOT", "L_FOOT"), 1);
    }

    #[test]
    fn suggests_the_nearest_names_only() {
        let names = ["L_FOOT", "R_FOOT", "BODY", "L_HIP"];
        assert_eq!(closest("L_FOOOT", names), vec!["L_FOOT", "R_FOOT"]);
        assert_eq!(did_you_mean("body", names), "; did you mean 'BODY'?");
        assert_eq!(
            did_you_mean("L_FOOOT", names),
            "; did you mean 'L_FOOT' or 'R_FOOT'?"
        );
        assert_eq!(did_you_mean("completely_else", names), "");
    }
}
