//! The TCP listener's bearer token (issue 15, finding 8): the scheme is case-insensitive and may
//! be followed by more than one space (RFC 7235 section 2.1); the token itself is compared exactly.

use hyper::HeaderMap;
use hyper::header::{AUTHORIZATION, HeaderValue};
use rigd::service::routes::bearer_matches;

const TOKEN: &str = "0123456789abcdef-token";

fn matches(authorization: &str) -> bool {
    let mut headers = HeaderMap::new();
    headers.insert(AUTHORIZATION, HeaderValue::from_str(authorization).unwrap());
    bearer_matches(&headers, TOKEN)
}

#[test]
fn the_scheme_is_case_insensitive_and_the_token_is_not() {
    for ok in [
        "Bearer 0123456789abcdef-token",
        "bearer 0123456789abcdef-token",
        "BEARER 0123456789abcdef-token",
        "bEaReR   0123456789abcdef-token",
    ] {
        assert!(matches(ok), "{ok}");
    }
    for refused in [
        "Bearer 0123456789ABCDEF-token",
        "Bearer 0123456789abcdef-toke",
        "Bearer0123456789abcdef-token",
        "Basic 0123456789abcdef-token",
        "Bearer",
        "",
    ] {
        assert!(!matches(refused), "{refused:?}");
    }
    assert!(!bearer_matches(&HeaderMap::new(), TOKEN));
}
