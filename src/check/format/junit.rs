//! `--format junit`: JUnit XML, as GitLab's `artifacts:reports:junit` and Jenkins' JUnit plugin
//! read it. One test suite; one test case per object (plus one for the run itself when it failed
//! as a whole); a failed case holds one `<failure>` listing its failed checks, an expected
//! failure one `<skipped>`; warnings go to the suite's `<system-err>`. When `check` could not
//! judge, the suite has one case, `(check)`, holding an `<error>` with the message.

use super::super::outcome::{CheckReport, Failure};
use crate::text::escape_markup as escape;

const HEADER: &str = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
/// The name of the suite and of the document.
const SUITE: &str = "cutsim check";
/// The case that holds an error which stopped `check` before a verdict.
const ERROR_CASE: &str = "(check)";

/// The report as JUnit XML.
pub(super) fn to_junit(report: &CheckReport) -> String {
    let mut cases: Vec<&str> = report.objects.iter().map(String::as_str).collect();
    for failure in report.failures.iter().chain(&report.expected) {
        if !cases.contains(&failure.object.as_str()) {
            cases.push(&failure.object);
        }
    }
    let failed = cases.iter().filter(|case| !of(&report.failures, case).is_empty()).count();
    let skipped = report.expected_objects().len();
    let mut xml = open(cases.len(), failed, 0, skipped);
    for case in cases {
        let name = escape(case);
        let (failures, expected) = (of(&report.failures, case), of(&report.expected, case));
        let element = if !failures.is_empty() {
            let first = &failures[0];
            let body =
                format!(" type=\"{}\">{}</failure>", escape(&first.kind.to_string()), lines(&failures));
            format!("<failure message=\"{}\"{body}", escape(&headline(&failures)))
        } else if !expected.is_empty() {
            let message = format!("expected failure: {}", headline(&expected));
            format!("<skipped message=\"{}\">{}</skipped>", escape(&message), lines(&expected))
        } else {
            xml.push_str(&format!("    <testcase classname=\"cutsim.check\" name=\"{name}\"/>\n"));
            continue;
        };
        xml.push_str(&format!(
            "    <testcase classname=\"cutsim.check\" name=\"{name}\">\n      {element}\n    </testcase>\n"
        ));
    }
    if !report.warnings.is_empty() {
        let warnings: Vec<String> =
            report.warnings.iter().map(|w| escape(&format!("warning: {w}"))).collect();
        xml.push_str(&format!("    <system-err>{}</system-err>\n", warnings.join("\n")));
    }
    xml.push_str("  </testsuite>\n</testsuites>\n");
    xml
}

/// The error that stopped `check`, as a suite of one case holding it: its first line as the
/// message (an attribute's line ends are read as spaces), the whole text as the body.
pub(super) fn error_junit(message: &str) -> String {
    let mut xml = open(1, 0, 1, 0);
    let first = escape(message.lines().next().unwrap_or_default());
    xml.push_str(&format!(
        "    <testcase classname=\"cutsim.check\" name=\"{ERROR_CASE}\">\n      <error message=\"{first}\" type=\"input error\">{}</error>\n    </testcase>\n",
        escape(message)
    ));
    xml.push_str("  </testsuite>\n</testsuites>\n");
    xml
}

/// The declaration and the opening tags, with the counts.
fn open(tests: usize, failures: usize, errors: usize, skipped: usize) -> String {
    let totals = format!("tests=\"{tests}\" failures=\"{failures}\" errors=\"{errors}\"");
    format!(
        "{HEADER}<testsuites name=\"{SUITE}\" {totals}>\n  <testsuite name=\"{SUITE}\" {totals} skipped=\"{skipped}\">\n"
    )
}

/// The failures of `list` that are about `case`.
fn of<'a>(list: &'a [Failure], case: &str) -> Vec<&'a Failure> {
    list.iter().filter(|f| f.object == case).collect()
}

/// `re_v_pct above max`, or `2 checks failed, first re_v_pct above max`.
fn headline(failures: &[&Failure]) -> String {
    let first = &failures[0];
    match failures.len() {
        1 => format!("{} {}", first.metric, first.kind),
        n => format!("{n} checks failed, first {} {}", first.metric, first.kind),
    }
}

/// One escaped line per failure.
fn lines(failures: &[&Failure]) -> String {
    failures.iter().map(|f| escape(&f.to_string())).collect::<Vec<_>>().join("\n")
}

#[cfg(test)]
mod tests {
    use super::super::tests::{doctored, with_expected_failure};
    use super::*;

    /// `(name, child element, its message)` of every test case.
    fn cases(xml: &str) -> Vec<(String, Option<String>, Option<String>)> {
        let doc = roxmltree::Document::parse(xml).unwrap_or_else(|e| panic!("{e}: {xml}"));
        doc.descendants()
            .filter(|n| n.has_tag_name("testcase"))
            .map(|case| {
                let child = case.children().find(roxmltree::Node::is_element);
                (
                    case.attribute("name").unwrap_or_default().to_string(),
                    child.map(|c| c.tag_name().name().to_string()),
                    child.and_then(|c| c.attribute("message")).map(str::to_string),
                )
            })
            .collect()
    }

    #[test]
    fn junit_has_a_case_per_object_and_a_failure_per_failed_object() {
        let xml = to_junit(&doctored());
        assert!(xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites"), "{xml}");
        assert!(xml.contains("tests=\"3\" failures=\"2\""), "{xml}");
        assert_eq!(xml.matches("<failure ").count(), 2);
        assert!(xml.contains("<testcase classname=\"cutsim.check\" name=\"cube\"/>"), "{xml}");
        assert!(xml.contains("mesh &lt;open&gt; &amp; &quot;broken&quot;"), "{xml}");
        assert!(!xml.contains("<open>"));
        let cases = cases(&xml);
        assert_eq!(cases.len(), 3);
        assert_eq!(cases[1], ("bunny".into(), Some("failure".into()), Some("re_v_pct above max".into())));
    }

    #[test]
    fn an_expected_failure_is_skipped_and_warnings_are_in_system_err() {
        let xml = to_junit(&with_expected_failure());
        assert!(xml.contains("tests=\"3\" failures=\"1\" errors=\"0\" skipped=\"1\""), "{xml}");
        let teapot = cases(&xml).into_iter().find(|c| c.0 == "teapot").unwrap();
        assert_eq!(teapot.1.as_deref(), Some("skipped"));
        assert_eq!(teapot.2.as_deref(), Some("expected failure: status not equal"));
        let doc = roxmltree::Document::parse(&xml).unwrap();
        let err = doc.descendants().find(|n| n.has_tag_name("system-err")).unwrap();
        assert!(err.text().unwrap().starts_with("warning: thresholds: [objects.suzanne]"), "{xml}");
    }

    #[test]
    fn an_error_of_several_lines_has_its_first_as_the_message_and_all_as_the_body() {
        let xml = error_junit("t.toml: malformed TOML\n  |\n1 | a = = 3");
        let doc = roxmltree::Document::parse(&xml).unwrap();
        let error = doc.descendants().find(|n| n.has_tag_name("error")).unwrap();
        assert_eq!(error.attribute("message"), Some("t.toml: malformed TOML"));
        assert_eq!(error.text(), Some("t.toml: malformed TOML\n  |\n1 | a = = 3"));
    }

    #[test]
    fn an_error_is_one_case_holding_it() {
        let xml = error_junit("m.json: cannot read <it> & \"so\"");
        assert!(xml.contains("tests=\"1\" failures=\"0\" errors=\"1\""), "{xml}");
        let cases = cases(&xml);
        assert_eq!(
            cases,
            [("(check)".into(), Some("error".into()), Some("m.json: cannot read <it> & \"so\"".into()))]
        );
    }
}
