//! A streaming pass over a URDF document before the recursive parser sees it:
//! size and nesting are bounded (deep nesting overflows the parser's stack), and
//! what ROS's parser lets a document leave out is filled in.

use std::borrow::Cow;

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

use crate::error::ModelError;

/// Largest URDF document accepted, bytes (HOAP-3's is under 100 kB).
pub const MAX_URDF_BYTES: usize = 32 << 20;
/// Deepest element nesting accepted (URDF itself needs 5: robot/link/visual/geometry/mesh).
pub const MAX_XML_DEPTH: usize = 64;

/// The document, checked, with an empty `<texture/>` given `filename=""` as ROS reads it.
pub(crate) fn prescan(text: &str) -> Result<Cow<'_, str>, ModelError> {
    if text.len() > MAX_URDF_BYTES {
        return Err(ModelError::TooLarge {
            bytes: text.len() as u64,
            limit: MAX_URDF_BYTES,
        });
    }
    let mut reader = Reader::from_str(text);
    let mut depth = 0usize;
    // Byte offsets just after `<texture` of the textures lacking a filename.
    let mut fill = Vec::new();
    // The joint or link being read, for the errors.
    let mut owner = String::new();
    loop {
        let start = usize::try_from(reader.buffer_position()).unwrap_or(usize::MAX);
        let event = reader
            .read_event()
            .map_err(|e| ModelError::Xml(format!("line {}: {e}", line_at(text, start))))?;
        match event {
            Event::Start(e) => {
                depth += 1;
                if depth > MAX_XML_DEPTH {
                    return Err(ModelError::TooDeep {
                        line: line_at(text, start),
                        limit: MAX_XML_DEPTH,
                    });
                }
                owner = owner_of(&e).unwrap_or(owner);
                note_texture(&e, start, &mut fill);
                check_numbers(&e, line_at(text, start), &owner)?;
            }
            Event::Empty(e) => {
                note_texture(&e, start, &mut fill);
                check_numbers(&e, line_at(text, start), &owner)?;
            }
            Event::End(_) => depth = depth.saturating_sub(1),
            Event::Eof => break,
            _ => {}
        }
    }
    if fill.is_empty() {
        return Ok(Cow::Borrowed(text));
    }
    let mut out = String::with_capacity(text.len() + 12 * fill.len());
    let mut from = 0;
    for at in fill {
        out.push_str(&text[from..at]);
        out.push_str(" filename=\"\"");
        from = at;
    }
    out.push_str(&text[from..]);
    Ok(Cow::Owned(out))
}

/// The numeric attributes of each URDF element.
const NUMBERS: &[(&str, &[&str])] = &[
    ("origin", &["xyz", "rpy"]),
    ("axis", &["xyz"]),
    ("mass", &["value"]),
    ("inertia", &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]),
    ("limit", &["lower", "upper", "effort", "velocity"]),
    ("dynamics", &["damping", "friction"]),
    ("mimic", &["multiplier", "offset"]),
    ("box", &["size"]),
    ("cylinder", &["radius", "length"]),
    ("sphere", &["radius"]),
    ("mesh", &["scale"]),
    ("color", &["rgba"]),
];

/// Every number of a numeric attribute parses, and a joint limit is not NaN (nor
/// infinite but for `lower` and `upper`): the error names the joint or link, the
/// element, the attribute and the line, where the parser's would name none.
fn check_numbers(e: &BytesStart<'_>, line: usize, owner: &str) -> Result<(), ModelError> {
    let name = e.name();
    let Some((tag, attrs)) = NUMBERS.iter().find(|(n, _)| n.as_bytes() == name.as_ref()) else {
        return Ok(());
    };
    for a in e.attributes().flatten() {
        let Some(&attr) = attrs.iter().find(|k| k.as_bytes() == a.key.as_ref()) else {
            continue;
        };
        let value = String::from_utf8_lossy(&a.value);
        for token in value.split_whitespace() {
            let x: f64 = token.parse().map_err(|_| {
                ModelError::Xml(format!(
                    "line {line}: {owner}<{tag}> attribute '{attr}': '{token}' is not a number"
                ))
            })?;
            // urdf-rs reads no NaN or infinite effort or velocity, and no NaN
            // limit; other non-finite numbers are named later, by the model.
            let limit = *tag == "limit";
            let bound = matches!(attr, "lower" | "upper");
            if limit && (x.is_nan() || (x.is_infinite() && !bound)) {
                return Err(ModelError::NonFinite {
                    element: format!("{owner}<{tag}> (line {line})"),
                    field: attr,
                });
            }
        }
    }
    Ok(())
}

/// "joint 'j' " when `e` opens a joint or a link: what later errors are about.
fn owner_of(e: &BytesStart<'_>) -> Option<String> {
    let kind = match e.name().as_ref() {
        b"joint" => "joint",
        b"link" => "link",
        _ => return None,
    };
    let name = e
        .attributes()
        .flatten()
        .find(|a| a.key.as_ref() == b"name")
        .map(|a| String::from_utf8_lossy(&a.value).into_owned())
        .unwrap_or_default();
    Some(format!("{kind} '{name}' "))
}

fn note_texture(e: &BytesStart<'_>, start: usize, fill: &mut Vec<usize>) {
    let is_texture = e.name().as_ref() == b"texture";
    if is_texture
        && !e
            .attributes()
            .flatten()
            .any(|a| a.key.as_ref() == b"filename")
    {
        fill.push(start + "<texture".len());
    }
}

/// 1-based line of a byte offset.
fn line_at(text: &str, offset: usize) -> usize {
    let offset = offset.min(text.len());
    text.as_bytes()[..offset]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deep_nesting_is_refused_before_parsing() {
        let text = format!(
            "<robot name=\"r\">\n<link name=\"a\">{}{}</link></robot>",
            "<x>".repeat(20_000),
            "</x>".repeat(20_000)
        );
        let e = prescan(&text).expect_err("too deep");
        assert_eq!(
            e,
            ModelError::TooDeep {
                line: 2,
                limit: MAX_XML_DEPTH
            }
        );
        assert!(e.to_string().contains("line 2"), "{e}");
    }

    #[test]
    fn an_empty_texture_gets_an_empty_filename() {
        let text = "<robot name=\"r\"><material name=\"m\"><texture/></material>\
                    <material name=\"n\"><texture filename=\"a.png\"/><texture></texture></material></robot>";
        let out = prescan(text).expect("accepted");
        assert_eq!(
            out,
            "<robot name=\"r\"><material name=\"m\"><texture filename=\"\"/></material>\
             <material name=\"n\"><texture filename=\"a.png\"/><texture filename=\"\"></texture></material></robot>"
        );
        assert!(matches!(prescan("<robot/>"), Ok(Cow::Borrowed(_))));
    }

    #[test]
    fn a_bad_number_names_its_element_attribute_and_line() {
        let text = "<robot name=\"r\">\n<link name=\"a\"><inertial>\n<mass value=\"1.5x\"/></inertial></link></robot>";
        let e = prescan(text).expect_err("refused").to_string();
        assert_eq!(
            e,
            "URDF XML error: line 3: link 'a' <mass> attribute 'value': '1.5x' is not a number"
        );
        let text = "<robot name=\"r\"><joint name=\"j\"><origin xyz=\"0 0 0\"/><limit upper=\"inf\" effort=\"inf\"/></joint></robot>";
        // A NaN origin is left to the model, which names it as an origin of a joint.
        assert!(prescan(&text.replace("0 0 0", "0 NaN 0")).is_err());
        assert!(prescan(
            &text
                .replace("0 0 0", "0 NaN 0")
                .replace(" effort=\"inf\"", "")
        )
        .is_ok());
        let e = prescan(text).expect_err("refused").to_string();
        assert!(
            e.starts_with("joint 'j' <limit>") && e.contains("'effort'"),
            "{e}"
        );
        assert!(prescan(&text.replace(" effort=\"inf\"", "")).is_ok());
    }

    #[test]
    fn a_huge_document_is_refused_by_its_size() {
        let text = " ".repeat(MAX_URDF_BYTES + 1);
        let e = prescan(&text).expect_err("too large");
        assert!(e.to_string().contains(&MAX_URDF_BYTES.to_string()), "{e}");
    }
}
