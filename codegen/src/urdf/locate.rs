//! Where a [`UrdfError`] is in the text of its URDF: the byte span of the element it names (the
//! start tag of the link or joint), or of the place the pre-scan or the xacro check reported.
//! The errors name their link or joint in words; this finds that element again, for a renderer
//! that underlines the offending line.

use std::ops::Range;

use super::UrdfError;
use super::xml_tags::{Tags, Token};

/// The element an error is about: a tag name, the value of its `name` attribute, and which of
/// the elements of that name (0 the first), for a duplicate.
struct Element<'e> {
    tag: &'static str,
    name: &'e str,
    nth: usize,
}

impl UrdfError {
    /// The bytes of `xml` (the text of the URDF refused with this error) that the error is
    /// about: the start tag of the link or joint it names, the tag at the line and column the
    /// pre-scan reports, or the first xacro construct. `None` for errors of the whole document
    /// (no links, several roots, too many degrees of freedom), for several errors
    /// ([`UrdfError::Many`]: each has its own) and where the element is not found.
    pub fn span_in(&self, xml: &str) -> Option<Range<usize>> {
        match self {
            UrdfError::InFile { error, .. } => error.span_in(xml),
            UrdfError::Xacro { line, column, .. } => {
                let at = offset(xml, *line, *column)?;
                let end = xml[at..].find('\n').map_or(xml.len(), |k| at + k);
                Some(at..end.max(at + 1).min(xml.len()))
            }
            UrdfError::Xml(message) => {
                let (line, column) = reported_place(message)?;
                tag_at(xml, offset(xml, line, column)?)
            }
            _ => {
                let e = self.element()?;
                find(xml, &e)
            }
        }
    }

    /// The link or joint this error names, if it names one.
    fn element(&self) -> Option<Element<'_>> {
        let joint = |name| Element {
            tag: "joint",
            name,
            nth: 0,
        };
        let link = |name| Element {
            tag: "link",
            name,
            nth: 0,
        };
        Some(match self {
            UrdfError::DuplicateLink(name) => Element {
                nth: 1,
                ..link(name)
            },
            UrdfError::DuplicateJoint(name) => Element {
                nth: 1,
                ..joint(name)
            },
            UrdfError::FloatingOrPlanar { joint: j, .. }
            | UrdfError::UnsupportedJoint { joint: j, .. }
            | UrdfError::MimicOfUnknownJoint { joint: j, .. }
            | UrdfError::MimicOfFixedJoint { joint: j, .. }
            | UrdfError::MimicNotFinite { joint: j, .. }
            | UrdfError::UnknownLink { joint: j, .. }
            | UrdfError::SelfJoint { joint: j, .. }
            | UrdfError::BadAxis { joint: j, .. }
            | UrdfError::NonFiniteLimits { joint: j, .. }
            | UrdfError::InvertedLimits { joint: j, .. }
            | UrdfError::MovesNoMass { joint: j, .. }
            | UrdfError::MissingLimit { joint: j, .. } => joint(j),
            UrdfError::MimicCycle { joints } | UrdfError::Loop { joints, .. } => {
                joint(joints.first()?)
            }
            UrdfError::SeveralParents { joints, .. } => Element {
                nth: 0,
                ..joint(joints.get(1)?)
            },
            UrdfError::BadMass { link: l, .. }
            | UrdfError::NonFiniteInertia { link: l, .. }
            | UrdfError::NotPositiveSemiDefinite { link: l, .. }
            | UrdfError::TriangleInequality { link: l, .. }
            | UrdfError::FixedChainTooLong { link: l, .. } => link(l),
            UrdfError::BadNumbers { owner, .. }
            | UrdfError::NotANumber { owner, .. }
            | UrdfError::IgnoredQuaternion { owner, .. }
            | UrdfError::NonFiniteOrigin { owner, .. } => owner_element(owner)?,
            _ => return None,
        })
    }
}

/// `joint 'knee'` or `link 'shin' inertial` as the element it names.
fn owner_element(owner: &str) -> Option<Element<'_>> {
    let (tag, rest) = if let Some(rest) = owner.strip_prefix("joint '") {
        ("joint", rest)
    } else {
        ("link", owner.strip_prefix("link '")?)
    };
    let name = &rest[..rest.find('\'')?];
    Some(Element { tag, name, nth: 0 })
}

/// The `nth` start tag `<tag name="…">` of that name.
fn find(xml: &str, e: &Element<'_>) -> Option<Range<usize>> {
    let mut tags = Tags::new(xml);
    let mut seen = 0;
    while let Some(token) = tags.next() {
        if let Token::Start { name, attrs, .. } = token
            && name == e.tag
            && attrs.iter().any(|(a, v)| *a == "name" && *v == e.name)
        {
            if seen == e.nth {
                return Some(tags.start..tags.end());
            }
            seen += 1;
        }
    }
    None
}

/// The tag starting at byte `at`, or the rest of its line if there is no tag there.
fn tag_at(xml: &str, at: usize) -> Option<Range<usize>> {
    let mut tags = Tags::new(xml);
    while tags.next().is_some() {
        if tags.start == at {
            return Some(at..tags.end());
        }
        if tags.start > at {
            break;
        }
    }
    let end = xml[at..].find('\n').map_or(xml.len(), |k| at + k);
    Some(at..end.max(at + 1).min(xml.len().max(at)))
}

/// The byte offset of a 1-based line and column (in characters).
fn offset(xml: &str, line: usize, column: usize) -> Option<usize> {
    let start = if line <= 1 {
        0
    } else {
        xml.match_indices('\n').nth(line - 2)?.0 + 1
    };
    let text = &xml[start..];
    let within = text
        .char_indices()
        .nth(column.saturating_sub(1))
        .map_or(text.len(), |(i, _)| i);
    Some(start + within)
}

/// The `line L, column C` a pre-scan message starts with.
fn reported_place(message: &str) -> Option<(usize, usize)> {
    let rest = message.strip_prefix("line ")?;
    let (line, rest) = rest.split_once(", column ")?;
    let column = rest.split(|c: char| !c.is_ascii_digit()).next()?;
    Some((line.parse().ok()?, column.parse().ok()?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_count_lines_and_characters() {
        let xml = "<a>\n  é<b/>\n";
        assert_eq!(offset(xml, 1, 1), Some(0));
        assert_eq!(offset(xml, 2, 4), Some(xml.find("<b").unwrap()));
        assert_eq!(reported_place("line 3, column 7: x"), Some((3, 7)));
        assert_eq!(reported_place("the document element"), None);
    }

    #[test]
    fn a_duplicate_is_found_at_its_second_definition() {
        let xml = "<robot><link name=\"a\"/><link name=\"a\"/></robot>";
        let span = UrdfError::DuplicateLink("a".into()).span_in(xml).unwrap();
        assert_eq!(span, 23..39);
        assert_eq!(&xml[span], "<link name=\"a\"/>");
    }
}
