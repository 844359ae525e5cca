//! The small CSV vocabulary the diagnostic files share: a header with indexed columns (`s0, s1,
//! ...`) and rows of numbers.

use std::fmt::Write as _;

/// `lead`, then `prefix0..prefix{n-1}` for each `(prefix, n)` of `indexed`, then `tail`, comma
/// separated, with a newline: e.g. `header("env_step", &[("s", 2)], "label")` is
/// `"env_step,s0,s1,label\n"`.
pub fn header(lead: &str, indexed: &[(&str, usize)], tail: &str) -> String {
    let mut out = String::from(lead);
    for (prefix, n) in indexed {
        for i in 0..*n {
            let _ = write!(out, ",{prefix}{i}");
        }
    }
    let _ = writeln!(out, ",{tail}");
    out
}

/// Appends `,v` for each value.
pub fn push_values<'a>(out: &mut String, values: impl IntoIterator<Item = &'a f32>) {
    for v in values {
        let _ = write!(out, ",{v}");
    }
}

/// Ends a row with `,v` (or a bare `,` for `None`, an empty last column) and a newline.
pub fn end_row_with(out: &mut String, last: Option<f32>) {
    match last {
        Some(v) => {
            let _ = writeln!(out, ",{v}");
        }
        None => out.push_str(",\n"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_header_lists_the_indexed_columns_between_lead_and_tail() {
        assert_eq!(
            header("env_step,set", &[("s", 2), ("g", 1)], "i,reached"),
            "env_step,set,s0,s1,g0,i,reached\n"
        );
        let mut row = String::from("7");
        push_values(&mut row, &[0.5, -1.0]);
        assert_eq!(row, "7,0.5,-1");
        end_row_with(&mut row, Some(2.5));
        end_row_with(&mut row, None);
        assert_eq!(row, "7,0.5,-1,2.5\n,\n");
    }
}
